//! Real structures end to end (issue 9): each IBOIS dataset, imported with
//! `sequence auto;` and nothing else, is planned into n − 1 feasible steps.
//!
//! The assembly is asserted on its own: whether the default joints of
//! every contact fit is another stage's business (and another test's), so
//! joint diagnostics are ignored here.

mod common;

use std::path::Path;

use common::datasets;
use platesd::diagnostics::Diagnostic;
use platesd::engine::{DiskFiles, Engine};
use platesd::solve::Timings;

/// What planning one dataset gave.
#[derive(Debug, PartialEq)]
struct Planned {
    plates: usize,
    steps: usize,
    discarded: usize,
}

/// The codes of the assembly stage (P03xx): any error among them means a
/// step that cannot be made.
fn assembly_errors(diagnostics: &[Diagnostic]) -> Vec<String> {
    diagnostics
        .iter()
        .filter(|d| d.is_error() && d.code.starts_with("P03"))
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect()
}

fn plan(file: &str) -> Planned {
    // The vidychapel's faces are planar to 2.5 mm only, and its contacts
    // meet within 1.5° (its own tolerances; see tests/joints.rs).
    let tolerance = if file.contains("vidychapel") {
        "tolerance(planarity: 2.5mm, angle: 1.5deg);\n"
    } else {
        ""
    };
    let path = datasets().join(file);
    let text = format!(
        "{tolerance}import \"{}\" as m;\nsequence auto;\n",
        path.display()
    );
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/real_structures.plates");
    let mut engine = Engine::new();
    let snapshot = engine.solve(&source, &text, &DiskFiles, &mut Timings::default());
    let s = &snapshot.solution;
    let errors = assembly_errors(&s.diagnostics);
    assert!(errors.is_empty(), "{file}: {errors:#?}");
    let assembly = s
        .assembly
        .as_ref()
        .unwrap_or_else(|| panic!("{file}: no assembly: {:#?}", s.diagnostics));
    assert_eq!(assembly.plans.len(), 1, "{file}: one planned module");
    let plan = &assembly.plans[0];
    assert!(plan.stuck.is_empty(), "{file}: stuck {:?}", plan.stuck);
    // Every step has an insertion vector, except those whose plate touches
    // nothing placed (a dataset of separate pairs).
    for step in &assembly.steps {
        assert!(
            step.insertion.is_some() || step.contacts.is_empty(),
            "{file}: step {} has no insertion",
            step.step.index
        );
    }
    Planned {
        plates: s.model.plates.len(),
        steps: assembly.steps.len(),
        discarded: plan.discarded.len(),
    }
}

macro_rules! dataset {
    ($name:ident, $file:literal, plates: $n:expr, discarded: $d:expr) => {
        #[test]
        fn $name() {
            let got = plan($file);
            assert_eq!(
                got,
                Planned {
                    plates: $n,
                    steps: $n - 1,
                    discarded: $d,
                },
                "{}",
                $file
            );
        }
    };
}
