//! What a read-only request is answered from: an [`Analysis`], a snapshot of
//! one document that the actor hands out and that the handler may read on
//! any thread, however long, while edits go on.

use std::path::PathBuf;
use std::sync::Arc;

use tower_lsp_server::ls_types::{Position, Range, Uri};

use crate::diagnostics::{Code, Span};
use crate::ide::{self, Rebase};
use crate::lsp::convert::{Encoding, Positions, SourceText};
use crate::lsp::solver::Snapshot;
use crate::solve::Solution;

/// One accepted solve of a document.
#[derive(Debug)]
pub struct Solved {
    /// The server's revision of the document's inputs it was made from.
    pub revision: u64,
    /// The editor's version of the text it was made from.
    pub version: i32,
    /// That text.
    pub source: Arc<SourceText>,
    /// What the solver found.
    pub snapshot: Snapshot,
}

impl Solved {
    /// The solution.
    pub fn solution(&self) -> &Solution {
        &self.snapshot.solution
    }

    /// Whether the text had a syntax error (codes `P01xx`): then its model
    /// misses the statements that did not parse, and the previous model is
    /// the better guide for hover and navigation.
    pub fn has_syntax_errors(&self) -> bool {
        self.solution()
            .diagnostics
            .iter()
            .any(|d| d.is_error() && is_syntax(d.code))
    }
}

/// Codes `P01xx` are the parser's (`P0108`, the error limit, included).
fn is_syntax(c: Code) -> bool {
    c.0.starts_with("P01")
}

/// A solve seen from the editor's current text.
#[derive(Debug)]
pub struct View {
    /// The solve.
    pub solved: Arc<Solved>,
    /// Its text → the current text.
    pub rebase: Rebase,
}

impl View {
    fn new(solved: Arc<Solved>, current: &str) -> View {
        let rebase = Rebase::new(&solved.source.text, current);
        View { solved, rebase }
    }

    /// The solution.
    pub fn solution(&self) -> &Solution {
        self.solved.solution()
    }

    /// The solve's text.
    pub fn text(&self) -> &str {
        &self.solved.source.text
    }

    /// The solve as `crate::ide` reads it.
    pub fn ide(&self) -> ide::View<'_> {
        ide::View {
            solution: self.solution(),
            text: self.text(),
            rebase: self.rebase,
        }
    }
}

/// A document as a read-only request sees it.
#[derive(Debug)]
pub struct Analysis {
    /// The document.
    pub uri: Uri,
    /// Its file (for untitled documents, a stand-in name in the working
    /// directory).
    pub path: PathBuf,
    /// The editor's text now.
    pub current: Arc<SourceText>,
    /// How the client counts columns.
    pub encoding: Encoding,
    /// The model to answer from: the last solve without syntax errors, or
    /// the latest one if there was none.
    pub model: View,
    /// The latest solve (its diagnostics are the ones the editor shows).
    pub latest: View,
}

impl Analysis {
    /// Builds the snapshot; `good` is the last solve without syntax errors.
    pub fn new(
        uri: Uri,
        path: PathBuf,
        current: Arc<SourceText>,
        encoding: Encoding,
        latest: Arc<Solved>,
        good: Option<Arc<Solved>>,
    ) -> Analysis {
        let model = View::new(good.unwrap_or_else(|| latest.clone()), &current.text);
        let latest = View::new(latest, &current.text);
        Analysis {
            uri,
            path,
            current,
            encoding,
            model,
            latest,
        }
    }

    /// Positions in the current text.
    pub fn positions(&self) -> Positions<'_> {
        self.current.positions(self.encoding)
    }

    /// The byte offset in the current text of a position.
    pub fn offset(&self, position: Position) -> usize {
        self.positions().offset(position)
    }

    /// The range of a span of the current text.
    pub fn range(&self, span: Span) -> Range {
        self.positions().range(span)
    }

    /// The document as `crate::ide` reads it: byte offsets, no protocol.
    pub fn ide(&self) -> ide::Analysis<'_> {
        ide::Analysis {
            path: &self.path,
            current: &self.current.text,
            model: self.model.ide(),
            latest: self.latest.ide(),
        }
    }
}

#[cfg(test)]
impl Analysis {
    /// A snapshot of an untitled document holding `text`, solved once
    /// (for the tests of the request handlers).
    pub fn of_text(text: &str) -> Analysis {
        let mut solver = crate::lsp::solver::Solver::new();
        let path = PathBuf::from("untitled.plates");
        let snapshot = solver.solve(
            &path,
            text,
            &crate::lsp::files::Overlay::default(),
            &mut crate::solve::Timings::default(),
        );
        let source = Arc::new(SourceText::new(text.into()));
        let solved = Arc::new(Solved {
            revision: 1,
            version: 1,
            source: source.clone(),
            snapshot,
        });
        let uri = "file:///untitled.plates"
            .parse()
            .expect("the URI is well formed");
        Analysis::new(uri, path, source, Encoding::Utf8, solved, None)
    }
}
