//! The `.plates` syntax: a pest grammar (`grammar/plates.pest`) and a typed
//! syntax tree with byte spans.
//!
//! [`parse`] never fails: it returns the statements that parsed and a
//! diagnostic for each one that did not. How it gets there:
//!
//! 1. `recover` cuts the source into statements with a small lexer (strings
//!    and comments respected), reporting unterminated strings and comments
//!    and too deep a nesting on the way;
//! 2. `parser` hands each statement to the grammar and walks the result into
//!    [`ast`] nodes, checking numbers, units and escapes;
//! 3. `errors` words pest's failures for users.

#[expect(
    clippy::large_enum_variant,
    reason = "a syntax tree is built once and walked; boxing the large variants \
              would only make the lowering's pattern matching clumsier"
)]
pub mod ast;
mod errors;
pub(crate) mod lexical;
mod parser;
mod recover;

pub use recover::STATEMENT_KEYWORDS;

/// How many leading and trailing bytes `old` and `new` share (the
/// trailing ones never overlapping the leading ones): the one place an
/// edit is found from two texts, for the engine's re-parse and the
/// editor's rebasing alike.
pub fn common_ends(old: &[u8], new: &[u8]) -> (usize, usize) {
    let prefix = common_prefix(old, new);
    (
        prefix,
        common_suffix(old, new, old.len().min(new.len()) - prefix),
    )
}

/// How many leading bytes `old` and `new` share.
pub fn common_prefix(old: &[u8], new: &[u8]) -> usize {
    old.iter().zip(new).take_while(|(x, y)| x == y).count()
}

/// How many trailing bytes `old` and `new` share, at most `room`.
pub fn common_suffix(old: &[u8], new: &[u8], room: usize) -> usize {
    old.iter()
        .rev()
        .zip(new.iter().rev())
        .take(room)
        .take_while(|(x, y)| x == y)
        .count()
}

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod tests;

use crate::diagnostics::{Diagnostic, Span, code};

/// The most errors reported for one file. Past the first dozens, errors are
/// usually consequences of the first ones (a missing quote or bracket), and a
/// wall of them hides the one worth fixing; the cap also bounds the work done
/// on a garbage input. When it is reached, one `P0108` diagnostic says so and
/// parsing stops.
pub const MAX_ERRORS: usize = 100;

/// The deepest bracket nesting accepted (lists, points, argument lists all
/// count). Real models nest a handful of levels (a sequence of modules of
/// modules); the limit keeps the grammar's recursion, and the lowering's, far
/// from the stack's end on any thread. Deeper input is rejected with `P0901`
/// before the grammar sees it.
pub const MAX_NESTING: usize = 64;

/// The largest source accepted, in bytes (16 MiB). A model file is text
/// written by hand or by a script, some kilobytes; a larger one is almost
/// certainly the wrong file (a mesh, a binary), and parsing it would only
/// produce a wall of errors slowly. Rejected with `P0901`.
pub const MAX_SOURCE_BYTES: usize = 16 * 1024 * 1024;

/// The result of [`parse`]: the statements that parsed, and what went wrong
/// with the others.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Parsed {
    /// The statements free of syntax errors, in source order.
    pub file: ast::File,
    /// Syntax errors, in source order; spans are byte offsets into the source.
    pub diagnostics: Vec<Diagnostic>,
}

/// Parses a `.plates` source. Never fails and never panics: a statement with
/// an error is left out of the tree and reported, and the following ones are
/// still parsed.
pub fn parse(source: &str) -> Parsed {
    let mut sink = Sink::default();
    let mut file = ast::File::default();
    if source.len() > MAX_SOURCE_BYTES {
        sink.push(
            Diagnostic::error(
                code::LIMIT_EXCEEDED,
                Span::new(0, 0),
                "the file is too large to be a model",
            )
            .with_label(format!("{} bytes", source.len()))
            .with_note(format!(
                "a `.plates` file may hold at most {MAX_SOURCE_BYTES} bytes (16 MiB)"
            )),
        );
        return Parsed {
            file,
            diagnostics: sink.diagnostics,
        };
    }
    'chunks: for chunk in recover::split(source) {
        let mut diags = chunk.diagnostics.clone();
        let statement = if chunk.parse {
            parser::statement(source, &chunk, &mut diags)
        } else {
            None
        };
        match statement {
            Some(statement) => file.statements.push(statement),
            None => file
                .unparsed_names
                .extend(parser::declared_name(source, &chunk)),
        }
        for d in diags {
            if !sink.push(d) {
                break 'chunks;
            }
        }
    }
    Parsed {
        file,
        diagnostics: sink.diagnostics,
    }
}

/// The one statement of `source[lo..hi]`, parsed as [`parse`] would parse
/// it in place (spans are offsets into `source`), if that range cuts into
/// exactly one statement and it parses without a single diagnostic; else
/// `None`. For reparsing one edited statement: `lo` must be where the
/// previous statement ended (or 0), so that the cut starts outside any
/// string or comment; the caller checks what follows the statement up to
/// `hi` (which the range ends, not the file).
pub(crate) fn statement_at(source: &str, lo: usize, hi: usize) -> Option<ast::Statement> {
    let window = source.get(lo..hi)?;
    let mut chunks = recover::split(window).into_iter();
    let (mut chunk, None) = (chunks.next()?, chunks.next()) else {
        return None;
    };
    if !chunk.parse || !chunk.diagnostics.is_empty() {
        return None;
    }
    chunk.span = Span::new(chunk.span.start + lo, chunk.span.end + lo);
    let mut diags = Vec::new();
    let statement = parser::statement(source, &chunk, &mut diags)?;
    diags.is_empty().then_some(statement)
}

/// Collects diagnostics up to [`MAX_ERRORS`] errors.
#[derive(Default)]
struct Sink {
    diagnostics: Vec<Diagnostic>,
    errors: usize,
    full: bool,
}

impl Sink {
    /// Adds `d`; returns false once the error limit is reached (then `d` is
    /// replaced by the one `P0108` diagnostic, at its place).
    fn push(&mut self, d: Diagnostic) -> bool {
        if self.full {
            return false;
        }
        if d.is_error() && self.errors == MAX_ERRORS {
            self.full = true;
            self.diagnostics.push(
                Diagnostic::error(code::TOO_MANY_ERRORS, d.span, format!("too many errors: stopping after {MAX_ERRORS}"))
                    .with_label("later problems are not reported")
                    .with_note("fix the errors above, then check again; later errors are often consequences of the first ones"),
            );
            return false;
        }
        self.errors += usize::from(d.is_error());
        self.diagnostics.push(d);
        true
    }
}
