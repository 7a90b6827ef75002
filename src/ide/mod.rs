//! What the editor asks about a document, answered over the syntax tree,
//! the model and the solution (the nil / rust-analyzer pattern): hover,
//! navigation, completion, inlay hints, signature help, code actions,
//! rename, semantic tokens and formatting.
//!
//! Answers are platesd's own types, located by byte spans of the editor's
//! current text ([`Span`]); the language server (`crate::lsp`) turns them
//! into LSP types in `lsp/convert.rs`, the only place that knows lines,
//! UTF-16 columns and URIs. Nothing here does I/O, and nothing depends on
//! the protocol.
//!
//! # Layout
//!
//! - [`Analysis`]: one document as a request sees it: its current text and
//!   two solves of it ([`View`]), each with its [`Rebase`] onto that text;
//! - one file per request family, each a pure function of an
//!   [`Analysis`]: [`hover`], [`navigation`] (definition, references,
//!   symbols, links), [`rename`], [`completion`] and [`signature`] (both
//!   from [`context`], what the cursor is in), [`inlay`], [`actions`],
//!   [`tokens`], [`formatting`];
//! - shared by them: [`resolve`] (what the names of the tree refer to in
//!   the model, what lies at an offset), [`describe`] (how quantities
//!   read), [`glossary`] (the words of the language).

pub mod actions;
pub mod completion;
pub mod context;
pub mod describe;
pub mod formatting;
pub mod glossary;
pub mod hover;
pub mod inlay;
pub mod navigation;
pub mod rebase;
pub mod rename;
pub mod resolve;
pub mod signature;
pub mod tokens;

use std::path::Path;

use crate::diagnostics::Span;
use crate::solve::Solution;

pub use rebase::Rebase;

/// One solve of a document seen from the editor's current text.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    /// What the solve found.
    pub solution: &'a Solution,
    /// The text it was made from.
    pub text: &'a str,
    /// That text → the current text.
    pub rebase: Rebase,
}

impl<'a> View<'a> {
    /// The solution.
    pub fn solution(&self) -> &'a Solution {
        self.solution
    }

    /// The solve's text.
    pub fn text(&self) -> &'a str {
        self.text
    }

    /// A span of the solve's text in the current text, or `None` if it was
    /// edited since.
    pub fn to_current(&self, span: Span) -> Option<Span> {
        self.rebase.to_new(span)
    }

    /// An offset of the current text in the solve's text, or `None` if the
    /// edits since that solve touch it.
    pub fn to_solved(&self, offset: usize) -> Option<usize> {
        self.rebase.to_old(offset)
    }
}

/// A document as a read-only request sees it.
#[derive(Clone, Copy, Debug)]
pub struct Analysis<'a> {
    /// Its file (for untitled documents, a stand-in name in the working
    /// directory): imports are relative to it.
    pub path: &'a Path,
    /// The editor's text now.
    pub current: &'a str,
    /// The solve to answer from: the last one without syntax errors, or
    /// the latest one if there was none.
    pub model: View<'a>,
    /// The latest solve (its diagnostics are the ones the editor shows).
    pub latest: View<'a>,
}

/// One replacement in the current text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edit {
    /// What it replaces (empty to insert).
    pub span: Span,
    /// By what.
    pub text: String,
}

impl Edit {
    /// Replaces `span` by `text`.
    pub fn new(span: Span, text: impl Into<String>) -> Edit {
        Edit {
            span,
            text: text.into(),
        }
    }
}

/// `text` with `edits` applied (they must not overlap): what an editor
/// does with an answer, for the tests.
#[cfg(test)]
pub fn apply(text: &str, edits: &[Edit]) -> String {
    let mut sorted: Vec<&Edit> = edits.iter().collect();
    sorted.sort_by_key(|e| std::cmp::Reverse(e.span.start));
    let mut out = text.to_string();
    for e in sorted {
        out.replace_range(e.span.start..e.span.end, &e.text);
    }
    out
}

/// A document solved once, for the tests of the request families: the
/// owner of what an [`Analysis`] borrows.
#[cfg(test)]
pub struct Fixture {
    path: std::path::PathBuf,
    text: String,
    solution: std::sync::Arc<Solution>,
}

#[cfg(test)]
impl Fixture {
    /// An untitled document holding `text`, solved by the engine.
    pub fn new(text: &str) -> Fixture {
        struct Disk;
        impl crate::engine::Files for Disk {
            fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
                crate::driver::read_geometry_file(path)
            }
        }
        let path = std::path::PathBuf::from("untitled.plates");
        let snapshot = crate::engine::Engine::new().solve(
            &path,
            text,
            &Disk,
            &mut crate::solve::Timings::default(),
        );
        Fixture {
            path,
            text: text.into(),
            solution: snapshot.solution,
        }
    }

    /// The document as a request sees it: both solves are this one.
    pub fn analysis(&self) -> Analysis<'_> {
        let view = View {
            solution: &self.solution,
            text: &self.text,
            rebase: Rebase::new(&self.text, &self.text),
        };
        Analysis {
            path: &self.path,
            current: &self.text,
            model: view,
            latest: view,
        }
    }
}
