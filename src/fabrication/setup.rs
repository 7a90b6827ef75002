//! The set-up of a plate on the machine table (FABRICATION.md, "Set-up"):
//! the face on the table at z = 0, x along its longest edge, the origin at
//! the lower-left corner of the plate's bounding box.

use crate::geometry::{Point3, Vector3};
use crate::joints::PlateContours;

/// Model coordinates to set-up coordinates: a rigid motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    /// The set-up's origin, in model coordinates.
    pub origin: Point3,
    /// The set-up's axes, in model coordinates (unit, right-handed).
    pub x: Vector3,
    /// See [`x`](Self::x).
    pub y: Vector3,
    /// From the face on the table to the other face.
    pub z: Vector3,
    /// Whether the top face lies on the table.
    pub flipped: bool,
}

impl Setup {
    /// The set-up of a plate with `contours`, top face down when `flipped`,
    /// x along the longest edge of `face` (the face on the table as
    /// model.json gives it: the input's loop, before joints); `None` for a
    /// degenerate outline (no edge longer than zero).
    pub fn of(c: &PlateContours, face: &[Point3], flipped: bool) -> Option<Setup> {
        let z = if flipped { -c.normal } else { c.normal };
        let z = z.try_normalize(1e-12)?;
        let n = face.len();
        // The longest edge, the first one on a tie (within a micrometre).
        let mut best: Option<(usize, f64)> = None;
        for i in 0..n {
            let e = face[(i + 1) % n] - face[i];
            let along = (e - z * e.dot(&z)).norm();
            if best.is_none_or(|(_, l)| along > l + 1e-6) {
                best = Some((i, along));
            }
        }
        let (i, _) = best.filter(|(_, l)| *l > 1e-9)?;
        let e = face[(i + 1) % n] - face[i];
        let x = (e - z * e.dot(&z)).normalize();
        let y = z.cross(&x);
        let table = face[i];
        let mut setup = Setup {
            origin: table,
            x,
            y,
            z,
            flipped,
        };
        // Lower-left corner of the bounding box of every contour point.
        let (mut lx, mut ly) = (f64::INFINITY, f64::INFINITY);
        for p in all_points(c) {
            let q = setup.to_setup(p);
            lx = lx.min(q.x);
            ly = ly.min(q.y);
        }
        setup.origin = table + x * lx + y * ly;
        Some(setup)
    }

    /// A model point in set-up coordinates.
    pub fn to_setup(&self, p: &Point3) -> Point3 {
        let d = p - self.origin;
        Point3::new(d.dot(&self.x), d.dot(&self.y), d.dot(&self.z))
    }

    /// A model vector in set-up coordinates.
    pub fn vector(&self, v: &Vector3) -> Vector3 {
        Vector3::new(v.dot(&self.x), v.dot(&self.y), v.dot(&self.z))
    }
}

/// Every point of a plate's contours (outline, holes, pockets).
pub fn all_points(c: &PlateContours) -> impl Iterator<Item = &Point3> {
    c.top
        .iter()
        .chain(&c.bottom)
        .chain(c.holes.iter().flat_map(|h| h.top.iter().chain(&h.bottom)))
        .chain(c.pockets.iter().flat_map(|s| &s.vertices))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joints::PlateContours;

    fn square_plate() -> PlateContours {
        let g = crate::joints::testkit::slab(
            &[
                [10.0, 5.0, 0.0],
                [110.0, 5.0, 0.0],
                [110.0, 55.0, 0.0],
                [10.0, 55.0, 0.0],
            ],
            20.0,
        );
        PlateContours::of(&g)
    }

    #[test]
    fn the_face_on_the_table_is_at_zero_and_the_box_starts_at_the_origin() {
        let c = square_plate();
        for flipped in [false, true] {
            let face = if flipped { &c.top } else { &c.bottom };
            let s = Setup::of(&c, face, flipped).unwrap();
            let q: Vec<Point3> = all_points(&c).map(|p| s.to_setup(p)).collect();
            let min = |f: fn(&Point3) -> f64| q.iter().map(f).fold(f64::INFINITY, f64::min);
            let max = |f: fn(&Point3) -> f64| q.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
            assert!(min(|p| p.x).abs() < 1e-9 && min(|p| p.y).abs() < 1e-9);
            assert!(min(|p| p.z).abs() < 1e-9 && (max(|p| p.z) - 20.0).abs() < 1e-9);
            // x along the 100 mm edge.
            assert!((max(|p| p.x) - 100.0).abs() < 1e-9, "{flipped}");
        }
    }
}
