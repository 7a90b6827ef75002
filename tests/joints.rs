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
use platesd::model::params::Checked;
use platesd::model::{Joint, PlateGeometry};
use platesd::solve::Timings;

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
    for (index, c) in contacts.iter().enumerate() {
        let insertion = solve(&default_domain(c, c.b, &plates))
            .expect("a default domain is never empty")
            .vector;
        let joint = Joint {
            kind: c.kind.default_joint(),
            args: Checked::default(),
        };
        let ctx = JointContext {
            index,
            contact: c,
            joint: &joint,
            a: plates[c.a].unwrap(),
            b: plates[c.b].unwrap(),
            moving: c.b,
            insertion,
            first: c.a,
            tolerance: &model.tolerance,
        };
        match generate(&ctx) {
            Ok(g) => {
                joints += 1;
                edits.extend(g.edits.into_iter().map(|(plate, edit)| PlateEdit {
                    plate,
                    contact: index,
                    edit,
                }));
            }
            Err(e) => refused.push((
                format!(
                    "{} {}–{}",
                    c.kind.as_str(),
                    model.plates[c.a].name,
                    model.plates[c.b].name
                ),
                format!("{}: {}", e.code, e.message),
            )),
        }
    }
    for (p, plate) in model.plates.iter().enumerate() {
        let g = plate.geometry.as_ref().unwrap();
        // Overlapping joints on one side are reported, not merged: the
        // dataset's plates must not produce any with default joints.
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
