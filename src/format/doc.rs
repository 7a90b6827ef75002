//! A small document algebra and its printer, after Wadler's "prettier
//! printer" as prettier implements it: a [`Group`] is printed flat when it
//! fits in the remaining width, and broken otherwise (each of its
//! [`Doc::Line`]s then ends a line). Outer groups break first, so a long
//! argument list breaks before the lists inside it.
//!
//! Comments need two more ideas from prettier: a *line suffix* (a trailing
//! comment) is held back until the end of the output line, so that a `,`
//! printed after it still lands before it; and any hard line break inside a
//! group forces the group, and every group around it, to break.

use std::borrow::Cow;

/// The indentation step, in spaces.
pub(super) const INDENT: usize = 4;

/// A document: text and the places where it may break.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Doc<'a> {
    /// Text printed as is (a multi-line block comment may hold line breaks).
    Text(Cow<'a, str>),
    /// A space when the enclosing group is flat, a line break when broken.
    Line,
    /// Nothing when the enclosing group is flat, a line break when broken.
    SoftLine,
    /// A line break unless the output is already at the start of a line.
    Newline,
    /// An empty line: ends the current line if needed, then leaves one
    /// empty line (never two, never at the start of the output).
    BlankLine,
    /// `,` when the enclosing group is broken: the trailing comma.
    TrailingComma,
    /// Text printed at the end of the current output line (a trailing
    /// comment), after a space.
    LineSuffix(Cow<'a, str>),
    /// The contents, one indentation step deeper after each line break.
    Indent(Vec<Doc<'a>>),
    /// Contents printed flat or broken as a whole.
    Group(Group<'a>),
}

impl<'a> Doc<'a> {
    /// A borrowed text.
    pub fn text(s: &'a str) -> Self {
        Doc::Text(Cow::Borrowed(s))
    }

    /// Whether printing this document always ends a line somewhere, so that
    /// a group holding it can never be flat.
    fn is_hard(&self) -> bool {
        match self {
            Doc::Newline | Doc::BlankLine | Doc::LineSuffix(_) => true,
            Doc::Text(t) => t.contains('\n'),
            Doc::Indent(docs) => docs.iter().any(Doc::is_hard),
            Doc::Group(g) => g.hard,
            Doc::Line | Doc::SoftLine | Doc::TrailingComma => false,
        }
    }
}

/// A group and what is known of it when it is built.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Group<'a> {
    docs: Vec<Doc<'a>>,
    /// Whether the group breaks when it does not fit. A point `(x, y, z)`
    /// does not: only a comment inside it can break it.
    breaks_when_long: bool,
    /// Whether it holds a hard line break (then it is always broken).
    hard: bool,
}

impl<'a> Group<'a> {
    /// A group of `docs`.
    pub fn new(docs: Vec<Doc<'a>>, breaks_when_long: bool) -> Self {
        let hard = docs.iter().any(Doc::is_hard);
        Group {
            docs,
            breaks_when_long,
            hard,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Flat,
    Break,
}

/// A document still to print: its indentation and the mode of its group.
type Cmd<'d, 'a> = (usize, Mode, &'d Doc<'a>);

/// Prints `docs` in at most `width` columns where the breaks allow it.
pub(super) fn print(docs: &[Doc<'_>], width: usize) -> String {
    let mut p = Printer {
        out: String::new(),
        col: 0,
        line_indent: 0,
        at_line_start: true,
        suffixes: Vec::new(),
    };
    let mut stack: Vec<Cmd<'_, '_>> = docs.iter().rev().map(|d| (0, Mode::Break, d)).collect();
    let mut scratch = Vec::new();
    while let Some((indent, mode, doc)) = stack.pop() {
        match doc {
            Doc::Text(t) => {
                p.end_commented_line(t, indent);
                p.text(t);
            }
            Doc::Line | Doc::SoftLine if mode == Mode::Break => p.newline(indent),
            Doc::Line => p.text(" "),
            Doc::SoftLine => {}
            Doc::Newline => p.newline(indent),
            Doc::BlankLine => p.blank_line(indent),
            Doc::TrailingComma if mode == Mode::Break => p.text(","),
            Doc::TrailingComma => {}
            Doc::LineSuffix(t) => p.suffix(t, indent),
            Doc::Indent(inner) => {
                stack.extend(inner.iter().rev().map(|d| (indent + INDENT, mode, d)));
            }
            Doc::Group(g) => {
                // As if the group's opening bracket were written now.
                p.end_commented_line("(", indent);
                let flat = match mode {
                    Mode::Flat => true,
                    Mode::Break if g.hard => false,
                    Mode::Break if !g.breaks_when_long => true,
                    Mode::Break => {
                        let left = width as isize - p.col as isize;
                        fits(&g.docs, &stack, left, &mut scratch)
                    }
                };
                let mode = if flat { Mode::Flat } else { Mode::Break };
                stack.extend(g.docs.iter().rev().map(|d| (indent, mode, d)));
            }
        }
    }
    p.finish()
}

/// Whether `docs`, printed flat, and what follows them up to the next line
/// break fit in `left` columns.
fn fits<'d, 'a>(
    docs: &'d [Doc<'a>],
    rest: &[Cmd<'d, 'a>],
    mut left: isize,
    stack: &mut Vec<(Mode, &'d Doc<'a>)>,
) -> bool {
    stack.clear();
    stack.extend(docs.iter().rev().map(|d| (Mode::Flat, d)));
    let mut rest = rest.iter().rev();
    loop {
        if left < 0 {
            return false;
        }
        let (mode, doc) = match stack.pop() {
            Some(next) => next,
            None => match rest.next() {
                Some(&(_, mode, doc)) => (mode, doc),
                None => return true,
            },
        };
        match doc {
            Doc::Text(t) => match t.split_once('\n') {
                Some((first, _)) => return left >= width(first),
                None => left -= width(t),
            },
            Doc::Line if mode == Mode::Flat => left -= 1,
            Doc::Line | Doc::SoftLine if mode == Mode::Break => return true,
            Doc::Newline | Doc::BlankLine => return true,
            Doc::TrailingComma if mode == Mode::Break => left -= 1,
            // A trailing comment may run past the width: breaking the code
            // before it would not make it shorter.
            Doc::SoftLine | Doc::TrailingComma | Doc::LineSuffix(_) | Doc::Line => {}
            Doc::Indent(inner) => stack.extend(inner.iter().rev().map(|d| (mode, d))),
            Doc::Group(g) => {
                let mode = if g.hard {
                    Mode::Break
                } else if g.breaks_when_long {
                    mode
                } else {
                    Mode::Flat
                };
                stack.extend(g.docs.iter().rev().map(|d| (mode, d)));
            }
        }
    }
}

/// The width of a text in columns: one per character.
fn width(t: &str) -> isize {
    let n = if t.is_ascii() {
        t.len()
    } else {
        t.chars().count()
    };
    isize::try_from(n).unwrap_or(isize::MAX)
}

/// The output being built.
struct Printer<'d> {
    out: String,
    col: usize,
    /// The indentation of the current line, written with its first text.
    line_indent: usize,
    at_line_start: bool,
    /// Trailing comments waiting for the end of the line.
    suffixes: Vec<&'d str>,
}

impl<'d> Printer<'d> {
    fn text(&mut self, t: &str) {
        // A space never starts a line: the indentation does.
        if t.is_empty() || (self.at_line_start && t.trim().is_empty()) {
            return;
        }
        if self.at_line_start {
            self.out.extend(std::iter::repeat_n(' ', self.line_indent));
            self.col = self.line_indent;
            self.at_line_start = false;
        }
        self.out.push_str(t);
        match t.rsplit_once('\n') {
            Some((_, last)) => self.col = width(last).unsigned_abs(),
            None => self.col += width(t).unsigned_abs(),
        }
    }

    /// Holds back a trailing comment until the end of the line. Two line
    /// comments cannot share a line: if one is already waiting, this one
    /// gets a line of its own.
    fn suffix(&mut self, t: &'d str, indent: usize) {
        if self.suffixes.last().is_some_and(|s| s.starts_with("//")) {
            self.newline(indent);
            // The line is not empty: it holds the comment, written when it ends.
            self.at_line_start = false;
        }
        self.suffixes.push(t);
    }

    /// Before text `t`: a trailing comment waiting for the end of the line
    /// must not end up in front of code (a `//` comment would swallow it).
    /// Only a separator may still join the line, so that `a // c` followed
    /// by `,` prints `a, // c`; other text goes to the next line. That line
    /// is not indented further: a comment starting it is read back as a
    /// comment on its own line, which gets the same indentation, so that
    /// formatting twice changes nothing.
    fn end_commented_line(&mut self, t: &str, indent: usize) {
        if !self.suffixes.is_empty() && !matches!(t.trim(), "" | "," | ";" | ":") {
            self.newline(indent);
        }
    }

    /// Ends the line (unless nothing is on it yet); the next line is
    /// indented by `indent`.
    fn newline(&mut self, indent: usize) {
        if !self.at_line_start {
            let kept = self.out.trim_end_matches([' ', '\t']).len();
            self.out.truncate(kept);
            for s in std::mem::take(&mut self.suffixes) {
                if self.out.is_empty() || self.out.ends_with('\n') {
                    self.out.extend(std::iter::repeat_n(' ', self.line_indent));
                } else {
                    self.out.push(' ');
                }
                self.out.push_str(s);
            }
            self.out.push('\n');
            self.at_line_start = true;
        }
        self.line_indent = indent;
        self.col = indent;
    }

    fn blank_line(&mut self, indent: usize) {
        self.newline(indent);
        if !self.out.is_empty() && !self.out.ends_with("\n\n") {
            self.out.push('\n');
        }
    }

    /// The output, ending with one line break unless it is empty.
    fn finish(mut self) -> String {
        self.newline(0);
        let kept = self.out.trim_end_matches('\n').len();
        self.out.truncate(kept);
        if !self.out.is_empty() {
            self.out.push('\n');
        }
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn list<'a>(items: &[&'a str]) -> Doc<'a> {
        let mut inner = vec![Doc::SoftLine];
        for (i, item) in items.iter().enumerate() {
            if i > 0 {
                inner.push(Doc::text(","));
                inner.push(Doc::Line);
            }
            inner.push(Doc::text(item));
        }
        inner.push(Doc::TrailingComma);
        Doc::Group(Group::new(
            vec![
                Doc::text("["),
                Doc::Indent(inner),
                Doc::SoftLine,
                Doc::text("]"),
            ],
            true,
        ))
    }

    #[test]
    fn a_group_is_flat_when_it_fits_and_broken_otherwise() {
        let docs = vec![Doc::text("x = "), list(&["aa", "bb"]), Doc::text(";")];
        assert_eq!(print(&docs, 13), "x = [aa, bb];\n");
        assert_eq!(print(&docs, 12), "x = [\n    aa,\n    bb,\n];\n");
    }

    #[test]
    fn a_trailing_comment_goes_after_the_comma() {
        let inner = Doc::Group(Group::new(
            vec![
                Doc::text("("),
                Doc::Indent(vec![
                    Doc::SoftLine,
                    Doc::text("a"),
                    Doc::LineSuffix(Cow::Borrowed("// c")),
                    Doc::text(","),
                    Doc::Line,
                    Doc::text("b"),
                    Doc::TrailingComma,
                ]),
                Doc::SoftLine,
                Doc::text(")"),
            ],
            true,
        ));
        assert_eq!(print(&[inner], 100), "(\n    a, // c\n    b,\n)\n");
    }

    #[test]
    fn blank_lines_are_single_and_never_first() {
        let docs = vec![
            Doc::BlankLine,
            Doc::text("a"),
            Doc::BlankLine,
            Doc::BlankLine,
            Doc::text("b "),
            Doc::Newline,
            Doc::Newline,
        ];
        assert_eq!(print(&docs, 100), "a\n\nb\n");
    }
}
