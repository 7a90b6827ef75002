//! Planar polygons as closed loops of vertices (no repeated closing vertex):
//! Newell normals, plane fits and planarity, areas, centroids, containment.
//!
//! 3D loops are measured in model space; 2D loops are in the plane
//! coordinates of a [`Frame`](super::Frame).

use super::{Plane, Point2, Point3, Vector3};

/// Newell's normal of a closed loop: for a planar loop its direction is the
/// right-hand normal (counter-clockwise seen from its tip) and its length is
/// twice the loop's area. Unlike the cross product of two edges it is exact
/// for non-convex loops and averages out a slight warp, which is why plane
/// fits use it.
pub fn newell_normal(points: &[Point3]) -> Vector3 {
    let Some(o) = points.first() else {
        return Vector3::zeros();
    };
    // Summing cross products relative to the first vertex gives the same
    // vector as Newell's formula in exact arithmetic, with far less
    // cancellation for models placed kilometres from the origin.
    let mut n = Vector3::zeros();
    for w in points.windows(2).skip(1) {
        n += (w[0] - o).cross(&(w[1] - o));
    }
    n
}

/// The mean of the vertices (not the area centroid), `None` for no vertex.
pub fn vertex_mean(points: &[Point3]) -> Option<Point3> {
    if points.is_empty() {
        return None;
    }
    let sum = points
        .iter()
        .fold(Vector3::zeros(), |acc, p| acc + (p - points[0]));
    Some(points[0] + sum / points.len() as f64)
}

/// The plane of a loop: normal along [`newell_normal`], through the vertex
/// mean. `None` if the loop has no area (fewer than three non-collinear
/// vertices, or non-finite coordinates).
pub fn fit_plane(points: &[Point3]) -> Option<Plane> {
    let n = newell_normal(points);
    let normal = n.try_normalize(0.0)?;
    let origin = vertex_mean(points)?;
    if !normal
        .iter()
        .chain(origin.coords.iter())
        .all(|c| c.is_finite())
    {
        return None;
    }
    Some(Plane { origin, normal })
}

/// The largest distance of a vertex from `plane`, and that vertex's index
/// (`(0.0, 0)` for no vertex).
pub fn max_deviation(plane: &Plane, points: &[Point3]) -> (f64, usize) {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| (plane.signed_distance(p).abs(), i))
        .fold((0.0, 0), |best, d| if d.0 > best.0 { d } else { best })
}

/// The largest distance of a vertex from the line through the first vertex
/// and the vertex farthest from it: zero for collinear loops. Used to tell
/// a degenerate loop with a measurable figure.
pub fn collinearity(points: &[Point3]) -> f64 {
    let Some(a) = points.first() else {
        return 0.0;
    };
    let far = points
        .iter()
        .map(|p| (p - a).norm_squared())
        .fold(0.0, f64::max);
    let Some(b) = points.iter().find(|p| (*p - a).norm_squared() == far) else {
        return 0.0;
    };
    let Some(dir) = (b - a).try_normalize(0.0) else {
        return 0.0;
    };
    points
        .iter()
        .map(|p| {
            let d = p - a;
            (d - dir * d.dot(&dir)).norm()
        })
        .fold(0.0, f64::max)
}

/// The signed area of a 2D loop: positive when counter-clockwise.
pub fn signed_area(points: &[Point2]) -> f64 {
    area_moments(points).0
}

/// The signed area and the area centroid of a 2D loop; the centroid is
/// `None` when the area is zero.
pub fn area_centroid(points: &[Point2]) -> (f64, Option<Point2>) {
    let (area, moment) = area_moments(points);
    let centroid = (area != 0.0).then(|| points[0] + moment / area);
    (area, centroid)
}

/// Signed area and first moment of area about the first vertex (shoelace).
pub(crate) fn area_moments(points: &[Point2]) -> (f64, nalgebra::Vector2<f64>) {
    let Some(o) = points.first() else {
        return (0.0, nalgebra::Vector2::zeros());
    };
    let mut twice_area = 0.0;
    let mut moment = nalgebra::Vector2::zeros();
    for w in points.windows(2).skip(1) {
        let (a, b) = (w[0] - o, w[1] - o);
        let cross = a.x * b.y - a.y * b.x;
        twice_area += cross;
        moment += (a + b) * cross;
    }
    // Triangle (o, a, b): area cross/2, centroid (a + b)/3 from o.
    (twice_area / 2.0, moment / 6.0)
}

/// Whether `p` lies inside the 2D loop (even-odd rule). Points on the
/// boundary may go either way; callers that care keep them away from it.
pub fn contains(points: &[Point2], p: &Point2) -> bool {
    let mut inside = false;
    let n = points.len();
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square3(z: f64) -> Vec<Point3> {
        vec![
            Point3::new(0.0, 0.0, z),
            Point3::new(2.0, 0.0, z),
            Point3::new(2.0, 2.0, z),
            Point3::new(0.0, 2.0, z),
        ]
    }

    #[test]
    fn newell_normal_is_twice_the_area_along_the_right_hand_normal() {
        let n = newell_normal(&square3(5.0));
        assert!((n - Vector3::new(0.0, 0.0, 8.0)).norm() < 1e-12);
        let mut rev = square3(5.0);
        rev.reverse();
        assert!((newell_normal(&rev) + n).norm() < 1e-12);
    }

    #[test]
    fn plane_fit_measures_the_warp() {
        let mut q = square3(0.0);
        q[2].z = 0.4;
        let plane = fit_plane(&q).unwrap();
        let (d, _) = max_deviation(&plane, &q);
        // A symmetric warp: every vertex 0.1 off the mean plane.
        assert!((d - 0.1).abs() < 1e-3, "{d}");
        assert!(fit_plane(&[Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).is_none());
    }

    #[test]
    fn collinear_loops_measure_zero() {
        let line = [
            Point3::origin(),
            Point3::new(1.0, 1.0, 1.0),
            Point3::new(3.0, 3.0, 3.0),
        ];
        assert!(collinearity(&line) < 1e-12);
        assert!((collinearity(&square3(0.0)) - 2.0f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn l_shape_area_centroid_and_containment() {
        let l = [
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 0.0),
            Point2::new(2.0, 1.0),
            Point2::new(1.0, 1.0),
            Point2::new(1.0, 2.0),
            Point2::new(0.0, 2.0),
        ];
        let (a, c) = area_centroid(&l);
        assert!((a - 3.0).abs() < 1e-12);
        let c = c.unwrap();
        assert!((c - Point2::new(5.0 / 6.0, 5.0 / 6.0)).norm() < 1e-12);
        assert!(contains(&l, &Point2::new(0.5, 1.5)));
        assert!(!contains(&l, &Point2::new(1.5, 1.5)));
        let rev: Vec<_> = l.iter().rev().copied().collect();
        assert!((signed_area(&rev) + 3.0).abs() < 1e-12);
    }
}
