//! Insertion constraints and the insertion domain they cut out of the unit
//! sphere (paper section 3.3, Fig. 7 and 8).
//!
//! A contact's insertion domain is the intersection of a few [`Constraint`]s;
//! a step's domain is the intersection of the domains of all its contacts
//! (paper section 4.3, Fig. 13). Every inequality constraint is a spherical
//! cap (a hemisphere is a cap of angular radius π/2), and every equality
//! constraint is a great circle or a single point, which is what makes an
//! exact solution possible (see [`crate::assembly::solver`]).

use std::f64::consts::{FRAC_PI_2, PI};

use super::margin::{COS_SLACK, TIE};
use super::sphere::{angle3, coords, dot3, unit};
use crate::geometry::Vector3;

/// One constraint on a unit insertion vector `v`. A contact's insertion
/// domain is the intersection of a few of these.
///
/// Vectors need not be normalised. A zero, infinite or NaN vector, or a cone
/// half angle outside (0, π], makes the constraint malformed, and
/// [`solve`](crate::assembly::solver::solve) returns `None` for any set
/// containing one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    /// `v · normal ≥ 0`: the hemisphere around `normal` (the paper's default
    /// for a face-to-face contact).
    HalfSpace {
        /// Points into the domain.
        normal: Vector3,
    },
    /// `v · normal = 0`: the great circle perpendicular to `normal`.
    Plane {
        /// Normal of the plane through the origin that holds `v`.
        normal: Vector3,
    },
    /// `angle(v, axis) ≤ half_angle`: a spherical cap. A half angle above π/2
    /// gives a cap larger than a hemisphere (not convex); π is the whole
    /// sphere.
    Cone {
        /// Centre of the cap.
        axis: Vector3,
        /// Angular radius in radians, in (0, π].
        half_angle: f64,
    },
    /// `v = direction / |direction|`: a single allowed insertion vector.
    Direction(Vector3),
}

/// An inequality constraint in its uniform form: the cap of the unit vectors
/// within `radius` of `axis`. Its margin at `v` is `radius − angle(v, axis)`;
/// for a half-space (`radius` π/2) that is exactly `asin(v · n)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cap {
    /// Unit centre.
    pub axis: Vector3,
    /// Angular radius in (0, π].
    pub radius: f64,
}

impl Cap {
    /// Angular margin of unit `v` to the cap's boundary: positive inside,
    /// negative outside, in radians.
    pub fn margin(&self, v: &Vector3) -> f64 {
        // π/2 − angle(v, n) rather than asin(v · n): atan2 keeps full
        // precision near the pole, where asin loses half the digits.
        self.radius - angle3(&coords(v), &coords(&self.axis))
    }

    /// Whether `min(margin of self, margin of other)` can reach `t` anywhere:
    /// the triangle inequality gives the bound
    /// `min(r₁, r₂, (r₁ + r₂ − angle(a₁, a₂))/2)`.
    /// Errs on the side of `true` by rounding allowances; callers only use it
    /// to skip work.
    pub fn pair_can_reach(&self, other: &Cap, t: f64) -> bool {
        // The largest angle between the axes for which the bound reaches t.
        let spread = self.radius + other.radius - 2.0 * t;
        self.radius.min(other.radius) >= t
            && (spread >= PI
                || (spread >= -TIE
                    && dot3(&coords(&self.axis), &coords(&other.axis))
                        >= spread.max(0.0).cos() - COS_SLACK))
    }
}

/// A set of constraints, validated and normalised, split by kind.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Domain {
    /// Inequalities (half-spaces and cones), in input order.
    pub caps: Vec<Cap>,
    /// Unit normals of the plane constraints, in input order.
    pub planes: Vec<Vector3>,
    /// Unit forced directions, in input order.
    pub directions: Vec<Vector3>,
}

impl Domain {
    /// Validates and normalises `constraints`; `None` if any is malformed
    /// (zero, infinite or NaN vector; half angle not in (0, π]).
    pub fn new<'a>(constraints: impl IntoIterator<Item = &'a Constraint>) -> Option<Domain> {
        let mut domain = Domain::default();
        for constraint in constraints {
            match *constraint {
                Constraint::HalfSpace { normal } => domain.caps.push(Cap {
                    axis: unit(&normal)?,
                    radius: FRAC_PI_2,
                }),
                Constraint::Plane { normal } => domain.planes.push(unit(&normal)?),
                Constraint::Cone { axis, half_angle } => {
                    // Also rejects NaN, which fails both comparisons.
                    if !(half_angle > 0.0 && half_angle <= PI) {
                        return None;
                    }
                    domain.caps.push(Cap {
                        axis: unit(&axis)?,
                        radius: half_angle,
                    });
                }
                Constraint::Direction(d) => domain.directions.push(unit(&d)?),
            }
        }
        Some(domain)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn malformed_constraints_are_rejected() {
        let bad = [
            Constraint::HalfSpace {
                normal: Vector3::zeros(),
            },
            Constraint::Plane {
                normal: Vector3::new(f64::NAN, 0.0, 1.0),
            },
            Constraint::Direction(Vector3::new(f64::INFINITY, 0.0, 0.0)),
            Constraint::Cone {
                axis: Vector3::z(),
                half_angle: 0.0,
            },
            Constraint::Cone {
                axis: Vector3::z(),
                half_angle: 3.5,
            },
            Constraint::Cone {
                axis: Vector3::z(),
                half_angle: f64::NAN,
            },
        ];
        for c in &bad {
            assert!(Domain::new([c]).is_none(), "{c:?} accepted");
        }
    }

    #[test]
    fn tiny_and_huge_vectors_are_normalised() {
        let d = Domain::new(&[
            Constraint::Direction(Vector3::new(0.0, 0.0, 1e-200)),
            Constraint::Direction(Vector3::new(1e300, 0.0, 1e300)),
        ])
        .expect("both are valid directions");
        assert_eq!(d.directions[0], Vector3::z());
        assert!((d.directions[1].norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn half_space_margin_is_asin() {
        let cap = Cap {
            axis: Vector3::z(),
            radius: FRAC_PI_2,
        };
        let v = Vector3::new(0.6, 0.0, 0.8);
        assert!((cap.margin(&v) - 0.8f64.asin()).abs() < 1e-15);
        assert_eq!(cap.margin(&Vector3::z()), FRAC_PI_2);
    }
}
