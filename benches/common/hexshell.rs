//! The 143-plate IBOIS hexshell with its joints, as the joints and
//! fabrication benchmarks build it: every contact's joint shaped by an
//! insertion its default domain allows, then every plate's final contours
//! from the joints that cut into no other.

use platesd::assembly::{contact_domains::default_domain, solve};
use platesd::geometry::Vector3;
use platesd::import::{Format, import};
use platesd::joints::{JointContext, JointGeometry, PlateContours, PlateEdit, generate};
use platesd::model::params::{Checked, ParamValue};
use platesd::model::plate::{GeometryTolerance, PlateGeometry};
use platesd::model::{ContactType, Joint, JointKind, Tolerance};
use platesd::topology::{Contact, detect};

const HEXSHELL_XML: &[u8] = include_bytes!("../data/hexshell.xml");

pub struct Shell {
    pub plates: Vec<PlateGeometry>,
    pub contacts: Vec<Contact>,
    pub insertions: Vec<Vector3>,
    pub joints: Vec<Joint>,
    /// Whether each contact's joint fits and cuts into no other.
    pub accepted: Vec<bool>,
    pub tolerance: Tolerance,
}

/// One 20 mm piece, for edges too short for the default pattern.
pub fn small(kind: JointKind) -> Joint {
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
        args.values.insert(name, ParamValue::Number(*v));
        args.given.insert(name);
    }
    Joint { kind, args }
}

pub fn context<'a>(s: &'a Shell, index: usize, joint: &'a Joint) -> JointContext<'a> {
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

pub fn edits_of(index: usize, g: JointGeometry) -> impl Iterator<Item = PlateEdit> {
    g.edits.into_iter().map(move |(plate, edit)| PlateEdit {
        plate,
        contact: index,
        edit,
    })
}

pub fn shell() -> Shell {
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
pub fn joints(s: &Shell) -> Vec<PlateContours> {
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
