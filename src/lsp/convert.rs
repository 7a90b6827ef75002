//! The one place where byte spans meet editor positions, and file paths meet
//! URIs.
//!
//! The pipeline speaks byte offsets ([`Span`]); the editor speaks lines and
//! columns in the encoding negotiated at `initialize` (UTF-8 bytes when the
//! client offers it, else UTF-16 code units, the protocol's default). Each
//! encoding has its own column type ([`Utf8LineCol`] here,
//! [`WideLineCol`] in `line_index`), so that a column of one can never be
//! passed as the other; [`Positions`] is the only code that turns one into
//! an LSP [`Position`].
//!
//! [`Rebase`] maps spans of the text a solve was made from onto the text the
//! editor has now, which differs while a solve is pending or while the text
//! has a syntax error and the last good model is shown.

use std::path::{Component, Path, PathBuf};
use std::str::FromStr;

use tower_lsp_server::ls_types::{Position, PositionEncodingKind, Range, Uri};

use crate::diagnostics::Span;
use crate::line_index::{LineIndex, WideLineCol};

/// How the client counts columns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// UTF-8 code units (bytes).
    Utf8,
    /// UTF-16 code units: the protocol's default, for clients that offer
    /// nothing else.
    #[default]
    Utf16,
}

impl Encoding {
    /// The encoding to use, given what the client offers
    /// (`general.positionEncodings`): UTF-8 when offered, since it is what
    /// our spans count and costs no conversion; otherwise UTF-16, which
    /// every client must support.
    pub fn negotiate(offered: Option<&[PositionEncodingKind]>) -> Encoding {
        match offered {
            Some(kinds) if kinds.contains(&PositionEncodingKind::UTF8) => Encoding::Utf8,
            _ => Encoding::Utf16,
        }
    }

    /// The protocol's name for it, for the server capabilities.
    pub fn kind(self) -> PositionEncodingKind {
        match self {
            Encoding::Utf8 => PositionEncodingKind::UTF8,
            Encoding::Utf16 => PositionEncodingKind::UTF16,
        }
    }
}

/// A 0-based line and a 0-based column in UTF-8 code units (bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Utf8LineCol {
    /// 0-based line.
    pub line: u32,
    /// 0-based column, in bytes from the line's start.
    pub col: u32,
}

/// A text with its line index, as the server keeps every version it solves
/// or answers from.
#[derive(Debug)]
pub struct SourceText {
    /// The text.
    pub text: String,
    /// Its line starts.
    pub index: LineIndex,
}

impl SourceText {
    /// Indexes `text`.
    pub fn new(text: String) -> SourceText {
        let index = LineIndex::new(&text);
        SourceText { text, index }
    }

    /// Converts positions of this text in `encoding`.
    pub fn positions(&self, encoding: Encoding) -> Positions<'_> {
        Positions {
            text: &self.text,
            index: &self.index,
            encoding,
        }
    }
}

/// Byte offsets of one text ↔ LSP positions in one encoding.
#[derive(Clone, Copy, Debug)]
pub struct Positions<'a> {
    text: &'a str,
    index: &'a LineIndex,
    encoding: Encoding,
}

impl Positions<'_> {
    /// The start and end (exclusive of its line break) of `line`, or `None`
    /// past the last line.
    fn line_bounds(&self, line: u32) -> Option<(usize, usize)> {
        let start = self.index.offset_of_utf8(self.text, line, 0);
        if self.index.line(start) != line {
            return None;
        }
        let rest = &self.text[start..];
        let end = start + rest.find(['\n', '\r']).unwrap_or(rest.len());
        Some((start, end))
    }

    fn utf8_line_col(&self, offset: usize) -> Utf8LineCol {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.index.line(offset);
        let start = self.index.offset_of_utf8(self.text, line, 0);
        Utf8LineCol {
            line,
            col: (offset - start) as u32,
        }
    }

    fn offset_of_utf8(&self, pos: Utf8LineCol) -> usize {
        let Some((start, end)) = self.line_bounds(pos.line) else {
            return self.text.len();
        };
        let mut offset = (start + pos.col as usize).min(end);
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        offset
    }

    /// The position of a byte offset (clamped to the text).
    pub fn position(&self, offset: usize) -> Position {
        match self.encoding {
            Encoding::Utf8 => {
                let p = self.utf8_line_col(offset);
                Position::new(p.line, p.col)
            }
            Encoding::Utf16 => {
                let p = self.index.wide_line_col(self.text, offset);
                Position::new(p.line, p.col)
            }
        }
    }

    /// The range of a span.
    pub fn range(&self, span: Span) -> Range {
        Range::new(self.position(span.start), self.position(span.end))
    }

    /// The byte offset of a position. A column past the end of its line
    /// means the end of the line, a line past the end of the text the end
    /// of the text (as the protocol asks), and a column inside a character
    /// its start.
    pub fn offset(&self, position: Position) -> usize {
        match self.encoding {
            Encoding::Utf8 => self.offset_of_utf8(Utf8LineCol {
                line: position.line,
                col: position.character,
            }),
            Encoding::Utf16 => {
                if self.line_bounds(position.line).is_none() {
                    return self.text.len();
                }
                self.index.offset_of_wide(
                    self.text,
                    WideLineCol {
                        line: position.line,
                        col: position.character,
                    },
                )
            }
        }
    }

    /// The span of a range (start and end ordered).
    pub fn span(&self, range: Range) -> Span {
        let (a, b) = (self.offset(range.start), self.offset(range.end));
        Span::new(a.min(b), a.max(b))
    }
}

/// Maps offsets between an old and a new version of a text that differ in
/// one region: the common prefix keeps its offsets, the common suffix moves
/// by the change in length, and the changed region has no counterpart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rebase {
    /// Length of the common prefix.
    prefix: usize,
    /// Where the common suffix starts in the old text.
    old_suffix: usize,
    /// Where the common suffix starts in the new text.
    new_suffix: usize,
}

impl Rebase {
    /// The mapping from `old` to `new`.
    pub fn new(old: &str, new: &str) -> Rebase {
        if old == new {
            return Rebase {
                prefix: old.len(),
                old_suffix: old.len(),
                new_suffix: new.len(),
            };
        }
        let (a, b) = (old.as_bytes(), new.as_bytes());
        let mut prefix = a.iter().zip(b).take_while(|(x, y)| x == y).count();
        while !old.is_char_boundary(prefix) || !new.is_char_boundary(prefix) {
            prefix -= 1;
        }
        let room = a.len().min(b.len()) - prefix;
        let mut suffix = a
            .iter()
            .rev()
            .zip(b.iter().rev())
            .take(room)
            .take_while(|(x, y)| x == y)
            .count();
        while !old.is_char_boundary(a.len() - suffix) || !new.is_char_boundary(b.len() - suffix) {
            suffix -= 1;
        }
        Rebase {
            prefix,
            old_suffix: a.len() - suffix,
            new_suffix: b.len() - suffix,
        }
    }

    /// An old span in the new text, or `None` if the change touches it.
    pub fn to_new(&self, span: Span) -> Option<Span> {
        if span.end <= self.prefix {
            Some(span)
        } else if span.start >= self.old_suffix {
            let shift = |o: usize| o - self.old_suffix + self.new_suffix;
            Some(Span::new(shift(span.start), shift(span.end)))
        } else {
            None
        }
    }

    /// A new offset in the old text, or `None` inside the changed region.
    pub fn to_old(&self, offset: usize) -> Option<usize> {
        if offset <= self.prefix {
            Some(offset)
        } else if offset >= self.new_suffix {
            Some(offset - self.new_suffix + self.old_suffix)
        } else {
            None
        }
    }
}

/// The file a URI names, when it is a `file:` URI.
pub fn uri_to_path(uri: &Uri) -> Option<PathBuf> {
    let is_file = uri.scheme().as_str().eq_ignore_ascii_case("file");
    if !is_file {
        return None;
    }
    uri.to_file_path().map(|p| normalize(&p))
}

/// The `file:` URI of an absolute path.
pub fn path_to_uri(path: &Path) -> Option<Uri> {
    Uri::from_file_path(path).or_else(|| Uri::from_str(&format!("file://{}", path.display())).ok())
}

/// `path` with `.` and `..` resolved lexically (without touching the disk:
/// the file may not exist yet), so that the same file named two ways
/// compares equal.
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_in_both_encodings_round_trip() {
        let t = SourceText::new("a\n/* é𝄞 */ x\nlast".into());
        let x = t.text.find('x').unwrap();
        let p8 = t.positions(Encoding::Utf8);
        let p16 = t.positions(Encoding::Utf16);
        // `/* ` 3, `é` 2 bytes or 1 unit, `𝄞` 4 bytes or 2 units, ` */ ` 4.
        assert_eq!(p8.position(x), Position::new(1, 13));
        assert_eq!(p16.position(x), Position::new(1, 10));
        assert_eq!(p8.offset(Position::new(1, 13)), x);
        assert_eq!(p16.offset(Position::new(1, 10)), x);
        // Past the end of a line: the end of the line; past the last line:
        // the end of the text.
        assert_eq!(p8.offset(Position::new(0, 40)), 1);
        assert_eq!(p16.offset(Position::new(0, 40)), 1);
        assert_eq!(p8.offset(Position::new(9, 0)), t.text.len());
        assert_eq!(p16.offset(Position::new(9, 0)), t.text.len());
        // Inside a character: its start.
        let e = t.text.find('é').unwrap();
        assert_eq!(p8.offset(Position::new(1, 4)), e);
        assert_eq!(p8.position(t.text.len()), Position::new(2, 4));
    }

    #[test]
    fn a_rebase_keeps_the_prefix_and_shifts_the_suffix() {
        let old = "plate a; plate b;";
        let new = "plate a; // x\nplate b;";
        let r = Rebase::new(old, new);
        assert_eq!(r.to_new(Span::new(6, 7)), Some(Span::new(6, 7)));
        let b = old.rfind('b').unwrap();
        let nb = new.rfind('b').unwrap();
        assert_eq!(r.to_new(Span::new(b, b + 1)), Some(Span::new(nb, nb + 1)));
        assert_eq!(r.to_old(nb), Some(b));
        assert_eq!(r.to_old(new.find('x').unwrap()), None);
        assert_eq!(
            Rebase::new(old, old).to_new(Span::new(0, 17)),
            Some(Span::new(0, 17))
        );
    }

    #[test]
    fn paths_are_normalised_lexically() {
        assert_eq!(
            normalize(Path::new("/a/b/../c/./d.xml")),
            PathBuf::from("/a/c/d.xml")
        );
    }
}
