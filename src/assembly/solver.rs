//! The exact insertion-vector solver (paper section 4.3).
//!
//! The paper intersects the insertion domains of a step's contacts and takes
//! "the average point" of the result, which its reference implementation
//! finds by sampling about 5,000 points of the sphere. We instead return the
//! spherical Chebyshev centre of the step's insertion domain: the unit
//! vector farthest, in angle, from every inequality boundary, with that
//! distance as its margin. It is computed exactly by enumerating a finite set
//! of candidates that provably contains an optimum (see `candidates` for the
//! argument), so the answer is deterministic and never depends on a sample.

use super::candidates;
use super::constraint::{Constraint, Domain};
pub use super::margin::{Insertion, TOLERANCE};
use super::select::Selector;
use crate::geometry::Vector3;

/// The unit vector with the largest angular margin to the boundaries of all
/// inequality constraints (HalfSpace: margin `asin(v·n)`; Cone:
/// `half_angle − angle(v, axis)`), restricted to the set the equality
/// constraints (Plane, Direction) leave. `None` when that intersection is
/// empty (within [`TOLERANCE`]), and when any constraint is malformed (zero,
/// infinite or NaN vector, half angle outside (0, π]).
///
/// Fixed choices, where every vector is equally good:
/// - no inequality: margin π (nothing bounds the vector); the vector is +z
///   if unconstrained, the most upward vector of a plane (+x in a horizontal
///   one), or the forced direction;
/// - a forced direction is returned exactly as `d.normalize()`;
/// - other ties go to the vector deepest inside the domain, then the most
///   upward one (see `select`), so identical inputs give identical bits.
///
/// Complexity, for `n` distinct inequality axes: `O(n)` with a forced
/// direction; otherwise `O(n²)` cheap tests (antipodal pairs) plus a branch
/// and bound whose leaves hold a few caps each, so that only the pairs and
/// triples that can meet near an optimum are solved. The worst case is
/// `O(n³)` (every cap tied at one point); a step of 60 constraints takes
/// well under a millisecond in a debug build (see the `timings` test).
pub fn solve(constraints: &[Constraint]) -> Option<Insertion> {
    solve_domain(&Domain::new(constraints)?)
}

/// [`solve`] for constraints drawn from several contacts without copying them.
pub(crate) fn solve_all<'a>(
    constraints: impl IntoIterator<Item = &'a Constraint>,
) -> Option<Insertion> {
    solve_domain(&Domain::new(constraints)?)
}

fn solve_domain(domain: &Domain) -> Option<Insertion> {
    let mut sel = Selector::new(&domain.caps);
    match equality_set(domain)? {
        EqualitySet::Sphere => candidates::on_sphere(&domain.caps, &mut sel),
        EqualitySet::Circle(normal) => candidates::on_circle(&domain.caps, &normal, &mut sel),
        EqualitySet::Points(points) => points.into_iter().for_each(|p| sel.offer(p)),
    }
    sel.finish()
}

/// What the equality constraints leave of the sphere.
enum EqualitySet {
    Sphere,
    /// The great circle perpendicular to a unit normal.
    Circle(Vector3),
    /// One or two points.
    Points(Vec<Vector3>),
}

/// Intersects the planes and directions; `None` when they are incompatible.
fn equality_set(domain: &Domain) -> Option<EqualitySet> {
    let on_planes = |v: &Vector3| domain.planes.iter().all(|n| v.dot(n).abs() <= TOLERANCE);
    if let Some(&d) = domain.directions.first() {
        let same = |e: &Vector3| e.dot(&d) > 0.0 && e.cross(&d).norm() <= TOLERANCE;
        let compatible = domain.directions.iter().all(same) && on_planes(&d);
        return compatible.then(|| EqualitySet::Points(vec![d]));
    }
    let Some(&n) = domain.planes.first() else {
        return Some(EqualitySet::Sphere);
    };
    // A second, non-parallel plane leaves the line of the two, both ways.
    // Nearly parallel planes (within the tolerance) hold the same circle.
    match domain
        .planes
        .iter()
        .find(|m| m.cross(&n).norm() > TOLERANCE)
    {
        None => Some(EqualitySet::Circle(n)),
        Some(m) => {
            let line = n.cross(m).normalize();
            on_planes(&line).then(|| EqualitySet::Points(vec![line, -line]))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, FRAC_PI_6, PI};

    fn half(x: f64, y: f64, z: f64) -> Constraint {
        Constraint::HalfSpace {
            normal: Vector3::new(x, y, z),
        }
    }
    fn plane(x: f64, y: f64, z: f64) -> Constraint {
        Constraint::Plane {
            normal: Vector3::new(x, y, z),
        }
    }
    fn close(a: &Vector3, b: &Vector3) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn three_stacked_plates() {
        // Plates 1 and 2 both rest face to face on the plates below them.
        let r = solve(&[half(0.0, 0.0, 1.0), half(0.0, 0.0, 1.0)]).expect("feasible");
        assert_eq!(r.vector, Vector3::z());
        assert_eq!(r.margin, FRAC_PI_2);
    }

    #[test]
    fn forced_direction_is_returned_bit_for_bit() {
        let d = Vector3::new(0.3, -1.7, 2.9);
        let r = solve(&[Constraint::Direction(d), half(0.0, 0.0, 1.0)]).expect("feasible");
        assert_eq!(r.vector, d.normalize());
        assert!((r.margin - (d.z / d.norm()).asin()).abs() < 1e-15);
        let only = solve(&[Constraint::Direction(d)]).expect("feasible");
        assert_eq!(only.vector, d.normalize());
        assert_eq!(only.margin, PI);
    }

    #[test]
    fn two_hemispheres_quarter_sphere() {
        let r = solve(&[half(0.0, 0.0, 1.0), half(1.0, 0.0, 0.0)]).expect("feasible");
        assert!(close(
            &r.vector,
            &(Vector3::new(1.0, 0.0, 1.0) / 2f64.sqrt())
        ));
        assert!((r.margin - FRAC_PI_4).abs() < 1e-15);
    }

    #[test]
    fn half_circle() {
        let r = solve(&[plane(0.0, 1.0, 0.0), half(0.0, 0.0, 1.0)]).expect("feasible");
        assert_eq!(r.vector, Vector3::z());
        assert_eq!(r.margin, FRAC_PI_2);
    }

    #[test]
    fn narrow_cone_inside_hemisphere() {
        let cone = Constraint::Cone {
            axis: -Vector3::z(),
            half_angle: FRAC_PI_6,
        };
        let r = solve(&[cone, half(0.0, 0.0, -1.0)]).expect("feasible");
        assert_eq!(r.vector, -Vector3::z());
        assert!((r.margin - FRAC_PI_6).abs() < 1e-15);
    }

    #[test]
    fn no_constraints() {
        let r = solve(&[]).expect("the whole sphere");
        assert_eq!((r.vector, r.margin), (Vector3::z(), PI));
    }

    #[test]
    fn planes_alone() {
        let r = solve(&[plane(0.0, 0.0, 1.0)]).expect("a circle");
        assert_eq!((r.vector, r.margin), (Vector3::x(), PI));
        let r = solve(&[plane(1.0, 0.0, 0.0)]).expect("a circle");
        assert_eq!((r.vector, r.margin), (Vector3::z(), PI));
        let r = solve(&[plane(1.0, 0.0, 0.0), plane(0.0, 1.0, 0.0)]).expect("a line");
        assert_eq!(r.vector, Vector3::z());
        assert!(
            solve(&[
                plane(1.0, 0.0, 0.0),
                plane(0.0, 1.0, 0.0),
                plane(0.0, 0.0, 1.0)
            ])
            .is_none()
        );
    }

    #[test]
    fn antiparallel_hemispheres_leave_a_great_circle() {
        let r = solve(&[half(0.0, 0.0, 1.0), half(0.0, 0.0, -1.0)]).expect("the equator");
        assert_eq!(r.margin, 0.0);
        assert!(r.vector.z.abs() < 1e-12);
        // A third hemisphere picks the middle of its half of the equator.
        let r = solve(&[
            half(0.0, 0.0, 1.0),
            half(0.0, 0.0, -1.0),
            half(0.0, 1.0, 0.0),
        ])
        .expect("feasible");
        assert!(close(&r.vector, &Vector3::y()), "{r:?}");
        assert_eq!(r.margin, 0.0);
    }

    #[test]
    fn incompatible_equalities() {
        let dx = Constraint::Direction(Vector3::x());
        assert!(solve(&[dx, Constraint::Direction(Vector3::y())]).is_none());
        assert!(solve(&[dx, Constraint::Direction(-Vector3::x())]).is_none());
        assert!(solve(&[dx, plane(1.0, 1.0, 0.0)]).is_none());
        assert!(solve(&[dx, Constraint::Direction(Vector3::new(2.0, 0.0, 0.0))]).is_some());
    }

    #[test]
    fn malformed_input_gives_none() {
        assert!(solve(&[half(0.0, 0.0, 0.0)]).is_none());
        assert!(solve(&[half(f64::NAN, 0.0, 1.0)]).is_none());
    }

    #[test]
    fn wide_cone_complement() {
        // A cap of 150° around +z and the hemisphere around −z: the answer is
        // not a pole; margins balance on the meridian at 120° from +z.
        let cone = Constraint::Cone {
            axis: Vector3::z(),
            half_angle: 5.0 * FRAC_PI_6,
        };
        let r = solve(&[cone, half(0.0, 0.0, -1.0)]).expect("feasible");
        assert!((r.margin - FRAC_PI_6).abs() < 1e-12, "{r:?}");
        assert!((r.vector.z - (2.0 * PI / 3.0).cos()).abs() < 1e-12);
        // Alone, the wide cap's centre has margin 150°.
        let r = solve(&[cone]).expect("feasible");
        assert_eq!(r.vector, Vector3::z());
        assert!((r.margin - 5.0 * FRAC_PI_6).abs() < 1e-15);
    }

    #[test]
    fn nested_caps_tangent_at_one_point() {
        // Twelve cones in the xz-plane, all through +x and tangent there: all
        // margins are equal along the arc from +x to the smallest centre, and
        // all meet again at that centre, the optimum.
        let cones: Vec<Constraint> = (1..=12)
            .map(|k| {
                let phi = 0.1 * k as f64;
                Constraint::Cone {
                    axis: Vector3::new(phi.cos(), 0.0, phi.sin()),
                    half_angle: phi,
                }
            })
            .collect();
        let r = solve(&cones).expect("feasible");
        assert!((r.margin - 0.1).abs() < 1e-12, "{r:?}");
        assert!(close(
            &r.vector,
            &Vector3::new(0.1f64.cos(), 0.0, 0.1f64.sin())
        ));
    }

    #[test]
    fn touching_domains_are_feasible() {
        // Quarter circle meeting a cap only at its edge point +x.
        let cone = Constraint::Cone {
            axis: Vector3::new(1.0, 0.0, -1.0),
            half_angle: FRAC_PI_4,
        };
        let r = solve(&[half(0.0, 0.0, 1.0), cone]).expect("they touch at +x");
        assert_eq!(r.margin, 0.0);
        assert!(close(&r.vector, &Vector3::x()), "{r:?}");
        let narrower = Constraint::Cone {
            axis: Vector3::new(1.0, 0.0, -1.0),
            half_angle: FRAC_PI_4 - 1e-6,
        };
        assert!(solve(&[half(0.0, 0.0, 1.0), narrower]).is_none());
    }
}
