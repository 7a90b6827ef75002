//! The canonical layout of a `.plates` source: `platesd fmt` and the
//! language server's formatting request.
//!
//! [`format`] refuses a source with syntax errors rather than guess at it.
//! Otherwise it rebuilds the text from the lexer's tokens, which, unlike the
//! syntax tree, still know every comment: numbers, units, strings and names
//! are copied as written, only the trivia between them changes. The syntax
//! tree gives the statement boundaries. The style itself is described in
//! `docs/language.md` ("Formatting"); in short:
//!
//! 1. `trivia` lexes the source and attaches each comment to a token;
//! 2. `build` lays each statement out as a [`doc::Doc`]: spacing between
//!    tokens, groups for brackets, one line per `joints` entry;
//! 3. `doc` prints it in [`MAX_WIDTH`] columns, breaking the outermost
//!    groups that do not fit.

mod build;
mod doc;
mod trivia;

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod tests;

use crate::diagnostics::{Diagnostic, Span, code};
use crate::syntax::{self, Parsed};

/// The widest line the formatter aims for, in characters. A line is longer
/// only when nothing in it may break: a long point, string or comment.
pub const MAX_WIDTH: usize = 100;

/// Formats a `.plates` source in the canonical style.
///
/// Returns the syntax diagnostics, unchanged, when the source does not parse
/// cleanly: the formatter never rewrites a broken file. The result parses to
/// the same syntax tree (spans aside), keeps every comment, and formatting it
/// again changes nothing. Pure and never panics.
pub fn format(source: &str) -> Result<String, Vec<Diagnostic>> {
    format_parsed(source, &syntax::parse(source))
}

/// [`format`] for a source already parsed (`parsed` must be
/// `syntax::parse(source)`): a caller that holds the parse, such as the
/// language server, saves parsing twice, which is most of the time spent.
pub fn format_parsed(source: &str, parsed: &Parsed) -> Result<String, Vec<Diagnostic>> {
    if parsed.diagnostics.iter().any(Diagnostic::is_error) {
        return Err(parsed.diagnostics.clone());
    }
    let stream = trivia::Stream::new(source);
    match build::file(&stream, &parsed.file.statements) {
        Some(docs) => Ok(doc::print(&docs, MAX_WIDTH)),
        // Unreachable for a source that parsed (every token belongs to a
        // statement), or for a `parsed` of another source. Answer with an
        // error rather than lose text.
        None => Err(vec![
            Diagnostic::error(
                code::SYNTAX,
                Span::new(0, 0),
                "the formatter could not place every token of this file in a statement",
            )
            .with_label("not formatted")
            .with_note("this is a bug in platesd: please report it with the file"),
        ]),
    }
}
