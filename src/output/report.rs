//! `report.md`: a review of the solved model for people — plates, contacts,
//! steps and warnings — deterministic like every artefact.

use std::fmt::Write;

use crate::assembly::Assembly;
use crate::diagnostics::Diagnostic;
use crate::joints::{ContourEdit, Joints};
use crate::line_index::LineIndex;
use crate::model::units::Kind;
use crate::model::{Constraint, ContactAction, Joint, Model};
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

    plates_section(&mut out, model, contacts, assembly, &index);
    contacts_section(&mut out, model, contacts, assembly, &index, kept);
    planned_orders(&mut out, model, contacts, assembly);
    steps_section(&mut out, model, contacts, assembly, &index);
    if let Some(joints) = joints {
        joints_section(&mut out, model, contacts, &index, joints);
    }
    warnings_section(&mut out, source, text, diagnostics);
    out
}

/// "Plates": each plate's thickness, area, holes, contacts and the step
/// that inserts it.
fn plates_section(
    out: &mut String,
    model: &Model,
    contacts: &[Contact],
    assembly: &Assembly,
    index: &[Option<usize>],
) {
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
        "| plate | thickness (mm) | area (mm²) | holes | contacts | inserted at step |"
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
            fixed(g.area, 0),
            g.holes.len(),
            contacts_of[p],
            step
        );
    }
}

/// "Contacts": the kept contacts with their step and insertion, then the
/// ones discarded by a `contact` statement.
fn contacts_section(
    out: &mut String,
    model: &Model,
    contacts: &[Contact],
    assembly: &Assembly,
    index: &[Option<usize>],
    kept: usize,
) {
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
}

/// "Assembly steps": each step's module, plates, contacts, insertion and
/// margin.
fn steps_section(
    out: &mut String,
    model: &Model,
    contacts: &[Contact],
    assembly: &Assembly,
    index: &[Option<usize>],
) {
    let _ = writeln!(out, "\n## Assembly steps\n");
    if assembly.steps.is_empty() {
        let _ = writeln!(out, "No steps.");
    } else {
        let _ = writeln!(
            out,
            "| step | module | moving | into | contacts | insertion | margin |"
        );
        let _ = writeln!(out, "|---:|---|---|---|---:|---|---:|");
        let mut at_zero = false;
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
                margin_cell(model, contacts, s, &mut at_zero),
            );
        }
        if at_zero {
            let _ = writeln!(
                out,
                "\n⚠ margin 0°: the insertion vector lies on the edge of a contact's insertion domain. \
                 The element must slide exactly along a face of the plates it joins; an error towards \
                 the other side blocks it. \"fixed\" is a step held to one vector by `direction(…)`; \
                 \"no bound\" a step whose contacts allow a whole circle or sphere of vectors."
            );
        }
    }
}

/// "Warnings": each warning at its line and column.
fn warnings_section(out: &mut String, source: &str, text: &str, diagnostics: &[Diagnostic]) {
    if diagnostics.is_empty() {
        return;
    }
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

/// The margin of a step (section 4.2: the angle by which its insertion
/// vector could turn before leaving a contact's domain): "fixed" when a
/// `direction(…)` holds the step to one vector, "no bound" when no
/// inequality bounds it, "0.0° ⚠" on the edge of a domain (`at_zero` set).
fn margin_cell(
    model: &Model,
    contacts: &[Contact],
    s: &crate::assembly::SolvedStep,
    at_zero: &mut bool,
) -> String {
    let Some(i) = s.insertion.as_ref() else {
        return "—".to_string();
    };
    let directed = s.contacts.iter().any(|&k| {
        let c = &contacts[k];
        model.contacts.iter().any(|d| {
            (d.a.min(d.b), d.a.max(d.b)) == (c.a, c.b)
                && matches!(
                    d.action,
                    ContactAction::Keep {
                        insertion: Some(Constraint::Direction(_)),
                        ..
                    }
                )
        })
    });
    let degrees = i.margin.to_degrees();
    if directed {
        "fixed (`direction`)".to_string()
    } else if i.margin >= std::f64::consts::PI - 1e-9 {
        "no bound".to_string()
    } else if degrees < 0.05 {
        *at_zero = true;
        "0.0° ⚠".to_string()
    } else {
        format!("{}°", fixed(degrees, 1))
    }
}

/// A joint's parameters as resolved (given or default), in schema order.
fn parameters(joint: &Joint) -> String {
    joint
        .kind
        .schema()
        .iter()
        .map(|p| {
            let given = joint.args.given.contains(p.name);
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

/// The "Adapted joints" section: every default joint that did not fit its
/// contact and was made smaller (issue 9), with what changed and why.
fn adapted_section(
    out: &mut String,
    model: &Model,
    contacts: &[Contact],
    built: &[(usize, usize)],
    joints: &Joints,
) {
    let adapted: Vec<_> = built
        .iter()
        .filter_map(|&(i, k)| Some((i, k, joints.joints[i].as_ref()?.adapted.as_ref()?)))
        .collect();
    if adapted.is_empty() {
        return;
    }
    let _ = writeln!(out, "\n## Adapted joints\n");
    let _ = writeln!(
        out,
        "Default joints that did not fit their contact, made smaller; write the joint to choose otherwise.\n"
    );
    let _ = writeln!(out, "| # | a | b | changed | as written | because |");
    let _ = writeln!(out, "|---:|---|---|---|---|---|");
    for (i, k, a) in adapted {
        let c = &contacts[i];
        let _ = writeln!(
            out,
            "| {k} | `{}` | `{}` | {} | `{}` | {} |",
            model.plates[c.a].name,
            model.plates[c.b].name,
            a.changed,
            a.written,
            a.because.replace('|', "\\|")
        );
    }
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
    let mut per_plate = vec![Parts::default(); model.plates.len()];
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
            per_plate[p].joints += 1;
        }
        for (p, solid) in &g.add {
            per_plate[*p].added += 1;
            per_plate[*p].gained += solid.volume().abs();
        }
        for (p, solid) in &g.subtract {
            per_plate[*p].cut += 1;
            per_plate[*p].lost += solid.volume().abs();
        }
        for (p, e) in &g.edits {
            match e {
                ContourEdit::Hole(_) => per_plate[*p].holes += 1,
                ContourEdit::Pocket(_) => per_plate[*p].pockets += 1,
                ContourEdit::Outline { .. } => {}
            }
        }
        if !g.independent.is_empty() {
            // A dowel joins both plates: list it with the first.
            per_plate[c.a].dowels += g.independent.len();
        }
    }
    adapted_section(out, model, contacts, &built, joints);
    let _ = writeln!(out, "\n## Parts per plate\n");
    let _ = writeln!(
        out,
        "Cut solids are every solid a plate's joints remove from it (notches, slots, \
         mortises, holes, pockets); of them, through holes and blind cuts are counted apart.\n"
    );
    let _ = writeln!(
        out,
        "| plate | joints | added solids | cut solids | through holes | blind cuts | dowels | added (mm³) | removed (mm³) |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (p, plate) in model.plates.iter().enumerate() {
        let n = &per_plate[p];
        if n.joints == 0 {
            continue;
        }
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
            plate.name,
            n.joints,
            n.added,
            n.cut,
            n.holes,
            n.pockets,
            n.dowels,
            fixed(n.gained, 0),
            fixed(n.lost, 0)
        );
    }
}

/// What a plate's joints do to it, for "Parts per plate".
#[derive(Clone, Default)]
struct Parts {
    joints: usize,
    added: usize,
    cut: usize,
    holes: usize,
    pockets: usize,
    dowels: usize,
    /// Volume of the added solids, mm³.
    gained: f64,
    /// Volume of the cut solids, mm³.
    lost: f64,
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

/// The "Fabrication" section (FABRICATION.md): the machine, then per plate
/// its program, cuts, notches, toolpath length and machining time, and the
/// totals. Appended to the report by the driver.
pub fn fabrication_section(
    model: &Model,
    fabrication: &crate::fabrication::Fabrication,
    programs: &[Option<String>],
) -> String {
    let mut out = String::new();
    let m = &fabrication.machine;
    let _ = writeln!(out, "\n## Fabrication\n");
    let _ = writeln!(
        out,
        "Machine `{}`{}: `{}`, {} axes, tool ⌀ {} mm, notch `{}`, feed {} mm/min, plunge {} mm/min, \
         stepdown {} mm, overcut {} mm; times from the feeds, rapids at {} mm/min.\n",
        m.name,
        if fabrication.declared {
            ""
        } else {
            " (no `machine` statement: the defaults)"
        },
        m.post,
        m.axes,
        fixed(m.tool, 1),
        m.notch,
        fixed(m.feed, 0),
        fixed(m.plunge, 0),
        fixed(m.stepdown, 1),
        fixed(m.overcut, 1),
        fixed(crate::fabrication::RAPID_MM_PER_MIN, 0)
    );
    let _ = writeln!(
        out,
        "| plate | program | stock (mm) | cuts | passes | notches | toolpath (mm) | time (s) |"
    );
    let _ = writeln!(out, "|---|---|---|---:|---:|---:|---:|---:|");
    let (mut cuts, mut passes, mut notches, mut length, mut time) = (0, 0, 0, 0.0, 0.0);
    let mut missing = Vec::new();
    for (p, plate) in model.plates.iter().enumerate() {
        let plan = fabrication.plates.get(p).and_then(Option::as_ref);
        let program = programs.get(p).and_then(Option::as_ref);
        let (Some(plan), Some(program)) = (plan, program) else {
            missing.push(format!("`{}`", plate.name));
            continue;
        };
        let [l, w, t] = plan.stock;
        let _ = writeln!(
            out,
            "| `{}` | `{}` | {} × {} × {} | {} | {} | {} | {} | {} |",
            plate.name,
            program,
            fixed(l, 1),
            fixed(w, 1),
            fixed(t, 1),
            plan.cuts.len(),
            plan.passes,
            plan.notches,
            fixed(plan.length_mm, 0),
            fixed(plan.time_s, 0)
        );
        cuts += plan.cuts.len();
        passes += plan.passes;
        notches += plan.notches;
        length += plan.length_mm;
        time += plan.time_s;
    }
    let _ = writeln!(
        out,
        "| **total** | | | {cuts} | {passes} | {notches} | {} | {} |",
        fixed(length, 0),
        fixed(time, 0)
    );
    if !fabrication.unplanned.is_empty() {
        let _ = writeln!(
            out,
            "\nThe default machine cannot cut these plates; write a `machine` statement that fits:\n"
        );
        for (p, why) in &fabrication.unplanned {
            let _ = writeln!(out, "- `{}`: {why}", model.plates[*p].name);
        }
    } else if !missing.is_empty() {
        let _ = writeln!(out, "\nWithout a program: {}.", missing.join(", "));
    }
    out
}

/// The robot section (ROBOT.md): one table per module the robot assembles,
/// a row per plate in the module's order, with its insertion, the depth its
/// joints engage over, and the frame nearest a joint limit.
pub fn robot(robot: &crate::robot::Trajectories) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "\n## Robot\n");
    for p in &robot.programs {
        let ext = match p.arm.vendor {
            crate::robot::models::Vendor::Abb => "mod",
            crate::robot::models::Vendor::Kuka => "src",
        };
        let stem = super::files::sanitize_file_name(&p.module);
        let _ = writeln!(
            out,
            "### Module `{}`: {} plates, `{}`, `robot/{stem}.{ext}`\n",
            p.module,
            p.plates.len(),
            p.arm.name
        );
        let _ = writeln!(
            out,
            "| # | plate | step | insertion | engagement (mm) | frames | nearest limit |"
        );
        let _ = writeln!(out, "|---:|---|---:|---|---:|---:|---|");
        for (i, path) in p.plates.iter().enumerate() {
            let (f, j, m) = path.worst();
            let _ = writeln!(
                out,
                "| {} | `{}` | {} | {} | {} | {} | J{} {}° from its limit at `{}` |",
                i + 1,
                path.name,
                path.step.map_or("—".to_string(), |s| s.to_string()),
                vector(&path.insertion),
                fixed(path.engagement, 1),
                path.frames.len(),
                j + 1,
                fixed(m, 1),
                path.frames[f].name
            );
        }
        let _ = writeln!(out);
    }
    out
}
