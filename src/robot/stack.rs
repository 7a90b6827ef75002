//! The stack and the grip frames (ROBOT.md, "The stack", "The gripper and
//! its frames"; paper 5.2–5.3): a module's plates lie flat, bottom face
//! down, the first plate to assemble on top, each resting on the one below;
//! the gripper holds a plate at its upper face's centroid, z into the plate,
//! x along the plate's x axis, and the same face carries the same frame in
//! place.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use crate::geometry::{Point3, Vector3};
use crate::model::PlateGeometry;

/// A TCP frame: position (model, mm) and rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grip {
    /// Where the TCP is.
    pub position: Point3,
    /// Its axes.
    pub rotation: UnitQuaternion<f64>,
}

/// A plate's x axis (FABRICATION.md, "Set-up"): along the longest edge of
/// its bottom face, the first such edge in loop order on a tie, from that
/// edge's first vertex to its second, in the bottom face's plane.
pub fn plate_x(g: &PlateGeometry) -> Vector3 {
    let n = g.bottom.len();
    let mut best = (0usize, -1.0);
    for i in 0..n {
        let l = (g.bottom[(i + 1) % n] - g.bottom[i]).norm();
        if l > best.1 {
            best = (i, l);
        }
    }
    let i = best.0;
    let e = g.bottom[(i + 1) % n] - g.bottom[i];
    let flat = e - g.normal * e.dot(&g.normal);
    flat.try_normalize(1e-12).unwrap_or(g.frame.x)
}

/// The grip frame of a plate in place: at its top face's centroid, z
/// against the top face's normal (into the plate), x along [`plate_x`].
pub fn in_place(g: &PlateGeometry) -> Grip {
    let x = plate_x(g);
    let z = -g.normal;
    Grip {
        position: g.top_plane.origin,
        rotation: axes(x, z),
    }
}

/// The rotation whose columns are `x`, `z × x`, `z`.
pub fn axes(x: Vector3, z: Vector3) -> UnitQuaternion<f64> {
    let y = z.cross(&x);
    let m = Matrix3::from_columns(&[x, y, z]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&m))
}

/// The pick frames of plates of `thickness` (in assembly order) in a stack on `stack`:
/// the last plate at the bottom, on the stack point's height, each plate's
/// grip point over the stack point, tool z straight down, x along the
/// model's x (each plate's x axis lies along it in the stack).
pub fn picks(stack: Point3, thickness: &[f64]) -> Vec<Grip> {
    let down = axes(Vector3::x(), -Vector3::z());
    let mut level = stack.z;
    let mut out: Vec<Grip> = thickness
        .iter()
        .rev()
        .map(|t| {
            level += t;
            Grip {
                position: Point3::new(stack.x, stack.y, level),
                rotation: down,
            }
        })
        .collect();
    out.reverse();
    out
}

/// The transform from a plate's place in the stack to its place in the
/// model, as (rotation, translation): the pick frame carried to the grip
/// frame in place. `point_in_place = rotation · point_in_stack + translation`.
pub fn stack_to_place(pick: &Grip, place: &Grip) -> (UnitQuaternion<f64>, Vector3) {
    let r = place.rotation * pick.rotation.inverse();
    let t = place.position.coords - r * pick.position.coords;
    (r, t)
}
