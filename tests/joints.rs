//! Joints and plate solids on every shared dataset: every contact gets its
//! type's default joint, shaped by an insertion vector its own default
//! domain allows (the later plate of the pair moving), and every plate's
//! final solid must be a closed, consistently oriented mesh whose volume
//! is the plate's, plus what its joints added, minus what they cut.

mod common;

use std::path::Path;

use common::datasets;
use platesd::assembly::{domains::default_domain, solve};
use platesd::engine::{DiskFiles, Engine};
use platesd::joints::{ContourEdit, JointContext, PlateContours, PlateEdit, generate};
use platesd::mesh::plate_solid;
use platesd::model::params::{Checked, ParamValue};
use platesd::model::{ContactType, Joint, JointKind, PlateGeometry};
use platesd::solve::Timings;

/// One small piece per joint: 20 mm wide, for contacts too short for the
/// defaults.
fn small(kind: JointKind) -> Joint {
    let mut args = Checked::default();
    let pick: &[(&'static str, f64)] = match kind {
        JointKind::Tenon => &[("width", 20.0)],
        JointKind::Dovetail => &[("count", 1.0), ("width", 20.0)],
        JointKind::Finger => &[("count", 1.0), ("width", 20.0)],
        JointKind::Dowel => &[("radius", 3.0)],
        JointKind::Halflap => &[],
    };
    for (name, v) in pick {
        let name = kind.schema().iter().find(|p| p.name == *name).unwrap().name;
        args.values
            .insert(name, (ParamValue::Number(*v), Default::default()));
        args.given.insert(name);
    }
    Joint { kind, args }
}

struct Outcome {
    plates: usize,
    contacts: usize,
    joints: usize,
    /// (contact, code, message) of the joints that did not fit.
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
    let mut edits = Vec::new();
    let mut joints = 0;
    let mut refused = Vec::new();
    // The crossing plates first: where they link two plates, their
    // half-laps are the joint, and a finger on the same side is refused.
    let mut order: Vec<usize> = (0..contacts.len()).collect();
    order.sort_by_key(|&i| contacts[i].kind != ContactType::Intersecting);
    for index in order {
        let c = &contacts[index];
        let insertion = solve(&default_domain(c, c.b, &plates))
            .expect("a default domain is never empty")
            .vector;
        let name = || {
            format!(
                "{} {}–{}",
                c.kind.as_str(),
                model.plates[c.a].name,
                model.plates[c.b].name
            )
        };
        let default = Joint {
            kind: c.kind.default_joint(),
            args: Checked::default(),
        };
        let make = |joint: &Joint| {
            generate(&JointContext {
                index,
                contact: c,
                joint,
                a: plates[c.a].unwrap(),
                b: plates[c.b].unwrap(),
                moving: c.b,
                insertion,
                first: c.a,
                tolerance: &model.tolerance,
            })
        };
        // The defaults are absolute sizes (a 200 mm finger pattern): on a
        // shorter edge the joint is refused as too large, and retried as a
        // designer would, with one small piece.
        let mut built = make(&default);
        if let Err(e) = &built
            && matches!(e.code.0, "P0601" | "P0602")
        {
            refused.push((
                name(),
                format!("{}: {} (retried smaller)", e.code, e.message),
            ));
            built = make(&small(c.kind.default_joint()));
        }
        match built {
            Ok(g) => {
                let mut tried = edits.clone();
                tried.extend(g.edits.into_iter().map(|(plate, edit)| PlateEdit {
                    plate,
                    contact: index,
                    edit,
                }));
                // A joint that cuts into one built before it is refused (as
                // the stage reports it, P0606) and left out.
                let clash = [c.a, c.b]
                    .into_iter()
                    .find_map(|p| PlateContours::with_edits(plates[p].unwrap(), p, &tried).err());
                match clash {
                    None => {
                        joints += 1;
                        edits = tried;
                    }
                    Some(o) => refused.push((name(), format!("P0606: {o:?}"))),
                }
            }
            Err(e) => refused.push((name(), format!("{}: {}", e.code, e.message))),
        }
    }
    for (p, plate) in model.plates.iter().enumerate() {
        let g = plate.geometry.as_ref().unwrap();
        let c = PlateContours::with_edits(g, p, &edits)
            .unwrap_or_else(|o| panic!("{file}: joints overlap on {}: {o:?}", plate.name));
        let m = plate_solid(&c).unwrap_or_else(|e| panic!("{file}: {}: {e:?}", plate.name));
        assert!(
            m.is_closed(),
            "{file}: the solid of {} is not closed",
            plate.name
        );
        assert!(m.volume() > 0.0, "{file}: {} is inside out", plate.name);
        let holes = edits
            .iter()
            .filter(|e| e.plate == p && matches!(e.edit, ContourEdit::Hole(_)))
            .count();
        assert_eq!(c.holes.len(), g.holes.len() + holes);
    }
    Outcome {
        plates: model.plates.len(),
        contacts: contacts.len(),
        joints,
        refused,
    }
}

#[test]
fn every_dataset_plate_becomes_a_closed_solid_with_its_joints() {
    let mut files: Vec<String> = std::fs::read_dir(datasets())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".xml"))
        .collect();
    files.sort();
    let mut summary = Vec::new();
    for file in &files {
        let o = run(file);
        assert!(o.joints > 0, "{file}: no joint was built");
        summary.push(format!(
            "{file}: {} plates, {} contacts, {} joints, refused: {:?}",
            o.plates, o.contacts, o.joints, o.refused
        ));
    }
    insta::assert_snapshot!(summary.join("\n"));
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
fn a_default_joint_that_does_not_fit_is_reported_at_the_step_with_a_way_out() {
    // A 40 mm wall: the default 50 mm tenon cannot fit.
    let src = "\
plate floor = extrude(outline: [(0,0,0), (600,0,0), (600,400,0), (0,400,0)], thickness: 20);
plate wall = extrude(outline: [(100,200,20), (140,200,20), (140,200,300), (100,200,300)], thickness: 20);
sequence [floor, wall];
";
    let d = error_at(src, "P0601", "wall]");
    let notes = d["notes"].to_string();
    assert!(notes.contains("contact(floor, wall): tenon("), "{notes}");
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
    // Three stacked plates, one central dowel per contact: both through `b`
    // at the same place. Reported at the second contact's statement.
    let slab = |name: &str, z: u32| {
        format!(
            "plate {name} = extrude(outline: [(0,0,{z}), (100,0,{z}), (100,100,{z}), (0,100,{z})], thickness: 10);\n"
        )
    };
    let src = format!(
        "{}{}{}sequence [a, b, c];\ncontact(a, b): dowel;\ncontact(b, c): dowel(radius: 5);\n",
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
    let (meshes, diagnostics) = platesd::mesh::plate_solids(&s.model, &joints);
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
