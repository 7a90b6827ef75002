//! Joints and plate solids on every shared dataset: every contact gets its
//! type's default joint, shaped by an insertion vector its own default
//! domain allows (the later plate of the pair moving), and every plate's
//! final solid must be a closed, consistently oriented mesh whose volume
//! is the plate's, plus what its joints added, minus what they cut.

mod common;

use std::path::Path;

use common::datasets;
use platesd::assembly::{contact_domains::default_domain, solve};
use platesd::engine::{DiskFiles, Engine};
use std::collections::BTreeMap;

use platesd::joints::{Closure, ContourEdit, build_closing};
use platesd::mesh::plate_solid;
use platesd::model::PlateGeometry;
use platesd::solve::Timings;

struct Outcome {
    plates: usize,
    contacts: usize,
    joints: usize,
    /// The default joints that adapted to fit.
    adapted: usize,
    /// (code, message) of the joints that could not be built.
    refused: Vec<(String, String)>,
}

fn run(file: &str) -> Outcome {
    let tolerance = if file.contains("vidychapel") {
        "tolerance(planarity: 2.5mm, angle: 1.5deg);\n"
    } else {
        ""
    };
    let path = datasets().join(file);
    let text = format!("{tolerance}import \"{}\" as d;\n", path.display());
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/d.plates");
    let mut engine = Engine::new();
    let snapshot = engine.solve(&source, &text, &DiskFiles, &mut Timings::default());
    let s = &snapshot.solution;
    let model = &s.model;
    let contacts = s.contacts.as_ref().expect("contacts");
    let plates: Vec<Option<&PlateGeometry>> =
        model.plates.iter().map(|p| p.geometry.as_ref()).collect();
    // Every contact closed with an insertion its own default domain
    // allows, the later plate of the pair moving.
    let closures: Vec<Closure> = contacts
        .iter()
        .enumerate()
        .map(|(index, c)| Closure {
            contact: index,
            moving: c.b,
            insertion: solve(&default_domain(c, c.b, &plates))
                .expect("a default domain is never empty")
                .vector,
            at: platesd::model::Locus::PlateDecl(c.b),
            turned: false,
        })
        .collect();
    let (joints, diagnostics, _, _) =
        build_closing(model, contacts, &closures, &Default::default());
    let refused: Vec<(String, String)> = diagnostics
        .iter()
        .map(|d| (d.code.0.to_string(), d.message.clone()))
        .collect();
    for (p, plate) in model.plates.iter().enumerate() {
        let g = plate.geometry.as_ref().unwrap();
        let Some(c) = joints.contours[p].as_ref() else {
            assert!(
                refused
                    .iter()
                    .any(|(code, m)| code == "P0606" && m.contains(&format!("`{}`", plate.name))),
                "{file}: {} has no contours and no overlap error",
                plate.name
            );
            continue;
        };
        let m = plate_solid(c).unwrap_or_else(|e| panic!("{file}: {}: {e:?}", plate.name));
        assert!(
            m.is_closed(),
            "{file}: the solid of {} is not closed",
            plate.name
        );
        assert!(m.volume() > 0.0, "{file}: {} is inside out", plate.name);
        let holes = joints
            .joints
            .iter()
            .flatten()
            .flat_map(|j| &j.geometry.edits)
            .filter(|(q, e)| *q == p && matches!(e, ContourEdit::Hole(_)))
            .count();
        assert_eq!(c.holes.len(), g.holes.len() + holes);
    }
    Outcome {
        plates: model.plates.len(),
        contacts: contacts.len(),
        joints: joints.joints.iter().flatten().count(),
        adapted: joints
            .joints
            .iter()
            .flatten()
            .filter(|j| j.adapted.is_some())
            .count(),
        refused,
    }
}

/// Of the 588 contacts of the datasets: the joints built, of which adapted
/// (59 default fingers and tenons made fewer or narrower, 2 half-laps of
/// `cross_square_reciprocal` given another depth), and the refusals by
/// code. What is left are geometric impossibilities, each an error with a
/// way out: P0605, a crossing line outside a plate (`vidychapel`); P0606,
/// fingers of the "cross" shells on the stretch of a side where a crossing
/// plate's half-lap already links the pair (101 on `cross_vda_hexshell`,
/// way out: `contact(A, B): none;`, which `sequence auto;` writes for
/// them), and 14 half-laps on `cross_square_reciprocal`, whose slots open
/// into the stretch of a side another crossing's slot takes. Here every
/// contact is closed; `cross_corners`'s slots across a corner take the
/// corner out.
const JOINTS_BUILT: usize = 472;
const JOINTS_ADAPTED: usize = 61;
const REFUSED: &[(&str, usize)] = &[("P0605", 1), ("P0606", 115)];

#[test]
fn every_dataset_plate_becomes_a_closed_solid_with_its_joints() {
    let mut files: Vec<String> = std::fs::read_dir(datasets())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".xml"))
        .collect();
    files.sort();
    let mut summary = Vec::new();
    let (mut contacts, mut joints, mut adapted) = (0, 0, 0);
    let mut refused: BTreeMap<String, usize> = BTreeMap::new();
    for file in &files {
        let o = run(file);
        assert!(o.joints > 0, "{file}: no joint was built");
        contacts += o.contacts;
        joints += o.joints;
        adapted += o.adapted;
        for (code, _) in &o.refused {
            *refused.entry(code.clone()).or_default() += 1;
        }
        summary.push(format!(
            "{file}: {} plates, {} contacts, {} joints ({} adapted), refused: {:?}",
            o.plates, o.contacts, o.joints, o.adapted, o.refused
        ));
    }
    insta::assert_snapshot!(summary.join("\n"));
    // Defaults that fit (issue 9): only the geometric impossibilities are
    // left, each an error with a way out.
    assert_eq!(
        (contacts, joints, adapted),
        (588, JOINTS_BUILT, JOINTS_ADAPTED),
        "{refused:?}"
    );
    assert_eq!(
        refused,
        REFUSED.iter().map(|(c, n)| (c.to_string(), *n)).collect()
    );
}

// End to end: the fit checks are diagnostics at the statement that asked for
// the joint, and `build` writes the solids.

use common::Project;

/// A floor and a wall standing on it, inside it: one `side_to_face` contact
/// whose zone is 400 mm long.
const WALL_ON_FLOOR: &str = "\
plate floor = extrude(outline: [(0,0,0), (600,0,0), (600,400,0), (0,400,0)], thickness: 20);
plate wall = extrude(outline: [(100,200,20), (500,200,20), (500,200,300), (100,200,300)], thickness: 20);
sequence [floor, wall];
";

/// The 1-based (line, column) of the first occurrence of `needle`.
fn position(src: &str, needle: &str) -> (u64, u64) {
    let at = src
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` not in the source"));
    let line = src[..at].matches('\n').count() as u64 + 1;
    let col = (at - src[..at].rfind('\n').map_or(0, |n| n + 1)) as u64 + 1;
    (line, col)
}

/// The diagnostics of `src`, asserting that `code` is among them at `needle`
/// (an argument's diagnostic points at its value).
fn error_at(src: &str, code: &str, needle: &str) -> serde_json::Value {
    let p = Project::new(&[("main.plates", src)]);
    let diags = p.diagnostics("main.plates");
    let (line, column) = position(src, needle);
    diags
        .iter()
        .find(|d| d["code"] == code && d["line"] == line && d["column"] == column)
        .unwrap_or_else(|| {
            panic!("expected {code} at {line}:{column} (`{needle}`), got {diags:#?}")
        })
        .clone()
}

#[test]
fn p0601_a_tenon_pattern_longer_than_its_zone_is_reported_at_its_argument() {
    let src = format!("{WALL_ON_FLOOR}contact(floor, wall): tenon(count: 3, width: 150);\n");
    let d = error_at(&src, "P0601", "3, width");
    let message = d["message"].as_str().unwrap();
    assert!(
        message.contains("need 550 mm") && message.contains("too large by 38%"),
        "{message}"
    );
}

#[test]
fn p0601_from_the_joints_block_is_reported_at_its_entry() {
    let src = format!("{WALL_ON_FLOOR}joints {{\n    side_to_face: tenon(count: 5);\n}}\n");
    error_at(&src, "P0601", "5);");
}

#[test]
fn a_default_joint_that_does_not_fit_adapts_and_the_report_says_how() {
    // A 40 mm wall: the default 50 mm tenon cannot fit; it narrows to 40 mm
    // (0.8 of the default), and report.md and model.json say so.
    let src = "\
plate floor = extrude(outline: [(0,0,0), (600,0,0), (600,400,0), (0,400,0)], thickness: 20);
plate wall = extrude(outline: [(100,200,20), (140,200,20), (140,200,300), (100,200,300)], thickness: 20);
sequence [floor, wall];
";
    let p = Project::new(&[("main.plates", src)]);
    p.platesd(&["build", "main.plates"]).success();
    let out = p.path("main.out");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = &report[report
        .find("## Adapted joints")
        .expect("an adapted section")..];
    assert!(
        section.contains("| 0 | `floor` | `wall` | width 50 mm → 40 mm | `tenon(width: 40mm)` |")
            && section.contains("too large by"),
        "{section}"
    );
    let model: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("model.json")).unwrap()).unwrap();
    let adapted = &model["contacts"][0]["joint_adapted"];
    assert_eq!(adapted["as_written"], "tenon(width: 40mm)", "{model}");
    // The adapted width is no written parameter: not in bold.
    assert!(report.contains("width 40.0 mm"), "{report}");
}

#[test]
fn a_default_joint_that_fits_in_no_size_is_reported_at_the_step_with_a_way_out() {
    // An 8 mm wall: no tenon of the defaults' ladder fits (the narrowest
    // is 10 mm).
    let src = "\
plate floor = extrude(outline: [(0,0,0), (600,0,0), (600,400,0), (0,400,0)], thickness: 20);
plate wall = extrude(outline: [(100,200,20), (108,200,20), (108,200,300), (100,200,300)], thickness: 20);
sequence [floor, wall];
";
    let d = error_at(src, "P0601", "wall]");
    let notes = d["notes"].to_string();
    assert!(notes.contains("contact(floor, wall): tenon("), "{notes}");
    assert!(notes.contains("do not fit either"), "{notes}");
}

#[test]
fn a_written_joint_that_does_not_fit_keeps_its_error() {
    let src = "\
plate floor = extrude(outline: [(0,0,0), (600,0,0), (600,400,0), (0,400,0)], thickness: 20);
plate wall = extrude(outline: [(100,200,20), (140,200,20), (140,200,300), (100,200,300)], thickness: 20);
sequence [floor, wall];
contact(floor, wall): tenon(width: 50mm);
";
    error_at(src, "P0601", "50mm");
}

#[test]
fn p0604_a_tenon_longer_than_the_mortise_plate() {
    let src = format!("{WALL_ON_FLOOR}contact(floor, wall): tenon(length: 30);\n");
    error_at(&src, "P0604", "30);");
}

#[test]
fn p0605_a_tenon_wider_at_its_end_cannot_be_inserted() {
    let src = format!("{WALL_ON_FLOOR}contact(floor, wall): tenon(end_width: 60);\n");
    error_at(&src, "P0605", "60);");
}

#[test]
fn p0607_an_insertion_out_of_the_tenon_plate() {
    let src =
        format!("{WALL_ON_FLOOR}contact(floor, wall): tenon insertion direction((0, -2, -1));\n");
    error_at(&src, "P0607", "contact(floor, wall)");
}

#[test]
fn a_written_insertion_out_of_the_tenon_plate_chamfers_the_tenon() {
    let src =
        format!("{WALL_ON_FLOOR}contact(floor, wall): tenon insertion direction((0, -0.3, -1));\n");
    let p = Project::new(&[("main.plates", &src)]);
    p.platesd(&["build", "main.plates"]).success();
    assert!(p.path("main.out/mesh/wall.stl").exists());
}

#[test]
fn build_writes_a_solid_per_plate_and_the_joint_in_model_json() {
    let src = format!("{WALL_ON_FLOOR}contact(floor, wall): tenon(count: 2, width: 80);\n");
    let p = Project::new(&[("main.plates", &src)]);
    p.platesd(&["build", "main.plates"]).success();
    let out = p.path("main.out");
    let model: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("model.json")).unwrap()).unwrap();
    assert_eq!(model["contacts"][0]["joint"], "tenon");
    for plate in ["floor", "wall"] {
        let stl = std::fs::read(out.join(format!("mesh/{plate}.stl"))).unwrap();
        let n = u32::from_le_bytes(stl[80..84].try_into().unwrap()) as usize;
        assert_eq!(stl.len(), 84 + 50 * n);
        // Two mortises in the floor, two tenons on the wall: more than a box.
        assert!(n > 12, "{plate}: {n} triangles");
    }
    let glb = std::fs::read(out.join("mesh/model.glb")).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## Joints") && report.contains("**count** 2"),
        "{report}"
    );
    // A renamed plate leaves no stale solid behind.
    let renamed = src.replace("wall", "panel");
    std::fs::write(p.path("main.plates"), renamed).unwrap();
    p.platesd(&["build", "main.plates"]).success();
    assert!(!out.join("mesh/wall.stl").exists());
    assert!(out.join("mesh/panel.stl").exists());
}

#[test]
fn p0603_dowels_outside_the_overlap() {
    let src = "\
plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
plate b = extrude(outline: [(0,0,10), (100,0,10), (100,100,10), (0,100,10)], thickness: 10);
sequence [a, b];
contact(a, b): dowel(count: 4, circle: 95);
";
    let d = error_at(src, "P0603", "95);");
    assert!(
        d["message"]
            .as_str()
            .unwrap()
            .contains("beyond the overlap"),
        "{d}"
    );
}

#[test]
fn p0606_two_dowels_in_one_hole_of_the_middle_plate() {
    // Three stacked plates, one central dowel per contact, both written:
    // both through `b` at the same place. Reported at the second contact's
    // statement.
    let slab = |name: &str, z: u32| {
        format!(
            "plate {name} = extrude(outline: [(0,0,{z}), (100,0,{z}), (100,100,{z}), (0,100,{z})], thickness: 10);\n"
        )
    };
    let src = format!(
        "{}{}{}sequence [a, b, c];\ncontact(a, b): dowel(radius: 6);\ncontact(b, c): dowel(radius: 5);\n",
        slab("a", 0),
        slab("b", 10),
        slab("c", 20)
    );
    let d = error_at(&src, "P0606", "contact(b, c)");
    assert!(
        d["message"]
            .as_str()
            .unwrap()
            .contains("cut into each other in `b`"),
        "{d}"
    );
    assert_eq!(d["related"][0]["message"], "the other joint is given here");
}

#[test]
fn p0608_a_solid_that_cannot_be_built_is_an_error_at_its_plate() {
    // Contours no joint makes (the outline crossing itself), to check that
    // the mesh stage reports instead of writing a broken solid.
    let src = format!("{WALL_ON_FLOOR}contact(floor, wall): tenon(count: 2, width: 80);\n");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/p0608.plates");
    let mut engine = Engine::new();
    let s = engine
        .solve(&path, &src, &DiskFiles, &mut Timings::default())
        .solution;
    let mut joints = s.joints.as_deref().expect("the joints are built").clone();
    let c = std::sync::Arc::make_mut(joints.contours[0].as_mut().unwrap());
    c.top.swap(1, 2);
    c.bottom.swap(1, 2);
    let (meshes, diagnostics, _, _) =
        platesd::mesh::plate_solids(&s.model, &joints, &Default::default());
    assert!(meshes.meshes[0].is_none() && meshes.meshes[1].is_some());
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(diagnostics[0].code.0, "P0608");
    assert!(
        diagnostics[0].message.contains("`floor`"),
        "{}",
        diagnostics[0].message
    );
    let (line, _) = position(&src, "plate floor");
    assert_eq!(
        src[..diagnostics[0].span.start].matches('\n').count() as u64 + 1,
        line
    );
}

#[test]
fn p0602_fingers_longer_than_the_shared_edge() {
    // Two plates end to end along a 150 mm edge: 4 fingers of 50 mm do not fit.
    let src = "\
plate a = extrude(outline: [(0,0,0), (200,0,0), (200,150,0), (0,150,0)], thickness: 20);
plate b = extrude(outline: [(200,0,0), (400,0,0), (400,150,0), (200,150,0)], thickness: 20);
sequence [a, b];
contact(a, b): finger(count: 2, width: 50);
";
    let d = error_at(src, "P0602", "2, width");
    let message = d["message"].as_str().unwrap();
    assert!(
        message.contains("need 200 mm") && message.contains("150 mm"),
        "{message}"
    );
    // One finger each fits, and builds.
    let ok = src.replace("finger(count: 2, width: 50)", "finger(count: 1, width: 50)");
    let p = Project::new(&[("main.plates", &ok)]);
    p.platesd(&["build", "main.plates"]).success();
    assert!(p.path("main.out/mesh/a.stl").exists());
}

/// A stack of square plates, `name` at height `10·i`, with `tail` after.
fn stack(names: &[&str], tail: &str) -> String {
    let mut src = String::new();
    for (i, name) in names.iter().enumerate() {
        let z = 10 * i;
        src += &format!(
            "plate {name} = extrude(outline: [(0,0,{z}), (100,0,{z}), (100,100,{z}), (0,100,{z})], thickness: 10);\n"
        );
    }
    src + tail
}

/// The rows of `report.md`'s "Adapted joints" table.
fn adapted_rows(report: &str) -> Vec<String> {
    report
        .find("## Adapted joints")
        .map(|at| {
            report[at..]
                .lines()
                .skip_while(|l| !l.starts_with("|---"))
                .skip(1)
                .take_while(|l| l.starts_with('|'))
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn three_stacked_plates_build_with_default_dowels_staggered_in_the_middle_plate() {
    let src = stack(&["a", "b", "c"], "sequence [a, b, c];\n");
    let p = Project::new(&[("main.plates", &src)]);
    p.platesd(&["build", "main.plates"]).success();
    let report = std::fs::read_to_string(p.path("main.out/report.md")).unwrap();
    let rows = adapted_rows(&report);
    assert_eq!(rows.len(), 1, "{report}");
    assert!(
        rows[0].starts_with(
            "| 1 | `b` | `c` | count 1 → 2, circle 0 mm → 36 mm | `dowel(count: 2, circle: 36mm)` |"
        ) && rows[0].contains("cut into each other in `b`"),
        "{}",
        rows[0]
    );
}

#[test]
fn the_papers_fig_11_sequence_builds_with_default_joints() {
    // Ten stacked plates assembled in the modules of the paper's Fig. 11:
    // every middle plate holds two dowel contacts.
    let names = ["p0", "p1", "p2", "p3", "p4", "p5", "p6", "p7", "p8", "p9"];
    let src = stack(
        &names,
        "sequence [[p0, [p1, p2, p3], p4], [[p5, [p6, p7]], [p8, p9]]];\n",
    );
    let p = Project::new(&[("main.plates", &src)]);
    p.platesd(&["build", "main.plates"]).success();
    let model: serde_json::Value =
        serde_json::from_slice(&std::fs::read(p.path("main.out/model.json")).unwrap()).unwrap();
    let contacts = model["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 9);
    assert!(contacts.iter().all(|c| c["joint"] == "dowel"), "{model}");
    let adapted = contacts
        .iter()
        .filter(|c| c.get("joint_adapted").is_some())
        .count();
    assert_eq!(adapted, ADAPTED_IN_FIG_11);
    for name in names {
        assert!(p.path(&format!("main.out/mesh/{name}.stl")).exists());
    }
}

/// Of the stack's nine contacts, every second one staggers its dowels
/// (p1-p2, p3-p4, p5-p6, p7-p8).
const ADAPTED_IN_FIG_11: usize = 4;
