//! Construction helpers shared by the joints: lines and planes of a plate,
//! their intersections, and the layout of a pattern along a contact edge.

use crate::geometry::{Plane, Point3, Vector3};
use crate::model::PlateGeometry;

/// The point where the line through `p` along `d` meets `plane`; `None` when
/// the line is parallel to it (within 1e-12 of the plane's normal).
pub fn line_plane(p: &Point3, d: &Vector3, plane: &Plane) -> Option<Point3> {
    let den = d.dot(&plane.normal);
    if den.abs() < 1e-12 * d.norm().max(1e-300) {
        return None;
    }
    let t = (plane.origin - p).dot(&plane.normal) / den;
    Some(p + d * t)
}

/// The point common to three planes; `None` when two of them are parallel
/// or the three share a line.
pub fn three_planes(a: &Plane, b: &Plane, c: &Plane) -> Option<Point3> {
    let (na, nb, nc) = (a.normal, b.normal, c.normal);
    let det = na.dot(&nb.cross(&nc));
    if det.abs() < 1e-12 {
        return None;
    }
    let (da, db, dc) = (
        na.dot(&a.origin.coords),
        nb.dot(&b.origin.coords),
        nc.dot(&c.origin.coords),
    );
    let p = (nb.cross(&nc) * da + nc.cross(&na) * db + na.cross(&nb) * dc) / det;
    Some(Point3::from(p))
}

/// The plane through `origin` spanned by `u` and `w`, its normal `u × w`
/// normalised; `None` when they are parallel.
pub fn plane_spanned(origin: Point3, u: &Vector3, w: &Vector3) -> Option<Plane> {
    let normal = u.cross(w).try_normalize(1e-12)?;
    Some(Plane { origin, normal })
}

/// The plane of side `i` of a plate (the quad `top[i]`, `top[i+1]`,
/// `bottom[i+1]`, `bottom[i]`), its normal pointing out of the plate.
pub fn side_plane(g: &PlateGeometry, i: usize) -> Plane {
    let n = g.top.len();
    let j = (i + 1) % n;
    let quad = [g.top[i], g.top[j], g.bottom[j], g.bottom[i]];
    // The quad runs clockwise seen from outside (top and bottom loops run
    // counter-clockwise about the plate normal), so its Newell normal points
    // inwards.
    let normal = -crate::geometry::polygon::newell_normal(&quad)
        .try_normalize(1e-300)
        .unwrap_or_else(|| (g.top[j] - g.top[i]).cross(&g.normal).normalize());
    let origin =
        Point3::from((quad[0].coords + quad[1].coords + quad[2].coords + quad[3].coords) / 4.0);
    Plane { origin, normal }
}

/// The plane `plane` moved by `d` along its normal.
pub fn offset(plane: &Plane, d: f64) -> Plane {
    Plane {
        origin: plane.origin + plane.normal * d,
        normal: plane.normal,
    }
}

/// The plane `plane` with its normal reversed.
pub fn flipped(plane: &Plane) -> Plane {
    Plane {
        origin: plane.origin,
        normal: -plane.normal,
    }
}

/// Intervals of a centred pattern along an axis: `count` pieces of `width`
/// separated by `spacing`, centred at `centre + shift`. Returns the
/// (start, end) of each piece and the pattern's total length
/// `count·width + (count−1)·spacing`.
pub fn centred_pattern(
    count: usize,
    width: f64,
    spacing: f64,
    centre: f64,
    shift: f64,
) -> (Vec<(f64, f64)>, f64) {
    let total = count as f64 * width + (count.saturating_sub(1)) as f64 * spacing;
    let start = centre + shift - total / 2.0;
    let pieces = (0..count)
        .map(|k| {
            let s = start + k as f64 * (width + spacing);
            (s, s + width)
        })
        .collect();
    (pieces, total)
}

/// The extent of `points` along the unit axis `axis` from `origin`:
/// (min, max) of `(p - origin) · axis`.
pub fn extent_along(points: &[Point3], origin: &Point3, axis: &Vector3) -> (f64, f64) {
    points
        .iter()
        .map(|p| (p - origin).dot(axis))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        })
}

/// `v` without its component along the unit vector `n`, normalised; `None`
/// when `v` is (nearly) along `n`.
pub fn project_out(v: &Vector3, n: &Vector3) -> Option<Vector3> {
    (v - n * v.dot(n)).try_normalize(1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_axis_planes_meet_at_their_offsets() {
        let p = |o: [f64; 3], n: [f64; 3]| Plane {
            origin: Point3::new(o[0], o[1], o[2]),
            normal: Vector3::new(n[0], n[1], n[2]).normalize(),
        };
        let x = three_planes(
            &p([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            &p([0.0, 2.0, 0.0], [0.0, 1.0, 0.0]),
            &p([0.0, 0.0, 3.0], [0.0, 0.0, -1.0]),
        )
        .unwrap();
        assert!((x - Point3::new(1.0, 2.0, 3.0)).norm() < 1e-12);
        assert!(
            three_planes(
                &p([0.0; 3], [1.0, 0.0, 0.0]),
                &p([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
                &p([0.0; 3], [0.0, 0.0, 1.0]),
            )
            .is_none()
        );
    }

    #[test]
    fn pattern_is_centred() {
        let (pieces, total) = centred_pattern(3, 10.0, 5.0, 100.0, 0.0);
        assert_eq!(total, 40.0);
        assert_eq!(pieces, vec![(80.0, 90.0), (95.0, 105.0), (110.0, 120.0)]);
    }

    #[test]
    fn line_meets_plane() {
        let plane = Plane {
            origin: Point3::new(0.0, 0.0, 10.0),
            normal: Vector3::z(),
        };
        let x = line_plane(&Point3::origin(), &Vector3::new(1.0, 0.0, 1.0), &plane).unwrap();
        assert!((x - Point3::new(10.0, 0.0, 10.0)).norm() < 1e-12);
        assert!(line_plane(&Point3::origin(), &Vector3::x(), &plane).is_none());
    }
}
