//! Which end of its crossing each half-lap's slots open from (issue 9).
//!
//! An `intersecting` contact's insertion runs along the crossing line `L`
//! (Fig. 8), in one of two senses, and that sense also decides the joint:
//! each plate's slot opens from the end of the crossing it leads with
//! (Fig. 15, see [`super::halflap`]). The default sense (the moving plate
//! travels towards the fixed plate's centroid, see
//! `assembly::contact_domains::crossing_travel`) is chosen contact by contact, so
//! in a reciprocal structure, where a plate carries two crossings close
//! together, both slots may open from the same side of that plate and cut
//! into each other (P0606), and in another structure the other sense may
//! leave a slot whose floor lies outside its plate (P0605).
//!
//! So the senses of the default crossings are chosen together, before the
//! assembly is planned (the sense fixes each contact's insertion domain),
//! as a small constraint problem over one boolean per contact (keep the
//! default sense, or turn it):
//!
//! - unary: the contact's default half-lap (at its default depth, or at one
//!   of the depths it adapts to) can be built in that sense, alone on its
//!   plates' outlines;
//! - binary: two crossings of one plate, in their senses, do not cut into
//!   each other on that plate (the check the joints stage makes, on the
//!   plate's contours).
//!
//! When the default senses break no constraint, nothing changes. Otherwise
//! the contacts in conflict, and those linked to them by a binary
//! constraint, are searched: a descent from the default that turns, one at
//! a time, the contact whose turn removes the most violations
//! ([`DESCENT`] turns at most), then a branch and bound over the same
//! contacts ([`NODES`] nodes at most) for fewer violations, then fewer
//! turns. Both are deterministic (contacts in index order). A contact the
//! designer wrote a joint with parameters or an insertion constraint for
//! keeps its sense; its slots still constrain the others.
//!
//! The senses also decide which assembly orders exist (a plate inserted
//! along its crossing lines travels the same way relative to every plate
//! it crosses in that step). When the planner gives crossings up, it plans
//! again with one of them turned as well, where [`Crossings::turn`] finds
//! that the slots fit as well (`assembly::plan::plan_turning`).

use crate::geometry::Vector3;
use crate::model::{ContactAction, ContactType, JointKind, Model, PlateId};
use crate::topology::Contact;

use super::{ContourEdit, JointContext, JointGeometry, PlateContours, PlateEdit, adapt, generate};

/// How many contacts the descent may turn before the branch and bound.
pub const DESCENT: usize = 64;

/// How many nodes the branch and bound may visit: each is a few table
/// look-ups; the bound keeps a large component in conflict (2^n
/// assignments) from taking time, and the descent's result stands when
/// it is reached.
pub const NODES: usize = 200_000;

/// The senses chosen for the crossings of a model.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Crossings {
    /// Per contact: the direction in which plate `a` travels relative to
    /// plate `b` along the crossing line, for the `intersecting` contacts
    /// whose sense was chosen here; `None` leaves the default rule.
    pub travel: Vec<Option<Vector3>>,
    /// The contacts whose default sense was turned, ascending.
    pub turned: Vec<usize>,
    /// The problem the senses were chosen in, to turn more of them after
    /// (see [`Crossings::turn`]); `None` when the defaults were kept.
    chosen: Option<Chosen>,
}

/// A choice of senses, within its problem.
#[derive(Clone, Debug, PartialEq)]
struct Chosen {
    problem: Problem,
    /// Per contact: its variable.
    var_of: Vec<Option<usize>>,
    /// Per variable: its contact and default travel of plate `a`.
    defaults: Vec<(usize, Vector3)>,
    /// Per variable: whether it is turned.
    at: Vec<bool>,
    /// The violations of `at`.
    violations: usize,
}

impl Crossings {
    /// Turns the sense of contact `c` as well (or back), when that leaves
    /// the slots no more violations than the choice: `true` when it did.
    /// The assembly tries it on crossings the planner had to give up: the
    /// senses decide which orders exist, and among senses whose slots fit
    /// equally well, the one that keeps more contacts is better.
    pub fn turn(&mut self, c: usize) -> bool {
        let Some(chosen) = &mut self.chosen else {
            return false;
        };
        let Some(v) = chosen.var_of.get(c).copied().flatten() else {
            return false;
        };
        if !chosen.problem.values[v][1] {
            return false;
        }
        chosen.at[v] = !chosen.at[v];
        let violations = chosen.problem.violations(&chosen.at);
        if violations > chosen.violations {
            chosen.at[v] = !chosen.at[v];
            return false;
        }
        chosen.violations = violations;
        let (contact, default) = chosen.defaults[v];
        self.travel[contact] = Some(if chosen.at[v] { -default } else { default });
        match (chosen.at[v], self.turned.binary_search(&contact)) {
            (true, Err(k)) => self.turned.insert(k, contact),
            (false, Ok(k)) => {
                self.turned.remove(k);
            }
            _ => {}
        }
        true
    }
}

/// One contact's two senses: the joint each builds, if any.
struct Senses<'a> {
    contact: usize,
    /// The travel of plate `a` in the default sense.
    default: Vector3,
    /// Whether the sense may be turned (a default joint and domain).
    free: bool,
    /// The half-lap built in each sense (default, turned).
    built: [Option<JointGeometry>; 2],
    /// Builds the turned sense's half-lap, until it is.
    turned: Option<Box<dyn Fn() -> Option<JointGeometry> + 'a>>,
}

/// Chooses the senses of the `intersecting` contacts (see the module doc).
/// `default` gives a contact's default travel of plate `a` relative to `b`;
/// `discarded` contacts have no joint and take no part.
pub fn choose(
    model: &Model,
    contacts: &[Contact],
    discarded: &[bool],
    default: &dyn Fn(&Contact) -> Option<Vector3>,
) -> Crossings {
    let mut out = Crossings {
        travel: vec![None; contacts.len()],
        turned: Vec::new(),
        chosen: None,
    };
    let statements = super::statements_by_pair(model);
    let mut shared = std::collections::HashMap::new();
    let mut senses: Vec<Senses> = Vec::new();
    for (i, c) in contacts.iter().enumerate() {
        if c.kind != ContactType::Intersecting || discarded.get(i).copied().unwrap_or(false) {
            continue;
        }
        let (Some(a), Some(b), Some(travel)) = (
            model.plates[c.a].geometry.as_ref(),
            model.plates[c.b].geometry.as_ref(),
            default(c),
        ) else {
            continue;
        };
        let index = statements.get(&(c.a.min(c.b), c.a.max(c.b))).copied();
        let decl = index.map(|d| &model.contacts[d]);
        // The joint's origin (where its errors would go) is not used here.
        let Some((joint, first, _)) = super::resolve(
            model,
            index.zip(decl),
            c,
            crate::model::Locus::Plate(c.a),
            &mut shared,
        ) else {
            continue;
        };
        if joint.kind != JointKind::Halflap {
            continue;
        }
        let written_insertion = matches!(
            decl.map(|d| &d.action),
            Some(ContactAction::Keep {
                insertion: Some(_),
                ..
            })
        );
        let free = !written_insertion && !adapt::parametrised(&joint);
        let build = move |travel: Vector3| -> Option<JointGeometry> {
            let candidates = adapt::candidates(&joint);
            std::iter::once(&*joint)
                .chain(candidates.iter().map(|(j, _)| j))
                .find_map(|j| {
                    let g = generate(&JointContext {
                        index: i,
                        contact: c,
                        joint: j,
                        a,
                        b,
                        moving: c.a,
                        insertion: travel,
                        first,
                        tolerance: &model.tolerance,
                    })
                    .ok()?;
                    // Alone on its plates' outlines, as the fit check sees it.
                    let alone = [c.a, c.b].iter().all(|&p| {
                        let edits = g.edits_on(i, p);
                        edits.is_empty() || fits(model, p, &edits)
                    });
                    alone.then_some(g)
                })
        };
        senses.push(Senses {
            contact: i,
            default: travel,
            free,
            built: [build(travel), None],
            turned: free.then(|| Box::new(move || build(-travel)) as Box<dyn Fn() -> _>),
        });
    }
    // The default senses first: when they break nothing (the common case),
    // the other senses are never built.
    if Problem::new(model, contacts, &senses).violations(&vec![false; senses.len()]) == 0 {
        return out;
    }
    for s in &mut senses {
        if let Some(turned) = s.turned.take() {
            s.built[1] = turned();
        }
    }
    let problem = Problem::new(model, contacts, &senses);
    let Some(values) = problem.solve() else {
        return out;
    };
    for (s, &turn) in senses.iter().zip(&values) {
        if s.free {
            out.travel[s.contact] = Some(if turn { -s.default } else { s.default });
        }
        if turn {
            out.turned.push(s.contact);
        }
    }
    let mut var_of = vec![None; contacts.len()];
    for (v, s) in senses.iter().enumerate() {
        var_of[s.contact] = Some(v);
    }
    out.chosen = Some(Chosen {
        violations: problem.violations(&values),
        problem,
        var_of,
        defaults: senses.iter().map(|s| (s.contact, s.default)).collect(),
        at: values,
    });
    out
}

/// Whether the bounding boxes of two sets of edits meet (within 1 mm):
/// two slots whose boxes are apart neither overlap on a side nor cut into
/// each other.
fn boxes_meet(a: &[PlateEdit], b: &[PlateEdit]) -> bool {
    let bounds = |edits: &[PlateEdit]| -> Option<(Vector3, Vector3)> {
        let mut points = edits.iter().flat_map(|e| match &e.edit {
            ContourEdit::Outline { points, .. } => points
                .iter()
                .flat_map(|(t, b)| [t.coords, b.coords])
                .collect::<Vec<_>>(),
            ContourEdit::Hole(h) => h.top.iter().chain(&h.bottom).map(|p| p.coords).collect(),
            ContourEdit::Pocket(_) => vec![Vector3::repeat(f64::NAN)],
        });
        let first = points.next()?;
        Some(points.fold((first, first), |(lo, hi), p| (lo.inf(&p), hi.sup(&p))))
    };
    let (Some((alo, ahi)), Some((blo, bhi))) = (bounds(a), bounds(b)) else {
        return true;
    };
    if !(alo.iter().chain(blo.iter()).all(|x| x.is_finite())) {
        return true;
    }
    (0..3).all(|k| alo[k] <= bhi[k] + 1.0 && blo[k] <= ahi[k] + 1.0)
}

fn fits(model: &Model, p: PlateId, edits: &[PlateEdit]) -> bool {
    model.plates[p]
        .geometry
        .as_ref()
        .is_some_and(|g| PlateContours::with_edits(g, p, edits).is_ok())
}

/// The constraint problem: per variable (an entry of the senses), which
/// values are allowed alone, and per pair of variables sharing a plate,
/// which pairs of values clash.
#[derive(Clone, Debug, PartialEq)]
struct Problem {
    /// Per variable: whether each value (default, turned) may be taken, and
    /// whether it builds.
    values: Vec<[bool; 2]>,
    builds: Vec<[bool; 2]>,
    /// Per variable: (other variable, clash[own value][other value]).
    pairs: Vec<Vec<(usize, [[bool; 2]; 2])>>,
}

impl Problem {
    fn new(model: &Model, contacts: &[Contact], senses: &[Senses]) -> Problem {
        let n = senses.len();
        let values: Vec<[bool; 2]> = senses.iter().map(|s| [true, s.free]).collect();
        let builds: Vec<[bool; 2]> = senses
            .iter()
            .map(|s| [s.built[0].is_some(), s.built[1].is_some()])
            .collect();
        // Per plate, the variables with a slot in it.
        let mut on_plate: Vec<Vec<usize>> = vec![Vec::new(); model.plates.len()];
        for (v, s) in senses.iter().enumerate() {
            let c = &contacts[s.contact];
            on_plate[c.a].push(v);
            on_plate[c.b].push(v);
        }
        let mut pairs: Vec<Vec<(usize, [[bool; 2]; 2])>> = vec![Vec::new(); n];
        for (p, vars) in on_plate.iter().enumerate() {
            for (k, &x) in vars.iter().enumerate() {
                for &y in &vars[k + 1..] {
                    let mut clash = [[false; 2]; 2];
                    for (vx, row) in clash.iter_mut().enumerate() {
                        for (vy, cell) in row.iter_mut().enumerate() {
                            let (Some(gx), Some(gy)) = (&senses[x].built[vx], &senses[y].built[vy])
                            else {
                                continue;
                            };
                            let mut edits = gx.edits_on(senses[x].contact, p);
                            let other = gy.edits_on(senses[y].contact, p);
                            // Slots apart (the usual case) cannot cut into
                            // each other: no contours to build.
                            if !boxes_meet(&edits, &other) {
                                continue;
                            }
                            edits.extend(other);
                            *cell = !fits(model, p, &edits);
                        }
                    }
                    if clash.iter().flatten().any(|&c| c) {
                        pairs[x].push((y, clash));
                        let t = [[clash[0][0], clash[1][0]], [clash[0][1], clash[1][1]]];
                        pairs[y].push((x, t));
                    }
                }
            }
        }
        Problem {
            values,
            builds,
            pairs,
        }
    }

    /// The violations variable `v` takes part in under `at` (its unbuilt
    /// value, and its clashes, each counted once per variable).
    fn violations_of(&self, v: usize, at: &[bool]) -> usize {
        let own = usize::from(!self.builds[v][usize::from(at[v])]);
        own + self.pairs[v]
            .iter()
            .filter(|(w, clash)| clash[usize::from(at[v])][usize::from(at[*w])])
            .count()
    }

    /// Every violation under `at`: unbuilt values, and clashing pairs.
    fn violations(&self, at: &[bool]) -> usize {
        let unbuilt = (0..at.len())
            .filter(|&v| !self.builds[v][usize::from(at[v])])
            .count();
        let clashes: usize = (0..at.len())
            .map(|v| {
                self.pairs[v]
                    .iter()
                    .filter(|(w, clash)| *w > v && clash[usize::from(at[v])][usize::from(at[*w])])
                    .count()
            })
            .sum();
        unbuilt + clashes
    }

    /// The senses to take (`true`: turned), or `None` when the defaults
    /// break nothing or nothing better is found.
    fn solve(&self) -> Option<Vec<bool>> {
        let n = self.values.len();
        let start = vec![false; n];
        let base = self.violations(&start);
        if base == 0 {
            return None;
        }
        // The contacts in conflict, and every one linked to them.
        let mut searched = vec![false; n];
        let mut queue: Vec<usize> = (0..n)
            .filter(|&v| self.violations_of(v, &start) > 0)
            .collect();
        for &v in &queue {
            searched[v] = true;
        }
        while let Some(v) = queue.pop() {
            for &(w, _) in &self.pairs[v] {
                if !searched[w] {
                    searched[w] = true;
                    queue.push(w);
                }
            }
        }
        let vars: Vec<usize> = (0..n)
            .filter(|&v| searched[v] && self.values[v][1])
            .collect();

        // Descent: turn the contact that removes the most violations.
        let mut at = start.clone();
        let mut now = base;
        for _ in 0..DESCENT {
            let best = vars
                .iter()
                .map(|&v| {
                    let before = self.violations_of(v, &at);
                    at[v] = !at[v];
                    let after = self.violations_of(v, &at);
                    at[v] = !at[v];
                    (after as isize - before as isize, v)
                })
                .min();
            match best {
                Some((gain, v)) if gain < 0 => {
                    at[v] = !at[v];
                    now = (now as isize + gain) as usize;
                }
                _ => break,
            }
        }
        let turns = |at: &[bool]| at.iter().filter(|&&t| t).count();
        let mut best = (now, turns(&at), at.clone());

        // Branch and bound over the searched contacts, default sense first.
        let mut rank = vec![None; n];
        for (k, &v) in vars.iter().enumerate() {
            rank[v] = Some(k);
        }
        let mut search = Search {
            problem: self,
            vars: &vars,
            rank,
            at: start.clone(),
            nodes: 0,
            best: &mut best,
        };
        search.descend(0, self.violations_fixed(&vars, &start), 0);

        let (violations, _, at) = best;
        (violations < base).then_some(at)
    }

    /// The violations among the variables not searched (they keep their
    /// default), which no choice changes.
    fn violations_fixed(&self, vars: &[usize], at: &[bool]) -> usize {
        let mut searched = vec![false; at.len()];
        for &v in vars {
            searched[v] = true;
        }
        let unbuilt = (0..at.len())
            .filter(|&v| !searched[v] && !self.builds[v][usize::from(at[v])])
            .count();
        let clashes: usize = (0..at.len())
            .filter(|&v| !searched[v])
            .map(|v| {
                self.pairs[v]
                    .iter()
                    .filter(|(w, clash)| {
                        !searched[*w] && *w > v && clash[usize::from(at[v])][usize::from(at[*w])]
                    })
                    .count()
            })
            .sum();
        unbuilt + clashes
    }
}

/// The branch and bound's state.
struct Search<'p, 'b> {
    problem: &'p Problem,
    vars: &'p [usize],
    /// Per variable: its place in `vars`, if searched.
    rank: Vec<Option<usize>>,
    at: Vec<bool>,
    nodes: usize,
    /// (violations, turns, senses) of the best found.
    best: &'b mut (usize, usize, Vec<bool>),
}

impl Search<'_, '_> {
    /// Assigns `vars[k..]`, with `violations` among the assigned and the
    /// fixed ones and `turns` so far.
    fn descend(&mut self, k: usize, violations: usize, turns: usize) {
        self.nodes += 1;
        if self.nodes > NODES || (violations, turns) >= (self.best.0, self.best.1) {
            return;
        }
        let Some(&v) = self.vars.get(k) else {
            *self.best = (violations, turns, self.at.clone());
            return;
        };
        for value in [false, true] {
            self.at[v] = value;
            // The violations `v` adds with the variables assigned before it
            // (searched ones earlier in `vars`, and the fixed ones).
            let p = self.problem;
            let rank = |w: usize| self.rank[w];
            let own = usize::from(!p.builds[v][usize::from(value)]);
            let with: usize = p.pairs[v]
                .iter()
                .filter(|(w, clash)| {
                    let assigned = rank(*w).is_none_or(|r| r < k);
                    assigned && clash[usize::from(value)][usize::from(self.at[*w])]
                })
                .count();
            self.descend(k + 1, violations + own + with, turns + usize::from(value));
        }
        self.at[v] = false;
    }
}

#[cfg(test)]
mod tests;
