//! The one place that talks to parry3d: conversions between our nalgebra
//! types and parry's glam types (parry ≥ 0.26 moved to glam via `glamx`),
//! and thin wrappers over the parry queries the stages use: a bounding-volume
//! tree for the broad phase, convex polyhedra, distance, overlap and
//! translational shape casting.
//!
//! Keeping the conversion here means no other module names a glam type, so a
//! future parry upgrade touches one file.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector as PVector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};
use parry3d_f64::query::{self, ShapeCastOptions};
use parry3d_f64::shape::ConvexPolyhedron;

use super::{Point3, Vector3};

/// An axis-aligned box in model space, mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The smallest corner.
    pub min: Point3,
    /// The largest corner.
    pub max: Point3,
}

impl Bounds {
    /// The box of `points`; `None` for no point or a non-finite coordinate.
    pub fn of<'a>(points: impl IntoIterator<Item = &'a Point3>) -> Option<Bounds> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let b = it.fold(
            Bounds {
                min: first,
                max: first,
            },
            |b, p| Bounds {
                min: b.min.inf(p),
                max: b.max.sup(p),
            },
        );
        b.min
            .iter()
            .chain(b.max.iter())
            .all(|c| c.is_finite())
            .then_some(b)
    }

    /// The box grown by `d` on every side.
    pub fn inflated(&self, d: f64) -> Bounds {
        let e = Vector3::repeat(d);
        Bounds {
            min: self.min - e,
            max: self.max + e,
        }
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Bounds) -> Bounds {
        Bounds {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }

    /// Whether the two boxes overlap or touch.
    pub fn overlaps(&self, other: &Bounds) -> bool {
        (0..3).all(|k| self.min[k] <= other.max[k] && other.min[k] <= self.max[k])
    }

    /// The length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        (self.max - self.min).norm()
    }

    fn to_parry(self) -> Aabb {
        Aabb::new(point(&self.min), point(&self.max))
    }
}

/// A model-space point as parry's vector.
pub fn point(p: &Point3) -> PVector {
    PVector::new(p.x, p.y, p.z)
}

/// A model-space vector as parry's vector.
pub fn vector(v: &Vector3) -> PVector {
    PVector::new(v.x, v.y, v.z)
}

/// A parry vector as a model-space vector.
pub fn from_parry(v: PVector) -> Vector3 {
    Vector3::new(v.x, v.y, v.z)
}

/// A bounding-volume tree over boxes (parry's [`Bvh`], binned SAH build):
/// building it and finding every overlapping pair costs about n log n plus
/// the number of pairs, where testing every pair (the paper's method,
/// section 6.4) costs n².
pub struct BoxTree {
    bvh: Bvh,
    len: usize,
}

impl BoxTree {
    /// The tree of `boxes`; leaf `i` is `boxes[i]`.
    pub fn new(boxes: &[Bounds]) -> BoxTree {
        let bvh = Bvh::from_iter(
            BvhBuildStrategy::Binned,
            boxes.iter().enumerate().map(|(i, b)| (i, b.to_parry())),
        );
        BoxTree {
            bvh,
            len: boxes.len(),
        }
    }

    /// Every pair of leaves whose boxes overlap or touch, as `(i, j)` with
    /// `i < j`, sorted (the tree's traversal order is not an order to
    /// publish).
    pub fn overlapping_pairs(&self) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        if self.len < 2 {
            return pairs;
        }
        let mut workspace = BvhWorkspace::default();
        self.bvh
            .traverse_bvtt_single_tree::<false>(&mut workspace, &mut |i, j| {
                let (i, j) = (i as usize, j as usize);
                if i != j {
                    pairs.push((i.min(j), i.max(j)));
                }
            });
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }

    /// The leaves whose boxes overlap or touch `query`, ascending.
    pub fn overlapping(&self, query: &Bounds) -> Vec<usize> {
        let q = query.to_parry();
        let mut out: Vec<usize> = self.bvh.intersect_aabb(&q).map(|i| i as usize).collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The leaves whose boxes pass `test`, ascending. `test` must hold for
    /// every box that holds a box passing it (the tree's nodes are tested
    /// too, to skip whole branches), as overlapping a region does.
    pub fn overlapping_where(&self, test: impl Fn(&Bounds) -> bool) -> Vec<usize> {
        let mut out: Vec<usize> = self
            .bvh
            .leaves(|node| {
                let (min, max) = (node.mins(), node.maxs());
                test(&Bounds {
                    min: Point3::new(min.x, min.y, min.z),
                    max: Point3::new(max.x, max.y, max.z),
                })
            })
            .map(|i| i as usize)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// A convex polyhedron (parry's [`ConvexPolyhedron`]) in model coordinates.
pub struct Convex {
    shape: ConvexPolyhedron,
    /// Its box, for cheap rejections before a parry query.
    pub bounds: Bounds,
}

impl Convex {
    /// The convex hull of `points`; `None` when they span no volume or a
    /// coordinate is not finite (parry refuses such hulls).
    pub fn hull(points: &[Point3]) -> Option<Convex> {
        let bounds = Bounds::of(points)?;
        let pts: Vec<PVector> = points.iter().map(point).collect();
        let shape = ConvexPolyhedron::from_convex_hull(&pts)?;
        Some(Convex { shape, bounds })
    }
}

/// The distance between two convex polyhedra, 0 when they touch or overlap;
/// `None` if parry cannot answer (it can for every pair of polyhedra).
pub fn distance(a: &Convex, b: &Convex) -> Option<f64> {
    query::distance(&Pose::IDENTITY, &a.shape, &Pose::IDENTITY, &b.shape)
        .ok()
        .map(|d| d.distance)
}

/// Whether two convex polyhedra overlap or touch.
pub fn overlap(a: &Convex, b: &Convex) -> bool {
    query::intersection_test(&Pose::IDENTITY, &a.shape, &Pose::IDENTITY, &b.shape)
        .map(|r| r.intersecting)
        .unwrap_or(false)
}

/// Translational shape cast: `moving`, first displaced by `start`, travels
/// with velocity `velocity` (mm per unit time) towards `fixed`, which stays
/// put. The time of first contact in `[0, max_time]`, or `None` if they do
/// not meet. Contact at time 0 (already touching or overlapping at the
/// start) is reported as `Some(0.0)`.
pub fn cast(
    moving: &Convex,
    start: &Vector3,
    velocity: &Vector3,
    fixed: &Convex,
    max_time: f64,
) -> Option<f64> {
    let pos1 = Pose::from_translation(vector(start));
    let options = ShapeCastOptions {
        max_time_of_impact: max_time,
        target_distance: 0.0,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    query::cast_shapes(
        &pos1,
        vector(velocity),
        &moving.shape,
        &Pose::IDENTITY,
        PVector::ZERO,
        &fixed.shape,
        options,
    )
    .ok()
    .flatten()
    .map(|hit| hit.time_of_impact)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(o: Point3, s: f64) -> Convex {
        let mut pts = Vec::new();
        for dx in [0.0, s] {
            for dy in [0.0, s] {
                for dz in [0.0, s] {
                    pts.push(o + Vector3::new(dx, dy, dz));
                }
            }
        }
        Convex::hull(&pts).unwrap()
    }

    #[test]
    fn pairs_are_sorted_and_exact() {
        let b = |x: f64| Bounds {
            min: Point3::new(x, 0.0, 0.0),
            max: Point3::new(x + 1.0, 1.0, 1.0),
        };
        let tree = BoxTree::new(&[b(0.0), b(5.0), b(1.0), b(0.5)]);
        assert_eq!(tree.overlapping_pairs(), vec![(0, 2), (0, 3), (2, 3)]);
        assert!(BoxTree::new(&[b(0.0)]).overlapping_pairs().is_empty());
        assert_eq!(tree.overlapping(&b(4.5)), vec![1]);
    }

    #[test]
    fn distance_overlap_and_cast() {
        let a = cube(Point3::origin(), 1.0);
        let b = cube(Point3::new(3.0, 0.0, 0.0), 1.0);
        assert!((distance(&a, &b).unwrap() - 2.0).abs() < 1e-9);
        assert!(!overlap(&a, &b));
        let t = cast(&a, &Vector3::zeros(), &Vector3::x(), &b, 10.0).unwrap();
        assert!((t - 2.0).abs() < 1e-6, "{t}");
        assert!(cast(&a, &Vector3::zeros(), &Vector3::y(), &b, 10.0).is_none());
        assert!(Convex::hull(&[Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).is_none());
    }
}
