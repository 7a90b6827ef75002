//! The assembly stage (paper sections 4.2–4.3, done exactly): each step's
//! contacts, the insertion vector that all their domains allow with the
//! largest margin, and the diagnostics that explain a step that cannot be
//! made.

use std::borrow::Cow;

use crate::assembly::closing::{Context, all_but, feasible, prepared};
use crate::assembly::conflict::deletion_filter;
use crate::assembly::constraint::Constraint;
use crate::assembly::contact_domains::{crossing_travel, default_domain_along};
use crate::assembly::plan::{self, Plan};
use crate::assembly::solver::{Insertion, solve};
use crate::assembly::steps::{Step, Steps, module_label, steps};
use crate::diagnostics::{Diagnostic, code};
use crate::geometry::Vector3;
use crate::model::{
    ContactAction, ContactDecl, ContactType, ElementKind, Locus, Model, PlateGeometry, PlateId,
    Sequence,
};
use crate::topology::sweep::Obstacles;
use crate::topology::{Contact, plate_distance, touching_length};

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
    /// The plates the steps name (see [`Steps::placed`]): a step's moving
    /// element and fixed group are ranges of this list.
    pub placed: Vec<PlateId>,
    /// For each contact: the index (into `steps`) of the step that closes
    /// it; `None` when a plate of it is not in the sequence, or it is
    /// discarded.
    pub contact_step: Vec<Option<usize>>,
    /// For each contact: whether a `contact(A, B): none;` discards it, or
    /// the assembly planner did (see `plans`).
    pub discarded: Vec<bool>,
    /// The orders found for the modules written `auto`, in module order.
    pub plans: Vec<Plan>,
    /// The `intersecting` contacts whose default sense along the crossing
    /// line was turned so that their half-laps' slots fit (see
    /// [`crate::joints::crossings`]), ascending.
    pub turned: Vec<usize>,
}

impl Assembly {
    /// The plates of a step's moving element.
    pub fn moving(&self, step: &SolvedStep) -> &[PlateId] {
        &self.placed[step.step.moving.clone()]
    }

    /// The plates of a step's fixed group.
    pub fn fixed(&self, step: &SolvedStep) -> &[PlateId] {
        &self.placed[step.step.fixed.clone()]
    }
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

fn moving_name(model: &Model, sequence: &Sequence, step: &Step, moving: &[PlateId]) -> String {
    let module = &sequence.modules[step.module];
    match module.elements.get(step.element).map(|e| e.kind) {
        Some(ElementKind::Plate(p)) => format!("`{}`", model.plates[p].name),
        Some(ElementKind::Module(m)) => match &sequence.modules[m].name {
            Some(name) => format!("module `{name}`"),
            None => format!("module {}", names(model, moving)),
        },
        None => names(model, moving),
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
            placed: Vec::new(),
            contact_step: vec![None; contacts.len()],
            discarded: vec![false; contacts.len()],
            plans: Vec::new(),
            turned: Vec::new(),
        };
        return (none, diagnostics);
    }
    let (decl_of, mut discarded) = declarations(model, contacts, &mut diagnostics);
    let plates: Vec<Option<&PlateGeometry>> =
        model.plates.iter().map(|p| p.geometry.as_ref()).collect();
    // The senses of the crossings, chosen together so that their slots fit,
    // before the order (they are the crossings' insertion domains).
    let mut crossings =
        crate::joints::crossings::choose(model, contacts, &discarded, &|c: &Contact| {
            crossing_travel(c, &plates)
        });
    let mut ctx = Context {
        model,
        contacts,
        plates,
        decl_of,
        crossings: crossings.travel.clone(),
    };
    // `auto` modules: their order is planned first, and the contacts the
    // planner gives up are discarded as if written `none`.
    let (plans, planned) = plan::plan_turning(&mut ctx, &mut crossings, &discarded);
    diagnostics.extend(planned);
    for p in &plans {
        for &c in &p.discarded {
            discarded[c] = true;
        }
    }
    let sequence = if plans.is_empty() {
        Cow::Borrowed(&model.sequence)
    } else {
        Cow::Owned(plan::apply(&model.sequence, &plans))
    };

    let (solved, placed, contact_step) =
        solve_steps(&ctx, (&sequence, &plans), &discarded, &mut diagnostics);
    (
        Assembly {
            steps: solved,
            placed,
            contact_step,
            discarded,
            plans,
            turned: crossings.turned,
        },
        diagnostics,
    )
}

/// Which contact each `contact` statement speaks of, and the contacts
/// written `none`; a statement on plates not in contact, or with a joint
/// made for another contact type, is an error.
fn declarations(
    model: &Model,
    contacts: &[Contact],
    diagnostics: &mut Vec<Diagnostic>,
) -> (Vec<Option<usize>>, Vec<bool>) {
    let index_of = |a: PlateId, b: PlateId| {
        let key = (a.min(b), a.max(b));
        contacts.binary_search_by(|c| (c.a, c.b).cmp(&key)).ok()
    };

    // `contact` statements: which contact each one speaks of.
    let mut decl_of: Vec<Option<usize>> = vec![None; contacts.len()];
    let mut discarded = vec![false; contacts.len()];
    for (d, decl) in model.contacts.iter().enumerate() {
        let Some(c) = index_of(decl.a, decl.b) else {
            diagnostics.push(not_in_contact(model, d, decl));
            continue;
        };
        decl_of[c] = Some(d);
        match &decl.action {
            ContactAction::Discard => discarded[c] = true,
            ContactAction::Keep {
                joint: Some(joint), ..
            } if joint.kind.contact_type() != contacts[c].kind => {
                diagnostics.push(
                    Diagnostic::error_at(
                        code::JOINT_TYPE_MISMATCH,
                        Locus::ContactJoint(d),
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
    (decl_of, discarded)
}

/// P0501 for a `contact` statement on plates that are not in contact, with
/// how far apart they are or how they touch.
fn not_in_contact(model: &Model, index: usize, decl: &ContactDecl) -> Diagnostic {
    let (pa, pb) = (&model.plates[decl.a], &model.plates[decl.b]);
    let mut diag = Diagnostic::error_at(
        code::NOT_IN_CONTACT,
        Locus::Contact(index),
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
    diag.with_note(way_out)
}

/// Each step of `sequence` solved in turn: the contacts it closes (kept
/// ones, between its moving plates and its fixed group) and its insertion
/// vector; with the placed order and each contact's step.
fn solve_steps(
    ctx: &Context<'_>,
    (sequence, plans): (&Sequence, &[Plan]),
    discarded: &[bool],
    diagnostics: &mut Vec<Diagnostic>,
) -> (Vec<SolvedStep>, Vec<PlateId>, Vec<Option<usize>>) {
    let (model, contacts) = (ctx.model, ctx.contacts);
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
    let Steps { placed, mut steps } = steps(sequence);
    // A planned module's elements are in the plan's order: each step's
    // element is located where the file writes it.
    for p in plans {
        for s in steps.iter_mut().filter(|s| s.module == p.module) {
            s.written = p.order.get(s.element).copied().unwrap_or(s.element);
        }
    }
    let mut obstacles = Obstacles::new(
        placed
            .iter()
            .map(|&p| ctx.plates[p].map(|g| (p, g)))
            .collect(),
    );
    // Each plate's position in its module's part of `placed`, set module
    // by module: a contact is closed by a step when one plate is in the
    // moving range and the other in the fixed range. Marking the fixed
    // group at every step instead would take time growing with the
    // square of the plates.
    let mut module_ends = vec![0; steps.len()];
    for i in (0..steps.len()).rev() {
        module_ends[i] = match steps.get(i + 1) {
            Some(next) if next.module == steps[i].module => module_ends[i + 1],
            _ => steps[i].moving.end,
        };
    }
    let mut position = vec![usize::MAX; model.plates.len()];
    let mut module_plates = 0..0;
    let mut module = usize::MAX;
    for (i, step) in steps.into_iter().enumerate() {
        if step.module != module {
            module = step.module;
            for &p in &placed[module_plates.clone()] {
                position[p] = usize::MAX;
            }
            module_plates = step.fixed.start..module_ends[i];
            for k in module_plates.clone() {
                position[placed[k]] = k;
            }
        }
        let (moving, fixed) = (&placed[step.moving.clone()], &placed[step.fixed.clone()]);
        let in_fixed = |p: PlateId| step.fixed.contains(&position[p]);
        // Each closed contact with its moving plate.
        let mut closed: Vec<(usize, PlateId)> = moving
            .iter()
            .flat_map(|&p| touching[p].iter().map(move |&c| (c, p)))
            .filter(|&(c, p)| {
                in_fixed(if contacts[c].a == p {
                    contacts[c].b
                } else {
                    contacts[c].a
                })
            })
            .collect();
        closed.sort_unstable();
        closed.dedup();
        let k = solved.len();
        for &(c, _) in &closed {
            contact_step[c] = Some(k);
        }
        let insertion = solve_step(
            ctx,
            sequence,
            (&step, moving, fixed),
            &closed,
            &mut obstacles,
            diagnostics,
        );
        solved.push(SolvedStep {
            module: module_label(sequence, step.module),
            step,
            contacts: closed.into_iter().map(|(c, _)| c).collect(),
            insertion,
        });
    }
    (solved, placed, contact_step)
}

/// Where a contact's constraint comes from: its `contact` statement's
/// constraint (or statement); for a default domain, the declaration of the
/// contact's fixed plate (the moving one is the diagnostic's own place).
fn sources(
    model: &Model,
    moving: PlateId,
    c: &Contact,
    decl: Option<usize>,
) -> Vec<(Locus, String)> {
    if let Some(d) = decl {
        return vec![(
            Locus::ContactInsertion(d),
            "its insertion constraint is given here".into(),
        )];
    }
    let fixed = if moving == c.a { c.b } else { c.a };
    let plate = &model.plates[fixed];
    vec![(
        Locus::Plate(fixed),
        format!(
            "the default `{}` domain; `{}` is declared here",
            c.kind.as_str(),
            plate.name
        ),
    )]
}

/// Where a step's moving element is written.
fn step_locus(step: &Step) -> Locus {
    Locus::Element(step.module, step.written)
}

/// Solves one step, given as (step, moving plates, fixed plates), closing
/// `closed` (each contact with its moving plate).
fn solve_step(
    ctx: &Context<'_>,
    sequence: &Sequence,
    (step, moving, fixed): (&Step, &[PlateId], &[PlateId]),
    closed: &[(usize, PlateId)],
    obstacles: &mut Obstacles<'_>,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Insertion> {
    let model = ctx.model;
    let who = moving_name(model, sequence, step, moving);
    let group = names(model, fixed);
    if closed.is_empty() {
        diagnostics.push(
            Diagnostic::warning_at(
                code::NEEDS_SUPPORT,
                step_locus(step),
                format!("step {}: {who} touches nothing in {group}", step.index),
            )
            .with_label("needs a temporary support")
            .with_note("it has no contact with the plates already placed, so nothing holds it until later steps"),
        );
        return None;
    }
    let (groups, slidable) = ctx.groups(closed);
    let only: Vec<Vec<Constraint>> = groups.iter().map(|(g, _)| g.clone()).collect();
    let all = prepared(
        &only,
        &slidable,
        &all_but(only.len(), None),
        model.tolerance.angle,
    );
    let Some(insertion) = solve(&all) else {
        diagnostics.push(infeasible(
            ctx, step, closed, &groups, &slidable, &who, &group,
        ));
        return None;
    };
    // Beyond the paper: the path in must be clear of the plates in place.
    let moving_plates: Vec<(PlateId, &PlateGeometry)> = moving
        .iter()
        .filter_map(|&p| ctx.plates[p].map(|g| (p, g)))
        .collect();
    let tol = &model.tolerance;
    let mut obstruction =
        |v: Vector3| obstacles.first_obstruction(&moving_plates, step.fixed.clone(), v, tol);
    let mut insertion = insertion;
    if let Some(hit) = obstruction(insertion.vector) {
        // The best-margin direction may be blocked while another one of the
        // domain is free (`cone((0, 0, 1), 180deg)` picks +z; −z is free):
        // prefer a free direction to reporting the obstruction.
        if let Some(other) = free_alternative(&all, insertion.vector, |v| obstruction(v).is_none())
        {
            insertion = other;
        } else {
            let blocker = &model.plates[fixed[hit]];
            let v = insertion.vector;
            diagnostics.push(
            Diagnostic::error_at(
                code::INSERTION_BLOCKED,
                step_locus(step),
                format!(
                    "step {}: {who} cannot travel to its place: `{}` is in the way",
                    step.index, blocker.name
                ),
            )
            .with_label(format!("inserted along ({:.3}, {:.3}, {:.3})", v.x, v.y, v.z))
            .with_related_at(Locus::Plate(fixed[hit]), format!("`{}` is declared here", blocker.name))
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
            Diagnostic::warning_at(
                code::FRAGILE_STEP,
                step_locus(step),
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
    mut free: impl FnMut(Vector3) -> bool,
) -> Option<Insertion> {
    let domain = crate::assembly::constraint::Domain::new(all)?;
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

fn infeasible(
    ctx: &Context<'_>,
    step: &Step,
    closed: &[(usize, PlateId)],
    groups: &[(Vec<Constraint>, bool)],
    slidable: &[bool],
    who: &str,
    group: &str,
) -> Diagnostic {
    let (model, contacts, plates) = (ctx.model, ctx.contacts, &ctx.plates);
    let only: Vec<Vec<Constraint>> = groups.iter().map(|(g, _)| g.clone()).collect();
    let angle = model.tolerance.angle;
    // Feasibility as for the step itself (equalities reconciled, facing
    // slidable contacts merged), hence not the solver's `minimal_conflict`.
    let conflict = deletion_filter(only.len(), |chosen| {
        feasible(&only, slidable, chosen, angle).is_some()
    });
    let describe = |i: usize| {
        let (c, moving) = closed[i];
        let c = &contacts[c];
        format!("{} {}", pair(model, c, moving), c.kind.as_str())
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
    let mut d = Diagnostic::error_at(
        code::INFEASIBLE_STEP,
        step_locus(step),
        format!(
            "step {} is infeasible: no direction inserts {who} into {group}",
            step.index
        ),
    )
    .with_label(label);
    for &i in &conflict {
        let (k, moving) = closed[i];
        let c = &contacts[k];
        for (at, message) in sources(model, moving, c, ctx.decl_of[k]) {
            d = d.with_related_at(at, format!("{}: {message}", describe(i)));
        }
    }
    // The way out: one contact discarded, or one written constraint relaxed
    // back to its type's default.
    for &i in &conflict {
        let (c, moving) = closed[i];
        let c = &contacts[c];
        if groups[i].1 {
            let mut with_default = only.clone();
            with_default[i] = default_domain_along(c, moving, plates, ctx.crossings[closed[i].0]);
            let mut flags = slidable.to_vec();
            flags[i] = c.kind != ContactType::SideToFace;
            if let Some(ins) = feasible(&with_default, &flags, &all_but(only.len(), None), angle) {
                d = d.with_note(format!(
                    "replacing the insertion constraint of contact {} by its default makes the step feasible (margin {:.1}°)",
                    pair(model, c, moving),
                    ins.margin.to_degrees()
                ));
            }
        }
        if let Some(ins) = feasible(&only, slidable, &all_but(only.len(), Some(i)), angle) {
            d = d.with_note(format!(
                "discarding contact {} makes the step feasible (margin {:.1}°)",
                pair(model, c, moving),
                ins.margin.to_degrees()
            ));
        }
    }
    d
}
