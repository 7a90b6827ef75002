//! The assembly stage (paper sections 4.2–4.3, done exactly): each step's
//! contacts, the insertion vector that all their domains allow with the
//! largest margin, and the diagnostics that explain a step that cannot be
//! made.

use std::borrow::Cow;

use crate::assembly::conflict::deletion_filter;
use crate::assembly::domain::Constraint;
use crate::assembly::domains::{
    crossing_travel, default_domain_along, reconcile_equalities, written_domain,
};
use crate::assembly::plan::{self, Plan};
use crate::assembly::solver::{Insertion, solve};
use crate::assembly::steps::{Step, Steps, module_label, steps};
use crate::diagnostics::{Diagnostic, Span, code};
use crate::geometry::Vector3;
use crate::model::{
    ContactAction, ContactType, ElementKind, Model, PlateGeometry, PlateId, Sequence,
};
use crate::topology::sweep::{Obstacles, Pieces, first_obstruction_cached};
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

/// What every step of a model shares: the model, its contacts and
/// plates, and which `contact` statement speaks of each contact.
pub(super) struct Context<'a> {
    pub model: &'a Model,
    pub contacts: &'a [Contact],
    pub plates: Vec<Option<&'a PlateGeometry>>,
    pub decl_of: Vec<Option<usize>>,
    /// Per contact: the chosen travel of plate `a` relative to `b` of an
    /// `intersecting` contact (see [`crate::joints::crossings`]).
    pub crossings: Vec<Option<Vector3>>,
}

impl Context<'_> {
    /// The constraint groups of a step's `closed` contacts (each with its
    /// moving plate) and whether each may slide along its zone.
    fn groups(&self, closed: &[(usize, PlateId)]) -> (Vec<(Vec<Constraint>, bool)>, Vec<bool>) {
        let groups: Vec<(Vec<Constraint>, bool)> = closed
            .iter()
            .map(|&(c, moving)| domain(self, c, moving))
            .collect();
        let slidable = closed
            .iter()
            .zip(&groups)
            .map(|(&(c, _), (_, written))| {
                !written && self.contacts[c].kind != ContactType::SideToFace
            })
            .collect();
        (groups, slidable)
    }

    /// The insertion vector of a step closing `closed` (each contact with
    /// its moving plate), as the stage computes it; `None` when there is
    /// none.
    pub fn insertion(&self, closed: &[(usize, PlateId)]) -> Option<Insertion> {
        let (groups, slidable) = self.groups(closed);
        let only: Vec<Vec<Constraint>> = groups.into_iter().map(|(g, _)| g).collect();
        feasible(
            &only,
            &slidable,
            &all_but(only.len(), None),
            self.model.tolerance.angle,
        )
    }

    /// The contacts of `closed` (indices into it) that conflict, as a
    /// minimal set: dropping any one of them leaves a direction.
    pub fn conflict(&self, closed: &[(usize, PlateId)]) -> Vec<usize> {
        let (groups, slidable) = self.groups(closed);
        let only: Vec<Vec<Constraint>> = groups.into_iter().map(|(g, _)| g).collect();
        let angle = self.model.tolerance.angle;
        deletion_filter(only.len(), |chosen| {
            feasible(&only, &slidable, chosen, angle).is_some()
        })
    }

    /// [`Context::obstruction`] with the plates' convex pieces kept in
    /// `pieces` across calls.
    pub fn obstruction_cached(
        &self,
        moving: &[PlateId],
        fixed: &[PlateId],
        v: Vector3,
        pieces: &mut Pieces,
    ) -> Option<usize> {
        let with = |ps: &[PlateId]| -> Vec<(usize, &PlateGeometry)> {
            ps.iter()
                .filter_map(|&p| self.plates[p].map(|g| (p, g)))
                .collect()
        };
        let fixed_geoms = with(fixed);
        first_obstruction_cached(
            &with(moving),
            &fixed_geoms,
            v,
            &self.model.tolerance,
            pieces,
        )
        .and_then(|hit| fixed.iter().position(|&p| p == fixed_geoms[hit].0))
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
    let Steps { placed, steps } = steps(&sequence);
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
            &ctx,
            &sequence,
            (&step, moving, fixed),
            &closed,
            &mut obstacles,
            &mut diagnostics,
        );
        solved.push(SolvedStep {
            module: module_label(&sequence, step.module),
            step,
            contacts: closed.into_iter().map(|(c, _)| c).collect(),
            insertion,
        });
    }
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

/// The domain of one contact in one step, given its moving plate: its
/// written constraint, or its type's default.
fn domain(ctx: &Context<'_>, c: usize, moving: PlateId) -> (Vec<Constraint>, bool) {
    let (model, contacts, plates) = (ctx.model, ctx.contacts, &ctx.plates);
    let written = ctx.decl_of[c].and_then(|d| match &model.contacts[d].action {
        ContactAction::Keep {
            insertion: Some((w, _)),
            ..
        } => Some(w),
        _ => None,
    });
    match written {
        Some(w) => (written_domain(w), true),
        None => (
            default_domain_along(&contacts[c], moving, plates, ctx.crossings[c]),
            false,
        ),
    }
}

/// Where a contact's constraint comes from: its `contact` statement's
/// constraint (or statement); for a default domain, the declaration of the
/// contact's fixed plate (the moving one is the diagnostic's own place).
fn sources(
    model: &Model,
    moving: PlateId,
    c: &Contact,
    decl: Option<usize>,
) -> Vec<(Span, String)> {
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
    let fixed = if moving == c.a { c.b } else { c.a };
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
    mut free: impl FnMut(Vector3) -> bool,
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
    let mut included = vec![false; groups.len()];
    for &i in chosen {
        if let Some(x) = included.get_mut(i) {
            *x = true;
        }
    }
    // Every half-space of a slidable contact, as (group, index, normal).
    let halves: Vec<(usize, usize, Vector3)> = groups
        .iter()
        .enumerate()
        .filter(|(i, _)| included[*i] && slidable[*i])
        .flat_map(|(i, g)| {
            g.iter().enumerate().filter_map(move |(k, c)| match c {
                Constraint::HalfSpace { normal } => Some((i, k, normal.normalize())),
                _ => None,
            })
        })
        .collect();
    // A half-space facing another group's within the angle tolerance
    // becomes a plane (the cosine computed once, not per pair).
    let opposite = -angle.cos();
    let merged: std::collections::HashSet<(usize, usize)> = facing(&halves, opposite)
        .into_iter()
        .map(|h| (halves[h].0, halves[h].1))
        .collect();
    let mut flat: Vec<Constraint> = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        if !included[i] {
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

/// The half-spaces of `halves` (group, index, unit normal) that face one
/// of another group: `n · m <= opposite` for some `m` of another group.
///
/// Unit normals are bucketed on a grid of cells as wide as the largest
/// distance between `m` and `−n` that the test allows, so that each is
/// tested against the normals in the 27 cells around its opposite only:
/// testing every pair took time growing with the square of a step's
/// contacts (a module of 8,000 plates set onto another closes 16,000).
fn facing(halves: &[(usize, usize, Vector3)], opposite: f64) -> Vec<usize> {
    // |m + n|² = 2 + 2 n·m for unit vectors: the test is a distance.
    let reach = (2.0 + 2.0 * opposite).max(0.0).sqrt();
    if !reach.is_finite() {
        return Vec::new();
    }
    let cell = (reach * (1.0 + 1e-6) + 1e-9).max(1e-6);
    let at = |v: &Vector3| v.map(|c| (c / cell).floor() as i64);
    let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> =
        std::collections::HashMap::new();
    for (h, (_, _, n)) in halves.iter().enumerate() {
        // A non-finite normal faces nothing (its dot products are NaN).
        if n.iter().all(|c| c.is_finite()) {
            let c = at(n);
            grid.entry((c.x, c.y, c.z)).or_default().push(h);
        }
    }
    let mut out = Vec::new();
    for (h, (i, _, n)) in halves.iter().enumerate() {
        if !n.iter().all(|c| c.is_finite()) {
            continue;
        }
        let c = at(&-n);
        let found = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dz| {
                    grid.get(&(c.x + dx, c.y + dy, c.z + dz))
                        .is_some_and(|cell| {
                            cell.iter().any(|&g| {
                                let (j, _, m) = &halves[g];
                                j != i && n.dot(m) <= opposite
                            })
                        })
                })
            })
        });
        if found {
            out.push(h);
        }
    }
    out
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
        let (k, moving) = closed[i];
        let c = &contacts[k];
        for (span, message) in sources(model, moving, c, ctx.decl_of[k]) {
            d = d.with_related(span, format!("{}: {message}", describe(i)));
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// What `facing` replaced: every pair tested.
    fn every_pair(halves: &[(usize, usize, Vector3)], opposite: f64) -> Vec<usize> {
        (0..halves.len())
            .filter(|&h| {
                let (i, _, n) = &halves[h];
                halves
                    .iter()
                    .any(|(j, _, m)| j != i && n.dot(m) <= opposite)
            })
            .collect()
    }

    fn unit() -> impl Strategy<Value = Vector3> {
        // Few distinct values, so that normals often face within the
        // tolerance, or just miss it.
        let c = prop_oneof![Just(0.0), Just(1.0), Just(-1.0), -1.0..1.0f64];
        (c.clone(), c.clone(), c).prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
    }

    proptest! {
        #![proptest_config(crate::proptest_support::default())]
        #[test]
        fn facing_half_spaces_are_those_of_every_pair(
            normals in proptest::collection::vec((0..6usize, unit()), 0..40),
            angle in prop_oneof![Just(0.0), Just(0.5f64.to_radians()), 0.0..3.2f64],
        ) {
            let halves: Vec<(usize, usize, Vector3)> =
                normals.iter().enumerate().map(|(k, &(g, n))| (g, k, n)).collect();
            let opposite = -angle.cos();
            prop_assert_eq!(facing(&halves, opposite), every_pair(&halves, opposite));
        }
    }

    #[test]
    fn a_layer_set_on_another_merges_nothing_and_two_walls_face() {
        // 2,000 contacts all pushing up: none faces another.
        let up: Vec<(usize, usize, Vector3)> = (0..2000).map(|g| (g, 0, Vector3::z())).collect();
        assert!(facing(&up, -0.5f64.to_radians().cos()).is_empty());
        // Two walls a hair off parallel (within 0.5°) face; the NaN does not.
        let walls = vec![
            (0, 0, Vector3::x()),
            (1, 0, -Vector3::new(1.0, 0.005, 0.0).normalize()),
            (2, 0, Vector3::new(f64::NAN, 0.0, 0.0)),
        ];
        assert_eq!(facing(&walls, -0.5f64.to_radians().cos()), vec![0, 1]);
    }
}
