//! A newcomer's first hour (issue 15): the README's tour builds as
//! written, geometry mistakes are named for what they are, intent the
//! model ignores is warned, and errors come before their follow-ons.

mod common;

use common::{Project, examples};

fn box_xml() -> String {
    std::fs::read_to_string(examples().join("box/box.xml")).expect("examples/box/box.xml")
}

fn codes(d: &[serde_json::Value]) -> Vec<&str> {
    d.iter().map(|d| d["code"].as_str().unwrap()).collect()
}

fn find<'a>(d: &'a [serde_json::Value], code: &str) -> &'a serde_json::Value {
    d.iter()
        .find(|d| d["code"] == code)
        .unwrap_or_else(|| panic!("no {code} in {d:#?}"))
}

/// The ```plates block of the README's tour.
fn readme_tour() -> String {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let tour = readme
        .split("## A short tour of the language")
        .nth(1)
        .expect("the README has a tour");
    let block = tour
        .split("```plates\n")
        .nth(1)
        .and_then(|b| b.split("\n```").next())
        .expect("the tour has a ```plates block");
    format!("{block}\n")
}

#[test]
fn the_readme_tour_builds_as_written_beside_box_xml() {
    let tour = readme_tour();
    let p = Project::new(&[("tour.plates", &tour), ("box.xml", &box_xml())]);
    let d = p.diagnostics("tour.plates");
    assert!(d.is_empty(), "the tour does not build cleanly: {d:#?}");
    p.platesd(&["build", "tour.plates"]).success();
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.path("tour.out/model.json")).unwrap())
            .unwrap();
    // The tour names the contact types it uses, and only those.
    let mut used: Vec<&str> = model["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["type"].as_str().unwrap())
        .collect();
    used.sort();
    used.dedup();
    for t in &used {
        assert!(
            tour.contains(&format!("`{t}`")),
            "the tour does not name `{t}`"
        );
    }
    for t in [
        "face_to_face",
        "side_to_face",
        "side_to_side",
        "intersecting",
    ] {
        if !used.contains(&t) {
            assert!(
                !tour.contains(&format!("{t}:")),
                "the tour gives a joint to `{t}`, which the box does not have"
            );
        }
    }
    // It says which way `extrude` grows.
    assert!(tour.contains("grows"), "{tour}");
}

#[test]
fn a_lid_extruded_downwards_overlaps_the_walls_before_any_joint_message() {
    // The tour's lid with its outline reversed: it grows down into the walls.
    let src = "import \"box.xml\" as box;\n\
        plate floor = box.0;\n\
        plate lid = extrude(outline: [(0, 0, 400), (0, 400, 400), (500, 400, 400), (500, 0, 400)], thickness: 20);\n\
        module walls = [box.1, box.2, box.3, box.4];\n\
        sequence [floor, walls, lid];\n\
        contact(lid, box.2): default insertion direction((0, 0, -1));\n";
    let p = Project::new(&[("m.plates", src), ("box.xml", &box_xml())]);
    let d = p.diagnostics("m.plates");
    assert!(
        d.iter().all(|d| d["code"] == "P0502"),
        "only overlaps: {:?}",
        codes(&d)
    );
    assert_eq!(d.len(), 4, "the lid overlaps each wall: {d:#?}");
    let e = &d[0];
    assert_eq!(e["severity"], "error");
    assert_eq!(
        e["message"],
        "`lid` and `box.1` overlap by 20 mm (their solids intersect)"
    );
    let notes = e["notes"].to_string();
    assert!(notes.contains("check the outline's orientation"), "{notes}");
    assert!(
        notes.contains("`lid` grows from its outline towards (0, 0, -1)"),
        "{notes}"
    );
    assert_eq!(
        (e["line"].as_u64(), e["column"].as_u64()),
        (Some(3), Some(7))
    );
}

/// Two walls of the README's cabinet, `west` extruded into `north`'s end.
#[test]
fn walls_placed_the_wrong_way_overlap() {
    let src = "plate north = extrude(outline: [(0, 100, 0), (300, 100, 0), (300, 100, 300), (0, 100, 300)], thickness: 20);\n\
        plate west = extrude(outline: [(0, 0, 0), (0, 120, 0), (0, 120, 300), (0, 0, 300)], thickness: 20);\n";
    let p = Project::new(&[("m.plates", src)]);
    let d = p.diagnostics("m.plates");
    assert_eq!(codes(&d), ["P0502"], "{d:#?}");
    assert_eq!(
        d[0]["message"],
        "`west` and `north` overlap by 20 mm (their solids intersect)"
    );
}

#[test]
fn crossing_plates_are_not_an_overlap() {
    // An egg-crate crossing: each plate runs through the other.
    let src = "plate a = extrude(outline: [(0, -10, 0), (0, -10, 100), (200, -10, 100), (200, -10, 0)], thickness: 20);\n\
        plate b = extrude(outline: [(90, -100, 0), (90, 100, 0), (90, 100, 100), (90, -100, 100)], thickness: 20);\n\
        sequence [a, b];\n\
        contact(a, b): none;\n";
    let p = Project::new(&[("m.plates", src)]);
    let d = p.diagnostics("m.plates");
    assert!(!codes(&d).contains(&"P0502"), "{d:#?}");
}

#[test]
fn coincident_and_nested_plates_are_errors() {
    let slab = |name: &str, z: f64, t: f64| {
        format!(
            "plate {name} = extrude(outline: [(0, 0, {z}), (300, 0, {z}), (300, 100, {z}), (0, 100, {z})], thickness: {t});\n"
        )
    };
    for (second, depth) in [
        (slab("b", 0.0, 20.0), "20 mm"),
        (slab("b", 5.0, 10.0), "10 mm"),
    ] {
        let src = format!("{}{second}", slab("a", 0.0, 20.0));
        let p = Project::new(&[("m.plates", &src)]);
        let d = p.diagnostics("m.plates");
        assert_eq!(codes(&d), ["P0502"], "{src}: {d:#?}");
        assert_eq!(
            d[0]["message"],
            format!("`b` and `a` overlap by {depth} (their solids intersect)")
        );
        assert!(d[0]["notes"].to_string().contains("parallel"), "{d:#?}");
    }
}

#[test]
fn plates_far_from_the_origin_and_huge_tolerances_are_errors() {
    let far = "plate a = extrude(outline: [(1e12, 0, 0), (1000000000300, 0, 0), (1000000000300, 100, 0), (1e12, 100, 0)], thickness: 20);\n";
    let p = Project::new(&[("m.plates", far)]);
    let d = p.diagnostics("m.plates");
    assert_eq!(codes(&d), ["P0901"], "{d:#?}");
    assert!(
        d[0]["message"]
            .as_str()
            .unwrap()
            .contains("from the origin"),
        "{d:#?}"
    );
    let huge = "tolerance(distance: 1e308);\n\
        plate a = extrude(outline: [(0, 0, 0), (300, 0, 0), (300, 100, 0), (0, 100, 0)], thickness: 20);\n";
    let p = Project::new(&[("m.plates", huge)]);
    let d = p.diagnostics("m.plates");
    assert_eq!(codes(&d), ["P0212"], "{d:#?}");
    assert_eq!(d[0]["label"], "must be in [0 mm, 10 mm]");
}

#[test]
fn a_line_contact_is_called_a_line_contact() {
    // Two roof panels meeting at the ridge along a 300 mm line.
    let src = "plate left = extrude(outline: [(0, 0, 0), (-200, 0, 200), (-200, 300, 200), (0, 300, 0)], thickness: 20);\n\
        plate right = extrude(outline: [(0, 0, 0), (0, 300, 0), (200, 300, 200), (200, 0, 200)], thickness: 20);\n\
        contact(left, right): default;\n";
    let p = Project::new(&[("m.plates", src)]);
    let d = p.diagnostics("m.plates");
    let e = find(&d, "P0501");
    let notes = e["notes"].to_string();
    assert!(
        notes.contains(
            "they touch along a 300 mm line, not over a face; contacts need an overlapping face"
        ),
        "{notes}"
    );
    assert!(!notes.contains("apart"), "{notes}");
}

#[test]
fn a_negative_thickness_suggests_reversing_the_outline() {
    let src = "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: -20);\n";
    let p = Project::new(&[("m.plates", src)]);
    let d = p.diagnostics("m.plates");
    let e = find(&d, "P0212");
    assert!(
        e["notes"]
            .to_string()
            .contains("reverse the order of the outline's points"),
        "{e}"
    );
}

#[test]
fn joints_entries_for_absent_contact_types_are_warned() {
    let src = "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);\n\
        plate b = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thickness: 10);\n\
        joints {\n    face_to_face: dowel;\n    side_to_face: tenon(count: 2);\n}\n";
    let p = Project::new(&[("m.plates", src)]);
    let d = p.diagnostics("m.plates");
    assert_eq!(codes(&d), ["P0224"], "{d:#?}");
    let w = &d[0];
    assert_eq!(w["severity"], "warning");
    assert_eq!(w["line"], 5);
    assert_eq!(
        w["message"],
        "no contact of this model is `side_to_face`: the entry is not used"
    );
    assert!(w["notes"].to_string().contains("1 `face_to_face`"), "{w}");
}

#[test]
fn machine_and_robot_statements_are_used_not_warned() {
    let src = "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);\n\
        plate b = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thickness: 10);\n\
        machine router(post: linuxcnc, axes: 5, tool: 12mm, notch: tbone);\n\
        robot arm(model: abb_irb6400, base: (-1400, 0, 0), stack: (-1400, -1500, 0), approach: 100mm);\n";
    let p = Project::new(&[("m.plates", src)]);
    let d = p.diagnostics("m.plates");
    // P0225 ("checked but not used yet") is retired: both stages exist.
    assert!(codes(&d).iter().all(|c| *c != "P0225"), "{d:#?}");
    assert!(d.iter().all(|d| d["severity"] == "warning"), "{d:#?}");
    // The robot stage reads it: without a stack it has nothing to pick.
    let p = Project::new(&[("m.plates", &src.replace(", stack: (-1400, -1500, 0)", ""))]);
    assert_eq!(codes(&p.diagnostics("m.plates")), ["P0801"]);
}

#[test]
fn an_empty_file_and_a_model_without_contact_are_warned() {
    let p = Project::new(&[
        ("empty.plates", ""),
        (
            "apart.plates",
            "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);\n\
             plate b = extrude(outline: [(0, 0, 50), (100, 0, 50), (100, 100, 50), (0, 100, 50)], thickness: 10);\n",
        ),
    ]);
    let d = p.diagnostics("empty.plates");
    assert_eq!(codes(&d), ["P0307"], "{d:#?}");
    assert_eq!(d[0]["message"], "the file declares no plate");
    let d = p.diagnostics("apart.plates");
    let w = find(&d, "P0307");
    assert_eq!(
        w["message"],
        "no two of the model's 2 plates are in contact"
    );
    // Warnings only: the exit code stays 0.
    p.platesd(&["check", "empty.plates"]).success();
}

#[test]
fn an_error_is_printed_before_the_warning_that_follows_from_it() {
    let src = "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);\n\
        plate b = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thickness: 10);\n\
        sequence [a, bb];\n";
    let p = Project::new(&[("m.plates", src)]);
    assert_eq!(codes(&p.diagnostics("m.plates")), ["P0201", "P0206"]);
    let out = p.platesd(&["check", "m.plates"]);
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    let (e, w) = (
        stderr.find("error[P0201]").expect("P0201"),
        stderr.find("warning[P0206]").expect("P0206"),
    );
    assert!(e < w, "{stderr}");
}

#[test]
fn a_missing_file_under_json_is_a_json_diagnostic() {
    let p = Project::new(&[]);
    let out = p.platesd(&["check", "nope.plates", "--message-format", "json"]);
    let output = out.get_output();
    assert_eq!(output.status.code(), Some(2));
    assert!(
        output.stderr.is_empty(),
        "{:?}",
        String::from_utf8_lossy(&output.stderr)
    );
    let line = String::from_utf8(output.stdout.clone()).unwrap();
    let d: serde_json::Value = serde_json::from_str(line.trim()).expect("one JSON line");
    assert_eq!(d["code"], "P0001");
    assert_eq!(d["severity"], "error");
    assert_eq!(d["file"], "nope.plates");
    assert!(
        d["message"].as_str().unwrap().contains("nope.plates"),
        "{d}"
    );
}

#[test]
fn the_review_says_what_its_margins_and_parts_mean() {
    let p = Project::new(&[
        (
            "box.plates",
            &std::fs::read_to_string(examples().join("box/box.plates")).unwrap(),
        ),
        ("box.xml", &box_xml()),
    ]);
    p.platesd(&["build", "box.plates"]).success();
    let report = std::fs::read_to_string(p.path("box.out/report.md")).unwrap();
    // The lid's step is held to one vector by `direction(…)`.
    let lid = report
        .lines()
        .find(|l| l.starts_with("| 5 | `sequence` | `lid`"))
        .expect("the lid's step");
    assert!(lid.ends_with("| fixed (`direction`) |"), "{lid}");
    // The floor loses the 12 notches of its four dovetails, 0.192 dm³.
    let floor = report
        .lines()
        .skip_while(|l| !l.starts_with("## Parts per plate"))
        .find(|l| l.starts_with("| `floor` |"))
        .expect("the floor's parts");
    assert_eq!(floor, "| `floor` | 4 | 0 | 12 | 0 | 0 | 0 | 0 | 192000 |");
    // Areas in mm², as in the contacts table, hover and model.json.
    assert!(report.contains("| area (mm²) |"), "{report}");
    assert!(!report.contains("(m²)"), "{report}");
}

#[test]
fn a_margin_of_zero_is_marked_in_the_review() {
    let slab = |name: &str, z: f64| {
        format!(
            "plate {name} = extrude(outline: [(0, 0, {z}), (100, 0, {z}), (100, 100, {z}), (0, 100, {z})], thickness: 10);\n"
        )
    };
    let src = format!(
        "{}{}sequence [a, b];\ncontact(a, b): default insertion cone((0, 0, -1), 0.01deg);\n",
        slab("a", 0.0),
        slab("b", 10.0)
    );
    let p = Project::new(&[("m.plates", &src)]);
    p.platesd(&["build", "m.plates"]).success();
    let report = std::fs::read_to_string(p.path("m.out/report.md")).unwrap();
    let step = report
        .lines()
        .find(|l| l.starts_with("| 1 | `sequence`"))
        .expect("the step");
    assert!(step.ends_with("| 0.0° ⚠ |"), "{step}");
    assert!(report.contains("⚠ margin 0°"), "{report}");
}
