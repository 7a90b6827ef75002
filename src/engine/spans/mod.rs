//! Carrying a reused result's spans over to the current text.
//!
//! Cache keys leave spans out, so a result found under a key may carry the
//! spans of the text it was computed from. Two maps move them:
//!
//! - [`Shift`]: an edit confined to the trivia between two statements moves
//!   everything after it by the same amount and nothing before it;
//! - [`Table`]: two models with the same fingerprint list the same spans in
//!   the same roles (see `fingerprint::assembly`), so each old span start
//!   (end) maps to the new start (end) listed at its place.
//!
//! A span that a map cannot place makes the remap fail, and the engine then
//! recomputes the stage instead: a stale location is never shown.
//!
//! The walkers (`model.rs` for the model, diagnostics and assembly,
//! `tree.rs` for the syntax tree) destructure every struct without `..`, so
//! that a field added to the syntax tree or the model breaks the build there
//! instead of keeping its old span silently.

mod model;
mod tree;

use crate::diagnostics::Span;

/// A map of old byte offsets to new ones; `None` where it cannot tell.
pub(super) trait Remap {
    /// Where a span that started at `x` starts now.
    fn start(&self, x: usize) -> Option<usize>;
    /// Where a span that ended at `x` ends now.
    fn end(&self, x: usize) -> Option<usize>;
}

/// An edit that replaced the old bytes `p..q` and shifted what follows by
/// `delta`, all of it between statements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Shift {
    /// First byte replaced.
    pub p: usize,
    /// One past the last byte replaced (old text).
    pub q: usize,
    /// New length minus old length.
    pub delta: isize,
}

impl Remap for Shift {
    fn start(&self, x: usize) -> Option<usize> {
        // A span starting at the insertion point belongs to what follows
        // it; one starting inside the replaced bytes has no place.
        if x < self.p {
            Some(x)
        } else if x >= self.q {
            x.checked_add_signed(self.delta)
        } else {
            None
        }
    }

    fn end(&self, x: usize) -> Option<usize> {
        // A span ending at the edit's first byte belongs to what precedes it.
        if x <= self.p {
            Some(x)
        } else if x >= self.q {
            x.checked_add_signed(self.delta)
        } else {
            None
        }
    }
}

/// Old offsets to new ones, from two span lists in the same roles.
pub(super) struct Table {
    /// (old start, new start), sorted; `None` where two roles disagree.
    starts: Vec<(usize, Option<usize>)>,
    ends: Vec<(usize, Option<usize>)>,
}

impl Table {
    /// `None` if the lists differ in length (their models differ).
    pub fn new(old: &[Span], new: &[Span]) -> Option<Table> {
        if old.len() != new.len() {
            return None;
        }
        let build = |pick: fn(&Span) -> usize| {
            let mut pairs: Vec<(usize, usize)> = old
                .iter()
                .zip(new)
                .map(|(o, n)| (pick(o), pick(n)))
                .collect();
            pairs.sort_unstable();
            pairs.dedup();
            let mut out: Vec<(usize, Option<usize>)> = Vec::with_capacity(pairs.len());
            for (o, n) in pairs {
                match out.last_mut() {
                    // One old offset, two new ones: the roles moved apart.
                    Some(last) if last.0 == o => last.1 = None,
                    _ => out.push((o, Some(n))),
                }
            }
            out
        };
        Some(Table {
            starts: build(|s| s.start),
            ends: build(|s| s.end),
        })
    }

    fn find(list: &[(usize, Option<usize>)], x: usize) -> Option<usize> {
        let i = list.binary_search_by_key(&x, |e| e.0).ok()?;
        list[i].1
    }
}

impl Remap for Table {
    fn start(&self, x: usize) -> Option<usize> {
        Table::find(&self.starts, x)
    }

    fn end(&self, x: usize) -> Option<usize> {
        Table::find(&self.ends, x)
    }
}

/// Applies a [`Remap`] to spans, remembering whether any could not be placed.
pub(super) struct Mover<'a> {
    map: &'a dyn Remap,
    /// False once a span could not be placed.
    pub ok: bool,
}

impl<'a> Mover<'a> {
    pub fn new(map: &'a dyn Remap) -> Mover<'a> {
        Mover { map, ok: true }
    }

    pub fn span(&mut self, s: &mut Span) {
        match (self.map.start(s.start), self.map.end(s.end)) {
            (Some(a), Some(b)) if a <= b => *s = Span { start: a, end: b },
            _ => self.ok = false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shift_moves_what_follows_the_edit_only() {
        // "a;  b;" → "a; // c\n b;": bytes 3..3 grew by 7.
        let s = Shift {
            p: 3,
            q: 3,
            delta: 7,
        };
        let mut m = Mover::new(&s);
        let mut before = Span::new(0, 2);
        let mut after = Span::new(4, 6);
        let mut across = Span::new(0, 6);
        m.span(&mut before);
        m.span(&mut after);
        m.span(&mut across);
        assert!(m.ok);
        assert_eq!(
            (before, after, across),
            (Span::new(0, 2), Span::new(11, 13), Span::new(0, 13))
        );
        // An empty span at the insertion point could belong to either side.
        let mut at = Span::new(3, 3);
        m.span(&mut at);
        assert!(!m.ok);
        // Inside replaced bytes: no place.
        let r = Shift {
            p: 2,
            q: 5,
            delta: -2,
        };
        assert_eq!(
            (r.start(3), r.end(4), r.start(5), r.end(2)),
            (None, None, Some(3), Some(2))
        );
    }

    #[test]
    fn a_table_maps_by_role_and_refuses_what_it_has_not_seen() {
        let old = [Span::new(10, 20), Span::new(20, 30), Span::new(0, 0)];
        let new = [Span::new(12, 22), Span::new(25, 35), Span::new(0, 0)];
        let t = Table::new(&old, &new).expect("same length");
        // 20 ends the first span and starts the second: both roles kept.
        assert_eq!((t.end(20), t.start(20)), (Some(22), Some(25)));
        assert_eq!((t.start(0), t.end(0)), (Some(0), Some(0)));
        assert_eq!(t.start(15), None);
        // Roles that disagree are refused.
        let t = Table::new(
            &[Span::new(1, 2), Span::new(1, 3)],
            &[Span::new(1, 2), Span::new(4, 5)],
        )
        .expect("same length");
        assert_eq!(t.start(1), None);
        assert!(Table::new(&old, &new[..1]).is_none());
    }
}
