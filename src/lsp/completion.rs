//! `textDocument/completion`: keywords, contact types, joints, parameter
//! names from the schemas, and the model's plates and modules where a list
//! or a `contact(…)` expects them.
//!
//! The context comes from the text the editor has now ([`context::at`]); the
//! names come from the model (the last one without syntax errors).

use tower_lsp_server::ls_types::{
    CompletionItem, CompletionItemKind, CompletionResponse, Documentation, MarkupContent,
    MarkupKind, Position,
};

use crate::lsp::analysis::Analysis;
use crate::lsp::context::{self, Context};
use crate::lsp::describe;
use crate::lsp::resolve::{self, is_identifier, plate_ref_text};
use crate::model::units::Kind;
use crate::model::{ContactType, JointKind, PlateOrigin};
use crate::solve::Solution;
use crate::syntax::STATEMENT_KEYWORDS;

/// The completions at `position`.
pub fn completion(a: &Analysis, position: Position) -> Option<CompletionResponse> {
    let offset = a.positions().offset(position);
    let before = a.current.text.get(..offset)?;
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
                    CompletionItemKind::MODULE,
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
                    CompletionItemKind::ENUM_MEMBER,
                    format!(
                        "contact type; default joint `{}`",
                        t.default_joint().as_str()
                    ),
                );
                it.insert_text = Some(format!("{}: ", t.as_str()));
                it
            })
            .collect(),
        Context::JointsJoint => joints(),
        Context::ContactJoint => {
            let mut items = joints();
            items.push(item(
                "none",
                CompletionItemKind::KEYWORD,
                "discard this contact",
            ));
            items.push(item(
                "default",
                CompletionItemKind::KEYWORD,
                "the contact type's default joint",
            ));
            items
        }
        Context::AfterJoint => vec![item(
            "insertion",
            CompletionItemKind::KEYWORD,
            "replace the insertion constraint",
        )],
        Context::Constraint => vec![
            item(
                "cone",
                CompletionItemKind::FUNCTION,
                "cone(AXIS, HALF_ANGLE)",
            ),
            item("direction", CompletionItemKind::FUNCTION, "direction(V)"),
        ],
        Context::Units => ["mm", "cm", "m"]
            .iter()
            .map(|u| item(*u, CompletionItemKind::UNIT, "unit of bare lengths"))
            .collect(),
        Context::PlateValue => {
            let mut items = vec![
                item(
                    "extrude",
                    CompletionItemKind::FUNCTION,
                    "extrude(outline: […], thickness: L)",
                ),
                item(
                    "loft",
                    CompletionItemKind::FUNCTION,
                    "loft(top: […], bottom: […])",
                ),
            ];
            // An alias names an imported plate that has no name yet.
            items.extend(
                s.model
                    .plates
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| {
                        matches!(p.origin, PlateOrigin::Import { .. }) && p.alias_span.is_none()
                    })
                    .map(|(i, p)| {
                        item(
                            plate_ref_text(&s.model, i),
                            CompletionItemKind::STRUCT,
                            detail(p),
                        )
                    }),
            );
            items
        }
        Context::ImportMember { import } => members(s, &import),
        Context::Nothing => return None,
    };
    Some(CompletionResponse::Array(items))
}

fn item(
    label: impl Into<String>,
    kind: CompletionItemKind,
    detail: impl Into<String>,
) -> CompletionItem {
    CompletionItem {
        label: label.into(),
        kind: Some(kind),
        detail: Some(detail.into()),
        ..CompletionItem::default()
    }
}

fn keywords(words: &[&str]) -> Vec<CompletionItem> {
    words
        .iter()
        .map(|w| item(*w, CompletionItemKind::KEYWORD, "statement"))
        .collect()
}

fn joints() -> Vec<CompletionItem> {
    JointKind::ALL
        .iter()
        .map(|j| {
            item(
                j.as_str(),
                CompletionItemKind::FUNCTION,
                format!("joint for `{}` contacts", j.contact_type().as_str()),
            )
        })
        .collect()
}

fn parameters(form: &str, given: &[String]) -> Vec<CompletionItem> {
    let schema = if form == "import" {
        // `import "…" as NAME(units: m)`: the only key.
        return vec![item(
            "units",
            CompletionItemKind::PROPERTY,
            "unit of the file's coordinates",
        )];
    } else {
        resolve::schema_of(form)
    };
    let Some(schema) = schema else {
        return Vec::new();
    };
    schema
        .iter()
        .filter(|p| !given.iter().any(|g| g == p.name))
        .map(|p| {
            let mut it = item(p.name, CompletionItemKind::PROPERTY, p.meaning);
            it.insert_text = Some(format!("{}: ", p.name));
            it.documentation = Some(Documentation::MarkupContent(MarkupContent {
                kind: MarkupKind::Markdown,
                value: describe::parameter(form, p),
            }));
            it
        })
        .collect()
}

fn values(form: &str, key: &str) -> Vec<CompletionItem> {
    if form == "import" && key == "units" {
        return ["mm", "cm", "m"]
            .iter()
            .map(|u| {
                item(
                    *u,
                    CompletionItemKind::UNIT,
                    "unit of the file's coordinates",
                )
            })
            .collect();
    }
    let param = resolve::schema_of(form).and_then(|s| s.iter().find(|p| p.name == key));
    match param.map(|p| p.kind) {
        Some(Kind::Choice(names)) => names
            .iter()
            .map(|n| item(*n, CompletionItemKind::ENUM_MEMBER, key))
            .collect(),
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

fn plates(s: &Solution) -> Vec<CompletionItem> {
    s.model
        .plates
        .iter()
        .enumerate()
        .map(|(i, p)| {
            item(
                plate_ref_text(&s.model, i),
                CompletionItemKind::STRUCT,
                detail(p),
            )
        })
        .collect()
}

fn modules(s: &Solution) -> Vec<CompletionItem> {
    resolve::module_names(&s.file)
        .into_iter()
        .map(|m| item(m.name.clone(), CompletionItemKind::MODULE, "module"))
        .collect()
}

fn members(s: &Solution, import: &str) -> Vec<CompletionItem> {
    let Some(i) = resolve::import_by_name(&s.model, import) else {
        return Vec::new();
    };
    let mut items = vec![item(
        "*",
        CompletionItemKind::MODULE,
        "every plate of the import",
    )];
    for &p in &s.model.imports[i].plates {
        let plate = &s.model.plates[p];
        let PlateOrigin::Import { index, id, .. } = &plate.origin else {
            continue;
        };
        items.push(item(
            index.to_string(),
            CompletionItemKind::STRUCT,
            detail(plate),
        ));
        if let Some(id) = id.as_ref().filter(|id| is_identifier(id)) {
            items.push(item(id.clone(), CompletionItemKind::STRUCT, detail(plate)));
        }
    }
    items
}
