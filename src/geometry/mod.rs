//! Geometry primitives in model space (millimetres): points, vectors, planes,
//! frames and planar polygons. The only module that talks to geometry crates.

/// A point in model space, in millimetres.
pub type Point3 = nalgebra::Point3<f64>;
/// A vector in model space.
pub type Vector3 = nalgebra::Vector3<f64>;

/// An oriented plane: the points `p` with `(p - origin) · normal = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane.
    pub origin: Point3,
    /// The unit normal.
    pub normal: Vector3,
}

impl Plane {
    /// Signed distance of `p` from the plane, positive on the normal's side.
    pub fn signed_distance(&self, p: &Point3) -> f64 {
        (p - self.origin).dot(&self.normal)
    }
}

/// A right-handed orthonormal frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The origin.
    pub origin: Point3,
    /// Unit x axis.
    pub x: Vector3,
    /// Unit y axis (`z × x`).
    pub y: Vector3,
    /// Unit z axis.
    pub z: Vector3,
}
