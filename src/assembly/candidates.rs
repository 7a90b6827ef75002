//! The finite candidate sets that contain an optimal insertion vector (paper
//! section 4.3, computed exactly instead of by sampling the domain).
//!
//! Write every inequality as a cap `(aᵢ, rᵢ)` with margin
//! `fᵢ(v) = rᵢ − angle(v, aᵢ)`, and `F = minᵢ fᵢ`. We maximise `F` over the
//! set the equalities leave: the sphere or a great circle (a finite set of
//! points is simply enumerated).
//!
//! **Why the candidates suffice (sphere).** Let `v*` maximise `F` and let
//! `A` be the caps active there (`fᵢ(v*) = F(v*)`). If `v* = ±aᵢ` for some
//! `i`, it is a *single* candidate. Otherwise every active `fᵢ` is smooth at
//! `v*` with gradient `gᵢ`, the unit tangent pointing to `aᵢ`, and since `v*`
//! is a local maximum of a minimum of smooth functions, `0 ∈ conv{gᵢ : i ∈ A}`;
//! by Carathéodory in the 2-dimensional tangent plane, two or three of them
//! suffice:
//! - two opposite gradients, `aᵢ ≠ −aⱼ`: `v*` lies on the great circle
//!   through `aᵢ, aⱼ`, between them (`dᵢ + dⱼ = D`) or between their
//!   antipodes (`dᵢ + dⱼ = 2π − D`), where `fᵢ = fⱼ` has one solution each:
//!   the *pair* candidates, in closed form;
//! - two opposite gradients, `aᵢ = −aⱼ`: every point of the circle
//!   `angle(v, aᵢ) = (π + rᵢ − rⱼ)/2` has the same `min(fᵢ, fⱼ)`; on it, the
//!   other caps are each at least that value on an arc, so a non-empty
//!   intersection holds an arc end (a crossing with a level circle of a third
//!   cap), the point nearest some `aₖ`, or — when no arc is proper — any
//!   point: the *antipodal* candidates;
//! - three gradients with `0` strictly inside their triangle: `v*` solves
//!   `fᵢ = fⱼ = fₖ`, and is an isolated solution (moving along a curve of
//!   equal margins would need a direction orthogonal to all three gradients,
//!   which then would be parallel). Degenerate systems (rank < 3, or a whole
//!   circle of solutions) have no isolated solution, so skipping them loses
//!   nothing: the *triple* candidates.
//!
//! **Great circle `C`.** The same argument in one dimension: `v*` is the
//! peak or antipeak of some `fᵢ` on `C`, or two active margins cross with
//! opposite slopes (an isolated solution of the pair on `C`). A cap whose
//! axis is `±n` is constant on `C`; any maximiser of the others also
//! maximises `F`, so it takes no part in generation. A fixed point of `C`
//! covers the case of no varying cap.
//!
//! **Pruning.** Over any point, `min(fᵢ, fⱼ)` is at most
//! `min(rᵢ, rⱼ, (rᵢ + rⱼ − D)/2)` (triangle inequality `dᵢ + dⱼ ≥ D`), so a
//! pair or triple containing a pair below the current threshold cannot beat
//! the best candidate and is skipped. Non-antipodal pairs and triples (on a
//! circle: pairs) are only formed from caps that can be the smallest margin
//! together somewhere near a possible optimum, found by branch and bound over
//! cells (`cells`); antipodal pairs are few and tested directly. Caps
//! with the same axis keep only the smallest (the others are never active
//! alone).
//!
//! **Complexity.** `O(n)` singles and `O(n²)` pairs, each scored in `O(n)`
//! (one dot product per cap to reject); triples are `O(n³)` only when all
//! caps are tied at one point; typically a handful per leaf cell of the
//! branch and bound, which visits `O(log(1/ε))` levels of `O(n)` work near
//! each near-optimal point. On a great circle the same with pairs.

use std::collections::HashSet;
use std::f64::consts::PI;

use super::cells::{Space, for_each_combination, for_each_leaf};
use super::constraint::Cap;
use super::select::Selector;
use super::sphere::{
    angle, cap_row, circle_crossings, coords, dot3, equal_margin_points, plane_row, toward, unit,
    upward_perpendicular,
};
use crate::geometry::Vector3;

/// Axes closer than this (radians) are the same axis.
const SAME_AXIS: f64 = 1e-12;
/// Axes within this of antipodal also get the antipodal candidates; beyond
/// it the great circle through them is well enough defined for the pair
/// formulas. Both families are offered in the overlap, which only costs time.
const NEAR_ANTIPODAL: f64 = 1e-6;

/// The caps that generate candidates: one per distinct axis, the smallest.
fn distinct(caps: &[Cap]) -> Vec<Cap> {
    let mut out: Vec<Cap> = Vec::with_capacity(caps.len());
    for cap in caps {
        match out
            .iter_mut()
            .find(|c| angle(&c.axis, &cap.axis) <= SAME_AXIS)
        {
            Some(c) => c.radius = c.radius.min(cap.radius),
            None => out.push(*cap),
        }
    }
    out
}

/// Offers the candidates of the whole sphere (no equality constraint).
pub(crate) fn on_sphere(caps: &[Cap], sel: &mut Selector) {
    let caps = distinct(caps);
    let n = caps.len();
    // Nothing bounds the insertion vector: +z, insertion from above.
    sel.offer(Vector3::z());
    for c in &caps {
        sel.offer(c.axis);
        sel.offer(-c.axis);
    }
    // Antipodal pairs need every other cap (see above), so they are found
    // here rather than in the cells.
    let antipodal = -NEAR_ANTIPODAL.cos();
    for i in 0..n {
        for j in i + 1..n {
            if dot3(&coords(&caps[i].axis), &coords(&caps[j].axis)) <= antipodal
                && caps[i].pair_can_reach(&caps[j], sel.threshold())
            {
                antipodal_candidates(&caps, i, j, sel);
            }
        }
    }
    let mut pairs = HashSet::new();
    let mut triples = HashSet::new();
    for_each_leaf(&Space::Sphere, &caps, 3, sel, |relevant, sel| {
        for_each_combination(relevant, 2, &mut |p| {
            if pairs.insert([p[0], p[1]]) && caps[p[0]].pair_can_reach(&caps[p[1]], sel.threshold())
            {
                pair_candidates(&caps[p[0]], &caps[p[1]], sel);
            }
        });
        for_each_combination(relevant, 3, &mut |t| {
            if !triples.insert([t[0], t[1], t[2]]) {
                return;
            }
            let th = sel.threshold();
            let (a, b, c) = (&caps[t[0]], &caps[t[1]], &caps[t[2]]);
            if a.pair_can_reach(b, th) && a.pair_can_reach(c, th) && b.pair_can_reach(c, th) {
                let rows = [a, b, c].map(|x| cap_row(&x.axis, x.radius));
                equal_margin_points(&rows, &mut |v| sel.offer(v));
            }
        });
    });
}

/// The points of a pair of caps, not antipodal, with opposite gradients and
/// equal margins.
fn pair_candidates(ci: &Cap, cj: &Cap, sel: &mut Selector) {
    let d = angle(&ci.axis, &cj.axis);
    if d >= PI - SAME_AXIS {
        return;
    }
    if ci.radius == cj.radius {
        // Equal radii: the balanced points are the midpoints, computed
        // symmetrically so that swapping the two caps gives the same bits.
        if let Some(m) = unit(&(ci.axis + cj.axis)) {
            sel.offer(m);
            sel.offer(-m);
        }
        return;
    }
    // Between the axes: dᵢ = s, dⱼ = D − s, rᵢ − s = rⱼ − D + s.
    let s = 0.5 * (d + ci.radius - cj.radius);
    if (0.0..=d).contains(&s)
        && let Some(v) = toward(&ci.axis, &cj.axis, s)
    {
        sel.offer(v);
    }
    // Between the antipodes: v = −w with w at s′ from aᵢ towards aⱼ, so that
    // dᵢ = π − s′ and dⱼ = π − D + s′.
    let s = 0.5 * (d - ci.radius + cj.radius);
    if (0.0..=d).contains(&s)
        && let Some(v) = toward(&ci.axis, &cj.axis, s)
    {
        sel.offer(-v);
    }
}

/// Candidates on the circle of equal margin of antipodal caps `i` and `j`.
fn antipodal_candidates(caps: &[Cap], i: usize, j: usize, sel: &mut Selector) {
    let (ci, cj) = (&caps[i], &caps[j]);
    let a = ci.axis;
    // angle(v, aᵢ) = ρ, angle(v, aⱼ) = π − ρ, both margins equal t.
    let rho = 0.5 * (PI + ci.radius - cj.radius);
    let t = 0.5 * (ci.radius + cj.radius - PI);
    let on_circle = |u: &Vector3| unit(&(a * rho.cos() + u * rho.sin()));
    if let Some(v) = on_circle(&upward_perpendicular(&a)) {
        sel.offer(v);
    }
    for (k, ck) in caps.iter().enumerate() {
        if k == i || k == j {
            continue;
        }
        // The point of the circle nearest aₖ, where fₖ peaks on it.
        if let Some(u) = unit(&(ck.axis - a * ck.axis.dot(&a)))
            && let Some(v) = on_circle(&u)
        {
            sel.offer(v);
        }
        // Where fₖ crosses t on the circle: the ends of its arc.
        let rk = ck.radius - t;
        if (0.0..=PI).contains(&rk) {
            circle_crossings(&a, rho.cos(), &ck.axis, rk.cos(), &mut |v| sel.offer(v));
        }
    }
}

/// Offers the candidates of the great circle perpendicular to unit `normal`.
pub(crate) fn on_circle(caps: &[Cap], normal: &Vector3, sel: &mut Selector) {
    let project = |v: &Vector3| unit(&(v - normal * v.dot(normal)));
    // Varying caps only: one whose axis is ±normal is constant on the circle.
    let caps: Vec<Cap> = distinct(caps)
        .into_iter()
        .filter(|c| c.axis.cross(normal).norm() > SAME_AXIS)
        .collect();
    sel.offer(upward_perpendicular(normal));
    for c in &caps {
        if let Some(p) = project(&c.axis) {
            sel.offer(p);
            sel.offer(-p);
        }
    }
    let plane = plane_row(normal);
    let e1 = upward_perpendicular(normal);
    let space = Space::Circle {
        e1: coords(&e1),
        e2: coords(&normal.cross(&e1)),
    };
    let mut pairs = HashSet::new();
    for_each_leaf(&space, &caps, 2, sel, |relevant, sel| {
        for_each_combination(relevant, 2, &mut |p| {
            let (a, b) = (&caps[p[0]], &caps[p[1]]);
            // The sphere's pair bound also bounds the circle, a subset.
            if !pairs.insert([p[0], p[1]]) || !a.pair_can_reach(b, sel.threshold()) {
                return;
            }
            let rows = [
                cap_row(&a.axis, a.radius),
                cap_row(&b.axis, b.radius),
                plane,
            ];
            equal_margin_points(&rows, &mut |v| {
                if let Some(p) = project(&v) {
                    sel.offer(p);
                }
            });
        });
    });
}
