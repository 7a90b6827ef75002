//! Tokens: a small hand-written lexer shared by the recovery pre-scan and the
//! error wording, and the checks that turn a number or string token of the
//! grammar into its value (unit suffixes, escapes).
//!
//! The lexer follows the grammar's token rules exactly (same identifier,
//! number, string and comment shapes), so the pre-scan cuts statements where
//! the grammar would see them end.

use crate::diagnostics::{Diagnostic, Span, code};
use crate::syntax::ast::UnitSuffix;

/// What kind of token the lexer found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TokenKind {
    /// `[A-Za-z_][A-Za-z0-9_-]*`
    Word,
    /// A number with whatever suffix follows it (`12`, `-0.5e3`, `12in`).
    Number,
    /// A string; `closed` is false when the line or file ended first.
    String { closed: bool },
    /// One ASCII punctuation byte: `;` `,` `:` `=` `.` `*` and brackets.
    Punct(u8),
    /// Any other character (one, possibly multi-byte).
    Other,
    /// `/*` without its `*/`: the token spans to the end of the source.
    UnterminatedComment,
}

/// A token and where it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Token {
    /// The kind.
    pub kind: TokenKind,
    /// Byte span in the source.
    pub span: Span,
    /// Whether only trivia lies between the previous line break (or the start
    /// of the source) and this token.
    pub line_start: bool,
}

/// A lexer over `src`, starting at a byte offset.
#[derive(Clone, Debug)]
pub(crate) struct Lexer<'a> {
    src: &'a str,
    pos: usize,
    line_start: bool,
    /// Whether a `//` comment ran to the end of the source.
    open_line_comment: bool,
}

fn is_ident_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_'
}

/// Whether `b` may continue an identifier.
pub(crate) fn is_ident_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b == b'-'
}

impl<'a> Lexer<'a> {
    /// A lexer at byte `pos` of `src` (`pos` must be a char boundary).
    pub fn new(src: &'a str, pos: usize) -> Self {
        let line_start =
            pos == 0 || matches!(src.as_bytes().get(pos.wrapping_sub(1)), Some(b'\n' | b'\r'));
        Lexer {
            src,
            pos,
            line_start,
            open_line_comment: false,
        }
    }

    /// Whether the source ends inside a `//` comment (no line break after
    /// it), once the lexer has reached the end: the language server's
    /// cursor context, which has nothing to offer there.
    pub fn ended_in_line_comment(&self) -> bool {
        self.open_line_comment
    }

    fn peek(&self, ahead: usize) -> Option<u8> {
        self.src.as_bytes().get(self.pos + ahead).copied()
    }

    /// Skips whitespace and complete comments. Returns false if an
    /// unterminated block comment starts at the current position.
    fn skip_trivia(&mut self) -> bool {
        let bytes = self.src.as_bytes();
        loop {
            match self.peek(0) {
                // A lone `\r` is a line break too (as in the line index).
                Some(b'\n' | b'\r') => {
                    self.line_start = true;
                    self.pos += 1;
                }
                Some(b' ' | b'\t') => self.pos += 1,
                Some(0xEF) if self.src[self.pos..].starts_with('\u{FEFF}') => self.pos += 3,
                Some(b'/') if self.peek(1) == Some(b'/') => {
                    while self.pos < bytes.len() && !matches!(bytes[self.pos], b'\n' | b'\r') {
                        self.pos += 1;
                    }
                    self.open_line_comment = self.pos == bytes.len();
                }
                Some(b'/') if self.peek(1) == Some(b'*') => {
                    match self.src[self.pos + 2..].find("*/") {
                        Some(end) => {
                            let body = &self.src[self.pos..self.pos + 2 + end];
                            if body.contains(['\n', '\r']) {
                                self.line_start = true;
                            }
                            self.pos += end + 4;
                        }
                        None => return false,
                    }
                }
                _ => return true,
            }
        }
    }

    fn bump_while(&mut self, f: impl Fn(u8) -> bool) {
        while self.peek(0).is_some_and(&f) {
            self.pos += 1;
        }
    }
}

/// Length of the number token starting at `rest`, if one starts there
/// (mirrors the grammar's `number` rule).
fn number_len(rest: &[u8]) -> Option<usize> {
    let mut i = usize::from(rest.first() == Some(&b'-'));
    match (rest.get(i), rest.get(i + 1)) {
        (Some(b), _) if b.is_ascii_digit() => i += 1,
        (Some(b'.'), Some(b)) if b.is_ascii_digit() => i += 2,
        _ => return None,
    }
    while let Some(&b) = rest.get(i) {
        if (b == b'e' || b == b'E') && matches!(rest.get(i + 1), Some(b'+' | b'-')) {
            i += 2;
        } else if b.is_ascii_alphanumeric() || b == b'_' || b == b'.' {
            i += 1;
        } else {
            break;
        }
    }
    Some(i)
}

/// Length of the string token starting with `"` at `rest[0]`, and whether it
/// is closed (mirrors the grammar's `string` rule; a string ends at a line break).
fn string_len(rest: &[u8]) -> (usize, bool) {
    let mut i = 1;
    while let Some(&b) = rest.get(i) {
        match b {
            b'"' => return (i + 1, true),
            b'\n' | b'\r' => return (i, false),
            b'\\' => match rest.get(i + 1) {
                None | Some(b'\n' | b'\r') => return (i + 1, false),
                Some(_) => i += 2,
            },
            _ => i += 1,
        }
    }
    (i, false)
}

impl Iterator for Lexer<'_> {
    type Item = Token;

    fn next(&mut self) -> Option<Token> {
        let closed = self.skip_trivia();
        let start = self.pos;
        let line_start = std::mem::replace(&mut self.line_start, false);
        let rest = &self.src.as_bytes()[start..];
        let first = *rest.first()?;
        let kind = if !closed {
            self.pos = self.src.len();
            TokenKind::UnterminatedComment
        } else if is_ident_start(first) {
            self.bump_while(is_ident_char);
            TokenKind::Word
        } else if let Some(len) = number_len(rest) {
            self.pos += len;
            TokenKind::Number
        } else if first == b'"' {
            let (len, closed) = string_len(rest);
            // A `\` may be followed by a multi-byte character: keep the
            // position on a char boundary.
            let mut end = start + len;
            while !self.src.is_char_boundary(end) {
                end += 1;
            }
            self.pos = end;
            TokenKind::String { closed }
        } else if b";,:=.*()[]{}".contains(&first) {
            self.pos += 1;
            TokenKind::Punct(first)
        } else {
            let width = self.src[start..].chars().next().map_or(1, char::len_utf8);
            self.pos += width;
            TokenKind::Other
        };
        Some(Token {
            kind,
            span: Span::new(start, self.pos),
            line_start,
        })
    }
}

/// A number token resolved: its value and unit, or the diagnostic that
/// explains why it is not one (boxed: the error path is the rare one).
pub(crate) fn number(text: &str, span: Span) -> Result<(f64, Option<UnitSuffix>), Box<Diagnostic>> {
    let bytes = text.as_bytes();
    let digits = |from: usize| {
        from + bytes[from..]
            .iter()
            .take_while(|b| b.is_ascii_digit())
            .count()
    };
    let sign = usize::from(bytes.first() == Some(&b'-'));
    let int_end = digits(sign);
    let mut end = int_end;
    if int_end > sign && bytes.get(end) == Some(&b'.') && digits(end + 1) > end + 1 {
        end = digits(end + 1);
    }
    if int_end > sign && matches!(bytes.get(end), Some(b'e' | b'E')) {
        let exp_digits = end + 1 + usize::from(matches!(bytes.get(end + 1), Some(b'+' | b'-')));
        if digits(exp_digits) > exp_digits {
            end = digits(exp_digits);
        }
    }
    let malformed = |note: &str| {
        Diagnostic::error(code::BAD_NUMBER, span, format!("malformed number `{text}`"))
            .with_label("not a number")
            .with_note(note.to_string())
    };
    if int_end == sign {
        return Err(Box::new(malformed(&format!(
            "write a digit before the decimal point: `{}0{}`",
            &text[..sign],
            &text[sign..]
        ))));
    }
    let suffix = &text[end..];
    let unit = match suffix {
        "" => None,
        "mm" => Some(UnitSuffix::Mm),
        "cm" => Some(UnitSuffix::Cm),
        "m" => Some(UnitSuffix::M),
        "deg" => Some(UnitSuffix::Deg),
        "rad" => Some(UnitSuffix::Rad),
        _ => return Err(Box::new(bad_suffix(text, end, suffix, span))),
    };
    let value: f64 = text[..end].parse().map_err(|_| {
        Box::new(malformed(
            "write digits with an optional fraction and exponent, e.g. `2.5e-2`",
        ))
    })?;
    if !value.is_finite() {
        return Err(Box::new(
            Diagnostic::error(
                code::BAD_NUMBER,
                span,
                format!("the number `{}` is too large", &text[..end]),
            )
            .with_label("does not fit in a 64-bit float")
            .with_note("numbers must lie within ±1.8e308"),
        ));
    }
    Ok((value, unit))
}

/// The diagnostic for a number whose text after the numeric part is not a unit.
fn bad_suffix(text: &str, end: usize, suffix: &str, span: Span) -> Diagnostic {
    let bytes = suffix.as_bytes();
    let exponent_without_digits = matches!(bytes, [b'e' | b'E'] | [b'e' | b'E', b'+' | b'-', ..]);
    if exponent_without_digits {
        return Diagnostic::error(code::BAD_NUMBER, span, format!("malformed number `{text}`"))
            .with_label("the exponent has no digits")
            .with_note("write digits after the exponent, e.g. `1e3` or `2.5E-2`");
    }
    if !bytes[0].is_ascii_alphabetic() {
        let note = if bytes[0] == b'.' && !text[..end].contains('.') {
            "write digits after the decimal point, e.g. `1.0`"
        } else {
            "write digits with an optional fraction and exponent, e.g. `12`, `-0.5`, `2.5e-2`"
        };
        return Diagnostic::error(code::BAD_NUMBER, span, format!("malformed number `{text}`"))
            .with_label("not a number")
            .with_note(note);
    }
    let suffix_span = Span::new(span.start + end, span.end);
    let mut d = Diagnostic::error(code::BAD_UNIT, suffix_span, format!("unknown unit `{suffix}`"))
        .with_label("not a unit")
        .with_note("units are `mm`, `cm`, `m` (lengths) and `deg`, `rad` (angles), written right after the number");
    let close = ["mm", "cm", "m", "deg", "rad"]
        .into_iter()
        .map(|u| (strsim::osa_distance(u, &suffix.to_ascii_lowercase()), u))
        .filter(|(d, _)| *d <= 1)
        .min_by_key(|(d, _)| *d)
        .map(|(_, u)| u);
    if let Some(unit) = close {
        d = d.with_note(format!("did you mean `{unit}`?"));
    }
    d
}

/// A closed string token (quotes included) resolved to its value; bad escapes
/// are reported, each at its own span.
pub(crate) fn string(text: &str, span: Span, diags: &mut Vec<Diagnostic>) -> String {
    let inner = text
        .strip_prefix('"')
        .and_then(|t| t.strip_suffix('"'))
        .unwrap_or(text);
    let mut value = String::with_capacity(inner.len());
    let mut chars = inner.char_indices();
    while let Some((i, c)) = chars.next() {
        if c != '\\' {
            value.push(c);
            continue;
        }
        match chars.next() {
            Some((_, e @ ('"' | '\\'))) => value.push(e),
            Some((j, e)) => {
                let start = span.start + 1 + i;
                let end = span.start + 1 + j + e.len_utf8();
                let shown: String = e.escape_debug().collect();
                diags.push(
                    Diagnostic::error(
                        code::BAD_ESCAPE,
                        Span::new(start, end),
                        format!("unknown escape `\\{shown}` in a string"),
                    )
                    .with_label("not an escape")
                    .with_note(
                        "only `\\\"` and `\\\\` are escapes; write other characters as they are",
                    ),
                );
            }
            None => value.push('\\'),
        }
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<(TokenKind, &str)> {
        Lexer::new(src, 0)
            .map(|t| (t.kind, &src[t.span.start..t.span.end]))
            .collect()
    }

    #[test]
    fn a_line_comment_at_the_end_is_told() {
        let ended = |src: &str| {
            let mut lexer = Lexer::new(src, 0);
            lexer.by_ref().for_each(drop);
            lexer.ended_in_line_comment()
        };
        assert!(ended("a; // b"));
        assert!(!ended("a; // b\n"));
        assert!(!ended("a; // b\rc"));
        assert!(!ended("a; /* // */"));
        assert!(!ended("\"//\""));
    }

    #[test]
    fn lexes_the_token_shapes() {
        use TokenKind::*;
        assert_eq!(
            kinds("box.1 -0.5 1e-3m \"a\\\"b\" é ; // x\n/* y */ z-2"),
            vec![
                (Word, "box"),
                (Number, ".1"),
                (Number, "-0.5"),
                (Number, "1e-3m"),
                (String { closed: true }, "\"a\\\"b\""),
                (Other, "é"),
                (Punct(b';'), ";"),
                (Word, "z-2"),
            ]
        );
        assert_eq!(
            kinds("\"abc\nx"),
            vec![(String { closed: false }, "\"abc"), (Word, "x")]
        );
        assert_eq!(
            kinds("a /* b"),
            vec![(Word, "a"), (UnterminatedComment, "/* b")]
        );
        assert_eq!(kinds("\"\\é"), vec![(String { closed: false }, "\"\\é")]);
    }

    #[test]
    fn marks_tokens_that_start_a_line() {
        let starts: Vec<bool> = Lexer::new("a b\n c /*\n*/ d e", 0)
            .map(|t| t.line_start)
            .collect();
        assert_eq!(starts, vec![true, false, true, true, false]);
    }

    #[test]
    fn resolves_numbers_and_units() {
        let n = |t: &str| number(t, Span::new(0, t.len()));
        assert_eq!(n("12").ok(), Some((12.0, None)));
        assert_eq!(n("-0.5").ok(), Some((-0.5, None)));
        assert_eq!(n("1e3").ok(), Some((1000.0, None)));
        assert_eq!(n("2.5E-2").ok(), Some((0.025, None)));
        assert_eq!(n("1m").ok(), Some((1.0, Some(UnitSuffix::M))));
        assert_eq!(n("1mm").ok(), Some((1.0, Some(UnitSuffix::Mm))));
        assert_eq!(n("1e3m").ok(), Some((1000.0, Some(UnitSuffix::M))));
        assert_eq!(n("30deg").ok(), Some((30.0, Some(UnitSuffix::Deg))));
        assert_eq!(n("0.5rad").ok(), Some((0.5, Some(UnitSuffix::Rad))));
        assert_eq!(n("12cm").ok(), Some((12.0, Some(UnitSuffix::Cm))));
        let err = |t: &str| n(t).err().map(|d| (d.code, d.span));
        assert_eq!(err("12in"), Some((code::BAD_UNIT, Span::new(2, 4))));
        assert_eq!(err("1em"), Some((code::BAD_UNIT, Span::new(1, 3))));
        assert_eq!(err("1e"), Some((code::BAD_NUMBER, Span::new(0, 2))));
        assert_eq!(err("1e+"), Some((code::BAD_NUMBER, Span::new(0, 3))));
        assert_eq!(err("1."), Some((code::BAD_NUMBER, Span::new(0, 2))));
        assert_eq!(err(".5"), Some((code::BAD_NUMBER, Span::new(0, 2))));
        assert_eq!(err("1.2.3"), Some((code::BAD_NUMBER, Span::new(0, 5))));
        assert_eq!(err("1e999"), Some((code::BAD_NUMBER, Span::new(0, 5))));
        let d = n("3mn").err();
        assert_eq!(
            d.map(|d| d.notes)
                .unwrap_or_default()
                .last()
                .map(String::as_str),
            Some("did you mean `mm`?")
        );
    }

    #[test]
    fn resolves_escapes() {
        let mut diags = Vec::new();
        assert_eq!(
            string(r#""a\"b\\c""#, Span::new(10, 19), &mut diags),
            "a\"b\\c"
        );
        assert!(diags.is_empty());
        assert_eq!(string("\"x\\né\\é\"", Span::new(0, 10), &mut diags), "xé");
        let spans: Vec<_> = diags.iter().map(|d| (d.code, d.span)).collect();
        assert_eq!(
            spans,
            vec![
                (code::BAD_ESCAPE, Span::new(2, 4)),
                (code::BAD_ESCAPE, Span::new(6, 9))
            ]
        );
    }
}
