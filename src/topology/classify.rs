//! Contact types of face contacts (Fig. 4), decided as in the tree of
//! Fig. 9 from which faces touch: top or bottom against top or bottom is
//! `face_to_face`; a side on a top or bottom is `side_to_face`, or
//! `edgewise` when the zone runs along the face plate's edge (a box corner:
//! section 3.1, "edgewise connections are a particular type of side-to-face
//! connections with the contact zone being on the plate edge"); side
//! against side is `side_to_side`, in plane or not. And the contact frame
//! of Fig. 10.

use super::faces::{Prepared, visit_loops};
use super::zone::{FaceOverlap, Limits};
use super::{Contact, ContactGeometry, FaceRef};
use crate::geometry::intersect::point_segment_distance;
use crate::geometry::{Frame, Point2, Point3, Vector3};
use crate::model::PlateId;

/// Two plates meeting side to side at a dihedral angle of at least this
/// (radians, 150°) are "in plane" (the wood library's type 12), below it
/// "out of plane" (type 11). The joinery meaning, not exact coplanarity:
/// shells of nearly coplanar plates (the IBOIS `inplane` datasets kink by
/// 6.6° to 25° between neighbours) take in-plane joints, box corners and
/// polyhedra (90°, the icosahedron's 138°) out-of-plane ones. 150° is wood's
/// default (`FACE_TO_FACE_SIDE_TO_SIDE_JOINTS_DIHEDRAL_ANGLE`), and falls
/// in the gap between the two families in every dataset (the in-plane pairs
/// meet at 154.8° or more, the out-of-plane ones at 138.2° or less).
pub const IN_PLANE_DIHEDRAL: f64 = 150.0 * std::f64::consts::PI / 180.0;

/// The dihedral angle between two plates meeting side to side: the angle
/// between the directions, each in its plate's plane and perpendicular to the
/// shared edge, from the edge into each plate (π for coplanar neighbours,
/// π/2 at a box corner). `normal_*` are the plate normals, `side_*` the
/// outward normals of the sides in contact.
fn dihedral(normal_a: Vector3, side_a: Vector3, normal_b: Vector3, side_b: Vector3) -> f64 {
    let into = |n: Vector3, s: Vector3| (n * n.dot(&s) - s).try_normalize(0.0);
    match (into(normal_a, side_a), into(normal_b, side_b)) {
        (Some(u), Some(v)) => u.dot(&v).clamp(-1.0, 1.0).acos(),
        // A side in its own plate's plane cannot happen for a valid plate;
        // call it a corner rather than guess coplanarity.
        _ => std::f64::consts::FRAC_PI_2,
    }
}

/// The contact of a face overlap between plates `a` (index `i`) and `b`
/// (index `j`).
pub(super) fn face_contact(
    a: &Prepared<'_>,
    b: &Prepared<'_>,
    (i, j): (PlateId, PlateId),
    found: &FaceOverlap,
    lim: &Limits,
) -> Option<Contact> {
    let (f, g) = (&a.faces[found.fi], &b.faces[found.gi]);
    let piece = found.regions.first()?;
    let zone: Vec<Point3> = piece
        .outline
        .iter()
        .map(|q| found.frame.from_plane(q))
        .collect();
    let center = found.frame.from_plane(&piece.centroid);
    let normal = f.normal;
    let geometry = match (f.which.is_face(), g.which.is_face()) {
        (true, true) => ContactGeometry::FaceToFace,
        (false, false) => ContactGeometry::SideToSide {
            edge: side_edge(a, f.which, &normal),
            in_plane: dihedral(a.plate.normal, f.normal, b.plate.normal, g.normal)
                >= IN_PLANE_DIHEDRAL,
        },
        (false, true) => side_on_face(found, i, a, b, found.gi, lim),
        (true, false) => side_on_face(found, j, b, a, found.fi, lim),
    };
    Some(Contact {
        a: i,
        b: j,
        kind: geometry.kind(),
        faces: (f.which, g.which),
        frame: contact_frame(center, normal, &zone)?,
        zone,
        area: found.area,
        center,
        normal,
        geometry,
    })
}

/// `side_to_face` or `edgewise`: plate `tenon` (index `male`) puts a side on
/// face `face` of plate `host`.
fn side_on_face(
    found: &FaceOverlap,
    male: PlateId,
    tenon: &Prepared<'_>,
    host: &Prepared<'_>,
    face: usize,
    lim: &Limits,
) -> ContactGeometry {
    let face = &host.faces[face];
    let on_edge = edge_on_outline(found, tenon.plate.normal, host, face.which, lim);
    // The face plate's loops run counter-clockwise about the face's outward
    // normal, so its material lies to the left of `edge`.
    match on_edge.and_then(|edge| Some((edge, face.normal.cross(&edge).try_normalize(0.0)?))) {
        Some((edge, inward)) => ContactGeometry::Edgewise { male, edge, inward },
        None => ContactGeometry::SideToFace { male },
    }
}

/// The direction of the face plate's edge that the zone runs along, if it
/// does: a zone edge longer than the distance tolerance, perpendicular to
/// the tenon plate's normal (so along the tenon plate's face, not across its
/// thickness, which would be a tenon reaching the face plate's end), lying
/// within the distance tolerance of an edge of the face's loops (outline or
/// hole). The longest such zone edge decides.
fn edge_on_outline(
    found: &FaceOverlap,
    tenon_normal: Vector3,
    host: &Prepared<'_>,
    face: FaceRef,
    lim: &Limits,
) -> Option<Vector3> {
    let frame = &found.frame;
    let mut edges: Vec<(Point2, Point2, Vector3)> = Vec::new();
    visit_loops(host.plate, face, |l| {
        let pts: Vec<Point3> = l.collect();
        let n = pts.len();
        for k in 0..n {
            let (p, q) = (pts[k], pts[(k + 1) % n]);
            if let Some(dir) = (q - p).try_normalize(0.0) {
                edges.push((frame.to_plane(&p), frame.to_plane(&q), dir));
            }
        }
    });
    let outline = &found.regions.first()?.outline;
    let n = outline.len();
    let mut best: Option<(f64, Vector3)> = None;
    for k in 0..n {
        let (z0, z1) = (outline[k], outline[(k + 1) % n]);
        let len = (z1 - z0).norm();
        if len <= lim.distance {
            continue;
        }
        let u = (z1 - z0) / len;
        let e = frame.x * u.x + frame.y * u.y;
        if e.dot(&tenon_normal).abs() > lim.sin_angle {
            continue;
        }
        let mid = Point2::from((z0.coords + z1.coords) / 2.0);
        let on = edges.iter().find(|(p, q, _)| {
            point_segment_distance(&mid, p, q) <= lim.distance
                && line_distance(&z0, p, q) <= lim.distance
                && line_distance(&z1, p, q) <= lim.distance
        });
        if let Some(&(_, _, dir)) = on
            && best.is_none_or(|(l, _)| len > l)
        {
            best = Some((len, dir));
        }
    }
    best.map(|(_, dir)| dir)
}

/// Distance from `x` to the line through `p` and `q` (to `p` if they
/// coincide).
fn line_distance(x: &Point2, p: &Point2, q: &Point2) -> f64 {
    let d = q - p;
    let len = d.norm();
    if len == 0.0 {
        return (x - p).norm();
    }
    let w = x - p;
    (d.x * w.y - d.y * w.x).abs() / len
}

/// The shared edge line of a `side_to_side` contact: along `a`'s side, in
/// `a`'s face plane (so `normal_a × side normal`), oriented as `a`'s loop
/// runs along that side.
fn side_edge(a: &Prepared<'_>, side: FaceRef, side_normal: &Vector3) -> Vector3 {
    let g = a.plate;
    let along = match side {
        FaceRef::Side(i) => g.top.get((i + 1) % g.top.len().max(1)).zip(g.top.get(i)),
        FaceRef::HoleSide { hole, side } => g.holes.get(hole).and_then(|h| {
            h.top
                .get((side + 1) % h.top.len().max(1))
                .zip(h.top.get(side))
        }),
        _ => None,
    }
    .map(|(q, p)| q - p)
    .unwrap_or_else(Vector3::zeros);
    let e = g.normal.cross(side_normal);
    let e = e
        .try_normalize(0.0)
        .or_else(|| along.try_normalize(0.0))
        .unwrap_or_else(Vector3::x);
    if e.dot(&along) < 0.0 { -e } else { e }
}

/// The contact frame (Fig. 10): origin `center`, `z` = `normal`, `x` along
/// the zone's longest edge (the first of equal ones), as the zone runs.
pub(super) fn contact_frame(center: Point3, normal: Vector3, zone: &[Point3]) -> Option<Frame> {
    let n = zone.len();
    let longest = (0..n)
        .map(|k| zone[(k + 1) % n] - zone[k])
        .fold(Vector3::zeros(), |best, d| {
            if d.norm() > best.norm() { d } else { best }
        });
    Frame::from_z_x(center, normal, longest).or_else(|| Frame::from_z(center, normal))
}
