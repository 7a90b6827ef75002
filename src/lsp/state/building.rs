//! Writing artefacts from the session: on save, on type, on command, and
//! how each outcome is reported.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;

use serde_json::{Value, json};
use tokio::sync::oneshot;
use tower_lsp_server::Client;
use tower_lsp_server::ls_types::{MessageType, Uri};

use super::Session;
use super::solving::{panic_message, solve_guarded};
use crate::driver;
use crate::lsp::analysis::Solved;
use crate::lsp::artefacts::{self, Outcome};
use crate::lsp::convert::uri_to_path;
use crate::lsp::settings::Artefacts;

impl Session {
    /// `didSave`: artefacts, in `onSave` mode, from the solve of what was
    /// saved (now, or when that solve arrives).
    pub(super) async fn save(&mut self, uri: &Uri) {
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
    pub(super) async fn automatic(&mut self, uri: &Uri, solved: Arc<Solved>, trigger: Trigger) {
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
    pub(super) fn write(&self, uri: &Uri, solved: Arc<Solved>, on_disk: bool, trigger: Trigger) {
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
    pub(super) fn build_from_disk(&self, uri: &Uri, reply: oneshot::Sender<Value>) {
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
                    Err(e) => return Outcome::Failed(e.to_string()),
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
}

/// Why artefacts are written, which decides how the outcome is reported.
#[derive(Debug)]
pub(super) enum Trigger {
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
