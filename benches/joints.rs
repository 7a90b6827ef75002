//! The joints and mesh stages on the 143-plate IBOIS hexshell
//! (`benches/data/hexshell.xml`, 303 contacts):
//!
//! - `hexshell_joints`: every contact's joint, shaped by an insertion
//!   vector its own default domain allows (the later plate of the pair
//!   moving): the type's default, or one 20 mm piece where the default is
//!   too large for the edge (as `tests/joints.rs` does); then every plate's
//!   final contours from the joints that do not cut into each other (the
//!   side-to-side pairs of this shell are also linked by crossing plates:
//!   their half-laps are taken first, and a finger on the same side is
//!   left out, as a designer would discard that contact); target under
//!   20 ms (the paper: 1,365 joint solids of its 140-plate vault in 4.6 s);
//! - `hexshell_meshes`: every plate's closed solid from its final contours;
//!   target under 100 ms (the paper's Booleans: 25–126 s).
//!
//! Run with `cargo bench --bench joints`; figures in docs/benchmarks.md.

use platesd::assembly::{domains::default_domain, solve};
use platesd::geometry::Vector3;
use platesd::import::{Format, import};
use platesd::joints::{JointContext, JointGeometry, PlateContours, PlateEdit, generate};
use platesd::mesh::{Mesh, plate_solid};
use platesd::model::params::{Checked, ParamValue};
use platesd::model::plate::{GeometryTolerance, PlateGeometry};
use platesd::model::{ContactType, Joint, JointKind, Tolerance};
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
    let accepted = s.accepted.iter().filter(|a| **a).count();
    eprintln!(
        "hexshell: {} contacts, {accepted} joints built into the contours",
        s.contacts.len()
    );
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
