//! The assembly stage (paper sections 4.2–4.3, done exactly): each step's
//! contacts, the insertion vector that all their domains allow with the
//! largest margin, and the diagnostics that explain a step that cannot be
//! made.

use crate::assembly::conflict::deletion_filter;
use crate::assembly::domain::Constraint;
use crate::assembly::domains::{default_domain, reconcile_equalities, written_domain};
use crate::assembly::solver::{Insertion, solve};
use crate::assembly::steps::{Step, module_label, steps};
use crate::diagnostics::{Diagnostic, Span, code};
use crate::geometry::Vector3;
use crate::model::{ContactAction, ContactType, ElementKind, Model, PlateGeometry, PlateId};
use crate::topology::{Contact, plate_distance, sweep::first_obstruction, touching_length};

/// Below this margin a step is feasible but fragile: a joint cut a little
/// off, or a plate a little warped, makes it jam. Warned about (P0303).
pub const FRAGILE_MARGIN_DEG: f64 = 1.0;

/// A step with its contacts and its insertion vector.
#[derive(Clone, Debug, PartialEq)]
pub struct SolvedStep {
    /// The step (moving element, fixed group, module).
    pub step: Step,
    /// How the step's module is named in outputs.
    pub module: String,
    /// The contacts closed by this step (indices into the contacts).
    pub contacts: Vec<usize>,
    /// The insertion vector and its margin; `None` without contacts or when
    /// the step is infeasible.
    pub insertion: Option<Insertion>,
}

/// The result of the assembly stage.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Assembly {
    /// Steps in assembly order.
    pub steps: Vec<SolvedStep>,
    /// For each contact: the index (into `steps`) of the step that closes
    /// it; `None` when a plate of it is not in the sequence, or it is
    /// discarded.
    pub contact_step: Vec<Option<usize>>,
    /// For each contact: whether a `contact(A, B): none;` discards it.
    pub discarded: Vec<bool>,
}

fn names(model: &Model, plates: &[PlateId]) -> String {
    const SHOWN: usize = 6;
    let mut parts: Vec<&str> = plates
        .iter()
        .take(SHOWN)
        .map(|p| model.plates[*p].name.as_str())
        .collect();
    if plates.len() > SHOWN {
        parts.push("…");
    }
    format!("[{}]", parts.join(", "))
}

fn moving_name(model: &Model, step: &Step) -> String {
    let module = &model.sequence.modules[step.module];
    match module.elements.get(step.element).map(|e| e.kind) {
        Some(ElementKind::Plate(p)) => format!("`{}`", model.plates[p].name),
        Some(ElementKind::Module(m)) => match &model.sequence.modules[m].name {
            Some(name) => format!("module `{name}`"),
            None => format!("module {}", names(model, &step.moving)),
        },
        None => names(model, &step.moving),
    }
}

/// `(a, b)` with the moving plate first.
fn pair(model: &Model, c: &Contact, moving_first: PlateId) -> String {
    let (x, y) = if c.a == moving_first {
        (c.a, c.b)
    } else {
        (c.b, c.a)
    };
    format!("({}, {})", model.plates[x].name, model.plates[y].name)
}

/// Runs the assembly stage. `contacts` are those of the topology stage,
/// sorted by (a, b).
pub fn assemble(model: &Model, contacts: &[Contact]) -> (Assembly, Vec<Diagnostic>) {
    // Overlapping plates first: every step's message would follow from them.
    let mut diagnostics = crate::assembly::preflight::preflight(model, contacts);
    if diagnostics.iter().any(Diagnostic::is_error) {
        let none = Assembly {
            steps: Vec::new(),
            contact_step: vec![None; contacts.len()],
            discarded: vec![false; contacts.len()],
        };
        return (none, diagnostics);
    }
    let plates: Vec<Option<&PlateGeometry>> =
        model.plates.iter().map(|p| p.geometry.as_ref()).collect();
    let index_of = |a: PlateId, b: PlateId| {
        let key = (a.min(b), a.max(b));
        contacts.binary_search_by(|c| (c.a, c.b).cmp(&key)).ok()
    };

    // `contact` statements: which contact each one speaks of.
    let mut decl_of: Vec<Option<usize>> = vec![None; contacts.len()];
    let mut discarded = vec![false; contacts.len()];
    for (d, decl) in model.contacts.iter().enumerate() {
        let Some(c) = index_of(decl.a, decl.b) else {
            let (pa, pb) = (&model.plates[decl.a], &model.plates[decl.b]);
            let mut diag = Diagnostic::error(
                code::NOT_IN_CONTACT,
                decl.span,
                format!("`{}` and `{}` are not in contact", pa.name, pb.name),
            )
            .with_label("no contact between these plates");
            let mut way_out = "delete the statement, or move the plates into contact";
            if let (Some(ga), Some(gb)) = (&pa.geometry, &pb.geometry) {
                let gap = plate_distance(ga, gb);
                if gap <= model.tolerance.distance {
                    // They touch, but not over a face (section 4.1: a
                    // contact zone is an area two faces share).
                    let line = touching_length(ga, gb, &model.tolerance);
                    diag = diag.with_label("they touch, but share no face");
                    diag = diag.with_note(if line > model.tolerance.distance {
                        format!(
                            "they touch along a {} line, not over a face; contacts need an overlapping face",
                            crate::model::measure::mm(line)
                        )
                    } else {
                        "they touch at a point, not over a face; contacts need an overlapping face"
                            .to_string()
                    });
                    way_out = "delete the statement, or move a plate so that a face of one lies on a face or side of the other";
                } else {
                    diag = diag.with_note(format!(
                        "the plates are {gap:.2} mm apart; contacts are found within {} mm (`tolerance(distance: …)`)",
                        model.tolerance.distance
                    ));
                }
            }
            diagnostics.push(diag.with_note(way_out));
            continue;
        };
        decl_of[c] = Some(d);
        match &decl.action {
            ContactAction::Discard => discarded[c] = true,
            ContactAction::Keep {
                joint: Some(joint), ..
            } if joint.kind.contact_type() != contacts[c].kind => {
                diagnostics.push(
                    Diagnostic::error(
                        code::JOINT_TYPE_MISMATCH,
                        decl.joint_span,
                        format!(
                            "a `{}` joint cannot join plates in `{}` contact",
                            joint.kind.as_str(),
                            contacts[c].kind.as_str()
                        ),
                    )
                    .with_label(format!(
                        "`{}` is made for `{}` contacts",
                        joint.kind.as_str(),
                        joint.kind.contact_type().as_str()
                    ))
                    .with_note(format!(
                        "these plates are in `{}` contact, whose joint is `{}`",
                        contacts[c].kind.as_str(),
                        contacts[c].kind.default_joint().as_str()
                    )),
                );
            }
            ContactAction::Keep { .. } => {}
        }
    }

    // Adjacency of kept contacts, per plate.
    let mut touching: Vec<Vec<usize>> = vec![Vec::new(); model.plates.len()];
    for (i, c) in contacts.iter().enumerate() {
        if !discarded[i] {
            touching[c.a].push(i);
            touching[c.b].push(i);
        }
    }

    let mut contact_step = vec![None; contacts.len()];
    let mut solved = Vec::new();
    // Which side of the current step a plate is on: 1 moving, 2 fixed.
    let mut side = vec![0u8; model.plates.len()];
    for step in steps(&model.sequence) {
        for &p in &step.moving {
            side[p] = 1;
        }
        for &p in &step.fixed {
            side[p] = 2;
        }
        let mut closed: Vec<usize> = step
            .moving
            .iter()
            .flat_map(|&p| touching[p].iter().copied())
            .filter(|&c| side[contacts[c].a] + side[contacts[c].b] == 3)
            .collect();
        closed.sort_unstable();
        closed.dedup();
        for &p in step.moving.iter().chain(&step.fixed) {
            side[p] = 0;
        }
        let k = solved.len();
        for &c in &closed {
            contact_step[c] = Some(k);
        }
        let insertion = solve_step(
            model,
            contacts,
            &plates,
            &step,
            &closed,
            &decl_of,
            &mut diagnostics,
        );
        solved.push(SolvedStep {
            module: module_label(&model.sequence, step.module),
            step,
            contacts: closed,
            insertion,
        });
    }
    (
        Assembly {
            steps: solved,
            contact_step,
            discarded,
        },
        diagnostics,
    )
}

/// The moving plate of `contact` in `step`.
fn moving_plate(step: &Step, c: &Contact) -> PlateId {
    if step.moving.contains(&c.a) { c.a } else { c.b }
}

/// The domain of one contact in one step: its written constraint, or its
/// type's default.
fn domain(
    model: &Model,
    contacts: &[Contact],
    plates: &[Option<&PlateGeometry>],
    step: &Step,
    c: usize,
    decl_of: &[Option<usize>],
) -> (Vec<Constraint>, bool) {
    let written = decl_of[c].and_then(|d| match &model.contacts[d].action {
        ContactAction::Keep {
            insertion: Some((w, _)),
            ..
        } => Some(w),
        _ => None,
    });
    match written {
        Some(w) => (written_domain(w), true),
        None => (
            default_domain(&contacts[c], moving_plate(step, &contacts[c]), plates),
            false,
        ),
    }
}

/// Where a contact's constraint comes from: its `contact` statement's
/// constraint (or statement); for a default domain, the declaration of the
/// contact's fixed plate (the moving one is the diagnostic's own place).
fn sources(model: &Model, step: &Step, c: &Contact, decl: Option<usize>) -> Vec<(Span, String)> {
    if let Some(d) = decl {
        let decl = &model.contacts[d];
        let span = match &decl.action {
            ContactAction::Keep {
                insertion: Some((_, s)),
                ..
            } => *s,
            _ => decl.span,
        };
        return vec![(span, "its insertion constraint is given here".into())];
    }
    let fixed = if moving_plate(step, c) == c.a {
        c.b
    } else {
        c.a
    };
    let plate = &model.plates[fixed];
    vec![(
        plate.alias_span.unwrap_or(plate.span),
        format!(
            "the default `{}` domain; `{}` is declared here",
            c.kind.as_str(),
            plate.name
        ),
    )]
}

#[allow(clippy::too_many_arguments)]
fn solve_step(
    model: &Model,
    contacts: &[Contact],
    plates: &[Option<&PlateGeometry>],
    step: &Step,
    closed: &[usize],
    decl_of: &[Option<usize>],
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Insertion> {
    let who = moving_name(model, step);
    let group = names(model, &step.fixed);
    if closed.is_empty() {
        diagnostics.push(
            Diagnostic::warning(
                code::NEEDS_SUPPORT,
                step.span,
                format!("step {}: {who} touches nothing in {group}", step.index),
            )
            .with_label("needs a temporary support")
            .with_note("it has no contact with the plates already placed, so nothing holds it until later steps"),
        );
        return None;
    }
    let groups: Vec<(Vec<Constraint>, bool)> = closed
        .iter()
        .map(|&c| domain(model, contacts, plates, step, c, decl_of))
        .collect();
    let only: Vec<Vec<Constraint>> = groups.iter().map(|(g, _)| g.clone()).collect();
    let slidable: Vec<bool> = closed
        .iter()
        .zip(&groups)
        .map(|(&c, (_, written))| !written && contacts[c].kind != ContactType::SideToFace)
        .collect();
    let all = prepared(
        &only,
        &slidable,
        &all_but(only.len(), None),
        model.tolerance.angle,
    );
    let Some(insertion) = solve(&all) else {
        diagnostics.push(infeasible(
            model, contacts, plates, step, closed, decl_of, &groups, &slidable, &who, &group,
        ));
        return None;
    };
    // Beyond the paper: the path in must be clear of the plates in place.
    let moving: Vec<&PlateGeometry> = step.moving.iter().filter_map(|&p| plates[p]).collect();
    let fixed_ids: Vec<PlateId> = step
        .fixed
        .iter()
        .copied()
        .filter(|&p| plates[p].is_some())
        .collect();
    let fixed: Vec<&PlateGeometry> = fixed_ids.iter().filter_map(|&p| plates[p]).collect();
    let free = |v: Vector3| first_obstruction(&moving, &fixed, v, &model.tolerance).is_none();
    let mut insertion = insertion;
    if let Some(hit) = first_obstruction(&moving, &fixed, insertion.vector, &model.tolerance) {
        // The best-margin direction may be blocked while another one of the
        // domain is free (`cone((0, 0, 1), 180deg)` picks +z; −z is free):
        // prefer a free direction to reporting the obstruction.
        if let Some(other) = free_alternative(&all, insertion.vector, free) {
            insertion = other;
        } else {
            let blocker = &model.plates[fixed_ids[hit]];
            let v = insertion.vector;
            diagnostics.push(
            Diagnostic::error(
                code::INSERTION_BLOCKED,
                step.span,
                format!(
                    "step {}: {who} cannot travel to its place: `{}` is in the way",
                    step.index, blocker.name
                ),
            )
            .with_label(format!("inserted along ({:.3}, {:.3}, {:.3})", v.x, v.y, v.z))
            .with_related(blocker.alias_span.unwrap_or(blocker.span), format!("`{}` is declared here", blocker.name))
            .with_note("change the sequence so that this element comes before the plate in the way, or constrain its insertion"),
        );
        }
    }
    // Fragile means close to a boundary the element cannot slide along: a
    // through-tenon's approach, or a constraint written in the file. The
    // faces of slidable contacts (face_to_face, edgewise, side_to_side)
    // guide the element: being on them is how such joints go together.
    let strict: Vec<Constraint> = groups
        .iter()
        .zip(&slidable)
        .filter(|(_, s)| !**s)
        .flat_map(|((g, _), _)| g.iter().copied())
        .collect();
    let margin_deg = strict_margin(&strict, &insertion.vector)
        .unwrap_or(insertion.margin)
        .to_degrees();
    if margin_deg < FRAGILE_MARGIN_DEG && has_inequality(&strict) {
        diagnostics.push(
            Diagnostic::warning(
                code::FRAGILE_STEP,
                step.span,
                format!("step {}: {who} can only just be inserted (margin {margin_deg:.2}°)", step.index),
            )
            .with_label(format!("margin under {FRAGILE_MARGIN_DEG}°"))
            .with_note("the contacts' insertion domains barely overlap; a small fabrication error will jam the step"),
        );
    }
    Some(insertion)
}

/// How many more directions [`free_alternative`] tries.
const ALTERNATIVES: usize = 4;

/// A direction of the domain `all` other than the `blocked` one, for which
/// `free` holds: each try is the best-margin direction of the domain in the
/// hemisphere away from every direction found blocked so far. Its margin is
/// measured against `all`. `None` if the domain holds no such direction
/// within [`ALTERNATIVES`] tries.
fn free_alternative(
    all: &[Constraint],
    blocked: Vector3,
    free: impl Fn(Vector3) -> bool,
) -> Option<Insertion> {
    let domain = crate::assembly::domain::Domain::new(all)?;
    let mut narrowed = all.to_vec();
    let mut last = blocked;
    for _ in 0..ALTERNATIVES {
        narrowed.push(Constraint::HalfSpace { normal: -last });
        let next = solve(&narrowed)?;
        if free(next.vector) {
            let margin = domain
                .caps
                .iter()
                .map(|c| c.margin(&next.vector))
                .reduce(f64::min)
                .map_or(std::f64::consts::PI, |m| m.max(0.0));
            return Some(Insertion {
                vector: next.vector,
                margin,
            });
        }
        last = next.vector;
    }
    None
}

/// The constraints of a step from the `chosen` groups of its contacts: opposite half-spaces of contacts that may slide along their zone
/// become one plane, and measured equalities are reconciled.
///
/// Two such contacts facing each other (a wall slid between two parallel
/// walls, a plate between two others) leave an arc of directions, the
/// paper's "bidimensional" locus (section 3.3): the step is then solved on
/// that arc, and its margin measured along it, rather than reported as a
/// margin of 0 on a sphere. A through-tenon (`side_to_face`) cannot slide
/// along its mortise, so its approach half-space stays strict; so does any
/// constraint written in the file.
fn prepared(
    groups: &[Vec<Constraint>],
    slidable: &[bool],
    chosen: &[usize],
    angle: f64,
) -> Vec<Constraint> {
    let included = |i: usize| chosen.contains(&i);
    // Every half-space of a slidable contact, as (group, index, normal).
    let halves: Vec<(usize, usize, Vector3)> = groups
        .iter()
        .enumerate()
        .filter(|(i, _)| included(*i) && slidable[*i])
        .flat_map(|(i, g)| {
            g.iter().enumerate().filter_map(move |(k, c)| match c {
                Constraint::HalfSpace { normal } => Some((i, k, normal.normalize())),
                _ => None,
            })
        })
        .collect();
    let opposed = |i: usize, k: usize, n: &Vector3| {
        halves
            .iter()
            .any(|(j, _, m)| *j != i && n.dot(m) <= -angle.cos())
            .then_some((i, k))
    };
    let merged: Vec<(usize, usize)> = halves
        .iter()
        .filter_map(|(i, k, n)| opposed(*i, *k, n))
        .collect();
    let mut flat: Vec<Constraint> = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        if !included(i) {
            continue;
        }
        for (k, c) in g.iter().enumerate() {
            match c {
                Constraint::HalfSpace { normal } if merged.contains(&(i, k)) => {
                    flat.push(Constraint::Plane { normal: *normal })
                }
                _ => flat.push(*c),
            }
        }
    }
    reconcile_equalities(&flat, angle)
}

/// The step's insertion from its `chosen` groups.
fn feasible(
    groups: &[Vec<Constraint>],
    slidable: &[bool],
    chosen: &[usize],
    angle: f64,
) -> Option<Insertion> {
    solve(&prepared(groups, slidable, chosen, angle))
}

/// Every group but `skip`.
fn all_but(n: usize, skip: Option<usize>) -> Vec<usize> {
    (0..n).filter(|&i| Some(i) != skip).collect()
}

/// The smallest margin of `v` to the inequality boundaries of `constraints`
/// (`None` without any).
fn strict_margin(constraints: &[Constraint], v: &Vector3) -> Option<f64> {
    constraints
        .iter()
        .filter_map(|c| match *c {
            Constraint::HalfSpace { normal } => {
                Some(normal.normalize().dot(v).clamp(-1.0, 1.0).asin())
            }
            Constraint::Cone { axis, half_angle } => {
                Some(half_angle - axis.normalize().dot(v).clamp(-1.0, 1.0).acos())
            }
            _ => None,
        })
        .reduce(f64::min)
        .map(|m| m.max(0.0))
}

fn has_inequality(constraints: &[Constraint]) -> bool {
    constraints
        .iter()
        .any(|c| matches!(c, Constraint::HalfSpace { .. } | Constraint::Cone { .. }))
}

#[allow(clippy::too_many_arguments)]
fn infeasible(
    model: &Model,
    contacts: &[Contact],
    plates: &[Option<&PlateGeometry>],
    step: &Step,
    closed: &[usize],
    decl_of: &[Option<usize>],
    groups: &[(Vec<Constraint>, bool)],
    slidable: &[bool],
    who: &str,
    group: &str,
) -> Diagnostic {
    let only: Vec<Vec<Constraint>> = groups.iter().map(|(g, _)| g.clone()).collect();
    let angle = model.tolerance.angle;
    // Feasibility as for the step itself (equalities reconciled, facing
    // slidable contacts merged), hence not the solver's `minimal_conflict`.
    let conflict = deletion_filter(only.len(), |chosen| {
        feasible(&only, slidable, chosen, angle).is_some()
    });
    let describe = |i: usize| {
        let c = &contacts[closed[i]];
        format!(
            "{} {}",
            pair(model, c, moving_plate(step, c)),
            c.kind.as_str()
        )
    };
    let listed: Vec<String> = conflict.iter().map(|&i| describe(i)).collect();
    let label = match listed.len() {
        0 | 1 => format!("contact {} admits no direction", listed.join("")),
        2 => format!(
            "contacts {} and {} admit no common direction",
            listed[0], listed[1]
        ),
        _ => format!(
            "contacts {} and {} admit no common direction",
            listed[..listed.len() - 1].join(", "),
            listed[listed.len() - 1]
        ),
    };
    let mut d = Diagnostic::error(
        code::INFEASIBLE_STEP,
        step.span,
        format!(
            "step {} is infeasible: no direction inserts {who} into {group}",
            step.index
        ),
    )
    .with_label(label);
    for &i in &conflict {
        let c = &contacts[closed[i]];
        for (span, message) in sources(model, step, c, decl_of[closed[i]]) {
            d = d.with_related(span, format!("{}: {message}", describe(i)));
        }
    }
    // The way out: one contact discarded, or one written constraint relaxed
    // back to its type's default.
    for &i in &conflict {
        let c = &contacts[closed[i]];
        if groups[i].1 {
            let mut with_default = only.clone();
            with_default[i] = default_domain(c, moving_plate(step, c), plates);
            let mut flags = slidable.to_vec();
            flags[i] = c.kind != ContactType::SideToFace;
            if let Some(ins) = feasible(&with_default, &flags, &all_but(only.len(), None), angle) {
                d = d.with_note(format!(
                    "replacing the insertion constraint of contact {} by its default makes the step feasible (margin {:.1}°)",
                    pair(model, c, moving_plate(step, c)),
                    ins.margin.to_degrees()
                ));
            }
        }
        if let Some(ins) = feasible(&only, slidable, &all_but(only.len(), Some(i)), angle) {
            d = d.with_note(format!(
                "discarding contact {} makes the step feasible (margin {:.1}°)",
                pair(model, c, moving_plate(step, c)),
                ins.margin.to_degrees()
            ));
        }
    }
    d
}
