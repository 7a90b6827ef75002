//! Moving the spans of a model and of diagnostics.

use super::Mover;
use crate::diagnostics::Span;
use crate::diagnostics::{Diagnostic, Related};
use crate::model::params::Checked;
use crate::model::source_map::{ContactSpans, ModuleSpans, PlateSpans, SourceMap};
use crate::model::{
    ContactAction, ContactDecl, Element, Import, Joint, JointDefault, Model, Module, Plate,
};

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

    pub fn model(&mut self, m: &mut Model) {
        let Model {
            units: _,
            tolerance: _,
            imports,
            plates,
            sequence,
            joint_defaults,
            contacts,
            machine: _, // its spans are the source map's
            robot: _,   // the same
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
            auto,
        } in &mut sequence.modules
        {
            for Element { kind: _, span } in elements {
                self.span(span);
            }
            self.span(span);
            if let Some(s) = auto {
                self.span(s);
            }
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
    }

    fn opt(&mut self, s: &mut Option<Span>) {
        if let Some(s) = s {
            self.span(s);
        }
    }

    fn joint(&mut self, j: &mut Joint) {
        let Joint { kind: _, args } = j;
        let Checked { values, given: _ } = args;
        for (_, span) in values.values_mut() {
            self.span(span);
        }
    }
}
