//! Segment intersection in the plane, and the test that a set of loops
//! (an outline and its holes) is made of simple, pairwise disjoint loops.

use super::Point2;

/// An edge of one of several loops: `edge` joins vertex `edge` to vertex
/// `edge + 1` (cyclically) of loop `ring`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct RingEdge {
    /// Index of the loop.
    pub ring: usize,
    /// Index of the edge's first vertex in that loop.
    pub edge: usize,
}

/// Distance from `p` to the segment `ab`.
pub fn point_segment_distance(p: &Point2, a: &Point2, b: &Point2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// Distance from `p` to the nearest edge of the closed `ring`; infinite
/// for an empty ring. The one point-to-ring distance of the crate.
pub fn point_ring_distance(p: &Point2, ring: &[Point2]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| point_segment_distance(p, &ring[i], &ring[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Twice the signed area of the triangle `abc` (positive if counter-clockwise).
fn orient(a: &Point2, b: &Point2, c: &Point2) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// Distance between the segments `ab` and `cd`: zero if they cross.
pub fn segment_distance(a: &Point2, b: &Point2, c: &Point2, d: &Point2) -> f64 {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// The first pair of edges found that come within `touch` of each other,
/// among all edges of all `rings`, other than two consecutive edges of one
/// loop meeting only at their shared vertex. A consecutive pair that folds
/// back onto itself (a spike) counts as touching. `None` means every loop is
/// simple and no two loops touch.
///
/// A sweep along x over the edges' bounding boxes: O(n log n) for ordinary
/// outlines, degrading towards O(n²) only when very many edges overlap in x
/// at once (long comb-like outlines).
pub fn first_contact(rings: &[&[Point2]], touch: f64) -> Option<(RingEdge, RingEdge)> {
    struct Item {
        min: Point2,
        max: Point2,
        id: RingEdge,
    }
    let seg = |id: RingEdge| {
        let r = rings[id.ring];
        (r[id.edge], r[(id.edge + 1) % r.len()])
    };
    let mut items: Vec<Item> = Vec::with_capacity(rings.iter().map(|r| r.len()).sum());
    for (ring, r) in rings.iter().enumerate() {
        for edge in 0..r.len() {
            let id = RingEdge { ring, edge };
            let (a, b) = seg(id);
            items.push(Item {
                min: Point2::new(a.x.min(b.x), a.y.min(b.y)),
                max: Point2::new(a.x.max(b.x), a.y.max(b.y)),
                id,
            });
        }
    }
    // The ids are distinct: the order is total, and an unstable sort gives
    // the stable one's.
    items.sort_unstable_by(|p, q| p.min.x.total_cmp(&q.min.x).then(p.id.cmp(&q.id)));
    let mut active: Vec<usize> = Vec::new();
    for (k, item) in items.iter().enumerate() {
        // One pass: the edges the sweep has passed leave the active list
        // (kept in order), the others are tested in it.
        let mut kept = 0;
        for a in 0..active.len() {
            let j = active[a];
            let other = &items[j];
            // Passed, or not comparable (NaN): dropped, as before.
            if (other.max.x + touch)
                .partial_cmp(&item.min.x)
                .is_none_or(|o| o.is_lt())
            {
                continue;
            }
            active[kept] = j;
            kept += 1;
            if other.max.y + touch < item.min.y || item.max.y + touch < other.min.y {
                continue;
            }
            let (first, second) = if other.id < item.id {
                (other.id, item.id)
            } else {
                (item.id, other.id)
            };
            if touches(rings, first, second, touch) {
                return Some((first, second));
            }
        }
        active.truncate(kept);
        active.push(k);
    }
    None
}

/// Whether two distinct edges touch (`e` before `f`, as [`first_contact`]
/// tests them), treating consecutive edges of a loop
/// specially (they always share a vertex).
pub(crate) fn touches(rings: &[&[Point2]], e: RingEdge, f: RingEdge, touch: f64) -> bool {
    let r = rings[e.ring];
    let n = r.len();
    let (a, b) = (r[e.edge], r[(e.edge + 1) % n]);
    let g = rings[f.ring];
    let (c, d) = (g[f.edge], g[(f.edge + 1) % g.len()]);
    if e.ring == f.ring && n >= 2 {
        let next = |i: usize| (i + 1) % n;
        let consecutive = next(e.edge) == f.edge || next(f.edge) == e.edge;
        if consecutive {
            // A triangle's edges are all consecutive: nothing else can cross.
            // Otherwise the far vertex of one edge on the other is a spike.
            return if next(e.edge) == f.edge {
                point_segment_distance(&a, &c, &d) <= touch
                    || point_segment_distance(&d, &a, &b) <= touch
            } else {
                point_segment_distance(&c, &a, &b) <= touch
                    || point_segment_distance(&b, &c, &d) <= touch
            };
        }
    }
    segment_distance(&a, &b, &c, &d) <= touch
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(c: &[(f64, f64)]) -> Vec<Point2> {
        c.iter().map(|&(x, y)| Point2::new(x, y)).collect()
    }

    #[test]
    fn crossing_and_disjoint_segments() {
        let p = pts(&[(0.0, 0.0), (2.0, 2.0), (0.0, 2.0), (2.0, 0.0)]);
        assert_eq!(segment_distance(&p[0], &p[1], &p[2], &p[3]), 0.0);
        let q = pts(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]);
        assert!((segment_distance(&q[0], &q[1], &q[2], &q[3]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_square_with_an_inner_hole_is_simple() {
        let outer = pts(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let hole = pts(&[(2.0, 2.0), (2.0, 4.0), (4.0, 4.0), (4.0, 2.0)]);
        assert_eq!(first_contact(&[&outer, &hole], 1e-9), None);
        let tri = pts(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]);
        assert_eq!(first_contact(&[&tri], 1e-9), None);
    }

    #[test]
    fn bowtie_spike_and_crossing_hole_are_found() {
        let bowtie = pts(&[(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)]);
        let (e, f) = first_contact(&[&bowtie], 1e-9).unwrap();
        assert_eq!((e.edge, f.edge), (0, 2));
        let spike = pts(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (4.0, 2.0), (0.0, 4.0)]);
        assert!(first_contact(&[&spike], 1e-9).is_some());
        let outer = pts(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let hole = pts(&[(8.0, 2.0), (8.0, 4.0), (12.0, 4.0), (12.0, 2.0)]);
        let (e, f) = first_contact(&[&outer, &hole], 1e-9).unwrap();
        assert_eq!((e.ring, f.ring), (0, 1));
    }
}
