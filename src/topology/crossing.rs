//! Crossing plates, the `intersecting` contact type (Fig. 4): two
//! non-parallel plates whose volumes overlap. The paper's contact zone is
//! then a volume (section 3.1); ours is a documented planar section of it.
//!
//! The crossing volume is computed exactly on the plates' convex prisms
//! ([`super::solid`]): the vertices of the intersection of two convex
//! polyhedra are the vertices of each inside the other and the points where
//! the edges of each cross the other's planes.

use super::classify::contact_frame;
use super::faces::Prepared;
use super::solid::{Cache, Piece};
use super::zone::{Limits, Workspace};
use super::{Contact, ContactGeometry, FaceRef};
use crate::geometry::decompose::convex_hull;
use crate::geometry::{Frame, Point2, Point3, Vector3};
use crate::model::PlateId;

/// Points within this (mm) of a plane count as on it when collecting the
/// crossing's vertices: rounding, far below any tolerance.
const ON: f64 = 1e-6;

/// The `intersecting` contact of `a` and `b`, if their volumes cross by
/// more than the distance tolerance (the depth: the smallest width of the
/// crossing volume across the plates' faces and sides).
///
/// Zone: the section of the crossing by the plane parallel to `a`'s faces
/// halfway through the crossing's extent along `a`'s normal, i.e. `a`'s
/// mid-plane when `b` passes through `a`'s whole thickness, as crossing
/// plates of a half-lap do (Fig. 15).
pub(super) fn intersecting(
    ws: &mut Workspace,
    solids: &mut Cache,
    a: &Prepared<'_>,
    b: &Prepared<'_>,
    (i, j): (PlateId, PlateId),
    lim: &Limits,
) -> Option<Contact> {
    let (na, nb) = (a.plate.normal, b.plate.normal);
    let line = na.cross(&nb);
    if line.norm() <= lim.sin_angle {
        return None;
    }
    // Not zero: its norm exceeds `sin_angle`, which is not negative.
    let unit_line = line.try_normalize(0.0)?;
    let (depth, lo, hi) = crossing_extent_in(&mut ws.crossing, solids, a, b, (i, j));
    if depth.is_nan() || depth <= lim.distance {
        return None;
    }
    let (_, pb) = solids.pair((i, a.plate), (j, b.plate));
    let h = (lo + hi) / 2.0;
    let frame = section_frame(a, h);
    ws.x.clear();
    section_of_plate(a, h, &frame, ws);
    for q in pb {
        let s = section_of_piece(q, &na, h, &frame);
        if s.len() >= 3 {
            ws.x.add_clip(s);
        }
    }
    let regions = ws.x.intersect();
    let area: f64 = regions.iter().map(|r| r.area).sum();
    if area.is_nan() || area <= lim.area {
        return None;
    }
    let piece = regions.first()?;
    let zone: Vec<Point3> = piece.outline.iter().map(|q| frame.from_plane(q)).collect();
    let center = frame.from_plane(&piece.centroid);
    let geometry = ContactGeometry::Intersecting { line: unit_line };
    Some(Contact {
        a: i,
        b: j,
        kind: geometry.kind(),
        faces: (FaceRef::Top, FaceRef::Top),
        frame: contact_frame(center, na, &zone)?,
        zone,
        area,
        center,
        normal: na,
        geometry,
    })
}

/// How deep the volumes of `a` and `b` cross, mm (the largest, over their
/// convex pieces, of the smallest width of a piece-piece crossing across
/// the plates' faces and sides; 0 when they only touch), with the extent
/// of the crossing along `a`'s normal, `(lo, hi)`. Parallel plates too:
/// the crossing of two convex prisms does not depend on their angle.
pub(super) fn crossing_extent(
    solids: &mut Cache,
    a: &Prepared<'_>,
    b: &Prepared<'_>,
    (i, j): (PlateId, PlateId),
) -> (f64, f64, f64) {
    crossing_extent_in(&mut Scratch::default(), solids, a, b, (i, j))
}

/// Buffers of the crossing test, kept across pairs ([`Workspace`]).
#[derive(Default)]
pub(super) struct Scratch {
    /// The crossing's vertices for one pair of pieces.
    points: Vec<Point3>,
    /// `p`'s points against `q`'s planes, then `q`'s against `p`'s: see
    /// [`distances`].
    dp: Vec<f64>,
    dq: Vec<f64>,
}

/// [`crossing_extent`] with the buffers of `s`.
fn crossing_extent_in(
    s: &mut Scratch,
    solids: &mut Cache,
    a: &Prepared<'_>,
    b: &Prepared<'_>,
    (i, j): (PlateId, PlateId),
) -> (f64, f64, f64) {
    let na = a.plate.normal;
    let (pa, pb) = solids.pair((i, a.plate), (j, b.plate));
    let (mut depth, mut lo, mut hi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for p in pa {
        for q in pb {
            if !p.bounds.overlaps(&q.bounds) {
                continue;
            }
            crossing_points(p, q, s);
            let d = width(p, q, &s.points);
            if d > ON {
                depth = depth.max(d);
                for x in &s.points {
                    let h = na.dot(&x.coords);
                    lo = lo.min(h);
                    hi = hi.max(h);
                }
            }
        }
    }
    (depth, lo, hi)
}

/// The signed distance of every point of `p` to every plane of `q`, one row
/// of `q.planes.len()` per point, computed as [`Piece::contains`] does.
fn distances(p: &Piece, q: &Piece, out: &mut Vec<f64>) {
    out.clear();
    for v in &p.points {
        out.extend(q.planes.iter().map(|(n, d, _)| n.dot(&v.coords) - d));
    }
}

/// Whether one plane (a column of `dist`, rows of `m`) has every point
/// beyond it by more than `2 · ON`: then no point of that piece, on its
/// vertices or its edges, is within `ON` of the other piece (a point of an
/// edge is as far beyond as the nearer end, rounding a billion times
/// smaller than the margin).
fn beyond_a_plane(dist: &[f64], m: usize) -> bool {
    (0..m).any(|k| dist.iter().skip(k).step_by(m).all(|&s| s > 2.0 * ON))
}

/// The vertices of the convex polyhedron `p ∩ q` (with repeats), into
/// `s.points`: each piece's vertices inside the other, then the points
/// where each one's edges cross the other's planes, inside it. The
/// distances of vertices to planes are computed once per pair of pieces
/// and shared by the vertex and edge tests; a piece entirely beyond a
/// plane of the other gives none of its points.
fn crossing_points(p: &Piece, q: &Piece, s: &mut Scratch) {
    s.points.clear();
    distances(p, q, &mut s.dp);
    distances(q, p, &mut s.dq);
    let (mq, mp) = (q.planes.len(), p.planes.len());
    let p_out = mq > 0 && beyond_a_plane(&s.dp, mq);
    let q_out = mp > 0 && beyond_a_plane(&s.dq, mp);
    if p_out && q_out {
        return;
    }
    if !p_out {
        inside_points(&p.points, &s.dp, mq, &mut s.points);
    }
    if !q_out {
        inside_points(&q.points, &s.dq, mp, &mut s.points);
    }
    if !p_out {
        edges_through(p, q, &s.dp, &mut s.points);
    }
    if !q_out {
        edges_through(q, p, &s.dq, &mut s.points);
    }
}

/// The `points` within `ON` of every plane, by their rows of `m` distances.
fn inside_points(points: &[Point3], dist: &[f64], m: usize, out: &mut Vec<Point3>) {
    if m == 0 {
        out.extend_from_slice(points);
        return;
    }
    for (v, row) in points.iter().zip(dist.chunks_exact(m)) {
        if row.iter().all(|&d| d <= ON) {
            out.push(*v);
        }
    }
}

/// Where the edges of `p` cross the planes of `q`, inside `q`; `dist` is
/// [`distances`]`(p, q)`.
fn edges_through(p: &Piece, q: &Piece, dist: &[f64], out: &mut Vec<Point3>) {
    let m = q.planes.len();
    for (u, w) in p.edges() {
        let (du, dw) = (&dist[u * m..(u + 1) * m], &dist[w * m..(w + 1) * m]);
        let (pu, pw) = (p.points[u], p.points[w]);
        for (&su, &sw) in du.iter().zip(dw) {
            if (su < 0.0) == (sw < 0.0) || su == sw {
                continue;
            }
            let x = pu + (pw - pu) * (su / (su - sw));
            if q.contains(&x, ON) {
                out.push(x);
            }
        }
    }
}

/// The smallest width of the point set across the faces and sides of the
/// two pieces (their inner cuts excepted): how deep the crossing is. Zero for
/// fewer than four points (no volume).
fn width(p: &Piece, q: &Piece, points: &[Point3]) -> f64 {
    if points.len() < 4 {
        return 0.0;
    }
    p.planes
        .iter()
        .chain(&q.planes)
        .filter(|(_, _, real)| *real)
        .map(|(n, _, _)| {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    let s = n.dot(&x.coords);
                    (lo.min(s), hi.max(s))
                });
            hi - lo
        })
        .fold(f64::INFINITY, f64::min)
}

/// `a`'s frame moved along its normal to the plane `normal · x = h`.
fn section_frame(a: &Prepared<'_>, h: f64) -> Frame {
    let f = a.plate.frame;
    Frame {
        origin: f.origin + f.z * (h - f.z.dot(&f.origin.coords)),
        ..f
    }
}

/// The section of plate `a` by the plane `normal · x = h` (parallel to its
/// faces): its loops interpolated between bottom and top, exact for planar
/// sides. Added to the subject.
fn section_of_plate(a: &Prepared<'_>, h: f64, frame: &Frame, ws: &mut Workspace) {
    let g = a.plate;
    let base = g.normal.dot(&g.bottom_plane.origin.coords);
    let t = if g.thickness > 0.0 {
        ((h - base) / g.thickness).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let rings =
        std::iter::once((&g.top, &g.bottom)).chain(g.holes.iter().map(|x| (&x.top, &x.bottom)));
    for (top, bottom) in rings {
        ws.x.add_subject(
            top.iter()
                .zip(bottom)
                .map(|(p, q)| frame.to_plane(&(q + (p - q) * t))),
        );
    }
}

/// The section of a convex piece by the plane `normal · x = h`, in the
/// plane coordinates of `frame`, counter-clockwise.
fn section_of_piece(q: &Piece, normal: &Vector3, h: f64, frame: &Frame) -> Vec<Point2> {
    let mut pts = Vec::new();
    for (u, w) in q.edges() {
        let (u, w) = (q.points[u], q.points[w]);
        let (su, sw) = (normal.dot(&u.coords) - h, normal.dot(&w.coords) - h);
        if su.abs() <= ON {
            pts.push(frame.to_plane(&u));
        }
        if (su < 0.0) != (sw < 0.0) && su.abs() > ON && sw.abs() > ON {
            pts.push(frame.to_plane(&(u + (w - u) * (su / (su - sw)))));
        }
    }
    convex_hull(&pts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point3;
    use crate::model::plate::{GeometryTolerance, Loops, PlateGeometry};
    use crate::topology::solid::{Rings, pieces};
    use proptest::prelude::*;

    /// The crossing's vertices as they were computed before the shared
    /// distance tables and the test against each plane (kept to compare).
    fn old_crossing_points(p: &Piece, q: &Piece, out: &mut Vec<Point3>) {
        out.extend(p.points.iter().filter(|v| q.contains(v, ON)));
        out.extend(q.points.iter().filter(|v| p.contains(v, ON)));
        old_edges_through(p, q, out);
        old_edges_through(q, p, out);
    }

    fn old_edges_through(p: &Piece, q: &Piece, out: &mut Vec<Point3>) {
        for (u, w) in p.edges() {
            let (u, w) = (p.points[u], p.points[w]);
            for (n, d, _) in &q.planes {
                let (su, sw) = (n.dot(&u.coords) - d, n.dot(&w.coords) - d);
                if (su < 0.0) == (sw < 0.0) || su == sw {
                    continue;
                }
                let x = u + (w - u) * (su / (su - sw));
                if q.contains(&x, ON) {
                    out.push(x);
                }
            }
        }
    }

    /// A plate: a star-shaped outline (convex or not, so one or several
    /// pieces) of `radii` around `center`, tilted by `tilt` about x then
    /// `turn` about z, `thickness` thick, its top scaled by `bevel` about
    /// its centre (a bevelled plate when not 1).
    fn plate(
        radii: &[f64],
        center: [f64; 3],
        (tilt, turn): (f64, f64),
        thickness: f64,
        bevel: f64,
    ) -> Option<PlateGeometry> {
        let n = radii.len();
        let frame = |x: f64, y: f64, z: f64| {
            let (y, z) = (
                y * tilt.cos() - z * tilt.sin(),
                y * tilt.sin() + z * tilt.cos(),
            );
            let (x, y) = (
                x * turn.cos() - y * turn.sin(),
                x * turn.sin() + y * turn.cos(),
            );
            Point3::new(x + center[0], y + center[1], z + center[2])
        };
        let ring = |z: f64, scale: f64| -> Vec<Point3> {
            (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    let r = radii[k] * scale;
                    frame(r * a.cos(), r * a.sin(), z)
                })
                .collect()
        };
        let loops = Loops {
            top: ring(thickness, bevel),
            bottom: ring(0.0, 1.0),
            holes: Vec::new(),
        };
        PlateGeometry::new("p", loops, &GeometryTolerance::default()).ok()
    }

    fn plate_strategy() -> impl Strategy<Value = Option<PlateGeometry>> {
        (
            prop::collection::vec(20.0f64..120.0, 3..9),
            prop::array::uniform3(-60.0f64..60.0),
            (-1.6f64..1.6, -3.2f64..3.2),
            2.0f64..40.0,
            prop_oneof![Just(1.0), 0.8f64..1.2],
        )
            .prop_map(|(radii, c, angles, t, bevel)| plate(&radii, c, angles, t, bevel))
    }

    proptest! {
        #![proptest_config(crate::proptest_support::config(256))]
        /// The crossing's vertices are the old function's, in the same
        /// order, bit for bit, for every pair of pieces of two random plates.
        #[test]
        fn crossing_points_are_the_old_ones(a in plate_strategy(), b in plate_strategy()) {
            let (Some(a), Some(b)) = (a, b) else { return Ok(()) };
            let (pa, pb) = (pieces(&a, &Rings::of(&a)), pieces(&b, &Rings::of(&b)));
            let mut s = Scratch::default();
            for p in &pa {
                for q in &pb {
                    let mut old = Vec::new();
                    old_crossing_points(p, q, &mut old);
                    crossing_points(p, q, &mut s);
                    prop_assert_eq!(&s.points, &old);
                    crossing_points(q, p, &mut s);
                    old.clear();
                    old_crossing_points(q, p, &mut old);
                    prop_assert_eq!(&s.points, &old);
                }
            }
        }
    }

    /// Two plates far apart, and two crossing at right angles: the first
    /// gives no point, the second the eight corners of their common box.
    #[test]
    fn crossing_points_of_apart_and_crossing_plates() {
        let square = [50.0f64 * std::f64::consts::SQRT_2; 4];
        let flat = plate(&square, [0.0, 0.0, 0.0], (0.0, 0.0), 10.0, 1.0).unwrap();
        let far = plate(&square, [500.0, 0.0, 0.0], (0.0, 0.0), 10.0, 1.0).unwrap();
        let upright = plate(
            &square,
            [0.0, 0.0, -40.0],
            (std::f64::consts::FRAC_PI_2, 0.0),
            10.0,
            1.0,
        )
        .unwrap();
        let one = |g: &PlateGeometry| pieces(g, &Rings::of(g)).remove(0);
        let mut s = Scratch::default();
        crossing_points(&one(&flat), &one(&far), &mut s);
        assert!(s.points.is_empty());
        crossing_points(&one(&flat), &one(&upright), &mut s);
        let mut old = Vec::new();
        old_crossing_points(&one(&flat), &one(&upright), &mut old);
        assert_eq!(s.points, old);
        assert!(width(&one(&flat), &one(&upright), &s.points) > 5.0);
    }
}
