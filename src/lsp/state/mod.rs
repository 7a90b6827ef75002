//! The session: every open document, the settings and the solver, owned by
//! one task (an actor). Handlers send it [`Message`]s over a channel, in
//! the order the client sent them, so edits apply in order and no lock is
//! held across an `await`.
//!
//! Solving is debounced and versioned:
//!
//! - an edit bumps the document's revision and arms a [`DEBOUNCE`] timer;
//!   only the timer of the latest revision starts a solve, so a burst of
//!   keystrokes causes one solve;
//! - solves run on the blocking pool, at most one per document at a time;
//! - a finished solve whose revision is no longer the document's is
//!   dropped: nothing older than the newest published result is ever
//!   published after it.
//!
//! `solving.rs` schedules solves and accepts their results; `building.rs`
//! writes artefacts.

mod building;
mod solving;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde_json::{Value, json};
use tokio::sync::mpsc::{UnboundedReceiver, UnboundedSender, WeakUnboundedSender};
use tokio::sync::oneshot;
use tower_lsp_server::Client;
use tower_lsp_server::ls_types::{MessageType, TextDocumentContentChangeEvent, Uri};

use crate::lsp::analysis::Analysis;
use crate::lsp::convert::{Encoding, SourceText, uri_to_path};
use crate::lsp::document::{Document, Waiter, apply_changes};
use crate::lsp::settings::Artefacts;
use crate::lsp::solver::{Snapshot, Solver};
use crate::lsp::watching::DiskWatch;
use building::Trigger;

/// How long the text must rest before it is solved. Typing runs at 5–10
/// keys a second, so 75 ms folds a word into one solve, yet the result
/// still feels immediate after the last key.
pub const DEBOUNCE: Duration = Duration::from_millis(75);

/// What the session is told.
#[derive(Debug)]
pub enum Message {
    /// `initialize`: the negotiated encoding and the initial settings.
    Initialize {
        /// How the client counts columns.
        encoding: Encoding,
        /// When to write artefacts.
        artefacts: Artefacts,
        /// Whether the client can be asked to refresh inlay hints.
        inlay_refresh: bool,
    },
    /// `textDocument/didOpen`.
    Open {
        /// The document.
        uri: Uri,
        /// The client's language id (`plates` for sources).
        language: String,
        /// The editor's version.
        version: i32,
        /// The text.
        text: String,
    },
    /// `textDocument/didChange`.
    Change {
        /// The document.
        uri: Uri,
        /// The editor's version after the changes.
        version: i32,
        /// The changes, in order.
        changes: Vec<TextDocumentContentChangeEvent>,
    },
    /// `textDocument/didSave`.
    Save {
        /// The document.
        uri: Uri,
    },
    /// `textDocument/didClose`.
    Close {
        /// The document.
        uri: Uri,
    },
    /// A new artefacts setting (`workspace/didChangeConfiguration`).
    Artefacts(Artefacts),
    /// Files changed on disk (`workspace/didChangeWatchedFiles`).
    FilesChanged(Vec<PathBuf>),
    /// A read-only request wants a snapshot of a document.
    Analyze {
        /// The document.
        uri: Uri,
        /// Whether the snapshot must be of the current revision (inlay
        /// hints: mapped from an older solve, they would sit inside the
        /// text being typed); else any solve will do.
        fresh: bool,
        /// `None` if the document is not open.
        reply: oneshot::Sender<Option<Analysis>>,
    },
    /// `platesd.build`.
    Build {
        /// The document.
        uri: Uri,
        /// The answer for the client.
        reply: oneshot::Sender<Value>,
    },
    /// A debounce timer ran out.
    Due {
        /// The document.
        uri: Uri,
        /// The revision it was armed for.
        revision: u64,
    },
    /// A solve finished.
    Solved {
        /// The document.
        uri: Uri,
        /// The revision it solved.
        revision: u64,
        /// The editor's version it solved.
        version: i32,
        /// The text it solved.
        source: Arc<SourceText>,
        /// The snapshot, or why the solver failed.
        result: Result<Snapshot, String>,
    },
}

/// The handlers' end of the session's channel.
#[derive(Clone, Debug)]
pub struct Handle {
    tx: UnboundedSender<Message>,
}

impl Handle {
    /// Sends a message. It is lost only when the session has ended, that
    /// is, when the server is exiting.
    pub fn send(&self, message: Message) {
        let _ = self.tx.send(message);
    }

    /// A snapshot of `uri`, once it has been solved at least once (with
    /// `fresh`, once its current revision has been solved); `None` if it is
    /// not open.
    pub async fn analysis(&self, uri: Uri, fresh: bool) -> Option<Analysis> {
        let (reply, rx) = oneshot::channel();
        self.send(Message::Analyze { uri, fresh, reply });
        rx.await.ok().flatten()
    }

    /// Builds the artefacts of `uri` (open or not) and returns the answer.
    pub async fn build(&self, uri: Uri) -> Value {
        let (reply, rx) = oneshot::channel();
        self.send(Message::Build { uri, reply });
        rx.await.unwrap_or_else(
            |_| json!({"message": "the server stopped before the build finished", "ok": false}),
        )
    }
}

/// Starts the session task on the current runtime.
pub fn spawn(client: Client) -> Handle {
    let (tx, rx) = tokio::sync::mpsc::unbounded_channel();
    let session = Session {
        client,
        disk: DiskWatch::new(tx.downgrade()),
        tx: tx.downgrade(),
        encoding: Encoding::default(),
        artefacts: Artefacts::default(),
        inlay_refresh: false,
        docs: HashMap::new(),
        solver: Arc::new(Mutex::new(Solver::new())),
        revisions: 0,
    };
    tokio::spawn(session.run(rx));
    Handle { tx }
}

struct Session {
    client: Client,
    /// The server's own watch of the geometry files' directories.
    disk: DiskWatch,
    /// Weak, so that the session ends once the server drops its handle.
    tx: WeakUnboundedSender<Message>,
    encoding: Encoding,
    artefacts: Artefacts,
    inlay_refresh: bool,
    docs: HashMap<Uri, Document>,
    /// Behind a mutex because solves run on the blocking pool; documents
    /// take turns (the engine's caches are shared between them).
    solver: Arc<Mutex<Solver>>,
    /// The last revision handed out (revisions are unique across
    /// documents, which makes stale messages easy to recognise).
    revisions: u64,
}

impl Session {
    async fn run(mut self, mut rx: UnboundedReceiver<Message>) {
        while let Some(message) = rx.recv().await {
            self.handle(message).await;
        }
    }

    fn next_revision(&mut self) -> u64 {
        self.revisions += 1;
        self.revisions
    }

    async fn handle(&mut self, message: Message) {
        match message {
            Message::Initialize {
                encoding,
                artefacts,
                inlay_refresh,
            } => {
                self.encoding = encoding;
                self.artefacts = artefacts;
                self.inlay_refresh = inlay_refresh;
            }
            Message::Open {
                uri,
                language,
                version,
                text,
            } => {
                let (path, on_disk) = match uri_to_path(&uri) {
                    Some(p) => (p, true),
                    // An untitled buffer: imports resolve against the
                    // working directory, and it gets no artefacts.
                    None => (PathBuf::from("untitled.plates"), false),
                };
                let revision = self.next_revision();
                let mut doc = Document::new(path.clone(), on_disk, version, text, revision);
                // A geometry file open in the editor is read by the solves
                // of the sources that import it, but is not a source.
                doc.source_file =
                    language == "plates" || path.extension().is_some_and(|e| e == "plates");
                self.docs.insert(uri.clone(), doc);
                self.start(&uri);
                self.invalidate_dependents(&path, Some(&uri));
            }
            Message::Change {
                uri,
                version,
                changes,
            } => {
                let revision = self.next_revision();
                let encoding = self.encoding;
                let Some(doc) = self.docs.get_mut(&uri) else {
                    self.log(
                        MessageType::WARNING,
                        format!(
                            "a change to `{}`, which is not open, is ignored",
                            uri.as_str()
                        ),
                    )
                    .await;
                    return;
                };
                doc.source = Arc::new(apply_changes(&doc.source, changes, encoding));
                doc.version = version;
                doc.revision = revision;
                doc.due = false;
                let path = doc.path.clone();
                self.arm(&uri, revision);
                self.invalidate_dependents(&path, Some(&uri));
            }
            Message::Save { uri } => self.save(&uri).await,
            Message::Close { uri } => {
                if let Some(doc) = self.docs.remove(&uri) {
                    // Closed documents keep no diagnostics in the editor;
                    // documents that import it now read the disk.
                    self.client
                        .publish_diagnostics(uri.clone(), Vec::new(), None)
                        .await;
                    self.invalidate_dependents(&doc.path, None);
                }
            }
            Message::Artefacts(mode) => self.artefacts = mode,
            Message::FilesChanged(paths) => self.files_changed(&paths),
            Message::Analyze { uri, fresh, reply } => {
                let encoding = self.encoding;
                match self.docs.get_mut(&uri) {
                    Some(doc) if !doc.source_file => {
                        let _ = reply.send(None);
                    }
                    None => {
                        let _ = reply.send(None);
                    }
                    // Answered by the solve of this revision (or, if the
                    // solver fails, with what there is).
                    Some(doc) if fresh && !doc.is_fresh() => {
                        doc.waiters.push(Waiter::Analyze(reply));
                    }
                    Some(doc) => match analysis(&uri, doc, encoding) {
                        Some(a) => {
                            let _ = reply.send(Some(a));
                        }
                        None => doc.waiters.push(Waiter::Analyze(reply)),
                    },
                }
            }
            Message::Build { uri, reply } => match self.docs.get_mut(&uri) {
                Some(doc) if !doc.source_file => {
                    let _ = reply.send(
                        json!({"message": "only `.plates` files have artefacts", "ok": false}),
                    );
                }
                Some(doc) if doc.is_fresh() => {
                    if let Some(solved) = doc.latest.clone() {
                        let on_disk = doc.on_disk;
                        self.write(&uri, solved, on_disk, Trigger::Command(reply));
                    }
                }
                Some(doc) => doc.waiters.push(Waiter::Build(reply)),
                None => self.build_from_disk(&uri, reply),
            },
            Message::Due { uri, revision } => {
                if let Some(doc) = self.docs.get_mut(&uri)
                    && doc.revision == revision
                {
                    doc.due = true;
                    self.start(&uri);
                }
            }
            Message::Solved {
                uri,
                revision,
                version,
                source,
                result,
            } => self.solved(uri, revision, version, source, result).await,
        }
    }

    /// Logs to the client (and errors to stderr too, for when the client
    /// is what fails).
    async fn log(&self, level: MessageType, message: impl std::fmt::Display) {
        if level == MessageType::ERROR {
            eprintln!("platesd lsp: {message}");
        }
        self.client.log_message(level, message).await;
    }
}

/// The snapshot for a read-only request, once the document has a solve.
fn analysis(uri: &Uri, doc: &Document, encoding: Encoding) -> Option<Analysis> {
    let latest = doc.latest.clone()?;
    Some(Analysis::new(
        uri.clone(),
        doc.path.clone(),
        doc.source.clone(),
        encoding,
        latest,
        doc.good.clone(),
    ))
}
