//! The fabrication stage (toolpaths) and the G-code post-processor:
//!
//! - `hexshell_toolpaths_and_programs`: the 143-plate IBOIS hexshell
//!   (`benches/data/hexshell.xml`), its final contours built as in
//!   `benches/joints.rs` (each contact's joint, those that cut into no
//!   other), then every plate's plan and its linuxcnc program; target well
//!   under 50 ms (the paper: 10.3 s for 1,440 notches);
//! - `grid_1568_toolpaths_and_programs`: the generated two-layer model of
//!   `benches/common` at 28 × 28 (1,568 plates, dowels and fingers), solved
//!   once, then the fabrication stage and every program; target well under
//!   500 ms.
//!
//! Run with `cargo bench --bench fabrication`; figures in docs/benchmarks.md.

use std::sync::Arc;

mod common;

use platesd::fabrication::{self, post};
use platesd::joints::PlateContours;
use platesd::model::Machine;

fn main() {
    divan::main();
}

use common::hexshell::{joints, shell};

/// Every plate's plan and program.
fn fabricate(contours: &[Arc<PlateContours>], machine: &Machine) -> usize {
    let planned = fabrication::plan_contours(contours, machine, 0.5f64.to_radians());
    let mut bytes = 0;
    for (i, p) in planned.iter().enumerate() {
        if let Some(plan) = &p.plan {
            bytes +=
                post::program(plan, machine, &format!("m.{i}"), "hexshell.plates", i + 1).len();
        }
    }
    bytes
}

#[divan::bench(sample_count = 20)]
fn hexshell_toolpaths_and_programs(bencher: divan::Bencher) {
    let s = shell();
    let contours: Vec<Arc<PlateContours>> = joints(&s).into_iter().map(Arc::new).collect();
    let machine = Machine::default();
    let planned = fabrication::plan_contours(&contours, &machine, 0.5f64.to_radians());
    let plans: Vec<_> = planned.iter().filter_map(|p| p.plan.as_ref()).collect();
    let notches: usize = plans.iter().map(|p| p.notches).sum();
    eprintln!(
        "hexshell: {} plates, {} planned, {notches} notches, {} refused",
        contours.len(),
        plans.len(),
        planned.len() - plans.len()
    );
    bencher.bench(|| fabricate(&contours, &machine));
}

#[divan::bench(sample_count = 10)]
fn grid_1568_toolpaths_and_programs(bencher: divan::Bencher) {
    // 28 × 28 × 2 = 1,568 plates; 4 × 4 × 2 when the benchmarks run as
    // tests (a debug build).
    let side = if cfg!(debug_assertions) { 4 } else { 28 };
    let text = format!("{}machine router(tool: 6mm);\n", common::model(side));
    let mut timings = platesd::solve::Timings::default();
    let parsed = platesd::solve::parse(&text, &mut timings);
    let solution = platesd::solve::solve(parsed, &Default::default(), &mut timings);
    let (Some(contacts), Some(joints)) = (&solution.contacts, &solution.joints) else {
        panic!("the grid model solves: {:?}", solution.diagnostics.first());
    };
    let fab = solution.fabrication.as_ref().expect("planned");
    let planned = fab.plates.iter().filter(|p| p.is_some()).count();
    eprintln!(
        "grid: {} plates, {planned} planned",
        solution.model.plates.len()
    );
    bencher.bench(|| {
        let (f, _, _, _) = fabrication::plan(
            &solution.model,
            contacts,
            joints,
            &fabrication::Memo::default(),
        );
        let mut bytes = 0;
        for (i, plan) in f.plates.iter().enumerate() {
            if let Some(plan) = plan {
                bytes += post::program(
                    plan,
                    &f.machine,
                    &solution.model.plates[i].name,
                    "grid.plates",
                    i + 1,
                )
                .len();
            }
        }
        bytes
    });
}
