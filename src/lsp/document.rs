//! One open document as the session keeps it: its text, its revision, the
//! solves it has, and what waits for the next one.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde_json::Value;
use tokio::sync::oneshot;
use tower_lsp_server::ls_types::TextDocumentContentChangeEvent;

use crate::lsp::analysis::{Analysis, Solved};
use crate::lsp::convert::{Encoding, SourceText};

/// Someone waiting for a solve of the document's current revision.
#[derive(Debug)]
pub enum Waiter {
    /// A read-only request on a document that has never been solved, or
    /// one that needs the solve of the current revision.
    Analyze(oneshot::Sender<Option<Analysis>>),
    /// `platesd.build`: it must build what the editor shows now.
    Build(oneshot::Sender<Value>),
}

/// An open document.
#[derive(Debug)]
pub struct Document {
    /// Its file (a stand-in for documents that are not files).
    pub path: PathBuf,
    /// Whether it is a file on disk (`file:` URI): only those get artefacts.
    pub on_disk: bool,
    /// Whether it is a `.plates` source (solved and diagnosed); other open
    /// documents (geometry files) are only read by the solves of others.
    pub source_file: bool,
    /// The editor's version of `source`.
    pub version: i32,
    /// The text now.
    pub source: Arc<SourceText>,
    /// Bumped by every change to what a solve reads: the text, or a file
    /// it imports. A solve of an older revision is stale.
    pub revision: u64,
    /// The debounce of the current revision has run out: solve it as soon
    /// as no other solve of this document is running.
    pub due: bool,
    /// The revision being solved, if any (one at a time per document, so
    /// that a burst of edits cannot pile up solves).
    pub in_flight: Option<u64>,
    /// The latest accepted solve (of `revision` or older).
    pub latest: Option<Arc<Solved>>,
    /// The latest accepted solve without syntax errors.
    pub good: Option<Arc<Solved>>,
    /// Requests that wait for the solve of the current revision.
    pub waiters: Vec<Waiter>,
    /// A save asked for artefacts; the solve of the current revision
    /// has not arrived yet.
    pub save_pending: bool,
    /// The user has been told the artefacts are stale, and the model still
    /// has errors (so that `onType` says it once, not on every keystroke).
    pub stale_reported: bool,
}

impl Document {
    /// A document just opened, not solved yet.
    pub fn new(
        path: PathBuf,
        on_disk: bool,
        version: i32,
        text: String,
        revision: u64,
    ) -> Document {
        Document {
            path,
            on_disk,
            source_file: true,
            version,
            source: Arc::new(SourceText::new(text)),
            revision,
            due: true,
            in_flight: None,
            latest: None,
            good: None,
            waiters: Vec::new(),
            save_pending: false,
            stale_reported: false,
        }
    }

    /// Whether the latest accepted solve is of the current revision.
    pub fn is_fresh(&self) -> bool {
        self.latest
            .as_ref()
            .is_some_and(|s| s.revision == self.revision)
    }

    /// Whether a solve of this document reads `path`, as far as is known:
    /// the latest solve's dependencies, or anything at all while the first
    /// solve, or one for inputs not seen yet, is running.
    pub fn depends_on(&self, path: &Path) -> bool {
        match &self.latest {
            Some(s) => {
                s.snapshot.dependencies.iter().any(|d| d == path) || self.in_flight.is_some()
            }
            None => true,
        }
    }
}

/// Applies the editor's changes in order: each range is in the text left by
/// the changes before it; a change without a range replaces everything.
pub fn apply_changes(
    source: &SourceText,
    changes: Vec<TextDocumentContentChangeEvent>,
    encoding: Encoding,
) -> SourceText {
    let mut current: Option<SourceText> = None;
    for change in changes {
        let base = current.as_ref().unwrap_or(source);
        let text = match change.range {
            None => change.text,
            Some(range) => {
                let span = base.positions(encoding).span(range);
                let mut t = String::with_capacity(base.text.len() + change.text.len());
                t.push_str(&base.text[..span.start]);
                t.push_str(&change.text);
                t.push_str(&base.text[span.end..]);
                t
            }
        };
        current = Some(SourceText::new(text));
    }
    current.unwrap_or_else(|| SourceText::new(source.text.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tower_lsp_server::ls_types::{Position, Range};

    fn edit(l0: u32, c0: u32, l1: u32, c1: u32, text: &str) -> TextDocumentContentChangeEvent {
        TextDocumentContentChangeEvent {
            range: Some(Range::new(Position::new(l0, c0), Position::new(l1, c1))),
            range_length: None,
            text: text.into(),
        }
    }

    #[test]
    fn changes_apply_in_order_in_the_negotiated_encoding() {
        let s = SourceText::new("é = 1;\nb;\n".into());
        // UTF-16: `é` is one unit; UTF-8: two bytes.
        let t = apply_changes(
            &s,
            vec![edit(0, 1, 0, 1, "x"), edit(1, 0, 1, 1, "c")],
            Encoding::Utf16,
        );
        assert_eq!(t.text, "éx = 1;\nc;\n");
        let t = apply_changes(&s, vec![edit(0, 2, 0, 2, "x")], Encoding::Utf8);
        assert_eq!(t.text, "éx = 1;\nb;\n");
        let whole = TextDocumentContentChangeEvent {
            range: None,
            range_length: None,
            text: "new".into(),
        };
        assert_eq!(apply_changes(&s, vec![whole], Encoding::Utf8).text, "new");
    }
}
