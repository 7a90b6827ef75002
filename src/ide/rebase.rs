//! Offsets between two versions of a text, for answering from a solve of an
//! older version: while a solve is pending, or while the text has a syntax
//! error and the last good model is shown.

use crate::diagnostics::Span;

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
        let mut prefix = crate::syntax::common_prefix(a, b);
        while !old.is_char_boundary(prefix) || !new.is_char_boundary(prefix) {
            prefix -= 1;
        }
        let room = a.len().min(b.len()) - prefix;
        let mut suffix = crate::syntax::common_suffix(a, b, room);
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
