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
        .filter(|d| d.is_error() && d.code.0.starts_with("P03"))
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

dataset!(cross_corners, "type_plates_name_cross_corners.xml", plates: 20, discarded: 0);
dataset!(
    cross_square_reciprocal_two_sides,
    "type_plates_name_cross_square_reciprocal_two_sides.xml",
    plates: 24,
    discarded: 0
);
// Key plates cross two main plates along lines 10–15° apart: no order
// keeps both crossings, and `auto` gives these up (P0305).
dataset!(cross_vda_hexshell, "type_plates_name_cross_vda_hexshell.xml", plates: 143, discarded: 97);
dataset!(hexbox_and_corner, "type_plates_name_hexbox_and_corner.xml", plates: 11, discarded: 0);
dataset!(
    joint_linking_vidychapel_one_layer,
    "type_plates_name_joint_linking_vidychapel_one_layer.xml",
    plates: 42,
    discarded: 20
);
dataset!(
    side_to_side_edge_inplane_hexshell,
    "type_plates_name_side_to_side_edge_inplane_hexshell.xml",
    plates: 23,
    discarded: 0
);
dataset!(
    side_to_side_edge_inplane_hilti_9_quads,
    "type_plates_name_side_to_side_edge_inplane_hilti_9_quads.xml",
    plates: 9,
    discarded: 0
);
dataset!(
    side_to_side_edge_outofplane_box,
    "type_plates_name_side_to_side_edge_outofplane_box.xml",
    plates: 6,
    discarded: 0
);
dataset!(
    side_to_side_edge_outofplane_tetra,
    "type_plates_name_side_to_side_edge_outofplane_tetra.xml",
    plates: 4,
    discarded: 0
);
dataset!(
    top_to_side_and_side_to_side_outofplane_annen_box,
    "type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box.xml",
    plates: 4,
    discarded: 0
);
dataset!(top_to_side_box, "type_plates_name_top_to_side_box.xml", plates: 6, discarded: 0);
dataset!(top_to_side_pairs, "type_plates_name_top_to_side_pairs.xml", plates: 18, discarded: 0);
dataset!(top_to_top_pairs, "type_plates_name_top_to_top_pairs.xml", plates: 24, discarded: 0);

/// The closed icosahedron cannot be planned with the default out-of-plane
/// `side_to_side` domains: a plate closing on two placed edges must come
/// in along its own normal, outside every edge's wedge, and with one
/// contact kept its path crosses a neighbour. `auto` says so (P0306) for
/// each of the 20 plates, and the steps stay in the written order.
#[test]
fn the_closed_icosahedron_has_no_order_and_auto_says_why() {
    let path = datasets().join("type_plates_name_side_to_side_edge_outofplane_icosahedron.xml");
    let text = format!("import \"{}\" as m;\nsequence auto;\n", path.display());
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/real_structures_ico.plates");
    let snapshot = Engine::new().solve(&source, &text, &DiskFiles, &mut Timings::default());
    let s = &snapshot.solution;
    let errors: Vec<&Diagnostic> = s
        .diagnostics
        .iter()
        .filter(|d| d.code == platesd::diagnostics::code::NO_ASSEMBLY_ORDER)
        .collect();
    assert_eq!(errors.len(), 1, "{:#?}", s.diagnostics);
    assert_eq!(errors[0].related.len(), 20);
    let assembly = s.assembly.as_ref().expect("an assembly");
    assert_eq!(assembly.plans[0].stuck.len(), 20);
    assert_eq!(assembly.steps.len(), 19);
    assert_eq!(assembly.plans[0].order, (0..20).collect::<Vec<_>>());
}
