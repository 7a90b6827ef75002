//! Carrying a reused result's spans over to the current text.
//!
//! Cache keys leave spans out, so a result found under a key may carry the
//! spans of the text it was computed from. [`Shift`] moves them: an edit
//! confined to the trivia between two statements moves everything after it
//! by the same amount and nothing before it. The model and the stages
//! after lowering hold no spans (their diagnostics name entities, located
//! through the current source map), so only the syntax tree, the source map
//! and lowering's diagnostics are moved: a reused model is taken as it is.
//!
//! A span that a map cannot place makes the remap fail, and the engine then
//! recomputes the stage instead: a stale location is never shown.
//!
//! The walkers (below for the source map and diagnostics, `tree.rs` for
//! the syntax tree) destructure every struct without `..`, so that a field
//! added to the syntax tree or the source map breaks the build there
//! instead of keeping its old span silently.

mod tree;

use crate::diagnostics::{Diagnostic, Related, Span};
use crate::model::source_map::{
    Argument, ContactSpans, ModuleSpans, Occurrence, PlateSpans, SourceMap,
};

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

/// Moving the spans of a source map and of diagnostics.
impl Mover<'_> {
    /// The spans of diagnostics that name no entity (those that do are
    /// located through the current source map).
    pub fn diagnostics(&mut self, ds: &mut [Diagnostic]) {
        for d in ds {
            if d.at.is_none() {
                self.span(&mut d.span);
            }
            for Related {
                span,
                at,
                message: _,
            } in &mut d.related
            {
                if at.is_none() {
                    self.span(span);
                }
            }
        }
    }

    pub fn source_map(&mut self, map: &mut SourceMap) {
        let SourceMap {
            plates,
            imports,
            contacts,
            joint_defaults,
            joint_args,
            modules,
            machine,
            machine_args,
            robot,
            robot_modules,
            names,
            args,
        } = map;
        for PlateSpans { decl, alias } in plates {
            self.span(decl);
            self.opt(alias);
        }
        for (name, path) in imports {
            self.span(name);
            self.span(path);
        }
        for ContactSpans {
            statement,
            joint,
            insertion,
        } in contacts
        {
            self.span(statement);
            self.span(joint);
            self.opt(insertion);
        }
        for s in joint_defaults
            .values_mut()
            .chain(joint_args.values_mut())
            .chain(machine_args.values_mut())
            .chain(robot_modules.iter_mut())
        {
            self.span(s);
        }
        for ModuleSpans {
            span,
            elements,
            auto,
        } in modules
        {
            self.span(span);
            for e in elements {
                self.span(e);
            }
            self.opt(auto);
        }
        self.opt(machine);
        self.opt(robot);
        for Occurrence {
            entity: _,
            span,
            decl: _,
            through_import: _,
        } in names
        {
            self.span(span);
        }
        for Argument {
            span,
            key,
            form: _,
            param: _,
            name,
        } in args
        {
            self.span(span);
            self.span(key);
            if let Some((_, s)) = name {
                self.span(s);
            }
        }
    }

    fn opt(&mut self, s: &mut Option<Span>) {
        if let Some(s) = s {
            self.span(s);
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
}
