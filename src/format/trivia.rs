//! The token stream with its comments attached.
//!
//! The syntax tree drops comments, so the formatter works from the lexer's
//! tokens. The lexer skips trivia (whitespace and complete comments), so the
//! text between two consecutive tokens holds nothing else: scanning that gap
//! finds every comment, with the line breaks around it. Each comment is then
//! attached to a token:
//!
//! - a comment that starts on the line of the previous token, with a line
//!   break after it somewhere in the gap, *trails* that token (it is printed
//!   at the end of the token's output line);
//! - any other comment *leads* the next token: either on a line of its own
//!   (`own_line`), or inline (`a /* c */ b`).

use std::borrow::Cow;
use std::ops::Range;

use crate::syntax::lexical::{Lexer, TokenKind};

/// Marks a bracket without a partner in [`Stream::partner`].
pub(super) const UNMATCHED: usize = usize::MAX;

/// Whether a comment is `// …` or `/* … */`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum CommentKind {
    Line,
    Block,
}

/// One comment and the line breaks around it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Comment<'a> {
    /// The text, delimiters included, with trailing whitespace removed from
    /// each of its lines (a `\r` of a CRLF file included).
    pub text: Cow<'a, str>,
    pub kind: CommentKind,
    /// Only whitespace between the previous line break (or the start of the
    /// file) and the comment.
    pub own_line: bool,
    /// At least one empty line between the comment and what precedes it.
    pub blank_before: bool,
    /// A line break between the comment and what follows it.
    pub newline_after: bool,
}

/// A token and its comments.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Tok<'a> {
    pub kind: TokenKind,
    /// The token's text, exactly as written.
    pub text: &'a str,
    /// Byte offset of the token in the source.
    pub start: usize,
    /// Comments before the token (indices into [`Stream::comments`]).
    pub leading: Range<usize>,
    /// Comments after the token on its line.
    pub trailing: Range<usize>,
    /// At least one empty line directly before the token (after its leading
    /// comments).
    pub blank_before: bool,
}

impl Tok<'_> {
    /// Whether the token is the punctuation byte `b`.
    pub fn is(&self, b: u8) -> bool {
        self.kind == TokenKind::Punct(b)
    }
}

/// A whole source as tokens and comments.
#[derive(Clone, Debug, Default)]
pub(super) struct Stream<'a> {
    pub toks: Vec<Tok<'a>>,
    /// Every comment, in source order.
    pub comments: Vec<Comment<'a>>,
    /// The comments after the last token, on lines of their own.
    pub end: Range<usize>,
    /// For each token, the index of its matching bracket, or [`UNMATCHED`].
    pub partner: Vec<usize>,
}

/// A comment found in a gap, before it is attached.
struct Raw<'a> {
    text: &'a str,
    kind: CommentKind,
    /// Line breaks in the whitespace between the previous comment (or token)
    /// and this one.
    newlines_before: usize,
    /// Line breaks in the whitespace after it, up to the next comment or token.
    newlines_after: usize,
}

impl<'a> Stream<'a> {
    /// Lexes `src` and attaches its comments. `src` must be free of lexical
    /// errors (no unterminated comment): the formatter only runs on sources
    /// that parsed without errors.
    pub fn new(src: &'a str) -> Self {
        let mut stream = Stream::default();
        let mut raw = Vec::new();
        let mut prev_end = 0;
        for tok in Lexer::new(src, 0) {
            let span = tok.span;
            let trailing_newlines = gap(src, prev_end, span.start, &mut raw);
            let leading_start = stream.attach(&mut raw, false);
            stream.toks.push(Tok {
                kind: tok.kind,
                text: src.get(span.start..span.end).unwrap_or(""),
                start: span.start,
                leading: leading_start..stream.comments.len(),
                trailing: stream.comments.len()..stream.comments.len(),
                blank_before: trailing_newlines >= 2,
            });
            prev_end = span.end;
        }
        gap(src, prev_end, src.len(), &mut raw);
        let end_start = stream.attach(&mut raw, true);
        stream.end = end_start..stream.comments.len();
        stream.partner = partners(&stream.toks);
        stream
    }

    /// Attaches the comments of one gap: those that trail the last token so
    /// far, then those that lead what follows (the next token, or the end of
    /// the file when `at_end`). Returns where the leading ones start.
    fn attach(&mut self, raw: &mut Vec<Raw<'a>>, at_end: bool) -> usize {
        let has_prev = !self.toks.is_empty();
        let mut i = 0;
        if has_prev {
            // Comments on the previous token's line trail it if the line ends
            // before the next token; otherwise they sit inline before it.
            let same_line = raw.iter().take_while(|c| c.newlines_before == 0).count();
            let line_ends = at_end || raw.iter().any(|c| c.newlines_before + c.newlines_after > 0);
            if line_ends && same_line > 0 {
                let start = self.comments.len();
                for c in &raw[..same_line] {
                    self.comments.push(comment(c, false, false));
                }
                if let Some(last) = self.toks.last_mut() {
                    last.trailing = start..self.comments.len();
                }
                i = same_line;
            }
        }
        let start = self.comments.len();
        for (k, c) in raw.iter().enumerate().skip(i) {
            // The first comment of the file starts its line; so does any
            // comment after a line break.
            let own_line = c.newlines_before > 0 || (!has_prev && k == 0);
            self.comments
                .push(comment(c, own_line, own_line && c.newlines_before >= 2));
        }
        raw.clear();
        start
    }
}

/// A [`Comment`] from a raw one.
fn comment<'a>(c: &Raw<'a>, own_line: bool, blank_before: bool) -> Comment<'a> {
    Comment {
        text: normalise(c.text),
        kind: c.kind,
        own_line,
        blank_before,
        newline_after: c.newlines_after > 0 || c.kind == CommentKind::Line,
    }
}

/// Removes trailing whitespace from each line of a comment (only a
/// multi-line block comment can have any inside it).
fn normalise(text: &str) -> Cow<'_, str> {
    let trimmed = text.trim_end();
    if !trimmed.contains('\n') {
        return Cow::Borrowed(trimmed);
    }
    if !trimmed.lines().any(|l| l.len() != l.trim_end().len()) {
        return Cow::Borrowed(trimmed);
    }
    let lines: Vec<&str> = trimmed.lines().map(str::trim_end).collect();
    Cow::Owned(lines.join("\n"))
}

/// Scans the trivia in `src[from..to]`, pushing its comments onto `out`;
/// returns the number of line breaks after the last comment (or in the
/// whole gap if it holds none).
fn gap<'a>(src: &'a str, from: usize, to: usize, out: &mut Vec<Raw<'a>>) -> usize {
    let Some(text) = src.get(from..to) else {
        return 0;
    };
    let bytes = text.as_bytes();
    let mut newlines = 0;
    let mut i = 0;
    while i < bytes.len() {
        let (kind, len) = match (bytes[i], bytes.get(i + 1)) {
            // `\r\n` is one line break, a lone `\r` one too.
            (b'\r', Some(b'\n')) => {
                i += 1;
                continue;
            }
            (b'\n' | b'\r', _) => {
                newlines += 1;
                i += 1;
                continue;
            }
            (b'/', Some(b'/')) => (
                CommentKind::Line,
                text[i..].find(['\n', '\r']).unwrap_or(text.len() - i),
            ),
            (b'/', Some(b'*')) => (
                CommentKind::Block,
                text[i + 2..].find("*/").map_or(text.len() - i, |e| e + 4),
            ),
            // Other whitespace, or a byte order mark.
            _ => {
                i += 1;
                continue;
            }
        };
        if let Some(last) = out.last_mut() {
            last.newlines_after = newlines;
        }
        out.push(Raw {
            text: &text[i..i + len],
            kind,
            newlines_before: newlines,
            newlines_after: 0,
        });
        newlines = 0;
        i += len;
    }
    if let Some(last) = out.last_mut() {
        last.newlines_after = newlines;
    }
    newlines
}

/// Pairs each opening bracket with its closing one. A bracket closed by the
/// wrong kind stays unmatched (it cannot happen in a source that parsed).
fn partners(toks: &[Tok<'_>]) -> Vec<usize> {
    let mut partner = vec![UNMATCHED; toks.len()];
    let mut open: Vec<usize> = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        let opener = match t.kind {
            TokenKind::Punct(b')') => b'(',
            TokenKind::Punct(b']') => b'[',
            TokenKind::Punct(b'}') => b'{',
            TokenKind::Punct(b'(' | b'[' | b'{') => {
                open.push(i);
                continue;
            }
            _ => continue,
        };
        if let Some(&o) = open.last()
            && toks[o].is(opener)
        {
            open.pop();
            partner[o] = i;
            partner[i] = o;
        }
    }
    partner
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (token text, leading comments, trailing comments) per token.
    fn attached(src: &str) -> Vec<(&str, Vec<String>, Vec<String>)> {
        let s = Stream::new(src);
        let texts = |r: &Range<usize>| -> Vec<String> {
            s.comments[r.clone()]
                .iter()
                .map(|c| c.text.to_string())
                .collect()
        };
        s.toks
            .iter()
            .map(|t| (t.text, texts(&t.leading), texts(&t.trailing)))
            .collect()
    }

    #[test]
    fn attaches_trailing_and_leading_comments() {
        let got = attached("a /* x */ b; // t\n// own\nc /* y */\n/* z */ d");
        let v = |xs: &[&str]| xs.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(
            got,
            vec![
                ("a", v(&[]), v(&[])),
                ("b", v(&["/* x */"]), v(&[])),
                (";", v(&[]), v(&["// t"])),
                ("c", v(&["// own"]), v(&["/* y */"])),
                ("d", v(&["/* z */"]), v(&[])),
            ]
        );
    }

    #[test]
    fn records_line_breaks_around_comments() {
        let s = Stream::new("a;\n\n// one\n/* two */ b;\r\n\r\nc; // end   \r\n\n// last\n");
        let c = &s.comments;
        assert_eq!(c.len(), 4);
        assert!(c[0].own_line && c[0].blank_before && c[0].newline_after);
        assert!(c[1].own_line && !c[1].blank_before && !c[1].newline_after);
        assert_eq!(c[2].text, "// end");
        assert!(!c[2].own_line);
        assert!(c[3].own_line && c[3].blank_before);
        assert_eq!(s.end, 3..4);
        assert!(s.toks[4].blank_before, "the blank line before `c`");
    }

    #[test]
    fn a_comment_at_the_end_of_the_file_trails_the_last_token() {
        let s = Stream::new("a; /* x */");
        assert_eq!(s.toks[1].trailing, 0..1);
        assert!(s.end.is_empty());
        let s = Stream::new("/* only */");
        assert!(s.toks.is_empty());
        assert!(s.comments[0].own_line);
        assert_eq!(s.end, 0..1);
    }

    #[test]
    fn trims_trailing_whitespace_inside_block_comments() {
        let s = Stream::new("/* a  \r\n   b\t\n*/ x");
        assert_eq!(s.comments[0].text, "/* a\n   b\n*/");
    }

    #[test]
    fn pairs_brackets() {
        let s = Stream::new("f([a], (b)) ]");
        assert_eq!(s.partner[1], 9);
        assert_eq!(s.partner[9], 1);
        assert_eq!(s.partner[2], 4);
        assert_eq!(s.partner[6], 8);
        assert_eq!(s.partner[10], UNMATCHED);
    }
}
