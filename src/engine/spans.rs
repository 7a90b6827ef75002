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
//! The walkers below destructure every struct without `..`, so that a field
//! added to the syntax tree or the model breaks the build here instead of
//! keeping its old span silently.

use crate::assembly::{Assembly, SolvedStep};
use crate::diagnostics::{Diagnostic, Related, Span};
use crate::model::params::Checked;
use crate::model::{
    ContactAction, ContactDecl, Element, Import, Joint, JointDefault, Model, Module, Plate,
};
use crate::syntax::ast::{
    self, Args, Call, ContactSpec, Item, ItemList, JointSpec, NamedArg, PlateExpr, PlateRef,
    Statement, Value,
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

    pub fn diagnostics(&mut self, ds: &mut [Diagnostic]) {
        for d in ds {
            self.span(&mut d.span);
            for Related { span, message: _ } in &mut d.related {
                self.span(span);
            }
        }
    }

    pub fn assembly(&mut self, a: &mut Assembly) {
        let Assembly {
            steps,
            contact_step: _,
            discarded: _,
        } = a;
        for SolvedStep {
            step,
            module: _,
            contacts: _,
            insertion: _,
        } in steps
        {
            self.span(&mut step.span);
        }
    }

    pub fn model(&mut self, m: &mut Model) {
        let Model {
            units: _,
            tolerance: _,
            imports,
            plates,
            sequence,
            joint_defaults,
            contacts,
            machine: _,
            robot: _,
            output: _,
        } = m;
        for Import {
            name: _,
            path: _,
            name_span,
            path_span,
            plates: _,
        } in imports
        {
            self.span(name_span);
            self.span(path_span);
        }
        for Plate {
            name: _,
            origin: _,
            span,
            alias_span,
            geometry: _,
        } in plates
        {
            self.span(span);
            if let Some(s) = alias_span {
                self.span(s);
            }
        }
        for Module {
            name: _,
            elements,
            span,
            parent: _,
        } in &mut sequence.modules
        {
            for Element { kind: _, span } in elements {
                self.span(span);
            }
            self.span(span);
        }
        for JointDefault { joint, span } in joint_defaults.values_mut() {
            self.joint(joint);
            self.span(span);
        }
        for ContactDecl {
            a: _,
            b: _,
            action,
            span,
            joint_span,
        } in contacts
        {
            if let ContactAction::Keep { joint, insertion } = action {
                if let Some(j) = joint {
                    self.joint(j);
                }
                if let Some((_, s)) = insertion {
                    self.span(s);
                }
            }
            self.span(span);
            self.span(joint_span);
        }
    }

    fn joint(&mut self, j: &mut Joint) {
        let Joint { kind: _, args } = j;
        let Checked { values, given: _ } = args;
        for (_, span) in values.values_mut() {
            self.span(span);
        }
    }

    pub fn file(&mut self, f: &mut ast::File) {
        let ast::File {
            statements,
            unparsed_names,
        } = f;
        statements.iter_mut().for_each(|s| self.statement(s));
        unparsed_names.iter_mut().for_each(|i| self.ident(i));
    }

    fn statement(&mut self, s: &mut Statement) {
        match s {
            Statement::Units { unit, span } => {
                self.ident(unit);
                self.span(span);
            }
            Statement::Tolerance { args, span } => {
                self.args(args);
                self.span(span);
            }
            Statement::Import {
                path,
                name,
                args,
                span,
            } => {
                self.string(path);
                self.ident(name);
                if let Some(a) = args {
                    self.args(a);
                }
                self.span(span);
            }
            Statement::Plate { name, value, span } => {
                self.ident(name);
                match value {
                    PlateExpr::Call(c) => self.call(c),
                    PlateExpr::Ref(r) => self.plate_ref(r),
                }
                self.span(span);
            }
            Statement::Module { name, items, span } => {
                self.ident(name);
                self.items(items);
                self.span(span);
            }
            Statement::Sequence { items, span } => {
                self.items(items);
                self.span(span);
            }
            Statement::Joints { entries, span } => {
                for ast::JointDefault {
                    contact_type,
                    joint,
                    span,
                } in entries
                {
                    self.ident(contact_type);
                    self.call(joint);
                    self.span(span);
                }
                self.span(span);
            }
            Statement::Contact { a, b, spec, span } => {
                self.plate_ref(a);
                self.plate_ref(b);
                match spec {
                    ContactSpec::None(s) => self.span(s),
                    ContactSpec::Joint { joint, insertion } => {
                        match joint {
                            JointSpec::Default(s) => self.span(s),
                            JointSpec::Joint(c) => self.call(c),
                        }
                        if let Some(c) = insertion {
                            self.call(c);
                        }
                    }
                }
                self.span(span);
            }
            Statement::Machine { name, args, span } | Statement::Robot { name, args, span } => {
                self.ident(name);
                self.args(args);
                self.span(span);
            }
            Statement::Output { path, span } => {
                self.string(path);
                self.span(span);
            }
        }
    }

    fn ident(&mut self, i: &mut ast::Ident) {
        let ast::Ident { name: _, span } = i;
        self.span(span);
    }

    fn string(&mut self, s: &mut ast::StringLit) {
        let ast::StringLit { value: _, span } = s;
        self.span(span);
    }

    fn value(&mut self, v: &mut Value) {
        match v {
            Value::Number(ast::Number {
                value: _,
                unit: _,
                span,
            }) => self.span(span),
            Value::String(s) => self.string(s),
            Value::Ident(i) => self.ident(i),
            Value::Tuple(items, span) | Value::List(items, span) => {
                items.iter_mut().for_each(|v| self.value(v));
                self.span(span);
            }
            Value::Call(c) => self.call(c),
        }
    }

    fn args(&mut self, a: &mut Args) {
        let Args {
            positional,
            named,
            span,
        } = a;
        positional.iter_mut().for_each(|v| self.value(v));
        for NamedArg { key, value, span } in named {
            self.ident(key);
            self.value(value);
            self.span(span);
        }
        self.span(span);
    }

    fn call(&mut self, c: &mut Call) {
        let Call { name, args, span } = c;
        self.ident(name);
        if let Some(a) = args {
            self.args(a);
        }
        self.span(span);
    }

    fn plate_ref(&mut self, r: &mut PlateRef) {
        match r {
            PlateRef::Name(i) => self.ident(i),
            PlateRef::Index {
                import,
                index: _,
                index_span,
                span,
            } => {
                self.ident(import);
                self.span(index_span);
                self.span(span);
            }
            PlateRef::Id {
                import,
                id: _,
                id_span,
                span,
            } => {
                self.ident(import);
                self.span(id_span);
                self.span(span);
            }
            PlateRef::All { import, span } => {
                self.ident(import);
                self.span(span);
            }
        }
    }

    fn items(&mut self, l: &mut ItemList) {
        let ItemList { items, span } = l;
        for item in items {
            match item {
                Item::Ref(r) => self.plate_ref(r),
                Item::List(l) => self.items(l),
            }
        }
        self.span(span);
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
