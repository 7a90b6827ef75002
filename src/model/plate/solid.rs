//! A validated plate's attributes: canonical orientation, planes, frame,
//! areas, thickness, volume and centroid (paper, section 2.1).

use super::{HoleLoops, Loops, PlateGeometry};
use crate::geometry::polygon::{area_moments, fit_plane, newell_normal};
use crate::geometry::{Frame, Plane, Point2, Point3, Vector3};

/// Reverses a loop's direction while keeping its first vertex first, so that
/// `bottom[0]` (and so the frame's x axis) stays where the author put it.
fn reverse(l: &mut [Point3]) {
    if l.len() > 1 {
        l[1..].reverse();
    }
}

/// Builds the plate from loops that passed every check; `normal` is the
/// unit normal from bottom to top found by the checks.
pub(super) fn build(loops: Loops, normal: Vector3) -> PlateGeometry {
    let Loops {
        mut top,
        mut bottom,
        mut holes,
    } = loops;
    // Canonical orientation: outlines counter-clockwise about the normal,
    // holes clockwise, so that every face's loops run the same way about
    // its outward normal once the bottom is read from below.
    if newell_normal(&bottom).dot(&normal) < 0.0 {
        reverse(&mut top);
        reverse(&mut bottom);
    }
    for h in &mut holes {
        if newell_normal(&h.bottom).dot(&normal) > 0.0 {
            reverse(&mut h.top);
            reverse(&mut h.bottom);
        }
    }

    let x_hint = bottom[1] - bottom[0];
    let axes = Frame::from_z_x(bottom[0], normal, x_hint)
        .or_else(|| Frame::from_z(bottom[0], normal))
        .expect("invariant: the normal is a finite unit vector");
    let (area, top_centroid) = face_area_centroid(&axes, &top, holes.iter().map(|h| &h.top[..]));
    let (_, bottom_centroid) =
        face_area_centroid(&axes, &bottom, holes.iter().map(|h| &h.bottom[..]));
    let (volume, centroid) = volume_centroid(&top, &bottom, &holes, bottom_centroid);

    PlateGeometry {
        top_plane: Plane {
            origin: top_centroid,
            normal,
        },
        bottom_plane: Plane {
            origin: bottom_centroid,
            normal: -normal,
        },
        normal,
        thickness: (top_centroid - bottom_centroid).dot(&normal),
        area,
        volume,
        centroid,
        frame: Frame {
            origin: bottom_centroid,
            ..axes
        },
        top,
        bottom,
        holes,
    }
}

/// The true area of a face (outline minus holes) and its area centroid, on
/// the face's own plane. Computed in `axes`' plane coordinates (a projection
/// along the plate normal), then corrected for the face's small tilt.
fn face_area_centroid<'a>(
    axes: &Frame,
    outline: &[Point3],
    holes: impl Iterator<Item = &'a [Point3]>,
) -> (f64, Point3) {
    let flat = |l: &[Point3]| l.iter().map(|p| axes.to_plane(p)).collect::<Vec<Point2>>();
    let mut area = 0.0;
    let mut moment = nalgebra::Vector2::zeros();
    // Moments about the plane origin, summed with each loop's sign: holes
    // run the other way, so they subtract.
    let mut add = |l: &[Point3]| {
        let f = flat(l);
        let (a, m) = area_moments(&f);
        area += a;
        moment += m + f[0].coords * a;
    };
    add(outline);
    for h in holes {
        add(h);
    }
    let c2 = Point2::from(moment / area);
    let plane = fit_plane(outline).expect("invariant: validated faces have a plane");
    // Lift the projected centroid back onto the face's plane along `z`.
    let foot = axes.from_plane(&c2);
    let cos = axes.z.dot(&plane.normal);
    let lift = (plane.origin - foot).dot(&plane.normal) / cos;
    (area.abs() / cos.abs(), foot + axes.z * lift)
}

/// Volume and volume centroid by the divergence theorem: the sum of signed
/// tetrahedra from a reference point to each triangle of the closed,
/// outward-oriented surface. Fan triangulation is exact here even for
/// non-convex faces, since the signed fan covers each face exactly once.
fn volume_centroid(
    top: &[Point3],
    bottom: &[Point3],
    holes: &[HoleLoops],
    reference: Point3,
) -> (f64, Point3) {
    let mut volume = 0.0;
    let mut moment = Vector3::zeros();
    let mut tet = |a: &Point3, b: &Point3, c: &Point3| {
        let (a, b, c) = (a - reference, b - reference, c - reference);
        let v = a.dot(&b.cross(&c)) / 6.0;
        volume += v;
        moment += (a + b + c) * (v / 4.0);
    };
    let rings =
        std::iter::once((top, bottom)).chain(holes.iter().map(|h| (&h.top[..], &h.bottom[..])));
    for (t, b) in rings {
        let n = t.len();
        for i in 1..n.saturating_sub(1) {
            // Top faces outward along the normal; bottom faces against it.
            tet(&t[0], &t[i], &t[i + 1]);
            tet(&b[0], &b[i + 1], &b[i]);
        }
        for i in 0..n {
            let j = (i + 1) % n;
            tet(&b[i], &b[j], &t[j]);
            tet(&b[i], &t[j], &t[i]);
        }
    }
    let centroid = if volume > 0.0 {
        reference + moment / volume
    } else {
        // Unreachable for validated plates; a defined value rather than NaN.
        reference
    };
    (volume, centroid)
}
