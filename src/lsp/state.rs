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

use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use serde_json::{Value, json};
use tokio::sync::mpsc::{UnboundedReceiver, UnboundedSender, WeakUnboundedSender};
use tokio::sync::oneshot;
use tower_lsp_server::Client;
use tower_lsp_server::ls_types::{MessageType, TextDocumentContentChangeEvent, Uri};

use crate::driver;
use crate::lsp::analysis::{Analysis, Solved};
use crate::lsp::artefacts::{self, Outcome};
use crate::lsp::convert::{Encoding, SourceText, uri_to_path};
use crate::lsp::diagnostics::to_lsp;
use crate::lsp::document::{Document, Waiter, apply_changes};
use crate::lsp::files::Overlay;
use crate::lsp::settings::Artefacts;
use crate::lsp::solver::{Snapshot, Solver};
use crate::solve::Timings;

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

    /// A snapshot of `uri`, once it has been solved at least once; `None`
    /// if it is not open.
    pub async fn analysis(&self, uri: Uri) -> Option<Analysis> {
        let (reply, rx) = oneshot::channel();
        self.send(Message::Analyze { uri, reply });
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
            Message::Analyze { uri, reply } => {
                let encoding = self.encoding;
                match self.docs.get_mut(&uri) {
                    Some(doc) if !doc.source_file => {
                        let _ = reply.send(None);
                    }
                    None => {
                        let _ = reply.send(None);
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

    /// Arms the debounce timer of `revision`.
    fn arm(&self, uri: &Uri, revision: u64) {
        let tx = self.tx.clone();
        let uri = uri.clone();
        tokio::spawn(async move {
            tokio::time::sleep(DEBOUNCE).await;
            if let Some(tx) = tx.upgrade() {
                let _ = tx.send(Message::Due { uri, revision });
            }
        });
    }

    /// Starts a solve of `uri`'s current revision if it is due and no
    /// other solve of it is running.
    fn start(&mut self, uri: &Uri) {
        let buffers = self.overlay();
        let Some(doc) = self.docs.get_mut(uri) else {
            return;
        };
        if !doc.source_file || !doc.due || doc.in_flight.is_some() {
            return;
        }
        doc.due = false;
        doc.in_flight = Some(doc.revision);
        let (path, source, revision, version) = (
            doc.path.clone(),
            doc.source.clone(),
            doc.revision,
            doc.version,
        );
        let solver = self.solver.clone();
        let tx = self.tx.clone();
        let uri = uri.clone();
        tokio::spawn(async move {
            let text = source.clone();
            let result = tokio::task::spawn_blocking(move || {
                solve_guarded(&solver, &path, &text.text, &buffers)
            })
            .await
            .unwrap_or_else(|e| Err(format!("the solve task failed: {e}")));
            if let Some(tx) = tx.upgrade() {
                let _ = tx.send(Message::Solved {
                    uri,
                    revision,
                    version,
                    source,
                    result,
                });
            }
        });
    }

    /// The open buffers, for a solve to read instead of the disk.
    fn overlay(&self) -> Overlay {
        Overlay {
            buffers: self
                .docs
                .values()
                .map(|d| (d.path.clone(), d.source.clone()))
                .collect(),
        }
    }

    /// Marks every other open document that reads `path` as changed.
    fn invalidate_dependents(&mut self, path: &Path, except: Option<&Uri>) {
        let stale: Vec<Uri> = self
            .docs
            .iter()
            .filter(|(u, d)| Some(*u) != except && d.source_file && d.depends_on(path))
            .map(|(u, _)| u.clone())
            .collect();
        for uri in stale {
            self.touch(&uri);
        }
    }

    /// A file the document reads changed: a new revision, debounced like
    /// an edit (a save often writes several files in a row).
    fn touch(&mut self, uri: &Uri) {
        let revision = self.next_revision();
        if let Some(doc) = self.docs.get_mut(uri) {
            doc.revision = revision;
            doc.due = false;
            self.arm(uri, revision);
        }
    }

    fn files_changed(&mut self, paths: &[PathBuf]) {
        // An open document's text wins over its file: a change on disk
        // to it changes nothing the solves read.
        let open: Vec<&PathBuf> = self.docs.values().map(|d| &d.path).collect();
        let changed: Vec<&PathBuf> = paths.iter().filter(|p| !open.contains(p)).collect();
        let stale: Vec<Uri> = self
            .docs
            .iter()
            .filter(|(_, d)| d.source_file && changed.iter().any(|p| d.depends_on(p)))
            .map(|(u, _)| u.clone())
            .collect();
        for uri in stale {
            self.touch(&uri);
        }
    }

    async fn solved(
        &mut self,
        uri: Uri,
        revision: u64,
        version: i32,
        source: Arc<SourceText>,
        result: Result<Snapshot, String>,
    ) {
        let Some(doc) = self.docs.get_mut(&uri) else {
            return;
        };
        if doc.in_flight == Some(revision) {
            doc.in_flight = None;
        }
        if doc.revision != revision {
            // Stale: a newer edit is waiting for its own solve.
            self.start(&uri);
            return;
        }
        let snapshot = match result {
            Ok(s) => s,
            Err(reason) => {
                // Keep the previous results; the next edit tries again.
                for w in std::mem::take(&mut doc.waiters) {
                    if let Waiter::Build(reply) = w {
                        let _ = reply.send(
                            json!({"message": format!("internal error: {reason}"), "ok": false}),
                        );
                    }
                }
                let message = format!(
                    "internal error while solving `{}`: {reason}",
                    doc.path.display()
                );
                self.log(MessageType::ERROR, &message).await;
                let _ = self.client.show_message(MessageType::ERROR, message).await;
                return;
            }
        };
        let solved = Arc::new(Solved {
            revision,
            version,
            source,
            snapshot,
        });
        doc.latest = Some(solved.clone());
        if !solved.has_syntax_errors() {
            doc.good = Some(solved.clone());
        }
        let positions = solved.source.positions(self.encoding);
        let diagnostics = solved
            .solution()
            .diagnostics
            .iter()
            .map(|d| to_lsp(d, &uri, &positions))
            .collect();
        self.client
            .publish_diagnostics(uri.clone(), diagnostics, Some(version))
            .await;

        let Some(doc) = self.docs.get_mut(&uri) else {
            return;
        };
        let encoding = self.encoding;
        let on_disk = doc.on_disk;
        let mut builds = Vec::new();
        for w in std::mem::take(&mut doc.waiters) {
            match w {
                Waiter::Analyze(reply) => {
                    let _ = reply.send(analysis(&uri, doc, encoding));
                }
                Waiter::Build(reply) => builds.push(reply),
            }
        }
        let wanted = std::mem::take(&mut doc.save_pending) || self.artefacts == Artefacts::OnType;
        for reply in builds {
            self.write(&uri, solved.clone(), on_disk, Trigger::Command(reply));
        }
        if wanted {
            let trigger = if self.artefacts == Artefacts::OnType {
                Trigger::Type
            } else {
                Trigger::Save
            };
            self.automatic(&uri, solved, trigger).await;
        }
        if self.inlay_refresh {
            // A request to the client: answered later, so not awaited here.
            let client = self.client.clone();
            tokio::spawn(async move {
                let _ = client.inlay_hint_refresh().await;
            });
        }
    }

    async fn save(&mut self, uri: &Uri) {
        if self.artefacts != Artefacts::OnSave {
            return;
        }
        let Some(doc) = self.docs.get_mut(uri) else {
            return;
        };
        match doc.latest.clone() {
            Some(solved) if doc.is_fresh() => self.automatic(uri, solved, Trigger::Save).await,
            _ => doc.save_pending = true,
        }
    }

    /// Artefacts written without being asked for (on save, on type): a
    /// model with errors is reported stale once, then quietly until it is
    /// error-free again.
    async fn automatic(&mut self, uri: &Uri, solved: Arc<Solved>, trigger: Trigger) {
        let Some(doc) = self.docs.get_mut(uri) else {
            return;
        };
        if !doc.on_disk {
            return;
        }
        if let Some(stale) = artefacts::stale(solved.solution(), &doc.path) {
            let repeat = std::mem::replace(&mut doc.stale_reported, true);
            let message = stale.message();
            match trigger {
                // The user saved: they expect artefacts, say so aloud.
                Trigger::Save => {
                    self.client
                        .show_message(MessageType::WARNING, &message)
                        .await;
                    self.log(MessageType::WARNING, &message).await;
                }
                _ if !repeat => self.log(MessageType::WARNING, &message).await,
                _ => {}
            }
            return;
        }
        doc.stale_reported = false;
        self.write(uri, solved, true, trigger);
    }

    /// Writes artefacts on the blocking pool, then reports.
    fn write(&self, uri: &Uri, solved: Arc<Solved>, on_disk: bool, trigger: Trigger) {
        let Some(doc) = self.docs.get(uri) else {
            return;
        };
        if !on_disk {
            if let Trigger::Command(reply) = trigger {
                let _ = reply.send(json!({"message": "this document is not a file on disk: it has no artefacts", "ok": false}));
            }
            return;
        }
        let path = doc.path.clone();
        let client = self.client.clone();
        tokio::spawn(async move {
            let outcome = tokio::task::spawn_blocking(move || {
                catch_unwind(AssertUnwindSafe(|| {
                    artefacts::write(solved.solution(), &path, &solved.source.text)
                }))
                .unwrap_or_else(|p| {
                    Outcome::Failed(format!(
                        "internal error while writing artefacts: {}",
                        panic_message(&p)
                    ))
                })
            })
            .await
            .unwrap_or_else(|e| Outcome::Failed(format!("the write task failed: {e}")));
            report(&client, &outcome, trigger).await;
        });
    }

    /// `platesd.build` of a document that is not open: read, solve, write.
    fn build_from_disk(&self, uri: &Uri, reply: oneshot::Sender<Value>) {
        let Some(path) = uri_to_path(uri) else {
            let _ = reply
                .send(json!({"message": format!("`{}` is not a file", uri.as_str()), "ok": false}));
            return;
        };
        let solver = self.solver.clone();
        let buffers = self.overlay();
        let client = self.client.clone();
        tokio::spawn(async move {
            let outcome = tokio::task::spawn_blocking(move || {
                let source = match driver::read_source(&path) {
                    Ok(s) => s,
                    Err(e) => return Outcome::Failed(e),
                };
                match solve_guarded(&solver, &path, &source.text, &buffers) {
                    Ok(s) => catch_unwind(AssertUnwindSafe(|| {
                        artefacts::write(&s.solution, &path, &source.text)
                    }))
                    .unwrap_or_else(|p| {
                        Outcome::Failed(format!(
                            "internal error while writing artefacts: {}",
                            panic_message(&p)
                        ))
                    }),
                    Err(e) => Outcome::Failed(format!("internal error: {e}")),
                }
            })
            .await
            .unwrap_or_else(|e| Outcome::Failed(format!("the build task failed: {e}")));
            report(&client, &outcome, Trigger::Command(reply)).await;
        });
    }

    async fn log(&self, level: MessageType, message: impl std::fmt::Display) {
        if level == MessageType::ERROR {
            eprintln!("platesd lsp: {message}");
        }
        self.client.log_message(level, message).await;
    }
}

/// Why artefacts are written, which decides how the outcome is reported.
#[derive(Debug)]
enum Trigger {
    /// `didSave` with `artefacts: onSave`.
    Save,
    /// An error-free solve with `artefacts: onType`.
    Type,
    /// `platesd.build`: the outcome is the command's answer.
    Command(oneshot::Sender<Value>),
}

async fn report(client: &Client, outcome: &Outcome, trigger: Trigger) {
    let message = outcome.message();
    match (outcome, trigger) {
        (_, Trigger::Command(reply)) => {
            let _ = reply.send(outcome.reply());
            client.log_message(MessageType::INFO, message).await;
        }
        // Typing rewrites nothing most of the time: say so only when
        // something changed on disk.
        (Outcome::Written { written: 0, .. }, Trigger::Type) => {}
        (Outcome::Written { .. }, _) => client.log_message(MessageType::INFO, message).await,
        (_, _) => {
            eprintln!("platesd lsp: {message}");
            client.log_message(MessageType::ERROR, &message).await;
            client.show_message(MessageType::ERROR, message).await;
        }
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

/// Solves with the shared solver. A panic is a bug in a stage; it must not
/// take the server down: it becomes an error, and the solver, whose caches
/// may be half updated, is replaced by a fresh one.
fn solve_guarded(
    solver: &Mutex<Solver>,
    path: &Path,
    text: &str,
    files: &Overlay,
) -> Result<Snapshot, String> {
    catch_unwind(AssertUnwindSafe(|| {
        let mut solver = lock(solver);
        let mut timings = Timings::default();
        solver.solve(path, text, files, &mut timings)
    }))
    .map_err(|p| {
        *lock(solver) = Solver::new();
        panic_message(&p)
    })
}

fn lock(solver: &Mutex<Solver>) -> MutexGuard<'_, Solver> {
    solver.lock().unwrap_or_else(|poisoned| {
        solver.clear_poison();
        let mut guard = poisoned.into_inner();
        *guard = Solver::new();
        guard
    })
}

fn panic_message(payload: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        format!("a stage panicked: {s}")
    } else if let Some(s) = payload.downcast_ref::<String>() {
        format!("a stage panicked: {s}")
    } else {
        "a stage panicked".into()
    }
}
