//! Moving the spans of a model and of diagnostics.

use super::Mover;
use crate::diagnostics::{Diagnostic, Related};
use crate::model::params::Checked;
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
            machine,
            robot,
            output: _,
        } = m;
        if let Some(r) = robot {
            self.span(&mut r.span);
            for (_, s) in r.modules.iter_mut().flatten() {
                self.span(s);
            }
        }
        if let Some(machine) = machine {
            let spans = &mut machine.spans;
            self.span(&mut spans.statement);
            for s in [&mut spans.axes, &mut spans.post, &mut spans.tool]
                .into_iter()
                .flatten()
            {
                self.span(s);
            }
        }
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

    fn joint(&mut self, j: &mut Joint) {
        let Joint { kind: _, args } = j;
        let Checked { values, given: _ } = args;
        for (_, span) in values.values_mut() {
            self.span(span);
        }
    }
}
