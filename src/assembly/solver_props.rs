//! Property tests of the insertion-vector solver, against a sampling oracle
//! (sampling is fine here, as a check; never in the solver).

use std::f64::consts::PI;

use nalgebra::{Rotation3, Unit};
use proptest::prelude::*;

use super::constraint::Constraint;
use super::solver::{Insertion, solve};
use crate::geometry::Vector3;

/// Slack for comparisons with the solver's own tolerance (1e-9) in play.
const SLACK: f64 = 1e-9;

fn unit_vector() -> impl Strategy<Value = Vector3> {
    (-1.0f64..=1.0, 0.0..2.0 * PI).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// Continuous random constraints: generic position, unique optima.
fn constraint() -> impl Strategy<Value = Constraint> {
    prop_oneof![
        4 => unit_vector().prop_map(|normal| Constraint::HalfSpace { normal }),
        4 => (unit_vector(), 0.05..=PI).prop_map(|(axis, half_angle)| Constraint::Cone { axis, half_angle }),
        1 => unit_vector().prop_map(|normal| Constraint::Plane { normal }),
    ]
}

/// Constraints on a coarse lattice of axes and angles: duplicates, antipodes,
/// coplanar axes, touching caps — the degenerate cases.
fn coarse_constraint() -> impl Strategy<Value = Constraint> {
    let axis = (-1i8..=1, -1i8..=1, -1i8..=1)
        .prop_filter("non-zero", |&(x, y, z)| (x, y, z) != (0, 0, 0))
        .prop_map(|(x, y, z)| Vector3::new(x.into(), y.into(), z.into()));
    let angle = prop::sample::select(vec![
        PI / 6.0,
        PI / 4.0,
        PI / 3.0,
        PI / 2.0,
        2.0 * PI / 3.0,
        3.0 * PI / 4.0,
        PI,
    ]);
    prop_oneof![
        4 => axis.clone().prop_map(|normal| Constraint::HalfSpace { normal }),
        4 => (axis.clone(), angle).prop_map(|(axis, half_angle)| Constraint::Cone { axis, half_angle }),
        1 => axis.clone().prop_map(|normal| Constraint::Plane { normal }),
        1 => axis.prop_map(Constraint::Direction),
    ]
}

/// Many constraints around a common direction, so that large steps are often
/// feasible and the solver's branch and bound (used above 8 distinct axes)
/// is exercised.
fn clustered_constraint(centre: Vector3) -> impl Strategy<Value = Constraint> {
    let near = move |v: Vector3| (centre + v * 0.9).normalize();
    prop_oneof![
        4 => unit_vector().prop_map(move |v| Constraint::HalfSpace { normal: near(v) }),
        4 => (unit_vector(), 0.8..2.8).prop_map(move |(v, half_angle)| Constraint::Cone { axis: near(v), half_angle }),
        1 => unit_vector().prop_map(move |v| Constraint::Plane { normal: centre.cross(&v) }),
    ]
}

fn constraints() -> impl Strategy<Value = Vec<Constraint>> {
    prop_oneof![
        3 => prop::collection::vec(constraint(), 0..7),
        3 => prop::collection::vec(coarse_constraint(), 0..7),
        1 => prop::collection::vec(coarse_constraint(), 9..24),
        2 => unit_vector().prop_flat_map(|c| prop::collection::vec(clustered_constraint(c), 9..30)),
        1 => prop::collection::vec(constraint(), 9..20),
    ]
}

/// Minimum inequality margin at unit `v` (π with none), and whether `v`
/// satisfies the equalities within the slack.
fn evaluate(cs: &[Constraint], v: &Vector3) -> (f64, bool) {
    let mut margin = PI;
    let mut on = true;
    for c in cs {
        match *c {
            // asin(v·n) and angles written with atan2, which stay accurate
            // near the poles where asin and acos lose half their digits.
            Constraint::HalfSpace { normal } => {
                let n = normal.normalize();
                margin = margin.min(v.dot(&n).atan2(v.cross(&n).norm()));
            }
            Constraint::Cone { axis, half_angle } => {
                let a = axis.normalize();
                margin = margin.min(half_angle - v.cross(&a).norm().atan2(v.dot(&a)));
            }
            Constraint::Plane { normal } => on &= v.dot(&normal.normalize()).abs() <= SLACK,
            Constraint::Direction(d) => on &= (v - d.normalize()).norm() <= SLACK,
        }
    }
    (margin, on)
}

fn rotate(c: &Constraint, r: &Rotation3<f64>) -> Constraint {
    match *c {
        Constraint::HalfSpace { normal } => Constraint::HalfSpace { normal: r * normal },
        Constraint::Plane { normal } => Constraint::Plane { normal: r * normal },
        Constraint::Cone { axis, half_angle } => Constraint::Cone {
            axis: r * axis,
            half_angle,
        },
        Constraint::Direction(d) => Constraint::Direction(r * d),
    }
}

/// A small deterministic generator for the oracle's directions.
struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Directions allowed by the equalities: the sphere, the circle of the first
/// plane, or the two points of two planes; empty with a forced direction.
fn oracle_points(cs: &[Constraint], seed: u64) -> Vec<Vector3> {
    let planes: Vec<Vector3> = cs
        .iter()
        .filter_map(|c| match c {
            Constraint::Plane { normal } => Some(normal.normalize()),
            _ => None,
        })
        .collect();
    if cs.iter().any(|c| matches!(c, Constraint::Direction(_))) {
        return Vec::new();
    }
    let mut rng = XorShift(seed | 1);
    match planes.iter().find(|m| m.cross(&planes[0]).norm() > 1e-6) {
        Some(m) => {
            let l = planes[0].cross(m).normalize();
            vec![l, -l]
        }
        None if !planes.is_empty() => {
            let n = planes[0];
            let e1 = n.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize();
            let e2 = n.cross(&e1);
            (0..4000)
                .map(|_| {
                    let t = 2.0 * PI * rng.next();
                    e1 * t.cos() + e2 * t.sin()
                })
                .collect()
        }
        None => (0..4000)
            .map(|_| {
                let z = 2.0 * rng.next() - 1.0;
                let phi = 2.0 * PI * rng.next();
                let r = (1.0 - z * z).sqrt();
                Vector3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect(),
    }
}

/// Best sampled direction, then a pattern search around it that stays on the
/// equality set: an estimate of the optimum from below.
fn oracle_best(cs: &[Constraint], seed: u64) -> Option<f64> {
    let points = oracle_points(cs, seed);
    let score = |v: &Vector3| {
        let (m, on) = evaluate(cs, v);
        if on { m } else { f64::NEG_INFINITY }
    };
    let mut best = *points.iter().max_by(|a, b| score(a).total_cmp(&score(b)))?;
    let planes: Vec<Vector3> = cs
        .iter()
        .filter_map(|c| match c {
            Constraint::Plane { normal } => Some(normal.normalize()),
            _ => None,
        })
        .collect();
    let retract = |v: Vector3| match planes.first() {
        Some(n) => (v - n * v.dot(n)).normalize(),
        None => v.normalize(),
    };
    let mut step = 0.02;
    // The cap on moves keeps a walk along a plateau of rounding noise finite.
    let mut moves = 0;
    while step > 1e-12 && points.len() > 2 && moves < 20_000 {
        moves += 1;
        let mut improved = false;
        for d in [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
        ] {
            let v = retract(best + d * step);
            if score(&v) > score(&best) {
                best = v;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Some(score(&best))
}

fn check_answer(cs: &[Constraint], ans: &Insertion) -> Result<(), TestCaseError> {
    let v = ans.vector;
    prop_assert!((v.norm() - 1.0).abs() < 1e-12);
    let (margin, on) = evaluate(cs, &v);
    prop_assert!(on, "equalities violated by {v:?}");
    prop_assert!(margin >= -SLACK, "inequality violated: {margin}");
    prop_assert!(
        (ans.margin - margin.max(0.0)).abs() < 1e-12,
        "{} vs {margin}",
        ans.margin
    );
    Ok(())
}

proptest! {
    #![proptest_config(crate::proptest_support::default())]
    // 256 cases each by default; PROPTEST_CASES=20000 for a long soak.
    #[test]
    fn answer_satisfies_and_is_optimal(cs in constraints(), seed in any::<u64>()) {
        let ans = solve(&cs);
        prop_assert_eq!(ans, solve(&cs), "not deterministic");
        match &ans {
            Some(a) => {
                check_answer(&cs, a)?;
                if let Some(best) = oracle_best(&cs, seed) {
                    prop_assert!(best <= a.margin + SLACK, "oracle found {best} > {}", a.margin);
                }
            }
            None => {
                if let Some(best) = oracle_best(&cs, seed) {
                    prop_assert!(best < SLACK, "None, but the oracle found margin {best}");
                }
            }
        }
    }

    #[test]
    fn rotation_rotates_the_answer(
        cs in prop_oneof![
            prop::collection::vec(constraint(), 1..7),
            unit_vector().prop_flat_map(|c| prop::collection::vec(clustered_constraint(c), 9..30)),
        ],
        axis in unit_vector(),
        angle in 0.0..PI,
    ) {
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle);
        let rotated: Vec<Constraint> = cs.iter().map(|c| rotate(c, &r)).collect();
        let (a, b) = (solve(&cs), solve(&rotated));
        match (a, b) {
            (Some(a), Some(b)) => {
                prop_assert!((a.margin - b.margin).abs() < 1e-9, "{} vs {}", a.margin, b.margin);
                let moved = r * a.vector;
                if (moved - b.vector).norm() > 1e-7 {
                    // Only acceptable when the optimum is not unique: the
                    // rotated answer must then be optimal too.
                    let (m, on) = evaluate(&rotated, &moved);
                    prop_assert!(on && (m.max(0.0) - b.margin).abs() < 1e-9,
                        "moved {moved:?} vs {:?}", b.vector);
                }
            }
            // Feasibility may only flip for a domain touching its boundary.
            (Some(x), None) | (None, Some(x)) => prop_assert!(x.margin < 1e-6),
            (None, None) => {}
        }
    }

    #[test]
    fn branch_and_bound_loses_nothing(
        cs in prop_oneof![
            unit_vector().prop_flat_map(|c| prop::collection::vec(clustered_constraint(c), 9..30)),
            prop::collection::vec(coarse_constraint(), 9..24),
        ]
    ) {
        let pruned = solve(&cs);
        super::cells::EXHAUSTIVE.with(|e| e.set(true));
        let all = solve(&cs);
        super::cells::EXHAUSTIVE.with(|e| e.set(false));
        match (pruned, all) {
            (Some(p), Some(a)) => prop_assert!((p.margin - a.margin).abs() < 1e-12, "{p:?} vs {a:?}"),
            (p, a) => prop_assert_eq!(p.is_some(), a.is_some()),
        }
    }

    #[test]
    fn adding_a_constraint_never_increases_the_margin(cs in constraints(), extra in prop_oneof![constraint(), coarse_constraint()]) {
        let mut more = cs.clone();
        more.push(extra);
        if let Some(b) = solve(&more) {
            let a = solve(&cs);
            prop_assert!(a.is_some(), "feasible with more constraints only");
            prop_assert!(b.margin <= a.map_or(0.0, |a| a.margin) + SLACK);
        }
    }

    #[test]
    fn arbitrary_floats_never_panic(
        raw in prop::collection::vec((0u8..4, any::<f64>(), any::<f64>(), any::<f64>(), any::<f64>()), 0..6)
    ) {
        let cs: Vec<Constraint> = raw
            .into_iter()
            .map(|(kind, x, y, z, a)| {
                let v = Vector3::new(x, y, z);
                match kind {
                    0 => Constraint::HalfSpace { normal: v },
                    1 => Constraint::Plane { normal: v },
                    2 => Constraint::Cone { axis: v, half_angle: a },
                    _ => Constraint::Direction(v),
                }
            })
            .collect();
        if let Some(a) = solve(&cs) {
            prop_assert!(a.vector.iter().all(|x| x.is_finite()) && a.margin.is_finite());
        }
    }
}

/// Solver times for steps of 5, 20 and 60 constraints. Prints, never asserts:
/// `cargo test --lib assembly::solver_props::timings -- --ignored --nocapture`.
#[test]
#[ignore]
fn timings() {
    use std::time::Instant;
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    let random_unit = |rng: &mut XorShift| {
        let z = 2.0 * rng.next() - 1.0;
        let phi = 2.0 * PI * rng.next();
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    };
    for n in [5, 20, 60] {
        // Worst case for pruning: hemispheres whose normals all lie within
        // 40° of +z, so that every pair and triple is tight.
        let clustered: Vec<Constraint> = (0..n)
            .map(|_| {
                let v = random_unit(&mut rng);
                let tilt = Vector3::z() + v * 0.8;
                Constraint::HalfSpace { normal: tilt }
            })
            .collect();
        // A typical step: a few plate orientations, each used by several
        // contacts, with face-to-face hemispheres and a few quarter spheres.
        let orientations: Vec<Vector3> = (0..4)
            .map(|_| Vector3::z() + random_unit(&mut rng) * 0.7)
            .collect();
        let typical: Vec<Constraint> = (0..n)
            .map(|i| Constraint::HalfSpace {
                normal: orientations[i % orientations.len()],
            })
            .collect();
        // Random caps: mostly infeasible, the cost of a failing step.
        let random: Vec<Constraint> = (0..n)
            .map(|_| Constraint::Cone {
                axis: random_unit(&mut rng),
                half_angle: 0.3 + 2.5 * rng.next(),
            })
            .collect();
        let mut planar = clustered.clone();
        planar.push(Constraint::Plane {
            normal: Vector3::x(),
        });
        for (name, cs) in [
            ("clustered", &clustered),
            ("typical", &typical),
            ("random", &random),
            ("on a plane", &planar),
        ] {
            let runs = if n == 60 { 5 } else { 50 };
            let start = Instant::now();
            let mut found = None;
            for _ in 0..runs {
                found = solve(cs);
            }
            let per = start.elapsed().as_secs_f64() / runs as f64;
            println!(
                "n = {n:2} {name:10}: {:9.1} µs  ({:?})",
                per * 1e6,
                found.map(|f| f.margin)
            );
        }
    }
}
