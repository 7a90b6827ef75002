//! The protocol's entry points: thin. Notifications become [`Message`]s for
//! the session; read-only requests get an [`Analysis`] from it and run their
//! handler on the blocking pool (see the module doc of `lsp`).

use std::future::Future;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use serde_json::Value;
use tower_lsp_server::jsonrpc::{Error, ErrorCode, Result};
use tower_lsp_server::ls_types::*;
use tower_lsp_server::{Client, LanguageServer};

use crate::ide::{
    actions, completion, formatting, hover, inlay, navigation, rename, signature, tokens,
};
use crate::lsp::analysis::Analysis;
use crate::lsp::convert::{self, Encoding, uri_to_path};
use crate::lsp::settings::{self, Artefacts};
use crate::lsp::state::{self, Handle, Message};

/// The command that builds a document's artefacts.
pub const BUILD_COMMAND: &str = "platesd.build";

/// LSP's `RequestFailed`: a valid request the server declines, with the
/// reason in the message.
const REQUEST_FAILED: i64 = -32803;

/// The files whose changes matter: sources and the geometry formats.
const WATCHED: &str = "**/*.{xml,obj,json,plates}";

/// The language server.
#[derive(Debug)]
pub struct Server {
    client: Client,
    session: Handle,
    /// Whether the client lets us register file watchers.
    dynamic_watch: AtomicBool,
    /// Set by `shutdown`: an `exit` after it is a clean exit.
    shut_down: Arc<AtomicBool>,
    /// A problem with the initialization options, shown once initialized.
    startup_warning: Mutex<Option<String>>,
}

impl Server {
    /// A server that talks to `client`; `shut_down` is set when the client
    /// asks it to shut down.
    pub fn new(client: Client, shut_down: Arc<AtomicBool>) -> Server {
        let session = state::spawn(client.clone());
        Server {
            client,
            session,
            dynamic_watch: AtomicBool::new(false),
            shut_down,
            startup_warning: Mutex::new(None),
        }
    }

    /// Runs `f` on a snapshot of `uri`, on the blocking pool: reading a
    /// large model must not hold up the protocol, and a panic in a handler
    /// becomes an error answer instead of a dead server.
    async fn read<T, F>(&self, uri: Uri, what: &'static str, f: F) -> Result<Option<T>>
    where
        T: Send + 'static,
        F: FnOnce(Analysis) -> Option<T> + Send + 'static,
    {
        self.read_solved(uri, false, what, f).await
    }

    /// [`Server::read`], on a snapshot whose latest solve is of the current
    /// revision when `fresh`: the answer waits for the solve.
    async fn read_solved<T, F>(
        &self,
        uri: Uri,
        fresh: bool,
        what: &'static str,
        f: F,
    ) -> Result<Option<T>>
    where
        T: Send + 'static,
        F: FnOnce(Analysis) -> Option<T> + Send + 'static,
    {
        let Some(analysis) = self.session.analysis(uri, fresh).await else {
            return Ok(None);
        };
        match tokio::task::spawn_blocking(move || f(analysis)).await {
            Ok(answer) => Ok(answer),
            Err(e) => {
                let message = format!("{what} failed: {e}");
                eprintln!("platesd lsp: {message}");
                self.client.log_message(MessageType::ERROR, &message).await;
                Err(Error {
                    code: ErrorCode::InternalError,
                    message: message.into(),
                    data: None,
                })
            }
        }
    }

    /// [`Server::read_solved`] for a handler that may refuse: its message
    /// becomes the error answer the editor shows (LSP's RequestFailed).
    async fn read_or_refuse<T, F>(
        &self,
        uri: Uri,
        fresh: bool,
        what: &'static str,
        f: F,
    ) -> Result<Option<T>>
    where
        T: Send + 'static,
        F: FnOnce(Analysis) -> std::result::Result<T, String> + Send + 'static,
    {
        match self.read_solved(uri, fresh, what, |a| Some(f(a))).await? {
            None => Ok(None),
            Some(Ok(answer)) => Ok(Some(answer)),
            Some(Err(message)) => Err(Error {
                code: ErrorCode::ServerError(REQUEST_FAILED),
                message: message.into(),
                data: None,
            }),
        }
    }

    fn send(&self, message: Message) -> impl Future<Output = ()> + Send + use<> {
        // Sent synchronously, on the handler's first poll: the transport
        // polls new handlers in the order their messages arrived, so the
        // session sees the client's notifications in order (an edit never
        // overtakes the one before it).
        self.session.send(message);
        std::future::ready(())
    }
}

fn capabilities(encoding: Encoding) -> ServerCapabilities {
    ServerCapabilities {
        position_encoding: Some(encoding.kind()),
        text_document_sync: Some(TextDocumentSyncCapability::Options(
            TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(TextDocumentSyncKind::INCREMENTAL),
                save: Some(TextDocumentSyncSaveOptions::SaveOptions(SaveOptions {
                    include_text: Some(false),
                })),
                ..TextDocumentSyncOptions::default()
            },
        )),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        rename_provider: Some(OneOf::Right(RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: WorkDoneProgressOptions::default(),
        })),
        document_symbol_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(["(", ",", "[", ".", ":"].map(String::from).to_vec()),
            ..CompletionOptions::default()
        }),
        inlay_hint_provider: Some(OneOf::Left(true)),
        semantic_tokens_provider: Some(
            SemanticTokensOptions {
                legend: convert::legend(),
                full: Some(SemanticTokensFullOptions::Bool(true)),
                range: None,
                work_done_progress_options: WorkDoneProgressOptions::default(),
            }
            .into(),
        ),
        signature_help_provider: Some(SignatureHelpOptions {
            trigger_characters: Some(["(", ","].map(String::from).to_vec()),
            retrigger_characters: Some(vec![":".to_string()]),
            work_done_progress_options: WorkDoneProgressOptions::default(),
        }),
        document_link_provider: Some(DocumentLinkOptions {
            resolve_provider: Some(false),
            work_done_progress_options: WorkDoneProgressOptions::default(),
        }),
        document_formatting_provider: Some(OneOf::Left(true)),
        code_action_provider: Some(CodeActionProviderCapability::Options(CodeActionOptions {
            code_action_kinds: Some(vec![CodeActionKind::QUICKFIX]),
            ..CodeActionOptions::default()
        })),
        execute_command_provider: Some(ExecuteCommandOptions {
            commands: vec![BUILD_COMMAND.to_string()],
            ..ExecuteCommandOptions::default()
        }),
        ..ServerCapabilities::default()
    }
}

impl LanguageServer for Server {
    async fn initialize(&self, params: InitializeParams) -> Result<InitializeResult> {
        let caps = &params.capabilities;
        let encoding = Encoding::negotiate(
            caps.general
                .as_ref()
                .and_then(|g| g.position_encodings.as_deref()),
        );
        let workspace = caps.workspace.as_ref();
        let dynamic_watch = workspace
            .and_then(|w| w.did_change_watched_files.as_ref())
            .and_then(|w| w.dynamic_registration)
            .unwrap_or(false);
        self.dynamic_watch.store(dynamic_watch, Ordering::Relaxed);
        let inlay_refresh = workspace
            .and_then(|w| w.inlay_hint.as_ref())
            .and_then(|i| i.refresh_support)
            .unwrap_or(false);
        // A bad option must not keep the server from starting: the default
        // applies, and the user is told once the client can be told.
        let options = params.initialization_options.as_ref();
        let artefacts = match settings::from_initialization(options) {
            Ok(mode) => mode.unwrap_or_default(),
            Err(message) => {
                *self
                    .startup_warning
                    .lock()
                    .unwrap_or_else(|p| p.into_inner()) = Some(message);
                Artefacts::default()
            }
        };
        self.session.send(Message::Initialize {
            encoding,
            artefacts,
            inlay_refresh,
        });
        Ok(InitializeResult {
            capabilities: capabilities(encoding),
            server_info: Some(ServerInfo {
                name: "platesd".into(),
                version: Some(env!("CARGO_PKG_VERSION").into()),
            }),
            offset_encoding: None,
        })
    }

    async fn initialized(&self, _: InitializedParams) {
        let warning = self
            .startup_warning
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take();
        if let Some(message) = warning {
            self.client
                .show_message(
                    MessageType::WARNING,
                    format!("platesd: {message}; artefacts are written on save"),
                )
                .await;
        }
        if !self.dynamic_watch.load(Ordering::Relaxed) {
            return;
        }
        let options = DidChangeWatchedFilesRegistrationOptions {
            watchers: vec![FileSystemWatcher {
                glob_pattern: GlobPattern::String(WATCHED.into()),
                kind: None,
            }],
        };
        let registration = Registration {
            id: "platesd-watched-files".into(),
            method: "workspace/didChangeWatchedFiles".into(),
            register_options: serde_json::to_value(options).ok(),
        };
        if let Err(e) = self.client.register_capability(vec![registration]).await {
            self.client
                .log_message(
                    MessageType::WARNING,
                    format!("cannot watch geometry files ({e}): changes on disk are seen on the next edit"),
                )
                .await;
        }
    }

    async fn shutdown(&self) -> Result<()> {
        self.shut_down.store(true, Ordering::SeqCst);
        Ok(())
    }

    fn did_open(&self, p: DidOpenTextDocumentParams) -> impl Future<Output = ()> + Send {
        self.send(Message::Open {
            uri: p.text_document.uri,
            language: p.text_document.language_id,
            version: p.text_document.version,
            text: p.text_document.text,
        })
    }

    fn did_change(&self, p: DidChangeTextDocumentParams) -> impl Future<Output = ()> + Send {
        self.send(Message::Change {
            uri: p.text_document.uri,
            version: p.text_document.version,
            changes: p.content_changes,
        })
    }

    fn did_save(&self, p: DidSaveTextDocumentParams) -> impl Future<Output = ()> + Send {
        self.send(Message::Save {
            uri: p.text_document.uri,
        })
    }

    fn did_close(&self, p: DidCloseTextDocumentParams) -> impl Future<Output = ()> + Send {
        self.send(Message::Close {
            uri: p.text_document.uri,
        })
    }

    async fn did_change_configuration(&self, p: DidChangeConfigurationParams) {
        match settings::from_configuration(&p.settings) {
            Ok(Some(mode)) => self.session.send(Message::Artefacts(mode)),
            Ok(None) => {}
            Err(message) => {
                self.client
                    .show_message(
                        MessageType::WARNING,
                        format!("platesd: {message}; the setting is unchanged"),
                    )
                    .await;
            }
        }
    }

    fn did_change_watched_files(
        &self,
        p: DidChangeWatchedFilesParams,
    ) -> impl Future<Output = ()> + Send {
        let paths = p
            .changes
            .iter()
            .filter_map(|c| uri_to_path(&c.uri))
            .collect();
        self.send(Message::FilesChanged(paths))
    }

    async fn execute_command(&self, p: ExecuteCommandParams) -> Result<Option<LSPAny>> {
        if p.command != BUILD_COMMAND {
            return Err(Error::invalid_params(format!(
                "unknown command `{}`",
                p.command
            )));
        }
        let uri = p
            .arguments
            .first()
            .and_then(Value::as_str)
            .and_then(|s| s.parse::<Uri>().ok());
        let Some(uri) = uri else {
            return Err(Error::invalid_params(format!(
                "`{BUILD_COMMAND}` takes the document's URI as its argument"
            )));
        };
        Ok(Some(self.session.build(uri).await))
    }

    async fn hover(&self, p: HoverParams) -> Result<Option<Hover>> {
        let at = p.text_document_position_params;
        self.read(at.text_document.uri, "hover", move |a| {
            hover::hover(&a.ide(), a.offset(at.position)).map(|h| convert::hover(&a, h))
        })
        .await
    }

    async fn goto_definition(
        &self,
        p: GotoDefinitionParams,
    ) -> Result<Option<GotoDefinitionResponse>> {
        let at = p.text_document_position_params;
        self.read(at.text_document.uri, "definition", move |a| {
            navigation::definition(&a.ide(), a.offset(at.position))
                .and_then(|t| convert::definition(&a, t))
                .map(GotoDefinitionResponse::Scalar)
        })
        .await
    }

    async fn references(&self, p: ReferenceParams) -> Result<Option<Vec<Location>>> {
        let at = p.text_document_position;
        let include = p.context.include_declaration;
        self.read(at.text_document.uri, "references", move |a| {
            navigation::references(&a.ide(), a.offset(at.position), include)
                .map(|spans| convert::locations(&a, spans))
        })
        .await
    }

    async fn document_symbol(
        &self,
        p: DocumentSymbolParams,
    ) -> Result<Option<DocumentSymbolResponse>> {
        self.read(p.text_document.uri, "document symbols", |a| {
            let symbols = navigation::symbols(&a.ide());
            Some(DocumentSymbolResponse::Nested(convert::symbols(
                &a, symbols,
            )))
        })
        .await
    }

    async fn completion(&self, p: CompletionParams) -> Result<Option<CompletionResponse>> {
        let at = p.text_document_position;
        self.read(at.text_document.uri, "completion", move |a| {
            completion::completion(&a.ide(), a.offset(at.position)).map(convert::completion)
        })
        .await
    }

    async fn inlay_hint(&self, p: InlayHintParams) -> Result<Option<Vec<InlayHint>>> {
        // Hints are held until the current text is solved: mapped from the
        // previous solve they would be stale (a hint inside the identifier
        // being typed). The client is asked to refresh them after each
        // solve, so waiting loses nothing.
        let range = p.range;
        self.read_solved(p.text_document.uri, true, "inlay hints", move |a| {
            let hints = inlay::inlay_hints(&a.ide(), a.positions().span(range));
            Some(convert::inlay_hints(&a, hints))
        })
        .await
    }

    async fn formatting(&self, p: DocumentFormattingParams) -> Result<Option<Vec<TextEdit>>> {
        self.read(p.text_document.uri, "formatting", |a| {
            formatting::formatting(&a.ide()).map(|e| convert::edits(&a, e))
        })
        .await
    }

    async fn code_action(&self, p: CodeActionParams) -> Result<Option<CodeActionResponse>> {
        let range = p.range;
        self.read(p.text_document.uri, "code actions", move |a| {
            let actions = actions::code_actions(&a.ide(), a.positions().span(range));
            Some(convert::code_actions(&a, actions))
        })
        .await
    }

    async fn prepare_rename(
        &self,
        p: TextDocumentPositionParams,
    ) -> Result<Option<PrepareRenameResponse>> {
        // Fresh: a rename edits the current text, so it is computed from
        // the solve of that text (or the last good model mapped onto it).
        let at = p.position;
        self.read_or_refuse(p.text_document.uri, true, "prepare rename", move |a| {
            rename::prepare(&a.ide(), a.offset(at))
                .map(|span| PrepareRenameResponse::Range(a.range(span)))
        })
        .await
    }

    async fn rename(&self, p: RenameParams) -> Result<Option<WorkspaceEdit>> {
        let at = p.text_document_position;
        let new_name = p.new_name;
        self.read_or_refuse(at.text_document.uri, true, "rename", move |a| {
            rename::rename(&a.ide(), a.offset(at.position), &new_name)
                .map(|edits| convert::workspace_edit(&a, edits))
        })
        .await
    }

    async fn semantic_tokens_full(
        &self,
        p: SemanticTokensParams,
    ) -> Result<Option<SemanticTokensResult>> {
        self.read(p.text_document.uri, "semantic tokens", |a| {
            let tokens = tokens::semantic_tokens(&a.ide());
            Some(SemanticTokensResult::Tokens(convert::semantic_tokens(
                &a, tokens,
            )))
        })
        .await
    }

    async fn signature_help(&self, p: SignatureHelpParams) -> Result<Option<SignatureHelp>> {
        let at = p.text_document_position_params;
        self.read(at.text_document.uri, "signature help", move |a| {
            signature::signature_help(&a.ide(), a.offset(at.position)).map(convert::signature)
        })
        .await
    }

    async fn document_link(&self, p: DocumentLinkParams) -> Result<Option<Vec<DocumentLink>>> {
        self.read(p.text_document.uri, "document links", |a| {
            let links = navigation::document_links(&a.ide());
            Some(convert::links(&a, links))
        })
        .await
    }
}
