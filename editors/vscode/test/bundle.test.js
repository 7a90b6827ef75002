// The packaged extension is one bundled file: it must load with nothing
// installed beside it but VS Code's own `vscode` module (the .vsix has no
// node_modules). Run after `npm run build`.
'use strict';

const assert = require('node:assert');
const Module = require('node:module');
const path = require('node:path');
const test = require('node:test');

const bundle = path.join(__dirname, '..', 'out', 'extension.js');

// A stand-in for the `vscode` module: any property is a constructible
// function, so that the bundle's top-level code can run.
function stub() {
  const f = function () {};
  return new Proxy(f, {
    get: (target, key) => (key === 'prototype' ? target.prototype : stub()),
    construct: () => ({}),
    apply: () => stub(),
  });
}

test('the bundle requires nothing but vscode and Node built-ins', () => {
  const asked = new Set();
  const resolve = Module._resolveFilename;
  Module._resolveFilename = function (request, parent, ...rest) {
    if (parent && parent.filename === bundle && !Module.isBuiltin(request)) {
      asked.add(request);
      if (request === 'vscode') {
        return 'vscode';
      }
    }
    return resolve.call(this, request, parent, ...rest);
  };
  const vscode = new Module('vscode');
  vscode.exports = stub();
  vscode.loaded = true;
  require.cache.vscode = vscode;
  try {
    const extension = require(bundle);
    assert.deepStrictEqual([...asked], ['vscode']);
    assert.strictEqual(typeof extension.activate, 'function');
    assert.strictEqual(typeof extension.deactivate, 'function');
  } finally {
    Module._resolveFilename = resolve;
  }
});
