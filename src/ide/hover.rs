//! `textDocument/hover`: what the plate, module, import, contact, joint,
//! parameter, contact type, choice value, keyword, machine or robot under
//! the cursor is, from the model (the last one without syntax errors while
//! the text has one).

use std::fmt::Write;

use crate::assembly::SolvedStep;
use crate::diagnostics::Span;
use crate::ide::Analysis;
use crate::ide::describe::{area, constraint_text, joint, joint_values, parameter, step_summary};
use crate::ide::glossary;
use crate::ide::resolve::{self, Entity, Hit};
use crate::model::params;
use crate::model::{ContactAction, ContactType, ElementKind, PlateId, PlateOrigin};
use crate::solve::Solution;

/// What a hover shows: Markdown, and the span of the current text it is
/// about (`None` if that was edited since the solve).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Hover {
    /// The text, in Markdown.
    pub markdown: String,
    /// What it is about.
    pub span: Option<Span>,
}

/// The hover at `offset` of the current text, if there is something to say.
pub fn hover(a: &Analysis, offset: usize) -> Option<Hover> {
    let view = &a.model;
    let offset = view.to_solved(offset)?;
    let s = view.solution();
    let hit = resolve::hit(&s.file, &s.model, &s.source_map, offset);
    // A keyword wins over the statement around it (`insertion`, `none` and
    // `default` lie inside a contact statement), but not outside any
    // statement, where it is in a comment. A contact statement's own
    // `contact` keeps the contact's hover: that is where one looks for it.
    if matches!(hit, None | Some(Hit::Contact { .. }))
        && let Some(statement) = s.file.statements.iter().find(|st| {
            let sp = st.span();
            sp.start <= offset && offset <= sp.end
        })
        && let Some((word, span)) = glossary::keyword_at(view.text(), statement.span(), offset)
        && !(word == "contact" && hit.is_some())
        && let Some(text) = glossary::keyword(word)
    {
        return Some(markdown(text, view.to_current(span)));
    }
    let (text, span) = match hit? {
        Hit::Name(o) => {
            let text = match &o.entity {
                Entity::Plate(p) => plate(s, *p),
                Entity::Module(name) => module(s, name),
                Entity::Import(i) => import(s, *i),
            };
            (text, o.span)
        }
        Hit::ImportPath { import: i, span } => (import(s, i), span),
        Hit::Param { form, param, span } => (parameter(&form, param), span),
        Hit::Joint { kind, span } => (joint(kind), span),
        Hit::Contact { decl, span } => (contact(s, decl), span),
        Hit::ContactType { kind, span } => (
            glossary::contact_type(&s.model, s.contacts.as_deref().map(Vec::as_slice), kind),
            span,
        ),
        Hit::Choice {
            form,
            param,
            value,
            span,
        } => (glossary::choice(&form, param, &value), span),
        Hit::Setup { form, span } => (glossary::setup(&s.model, form), span),
    };
    Some(markdown(text, view.to_current(span)))
}

fn markdown(markdown: String, span: Option<Span>) -> Hover {
    Hover { markdown, span }
}

/// The step in which element `element` of module `module` is inserted.
fn step_of(s: &Solution, module: usize, element: usize) -> Option<&SolvedStep> {
    s.assembly
        .as_ref()?
        .steps
        .iter()
        .find(|st| st.step.module == module && st.step.element == element)
}

fn plate(s: &Solution, p: PlateId) -> String {
    let model = &s.model;
    let plate = &model.plates[p];
    let mut out = format!("**plate `{}`**", plate.name);
    match &plate.origin {
        PlateOrigin::Inline => out.push_str(" · inline"),
        PlateOrigin::Import {
            import,
            index,
            line,
            ..
        } => {
            let _ = write!(out, " · `{}` plate {index}", model.imports[*import].path);
            if let Some(line) = line {
                let _ = write!(out, ", line {line}");
            }
        }
    }
    out.push_str("\n\n");
    match &plate.geometry {
        Some(g) => {
            let _ = write!(
                out,
                "thickness {} mm · area {}",
                params::trim(g.thickness),
                area(g.area)
            );
            if !g.holes.is_empty() {
                let _ = write!(out, " · {} holes", g.holes.len());
            }
        }
        None => out.push_str("invalid geometry (see the error)"),
    }
    out.push_str("\n\n");
    match &s.contacts {
        None => out.push_str("contacts: not found while a plate's geometry is invalid\n"),
        Some(contacts) => {
            let mine: Vec<(usize, &crate::topology::Contact)> = contacts
                .iter()
                .enumerate()
                .filter(|(_, c)| c.a == p || c.b == p)
                .collect();
            if mine.is_empty() {
                out.push_str("no contacts\n");
            } else {
                out.push_str("contacts:\n");
            }
            for (i, c) in mine {
                let other = if c.a == p { c.b } else { c.a };
                let _ = write!(
                    out,
                    "- `{}` {}, zone {}",
                    model.plates[other].name,
                    c.kind.as_str(),
                    area(c.area)
                );
                if let Some(a) = &s.assembly {
                    if a.discarded[i] {
                        out.push_str(", discarded");
                    } else if let Some(k) = a.contact_step[i] {
                        let _ = write!(out, ", step {}", a.steps[k].step.index);
                    }
                }
                let _ = write!(out, " · joint {}", contact_joint(s, c));
                out.push('\n');
            }
        }
    }
    out.push('\n');
    out.push_str(&placement(s, p));
    out.push_str(&machining(s, p));
    out.push_str(&robot_of(s, p));
    out
}

/// The robot's part in a plate (ROBOT.md): its module, each frame's
/// reachability and the worst joint margin; or why there is none yet.
fn robot_of(s: &Solution, p: PlateId) -> String {
    let Some(robot) = &s.model.robot else {
        return String::new();
    };
    let Some(trajectories) = &s.robot else {
        return if s.has_errors() {
            format!(
                "\n\nrobot `{}`: no trajectories while the file has errors",
                robot.name
            )
        } else {
            String::new()
        };
    };
    let Some((program, path)) = trajectories.plate(p) else {
        return format!(
            "\n\nrobot `{}`: not in the modules it assembles",
            robot.name
        );
    };
    let (f, j, m) = path.worst();
    let step = path.step.map_or_else(
        || "its module's first plate".to_string(),
        |s| format!("step {s}"),
    );
    let mut out = format!(
        "\n\n**robot** `{}` · module `{}` · {step} · {} frames, all reachable · worst joint margin: J{} {}° at `{}`",
        program.arm.name,
        program.module,
        path.frames.len(),
        j + 1,
        params::trim((m * 10.0).round() / 10.0),
        path.frames[f].name
    );
    let near: Vec<String> = path
        .frames
        .iter()
        .filter(|f| f.margin.1 < crate::robot::NEAR_LIMIT)
        .map(|f| format!("`{}` (J{} {:.1}°)", f.name, f.margin.0 + 1, f.margin.1))
        .collect();
    if !near.is_empty() {
        let _ = write!(
            out,
            "\n\nwithin {}° of a limit: {}",
            params::trim(crate::robot::NEAR_LIMIT),
            near.join(", ")
        );
    }
    out
}

/// A plate's machining (fabrication stage): time, notches, cuts; empty
/// while the stage has not run.
fn machining(s: &Solution, p: PlateId) -> String {
    let Some(f) = &s.fabrication else {
        return String::new();
    };
    match f.plates.get(p).and_then(Option::as_ref) {
        Some(plan) => format!(
            "\n\nmachining: {} min {} s · {} notches · {} cuts in {} passes · toolpath {} m",
            plan.time_s.round() as u64 / 60,
            plan.time_s.round() as u64 % 60,
            plan.notches,
            plan.cuts.len(),
            plan.passes,
            params::trim((plan.length_mm / 1000.0 * 10.0).round() / 10.0)
        ),
        None => "\n\nmachining: no program (see the fabrication diagnostics)".into(),
    }
}

/// Where a plate is in the sequence and how it gets there.
fn placement(s: &Solution, p: PlateId) -> String {
    let seq = &s.model.sequence;
    let found = seq.modules.iter().enumerate().find_map(|(m, module)| {
        module
            .elements
            .iter()
            .position(|e| e.kind == ElementKind::Plate(p))
            .map(|e| (m, e))
    });
    let Some((m, e)) = found else {
        return "not in the sequence: no assembly step".into();
    };
    if s.assembly.is_none() {
        return "assembly: not solved while the model has errors".into();
    }
    let label = crate::assembly::steps::module_label(seq, m);
    let mut lines = Vec::new();
    if e == 0 {
        lines.push(format!("first element of `{label}`: placed, not inserted"));
    } else if let Some(st) = step_of(s, m, e) {
        lines.push(step_summary(st));
    }
    // The modules it belongs to move as a whole in later steps.
    let mut child = m;
    let mut guard = 0;
    while let Some(parent) = seq.modules[child].parent {
        guard += 1;
        if guard > seq.modules.len() {
            break;
        }
        let at = seq.modules[parent]
            .elements
            .iter()
            .position(|el| el.kind == ElementKind::Module(child));
        if let Some(st) = at
            .filter(|&at| at > 0)
            .and_then(|at| step_of(s, parent, at))
        {
            lines.push(format!(
                "with `{}`, {}",
                crate::assembly::steps::module_label(seq, child),
                step_summary(st)
            ));
        }
        child = parent;
    }
    lines.join("\n\n")
}

fn module(s: &Solution, name: &str) -> String {
    let seq = &s.model.sequence;
    let mut out = format!("**module `{name}`**\n\n");
    let Some(m) = seq
        .modules
        .iter()
        .position(|md| md.name.as_deref() == Some(name))
    else {
        out.push_str("not built (see the errors)");
        return out;
    };
    let plates: Vec<&str> = seq
        .plates_of(m)
        .into_iter()
        .map(|p| s.model.plates[p].name.as_str())
        .collect();
    let _ = write!(
        out,
        "{} elements, {} plates: {}\n\n",
        seq.modules[m].elements.len(),
        plates.len(),
        shorten(&plates)
    );
    if let Some(a) = &s.assembly {
        for st in a.steps.iter().filter(|st| st.step.module == m) {
            let _ = writeln!(out, "- {}", step_summary(st));
        }
        if let Some(parent) = seq.modules[m].parent {
            let at = seq.modules[parent]
                .elements
                .iter()
                .position(|el| el.kind == ElementKind::Module(m));
            if let Some(st) = at
                .filter(|&at| at > 0)
                .and_then(|at| step_of(s, parent, at))
            {
                let _ = write!(out, "\nas a whole, {}", step_summary(st));
            }
        }
    }
    out
}

fn shorten(names: &[&str]) -> String {
    const SHOWN: usize = 8;
    let mut parts: Vec<String> = names.iter().take(SHOWN).map(|n| format!("`{n}`")).collect();
    if names.len() > SHOWN {
        parts.push(format!("… ({} more)", names.len() - SHOWN));
    }
    parts.join(", ")
}

fn import(s: &Solution, i: usize) -> String {
    let import = &s.model.imports[i];
    let names: Vec<&str> = import
        .plates
        .iter()
        .map(|&p| s.model.plates[p].name.as_str())
        .collect();
    let invalid = import
        .plates
        .iter()
        .filter(|&&p| s.model.plates[p].geometry.is_none())
        .count();
    let mut out = format!(
        "**import `{}`** from `{}`\n\n{} plates: {}",
        import.name,
        import.path,
        names.len(),
        shorten(&names)
    );
    if invalid > 0 {
        let _ = write!(out, "\n\n{invalid} with invalid geometry");
    }
    out
}

fn contact(s: &Solution, decl: usize) -> String {
    let model = &s.model;
    let d = &model.contacts[decl];
    let (na, nb) = (&model.plates[d.a].name, &model.plates[d.b].name);
    let mut out = format!("**contact `({na}, {nb})`**");
    let found = s.contacts.as_ref().and_then(|cs| {
        let key = (d.a.min(d.b), d.a.max(d.b));
        cs.binary_search_by(|c| (c.a, c.b).cmp(&key))
            .ok()
            .map(|i| (i, &cs[i]))
    });
    let Some((i, c)) = found else {
        out.push_str(match &s.contacts {
            Some(_) => "\n\nthe plates are not in contact",
            None => "\n\ncontacts not found while a plate's geometry is invalid",
        });
        return out;
    };
    let _ = write!(out, " · {} · zone {}\n\n", c.kind.as_str(), area(c.area));
    match &d.action {
        ContactAction::Discard => {
            out.push_str("discarded (`none`): no joint, no insertion constraint");
            return out;
        }
        ContactAction::Keep { joint, insertion } => {
            match joint {
                Some(j) => {
                    let _ = write!(out, "joint: {}", joint_values(j));
                }
                None => {
                    let _ = write!(out, "joint: {}", default_joint(s, c.kind));
                }
            }
            if let Some(constraint) = insertion {
                let _ = write!(
                    out,
                    "\n\ninsertion constraint: {}",
                    constraint_text(constraint)
                );
            }
        }
    }
    if let Some(a) = &s.assembly {
        if let Some(k) = a.contact_step[i] {
            let _ = write!(out, "\n\n{}", step_summary(&a.steps[k]));
        } else {
            out.push_str("\n\nno step: a plate of it is not in the sequence");
        }
    }
    out
}

/// The joint of a contact: written in its `contact` statement, or its
/// type's default; `none` for a discarded contact.
fn contact_joint(s: &Solution, c: &crate::topology::Contact) -> String {
    let decl = resolve::contact_decl(&s.model, c.a, c.b).map(|k| &s.model.contacts[k].action);
    match decl {
        Some(ContactAction::Discard) => "none (discarded)".into(),
        Some(ContactAction::Keep { joint: Some(j), .. }) => joint_values(j),
        _ => default_joint(s, c.kind),
    }
}

fn default_joint(s: &Solution, t: ContactType) -> String {
    match s.model.joint_defaults.get(&t) {
        Some(j) => format!("{} (from `joints {{ … }}`)", joint_values(&j.joint)),
        None => format!(
            "`{}` (the default for `{}`)",
            t.default_joint().as_str(),
            t.as_str()
        ),
    }
}
