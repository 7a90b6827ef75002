//! Tests of the robot stage's parts: the arms against the solver's
//! published parameters, the inverse kinematics and its refusals, the
//! stack, the plate's x axis and the engagement depth.

use std::sync::Arc;

use nalgebra::UnitQuaternion;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

use super::kinematics::{Failure, Solver};
use super::models::{self, ABB_IRB6400};
use super::*;
use crate::joints::solid::Solid;
use crate::model::plate::{GeometryTolerance, PlateGeometry, extrude};

fn same(a: &Parameters, b: &Parameters) -> bool {
    let f = |p: &Parameters| [p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4];
    f(a).iter().zip(f(b)).all(|(x, y)| (x - y).abs() < 1e-12)
        && a.offsets == b.offsets
        && a.sign_corrections == b.sign_corrections
}

#[test]
fn the_arms_are_the_published_ones() {
    assert!(same(
        &models::ABB_IRB2400.parameters(),
        &Parameters::irb2400_10()
    ));
    assert!(same(
        &models::KUKA_KR150_R3100.parameters(),
        &Parameters::kuka_kr150_r3100_2()
    ));
    for name in crate::model::settings::ROBOT_MODELS {
        assert!(models::arm(name).is_some(), "{name}");
    }
    // ROBOT.md: the flange at zero joints is 1960 mm ahead, 2075 mm up.
    let s = Solver::new(
        &ABB_IRB6400,
        Point3::new(10.0, 20.0, 30.0),
        Vector3::zeros(),
    );
    let zero = s.zero_flange();
    assert!(
        (zero - Point3::new(1970.0, 20.0, 2105.0)).norm() < 1e-9,
        "{zero}"
    );
}

fn down() -> UnitQuaternion<f64> {
    stack::axes(Vector3::x(), -Vector3::z())
}

#[test]
fn a_solved_frame_is_where_the_solver_sends_the_tcp() {
    let tool = Vector3::new(5.0, -3.0, 150.0);
    let s = Solver::new(&ABB_IRB6400, Point3::new(100.0, -200.0, 300.0), tool);
    let mut previous = HOME;
    for (x, y, z) in [
        (1500.0, 0.0, 200.0),
        (900.0, 1200.0, 600.0),
        (-300.0, -1600.0, 400.0),
    ] {
        let target = Point3::new(x, y, z);
        let j = s
            .solve(&target, &down(), &previous, false)
            .expect("reachable");
        let (p, r) = s.forward(&j);
        assert!((p - target).norm() < 1e-6, "{p} against {target}");
        assert!(r.angle_to(&down()) < 1e-9);
        let (_, margin) = s.margin(&j);
        assert!(margin >= 0.0);
        previous = j;
    }
}

#[test]
fn a_far_frame_is_out_of_reach_with_its_figures() {
    let s = Solver::new(&ABB_IRB6400, Point3::origin(), Vector3::zeros());
    let f = s
        .solve(&Point3::new(4000.0, 0.0, 200.0), &down(), &HOME, false)
        .unwrap_err();
    let Failure::OutOfReach {
        distance,
        reach,
        wrist,
        span,
    } = f
    else {
        panic!("{f:?}");
    };
    assert!((distance - 4000.0f64.hypot(200.0)).abs() < 1e-9);
    assert!((reach - (240.0 + 1050.0 + 1520.0f64.hypot(225.0) + 200.0)).abs() < 1e-9);
    assert!(wrist > span.1, "{wrist} {span:?}");
}

#[test]
fn limits_and_the_wrist_singularity_refuse_a_frame() {
    let s = Solver::new(&ABB_IRB6400, Point3::origin(), Vector3::zeros());
    // The tool pointing back at the base: J5 would pass 120°.
    let back = stack::axes(Vector3::z(), -Vector3::x());
    match s.solve(&Point3::new(1500.0, 0.0, 1000.0), &back, &HOME, false) {
        Err(Failure::JointLimit {
            joint,
            angle,
            limits,
        }) => {
            assert!(
                angle < limits.0 || angle > limits.1,
                "joint {joint} at {angle}"
            );
        }
        other => panic!("{other:?}"),
    }
    // All joints zero: the tool along the forearm, J5 = 0.
    let (p, r) = s.forward(&[0.0; 6]);
    assert_eq!(
        s.solve(&p, &r, &[0.0; 6], false),
        Err(Failure::Singular { angle: 0.0 })
    );
}

#[test]
fn the_first_plate_to_assemble_is_on_top_of_the_stack() {
    let picks = stack::picks(Point3::new(1.0, 2.0, 5.0), &[10.0, 20.0, 30.0]);
    let z: Vec<f64> = picks.iter().map(|g| g.position.z).collect();
    assert_eq!(z, [65.0, 55.0, 35.0]);
    assert!(
        picks
            .iter()
            .all(|g| g.position.x == 1.0 && g.position.y == 2.0)
    );
    // Tool z straight down, x along the model's x.
    assert!((picks[0].rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    assert!((picks[0].rotation * Vector3::x() - Vector3::x()).norm() < 1e-12);
}

fn plate(outline: &[Point3]) -> PlateGeometry {
    let tol = GeometryTolerance {
        planarity: 0.1,
        angle: 0.5f64.to_radians(),
    };
    PlateGeometry::new("p", extrude(outline, 20.0, &[]).unwrap(), &tol).unwrap()
}

#[test]
fn a_plate_is_gripped_on_its_top_face_along_its_longest_bottom_edge() {
    // The longest bottom edge is the second, (100, 0) to (100, 300): x is
    // along it, not along the first edge.
    let g = plate(&[
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(100.0, 0.0, 0.0),
        Point3::new(100.0, 300.0, 0.0),
        Point3::new(0.0, 300.0, 0.0),
    ]);
    let x = stack::plate_x(&g);
    assert!((x - Vector3::y()).norm() < 1e-12, "{x}");
    let grip = stack::in_place(&g);
    assert!((grip.position - Point3::new(50.0, 150.0, 20.0)).norm() < 1e-9);
    assert!((grip.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    // The pick frame carried to the place is the grip frame in place.
    let pick = stack::picks(Point3::new(900.0, 0.0, 0.0), &[g.thickness])[0];
    let (r, t) = stack::stack_to_place(&pick, &grip);
    assert!((r * pick.position + t - grip.position).norm() < 1e-9);
    assert!((r * pick.rotation).angle_to(&grip.rotation) < 1e-12);
}

#[test]
fn the_engagement_is_the_joint_solids_extent_along_the_insertion() {
    let mut j = crate::joints::JointGeometry::new(crate::model::JointKind::Tenon);
    let cube = |z0: f64, z1: f64| Solid {
        vertices: vec![
            Point3::new(0.0, 0.0, z0),
            Point3::new(10.0, 0.0, z0),
            Point3::new(0.0, 10.0, z1),
        ],
        faces: vec![vec![0, 1, 2]],
    };
    j.add.push((0, cube(0.0, 25.0)));
    j.subtract.push((1, cube(-5.0, 20.0)));
    // Plate 0's own notch, for a part of plate 1: the other comb.
    j.subtract.push((0, cube(-100.0, -90.0)));
    let joints = [Same(Arc::new(j))];
    // Plate 0's part and the cavity for it in plate 1 span 30 mm along z;
    // plate 0's notch alone 10: either plate moving, 30.
    for plate in [0, 1] {
        assert!((engagement(&joints, plate, &-Vector3::z()) - 30.0).abs() < 1e-12);
        assert!((engagement(&joints, plate, &Vector3::x()) - 10.0).abs() < 1e-12);
    }
    // A dowel spans its length.
    let mut d = crate::joints::JointGeometry::new(crate::model::JointKind::Dowel);
    d.independent.push(cube(0.0, 60.0));
    assert!((engagement(&[Same(Arc::new(d))], 0, &Vector3::z()) - 60.0).abs() < 1e-12);
    assert_eq!(engagement(&[], 0, &Vector3::z()), 0.0);
}
