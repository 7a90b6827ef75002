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
    let v = unit(v)?;
    let clearance = clearance(tol);
    let element = pieces.element(moving, clearance)?;
    let boxes: Vec<Option<Bounds>> = fixed
        .iter()
        .map(|&(id, g)| pieces.bounds_of(id, g))
        .collect();
    let scene = boxes.iter().flatten().fold(element, |a, b| a.union(b));
    let sweep = Sweep::new(element, scene, v)?;
    // Only the plates near the path are cut into convex pieces: the others
    // cannot be met, and building hulls is the costly part.
    let near: Vec<(usize, usize, &PlateGeometry)> = (0..fixed.len())
        .filter(|&k| boxes[k].is_some_and(|b| b.overlaps(&sweep.path)))
        .map(|k| (k, fixed[k].0, fixed[k].1))
        .collect();
    pieces.first_met(moving, &near, &sweep, clearance)
}

/// `v` as a unit vector; `None` for a zero or non-finite one.
fn unit(v: Vector3) -> Option<Vector3> {
    v.try_normalize(0.0)
        .filter(|v| v.iter().all(|c| c.is_finite()))
}

/// The clearance the moving plates are shrunk by (see [`first_obstruction`]).
fn clearance(tol: &Tolerance) -> f64 {
    let distance = if tol.distance.is_finite() && tol.distance > 0.0 {
        tol.distance
    } else {
        0.0
    };
    distance + super::NOISE * 10.0
}

/// The moving element's way in: from `start` (far enough that every
/// moving piece starts clear of the whole scene) to its place.
struct Sweep {
    /// The direction of travel (unit).
    v: Vector3,
    /// How far it travels.
    far: f64,
    /// Where it starts, relative to its place: `−v · far`.
    start: Vector3,
    /// The element's box, in place.
    element: Bounds,
    /// The box the element's box sweeps.
    path: Bounds,
}

impl Sweep {
    fn new(element: Bounds, scene: Bounds, v: Vector3) -> Option<Sweep> {
        let far = scene.diagonal() + 1.0;
        if !far.is_finite() {
            return None;
        }
        let start = -v * far;
        let path = element.union(&Bounds {
            min: element.min + start,
            max: element.max + start,
        });
        Some(Sweep {
            v,
            far,
            start,
            element,
            path,
        })
    }

    /// Whether `b` may meet the element on its way: `b` overlaps the path's
    /// box and the element's box sweeps through `b`, give or take a
    /// millionth of the way (so that no plate the shape cast could meet is
    /// left out; one more is harmless, the cast decides).
    fn may_meet(&self, b: &Bounds) -> bool {
        if !b.overlaps(&self.path) {
            return false;
        }
        let margin = 1e-6 * (1.0 + self.far);
        // The element is at `element + λ·start` for λ in [0, 1].
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for k in 0..3 {
            let below = b.min[k] - self.element.max[k] - margin;
            let above = b.max[k] - self.element.min[k] + margin;
            let s = self.start[k];
            if s.abs() <= f64::MIN_POSITIVE {
                if below > 0.0 || above < 0.0 {
                    return false;
                }
                continue;
            }
            let (a, z) = if s > 0.0 {
                (below / s, above / s)
            } else {
                (above / s, below / s)
            };
            lo = lo.max(a);
            hi = hi.min(z);
            // Not `lo > hi` alone: a NaN bound keeps the plate in.
            if lo > hi {
                return false;
            }
        }
        true
    }
}

impl Pieces {
    /// Each moving plate's pieces, shrunk by `clearance`, computed once;
    /// the box of them all (`None`: no sound moving plate).
    fn element(&mut self, moving: &[(usize, &PlateGeometry)], clearance: f64) -> Option<Bounds> {
        // Degenerate plates (see `detect`) are skipped, as there.
        for &(id, g) in moving {
            self.moving.entry(id).or_insert_with(|| {
                is_sound(g).then(|| {
                    let d = clearance.min(g.thickness / 4.0);
                    let rings = solid::shrunk(g, d).unwrap_or_else(|| Rings::of(g));
                    solid::convex(&solid::pieces(g, &rings))
                })
            });
        }
        moving
            .iter()
            .filter_map(|(id, _)| self.moving.get(id)?.as_ref())
            .flatten()
            .map(|c| c.bounds)
            .reduce(|a, b| a.union(&b))
    }

    /// A plate in place's bounding box, computed once.
    fn bounds_of(&mut self, id: usize, g: &PlateGeometry) -> Option<Bounds> {
        *self
            .bounds
            .entry(id)
            .or_insert_with(|| Bounds::of(g.top.iter().chain(&g.bottom)))
    }

    /// The first of the `near` plates in place, given as (index, id,
    /// geometry) in ascending index, that the moving plates (whose pieces
    /// [`Pieces::element`] made) meet along `sweep`: its index.
    fn first_met(
        &mut self,
        moving: &[(usize, &PlateGeometry)],
        near: &[(usize, usize, &PlateGeometry)],
        sweep: &Sweep,
        clearance: f64,
    ) -> Option<usize> {
        for &(_, id, g) in near {
            self.fixed.entry(id).or_insert_with(|| {
                is_sound(g).then(|| {
                    let p: Vec<Piece> = solid::pieces(g, &Rings::of(g));
                    solid::convex(&p)
                })
            });
        }
        let moving: Vec<&Convex> = moving
            .iter()
            .filter_map(|(id, _)| self.moving.get(id)?.as_ref())
            .flatten()
            .collect();
        let fixed: Vec<(usize, &Convex)> = near
            .iter()
            .filter_map(|&(k, id, _)| self.fixed.get(&id)?.as_ref().map(|p| (k, p)))
            .flat_map(|(k, p)| p.iter().map(move |c| (k, c)))
            .collect();
        let (v, far, start) = (sweep.v, sweep.far, sweep.start);
        // Plates the element crosses where it ends up are not obstacles.
        // A large element (a whole module) is looked up in a tree of its
        // pieces: testing every moving piece against every fixed one took
        // time growing with the square of the plates.
        let crossed: Vec<bool> = {
            let mut c = vec![false; fixed.iter().map(|(k, _)| k + 1).max().unwrap_or(0)];
            let meets =
                |m: &Convex, f: &Convex| m.bounds.overlaps(&f.bounds) && bridge::overlap(m, f);
            if moving.len() <= 8 {
                for (k, f) in &fixed {
                    if moving.iter().any(|m| meets(m, f)) {
                        c[*k] = true;
                    }
                }
            } else {
                let tree = BoxTree::new(&moving.iter().map(|m| m.bounds).collect::<Vec<Bounds>>());
                for (k, f) in &fixed {
                    if !c[*k]
                        && tree
                            .overlapping(&f.bounds)
                            .into_iter()
                            .any(|i| meets(moving[i], f))
                    {
                        c[*k] = true;
                    }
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
}

/// The plates of one solve's steps, indexed once for every obstruction
/// query of the solve: their boxes in a bounding-volume tree, the union of
/// the boxes of any range of them, and (in [`Pieces`]) their convex pieces,
/// each computed once. A step asks about a range of them (its fixed group,
/// a range of the assembly's `placed` list), at a cost growing with the
/// plates near its path, not with the plates placed: rebuilding the boxes
/// of the fixed group at every step took time growing with the square of
/// the plates (15,842 plates, 13 s).
pub struct Obstacles<'a> {
    /// Per position: the plate's id and geometry (`None`: no geometry).
    entries: Vec<Option<(usize, &'a PlateGeometry)>>,
    /// Per position: the plate's box (`None`: none, never met).
    boxes: Vec<Option<Bounds>>,
    /// The tree of the boxes there are; leaf `i` is position `leaves[i]`.
    tree: BoxTree,
    leaves: Vec<usize>,
    /// The boxes' unions, a segment tree: node `i` unites `2i` and `2i + 1`,
    /// position `p` is node `len + p`.
    unions: Vec<Option<Bounds>>,
    pieces: Pieces,
}

impl<'a> Obstacles<'a> {
    /// The index of `entries`: per position, the plate's id and geometry.
    pub fn new(entries: Vec<Option<(usize, &'a PlateGeometry)>>) -> Obstacles<'a> {
        let mut pieces = Pieces::default();
        let boxes: Vec<Option<Bounds>> = entries
            .iter()
            .map(|e| e.and_then(|(id, g)| pieces.bounds_of(id, g)))
            .collect();
        let leaves: Vec<usize> = (0..boxes.len()).filter(|&p| boxes[p].is_some()).collect();
        let tree = BoxTree::new(
            &leaves
                .iter()
                .filter_map(|&p| boxes[p])
                .collect::<Vec<Bounds>>(),
        );
        let n = boxes.len();
        let mut unions = vec![None; 2 * n];
        unions[n..].copy_from_slice(&boxes);
        for i in (1..n).rev() {
            unions[i] = either(unions[2 * i], unions[2 * i + 1]);
        }
        Obstacles {
            entries,
            boxes,
            tree,
            leaves,
            unions,
            pieces,
        }
    }

    /// The union of the boxes of positions `range`.
    fn union(&self, range: std::ops::Range<usize>) -> Option<Bounds> {
        let n = self.boxes.len();
        let (mut l, mut r) = (range.start.min(n) + n, range.end.min(n) + n);
        let mut out = None;
        while l < r {
            if l % 2 == 1 {
                out = either(out, self.unions[l]);
                l += 1;
            }
            if r % 2 == 1 {
                r -= 1;
                out = either(out, self.unions[r]);
            }
            l /= 2;
            r /= 2;
        }
        out
    }

    /// [`first_obstruction`] of the `moving` plates (ids and geometry)
    /// into the plates at positions `fixed`: the obstacle's index in that
    /// range (its position less `fixed.start`).
    pub fn first_obstruction(
        &mut self,
        moving: &[(usize, &PlateGeometry)],
        fixed: std::ops::Range<usize>,
        v: Vector3,
        tol: &Tolerance,
    ) -> Option<usize> {
        let v = unit(v)?;
        let clearance = clearance(tol);
        let element = self.pieces.element(moving, clearance)?;
        let scene = self
            .union(fixed.clone())
            .map_or(element, |b| element.union(&b));
        let sweep = Sweep::new(element, scene, v)?;
        let mut near: Vec<(usize, usize, &PlateGeometry)> = self
            .tree
            .overlapping_where(|b| sweep.may_meet(b))
            .into_iter()
            .map(|leaf| self.leaves[leaf])
            .filter(|p| fixed.contains(p))
            .filter_map(|p| self.entries[p].map(|(id, g)| (p - fixed.start, id, g)))
            .collect();
        near.sort_unstable_by_key(|&(k, _, _)| k);
        self.pieces.first_met(moving, &near, &sweep, clearance)
    }
}

/// The union of two optional boxes.
fn either(a: Option<Bounds>, b: Option<Bounds>) -> Option<Bounds> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.union(&b)),
        (a, None) => a,
        (None, b) => b,
    }
}
