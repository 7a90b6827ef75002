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
use super::{Contact, FaceRef};
use crate::geometry::decompose::convex_hull;
use crate::geometry::{Frame, Point2, Point3, Vector3};
use crate::model::{ContactType, PlateId};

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
    let (depth, lo, hi) = crossing_extent(solids, a, b, (i, j));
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
    Some(Contact {
        a: i,
        b: j,
        kind: ContactType::Intersecting,
        male: None,
        faces: (FaceRef::Top, FaceRef::Top),
        frame: contact_frame(center, na, &zone)?,
        zone,
        area,
        center,
        normal: na,
        edge: None,
        inward: None,
        line: line.try_normalize(0.0),
        in_plane: None,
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
    let na = a.plate.normal;
    let (pa, pb) = solids.pair((i, a.plate), (j, b.plate));
    let mut points = Vec::new();
    let (mut depth, mut lo, mut hi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for p in pa {
        for q in pb {
            if !p.bounds.overlaps(&q.bounds) {
                continue;
            }
            points.clear();
            crossing_points(p, q, &mut points);
            let d = width(p, q, &points);
            if d > ON {
                depth = depth.max(d);
                for x in &points {
                    let h = na.dot(&x.coords);
                    lo = lo.min(h);
                    hi = hi.max(h);
                }
            }
        }
    }
    (depth, lo, hi)
}

/// The vertices of the convex polyhedron `p ∩ q` (with repeats).
fn crossing_points(p: &Piece, q: &Piece, out: &mut Vec<Point3>) {
    out.extend(p.points.iter().filter(|v| q.contains(v, ON)));
    out.extend(q.points.iter().filter(|v| p.contains(v, ON)));
    edges_through(p, q, out);
    edges_through(q, p, out);
}

/// Where the edges of `p` cross the planes of `q`, inside `q`.
fn edges_through(p: &Piece, q: &Piece, out: &mut Vec<Point3>) {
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
