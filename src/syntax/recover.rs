//! Error recovery: cutting a source into statements before the grammar sees it.
//!
//! pest stops at the first error of its input. Handing it one statement at a
//! time lets a file report an error per broken statement, and keeps every
//! good statement. A statement ends at a `;` outside brackets, or at the `}`
//! that closes a `joints` block. So that a missing `;` or an unclosed bracket
//! cannot swallow the rest of the file, a statement also ends before a line
//! that starts like a statement (a statement keyword followed by what that
//! statement takes next: a name, a string, `(`, `[` or `{`); no valid
//! statement has such a line inside it, since keywords cannot be names.
//!
//! The pre-scan also reports what it sees better than the grammar would: an
//! unterminated string or block comment, and nesting deeper than
//! [`MAX_NESTING`](super::MAX_NESTING) (checked here so that pest's recursion
//! never goes deep).

use crate::diagnostics::{Diagnostic, Span, code};
use crate::syntax::MAX_NESTING;
use crate::syntax::lexical::{Lexer, TokenKind};

/// The keywords that start a statement, in the order of LANGUAGE.md.
pub const STATEMENT_KEYWORDS: [&str; 11] = [
    "units",
    "tolerance",
    "import",
    "plate",
    "module",
    "sequence",
    "joints",
    "contact",
    "machine",
    "robot",
    "output",
];

/// One statement's text, as far as the pre-scan can tell.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Chunk {
    /// From the statement's first token to its last (trivia excluded).
    pub span: Span,
    /// Errors the pre-scan found in it.
    pub diagnostics: Vec<Diagnostic>,
    /// Whether to hand it to the grammar: false when a pre-scan error (an
    /// unterminated string, too deep a nesting) would only make the grammar
    /// report a confusing second error for the same mistake.
    pub parse: bool,
    /// Whether it directly follows a `joints { … }` block (for the hint that
    /// the block takes no `;`).
    pub follows_joints: bool,
}

/// A chunk being collected.
struct Open {
    chunk: Chunk,
    depth: usize,
    /// Whether the nesting limit was already reported (once per chunk).
    too_deep: bool,
    joints: bool,
}

/// Cuts `source` into statement chunks, in order.
pub(crate) fn split(source: &str) -> Vec<Chunk> {
    let mut chunks = Vec::new();
    let mut open: Option<Open> = None;
    let mut last_was_joints = false;
    let mut lexer = Lexer::new(source, 0);
    while let Some(tok) = lexer.next() {
        if tok.kind == TokenKind::UnterminatedComment {
            if let Some(o) = open.take() {
                chunks.push(o.chunk);
            }
            chunks.push(Chunk {
                span: tok.span,
                diagnostics: vec![
                    Diagnostic::error(
                        code::UNTERMINATED_COMMENT,
                        Span::new(tok.span.start, tok.span.start + 2),
                        "unterminated block comment",
                    )
                    .with_label("this comment is never closed")
                    .with_note("close it with `*/`; block comments do not nest"),
                ],
                parse: false,
                follows_joints: false,
            });
            break;
        }
        let text = &source[tok.span.start..tok.span.end];
        if open.is_some()
            && tok.line_start
            && starts_statement(text, tok.kind, &lexer)
            && let Some(o) = open.take()
        {
            last_was_joints = o.joints;
            chunks.push(o.chunk);
        }
        let o = open.get_or_insert_with(|| {
            let follows_joints = std::mem::take(&mut last_was_joints);
            Open {
                chunk: Chunk {
                    span: tok.span,
                    diagnostics: Vec::new(),
                    parse: true,
                    follows_joints,
                },
                depth: 0,
                too_deep: false,
                joints: tok.kind == TokenKind::Word && text == "joints",
            }
        });
        o.chunk.span.end = tok.span.end;
        let mut done = false;
        match tok.kind {
            TokenKind::Punct(b'(' | b'[' | b'{') => {
                o.depth += 1;
                if o.depth > MAX_NESTING && !o.too_deep {
                    o.too_deep = true;
                    o.chunk.parse = false;
                    o.chunk.diagnostics.push(
                        Diagnostic::error(code::LIMIT_EXCEEDED, tok.span, "brackets nested too deeply")
                            .with_label(format!("more than {MAX_NESTING} levels deep"))
                            .with_note(format!("lists, points and argument lists nest at most {MAX_NESTING} levels deep")),
                    );
                }
            }
            TokenKind::Punct(b')' | b']') => o.depth = o.depth.saturating_sub(1),
            TokenKind::Punct(b'}') => {
                o.depth = o.depth.saturating_sub(1);
                done = o.joints && o.depth == 0;
            }
            TokenKind::Punct(b';') => done = o.depth == 0,
            TokenKind::String { closed: false } => {
                o.chunk.parse = false;
                o.chunk.diagnostics.push(
                    Diagnostic::error(code::UNTERMINATED_STRING, tok.span, "unterminated string")
                        .with_label("this string is never closed")
                        .with_note(
                            "close it with `\"` on the same line; strings do not span lines",
                        ),
                );
            }
            _ => {}
        }
        if done && let Some(o) = open.take() {
            last_was_joints = o.joints;
            chunks.push(o.chunk);
        }
    }
    if let Some(o) = open {
        chunks.push(o.chunk);
    }
    chunks
}

/// Whether a token that starts a line also starts a statement: a statement
/// keyword followed by what that statement takes next.
fn starts_statement(text: &str, kind: TokenKind, lexer: &Lexer<'_>) -> bool {
    if kind != TokenKind::Word || !STATEMENT_KEYWORDS.contains(&text) {
        return false;
    }
    matches!(
        lexer.clone().next().map(|t| t.kind),
        Some(TokenKind::Word | TokenKind::String { .. } | TokenKind::Punct(b'(' | b'[' | b'{'))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(src: &str) -> Vec<&str> {
        split(src)
            .iter()
            .map(|c| &src[c.span.start..c.span.end])
            .collect()
    }

    #[test]
    fn cuts_at_semicolons_and_joints_blocks() {
        let src = "units mm; // c\n joints { a: b; c: d(x: 1); }\n contact(a, b): none;  ";
        assert_eq!(
            texts(src),
            vec![
                "units mm;",
                "joints { a: b; c: d(x: 1); }",
                "contact(a, b): none;"
            ]
        );
    }

    #[test]
    fn ignores_semicolons_in_strings_comments_and_brackets() {
        let src = "output \";\"; /* ; */ machine m(a: [1; 2]); plate";
        assert_eq!(
            texts(src),
            vec!["output \";\";", "machine m(a: [1; 2]);", "plate"]
        );
    }

    #[test]
    fn resynchronises_at_a_line_that_starts_a_statement() {
        let src = "units mm\nplate a = extrude(outline: [(0, 0, 0)\nmodule m = [a];\nimport \"x\" as b(\n  units: m);";
        assert_eq!(
            texts(src),
            vec![
                "units mm",
                "plate a = extrude(outline: [(0, 0, 0)",
                "module m = [a];",
                "import \"x\" as b(\n  units: m);"
            ]
        );
    }

    #[test]
    fn reports_unterminated_strings_and_comments() {
        let src = "output \"dir;\nunits mm /* never";
        let chunks = split(src);
        assert_eq!(chunks.len(), 3);
        assert!(!chunks[0].parse);
        assert_eq!(chunks[0].diagnostics[0].code, code::UNTERMINATED_STRING);
        assert_eq!(chunks[0].diagnostics[0].span, Span::new(7, 12));
        assert!(chunks[1].parse);
        assert_eq!(&src[chunks[1].span.start..chunks[1].span.end], "units mm");
        assert_eq!(chunks[2].diagnostics[0].code, code::UNTERMINATED_COMMENT);
        assert_eq!(chunks[2].diagnostics[0].span, Span::new(22, 24));
    }

    #[test]
    fn limits_nesting() {
        let deep = format!("sequence {};", "[".repeat(10_000));
        let chunks = split(&deep);
        assert_eq!(chunks.len(), 1);
        assert!(!chunks[0].parse);
        let d = &chunks[0].diagnostics;
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].code, code::LIMIT_EXCEEDED);
        assert_eq!(d[0].span, Span::new(9 + MAX_NESTING, 10 + MAX_NESTING));
        // Reported once per statement, however often the limit is crossed.
        let twice = format!(
            "sequence [{0}{1}, {0}{1}];",
            "[".repeat(MAX_NESTING),
            "]".repeat(MAX_NESTING)
        );
        assert_eq!(split(&twice)[0].diagnostics.len(), 1);
    }

    #[test]
    fn notes_a_semicolon_after_a_joints_block() {
        let chunks = split("joints { }; units mm;");
        assert_eq!(chunks.len(), 3);
        assert!(chunks[1].follows_joints);
        assert!(!chunks[2].follows_joints);
    }
}
