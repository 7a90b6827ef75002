//! Assembly end to end: steps, insertion vectors, and the diagnostics that
//! explain a step that cannot be made (P03xx, P0501).

mod common;

use common::Project;

/// A 100 × 100 plate `name` of thickness 10 whose bottom face is at `z`,
/// offset by `x` along x.
fn slab(name: &str, x: f64, z: f64) -> String {
    format!(
        "plate {name} = extrude(outline: [({x}, 0, {z}), ({}, 0, {z}), ({}, 100, {z}), ({x}, 100, {z})], thickness: 10);\n",
        x + 100.0,
        x + 100.0
    )
}

fn solve(src: &str) -> (Vec<serde_json::Value>, Option<serde_json::Value>) {
    let p = Project::new(&[("m.plates", src)]);
    let diagnostics = p.diagnostics("m.plates");
    let out = p.platesd(&["build", "m.plates", "--quiet"]);
    let model = if out.get_output().status.success() {
        Some(
            serde_json::from_str(&std::fs::read_to_string(p.path("m.out/model.json")).unwrap())
                .unwrap(),
        )
    } else {
        None
    };
    (diagnostics, model)
}

fn at(src: &str, needle: &str) -> (u64, u64) {
    let offset = src
        .rfind(needle)
        .unwrap_or_else(|| panic!("{needle} not in source"));
    let before = &src[..offset];
    (
        before.matches('\n').count() as u64 + 1,
        before.rsplit('\n').next().unwrap().chars().count() as u64 + 1,
    )
}

fn find<'a>(d: &'a [serde_json::Value], code: &str) -> &'a serde_json::Value {
    d.iter()
        .find(|d| d["code"] == code)
        .unwrap_or_else(|| panic!("no {code} in {d:#?}"))
}

#[test]
fn three_stacked_plates_go_straight_down_with_a_margin_of_90_degrees() {
    // One central dowel per contact would put both dowels in one hole of
    // `b` (P0606): the upper contact's two dowels stand on a circle.
    let src = format!(
        "{}{}{}sequence [a, b, c];\ncontact(b, c): dowel(count: 2, circle: 40);\n",
        slab("a", 0.0, 0.0),
        slab("b", 0.0, 10.0),
        slab("c", 0.0, 20.0)
    );
    let (d, model) = solve(&src);
    assert!(d.is_empty(), "{d:#?}");
    let model = model.unwrap();
    let contacts = model["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 2);
    assert!(contacts.iter().all(|c| c["type"] == "face_to_face"));
    let steps = model["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2);
    for s in steps {
        assert_eq!(s["insertion"], serde_json::json!([0.0, 0.0, -1.0]));
        assert_eq!(s["margin_deg"], 90.0);
    }
    assert_eq!(steps[1]["moving"], serde_json::json!(["c"]));
    assert_eq!(steps[1]["fixed"], serde_json::json!(["a", "b"]));
    assert_eq!(contacts[1]["step"], 2);
}

/// Paper Fig. 6: joints chosen without the assembly in mind block it. A
/// shelf inserted last into a box of four walls, with through-tenons into
/// all four: each tenon must travel towards its wall, and the walls face
/// each other in pairs, so no direction is left.
const BOX_SHELF: &str = "
plate floor = extrude(outline: [(0, 0, 0), (300, 0, 0), (300, 100, 0), (0, 100, 0)], thickness: 20);
plate west = extrude(outline: [(0, 0, 20), (0, 100, 20), (0, 100, 300), (0, 0, 300)], thickness: 20);
plate east = extrude(outline: [(300, 0, 20), (300, 0, 300), (300, 100, 300), (300, 100, 20)], thickness: 20);
plate south = extrude(outline: [(20, 0, 20), (20, 0, 300), (280, 0, 300), (280, 0, 20)], thickness: 20);
plate north = extrude(outline: [(20, 100, 20), (280, 100, 20), (280, 100, 300), (20, 100, 300)], thickness: 20);
plate shelf = extrude(outline: [(20, 20, 150), (280, 20, 150), (280, 80, 150), (20, 80, 150)], thickness: 20);
";

#[test]
fn the_papers_blocking_situation_is_an_error_at_the_moving_plate() {
    let src = format!("{BOX_SHELF}sequence [floor, west, east, south, north, shelf];\n");
    let (d, model) = solve(&src);
    assert!(model.is_none());
    let e = find(&d, "P0301");
    assert_eq!(
        (e["line"].as_u64().unwrap(), e["column"].as_u64().unwrap()),
        at(&src, "shelf]")
    );
    let message = e["message"].as_str().unwrap();
    assert!(
        message.contains("`shelf`") && message.contains("[floor, west, east, south, north]"),
        "{message}"
    );
    let label = e["label"].as_str().unwrap();
    for wall in ["west", "east", "south", "north"] {
        assert!(
            label.contains(&format!("(shelf, {wall}) side_to_face")),
            "{label}"
        );
    }
    // Each contact of the conflict points at its source: here the plates'
    // declarations, since the domains are the defaults.
    assert!(e["related"].as_array().unwrap().len() >= 4, "{e}");
    let notes: Vec<&str> = e["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes
            .iter()
            .any(|n| n.starts_with("discarding contact (shelf, ")),
        "{notes:?}"
    );
}

/// A plate `c` bridging `a` and `b`, with a forced direction on each of its
/// two contacts.
fn bridge(extra: &str) -> String {
    format!(
        "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(200, 0, 0), (300, 0, 0), (300, 100, 0), (200, 100, 0)], thickness: 10);
plate c = extrude(outline: [(0, 0, 10), (300, 0, 10), (300, 100, 10), (0, 100, 10)], thickness: 10);
sequence [a, b, c];
contact(c, a): default insertion direction((0, 0, -1));
{extra}"
    )
}

#[test]
fn two_forced_directions_that_disagree_conflict() {
    let src = bridge("contact(c, b): default insertion direction((1, 0, -1));\n");
    let (d, _) = solve(&src);
    let e = find(&d, "P0301");
    assert_eq!(
        (e["line"].as_u64().unwrap(), e["column"].as_u64().unwrap()),
        at(&src, "c];")
    );
    let related: Vec<(u64, u64)> = e["related"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["line"].as_u64().unwrap(), r["column"].as_u64().unwrap()))
        .collect();
    assert!(
        related.contains(&at(&src, "direction((0, 0, -1))")),
        "{related:?}"
    );
    assert!(
        related.contains(&at(&src, "direction((1, 0, -1))")),
        "{related:?}"
    );
    let notes = e["notes"].to_string();
    assert!(
        notes.contains("discarding contact (c, b) makes the step feasible"),
        "{notes}"
    );
}

#[test]
fn discarding_a_conflicting_contact_makes_the_step_feasible() {
    let src = bridge("contact(c, b): none;\n");
    let (d, model) = solve(&src);
    assert!(d.iter().all(|d| d["severity"] != "error"), "{d:#?}");
    let model = model.unwrap();
    let last = model["steps"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last["moving"], serde_json::json!(["c"]));
    assert_eq!(last["insertion"], serde_json::json!([0.0, 0.0, -1.0]));
    assert_eq!(last["contacts"].as_array().unwrap().len(), 1);
}

#[test]
fn a_custom_cone_steers_the_insertion() {
    let src = format!(
        "{}{}sequence [a, b];\ncontact(a, b): default insertion cone((0, 1, -1), 10deg);\n",
        slab("a", 0.0, 0.0),
        slab("b", 0.0, 10.0)
    );
    let (d, model) = solve(&src);
    assert!(d.is_empty(), "{d:#?}");
    let step = &model.unwrap()["steps"][0];
    let v: Vec<f64> = step["insertion"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (v[0]).abs() < 1e-6 && (v[1] - h).abs() < 1e-6 && (v[2] + h).abs() < 1e-6,
        "{v:?}"
    );
    assert!((step["margin_deg"].as_f64().unwrap() - 10.0).abs() < 1e-6);
}

#[test]
fn a_step_touching_nothing_needs_a_temporary_support() {
    let src = format!(
        "{}{}sequence [a, b];\n",
        slab("a", 0.0, 0.0),
        slab("b", 500.0, 0.0)
    );
    let (d, model) = solve(&src);
    let w = find(&d, "P0302");
    assert_eq!(w["severity"], "warning");
    assert_eq!(
        (w["line"].as_u64().unwrap(), w["column"].as_u64().unwrap()),
        at(&src, "b];")
    );
    let model = model.expect("a warning does not fail the build");
    assert_eq!(model["steps"][0]["insertion"], serde_json::Value::Null);
}

#[test]
fn a_margin_under_one_degree_is_a_warning() {
    let src = format!(
        "{}{}sequence [a, b];\ncontact(a, b): default insertion cone((0, 0, -1), 0.5deg);\n",
        slab("a", 0.0, 0.0),
        slab("b", 0.0, 10.0)
    );
    let (d, model) = solve(&src);
    let w = find(&d, "P0303");
    assert_eq!(w["severity"], "warning");
    assert!(model.is_some());
}

#[test]
fn a_placed_plate_in_the_way_blocks_the_insertion() {
    // `lid` floats above the table and is placed first; `top` then must
    // land on the table straight down, through the lid. (With its default
    // hemisphere, `top` would slide in sideways under the lid instead.)
    let src = format!(
        "{}{}{}sequence [table, lid, top];\ncontact(table, top): default insertion direction((0, 0, -1));\n",
        slab("table", 0.0, 0.0),
        slab("lid", 0.0, 100.0),
        slab("top", 0.0, 10.0)
    );
    let (d, _) = solve(&src);
    let e = find(&d, "P0304");
    assert_eq!(
        (e["line"].as_u64().unwrap(), e["column"].as_u64().unwrap()),
        at(&src, "top];")
    );
    assert!(
        e["message"]
            .as_str()
            .unwrap()
            .contains("`lid` is in the way"),
        "{e}"
    );
}

#[test]
fn a_contact_statement_for_plates_apart_gives_their_distance() {
    let src = format!(
        "{}{}sequence [a, b];\ncontact(a, b): none;\n",
        slab("a", 0.0, 0.0),
        slab("b", 150.0, 0.0)
    );
    let (d, _) = solve(&src);
    let e = find(&d, "P0501");
    assert_eq!(
        (e["line"].as_u64().unwrap(), e["column"].as_u64().unwrap()),
        at(&src, "contact(a, b)")
    );
    let notes = e["notes"].to_string();
    assert!(notes.contains("50.00 mm apart"), "{notes}");
}

#[test]
fn a_joint_that_does_not_fit_the_detected_contact_type_is_an_error() {
    let src = format!(
        "{}{}sequence [a, b];\ncontact(a, b): tenon(count: 2);\n",
        slab("a", 0.0, 0.0),
        slab("b", 0.0, 10.0)
    );
    let (d, _) = solve(&src);
    let e = find(&d, "P0215");
    assert_eq!(
        (e["line"].as_u64().unwrap(), e["column"].as_u64().unwrap()),
        at(&src, "tenon(count")
    );
}

#[test]
fn report_md_lists_contacts_and_steps() {
    let src = format!(
        "{}{}sequence [a, b];\n",
        slab("a", 0.0, 0.0),
        slab("b", 0.0, 10.0)
    );
    let p = Project::new(&[("m.plates", &src)]);
    p.platesd(&["build", "m.plates"]).success();
    let report = std::fs::read_to_string(p.path("m.out/report.md")).unwrap();
    insta::assert_snapshot!(report);
}

#[test]
fn a_plate_crossing_two_placed_plates_along_different_lines_cannot_be_slotted() {
    let src = "
plate a = extrude(outline: [(20, -5, 0), (20, -5, 100), (60, -5, 100), (60, -5, 0)], thickness: 10);
plate b = extrude(outline: [(150, -30, 0), (150, 30, 0), (150, 30, 100), (150, -30, 100)], thickness: 10);
plate c = extrude(outline: [(0, -50, 40), (200, -50, 40), (200, 50, 40), (0, 50, 40)], thickness: 20);
sequence [a, b, c];
";
    let (d, _) = solve(src);
    let e = find(&d, "P0301");
    assert_eq!(
        (e["line"].as_u64().unwrap(), e["column"].as_u64().unwrap()),
        at(src, "c];")
    );
    let label = e["label"].as_str().unwrap();
    assert!(
        label.contains("(c, a) intersecting") && label.contains("(c, b) intersecting"),
        "{label}"
    );
    // Crossing only one of them, it slides in along that crossing line.
    let (d, model) = solve(&src.replace("sequence [a, b, c];", "sequence [a, c, b];"));
    assert!(d.iter().all(|d| d["severity"] != "error"), "{d:#?}");
    let steps = model.expect("it builds")["steps"].clone();
    assert_eq!(steps[0]["moving"], serde_json::json!(["c"]));
    assert_eq!(
        steps[0]["margin_deg"], 180.0,
        "a forced direction: no inequality bounds it"
    );
}

/// The 30 corners of the icosahedron dataset (its plates' contacts).
const ICOSAHEDRON_EDGES: [(usize, usize); 30] = [
    (0, 1),
    (0, 4),
    (0, 6),
    (1, 2),
    (1, 5),
    (2, 3),
    (2, 9),
    (3, 4),
    (3, 8),
    (4, 7),
    (5, 15),
    (5, 19),
    (6, 15),
    (6, 16),
    (7, 16),
    (7, 17),
    (8, 17),
    (8, 18),
    (9, 18),
    (9, 19),
    (10, 11),
    (10, 14),
    (10, 15),
    (11, 12),
    (11, 16),
    (12, 13),
    (12, 17),
    (13, 14),
    (13, 18),
    (14, 19),
];

#[test]
fn auto_warns_of_discarded_contacts_and_errs_without_an_order() {
    let ds = common::datasets();
    let chapel = format!(
        "tolerance(planarity: 2.5mm, angle: 1.5deg);\nimport \"{}\" as m;\nsequence auto;\n",
        ds.join("type_plates_name_joint_linking_vidychapel_one_layer.xml")
            .display()
    );
    let p = Project::new(&[("m.plates", &chapel)]);
    let d = p.diagnostics("m.plates");
    let w = find(&d, "P0305");
    assert_eq!(w["severity"], "warning");
    assert_eq!(
        (w["line"].as_u64(), w["column"].as_u64()),
        (Some(3), Some(10))
    );
    assert_eq!(w["related"].as_array().unwrap().len(), 20);
    // The closed icosahedron with every corner's fingers written: a plate
    // closing on two placed mitred corners can only come in along its own
    // normal, outside both corners' domains, and `auto` gives up no
    // contact the file writes to let it in along its normal.
    let mut ico = format!(
        "import \"{}\" as m;\nsequence auto;\n",
        ds.join("type_plates_name_side_to_side_edge_outofplane_icosahedron.xml")
            .display()
    );
    for (a, b) in ICOSAHEDRON_EDGES {
        ico.push_str(&format!("contact(m.{a}, m.{b}): finger;\n"));
    }
    let p = Project::new(&[("m.plates", &ico)]);
    let d = p.diagnostics("m.plates");
    let e = find(&d, "P0306");
    assert_eq!(e["severity"], "error");
    assert_eq!(e["related"].as_array().unwrap().len(), 20);
}
