//! The server's own watch of the disk: the geometry files the open sources
//! import, followed through their *directories* (editors and exporters save
//! by writing a temporary file and renaming it over the old one, which a
//! watch on the file itself would lose). A change becomes the same
//! [`Message::FilesChanged`] as a client's `workspace/didChangeWatchedFiles`,
//! so both paths re-solve exactly the documents that depend on the file.
//! Clients that watch files themselves make this redundant, not wrong: a
//! re-solve of unchanged bytes is answered from the engine's caches.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use notify::event::{EventKind, ModifyKind};
use notify::{RecommendedWatcher, RecursiveMode, Watcher};
use tokio::sync::mpsc::WeakUnboundedSender;

use crate::lsp::state::Message;

/// The directories watched, and the watcher (absent if the platform's
/// watcher could not start: then only the client's notifications count).
pub struct DiskWatch {
    watcher: Option<RecommendedWatcher>,
    dirs: BTreeSet<PathBuf>,
}

fn matters(kind: &EventKind) -> bool {
    match kind {
        EventKind::Create(_) | EventKind::Remove(_) => true,
        // Access and bare metadata changes do not change the bytes.
        EventKind::Modify(ModifyKind::Metadata(_)) => false,
        EventKind::Modify(_) => true,
        _ => false,
    }
}

impl DiskWatch {
    /// A watcher that reports to the session through `tx` (weak: the watch
    /// must not keep the session alive once the server has stopped).
    pub fn new(tx: WeakUnboundedSender<Message>) -> DiskWatch {
        let watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
            let Ok(event) = event else { return };
            if !matters(&event.kind) || event.paths.is_empty() {
                return;
            }
            if let Some(tx) = tx.upgrade() {
                let _ = tx.send(Message::FilesChanged(event.paths));
            }
        });
        match watcher {
            Ok(w) => DiskWatch {
                watcher: Some(w),
                dirs: BTreeSet::new(),
            },
            Err(e) => {
                eprintln!(
                    "platesd lsp: cannot watch the disk ({e}); relying on the editor's file events"
                );
                DiskWatch {
                    watcher: None,
                    dirs: BTreeSet::new(),
                }
            }
        }
    }

    /// Follows the directories of `files` not followed yet.
    pub fn follow(&mut self, files: &[PathBuf]) {
        let Some(watcher) = self.watcher.as_mut() else {
            return;
        };
        for file in files {
            let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) else {
                continue;
            };
            if self.dirs.contains(dir) || !dir.is_dir() {
                continue;
            }
            match watcher.watch(Path::new(dir), RecursiveMode::NonRecursive) {
                Ok(()) => {
                    self.dirs.insert(dir.to_path_buf());
                }
                Err(e) => eprintln!("platesd lsp: cannot watch `{}`: {e}", dir.display()),
            }
        }
    }
}
