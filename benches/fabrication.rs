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

use platesd::assembly::{domains::default_domain, solve};
use platesd::fabrication::{self, post};
use platesd::geometry::Vector3;
use platesd::import::{Format, import};
use platesd::joints::{JointContext, JointGeometry, PlateContours, PlateEdit, generate};
use platesd::model::params::{Checked, ParamValue};
use platesd::model::plate::{GeometryTolerance, PlateGeometry};
use platesd::model::{ContactType, Joint, JointKind, Machine, Tolerance};
use platesd::topology::{Contact, detect};

fn main() {
    divan::main();
}

const HEXSHELL_XML: &[u8] = include_bytes!("data/hexshell.xml");

struct Shell {
    plates: Vec<PlateGeometry>,
    contacts: Vec<Contact>,
    insertions: Vec<Vector3>,
    joints: Vec<Joint>,
    /// Whether each contact's joint fits and cuts into no other.
    accepted: Vec<bool>,
    tolerance: Tolerance,
}

/// One 20 mm piece, for edges too short for the default pattern.
fn small(kind: JointKind) -> Joint {
    let pick: &[(&'static str, f64)] = match kind {
        JointKind::Tenon => &[("width", 20.0)],
        JointKind::Dovetail | JointKind::Finger => &[("count", 1.0), ("width", 20.0)],
        JointKind::Dowel => &[("radius", 3.0)],
        JointKind::Halflap => &[],
    };
    let mut args = Checked::default();
    for (name, v) in pick {
        let name = kind
            .schema()
            .iter()
            .find(|p| p.name == *name)
            .expect("a parameter")
            .name;
        args.values
            .insert(name, (ParamValue::Number(*v), Default::default()));
        args.given.insert(name);
    }
    Joint { kind, args }
}

fn context<'a>(s: &'a Shell, index: usize, joint: &'a Joint) -> JointContext<'a> {
    let c = &s.contacts[index];
    JointContext {
        index,
        contact: c,
        joint,
        a: &s.plates[c.a],
        b: &s.plates[c.b],
        moving: c.b,
        insertion: s.insertions[index],
        first: c.a,
        tolerance: &s.tolerance,
    }
}

fn edits_of(index: usize, g: JointGeometry) -> impl Iterator<Item = PlateEdit> {
    g.edits.into_iter().map(move |(plate, edit)| PlateEdit {
        plate,
        contact: index,
        edit,
    })
}

fn shell() -> Shell {
    let tol = GeometryTolerance::default();
    let plates: Vec<PlateGeometry> = import(Format::Xml, HEXSHELL_XML, 1.0)
        .expect("the example imports")
        .into_iter()
        .map(|p| PlateGeometry::new("shell", p.loops.expect("valid loops"), &tol).expect("valid"))
        .collect();
    let tolerance = Tolerance::default();
    let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
    let contacts = detect(&refs, &tolerance);
    let insertions = contacts
        .iter()
        .map(|c| {
            solve(&default_domain(c, c.b, &refs))
                .expect("a domain")
                .vector
        })
        .collect();
    let mut s = Shell {
        plates,
        contacts,
        insertions,
        joints: Vec::new(),
        accepted: Vec::new(),
        tolerance,
    };
    let mut edits: Vec<PlateEdit> = Vec::new();
    s.joints = s
        .contacts
        .iter()
        .map(|c| Joint {
            kind: c.kind.default_joint(),
            args: Checked::default(),
        })
        .collect();
    s.accepted = vec![false; s.contacts.len()];
    // The crossing plates first: where they link two plates, their
    // half-laps are the joint, and a finger on the same side is refused.
    let mut order: Vec<usize> = (0..s.contacts.len()).collect();
    order.sort_by_key(|&i| s.contacts[i].kind != ContactType::Intersecting);
    for index in order {
        let kind = s.contacts[index].kind.default_joint();
        let default = Joint {
            kind,
            args: Checked::default(),
        };
        let mut joint = default.clone();
        let mut built = generate(&context(&s, index, &joint));
        if built
            .as_ref()
            .is_err_and(|e| matches!(e.code.0, "P0601" | "P0602"))
        {
            joint = small(kind);
            built = generate(&context(&s, index, &joint));
        }
        let accepted = match built {
            Ok(g) => {
                let mut tried = edits.clone();
                tried.extend(edits_of(index, g));
                let c = &s.contacts[index];
                let fits = [c.a, c.b]
                    .into_iter()
                    .all(|p| PlateContours::with_edits(&s.plates[p], p, &tried).is_ok());
                if fits {
                    edits = tried;
                }
                fits
            }
            Err(_) => false,
        };
        s.joints[index] = joint;
        s.accepted[index] = accepted;
    }
    s
}

/// Every contact's joint, then every plate's contours: the joints stage.
fn joints(s: &Shell) -> Vec<PlateContours> {
    let mut edits = Vec::new();
    for index in 0..s.contacts.len() {
        let built = generate(&context(s, index, &s.joints[index]));
        if let (Ok(g), true) = (built, s.accepted[index]) {
            edits.extend(edits_of(index, g));
        }
    }
    s.plates
        .iter()
        .enumerate()
        .map(|(p, g)| PlateContours::with_edits(g, p, &edits).expect("no overlap"))
        .collect()
}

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
