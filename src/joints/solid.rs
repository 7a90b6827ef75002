//! Closed polyhedra: the joint solids of the paper's three lists (section
//! 5.1, Fig. 16) and the pockets cut by a mesh Boolean.

use crate::geometry::Point3;

/// A closed polyhedron with planar (or nearly planar) polygonal faces, each
/// counter-clockwise seen from outside.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    /// The vertices.
    pub vertices: Vec<Point3>,
    /// The faces, as indices into `vertices`, counter-clockwise from outside.
    pub faces: Vec<Vec<u32>>,
}

impl Solid {
    /// The prism ruled between two matched loops, `top[i]` joined to
    /// `bottom[i]`, both counter-clockwise about the direction from `bottom`
    /// to `top` (as a plate's loops run about its normal). Works for sheared
    /// prisms and for loops that are not translates of each other.
    pub fn ruled(top: &[Point3], bottom: &[Point3]) -> Solid {
        let n = top.len();
        debug_assert_eq!(n, bottom.len());
        let mut vertices = Vec::with_capacity(2 * n);
        vertices.extend_from_slice(top);
        vertices.extend_from_slice(bottom);
        let n32 = n as u32;
        let mut faces = Vec::with_capacity(n + 2);
        faces.push((0..n32).collect());
        faces.push((0..n32).rev().map(|i| n32 + i).collect());
        for i in 0..n32 {
            let j = (i + 1) % n32;
            // Seen from outside, a side runs top[j] → top[i] → bottom[i] → bottom[j].
            faces.push(vec![j, i, n32 + i, n32 + j]);
        }
        let mut solid = Solid { vertices, faces };
        if solid.volume() < 0.0 {
            solid.flip();
        }
        solid
    }

    /// Reverses every face (inside out).
    pub fn flip(&mut self) {
        for f in &mut self.faces {
            f.reverse();
        }
    }

    /// The faces fanned into triangles (faces are convex or star-shaped
    /// about their first vertex in every solid the joints build).
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.faces
            .iter()
            .flat_map(|f| (1..f.len().saturating_sub(1)).map(move |k| [f[0], f[k], f[k + 1]]))
    }

    /// The signed volume (positive when the faces face outwards), mm³.
    pub fn volume(&self) -> f64 {
        let o = self
            .vertices
            .first()
            .copied()
            .unwrap_or_else(Point3::origin);
        self.triangles()
            .map(|[a, b, c]| {
                let (a, b, c) = (
                    self.vertices[a as usize] - o,
                    self.vertices[b as usize] - o,
                    self.vertices[c as usize] - o,
                );
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f64, dx: f64) -> Vec<Point3> {
        vec![
            Point3::new(dx, 0.0, z),
            Point3::new(10.0 + dx, 0.0, z),
            Point3::new(10.0 + dx, 10.0, z),
            Point3::new(dx, 10.0, z),
        ]
    }

    #[test]
    fn ruled_prism_has_the_volume_of_its_section_times_height() {
        let s = Solid::ruled(&square(5.0, 0.0), &square(0.0, 0.0));
        assert!((s.volume() - 500.0).abs() < 1e-9);
        // Sheared: same volume (Cavalieri).
        let s = Solid::ruled(&square(5.0, 3.0), &square(0.0, 0.0));
        assert!((s.volume() - 500.0).abs() < 1e-9);
        // Given upside down, it is turned outwards.
        let s = Solid::ruled(&square(0.0, 0.0), &square(5.0, 0.0));
        assert!((s.volume() - 500.0).abs() < 1e-9);
    }
}
