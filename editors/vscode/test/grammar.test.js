// Checks the TextMate grammar without VS Code: the JSON is valid, every regex
// compiles, and a small tokenizer that follows TextMate's rules (earliest
// match wins, ties go to the first pattern, a rule's end before its inner
// patterns) gives the expected scopes for every keyword, contact type, joint
// and form of the language, for numbers with units, plate references, strings
// and comments, and for the repository's example models.
//
// The grammar keeps to regex syntax that Oniguruma (VS Code) and JavaScript
// read the same way, which is what makes this test meaningful.
//
// Run: npm test  (plain node:test, no dependencies)

'use strict';

const test = require('node:test');
const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');

const root = path.join(__dirname, '..');
const repoRoot = path.join(root, '..', '..');
const grammarPath = path.join(root, 'syntaxes', 'plates.tmLanguage.json');

// The lists of the language contract (LANGUAGE.md, "Lexical rules" and
// "Contact types and joints"). When the repository's docs/language.md is
// present, a test below checks that it still lists the same words.
const KEYWORDS = [
  'units', 'tolerance', 'import', 'as', 'plate', 'module', 'sequence', 'joints',
  'contact', 'none', 'default', 'insertion', 'machine', 'robot', 'output',
];
const CONTACT_TYPES = ['face_to_face', 'side_to_face', 'edgewise', 'side_to_side', 'intersecting'];
const JOINTS = ['dowel', 'tenon', 'dovetail', 'finger', 'halflap'];
const FORMS = ['extrude', 'loft', 'cone', 'direction'];

// The first example of LANGUAGE.md, verbatim.
const CONTRACT_EXAMPLE = `// A six-plate box, one plate given inline.
units mm;
tolerance(distance: 0.1mm, angle: 0.5deg);

import "box.xml" as box;               // plates box.0 … box.4

plate lid = extrude(
    outline: [(0, 0, 400), (500, 0, 400), (500, 400, 400), (0, 400, 400)],
    thickness: 20,
);

module walls = [box.1, box.2, box.3, box.4];
sequence [box.0, walls, lid];

joints {
    edgewise:     dovetail(count: 3, width: 40, spread: 15deg);
    side_to_side: finger(count: 4, width: 30);
    side_to_face: tenon(count: 2, width: 50, spacing: 100);
}

contact(box.1, box.2): tenon(count: 1, width: 80);
contact(box.3, box.4): none;
contact(lid, box.2): default insertion cone((0, 0, -1), 30deg);

machine router(post: linuxcnc, axes: 5, tool: 12mm, notch: tbone);
robot arm(model: abb_irb6400, stack: (1500, -1200, 0), approach: 100mm);
`;

const grammar = JSON.parse(fs.readFileSync(grammarPath, 'utf8'));

// ---------------------------------------------------------------------------
// A minimal TextMate tokenizer: `match`, `begin`/`end`, `captures`,
// `beginCaptures`/`endCaptures`, `patterns`, `include` of `#name` and `$self`.

function compile(source) {
  // `d`: capture indices, to scope each group like TextMate does.
  return new RegExp(source, 'gd');
}

function flatten(patterns, seen = new Set()) {
  const rules = [];
  for (const pattern of patterns ?? []) {
    if (pattern.include !== undefined) {
      const target = pattern.include === '$self' ? grammar : grammar.repository[pattern.include.slice(1)];
      assert.ok(target, `unknown include ${pattern.include}`);
      if (target.match !== undefined || target.begin !== undefined) {
        rules.push(target);
      } else if (!seen.has(target)) {
        seen.add(target);
        rules.push(...flatten(target.patterns, seen));
        seen.delete(target);
      }
    } else if (pattern.match !== undefined || pattern.begin !== undefined) {
      rules.push(pattern);
    } else {
      rules.push(...flatten(pattern.patterns, seen));
    }
  }
  return rules;
}

const compiled = new Map();
function regexOf(rule, key) {
  const id = `${key}\u0000${rule[key]}`;
  if (!compiled.has(id)) compiled.set(id, compile(rule[key]));
  return compiled.get(id);
}

function execAt(regex, line, pos) {
  regex.lastIndex = pos;
  return regex.exec(line);
}

function applyCaptures(scopes, match, captures, base) {
  if (!captures) return;
  for (const [group, capture] of Object.entries(captures)) {
    const span = match.indices[Number(group)];
    if (!span || !capture.name) continue;
    for (let i = span[0]; i < span[1]; i++) scopes[i] = [...(scopes[i] ?? base), ...capture.name.split(' ')];
  }
}

/** Tokenizes `text`; returns, per line, an array with the scope list of every character. */
function tokenize(text) {
  const top = { rules: flatten(grammar.patterns), scopes: [grammar.scopeName] };
  const stack = [top];
  const result = [];
  for (const line of text.split('\n')) {
    const scopes = new Array(line.length);
    let pos = 0;
    for (;;) {
      const frame = stack[stack.length - 1];
      let best;
      if (frame.end !== undefined) {
        const m = execAt(frame.end, line, pos);
        if (m) best = { m, kind: 'end' };
      }
      for (const rule of frame.rules) {
        const m = execAt(regexOf(rule, rule.match !== undefined ? 'match' : 'begin'), line, pos);
        if (m && (best === undefined || m.index < best.m.index)) best = { m, kind: 'rule', rule };
      }
      const stop = best === undefined ? line.length : best.m.index;
      for (let i = pos; i < stop; i++) scopes[i] = frame.scopes;
      if (best === undefined) break;
      const { m } = best;
      const from = m.index;
      const to = m.index + m[0].length;
      if (best.kind === 'end') {
        for (let i = from; i < to; i++) scopes[i] = frame.scopes;
        applyCaptures(scopes, m, frame.rule.endCaptures ?? frame.rule.captures, frame.scopes);
        stack.pop();
      } else if (best.rule.match !== undefined) {
        const base = best.rule.name ? [...frame.scopes, ...best.rule.name.split(' ')] : frame.scopes;
        for (let i = from; i < to; i++) scopes[i] = base;
        applyCaptures(scopes, m, best.rule.captures, base);
      } else {
        const rule = best.rule;
        const base = rule.name ? [...frame.scopes, ...rule.name.split(' ')] : frame.scopes;
        for (let i = from; i < to; i++) scopes[i] = base;
        applyCaptures(scopes, m, rule.beginCaptures ?? rule.captures, base);
        stack.push({ rule, rules: flatten(rule.patterns), end: compile(rule.end), scopes: base });
      }
      if (to > pos) {
        pos = to;
      } else if (best.kind === 'rule' && best.rule.begin === undefined) {
        // An empty match that opens nothing: step over one character.
        if (pos < line.length) scopes[pos] = frame.scopes;
        pos += 1;
      }
      if (pos > line.length || (pos === line.length && stack[stack.length - 1].end === undefined)) break;
    }
    result.push(scopes);
  }
  return result;
}

/** The scopes of `needle` (its `occurrence`-th appearance) in a one-line `text`; all its characters must agree. */
function scopesOf(text, needle, occurrence = 0) {
  const lines = text.split('\n');
  const tokens = tokenize(text);
  let seen = 0;
  for (let l = 0; l < lines.length; l++) {
    let at = lines[l].indexOf(needle);
    while (at !== -1) {
      if (seen++ === occurrence) {
        const first = tokens[l][at].join(' ');
        for (let i = at; i < at + needle.length; i++) {
          assert.equal(tokens[l][i].join(' '), first, `\`${needle}\` in \`${lines[l]}\` is split between scopes`);
        }
        return tokens[l][at];
      }
      at = lines[l].indexOf(needle, at + 1);
    }
  }
  throw new Error(`\`${needle}\` not found in ${JSON.stringify(text)}`);
}

function hasScope(scopes, prefix) {
  return scopes.some((scope) => scope === prefix || scope.startsWith(`${prefix}.`));
}

function assertScope(text, needle, prefix, occurrence = 0) {
  const scopes = scopesOf(text, needle, occurrence);
  assert.ok(hasScope(scopes, prefix), `\`${needle}\` in \`${text}\` has scopes [${scopes.join(', ')}], expected ${prefix}`);
}

function assertNoScope(text, needle, prefix, occurrence = 0) {
  const scopes = scopesOf(text, needle, occurrence);
  assert.ok(!hasScope(scopes, prefix), `\`${needle}\` in \`${text}\` unexpectedly has ${prefix}: [${scopes.join(', ')}]`);
}

/** Every character of `needle` carries a scope under `prefix` (for meta scopes over several tokens). */
function assertScopeThroughout(text, needle, prefix, occurrence = 0) {
  const lines = text.split('\n');
  const tokens = tokenize(text);
  let seen = 0;
  for (let l = 0; l < lines.length; l++) {
    for (let at = lines[l].indexOf(needle); at !== -1; at = lines[l].indexOf(needle, at + 1)) {
      if (seen++ !== occurrence) continue;
      for (let i = at; i < at + needle.length; i++) {
        assert.ok(hasScope(tokens[l][i], prefix), `\`${needle}\` in \`${lines[l]}\`: column ${i} lacks ${prefix}`);
      }
      return;
    }
  }
  throw new Error(`\`${needle}\` not found in ${JSON.stringify(text)}`);
}

function allScopes(text) {
  return tokenize(text).flat().flat();
}

// ---------------------------------------------------------------------------

test('the grammar is valid JSON and matches package.json', () => {
  const manifest = JSON.parse(fs.readFileSync(path.join(root, 'package.json'), 'utf8'));
  assert.equal(grammar.scopeName, 'source.plates');
  const contributed = manifest.contributes.grammars.find((g) => g.scopeName === 'source.plates');
  assert.ok(contributed, 'package.json contributes source.plates');
  assert.equal(path.normalize(contributed.path), path.normalize('./syntaxes/plates.tmLanguage.json'));
  assert.equal(contributed.language, 'plates');
  const language = manifest.contributes.languages.find((l) => l.id === 'plates');
  assert.deepEqual(language.extensions, ['.plates']);
  JSON.parse(fs.readFileSync(path.join(root, language.configuration), 'utf8'));
});

test('every regex compiles and every include resolves', () => {
  let count = 0;
  const visit = (node) => {
    if (Array.isArray(node)) return node.forEach(visit);
    if (node === null || typeof node !== 'object') return;
    for (const key of ['match', 'begin', 'end']) {
      if (typeof node[key] === 'string') {
        assert.doesNotThrow(() => compile(node[key]), `${key}: ${node[key]}`);
        count++;
      }
    }
    if (typeof node.include === 'string' && node.include.startsWith('#')) {
      assert.ok(grammar.repository[node.include.slice(1)], `include ${node.include}`);
    }
    Object.values(node).forEach(visit);
  };
  visit(grammar);
  assert.ok(count > 20, `only ${count} regexes`);
});

test('docs/language.md lists the same keywords, contact types and joints', (t) => {
  const docs = path.join(repoRoot, 'docs', 'language.md');
  if (!fs.existsSync(docs)) return t.skip('docs/language.md not found (extension outside the platesd repository)');
  const text = fs.readFileSync(docs, 'utf8');
  const reserved = /Reserved keywords:([^.]*)\./.exec(text);
  assert.ok(reserved, 'docs/language.md has a "Reserved keywords:" sentence');
  const documented = [...reserved[1].matchAll(/`([a-z_]+)`/g)].map((m) => m[1]);
  assert.deepEqual([...documented].sort(), [...KEYWORDS].sort());
  // Rows `| `face_to_face` | … | `dowel` |` of the contact type table.
  const rows = [...text.matchAll(/^\| `([a-z_]+)` \|[^|\n]*\| `([a-z]+)` \|$/gm)];
  assert.deepEqual(rows.map((m) => m[1]).sort(), [...CONTACT_TYPES].sort());
  assert.deepEqual(rows.map((m) => m[2]).sort(), [...JOINTS].sort());
});

test('every keyword is matched by a keyword pattern', () => {
  const category = {
    import: 'keyword.control.import', as: 'keyword.control.import',
    plate: 'storage.type', module: 'storage.type', machine: 'storage.type', robot: 'storage.type',
    none: 'constant.language', default: 'constant.language',
  };
  for (const keyword of KEYWORDS) {
    const expected = category[keyword] ?? 'keyword.other';
    assertScope(keyword, keyword, expected);
    assertScope(`x ${keyword} y`, keyword, expected);
  }
  // In statements.
  assertScope('units cm;', 'units', 'keyword.other');
  assertScope('units cm;', 'cm', 'constant.language.unit');
  assertScope('tolerance(distance: 0.1mm);', 'tolerance', 'keyword.other');
  assertScope('import "a.obj" as shell;', 'import', 'keyword.control.import');
  assertScope('import "a.obj" as shell;', 'as', 'keyword.control.import');
  assertScope('import "a.obj" as shell;', 'shell', 'entity.name.import');
  assertScope('plate lid = box.5;', 'plate', 'storage.type');
  assertScope('plate lid = box.5;', 'lid', 'entity.name.plate');
  assertScope('module walls = [a, b];', 'module', 'storage.type');
  assertScope('module walls = [a, b];', 'walls', 'entity.name.module');
  assertScope('sequence [a, walls];', 'sequence', 'keyword.other');
  assertScope('joints {', 'joints', 'keyword.other');
  assertScope('contact(a, b): none;', 'contact', 'keyword.other');
  assertScope('contact(a, b): none;', 'none', 'constant.language');
  assertScope('contact(a, b): default insertion cone((0, 0, -1), 30deg);', 'default', 'constant.language');
  assertScope('contact(a, b): default insertion cone((0, 0, -1), 30deg);', 'insertion', 'keyword.other');
  assertScope('machine router(post: linuxcnc);', 'machine', 'storage.type');
  assertScope('machine router(post: linuxcnc);', 'router', 'entity.name.machine');
  assertScope('robot arm(speed: 250);', 'robot', 'storage.type');
  assertScope('robot arm(speed: 250);', 'arm', 'entity.name.robot');
  assertScope('output "build";', 'output', 'keyword.other');
});

test('a keyword used as an argument key or a plate id is not a keyword', () => {
  assertScope('import "a.obj" as a(units: m);', 'units', 'variable.parameter');
  assertNoScope('import "a.obj" as a(units: m);', 'units', 'keyword');
  assertScope('plate lid = box.plate;', 'plate', 'variable.other.property', 1);
  assertNoScope('plate lid = box.plate;', 'plate', 'storage', 1);
});

test('contact types, joints and forms', () => {
  for (const type of CONTACT_TYPES) {
    assertScope(type, type, 'support.type.contact');
    assertScope(`    ${type}: dowel(count: 2);`, type, 'support.type.contact');
  }
  for (const joint of JOINTS) {
    assertScope(joint, joint, 'support.function.joint');
    assertScope(`contact(a, b): ${joint}(clearance: 0.2mm);`, joint, 'support.function.joint');
    assertScope(`contact(a, b): ${joint};`, joint, 'support.function.joint');
  }
  for (const form of FORMS) {
    assertScope(form, form, 'support.function.form');
  }
  assertScope('plate a = loft(top: [], bottom: []);', 'loft', 'support.function.form');
  assertScope('contact(a, b): default insertion direction((0, 0, 1));', 'direction', 'support.function.form');
  assertScope('  count: 3,', 'count', 'variable.parameter');
});

test('numbers and units', () => {
  for (const number of ['12', '-0.5', '1e3', '2.5E-2', '.5', '0']) {
    assertScope(`x(a: ${number});`, number, 'constant.numeric');
  }
  const withUnits = [
    ['0.1mm', '0.1', 'mm'], ['20cm', '20', 'cm'], ['2.4m', '2.4', 'm'],
    ['30deg', '30', 'deg'], ['0.5rad', '0.5', 'rad'], ['-1e3mm', '-1e3', 'mm'],
  ];
  for (const [text, number, unit] of withUnits) {
    const line = `x(a: ${text});`;
    assertScope(line, number, 'constant.numeric');
    assertScope(line, unit, 'keyword.other.unit');
  }
  assertScope('x(a: 12in);', 'in', 'invalid.illegal.unit');
  assertScope('x(a: 5mmm);', 'mmm', 'invalid.illegal.unit');
  // Digits inside names are not numbers.
  for (const name of ['web_1', 'f3', 'a-2', 'box_10']) {
    assertNoScope(`sequence [${name}];`, name, 'constant.numeric');
  }
});

test('plate references', () => {
  const line = 'sequence [box.0, box.12, box.*, box.lid, box."plate 7", web_1];';
  assertScope(line, 'box', 'variable.other.import');
  assertScope(line, '.', 'punctuation.accessor');
  assertScope(line, '0', 'constant.numeric.integer.index');
  assertScope(line, '12', 'constant.numeric.integer.index');
  assertScope(line, '*', 'constant.language.wildcard');
  assertScope(line, 'lid', 'variable.other.property');
  assertScope(line, '"plate 7"', 'string.quoted.double');
  assertScopeThroughout(line, 'box.*', 'meta.reference.plate');
  assertScopeThroughout('contact(box.1, box.2): tenon(count: 1);', 'box.2', 'meta.reference.plate');
  assertScope('contact(box.1, box.2): tenon(count: 1);', 'tenon', 'support.function.joint');
});

test('names are never split by other patterns', () => {
  for (const name of ['my-tenon', 'cone2', 'units_x', 'plate-1', 'none_left', 'default-joint']) {
    const line = `sequence [${name}];`;
    const scopes = scopesOf(line, name);
    assert.deepEqual(scopes, ['source.plates'], `\`${name}\` got [${scopes.join(', ')}]`);
  }
});

test('strings and escapes', () => {
  const line = 'import "dir \\"a\\" \\\\ b.xml" as a; // tail';
  assertScope(line, 'dir ', 'string.quoted.double');
  assertScope(line, '\\"', 'constant.character.escape');
  assertScope(line, '\\\\', 'constant.character.escape');
  assertScope(line, 'as', 'keyword.control.import');
  assertScope(line, 'tail', 'comment.line.double-slash');
  assertScope('output "a\\nb";', '\\n', 'invalid.illegal.escape');
  // A string does not run past its line.
  assertScope('output "unterminated\nunits mm;', 'units', 'keyword.other');
  // Comment markers inside a string are text.
  assertNoScope('output "a // b /* c";', '// b', 'comment');
});

test('comments', () => {
  assertScope('units mm; // a comment with units and 12mm', 'units and 12mm', 'comment.line.double-slash');
  assertScope('units /* inline */ mm;', 'inline', 'comment.block');
  assertNoScope('units /* inline */ mm;', 'mm', 'comment');
  const block = '/* a block\n   plate x = y;\n   still comment */ plate z = w;';
  assertScope(block, 'plate x = y;', 'comment.block');
  assertScope(block, 'still comment', 'comment.block');
  assertScope(block, 'z', 'entity.name.plate');
  // Not nested: the first `*/` closes the comment.
  assertScope('/* a /* b */ units mm;', 'units', 'keyword.other');
  // A `//` inside a block comment does not hide its end.
  assertScope('/* a // b */ units mm;', 'units', 'keyword.other');
});

test('the contract example tokenizes without invalid tokens', () => {
  const scopes = allScopes(CONTRACT_EXAMPLE);
  assert.ok(!scopes.some((s) => s.startsWith('invalid.')), 'no invalid scope');
  assertScope(CONTRACT_EXAMPLE, 'edgewise', 'support.type.contact');
  assertScope(CONTRACT_EXAMPLE, 'dovetail', 'support.function.joint');
  assertScope(CONTRACT_EXAMPLE, '15', 'constant.numeric');
  assertScopeThroughout(CONTRACT_EXAMPLE, 'box.0', 'meta.reference.plate', 1);
  assertScope(CONTRACT_EXAMPLE, 'plates box.0 … box.4', 'comment.line.double-slash');
  assertScope(CONTRACT_EXAMPLE, 'notch', 'variable.parameter');
});

test('the repository examples tokenize without invalid tokens', (t) => {
  const examples = path.join(repoRoot, 'examples');
  if (!fs.existsSync(examples)) return t.skip('examples/ not found (extension outside the platesd repository)');
  const files = fs
    .readdirSync(examples, { recursive: true })
    .filter((name) => String(name).endsWith('.plates'))
    .map((name) => path.join(examples, String(name)));
  assert.ok(files.length > 0);
  for (const file of files) {
    const scopes = allScopes(fs.readFileSync(file, 'utf8'));
    assert.ok(!scopes.some((s) => s.startsWith('invalid.')), `${path.relative(repoRoot, file)}: invalid scope`);
  }
});
