//! Scheduling solves: the debounce, one solve at a time per document on
//! the blocking pool, stale results dropped, and what a fresh one changes.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

use serde_json::json;
use tower_lsp_server::ls_types::{MessageType, Uri};

use super::building::Trigger;
use super::{DEBOUNCE, Message, Session, analysis};
use crate::lsp::analysis::Solved;
use crate::lsp::convert::SourceText;
use crate::lsp::diagnostics::to_lsp;
use crate::lsp::document::Waiter;
use crate::lsp::files::Overlay;
use crate::lsp::settings::Artefacts;
use crate::lsp::solver::{Snapshot, Solver};
use crate::solve::Timings;

impl Session {
    /// Arms the debounce timer of `revision`.
    pub(super) fn arm(&self, uri: &Uri, revision: u64) {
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
    pub(super) fn start(&mut self, uri: &Uri) {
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
    pub(super) fn overlay(&self) -> Overlay {
        Overlay {
            buffers: self
                .docs
                .values()
                .map(|d| (d.path.clone(), d.source.clone()))
                .collect(),
        }
    }

    /// Marks every other open document that reads `path` as changed.
    pub(super) fn invalidate_dependents(&mut self, path: &Path, except: Option<&Uri>) {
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
    pub(super) fn touch(&mut self, uri: &Uri) {
        let revision = self.next_revision();
        if let Some(doc) = self.docs.get_mut(uri) {
            doc.revision = revision;
            doc.due = false;
            self.arm(uri, revision);
        }
    }

    pub(super) fn files_changed(&mut self, paths: &[PathBuf]) {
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

    pub(super) async fn solved(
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
                // Whoever waited gets what there is, rather than waiting
                // for a solve that will not come.
                let encoding = self.encoding;
                for w in std::mem::take(&mut doc.waiters) {
                    match w {
                        Waiter::Build(reply) => {
                            let _ = reply.send(json!({"message": format!("internal error: {reason}"), "ok": false}));
                        }
                        Waiter::Analyze(reply) => {
                            let _ = reply.send(analysis(&uri, doc, encoding));
                        }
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
        let start = std::time::Instant::now();
        let solved = Arc::new(Solved {
            revision,
            version,
            source,
            snapshot,
        });
        // The solves these replace are freed after the diagnostics are
        // out, off the session's thread: a large model's solution takes
        // milliseconds to free, and the editor is waiting.
        let replaced = (
            doc.latest.replace(solved.clone()),
            (!solved.has_syntax_errors())
                .then(|| doc.good.replace(solved.clone()))
                .flatten(),
        );
        self.disk.follow(&solved.snapshot.dependencies);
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
        tokio::task::spawn_blocking(move || drop(replaced));
        if crate::engine::debug_log() {
            eprintln!(
                "platesd: published {}: {:.2}ms",
                uri.as_str(),
                start.elapsed().as_secs_f64() * 1000.0
            );
        }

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
}

/// Solves with the shared solver. A panic is a bug in a stage; it must not
/// take the server down: it becomes an error, and the solver, whose caches
/// may be half updated, is replaced by a fresh one.
pub(super) fn solve_guarded(
    solver: &Mutex<Solver>,
    path: &Path,
    text: &str,
    files: &Overlay,
) -> Result<Snapshot, String> {
    catch_unwind(AssertUnwindSafe(|| {
        let mut solver = lock(solver);
        let mut timings = Timings::default();
        let before = solver.counters();
        let start = std::time::Instant::now();
        let snapshot = solver.solve(path, text, files, &mut timings);
        if crate::engine::debug_log() {
            // The whole solve, the stages and what the engine does around
            // them (keeping the text, the last solve's parts).
            let whole = start.elapsed().as_secs_f64() * 1000.0;
            let stages: Vec<String> = timings
                .stages
                .iter()
                .map(|(stage, ms)| format!("{stage}={ms:.2}ms"))
                .collect();
            eprintln!(
                "platesd: solved {}: {} | {} solve={whole:.2}ms",
                path.display(),
                solver.counters().since(&before),
                stages.join(" ")
            );
        }
        snapshot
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

pub(super) fn panic_message(payload: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        format!("a stage panicked: {s}")
    } else if let Some(s) = payload.downcast_ref::<String>() {
        format!("a stage panicked: {s}")
    } else {
        "a stage panicked".into()
    }
}
