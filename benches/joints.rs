//! The joints and mesh stages on the 143-plate IBOIS hexshell
//! (`benches/data/hexshell.xml`, 303 contacts):
//!
//! - `hexshell_joints`: every contact's default joint, shaped by an
//!   insertion vector its own default domain allows (the later plate of the
//!   pair moving), and every plate's final contours; target under 20 ms
//!   (the paper: 1,365 joint solids of its 140-plate vault in 4.6 s);
//! - `hexshell_meshes`: every plate's closed solid from its final contours;
//!   target under 100 ms (the paper's Booleans: 25–126 s).
//!
//! Run with `cargo bench --bench joints`; figures in docs/benchmarks.md.

use platesd::assembly::{domains::default_domain, solve};
use platesd::geometry::Vector3;
use platesd::import::{Format, import};
use platesd::joints::{JointContext, PlateContours, PlateEdit, generate};
use platesd::mesh::{Mesh, plate_solid};
use platesd::model::params::Checked;
use platesd::model::plate::{GeometryTolerance, PlateGeometry};
use platesd::model::{Joint, Tolerance};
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
    tolerance: Tolerance,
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
    let joints = contacts
        .iter()
        .map(|c| Joint {
            kind: c.kind.default_joint(),
            args: Checked::default(),
        })
        .collect();
    Shell {
        plates,
        contacts,
        insertions,
        joints,
        tolerance,
    }
}

/// Every joint, then every plate's contours: the joints stage.
fn joints(s: &Shell) -> Vec<PlateContours> {
    let mut edits = Vec::new();
    for (index, c) in s.contacts.iter().enumerate() {
        let ctx = JointContext {
            index,
            contact: c,
            joint: &s.joints[index],
            a: &s.plates[c.a],
            b: &s.plates[c.b],
            moving: c.b,
            insertion: s.insertions[index],
            first: c.a,
            tolerance: &s.tolerance,
        };
        let g = generate(&ctx).expect("the default joint fits");
        edits.extend(g.edits.into_iter().map(|(plate, edit)| PlateEdit {
            plate,
            contact: index,
            edit,
        }));
    }
    s.plates
        .iter()
        .enumerate()
        .map(|(p, g)| PlateContours::with_edits(g, p, &edits).expect("no overlap"))
        .collect()
}

fn meshes(contours: &[PlateContours]) -> Vec<Mesh> {
    contours
        .iter()
        .map(|c| plate_solid(c).expect("a closed solid"))
        .collect()
}

#[divan::bench]
fn hexshell_joints(bencher: divan::Bencher) {
    let s = shell();
    assert_eq!(s.contacts.len(), 303);
    bencher.bench(|| joints(&s));
}

#[divan::bench]
fn hexshell_meshes(bencher: divan::Bencher) {
    let s = shell();
    let contours = joints(&s);
    let m = meshes(&contours);
    assert!(m.iter().all(Mesh::is_closed));
    bencher.bench(|| meshes(&contours));
}
