//! From tokens and comments to a [`Doc`]: the canonical layout of each
//! statement.
//!
//! The syntax tree says where each statement starts and ends; inside a
//! statement the layout only depends on the tokens: brackets make groups
//! (an argument list or a list breaks one item per line when it is too
//! long; a point does not), `joints { … }` always puts one entry per line,
//! and the space between two tokens depends on the pair (no space before
//! `,` `;` `:` or a closing bracket, none inside brackets, none around the
//! `.` of a plate reference nor between a callee and its `(`, one
//! elsewhere).

use std::ops::Range;

use super::doc::{Doc, Group};
use super::trivia::{CommentKind, Stream, Tok, UNMATCHED};
use crate::syntax::ast::Statement;
use crate::syntax::lexical::TokenKind;

/// Where comments are printed: whether the empty lines before them are kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Blank {
    /// Between statements and between the entries of a `joints` block.
    Keep,
    /// Inside a statement.
    Drop,
}

/// Builds the documents of a whole file; `None` if a token lies outside
/// every statement (impossible for a source that parsed without errors).
pub(super) fn file<'a>(stream: &Stream<'a>, statements: &[Statement]) -> Option<Vec<Doc<'a>>> {
    let b = Builder { s: stream };
    let mut out = Vec::new();
    let mut next = 0;
    for statement in statements {
        let span = statement.span();
        let lo = stream.toks.partition_point(|t| t.start < span.start);
        let hi = stream.toks.partition_point(|t| t.start < span.end);
        if lo != next || hi <= lo {
            return None;
        }
        b.seq(lo..hi, Blank::Keep, None, &mut out);
        out.push(Doc::Newline);
        next = hi;
    }
    if next != stream.toks.len() {
        return None;
    }
    b.comments(stream.end.clone(), None, Blank::Keep, None, false, &mut out);
    Some(out)
}

struct Builder<'s, 'a> {
    s: &'s Stream<'a>,
}

impl<'a> Builder<'_, 'a> {
    fn tok(&self, i: usize) -> &Tok<'a> {
        &self.s.toks[i]
    }

    /// The tokens `range` at one bracket level: statement parts, an item of
    /// a list, a `joints` entry. `moved` are comments from a separator
    /// before the first token (they are printed before it).
    fn seq(
        &self,
        range: Range<usize>,
        blank: Blank,
        moved: Option<Range<usize>>,
        out: &mut Vec<Doc<'a>>,
    ) {
        let mut prev: Option<usize> = None;
        let mut i = range.start;
        while i < range.end {
            let t = self.tok(i);
            let (blank, moved) = match prev {
                None => (blank, moved.clone()),
                Some(p) => {
                    let p = self.tok(p);
                    let inline_comment = self.s.comments[t.leading.clone()]
                        .first()
                        .is_some_and(|c| !c.own_line);
                    if spaced(p, t) || (inline_comment && !is_open(p)) {
                        out.push(Doc::text(" "));
                    }
                    (Blank::Drop, None)
                }
            };
            let close = self.s.partner[i];
            if is_open(t) && close != UNMATCHED && close > i && close < range.end {
                self.comments(t.leading.clone(), moved, blank, Some(t), false, out);
                if t.is(b'{') {
                    self.block(i, close, out);
                } else {
                    let args =
                        t.is(b'(') && prev.is_some_and(|p| self.tok(p).kind == TokenKind::Word);
                    self.group(i, close, args, out);
                }
                prev = Some(close);
                i = close + 1;
            } else {
                self.comments(t.leading.clone(), moved, blank, Some(t), false, out);
                if blank == Blank::Keep && t.blank_before {
                    out.push(Doc::BlankLine);
                }
                out.push(Doc::text(t.text));
                self.trailing(i, out);
                prev = Some(i);
                i += 1;
            }
        }
    }

    /// The trailing comments of token `i`.
    fn trailing(&self, i: usize, out: &mut Vec<Doc<'a>>) {
        for c in &self.s.comments[self.tok(i).trailing.clone()] {
            out.push(Doc::LineSuffix(c.text.clone()));
        }
    }

    /// Leading comments: `moved` ones first, then `range`. A comment on a
    /// line of its own stays on a line of its own; an inline one stays
    /// inline. Before token `next`, an inline comment is followed by a
    /// space (none before a closing bracket or separator); with no `next`
    /// (the comments before a closing bracket) it is preceded by one when
    /// `space_first`.
    fn comments(
        &self,
        range: Range<usize>,
        moved: Option<Range<usize>>,
        blank: Blank,
        next: Option<&Tok<'a>>,
        space_first: bool,
        out: &mut Vec<Doc<'a>>,
    ) {
        let moved = moved.unwrap_or(0..0);
        for c in self.s.comments[moved].iter().chain(&self.s.comments[range]) {
            if c.own_line {
                out.push(Doc::Newline);
                if blank == Blank::Keep && c.blank_before {
                    out.push(Doc::BlankLine);
                }
            } else if next.is_none() && space_first {
                out.push(Doc::text(" "));
            }
            out.push(Doc::Text(c.text.clone()));
            if c.kind == CommentKind::Line || c.newline_after {
                out.push(Doc::Newline);
            } else if next.is_some_and(|t| !closes(t)) {
                out.push(Doc::text(" "));
            }
        }
    }

    /// The bracket group from `open` to `close`: an argument list (`args`),
    /// a list or a point. Items are separated by `, `; broken, each item
    /// takes a line and ends with a comma.
    fn group(&self, open: usize, close: usize, args: bool, out: &mut Vec<Doc<'a>>) {
        let items = self.items(open + 1, close);
        let mut inner = vec![Doc::SoftLine];
        let mut nested = false;
        // The comments written before a comma move after it, to the next item.
        let mut moved: Option<Range<usize>> = None;
        let count = items.len();
        for (k, (item, comma)) in items.into_iter().enumerate() {
            if k > 0 {
                inner.push(Doc::Line);
            }
            nested |= item.clone().any(|j| is_open(self.tok(j)));
            self.seq(item, Blank::Drop, moved.take(), &mut inner);
            let last = k + 1 == count;
            if last {
                inner.push(Doc::TrailingComma);
            }
            if let Some(comma) = comma {
                if !last {
                    inner.push(Doc::text(","));
                }
                self.trailing(comma, &mut inner);
                moved = Some(self.tok(comma).leading.clone());
            }
        }
        let t = self.tok(open);
        let c = self.tok(close);
        let closing =
            self.s.comments[c.leading.clone()].len() + moved.as_ref().map_or(0, |m| m.len());
        if count == 0 && closing == 0 {
            out.push(Doc::text(t.text));
            self.trailing(open, out);
            out.push(Doc::text(c.text));
            self.trailing(close, out);
            return;
        }
        self.comments(
            c.leading.clone(),
            moved,
            Blank::Drop,
            None,
            count > 0,
            &mut inner,
        );
        let mut docs = vec![Doc::text(t.text)];
        self.trailing(open, &mut docs);
        docs.push(Doc::Indent(inner));
        docs.push(Doc::SoftLine);
        docs.push(Doc::text(c.text));
        // A point stays on one line however long; a point holding lists is
        // not a point, and breaks like a list.
        out.push(Doc::Group(Group::new(
            docs,
            args || self.tok(open).is(b'[') || nested,
        )));
        self.trailing(close, out);
    }

    /// The items between two brackets: each item's tokens and the comma
    /// after it, if any.
    fn items(&self, lo: usize, hi: usize) -> Vec<(Range<usize>, Option<usize>)> {
        let mut items = Vec::new();
        let mut start = lo;
        let mut j = lo;
        while j < hi {
            let partner = self.s.partner[j];
            if is_open(self.tok(j)) && partner != UNMATCHED && partner > j && partner < hi {
                j = partner + 1;
                continue;
            }
            if self.tok(j).is(b',') {
                items.push((start..j, Some(j)));
                start = j + 1;
            }
            j += 1;
        }
        if start < hi {
            items.push((start..hi, None));
        }
        items
    }

    /// A `joints { … }` block: one entry per line, each ending at its `;`.
    fn block(&self, open: usize, close: usize, out: &mut Vec<Doc<'a>>) {
        let t = self.tok(open);
        let c = self.tok(close);
        let mut entries = Vec::new();
        let mut start = open + 1;
        let mut j = start;
        while j < close {
            let partner = self.s.partner[j];
            if is_open(self.tok(j)) && partner != UNMATCHED && partner > j && partner < close {
                j = partner + 1;
                continue;
            }
            if self.tok(j).is(b';') {
                entries.push(start..j + 1);
                start = j + 1;
            }
            j += 1;
        }
        if start < close {
            entries.push(start..close);
        }
        out.push(Doc::text(t.text));
        self.trailing(open, out);
        if entries.is_empty() && c.leading.is_empty() && t.trailing.is_empty() {
            out.push(Doc::text(c.text));
            self.trailing(close, out);
            return;
        }
        let mut inner = Vec::new();
        let keep = if entries.is_empty() {
            Blank::Drop
        } else {
            Blank::Keep
        };
        for (k, entry) in entries.into_iter().enumerate() {
            inner.push(Doc::Newline);
            self.seq(
                entry,
                if k == 0 { Blank::Drop } else { Blank::Keep },
                None,
                &mut inner,
            );
        }
        self.comments(c.leading.clone(), None, keep, None, true, &mut inner);
        out.push(Doc::Indent(inner));
        out.push(Doc::Newline);
        out.push(Doc::text(c.text));
        self.trailing(close, out);
    }
}

fn is_open(t: &Tok<'_>) -> bool {
    matches!(t.kind, TokenKind::Punct(b'(' | b'[' | b'{'))
}

/// Whether `t` closes something or separates: no space before it.
fn closes(t: &Tok<'_>) -> bool {
    matches!(
        t.kind,
        TokenKind::Punct(b',' | b';' | b':' | b')' | b']' | b'}')
    )
}

/// Whether a space separates `p` and the token `n` after it.
fn spaced(p: &Tok<'_>, n: &Tok<'_>) -> bool {
    match (p.kind, n.kind) {
        (_, TokenKind::Punct(b',' | b';' | b':' | b')' | b']' | b'.')) => false,
        (TokenKind::Punct(b'(' | b'[' | b'.'), _) => false,
        (TokenKind::Word, TokenKind::Punct(b'(')) => false,
        // `box.1` lexes as `box` then `.1`.
        (_, TokenKind::Number) => !n.text.starts_with('.'),
        _ => true,
    }
}
