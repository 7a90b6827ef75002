//! Checks of the model as a whole, asked before its steps are solved: what
//! would make every step's message a consequence of something else (plates
//! whose solids overlap), and what the file asks for that this model never
//! uses (a `joints` entry for a contact type it does not have, a model
//! with no contact at all). A pure function of the model and its contacts.

use std::collections::BTreeMap;

use crate::diagnostics::{Diagnostic, Span, code};
use crate::model::{ContactType, Locus, Model, PlateGeometry, PlateOrigin};
use crate::topology::{Contact, Overlap, overlaps};

/// The diagnostics of the model as a whole. Errors among them (overlapping
/// plates) stop the assembly stage: its findings would be their
/// consequences.
pub fn preflight(model: &Model, contacts: &[Contact]) -> Vec<Diagnostic> {
    let plates: Vec<Option<&PlateGeometry>> =
        model.plates.iter().map(|p| p.geometry.as_ref()).collect();
    let mut diagnostics: Vec<Diagnostic> = overlaps(&plates, contacts, &model.tolerance)
        .iter()
        .map(|o| overlap(model, o))
        .collect();
    if !diagnostics.is_empty() {
        return diagnostics;
    }
    if let Some(d) = no_contact(model, contacts) {
        diagnostics.push(d);
    }
    diagnostics.extend(unused_joint_entries(model, contacts));
    diagnostics
}

fn declared_at(p: usize) -> Locus {
    Locus::Plate(p)
}

/// Paper, section 4.1 and Fig. 4: plates meet over a face or cross each
/// other; sharing volume otherwise is a mistake in the model.
fn overlap(model: &Model, o: &Overlap) -> Diagnostic {
    let (a, b) = (&model.plates[o.a], &model.plates[o.b]);
    let depth = crate::model::measure::mm(o.depth);
    let d = Diagnostic::error_at(
        code::PLATES_OVERLAP,
        declared_at(o.b),
        format!(
            "`{}` and `{}` overlap by {depth} (their solids intersect)",
            b.name, a.name
        ),
    )
    .with_label(format!("overlaps `{}`", a.name))
    .with_related_at(declared_at(o.a), format!("`{}` is declared here", a.name));
    if o.parallel {
        d.with_note(format!(
            "the two plates are parallel and share {depth} of thickness: a plate given twice, or one inside the other"
        ))
        .with_note("delete one of them, or move it so that the two meet over a face")
    } else {
        let mut d = d;
        for p in [o.b, o.a] {
            let plate = &model.plates[p];
            if let (PlateOrigin::Inline, Some(g)) = (&plate.origin, &plate.geometry) {
                let n = g.normal;
                let c = |x: f64| crate::model::params::trim((x * 1000.0).round() / 1000.0);
                d = d.with_note(format!(
                    "`{}` grows from its outline towards ({}, {}, {})",
                    plate.name,
                    c(n.x),
                    c(n.y),
                    c(n.z)
                ));
            }
        }
        d.with_note(
            "check the outline's orientation: `extrude` grows from its outline along the right-hand normal \
             (towards you when the outline runs counter-clockwise); reversing the order of the outline's points \
             makes it grow the other way",
        )
        .with_note(
            "plates meet over a face (a contact) or cross each other from side to side (a half-lap); \
             a plate that ends inside another is neither",
        )
    }
}

/// A model whose plates touch nowhere has nothing to join or assemble.
fn no_contact(model: &Model, contacts: &[Contact]) -> Option<Diagnostic> {
    if !contacts.is_empty() {
        return None;
    }
    if model.plates.is_empty() {
        return Some(
            Diagnostic::warning(code::NO_CONTACT, Span::new(0, 0), "the file declares no plate")
                .with_label("an empty model")
                .with_note(
                    "declare plates with `plate NAME = extrude(outline: [...], thickness: …);` or `import \"FILE\" as NAME;` (see docs/language.md)",
                ),
        );
    }
    let n = model.plates.len();
    let message = if n == 1 {
        "the model has one plate and so no contact".to_string()
    } else {
        format!("no two of the model's {n} plates are in contact")
    };
    Some(
        Diagnostic::warning_at(code::NO_CONTACT, Locus::Plate(0), message)
            .with_label("in contact with no plate")
            .with_note(format!(
                "contacts are faces that overlap within `tolerance(distance: {} mm)`: check the plates' coordinates and the file's `units`",
                crate::model::params::trim(model.tolerance.distance)
            )),
    )
}

/// `joints { TYPE: …; }` entries for a contact type no contact has.
fn unused_joint_entries(model: &Model, contacts: &[Contact]) -> Vec<Diagnostic> {
    let mut present: BTreeMap<ContactType, usize> = BTreeMap::new();
    for c in contacts {
        *present.entry(c.kind).or_default() += 1;
    }
    let found = if present.is_empty() {
        "the model has no contact".to_string()
    } else {
        let list: Vec<String> = present
            .iter()
            .map(|(k, n)| format!("{n} `{}`", k.as_str()))
            .collect();
        format!("its contacts are {}", list.join(", "))
    };
    model
        .joint_defaults
        .iter()
        .filter(|(kind, _)| !present.contains_key(kind))
        .map(|(kind, _)| {
            Diagnostic::warning_at(
                code::JOINT_ENTRY_UNUSED,
                Locus::JointDefault(*kind),
                format!(
                    "no contact of this model is `{}`: the entry is not used",
                    kind.as_str()
                ),
            )
            .with_label("matches no contact")
            .with_note(found.clone())
            .with_note("delete the entry, or give the joint to a contact type the model has")
        })
        .collect()
}
