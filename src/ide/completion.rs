//! `textDocument/completion`: keywords, contact types, joints, parameter
//! names from the schemas, and the model's plates and modules where a list
//! or a `contact(…)` expects them.
//!
//! The context comes from the text the editor has now ([`context::at`]); the
//! names come from the model (the last one without syntax errors).

use crate::ide::Analysis;
use crate::ide::context::{self, Context};
use crate::ide::describe;
use crate::ide::resolve::{self, is_identifier, plate_ref_text};
use crate::model::units;
use crate::model::{ContactType, JointKind, PlateOrigin};
use crate::solve::Solution;
use crate::syntax::STATEMENT_KEYWORDS;

/// What a completion is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A keyword (`plate`, `none`, `insertion`, …).
    Keyword,
    /// A contact type, or a value of a choice parameter.
    Choice,
    /// A form with arguments: a joint, a shape, a constraint.
    Function,
    /// A module, or a set of an import's plates.
    Module,
    /// A unit.
    Unit,
    /// A plate.
    Plate,
    /// A parameter's name.
    Parameter,
}

/// One completion.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Item {
    /// What is shown, and inserted unless [`Item::insert`] says otherwise.
    pub label: String,
    /// What it is.
    pub kind: Kind,
    /// One line beside it.
    pub detail: String,
    /// What to insert instead of the label.
    pub insert: Option<String>,
    /// Its documentation, in Markdown.
    pub documentation: Option<String>,
}

/// The completions at `offset` of the current text.
pub fn completion(a: &Analysis, offset: usize) -> Option<Vec<Item>> {
    let before = a.current.get(..offset)?;
    let s = a.model.solution();
    let items = match context::at(before) {
        Context::Statement => keywords(&STATEMENT_KEYWORDS),
        Context::Args {
            form,
            value_of: None,
            given,
        } => parameters(&form, &given),
        Context::Args {
            form,
            value_of: Some(key),
            ..
        } => values(&form, &key),
        Context::ContactPlates => plates(s),
        Context::Items => {
            let mut items = plates(s);
            items.extend(modules(s));
            items.extend(s.model.imports.iter().map(|i| {
                item(
                    format!("{}.*", i.name),
                    Kind::Module,
                    format!("every plate of `{}`", i.path),
                )
            }));
            items
        }
        Context::JointsType => ContactType::ALL
            .iter()
            .map(|t| {
                let mut it = item(
                    t.as_str(),
                    Kind::Choice,
                    format!(
                        "contact type; default joint `{}`",
                        t.default_joint().as_str()
                    ),
                );
                it.insert = Some(format!("{}: ", t.as_str()));
                it
            })
            .collect(),
        Context::JointsJoint => joints(),
        Context::ContactJoint => {
            let mut items = joints();
            items.push(item("none", Kind::Keyword, "discard this contact"));
            items.push(item(
                "default",
                Kind::Keyword,
                "the contact type's default joint",
            ));
            items
        }
        Context::AfterJoint => vec![item(
            "insertion",
            Kind::Keyword,
            "replace the insertion constraint",
        )],
        Context::Constraint => vec![
            item("cone", Kind::Function, "cone(AXIS, HALF_ANGLE)"),
            item("direction", Kind::Function, "direction(V)"),
        ],
        Context::Units => ["mm", "cm", "m"]
            .iter()
            .map(|u| item(*u, Kind::Unit, "unit of bare lengths"))
            .collect(),
        Context::PlateValue => {
            let mut items = vec![
                item(
                    "extrude",
                    Kind::Function,
                    "extrude(outline: […], thickness: L)",
                ),
                item("loft", Kind::Function, "loft(top: […], bottom: […])"),
            ];
            // An alias names an imported plate that has no name yet.
            items.extend(
                s.model
                    .plates
                    .iter()
                    .enumerate()
                    .filter(|(i, p)| {
                        matches!(p.origin, PlateOrigin::Import { .. })
                            && s.source_map
                                .plates
                                .get(*i)
                                .is_none_or(|w| w.alias.is_none())
                    })
                    .map(|(i, p)| {
                        item(
                            plate_ref_text(&s.model, &s.source_map, i),
                            Kind::Plate,
                            detail(p),
                        )
                    }),
            );
            items
        }
        Context::ImportMember { import } => members(s, &import),
        Context::Nothing => return None,
    };
    Some(items)
}

fn item(label: impl Into<String>, kind: Kind, detail: impl Into<String>) -> Item {
    Item {
        label: label.into(),
        kind,
        detail: detail.into(),
        insert: None,
        documentation: None,
    }
}

fn keywords(words: &[&str]) -> Vec<Item> {
    words
        .iter()
        .map(|w| item(*w, Kind::Keyword, "statement"))
        .collect()
}

fn joints() -> Vec<Item> {
    JointKind::ALL
        .iter()
        .map(|j| {
            item(
                j.as_str(),
                Kind::Function,
                format!("joint for `{}` contacts", j.contact_type().as_str()),
            )
        })
        .collect()
}

fn parameters(form: &str, given: &[String]) -> Vec<Item> {
    let schema = if form == "import" {
        // `import "…" as NAME(units: m)`: the only key.
        return vec![item(
            "units",
            Kind::Parameter,
            "unit of the file's coordinates",
        )];
    } else {
        crate::model::schema_of(form)
    };
    let Some(schema) = schema else {
        return Vec::new();
    };
    schema
        .iter()
        .filter(|p| !given.iter().any(|g| g == p.name))
        .map(|p| {
            let mut it = item(p.name, Kind::Parameter, p.meaning);
            it.insert = Some(format!("{}: ", p.name));
            it.documentation = Some(describe::parameter(form, p));
            it
        })
        .collect()
}

fn values(form: &str, key: &str) -> Vec<Item> {
    if form == "import" && key == "units" {
        return ["mm", "cm", "m"]
            .iter()
            .map(|u| item(*u, Kind::Unit, "unit of the file's coordinates"))
            .collect();
    }
    let param = crate::model::schema_of(form).and_then(|s| s.iter().find(|p| p.name == key));
    match param.map(|p| p.kind) {
        Some(units::Kind::Choice(names)) => {
            names.iter().map(|n| item(*n, Kind::Choice, key)).collect()
        }
        _ => Vec::new(),
    }
}

fn detail(p: &crate::model::Plate) -> String {
    match &p.geometry {
        Some(g) => format!(
            "plate, {} mm thick",
            crate::model::params::trim(g.thickness)
        ),
        None => "plate".into(),
    }
}

fn plates(s: &Solution) -> Vec<Item> {
    s.model
        .plates
        .iter()
        .enumerate()
        .map(|(i, p)| {
            item(
                plate_ref_text(&s.model, &s.source_map, i),
                Kind::Plate,
                detail(p),
            )
        })
        .collect()
}

fn modules(s: &Solution) -> Vec<Item> {
    resolve::module_names(&s.file)
        .into_iter()
        .map(|m| item(m.name.clone(), Kind::Module, "module"))
        .collect()
}

fn members(s: &Solution, import: &str) -> Vec<Item> {
    let Some(i) = resolve::import_by_name(&s.model, import) else {
        return Vec::new();
    };
    let mut items = vec![item("*", Kind::Module, "every plate of the import")];
    for &p in &s.model.imports[i].plates {
        let plate = &s.model.plates[p];
        let PlateOrigin::Import { index, id, .. } = &plate.origin else {
            continue;
        };
        items.push(item(index.to_string(), Kind::Plate, detail(plate)));
        if let Some(id) = id.as_ref().filter(|id| is_identifier(id)) {
            items.push(item(id.clone(), Kind::Plate, detail(plate)));
        }
    }
    items
}
