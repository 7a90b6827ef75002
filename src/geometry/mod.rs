//! Geometry primitives in model space (millimetres): points, vectors, planes,
//! frames and planar polygons. The only module that talks to geometry crates.

pub mod boolean;
pub mod bridge;
pub mod decompose;
pub mod intersect;
pub mod polygon;

/// A point in model space, in millimetres.
pub type Point3 = nalgebra::Point3<f64>;
/// A vector in model space.
pub type Vector3 = nalgebra::Vector3<f64>;
/// A point in the 2D coordinates of a plane (the `x`, `y` axes of a
/// [`Frame`]), in millimetres. Deliberately a different type from
/// [`Point3`]: a plane coordinate is meaningless without its frame.
pub type Point2 = nalgebra::Point2<f64>;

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

impl Frame {
    /// The frame at `origin` with unit z axis along `z` and x axis along the
    /// part of `x_hint` perpendicular to `z`. `None` if `z` is zero or
    /// `x_hint` is (nearly) parallel to it.
    pub fn from_z_x(origin: Point3, z: Vector3, x_hint: Vector3) -> Option<Frame> {
        let z = z.try_normalize(f64::MIN_POSITIVE)?;
        let x = (x_hint - z * x_hint.dot(&z)).try_normalize(1e-12 * x_hint.norm())?;
        if !(z.iter().chain(x.iter()).all(|c| c.is_finite())) {
            return None;
        }
        Some(Frame {
            origin,
            x,
            y: z.cross(&x),
            z,
        })
    }

    /// A frame at `origin` with z along `z` and some x axis perpendicular to
    /// it (chosen from the world axis least aligned with `z`, so that the
    /// choice is stable under small changes of `z`). `None` if `z` is zero.
    pub fn from_z(origin: Point3, z: Vector3) -> Option<Frame> {
        let a = z.abs();
        let hint = if a.x <= a.y && a.x <= a.z {
            Vector3::x()
        } else if a.y <= a.z {
            Vector3::y()
        } else {
            Vector3::z()
        };
        Frame::from_z_x(origin, z, hint)
    }

    /// The plane coordinates of `p` projected along `z` onto the frame's
    /// `xy` plane.
    pub fn to_plane(&self, p: &Point3) -> Point2 {
        let d = p - self.origin;
        Point2::new(d.dot(&self.x), d.dot(&self.y))
    }

    /// The model-space point of the plane coordinates `q` (on the `xy` plane).
    pub fn from_plane(&self, q: &Point2) -> Point3 {
        self.origin + self.x * q.x + self.y * q.y
    }
}

/// A direction as every message, hover and inlay hint writes it: `(x, y, z)`
/// with two decimals each, `-0.00` written `0.00`, e.g. `(0.71, 0.00, -0.71)`
/// for an insertion vector. The one vector format of the crate.
pub fn vector_text(v: &Vector3) -> String {
    let r = |x: f64| (x * 100.0).round() / 100.0 + 0.0;
    format!("({:.2}, {:.2}, {:.2})", r(v.x), r(v.y), r(v.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_read_with_two_decimals_and_no_negative_zero() {
        assert_eq!(
            vector_text(&Vector3::new(0.0, -0.0001, -1.0)),
            "(0.00, 0.00, -1.00)"
        );
        assert_eq!(
            vector_text(&Vector3::new(0.6789, -0.004, 0.005)),
            "(0.68, 0.00, 0.01)"
        );
    }

    #[test]
    fn frame_from_z_x_is_orthonormal_and_right_handed() {
        let f = Frame::from_z_x(
            Point3::new(1.0, 2.0, 3.0),
            Vector3::new(0.0, 0.0, 2.0),
            Vector3::new(1.0, 1.0, 5.0),
        )
        .unwrap();
        assert!((f.x - Vector3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-12);
        assert!((f.x.cross(&f.y) - f.z).norm() < 1e-12);
        let p = Point3::new(4.0, -1.0, 7.0);
        let q = f.to_plane(&p);
        let back = f.from_plane(&q);
        assert!((back - Point3::new(4.0, -1.0, 3.0)).norm() < 1e-12);
    }

    #[test]
    fn degenerate_frames_are_refused() {
        let o = Point3::origin();
        assert!(Frame::from_z_x(o, Vector3::zeros(), Vector3::x()).is_none());
        assert!(Frame::from_z_x(o, Vector3::z(), Vector3::z() * 3.0).is_none());
        assert!(Frame::from_z(o, Vector3::zeros()).is_none());
        assert!(Frame::from_z(o, Vector3::new(0.0, 0.0, -1.0)).is_some());
    }
}
