//! The robot stage (src/robot/, paper 5.3): one 13-plate arch module of
//! `examples/arch/arch.plates` (`arch_1`), every plate's ten frames solved
//! by the arm's inverse kinematics (130 poses), limits, continuity and the
//! engagement depths checked; from an empty memo, so nothing is reused.
//! Target well under 20 ms (the paper: 3.2 s for 169 planes).
//!
//! Run with `cargo bench --bench robot`; figures in docs/benchmarks.md.

use platesd::model::GeometryBytes;
use platesd::robot::{RobotMemo, plan};
use platesd::solve::{self, Solution, Timings};

fn main() {
    divan::main();
}

const ARCH: &str = include_str!("../examples/arch/arch.plates");

/// The arch solved up to its solids (and its robot program, which the
/// benchmark computes again).
fn arch() -> Solution {
    let mut t = Timings::default();
    let parsed = solve::parse(ARCH, &mut t);
    let s = solve::solve(parsed, &GeometryBytes::new(), &mut t);
    assert!(!s.has_errors(), "{:?}", s.diagnostics);
    let robot = s.robot.as_ref().expect("the arch's program");
    assert_eq!(robot.programs[0].plates.len(), 13);
    s
}

#[divan::bench]
fn arch_module_13_plates(bencher: divan::Bencher) {
    let s = arch();
    let (contacts, assembly, joints) = (
        s.contacts.as_deref().unwrap(),
        s.assembly.as_ref().unwrap(),
        s.joints.as_deref().unwrap(),
    );
    bencher.bench(|| {
        let (programs, _, _, work) =
            plan(&s.model, contacts, assembly, joints, &RobotMemo::default());
        assert_eq!(work.runs, 1);
        programs
    });
}
