//! Assembly planning: the order of the elements of a module written `auto`
//! (`sequence auto;`, `sequence auto [...]`, `module NAME = auto [...]`).
//!
//! Disassembly planning: starting from the whole module, repeatedly take
//! out an element that can leave the rest along the insertion vector of
//! its contacts with them (the exact solver of [`super::solver`], then the
//! path check of [`crate::topology::sweep`]); the assembly order is the
//! reverse. Among the elements that can leave, the planner prefers one
//! that touches the rest without cutting it in two (so that every later
//! step lands on placed plates, no P0302), then the largest margin, then
//! the element written last (so that among equals the written order
//! stays).
//!
//! Why it works: dropping contacts only enlarges a step's insertion
//! domain, so an element that can leave a group can leave every smaller
//! group, except when its path changes with its vector. Taking out any
//! element that can leave is then never a mistake, and a dead end means
//! that no order keeps every contact. The path check alone can break this;
//! on a dead end the planner undoes its last choices, at most
//! [`BACKTRACKS`] times per module, before giving contacts up: it discards,
//! for the element that needs the fewest, a smallest set of its contacts
//! with the rest that leaves a direction (never all of them), and goes on.
//! When none leaves a direction, a plate whose path along its own normal
//! is free leaves with all its contacts with the rest given up (none of
//! them written in a `contact` statement). When no element can leave even
//! so, it reports which cannot and why. Before planning, `side_to_side`
//! contacts left to the defaults whose two plates one plate crosses are
//! given up ([`linked_by_crossing`]).
//! docs/insertion.md states the same for users.

use std::cell::RefCell;
use std::collections::HashMap;

use crate::assembly::closing::Context;
use crate::assembly::solver::Insertion;
use crate::diagnostics::{Diagnostic, code};
use crate::model::{ContactType, ElementKind, Locus, PlateId, Sequence};
use crate::topology::sweep::Pieces;

/// How many choices the planner may undo in one module before it gives
/// contacts up. Undoing is only needed when a path check breaks the rule
/// that smaller groups are easier (see the module doc), which is rare; a
/// few attempts find those orders without letting a hopeless module take
/// time quadratic in its size.
pub const BACKTRACKS: usize = 16;

/// How many discarded contacts or stuck elements a diagnostic lists.
const LISTED: usize = 100;

/// Up to this many contacts with the rest, the contacts an element gives
/// up are the fewest possible (2^n subsets, each one solve); beyond it
/// they are found greedily.
const EXHAUSTIVE: usize = 8;

/// A path check: the element and the bits of its vector.
type PathKey = (usize, [u64; 3]);

/// What an element would have to give up to leave the rest.
#[derive(Clone, Debug)]
enum Relax {
    /// These contacts, and then this insertion.
    Fix(Vec<usize>, Insertion),
    /// Nothing helps; `blocked` are the elements found in the way of the
    /// relaxations that had a direction (when one leaves, it may help).
    NoFix { blocked: Vec<usize> },
}

/// The order found for one `auto` module.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The module (index into `Sequence::modules`).
    pub module: usize,
    /// Its elements in assembly order, as indices into its written
    /// elements.
    pub order: Vec<usize>,
    /// The contacts given up so that the order exists, ascending; with
    /// them, those of [`linked`](Self::linked).
    pub discarded: Vec<usize>,
    /// The `side_to_side` contacts given up because a plate crossing both
    /// of their plates already joins them (see [`linked_by_crossing`]),
    /// each with the lowest such plate, ascending.
    pub linked: Vec<(usize, PlateId)>,
    /// The elements no order could place (indices into the written
    /// elements), each with the reason; empty when every step is feasible.
    /// They come first in `order`, in the written order.
    pub stuck: Vec<(usize, Stuck)>,
}

/// Why an element cannot be the last of the ones left.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stuck {
    /// Its contacts with the others admit no common direction, with any
    /// of them discarded but one.
    NoDirection,
    /// It has a direction (with some contacts discarded) but this element
    /// lies in its way.
    Blocked(usize),
}

/// Plans every module written `auto`, deepest first. `discarded` are the
/// contacts the file discards (`contact(A, B): none;`).
pub(super) fn plan(
    ctx: &Context<'_>,
    sequence: &Sequence,
    discarded: &[bool],
) -> (Vec<Plan>, Vec<Diagnostic>) {
    let mut plans = Vec::new();
    let mut diagnostics = Vec::new();
    for m in super::steps::module_order(sequence) {
        if !sequence.modules[m].auto {
            continue;
        }
        let linked = linked_by_crossing(ctx, sequence, m, discarded);
        let mut given = discarded.to_vec();
        given.resize(ctx.contacts.len(), false);
        for &(c, _) in &linked {
            given[c] = true;
        }
        let mut plan = Planner::new(ctx, sequence, m, &given).run();
        plan.discarded.extend(linked.iter().map(|&(c, _)| c));
        plan.discarded.sort_unstable();
        plan.linked = linked;
        diagnostics.extend(explain(ctx, sequence, &plan));
        plans.push(plan);
    }
    (plans, diagnostics)
}

/// How many times [`plan_turning`] may plan again with one more crossing
/// turned: each is one planning of the whole model (the reciprocal square
/// plans twice more, to keep 36 of its 38 crossings instead of 34), and
/// the bound keeps a model with many crossings given up from paying for
/// each.
pub const REPLANS: usize = 8;

/// [`plan`], then, when crossings were turned so that their slots fit (see
/// [`crate::joints::crossings`]), again with one of the crossings the
/// planner gave up turned as well, wherever the slots fit as well and the
/// plan keeps more: the senses decide which orders exist. Greedy, crossings
/// in index order, at most [`REPLANS`] plannings more; `ctx.crossings`
/// ends with the senses of the plans returned.
pub(super) fn plan_turning(
    ctx: &mut Context<'_>,
    crossings: &mut crate::joints::crossings::Crossings,
    discarded: &[bool],
) -> (Vec<Plan>, Vec<Diagnostic>) {
    let model = ctx.model;
    let sequence = &model.sequence;
    let mut best = plan(ctx, sequence, discarded);
    if crossings.turned.is_empty() {
        return best;
    }
    // Fewer elements stuck, then fewer contacts given up.
    let cost = |plans: &[Plan]| -> (usize, usize) {
        plans.iter().fold((0, 0), |(s, d), p| {
            (s + p.stuck.len(), d + p.discarded.len())
        })
    };
    let mut runs = 0;
    'better: while runs < REPLANS {
        let given: Vec<usize> = best
            .0
            .iter()
            .flat_map(|p| p.discarded.iter().copied())
            .filter(|&c| ctx.contacts[c].kind == ContactType::Intersecting)
            .collect();
        for c in given {
            if runs >= REPLANS {
                break;
            }
            let mut trial = crossings.clone();
            if !trial.turn(c) {
                continue;
            }
            runs += 1;
            ctx.crossings.clone_from(&trial.travel);
            let planned = plan(ctx, sequence, discarded);
            if cost(&planned.0) < cost(&best.0) {
                *crossings = trial;
                best = planned;
                continue 'better;
            }
        }
        break;
    }
    ctx.crossings.clone_from(&crossings.travel);
    best
}

/// The `side_to_side` contacts of module `m` that `auto` gives up before
/// planning, each with the plate that makes it redundant: both of its
/// plates are crossed by one plate (two `intersecting` contacts the file
/// keeps), whose half-laps already join them. This is the key of the
/// IBOIS cross-joint shells (the VDA hexshell), where the main plates meet
/// side to side along the seams the keys cross: the default fingers of the
/// seam would be cut where the key's slots are (P0606), and the designer
/// of such a shell joins the seam by the keys only. Only a contact left to
/// the defaults is given up: one with a `contact` statement, or any
/// contact when a `joints` entry names `side_to_side`, is the designer's.
fn linked_by_crossing(
    ctx: &Context<'_>,
    sequence: &Sequence,
    m: usize,
    discarded: &[bool],
) -> Vec<(usize, PlateId)> {
    let model = ctx.model;
    if model.joint_defaults.contains_key(&ContactType::SideToSide) {
        return Vec::new();
    }
    let mut inside = vec![false; model.plates.len()];
    for e in &sequence.modules[m].elements {
        match e.kind {
            ElementKind::Plate(p) => inside[p] = true,
            ElementKind::Module(c) => sequence
                .plates_of(c)
                .into_iter()
                .for_each(|p| inside[p] = true),
        }
    }
    let kept = |c: usize| !discarded.get(c).copied().unwrap_or(false);
    // Per plate, the plates crossing it, ascending.
    let mut crossing: Vec<Vec<PlateId>> = vec![Vec::new(); model.plates.len()];
    for (c, contact) in ctx.contacts.iter().enumerate() {
        if contact.kind == ContactType::Intersecting && kept(c) {
            crossing[contact.a].push(contact.b);
            crossing[contact.b].push(contact.a);
        }
    }
    crossing.iter_mut().for_each(|l| l.sort_unstable());
    ctx.contacts
        .iter()
        .enumerate()
        .filter(|&(c, contact)| {
            contact.kind == ContactType::SideToSide
                && kept(c)
                && ctx.decl_of.get(c).copied().flatten().is_none()
                && inside[contact.a]
                && inside[contact.b]
        })
        .filter_map(|(c, contact)| {
            let other = &crossing[contact.b];
            crossing[contact.a]
                .iter()
                .find(|x| other.binary_search(x).is_ok())
                .map(|&x| (c, x))
        })
        .collect()
}

/// The sequence with every planned module's elements in their planned
/// order.
pub fn apply(sequence: &Sequence, plans: &[Plan]) -> Sequence {
    let mut out = sequence.clone();
    for p in plans {
        let written = &sequence.modules[p.module].elements;
        out.modules[p.module].elements = p.order.iter().map(|&i| written[i]).collect();
    }
    out
}

/// What is known of an element's way out of the rest.
#[derive(Clone, Copy, Debug)]
enum Way {
    /// To be computed (its contacts with the rest changed).
    Unknown,
    /// Its domain has a direction (`None`: it touches nothing in the rest).
    Open(Option<Insertion>),
    /// Its contacts with the rest admit no common direction.
    Closed,
}

struct Planner<'c, 'a> {
    ctx: &'c Context<'a>,
    module: usize,
    /// Each element's plates.
    plates: Vec<Vec<PlateId>>,
    /// Each plate's element.
    owner: Vec<Option<usize>>,
    /// Each element's contacts with other elements: (contact, its own
    /// plate, the other element).
    links: Vec<Vec<(usize, PlateId, usize)>>,
    /// Each element's neighbours (other elements it has a contact with).
    neighbours: Vec<Vec<usize>>,
    present: Vec<bool>,
    way: Vec<Way>,
    /// The element found in an element's path, until it leaves.
    blocked: Vec<Option<usize>>,
    /// The paths checked: (element, vector bits) → the element in the way.
    paths: RefCell<HashMap<PathKey, Option<usize>>>,
    /// The plates' convex pieces, built once for every path check.
    pieces: RefCell<Pieces>,
    /// Each element's relaxation, until its contacts with the rest change
    /// (or, for one blocked, until anything leaves).
    relax: Vec<Option<Relax>>,
    /// Contacts given up.
    dropped: Vec<bool>,
    /// Removals so far, and what each depth may no longer try.
    removed: Vec<usize>,
    banned: Vec<Vec<usize>>,
    /// Removals below this depth are final (contacts were given up there).
    floor: usize,
}

impl<'c, 'a> Planner<'c, 'a> {
    fn new(ctx: &'c Context<'a>, sequence: &Sequence, module: usize, discarded: &[bool]) -> Self {
        let elements = &sequence.modules[module].elements;
        let plates: Vec<Vec<PlateId>> = elements
            .iter()
            .map(|e| match e.kind {
                ElementKind::Plate(p) => vec![p],
                ElementKind::Module(c) => sequence.plates_of(c),
            })
            .collect();
        let mut owner: Vec<Option<usize>> = vec![None; ctx.model.plates.len()];
        for (e, ps) in plates.iter().enumerate() {
            for &p in ps {
                owner[p] = Some(e);
            }
        }
        let k = elements.len();
        let mut links = vec![Vec::new(); k];
        for (i, c) in ctx.contacts.iter().enumerate() {
            if discarded.get(i).copied().unwrap_or(false) {
                continue;
            }
            if let (Some(x), Some(y)) = (owner[c.a], owner[c.b])
                && x != y
            {
                links[x].push((i, c.a, y));
                links[y].push((i, c.b, x));
            }
        }
        let neighbours = links
            .iter()
            .map(|l| {
                let mut n: Vec<usize> = l.iter().map(|&(_, _, o)| o).collect();
                n.sort_unstable();
                n.dedup();
                n
            })
            .collect();
        Planner {
            ctx,
            module,
            plates,
            owner,
            links,
            neighbours,
            present: vec![true; k],
            way: vec![Way::Unknown; k],
            blocked: vec![None; k],
            relax: vec![None; k],
            paths: RefCell::new(HashMap::new()),
            pieces: RefCell::new(Pieces::default()),
            dropped: vec![false; ctx.contacts.len()],
            removed: Vec::new(),
            banned: vec![Vec::new()],
            floor: 0,
        }
    }

    /// The contacts `e` closes when it is inserted into the rest, each
    /// with its moving plate.
    fn closed(&self, e: usize) -> Vec<(usize, PlateId)> {
        let mut out: Vec<(usize, PlateId)> = self.links[e]
            .iter()
            .filter(|&&(c, _, o)| self.present[o] && !self.dropped[c])
            .map(|&(c, p, _)| (c, p))
            .collect();
        out.sort_unstable();
        out
    }

    fn evaluate(&self, e: usize) -> Way {
        let closed = self.closed(e);
        if closed.is_empty() {
            return Way::Open(None);
        }
        match self.ctx.insertion(&closed) {
            Some(ins) => Way::Open(Some(ins)),
            None => Way::Closed,
        }
    }

    /// The plates of every present element but `e`.
    fn rest(&self, e: usize) -> Vec<PlateId> {
        (0..self.plates.len())
            .filter(|&x| x != e && self.present[x])
            .flat_map(|x| self.plates[x].iter().copied())
            .collect()
    }

    /// The element in `e`'s path along `v`, if any. Remembered: a free
    /// path stays free while the rest only shrinks, a blocked one stays
    /// blocked while its obstacle is present (cleared on undo).
    fn obstacle(&self, e: usize, v: crate::geometry::Vector3) -> Option<usize> {
        let key = (e, [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]);
        if let Some(&known) = self.paths.borrow().get(&key) {
            match known {
                None => return None,
                Some(x) if self.present[x] => return Some(x),
                Some(_) => {}
            }
        }
        let rest = self.rest(e);
        let found = self
            .ctx
            .obstruction_cached(&self.plates[e], &rest, v, &mut self.pieces.borrow_mut())
            .and_then(|hit| self.owner[rest[hit]]);
        self.paths.borrow_mut().insert(key, found);
        found
    }

    fn remove(&mut self, e: usize) {
        self.present[e] = false;
        self.removed.push(e);
        self.banned.push(Vec::new());
        for i in 0..self.neighbours[e].len() {
            let n = self.neighbours[e][i];
            self.way[n] = Way::Unknown;
            self.blocked[n] = None;
            self.relax[n] = None;
        }
        for b in &mut self.blocked {
            if *b == Some(e) {
                *b = None;
            }
        }
        for r in &mut self.relax {
            if matches!(r, Some(Relax::NoFix { blocked }) if blocked.contains(&e)) {
                *r = None;
            }
        }
    }

    /// Undoes the last removal and bans it at its depth.
    fn undo(&mut self) -> bool {
        if self.removed.len() <= self.floor {
            return false;
        }
        let Some(e) = self.removed.pop() else {
            return false;
        };
        self.banned.pop();
        if let Some(b) = self.banned.last_mut() {
            b.push(e);
        }
        self.present[e] = true;
        self.way[e] = Way::Unknown;
        // The rest grew: any relaxation or path may now be blocked.
        self.relax.iter_mut().for_each(|r| *r = None);
        self.paths.borrow_mut().clear();
        for i in 0..self.neighbours[e].len() {
            let n = self.neighbours[e][i];
            self.way[n] = Way::Unknown;
        }
        true
    }

    /// The elements whose removal would split the contact graph of the
    /// present elements (articulation points, iterative Tarjan).
    fn cuts(&self) -> Vec<bool> {
        let k = self.plates.len();
        let mut cut = vec![false; k];
        let mut order = vec![usize::MAX; k];
        let mut low = vec![0usize; k];
        let mut time = 0;
        for root in 0..k {
            if !self.present[root] || order[root] != usize::MAX {
                continue;
            }
            order[root] = time;
            low[root] = time;
            time += 1;
            let mut children = 0;
            // (element, parent, next neighbour to look at)
            let mut stack = vec![(root, usize::MAX, 0usize)];
            while let Some(&mut (v, parent, ref mut next)) = stack.last_mut() {
                if let Some(&w) = self.neighbours[v].get(*next) {
                    *next += 1;
                    if !self.present[w] || w == parent {
                        continue;
                    }
                    if order[w] == usize::MAX {
                        order[w] = time;
                        low[w] = time;
                        time += 1;
                        if v == root {
                            children += 1;
                        }
                        stack.push((w, v, 0));
                    } else {
                        low[v] = low[v].min(order[w]);
                    }
                } else {
                    stack.pop();
                    if let Some(&(u, _, _)) = stack.last() {
                        low[u] = low[u].min(low[v]);
                        if u != root && low[v] >= order[u] {
                            cut[u] = true;
                        }
                    }
                }
            }
            cut[root] = children > 1;
        }
        cut
    }

    /// The element to take out next, if one can leave.
    fn choose(&mut self) -> Option<usize> {
        let k = self.plates.len();
        for e in 0..k {
            if self.present[e] && matches!(self.way[e], Way::Unknown) {
                self.way[e] = self.evaluate(e);
            }
        }
        let cuts = self.cuts();
        let banned = self.banned.last().cloned().unwrap_or_default();
        // (class, margin, element): lower class first, then larger margin,
        // then the element written last.
        let mut candidates: Vec<(u8, f64, usize)> = (0..k)
            .filter(|&e| self.present[e] && self.blocked[e].is_none() && !banned.contains(&e))
            .filter_map(|e| match self.way[e] {
                Way::Open(Some(ins)) => Some((if cuts[e] { 2 } else { 0 }, ins.margin, e)),
                Way::Open(None) => Some((1, -1.0, e)),
                _ => None,
            })
            .collect();
        candidates.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)).then(b.2.cmp(&a.2)));
        for (_, _, e) in candidates {
            if let Way::Open(Some(ins)) = self.way[e]
                && let Some(x) = self.obstacle(e, ins.vector)
            {
                self.blocked[e] = Some(x);
                continue;
            }
            return Some(e);
        }
        None
    }

    /// A smallest set of `e`'s contacts with the rest whose discarding
    /// lets it leave, with the insertion then; never every contact. Exact
    /// (every subset, largest kept first, then the largest margin) for up
    /// to [`EXHAUSTIVE`] contacts, greedy from minimal conflicts beyond.
    fn relaxation(&self, e: usize) -> Relax {
        let closed = self.closed(e);
        if closed.len() > EXHAUSTIVE {
            return self.greedy_relaxation(e, closed);
        }
        let n = closed.len();
        let mut blocked = Vec::new();
        // Subsets by the number of contacts they give up, fewest first.
        for give_up in 1..n {
            let mut found: Vec<(u32, Insertion)> = (0u32..1 << n)
                .filter(|mask| mask.count_ones() as usize == give_up)
                .filter_map(|mask| {
                    let kept: Vec<(usize, PlateId)> = (0..n)
                        .filter(|i| mask & (1 << i) == 0)
                        .map(|i| closed[i])
                        .collect();
                    self.ctx.insertion(&kept).map(|ins| (mask, ins))
                })
                .collect();
            found.sort_by(|a, b| b.1.margin.total_cmp(&a.1.margin).then(a.0.cmp(&b.0)));
            for (mask, ins) in found {
                if let Some(x) = self.obstacle(e, ins.vector) {
                    blocked.push(x);
                    continue;
                }
                let given: Vec<usize> = (0..n)
                    .filter(|i| mask & (1 << i) != 0)
                    .map(|i| closed[i].0)
                    .collect();
                return Relax::Fix(given, ins);
            }
        }
        Relax::NoFix { blocked }
    }

    fn greedy_relaxation(&self, e: usize, mut closed: Vec<(usize, PlateId)>) -> Relax {
        let mut given_up = Vec::new();
        loop {
            if let Some(ins) = self.ctx.insertion(&closed) {
                if let Some(x) = self.obstacle(e, ins.vector) {
                    return Relax::NoFix { blocked: vec![x] };
                }
                return Relax::Fix(given_up, ins);
            }
            if closed.len() <= 1 {
                return Relax::NoFix {
                    blocked: Vec::new(),
                };
            }
            let conflict = self.ctx.conflict(&closed);
            // Drop the member of the conflict that leaves the best step:
            // feasible with the largest margin, else the first.
            let best = conflict
                .iter()
                .filter_map(|&i| {
                    let mut trial = closed.clone();
                    trial.remove(i);
                    self.ctx.insertion(&trial).map(|ins| (i, ins.margin))
                })
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                .map(|(i, _)| i)
                .or_else(|| conflict.first().copied());
            let Some(best) = best else {
                return Relax::NoFix {
                    blocked: Vec::new(),
                };
            };
            given_up.push(closed.remove(best).0);
        }
    }

    /// When no element can leave with any contact kept: a single plate
    /// whose path along its own normal, towards the rest, is free, with
    /// every contact it has with the rest (to be given up). Only contacts
    /// left to the defaults are given up so: a plate with a `contact`
    /// statement among them is the designer's and stays. The plate with
    /// the fewest such contacts, then the one written last. The closed
    /// icosahedron is the case: each plate meets three others at mitred
    /// corners, whose default domains (between the two plates' planes)
    /// all lead its path through a neighbour, while along its normal the
    /// mitres open outwards and the path is free.
    fn unjoined(&self) -> Option<(usize, Vec<usize>)> {
        let mut order: Vec<(usize, usize)> = (0..self.plates.len())
            .filter(|&e| self.present[e] && self.plates[e].len() == 1)
            .filter(|&e| {
                self.closed(e)
                    .iter()
                    .all(|&(c, _)| self.ctx.decl_of.get(c).copied().flatten().is_none())
            })
            .map(|e| (self.closed(e).len(), e))
            .filter(|&(n, _)| n > 0)
            .collect();
        order.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)));
        let centroid = |p: PlateId| {
            self.ctx
                .plates
                .get(p)
                .copied()
                .flatten()
                .map(|g| g.centroid)
        };
        for (_, e) in order {
            let p = self.plates[e][0];
            let Some(g) = self.ctx.plates.get(p).copied().flatten() else {
                continue;
            };
            let rest: Vec<crate::geometry::Point3> =
                self.rest(e).into_iter().filter_map(centroid).collect();
            if rest.is_empty() {
                continue;
            }
            let mut toward = crate::geometry::Vector3::zeros();
            for c in &rest {
                toward += c - g.centroid;
            }
            let v = if toward.dot(&g.normal) >= 0.0 {
                g.normal
            } else {
                -g.normal
            };
            if self.obstacle(e, v).is_none() {
                let all = self.closed(e).into_iter().map(|(c, _)| c).collect();
                return Some((e, all));
            }
        }
        None
    }

    /// Why `e` cannot leave (once no relaxation lets it).
    fn why(&self, e: usize) -> Stuck {
        if let Some(x) = self.blocked[e] {
            return Stuck::Blocked(x);
        }
        // The blocked relaxation with the largest margin names the obstacle.
        let closed = self.closed(e);
        let n = closed.len().min(EXHAUSTIVE);
        (0u32..1 << n)
            .filter(|mask| (mask.count_ones() as usize) < n)
            .filter_map(|mask| {
                let kept: Vec<(usize, PlateId)> = (0..n)
                    .filter(|i| mask & (1 << i) == 0)
                    .map(|i| closed[i])
                    .collect();
                self.ctx.insertion(&kept)
            })
            .max_by(|a, b| a.margin.total_cmp(&b.margin))
            .and_then(|ins| self.obstacle(e, ins.vector))
            .map_or(Stuck::NoDirection, Stuck::Blocked)
    }

    fn run(mut self) -> Plan {
        let k = self.plates.len();
        let mut backtracks = 0;
        let mut discarded = Vec::new();
        let mut stuck = Vec::new();
        while self.removed.len() + 1 < k {
            if let Some(e) = self.choose() {
                self.remove(e);
                continue;
            }
            // Without a blocked path, the dead end proves that no order
            // keeps every contact (see the module doc): undoing is useless.
            let blocked = (0..k).any(|e| self.present[e] && self.blocked[e].is_some());
            if blocked && backtracks < BACKTRACKS && self.undo() {
                backtracks += 1;
                continue;
            }
            // Give contacts up: the element needing the fewest, then the
            // largest margin, then the one written last.
            for e in 0..k {
                if self.present[e]
                    && self.relax[e].is_none()
                    && !matches!(self.way[e], Way::Open(None))
                {
                    self.relax[e] = Some(self.relaxation(e));
                }
            }
            let fix = (0..k)
                .filter(|&e| self.present[e])
                .filter_map(|e| match &self.relax[e] {
                    Some(Relax::Fix(d, ins)) => Some((e, d.clone(), *ins)),
                    _ => None,
                })
                .min_by(|a, b| {
                    a.1.len()
                        .cmp(&b.1.len())
                        .then(b.2.margin.total_cmp(&a.2.margin))
                        .then(b.0.cmp(&a.0))
                });
            match fix {
                Some((e, given_up, _)) => {
                    for &c in &given_up {
                        self.dropped[c] = true;
                    }
                    discarded.extend(given_up);
                    self.remove(e);
                    self.floor = self.removed.len();
                }
                None => {
                    // The last resort: a plate that comes in along its own
                    // normal with every contact with the rest given up.
                    if let Some((e, all)) = self.unjoined() {
                        for &c in &all {
                            self.dropped[c] = true;
                        }
                        discarded.extend(all);
                        self.remove(e);
                        self.floor = self.removed.len();
                        continue;
                    }
                    stuck = (0..k)
                        .filter(|&e| self.present[e])
                        .map(|e| (e, self.why(e)))
                        .collect();
                    break;
                }
            }
        }
        let mut order: Vec<usize> = (0..k).filter(|&e| self.present[e]).collect();
        order.extend(self.removed.iter().rev());
        if stuck.len() == 1 {
            stuck.clear();
        }
        discarded.sort_unstable();
        Plan {
            module: self.module,
            order,
            discarded,
            linked: Vec::new(),
            stuck,
        }
    }
}

/// The diagnostics of a plan: a warning listing the contacts given up, an
/// error naming the elements no order places.
fn explain(ctx: &Context<'_>, sequence: &Sequence, plan: &Plan) -> Vec<Diagnostic> {
    let model = ctx.model;
    let mut out = Vec::new();
    let label = super::steps::module_label(sequence, plan.module);
    if !plan.discarded.is_empty() {
        let n = plan.discarded.len();
        let s = if n == 1 { "" } else { "s" };
        let these = if n == 1 {
            "this contact"
        } else {
            "these contacts"
        };
        let k = plan.linked.len();
        let (message, label) = if k == 0 {
            (
                format!(
                    "`auto` discarded {n} contact{s} of `{label}` so that every step is feasible"
                ),
                format!("no order keeps {these}"),
            )
        } else if k == n {
            (
                format!(
                    "`auto` discarded {n} contact{s} of `{label}` whose plates a crossing plate already joins"
                ),
                format!("a crossing plate joins the plates of {these}"),
            )
        } else {
            (
                format!(
                    "`auto` discarded {n} contacts of `{label}`: {k} whose plates a crossing plate already joins, {} so that every step is feasible",
                    n - k
                ),
                format!("no order keeps {these}, or a crossing plate joins their plates"),
            )
        };
        let mut d = Diagnostic::warning_at(code::PLAN_DISCARDED, Locus::Auto(plan.module), message)
            .with_label(label);
        for &c in plan.discarded.iter().take(LISTED) {
            let contact = &ctx.contacts[c];
            let (a, b) = (&model.plates[contact.a], &model.plates[contact.b]);
            let why = match plan.linked.binary_search_by_key(&c, |&(l, _)| l) {
                Ok(i) => format!(
                    ": `{}` crosses both plates and joins them (its half-laps), where the default fingers would be cut",
                    model.plates[plan.linked[i].1].name
                ),
                Err(_) => String::new(),
            };
            d = d.with_related_at(
                Locus::Plate(contact.a),
                format!(
                    "contact ({}, {}) `{}` discarded{why}",
                    a.name,
                    b.name,
                    contact.kind.as_str()
                ),
            );
        }
        if n > LISTED {
            d = d.with_note(format!("and {} more", n - LISTED));
        }
        out.push(d.with_note(
            "the quick fix writes each as `contact(A, B): none;`; or write the order yourself",
        ));
    }
    if !plan.stuck.is_empty() {
        let elements = &sequence.modules[plan.module].elements;
        let name = |e: usize| match elements[e].kind {
            ElementKind::Plate(p) => format!("`{}`", model.plates[p].name),
            ElementKind::Module(m) => match &sequence.modules[m].name {
                Some(n) => format!("module `{n}`"),
                None => "a bracketed module".to_string(),
            },
        };
        let shown: Vec<String> = plan.stuck.iter().take(6).map(|&(e, _)| name(e)).collect();
        let mut d = Diagnostic::error_at(
            code::NO_ASSEMBLY_ORDER,
            Locus::Auto(plan.module),
            format!(
                "`auto` found no assembly order for `{label}`: {} plates cannot be placed ({}{})",
                plan.stuck.len(),
                shown.join(", "),
                if plan.stuck.len() > 6 { ", …" } else { "" }
            ),
        )
        .with_label("no order places these plates");
        for &(e, why) in plan.stuck.iter().take(LISTED) {
            let reason = match why {
                Stuck::NoDirection => "its contacts with the others admit no common direction, even with all of them but one discarded".to_string(),
                Stuck::Blocked(x) => format!("even with contacts discarded, {} is in its way", name(x)),
            };
            d = d.with_related_at(
                Locus::Element(plan.module, e),
                format!("{}, if placed after the others: {reason}", name(e)),
            );
        }
        out.push(d.with_note(
            "their steps are reported below in the written order; discard or constrain the contacts named there, or write the order yourself",
        ));
    }
    out
}
