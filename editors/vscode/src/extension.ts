// VS Code client for the platesd language server (`platesd lsp`).
//
// The extension is deliberately thin: everything about the language —
// diagnostics, hover, navigation, completion, inlay hints, code actions,
// formatting, writing artefacts — lives in the server. This file only starts
// the server from the settings, keeps it in step with them, and adds the two
// commands of the palette.

import * as fs from 'node:fs';
import * as os from 'node:os';
import * as path from 'node:path';
import * as vscode from 'vscode';
import {
  DidChangeConfigurationNotification,
  ExecuteCommandRequest,
  LanguageClient,
  LanguageClientOptions,
  ServerOptions,
  State,
} from 'vscode-languageclient/node';

/** Client id: also the prefix of the `platesd.trace.server` setting that vscode-languageclient reads. */
const CLIENT_ID = 'platesd';
const CLIENT_NAME = 'platesd';

/** When the server writes artefacts; mirrors the `platesd.artefacts` enum in package.json. */
type Artefacts = 'onSave' | 'onType' | 'never';

/**
 * Server commands that the extension registers itself because it supplies
 * their arguments (the active document). vscode-languageclient registers
 * every command the server lists in `executeCommandProvider` as a VS Code
 * command, and a second registration of the same id throws, so these are
 * filtered out of what the client registers.
 */
const CLIENT_OWNED_COMMANDS = new Set(['platesd.build']);

let client: LanguageClient | undefined;
let outputChannel: vscode.OutputChannel | undefined;
/** Serialises start/stop so that quick setting changes never overlap two servers. */
let lifecycle: Promise<void> = Promise.resolve();

export function activate(context: vscode.ExtensionContext): void {
  // One channel for the whole session: a client per restart would otherwise
  // leave a new "platesd" entry in the output list each time.
  outputChannel = vscode.window.createOutputChannel(CLIENT_NAME);
  context.subscriptions.push(outputChannel);

  context.subscriptions.push(
    vscode.commands.registerCommand('platesd.restartServer', () => enqueue(restart)),
    vscode.commands.registerCommand('platesd.build', (uri?: unknown) => build(uri)),
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration('platesd.server')) {
        void enqueue(restart);
      } else if (event.affectsConfiguration('platesd.artefacts')) {
        void notifyArtefacts();
      }
    }),
    // Trust granted later: the workspace's own server settings now apply.
    vscode.workspace.onDidGrantWorkspaceTrust(() => enqueue(restart)),
  );

  void enqueue(start);
}

export function deactivate(): Thenable<void> {
  return enqueue(stop);
}

function enqueue(step: () => Promise<void>): Promise<void> {
  lifecycle = lifecycle.then(step, step);
  return lifecycle;
}

async function restart(): Promise<void> {
  await stop();
  await start();
}

async function start(): Promise<void> {
  const config = vscode.workspace.getConfiguration('platesd');
  const configured = config.get<string>('server.path', 'platesd');
  const args = config.get<string[]>('server.args', ['lsp']);
  const command = resolveCommand(configured);
  if (command === undefined) {
    void vscode.window
      .showErrorMessage(
        `platesd: cannot find the language server \`${configured}\`. Install it with \`cargo install --path .\` ` +
          'from the platesd repository, or set `platesd.server.path` (for instance to target/release/platesd).',
        'Open Settings',
      )
      .then((choice) => {
        if (choice === 'Open Settings') {
          void vscode.commands.executeCommand('workbench.action.openSettings', 'platesd.server');
        }
      });
    return;
  }

  // No `transport`: with `TransportKind.stdio` the client would append
  // `--stdio` to the arguments, which `platesd lsp` does not take.
  const serverOptions: ServerOptions = {
    command,
    args,
    options: { cwd: firstWorkspaceFolder() },
  };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [{ language: 'plates' }],
    initializationOptions: { artefacts: artefactsSetting() },
    outputChannel,
  };

  const next = new LanguageClient(CLIENT_ID, CLIENT_NAME, serverOptions, clientOptions);
  keepClientOwnedCommands(next);
  client = next;
  try {
    await next.start();
    outputChannel?.appendLine(`[platesd] started ${command} ${args.join(' ')}`);
  } catch {
    // vscode-languageclient has already shown and logged the error.
    client = undefined;
  }
}

async function stop(): Promise<void> {
  const current = client;
  client = undefined;
  if (current === undefined) {
    return;
  }
  try {
    // Also stops a client whose server crashed for good; a client that never
    // got running has nothing to stop, and dispose says so by throwing.
    await current.dispose();
  } catch (error) {
    outputChannel?.appendLine(`[platesd] stopping the server: ${String(error)}`);
  }
}

/** Sends a changed `platesd.artefacts` to the running server, which applies it without a restart. */
async function notifyArtefacts(): Promise<void> {
  if (client === undefined || client.state !== State.Running) {
    return; // The next start passes it in the initialization options.
  }
  await client.sendNotification(DidChangeConfigurationNotification.type, {
    settings: { platesd: { artefacts: artefactsSetting() } },
  });
}

/**
 * `platesd: Build Artefacts`: asks the server to build the model of a `.plates`
 * document — the one given (from a code lens or a code action), else the
 * active editor's — and shows its answer.
 */
async function build(arg?: unknown): Promise<void> {
  const uri = arg instanceof vscode.Uri ? arg : typeof arg === 'string' ? vscode.Uri.parse(arg) : activePlatesUri();
  if (uri === undefined) {
    void vscode.window.showWarningMessage('platesd: open a .plates file to build its artefacts.');
    return;
  }
  const current = client;
  if (current === undefined || current.state !== State.Running) {
    void vscode.window.showErrorMessage('platesd: the language server is not running (see the "platesd" output).');
    return;
  }
  try {
    const result: unknown = await vscode.window.withProgress(
      { location: vscode.ProgressLocation.Window, title: `platesd: building ${path.basename(uri.fsPath)}` },
      () =>
        current.sendRequest(ExecuteCommandRequest.type, {
          command: 'platesd.build',
          arguments: [current.code2ProtocolConverter.asUri(uri)],
        }),
    );
    showBuildResult(result);
  } catch (error) {
    void vscode.window.showErrorMessage(`platesd: build failed: ${errorMessage(error)}`);
  }
}

/**
 * The server answers with a message string, or an object with `message` and
 * optionally `ok: false` when the model has errors (nothing written).
 */
function showBuildResult(result: unknown): void {
  if (typeof result === 'string' && result.length > 0) {
    void vscode.window.showInformationMessage(result);
    return;
  }
  if (result !== null && typeof result === 'object') {
    const { message, ok } = result as { message?: unknown; ok?: unknown };
    if (typeof message === 'string' && message.length > 0) {
      if (ok === false) {
        void vscode.window.showWarningMessage(message);
      } else {
        void vscode.window.showInformationMessage(message);
      }
      return;
    }
  }
  void vscode.window.showInformationMessage('platesd: build finished.');
}

function activePlatesUri(): vscode.Uri | undefined {
  const document = vscode.window.activeTextEditor?.document;
  return document?.languageId === 'plates' ? document.uri : undefined;
}

function artefactsSetting(): Artefacts {
  const value = vscode.workspace.getConfiguration('platesd').get<string>('artefacts', 'onSave');
  return value === 'onType' || value === 'never' ? value : 'onSave';
}

function keepClientOwnedCommands(languageClient: LanguageClient): void {
  const feature = languageClient.getFeature(ExecuteCommandRequest.method);
  const register = feature.register.bind(feature);
  feature.register = (data) =>
    register({
      ...data,
      registerOptions: {
        ...data.registerOptions,
        commands: data.registerOptions.commands.filter((name) => !CLIENT_OWNED_COMMANDS.has(name)),
      },
    });
}

function firstWorkspaceFolder(): string | undefined {
  return vscode.workspace.workspaceFolders?.[0]?.uri.fsPath;
}

/**
 * The program to spawn, or undefined when it does not exist. Checked here so
 * that a missing server gives one message that names the setting, rather than
 * a spawn error from deep inside the client.
 */
function resolveCommand(configured: string): string | undefined {
  let command = configured.trim() || 'platesd';
  const folder = firstWorkspaceFolder();
  if (folder !== undefined) {
    command = command.replace(/\$\{workspaceFolder\}/g, folder);
  }
  if (command === '~' || command.startsWith('~/')) {
    command = path.join(os.homedir(), command.slice(1));
  }
  const hasDirectory = command.includes('/') || (process.platform === 'win32' && command.includes('\\'));
  if (hasDirectory) {
    if (!path.isAbsolute(command) && folder !== undefined) {
      command = path.join(folder, command);
    }
    return findExecutable([command]);
  }
  const directories = (process.env.PATH ?? '').split(path.delimiter).filter((dir) => dir.length > 0);
  if (directories.length === 0) {
    return command; // No PATH to search: let spawn look it up (and report a failure).
  }
  return findExecutable(directories.map((dir) => path.join(dir, command)));
}

function findExecutable(candidates: string[]): string | undefined {
  const suffixes =
    process.platform === 'win32' ? ['', ...(process.env.PATHEXT ?? '.EXE;.CMD;.BAT').split(';')] : [''];
  for (const candidate of candidates) {
    for (const suffix of suffixes) {
      const file = candidate + suffix;
      try {
        if (fs.statSync(file).isFile()) {
          fs.accessSync(file, fs.constants.X_OK);
          return file;
        }
      } catch {
        // Not here (or not executable): try the next candidate.
      }
    }
  }
  return undefined;
}

function errorMessage(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}
