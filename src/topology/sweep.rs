//! Insertion paths: which placed plate a moving plate or module would pass
//! through on its way in (paper, Fig. 6: joints that are not compatible with
//! the sequence lead to blocking situations).

use super::faces::is_sound;
use super::solid::{self, Piece, Rings};
use crate::geometry::Vector3;
use crate::geometry::bridge::{self, Bounds, BoxTree, Convex};
use crate::model::Tolerance;
use crate::model::plate::PlateGeometry;

/// The first placed plate that the moving element would pass through when it
/// travels along `v` from far outside to its final place (so it occupies
/// final − t·v for t > 0), other than by touching in its contact zones. Uses
/// parry shape casting (translational). Returns the obstacle's index in
/// `fixed`; "first" is in the order of travel (the obstacle met first when
/// coming from far away), ties to the lower index.
///
/// Touching is told from passing through by shrinking the moving plates by
/// `tolerance.distance` on every face and side (at most a quarter of their
/// thickness) before casting them: a plate that slides along a face it will
/// rest on keeps that clearance and meets nothing. Fixed plates that the
/// element already crosses in its final place (`intersecting` contacts) are
/// not obstacles: their passage is the contact's insertion constraint, a
/// single direction along the crossing line, and the assembly stage's
/// business. `None` for a zero or non-finite `v` and for no moving plate.
pub fn first_obstruction(
    moving: &[&PlateGeometry],
    fixed: &[&PlateGeometry],
    v: Vector3,
    tol: &Tolerance,
) -> Option<usize> {
    let moving: Vec<(usize, &PlateGeometry)> = moving.iter().copied().enumerate().collect();
    let fixed: Vec<(usize, &PlateGeometry)> = fixed.iter().copied().enumerate().collect();
    first_obstruction_cached(&moving, &fixed, v, tol, &mut Pieces::default())
}

/// The convex pieces of plates, computed once per plate (`first_obstruction`
/// builds them at every call): for a caller that asks about the same
/// plates many times, as the assembly planner does. Keys are the caller's
/// plate ids; one cache serves one set of plates and one tolerance.
///
/// Each plate's soundness and bounding box are kept too: checking a plate's
/// faces at every call, as the pieces' callers once did, took a quarter of
/// the planner's time on the 143-plate hexshell. `None`: a degenerate plate
/// (see `detect`), never met.
#[derive(Default)]
pub struct Pieces {
    /// Plates in place: their pieces as they are.
    fixed: std::collections::HashMap<usize, Option<Vec<Convex>>>,
    /// Moving plates: their pieces shrunk by the clearance.
    moving: std::collections::HashMap<usize, Option<Vec<Convex>>>,
    /// Plates in place: their bounding boxes.
    bounds: std::collections::HashMap<usize, Option<Bounds>>,
}

/// [`first_obstruction`] for plates given with ids, their pieces taken from
/// (and added to) `pieces`. Returns the obstacle's index in `fixed`.
pub fn first_obstruction_cached(
    moving: &[(usize, &PlateGeometry)],
    fixed: &[(usize, &PlateGeometry)],
    v: Vector3,
    tol: &Tolerance,
    pieces: &mut Pieces,
) -> Option<usize> {
    let v = v
        .try_normalize(0.0)
        .filter(|v| v.iter().all(|c| c.is_finite()))?;
    let clearance = if tol.distance.is_finite() && tol.distance > 0.0 {
        tol.distance
    } else {
        0.0
    } + super::NOISE * 10.0;
    // Degenerate plates (see `detect`) are skipped, as there.
    for &(id, g) in moving {
        pieces.moving.entry(id).or_insert_with(|| {
            is_sound(g).then(|| {
                let d = clearance.min(g.thickness / 4.0);
                let rings = solid::shrunk(g, d).unwrap_or_else(|| Rings::of(g));
                solid::convex(&solid::pieces(g, &rings))
            })
        });
    }
    let moving: Vec<&Convex> = moving
        .iter()
        .filter_map(|(id, _)| pieces.moving.get(id)?.as_ref())
        .flatten()
        .collect();
    let element = moving.iter().map(|c| c.bounds).reduce(|a, b| a.union(&b))?;
    let boxes: Vec<Option<Bounds>> = fixed
        .iter()
        .map(|&(id, g)| {
            *pieces
                .bounds
                .entry(id)
                .or_insert_with(|| Bounds::of(g.top.iter().chain(&g.bottom)))
        })
        .collect();
    let scene = boxes.iter().flatten().fold(element, |a, b| a.union(b));
    // Far enough that every moving piece starts clear of the whole scene.
    let far = scene.diagonal() + 1.0;
    if !far.is_finite() {
        return None;
    }
    let start = -v * far;
    let path = element.union(&Bounds {
        min: element.min + start,
        max: element.max + start,
    });
    // Only the plates near the path are cut into convex pieces: the others
    // cannot be met, and building hulls is the costly part.
    let near: Vec<usize> = (0..fixed.len())
        .filter(|&k| boxes[k].is_some_and(|b| b.overlaps(&path)))
        .collect();
    for &k in &near {
        let (id, g) = fixed[k];
        pieces.fixed.entry(id).or_insert_with(|| {
            is_sound(g).then(|| {
                let p: Vec<Piece> = solid::pieces(g, &Rings::of(g));
                solid::convex(&p)
            })
        });
    }
    let fixed: Vec<(usize, &Convex)> = near
        .iter()
        .filter_map(|&k| pieces.fixed.get(&fixed[k].0)?.as_ref().map(|p| (k, p)))
        .flat_map(|(k, p)| p.iter().map(move |c| (k, c)))
        .collect();
    // Plates the element crosses where it ends up are not obstacles.
    let crossed: Vec<bool> = {
        let mut c = vec![false; fixed.iter().map(|(k, _)| k + 1).max().unwrap_or(0)];
        for (k, f) in &fixed {
            if moving
                .iter()
                .any(|m| m.bounds.overlaps(&f.bounds) && bridge::overlap(m, f))
            {
                c[*k] = true;
            }
        }
        c
    };
    let tree = BoxTree::new(&fixed.iter().map(|(_, c)| c.bounds).collect::<Vec<Bounds>>());
    let mut first: Option<(f64, usize)> = None;
    for m in &moving {
        let swept = m.bounds.union(&Bounds {
            min: m.bounds.min + start,
            max: m.bounds.max + start,
        });
        for leaf in tree.overlapping(&swept) {
            let (k, f) = &fixed[leaf];
            if crossed[*k] {
                continue;
            }
            // Meeting it only at the very end is touching in place.
            let Some(t) = bridge::cast(m, &start, &v, f, far) else {
                continue;
            };
            if t < far - clearance / 2.0 {
                let better = first.is_none_or(|(bt, bk)| t < bt || (t == bt && *k < bk));
                if better {
                    first = Some((t, *k));
                }
            }
        }
    }
    first.map(|(_, k)| k)
}
