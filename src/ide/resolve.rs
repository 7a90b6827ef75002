//! What the names of a syntax tree refer to in its model, and what lies at
//! an offset: the shared ground of hover, navigation and code actions.
//!
//! Names are those of the source map's identifier index, which lowering
//! fills as its resolver (`model/refs.rs`) resolved them; the name at an
//! offset is a binary search of it. The parameters of a form come from the
//! model's one table, [`crate::model::schema_of`].
//!
//! Everything here works on one solve's tree and model, in that solve's
//! byte offsets; the handlers map offsets to and from the editor's text.

use crate::diagnostics::Span;
use crate::model::params::Param;
use crate::model::source_map::Argument;
use crate::model::units::Kind;
use crate::model::{ContactType, JointKind, Model, PlateId, PlateOrigin, SourceMap, schema_of};
use crate::syntax::ast::{self, Call, ContactSpec, Ident, JointSpec, PlateExpr, Statement};

pub use crate::model::source_map::{Entity, Occurrence};

/// The names of the `module` statements.
pub fn module_names(file: &ast::File) -> Vec<&Ident> {
    file.statements
        .iter()
        .filter_map(|s| match s {
            Statement::Module { name, .. } => Some(name),
            _ => None,
        })
        .collect()
}

/// The import called `name`.
pub fn import_by_name(model: &Model, name: &str) -> Option<usize> {
    model.imports.iter().position(|i| i.name == name)
}

/// What lies at an offset, besides names.
#[derive(Clone, Debug)]
pub enum Hit {
    /// A name (the innermost one at the offset).
    Name(Occurrence),
    /// The path string of an import.
    ImportPath {
        /// The import (index into `Model::imports`).
        import: usize,
        /// The string literal.
        span: Span,
    },
    /// A parameter key of a form.
    Param {
        /// The form (`dowel`, `machine`, …).
        form: String,
        /// The parameter.
        param: &'static Param,
        /// The key.
        span: Span,
    },
    /// The name of a joint (`tenon` in `tenon(count: 2)`).
    Joint {
        /// Which joint.
        kind: JointKind,
        /// The name.
        span: Span,
    },
    /// A contact type keyword (`face_to_face: …` in `joints { }`).
    ContactType {
        /// Which type.
        kind: ContactType,
        /// The keyword.
        span: Span,
    },
    /// The value of a choice parameter (`linuxcnc` in `post: linuxcnc`).
    Choice {
        /// The form (`machine`, …).
        form: String,
        /// The parameter.
        param: &'static Param,
        /// The value as written.
        value: String,
        /// The value.
        span: Span,
    },
    /// The name of the `machine` or `robot` statement.
    Setup {
        /// `machine` or `robot`.
        form: &'static str,
        /// The name.
        span: Span,
    },
    /// Anywhere else in a `contact` statement.
    Contact {
        /// Index into `Model::contacts`.
        decl: usize,
        /// The statement.
        span: Span,
    },
}

fn on(span: Span, offset: usize) -> bool {
    span.start <= offset && offset <= span.end
}

/// What is at `offset` of the solve's text. A name wins over the statement
/// around it; of two names (`box` in `box.3`), the shorter.
pub fn hit(file: &ast::File, model: &Model, map: &SourceMap, offset: usize) -> Option<Hit> {
    if let Some(o) = map.name_at(offset) {
        return Some(Hit::Name(o.clone()));
    }
    // An argument's key or named value: the argument index.
    if let Some(h) = map.arg_at(offset).and_then(|a| arg_hit(a, offset)) {
        return Some(h);
    }
    let statement = file.statements.iter().find(|s| on(s.span(), offset))?;
    match statement {
        Statement::Import { path, name, .. } => {
            let import = import_by_name(model, &name.name)?;
            on(path.span, offset).then_some(Hit::ImportPath {
                import,
                span: path.span,
            })
        }
        Statement::Plate {
            value: PlateExpr::Call(c),
            ..
        } => call_hit(c, offset),
        Statement::Machine { name, .. } | Statement::Robot { name, .. }
            if on(name.span, offset) =>
        {
            Some(Hit::Setup {
                form: if matches!(statement, Statement::Machine { .. }) {
                    "machine"
                } else {
                    "robot"
                },
                span: name.span,
            })
        }
        Statement::Joints { entries, .. } => {
            let entry = entries.iter().find(|e| on(e.span, offset))?;
            if on(entry.contact_type.span, offset) {
                return ContactType::from_name(&entry.contact_type.name).map(|kind| {
                    Hit::ContactType {
                        kind,
                        span: entry.contact_type.span,
                    }
                });
            }
            call_hit(&entry.joint, offset)
        }
        Statement::Contact { spec, span, .. } => {
            let inner = match spec {
                ContactSpec::Joint { joint, insertion } => {
                    let joint = match joint {
                        JointSpec::Joint(c) => call_hit(c, offset),
                        JointSpec::Default(_) => None,
                    };
                    joint.or_else(|| insertion.as_ref().and_then(|c| call_hit(c, offset)))
                }
                ContactSpec::None(_) => None,
            };
            inner.or_else(|| {
                // In statement order, so sorted by span.
                let decl = map
                    .contacts
                    .binary_search_by_key(&span.start, |c| c.statement.start)
                    .ok()
                    .filter(|&k| map.contacts[k].statement == *span)?;
                Some(Hit::Contact { decl, span: *span })
            })
        }
        _ => None,
    }
}

/// The name of a call (its arguments are the argument index's).
fn call_hit(call: &Call, offset: usize) -> Option<Hit> {
    if on(call.name.span, offset) {
        return JointKind::from_name(&call.name.name).map(|kind| Hit::Joint {
            kind,
            span: call.name.span,
        });
    }
    None
}

/// What of argument `arg` lies at `offset`: its key, or its value where it
/// is a choice.
fn arg_hit(arg: &Argument, offset: usize) -> Option<Hit> {
    let param = schema_of(arg.form)?.iter().find(|p| p.name == arg.param)?;
    if on(arg.key, offset) {
        return Some(Hit::Param {
            form: arg.form.to_string(),
            param,
            span: arg.key,
        });
    }
    match (&arg.name, param.kind) {
        (Some((value, span)), Kind::Choice(_)) if on(*span, offset) => Some(Hit::Choice {
            form: arg.form.to_string(),
            param,
            value: value.clone(),
            span: *span,
        }),
        _ => None,
    }
}

/// The `contact` statement that speaks of plates `a` and `b`, if any.
pub fn contact_decl(model: &Model, a: PlateId, b: PlateId) -> Option<usize> {
    model
        .contacts
        .iter()
        .position(|d| (d.a, d.b) == (a, b) || (d.a, d.b) == (b, a))
}

/// How to write a reference to plate `p` in the source: its name where that
/// is an identifier or `IMPORT.INDEX`, else `IMPORT."ID"`.
pub fn plate_ref_text(model: &Model, map: &SourceMap, p: PlateId) -> String {
    let plate = &model.plates[p];
    match &plate.origin {
        PlateOrigin::Import {
            import,
            id: Some(id),
            ..
        } if map.plates.get(p).is_none_or(|w| w.alias.is_none()) && !is_identifier(id) => {
            let escaped = id.replace('\\', "\\\\").replace('"', "\\\"");
            format!("{}.\"{escaped}\"", model.imports[*import].name)
        }
        _ => plate.name.clone(),
    }
}

/// Whether `s` is an identifier of the language (and not a keyword).
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && !ast::KEYWORDS.contains(&s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::{self, Timings};

    fn solve(text: &str) -> crate::solve::Solution {
        let mut t = Timings::default();
        let parsed = solve::parse(text, &mut t);
        solve::solve(parsed, &Default::default(), &mut t)
    }

    const SRC: &str =
        "plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
plate b = extrude(outline: [(0,0,10), (100,0,10), (100,100,10), (0,100,10)], thickness: 10);
module m = [a, b];
sequence [m];
contact(a, b): dowel(count: 2);
";

    #[test]
    fn names_resolve_to_their_declarations() {
        let s = solve(SRC);
        let occ = &s.source_map.names;
        let a: Vec<&Occurrence> = occ
            .iter()
            .filter(|o| o.entity == Entity::Plate(0))
            .collect();
        assert_eq!(a.len(), 3);
        assert!(a[0].decl && !a[1].decl);
        assert_eq!(
            occ.iter()
                .filter(|o| o.entity == Entity::Module("m".into()))
                .count(),
            2
        );
    }

    #[test]
    fn hits_find_parameters_joints_and_contacts() {
        let s = solve(SRC);
        let at = |needle: &str| SRC.rfind(needle).unwrap() + 1;
        assert!(matches!(
            hit(&s.file, &s.model, &s.source_map, at("count")),
            Some(Hit::Param { param, .. }) if param.name == "count" && param.symbol == "n_d"
        ));
        assert!(matches!(
            hit(&s.file, &s.model, &s.source_map, at("dowel")),
            Some(Hit::Joint {
                kind: JointKind::Dowel,
                ..
            })
        ));
        assert!(matches!(
            hit(&s.file, &s.model, &s.source_map, at("contact")),
            Some(Hit::Contact { decl: 0, .. })
        ));
        assert!(matches!(
            hit(&s.file, &s.model, &s.source_map, at("thickness")),
            Some(Hit::Param { form, .. }) if form == "extrude"
        ));
    }

    #[test]
    fn references_through_imports_and_aliases_resolve_as_lowering_resolved_them() {
        let text = "import \"tests/data/ibois/type_plates_name_top_to_top_pairs.xml\" as box;
module m = [box.0, lid, a];
plate lid = box.1;
plate a = extrude(outline: [(0,0,900), (100,0,900), (100,100,900), (0,100,900)], thickness: 10);
sequence [m, box.*];
";
        let f = crate::ide::Fixture::new(text);
        let s = f.analysis().model.solution();
        assert!(!s.model.imports[0].plates.is_empty(), "{:?}", s.diagnostics);
        let written = |o: &Occurrence| &text[o.span.start..o.span.end];
        let got: Vec<(&str, Entity, bool, bool)> = s
            .source_map
            .names
            .iter()
            .map(|o| (written(o), o.entity.clone(), o.decl, o.through_import))
            .collect();
        let (p0, p1) = (s.model.imports[0].plates[0], s.model.imports[0].plates[1]);
        let a = s.model.plate_by_name("a").unwrap();
        let m = || Entity::Module("m".into());
        assert_eq!(
            got,
            [
                ("box", Entity::Import(0), true, false),
                ("m", m(), true, false),
                ("box", Entity::Import(0), false, false),
                ("box.0", Entity::Plate(p0), false, true),
                ("lid", Entity::Plate(p1), false, false),
                ("a", Entity::Plate(a), false, false),
                ("lid", Entity::Plate(p1), true, false),
                ("box", Entity::Import(0), false, false),
                ("box.1", Entity::Plate(p1), false, true),
                ("a", Entity::Plate(a), true, false),
                ("m", m(), false, false),
                ("box", Entity::Import(0), false, false),
            ]
        );
    }

    #[test]
    fn references_are_written_as_the_language_reads_them() {
        assert!(is_identifier("wall_1"));
        assert!(!is_identifier("1wall"));
        assert!(!is_identifier("plate"));
        assert!(!is_identifier("a b"));
    }
}
