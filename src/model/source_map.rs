//! Where the model's entities are written: the [`SourceMap`] that lowering
//! returns beside the [`Model`], and the [`Locus`] by which a stage names
//! what a diagnostic is about.
//!
//! Stages after lowering read the model only; a diagnostic of theirs names
//! its entity (`Locus::Plate(3)`, `Locus::JointArg(…, "width")`) and the
//! driver locates it through the source map of the text being solved
//! ([`SourceMap::locate`]). A stage's result so stays valid, located
//! correctly, across an edit that moves every statement.

use std::collections::BTreeMap;

use super::{ContactType, PlateId};
use crate::diagnostics::{Diagnostic, Span};

/// What a joint's arguments belong to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ArgOwner {
    /// The joint of `contact` statement `i` (index into `Model::contacts`).
    Contact(usize),
    /// The `joints { TYPE: …; }` entry of a contact type.
    Default(ContactType),
}

/// The entity a stage's diagnostic is about, located at the end of a solve
/// through the current [`SourceMap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Locus {
    /// A plate where people see its name: its alias, else its declaration.
    Plate(PlateId),
    /// A plate's declaration (the `plate` statement's name, or the
    /// `import` path).
    PlateDecl(PlateId),
    /// `contact` statement `i`.
    Contact(usize),
    /// The joint name written in `contact` statement `i`.
    ContactJoint(usize),
    /// The insertion constraint of `contact` statement `i`, else the
    /// statement.
    ContactInsertion(usize),
    /// A contact type's entry of the `joints` block.
    JointDefault(ContactType),
    /// A joint argument as written.
    JointArg(ArgOwner, &'static str),
    /// Element `index` of module `module` (indices of `Sequence::modules`
    /// and its elements): where an assembly step's moving element is written.
    Element(usize, usize),
    /// The `auto` keyword of module `m`.
    Auto(usize),
    /// The `machine` statement.
    Machine,
    /// The first of these `machine` arguments that is written, else the
    /// statement.
    MachineArgs(&'static [&'static str]),
    /// The `robot` statement.
    Robot,
    /// Name `i` of the `robot`'s `modules` list.
    RobotModule(usize),
}

/// A thing a name can refer to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Entity {
    /// A plate of the model.
    Plate(PlateId),
    /// A named module (by name: modules are the sequence's, not the
    /// tree's, and a module that failed to build still has its name).
    Module(String),
    /// An import (index into `Model::imports`).
    Import(usize),
}

/// One place where a name is written: an entry of the identifier index,
/// [`SourceMap::names`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Occurrence {
    /// What it names.
    pub entity: Entity,
    /// Where.
    pub span: Span,
    /// Whether this is the declaration.
    pub decl: bool,
    /// Whether the plate is written through its import (`box.3`,
    /// `box.id`): its definition is then in the geometry file.
    pub through_import: bool,
}

/// A named argument of a form, as written: an entry of the argument
/// index, [`SourceMap::args`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Argument {
    /// From the key to the end of the value.
    pub span: Span,
    /// The key.
    pub key: Span,
    /// The form (`dowel`, `machine`, `extrude`, …: a key of
    /// [`crate::model::schema_of`]).
    pub form: &'static str,
    /// The parameter (of that form's schema).
    pub param: &'static str,
    /// The value when it is a name, with its span (`linuxcnc` in
    /// `post: linuxcnc`).
    pub name: Option<(String, Span)>,
}

/// Where one plate is written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlateSpans {
    /// The declaration: the `plate` statement's name, or the `import` path.
    pub decl: Span,
    /// The alias statement that renamed it, if any.
    pub alias: Option<Span>,
}

/// Where one `contact` statement is written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ContactSpans {
    /// The statement.
    pub statement: Span,
    /// The joint's name as written (`none`, `default` or the joint).
    pub joint: Span,
    /// The insertion constraint, if written.
    pub insertion: Option<Span>,
}

/// Every span of a lowered text, by the entity written there.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SourceMap {
    /// By plate id.
    pub plates: Vec<PlateSpans>,
    /// By import: (name, path literal).
    pub imports: Vec<(Span, Span)>,
    /// By `contact` statement.
    pub contacts: Vec<ContactSpans>,
    /// The `joints` block's entries.
    pub joint_defaults: BTreeMap<ContactType, Span>,
    /// Each written joint argument.
    pub joint_args: BTreeMap<(ArgOwner, &'static str), Span>,
    /// By module: the module, its elements, its `auto`.
    pub modules: Vec<ModuleSpans>,
    /// The `machine` statement.
    pub machine: Option<Span>,
    /// Each written `machine` argument, by name.
    pub machine_args: BTreeMap<&'static str, Span>,
    /// The `robot` statement.
    pub robot: Option<Span>,
    /// Each name of the `robot`'s `modules` list.
    pub robot_modules: Vec<Span>,
    /// The identifier index: every name of the text (declarations and
    /// references of plates, modules and imports) and what it names,
    /// sorted by span (start, then end). `box.3` is two entries with the
    /// same start: the import `box` and the plate `box.3`.
    pub names: Vec<Occurrence>,
    /// The argument index: every named argument of a form whose key is a
    /// parameter of it, in the forms the editor answers for (plates'
    /// calls, `tolerance`, `machine`, `robot`, joints and insertion
    /// constraints), sorted by span.
    pub args: Vec<Argument>,
}

/// Where one module is written.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ModuleSpans {
    /// The module's list.
    pub span: Span,
    /// Each element.
    pub elements: Vec<Span>,
    /// Its `auto`, if written.
    pub auto: Option<Span>,
}

impl SourceMap {
    /// The innermost name at `offset` (its span holds it, ends included):
    /// of two (`box` in `box.3`), the shorter. A binary search of
    /// [`SourceMap::names`]: names overlap only when they start together.
    pub fn name_at(&self, offset: usize) -> Option<&Occurrence> {
        let after = self.names.partition_point(|o| o.span.start <= offset);
        let mut best: Option<&Occurrence> = None;
        for o in self.names[..after].iter().rev() {
            if o.span.end < offset {
                // Sorted by (start, end): those before it start no later
                // and, not overlapping it, end before it too.
                break;
            }
            if best.is_none_or(|b| o.span.len() <= b.span.len()) {
                best = Some(o);
            }
        }
        best
    }

    /// The argument whose span holds `offset` (ends included): a binary
    /// search of [`SourceMap::args`], which do not overlap.
    pub fn arg_at(&self, offset: usize) -> Option<&Argument> {
        let after = self.args.partition_point(|a| a.span.start <= offset);
        let a = self.args[..after].last()?;
        (offset <= a.span.end).then_some(a)
    }

    /// Where `locus` is written; an empty span for an entity the map does
    /// not hold (a stage naming what lowering did not write).
    pub fn span(&self, locus: Locus) -> Span {
        self.find(locus).unwrap_or_default()
    }

    fn find(&self, locus: Locus) -> Option<Span> {
        match locus {
            Locus::Plate(p) => self.plates.get(p).map(|s| s.alias.unwrap_or(s.decl)),
            Locus::PlateDecl(p) => self.plates.get(p).map(|s| s.decl),
            Locus::Contact(i) => self.contacts.get(i).map(|c| c.statement),
            Locus::ContactJoint(i) => self.contacts.get(i).map(|c| c.joint),
            Locus::ContactInsertion(i) => self
                .contacts
                .get(i)
                .map(|c| c.insertion.unwrap_or(c.statement)),
            Locus::JointDefault(kind) => self.joint_defaults.get(&kind).copied(),
            Locus::JointArg(owner, name) => self.joint_args.get(&(owner, name)).copied(),
            Locus::Element(m, e) => self.modules.get(m)?.elements.get(e).copied(),
            Locus::Auto(m) => self.modules.get(m)?.auto,
            Locus::Machine => self.machine,
            Locus::MachineArgs(names) => names
                .iter()
                .find_map(|n| self.machine_args.get(n).copied())
                .or(self.machine),
            Locus::Robot => self.robot,
            Locus::RobotModule(i) => self.robot_modules.get(i).copied(),
        }
    }

    /// Gives every diagnostic that names an entity (and each of its related
    /// notes) that entity's span in this map; the others keep theirs.
    pub fn locate(&self, diagnostics: &mut [Diagnostic]) {
        for d in diagnostics {
            if let Some(at) = d.at {
                d.span = self.span(at);
            }
            for r in &mut d.related {
                if let Some(at) = r.at {
                    r.span = self.span(at);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::code;

    #[test]
    fn a_locus_is_located_through_the_map_and_falls_back_as_documented() {
        let mut map = SourceMap {
            plates: vec![
                PlateSpans {
                    decl: Span::new(1, 2),
                    alias: None,
                },
                PlateSpans {
                    decl: Span::new(3, 4),
                    alias: Some(Span::new(5, 6)),
                },
            ],
            contacts: vec![ContactSpans {
                statement: Span::new(10, 20),
                joint: Span::new(12, 14),
                insertion: None,
            }],
            machine: Some(Span::new(30, 40)),
            ..SourceMap::default()
        };
        map.machine_args.insert("post", Span::new(33, 35));
        assert_eq!(map.span(Locus::Plate(0)), Span::new(1, 2));
        assert_eq!(map.span(Locus::Plate(1)), Span::new(5, 6));
        assert_eq!(map.span(Locus::PlateDecl(1)), Span::new(3, 4));
        assert_eq!(map.span(Locus::ContactInsertion(0)), Span::new(10, 20));
        assert_eq!(map.span(Locus::ContactJoint(0)), Span::new(12, 14));
        assert_eq!(
            map.span(Locus::MachineArgs(&["axes", "post"])),
            Span::new(33, 35)
        );
        assert_eq!(map.span(Locus::MachineArgs(&["axes"])), Span::new(30, 40));
        // What the map does not hold has no place, rather than a wrong one.
        assert_eq!(map.span(Locus::Plate(7)), Span::default());

        let mut ds = vec![
            Diagnostic::error_at(code::MESH_FAILED, Locus::Plate(1), "m")
                .with_related_at(Locus::Contact(0), "r"),
            Diagnostic::error(code::MESH_FAILED, Span::new(8, 9), "kept"),
        ];
        map.locate(&mut ds);
        assert_eq!(
            (ds[0].span, ds[0].related[0].span, ds[1].span),
            (Span::new(5, 6), Span::new(10, 20), Span::new(8, 9))
        );
    }

    #[test]
    fn the_name_and_the_argument_at_an_offset_are_found_by_binary_search() {
        let name = |entity, start, end| Occurrence {
            entity,
            span: Span::new(start, end),
            decl: false,
            through_import: false,
        };
        // `box.3 … a … lid`: `box` and `box.3` start together.
        let map = SourceMap {
            names: vec![
                name(Entity::Import(0), 0, 3),
                name(Entity::Plate(3), 0, 5),
                name(Entity::Plate(7), 10, 11),
                name(Entity::Plate(8), 20, 23),
            ],
            args: vec![Argument {
                span: Span::new(30, 39),
                key: Span::new(30, 35),
                form: "dowel",
                param: "count",
                name: None,
            }],
            ..SourceMap::default()
        };
        let at = |offset| map.name_at(offset).map(|o| o.entity.clone());
        assert_eq!(at(0), Some(Entity::Import(0)));
        // On both: the shorter.
        assert_eq!(at(3), Some(Entity::Import(0)));
        assert_eq!(at(4), Some(Entity::Plate(3)));
        assert_eq!(at(5), Some(Entity::Plate(3)));
        assert_eq!((at(7), at(12), at(19)), (None, None, None));
        assert_eq!(
            (at(10), at(11), at(23)),
            (
                Some(Entity::Plate(7)),
                Some(Entity::Plate(7)),
                Some(Entity::Plate(8))
            )
        );
        let arg = |offset| map.arg_at(offset).map(|a| a.param);
        assert_eq!(
            (arg(29), arg(30), arg(39), arg(40)),
            (None, Some("count"), Some("count"), None)
        );
    }
}
