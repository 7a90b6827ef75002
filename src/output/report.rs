//! `report.md`: a review of the solved model for people — plates, contacts,
//! steps and warnings — deterministic like every artefact.

use std::fmt::Write;

use crate::assembly::Assembly;
use crate::diagnostics::Diagnostic;
use crate::joints::{ContourEdit, Joints};
use crate::line_index::LineIndex;
use crate::model::units::Kind;
use crate::model::{Joint, Model};
use crate::output::model_json::written_contacts;
use crate::topology::Contact;

fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    // No negative zero in a review.
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

fn vector(v: &crate::geometry::Vector3) -> String {
    format!("({}, {}, {})", fixed(v.x, 3), fixed(v.y, 3), fixed(v.z, 3))
}

/// The markdown text. `diagnostics` are the solution's (only warnings can
/// be there: reports are written from error-free solutions).
pub fn report(
    model: &Model,
    source: &str,
    text: &str,
    contacts: &[Contact],
    assembly: &Assembly,
    joints: Option<&Joints>,
    diagnostics: &[Diagnostic],
) -> String {
    let mut out = String::new();
    let index = written_contacts(contacts, Some(assembly));
    let kept = index.iter().filter(|i| i.is_some()).count();
    let _ = writeln!(out, "# `{source}` — model review\n");
    let _ = writeln!(
        out,
        "{} plates, {} contacts ({} discarded), {} assembly steps, {} warnings.\n",
        model.plates.len(),
        kept,
        contacts.len() - kept,
        assembly.steps.len(),
        diagnostics.len()
    );

    let mut step_of_plate = vec![None; model.plates.len()];
    for s in &assembly.steps {
        for &p in assembly.moving(s) {
            step_of_plate[p].get_or_insert(s.step.index);
        }
    }
    let mut contacts_of = vec![0usize; model.plates.len()];
    for (i, c) in contacts.iter().enumerate() {
        if index[i].is_some() {
            contacts_of[c.a] += 1;
            contacts_of[c.b] += 1;
        }
    }
    let _ = writeln!(out, "## Plates\n");
    let _ = writeln!(
        out,
        "| plate | thickness (mm) | area (m²) | holes | contacts | inserted at step |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|");
    for (p, plate) in model.plates.iter().enumerate() {
        let Some(g) = &plate.geometry else { continue };
        let step = step_of_plate[p].map_or("—".to_string(), |s| s.to_string());
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} | {} |",
            plate.name,
            fixed(g.thickness, 1),
            fixed(g.area / 1e6, 4),
            g.holes.len(),
            contacts_of[p],
            step
        );
    }

    let _ = writeln!(out, "\n## Contacts\n");
    if kept == 0 {
        let _ = writeln!(out, "No contacts.");
    } else {
        let _ = writeln!(
            out,
            "| # | a | b | type | zone area (mm²) | step | insertion |"
        );
        let _ = writeln!(out, "|---:|---|---|---|---:|---:|---|");
        for (i, c) in contacts.iter().enumerate() {
            let Some(k) = index[i] else { continue };
            let step = assembly.contact_step[i].map(|s| &assembly.steps[s]);
            let _ = writeln!(
                out,
                "| {k} | `{}` | `{}` | {} | {} | {} | {} |",
                model.plates[c.a].name,
                model.plates[c.b].name,
                c.kind.as_str(),
                fixed(c.area, 1),
                step.map_or("—".to_string(), |s| s.step.index.to_string()),
                step.and_then(|s| s.insertion.as_ref())
                    .map_or("—".to_string(), |i| vector(&i.vector)),
            );
        }
    }
    let by_plan: Vec<usize> = assembly
        .plans
        .iter()
        .flat_map(|p| p.discarded.iter().copied())
        .collect();
    let discarded: Vec<&Contact> = contacts
        .iter()
        .enumerate()
        .filter(|(i, _)| assembly.discarded[*i] && !by_plan.contains(i))
        .map(|(_, c)| c)
        .collect();
    if !discarded.is_empty() {
        let _ = writeln!(out, "\nDiscarded by `contact(A, B): none;`:\n");
        for c in discarded {
            let _ = writeln!(
                out,
                "- `{}` – `{}` ({})",
                model.plates[c.a].name,
                model.plates[c.b].name,
                c.kind.as_str()
            );
        }
    }

    planned_orders(&mut out, model, contacts, assembly);

    let _ = writeln!(out, "\n## Assembly steps\n");
    if assembly.steps.is_empty() {
        let _ = writeln!(out, "No steps.");
    } else {
        let _ = writeln!(
            out,
            "| step | module | moving | into | contacts | insertion | margin |"
        );
        let _ = writeln!(out, "|---:|---|---|---|---:|---|---:|");
        let list = |ps: &[usize]| {
            const SHOWN: usize = 8;
            let mut names: Vec<String> = ps
                .iter()
                .take(SHOWN)
                .map(|p| format!("`{}`", model.plates[*p].name))
                .collect();
            if ps.len() > SHOWN {
                names.push(format!("… ({} plates)", ps.len()));
            }
            names.join(", ")
        };
        for s in &assembly.steps {
            let _ = writeln!(
                out,
                "| {} | `{}` | {} | {} | {} | {} | {} |",
                s.step.index,
                s.module,
                list(assembly.moving(s)),
                list(assembly.fixed(s)),
                s.contacts.iter().filter(|c| index[**c].is_some()).count(),
                s.insertion
                    .as_ref()
                    .map_or("—".to_string(), |i| vector(&i.vector)),
                s.insertion.as_ref().map_or("—".to_string(), |i| format!(
                    "{}°",
                    fixed(i.margin.to_degrees(), 1)
                )),
            );
        }
    }

    if let Some(joints) = joints {
        joints_section(&mut out, model, contacts, &index, joints);
    }

    if !diagnostics.is_empty() {
        let lines = LineIndex::new(text);
        let _ = writeln!(out, "\n## Warnings\n");
        for d in diagnostics {
            let at = lines.line_col(text, d.span.start);
            let _ = writeln!(
                out,
                "- `{source}:{}:{}` {}[{}]: {}",
                at.line + 1,
                at.col + 1,
                d.severity.as_str(),
                d.code,
                d.message
            );
        }
    }
    out
}

/// A joint's parameters as resolved (given or default), in schema order.
fn parameters(joint: &Joint) -> String {
    joint
        .kind
        .schema()
        .iter()
        .map(|p| {
            let given = joint.args.number(p.name).is_some();
            let value = match (joint.value(p.name), p.kind) {
                (None, _) => p.default_text.to_string(),
                (Some(v), Kind::Length) => format!("{} mm", fixed(v, 1)),
                (Some(v), Kind::Angle) => format!("{}°", fixed(v.to_degrees(), 1)),
                (Some(v), Kind::Count) => format!("{v}"),
                (Some(v), _) => fixed(v, 3),
            };
            if given {
                format!("**{}** {value}", p.name)
            } else {
                format!("{} {value}", p.name)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The "Joints" and "Parts" sections: every contact's joint with its
/// parameters, then per plate what its joints add and cut and the
/// independent parts (dowels) it holds.
fn joints_section(
    out: &mut String,
    model: &Model,
    contacts: &[Contact],
    index: &[Option<usize>],
    joints: &Joints,
) {
    let _ = writeln!(out, "\n## Joints\n");
    let built: Vec<(usize, usize)> = joints
        .joints
        .iter()
        .enumerate()
        .filter_map(|(i, j)| Some((i, index[i]?)).filter(|_| j.is_some()))
        .collect();
    if built.is_empty() {
        let _ = writeln!(out, "No joints.");
        return;
    }
    let _ = writeln!(
        out,
        "Parameters in **bold** are written in the source; the others are defaults.\n"
    );
    let _ = writeln!(
        out,
        "| # | a | b | joint | parameters | solids (add / subtract / parts) |"
    );
    let _ = writeln!(out, "|---:|---|---|---|---|---|");
    let mut per_plate = vec![(0usize, 0usize, 0usize, 0usize, 0usize); model.plates.len()];
    for &(i, k) in &built {
        let Some(j) = joints.joints[i].as_ref() else {
            continue;
        };
        let c = &contacts[i];
        let g = &j.geometry;
        let _ = writeln!(
            out,
            "| {k} | `{}` | `{}` | {} | {} | {} / {} / {} |",
            model.plates[c.a].name,
            model.plates[c.b].name,
            j.joint.kind.as_str(),
            parameters(&j.joint),
            g.add.len(),
            g.subtract.len(),
            g.independent.len()
        );
        for p in [c.a, c.b] {
            per_plate[p].0 += 1;
        }
        for (p, _) in &g.add {
            per_plate[*p].1 += 1;
        }
        for (p, e) in &g.edits {
            match e {
                ContourEdit::Hole(_) => per_plate[*p].2 += 1,
                ContourEdit::Pocket(_) => per_plate[*p].3 += 1,
                ContourEdit::Outline { .. } => {}
            }
        }
        if !g.independent.is_empty() {
            // A dowel joins both plates: list it with the first.
            per_plate[c.a].4 += g.independent.len();
        }
    }
    let _ = writeln!(out, "\n## Parts per plate\n");
    let _ = writeln!(
        out,
        "| plate | joints | added solids | through holes | blind cuts | dowels |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|");
    for (p, plate) in model.plates.iter().enumerate() {
        let (n, add, holes, pockets, dowels) = per_plate[p];
        if n == 0 {
            continue;
        }
        let _ = writeln!(
            out,
            "| `{}` | {n} | {add} | {holes} | {pockets} | {dowels} |",
            plate.name
        );
    }
}

/// The orders `auto` planned: for each planned module, its elements in
/// order and the contacts given up.
fn planned_orders(out: &mut String, model: &Model, contacts: &[Contact], assembly: &Assembly) {
    if assembly.plans.is_empty() {
        return;
    }
    let _ = writeln!(out, "\n## Planned order (`auto`)\n");
    for plan in &assembly.plans {
        let steps: Vec<&crate::assembly::SolvedStep> = assembly
            .steps
            .iter()
            .filter(|s| s.step.module == plan.module)
            .collect();
        let label = steps.first().map_or("sequence", |s| s.module.as_str());
        let first: Vec<String> = steps
            .first()
            .map(|s| assembly.fixed(s))
            .unwrap_or_default()
            .iter()
            .take(8)
            .map(|&p| format!("`{}`", model.plates[p].name))
            .collect();
        let _ = writeln!(
            out,
            "`{label}`: {} elements, {} steps, {} contacts discarded{}.\n",
            plan.order.len(),
            steps.len(),
            plan.discarded.len(),
            if plan.stuck.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} elements placed without a feasible order",
                    plan.stuck.len()
                )
            }
        );
        if !first.is_empty() {
            let _ = writeln!(out, "Placed first: {}.\n", first.join(", "));
        }
        for &c in &plan.discarded {
            let c = &contacts[c];
            let _ = writeln!(
                out,
                "- discarded: `{}` – `{}` ({})",
                model.plates[c.a].name,
                model.plates[c.b].name,
                c.kind.as_str()
            );
        }
    }
}
