//! Fingerprints: 128-bit hashes of a canonical encoding of exactly what
//! a stage reads. Every variable-length part is prefixed by its length and
//! every enum variant by a tag, so that two different inputs cannot encode
//! to the same words.
//!
//! The hash is the crate's one fingerprint, [`crate::memo::Fingerprint`]
//! (the joints' and solids' keys too): floats by their bits (so `-0.0` and
//! `0.0` differ: a spurious miss, never a wrong hit), two 64-bit lanes, so
//! that a collision among the few hundred thousand entries an engine holds
//! is out of reach. Fingerprints live in memory only; they are never
//! written.

use std::hash::Hasher as _;

use crate::geometry::{Frame, Plane, Point3, Vector3};
use crate::import::Format;
use crate::memo;
use crate::model::params::{Checked, ParamValue};
use crate::model::plate::{GeometryTolerance, HoleLoops, Loops};
use crate::model::settings::Constraint;
use crate::model::{
    ContactAction, ContactDecl, ContactType, Element, ElementKind, Joint, JointDefault, JointKind,
    Model, Module, Plate, PlateGeometry, PlateOrigin, Sequence, Tolerance,
};

/// A 128-bit hash of a stage's inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Fingerprint(pub u128);

/// Builds a [`Fingerprint`] from a canonical encoding: the words of a
/// [`memo::Fingerprint`], with the shapes the early stages read.
pub(super) struct Hasher(memo::Fingerprint);

impl Hasher {
    /// A hasher for the stage `domain`: the same bytes hashed for two
    /// stages give two fingerprints, so keys of different caches never meet.
    pub fn new(domain: &str) -> Hasher {
        Hasher(memo::Fingerprint::new(domain))
    }

    pub fn u64(&mut self, v: u64) {
        self.0.u(v);
    }

    pub fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }

    pub fn tag(&mut self, v: u8) {
        self.u64(u64::from(v));
    }

    pub fn f64(&mut self, v: f64) {
        self.0.f(v);
    }

    pub fn bytes(&mut self, b: &[u8]) {
        self.usize(b.len());
        self.0.write(b);
    }

    pub fn str(&mut self, s: &str) {
        self.0.s(s);
    }

    pub fn fp(&mut self, f: Fingerprint) {
        self.0.k(f.0);
    }

    pub fn opt_str(&mut self, s: Option<&str>) {
        match s {
            None => self.tag(0),
            Some(s) => {
                self.tag(1);
                self.str(s);
            }
        }
    }

    pub fn point(&mut self, p: &Point3) {
        p.coords.iter().for_each(|&c| self.f64(c));
    }

    pub fn vector(&mut self, v: &Vector3) {
        v.iter().for_each(|&c| self.f64(c));
    }

    pub fn points(&mut self, ps: &[Point3]) {
        self.usize(ps.len());
        ps.iter().for_each(|p| self.point(p));
    }

    fn plane(&mut self, p: &Plane) {
        let Plane { origin, normal } = p;
        self.point(origin);
        self.vector(normal);
    }

    fn frame(&mut self, f: &Frame) {
        let Frame { origin, x, y, z } = f;
        self.point(origin);
        self.vector(x);
        self.vector(y);
        self.vector(z);
    }

    fn holes(&mut self, holes: &[HoleLoops]) {
        self.usize(holes.len());
        for h in holes {
            let HoleLoops { top, bottom } = h;
            self.points(top);
            self.points(bottom);
        }
    }

    pub fn finish(&self) -> Fingerprint {
        Fingerprint(self.0.finish())
    }
}

/// What reading one geometry file gave: its bytes, or why it failed.
pub(super) fn file_read(read: &Result<Vec<u8>, String>) -> Fingerprint {
    let mut h = Hasher::new("file");
    match read {
        Ok(bytes) => {
            h.tag(0);
            h.bytes(bytes);
        }
        Err(reason) => {
            h.tag(1);
            h.str(reason);
        }
    }
    h.finish()
}

fn geometry_tolerance(h: &mut Hasher, tol: &GeometryTolerance) {
    let GeometryTolerance { planarity, angle } = tol;
    h.f64(*planarity);
    h.f64(*angle);
}

fn tolerance(h: &mut Hasher, tol: &Tolerance) {
    let Tolerance {
        distance,
        angle,
        area,
        planarity,
    } = tol;
    h.f64(*distance);
    h.f64(*angle);
    h.f64(*area);
    h.f64(*planarity);
}

/// An import: the file's bytes, its format, its scale and the tolerances
/// the OBJ reader merges faces with.
pub(super) fn import(
    bytes: Fingerprint,
    format: Format,
    scale: f64,
    tol: &GeometryTolerance,
) -> Fingerprint {
    let mut h = Hasher::new("import");
    h.fp(bytes);
    h.str(format.extension());
    h.f64(scale);
    geometry_tolerance(&mut h, tol);
    h.finish()
}

/// A plate validation: its loops and tolerances (not its name, which only
/// words an error; see the engine's plate cache).
pub(super) fn validation(loops: &Loops, tol: &GeometryTolerance) -> Fingerprint {
    let mut h = Hasher::new("validation");
    let Loops { top, bottom, holes } = loops;
    h.points(top);
    h.points(bottom);
    h.holes(holes);
    geometry_tolerance(&mut h, tol);
    h.finish()
}

/// A validated plate, every field: what the topology stage reads of it.
pub(super) fn plate(g: &PlateGeometry) -> Fingerprint {
    let mut h = Hasher::new("plate");
    let PlateGeometry {
        top,
        bottom,
        holes,
        top_plane,
        bottom_plane,
        normal,
        thickness,
        area,
        volume,
        centroid,
        frame,
    } = g;
    h.points(top);
    h.points(bottom);
    h.holes(holes);
    h.plane(top_plane);
    h.plane(bottom_plane);
    h.vector(normal);
    h.f64(*thickness);
    h.f64(*area);
    h.f64(*volume);
    h.point(centroid);
    h.frame(frame);
    h.finish()
}

/// The topology stage's input: every plate, in order, and the tolerances.
/// Its contacts are a function of this alone.
pub(super) fn topology(plates: &[Fingerprint], tol: &Tolerance) -> Fingerprint {
    let mut h = Hasher::new("topology");
    h.usize(plates.len());
    plates.iter().for_each(|&p| h.fp(p));
    tolerance(&mut h, tol);
    h.finish()
}

/// One pair's narrow phase: the two plates, in index order, and the
/// tolerances (not the indices, which the contact only copies).
pub(super) fn pair(a: Fingerprint, b: Fingerprint, tol: &Tolerance) -> Fingerprint {
    let mut h = Hasher::new("pair");
    h.fp(a);
    h.fp(b);
    tolerance(&mut h, tol);
    h.finish()
}

/// The assembly stage's input, without spans: the contacts (through the
/// topology fingerprint, of which they are a function, and which covers
/// the plate geometries), the plates' names and origins, the sequence, the
/// `contact` statements (their joint's kind; the parameters of a half-lap
/// only), the `intersecting` joints default, whether there is a `side_to_side`
/// one, and the tolerances: all that
/// `assemble` reads of the model (the half-laps' parameters decide where
/// their slots fit, and so the senses of the crossings, see
/// `joints::crossings`). Not the other joint defaults or parameters, the
/// machine, the robot or the output.
///
/// Spans are no input: the assembly's results hold none, and its
/// diagnostics name entities (`model::Locus`) that the current source map
/// locates; which entities exist (plates, elements, `contact` statements
/// and their insertions, the `joints` entries) is part of the key.
pub(super) fn assembly(model: &Model, topology: Fingerprint) -> Fingerprint {
    let Model {
        units: _, // lowering has scaled every length to millimetres
        tolerance: tol,
        imports: _, // read through the plates' origins and geometries
        plates,
        sequence,
        joint_defaults,
        contacts,
        machine: _, // the fabrication stage's
        robot: _,   // the robot stage's
        output: _,  // the driver's
    } = model;
    let mut h = Hasher::new("assembly");
    h.fp(topology);
    tolerance(&mut h, tol);
    h.usize(plates.len());
    for p in plates {
        let Plate {
            name,
            origin,
            geometry: _, // through `topology`
        } = p;
        h.str(name);
        match origin {
            PlateOrigin::Inline => h.tag(0),
            PlateOrigin::Import {
                import,
                index,
                id,
                line,
            } => {
                h.tag(1);
                h.usize(*import);
                h.usize(*index);
                h.opt_str(id.as_deref());
                h.u64(line.map_or(u64::MAX, u64::from));
            }
        }
    }
    let Sequence {
        modules,
        root,
        explicit,
    } = sequence;
    h.usize(modules.len());
    for m in modules {
        let Module {
            name,
            elements,
            parent,
            auto,
        } = m;
        h.opt_str(name.as_deref());
        h.usize(elements.len());
        for e in elements {
            let Element { kind } = e;
            match *kind {
                ElementKind::Plate(p) => {
                    h.tag(0);
                    h.usize(p);
                }
                ElementKind::Module(c) => {
                    h.tag(1);
                    h.usize(c);
                }
            }
        }
        h.u64(parent.map_or(u64::MAX, |p| p as u64));
        h.tag(u8::from(*auto));
    }
    h.u64(root.map_or(u64::MAX, |r| r as u64));
    h.tag(u8::from(*explicit));
    h.usize(contacts.len());
    for decl in contacts {
        contact_decl(&mut h, decl);
    }
    // The `intersecting` default's arguments (a half-lap's decide where
    // its slots fit) and, of the others, whether there is a `side_to_side`
    // one (the assembly gives up a default seam between plates a crossing
    // links only when there is not, see `assembly::plan`); the spans of
    // defaults only word diagnostics of the joints stage.
    match joint_defaults.get(&ContactType::Intersecting) {
        None => h.tag(0),
        Some(JointDefault { joint }) => {
            h.tag(1);
            joint_args(&mut h, joint);
        }
    }
    h.tag(u8::from(
        joint_defaults.contains_key(&ContactType::SideToSide),
    ));
    // Which entries there are: an entry no contact uses is warned of
    // (`assembly::preflight`).
    h.usize(joint_defaults.len());
    for kind in joint_defaults.keys() {
        h.str(kind.as_str());
    }
    h.finish()
}

/// A joint's kind and arguments (without their spans).
fn joint_args(h: &mut Hasher, j: &Joint) {
    let Joint {
        kind,
        args: Checked { values, given },
    } = j;
    h.str(kind.as_str());
    h.usize(values.len());
    for (name, value) in values {
        h.str(name);
        match value {
            ParamValue::Number(v) => {
                h.tag(0);
                h.f64(*v);
            }
            other => {
                h.tag(1);
                h.str(&format!("{other:?}"));
            }
        }
    }
    h.usize(given.len());
    for name in given {
        h.str(name);
    }
}

fn contact_decl(h: &mut Hasher, decl: &ContactDecl) {
    let ContactDecl { a, b, action } = decl;
    h.usize(*a);
    h.usize(*b);
    match action {
        ContactAction::Discard => h.tag(0),
        ContactAction::Keep { joint, insertion } => {
            h.tag(1);
            match joint {
                None => h.tag(0),
                // Its kind: the assembly checks that the joint fits the
                // contact; a half-lap's parameters too (see `assembly`).
                Some(j) if j.kind == JointKind::Halflap => {
                    h.tag(2);
                    joint_args(h, j);
                }
                Some(j) => {
                    h.tag(1);
                    h.str(j.kind.as_str());
                }
            }
            match insertion {
                None => h.tag(0),
                Some(c) => {
                    h.tag(1);
                    constraint(h, c);
                }
            }
        }
    }
}

fn constraint(h: &mut Hasher, c: &Constraint) {
    match c {
        Constraint::Cone { axis, half_angle } => {
            h.tag(0);
            h.vector(axis);
            h.f64(*half_angle);
        }
        Constraint::Direction(v) => {
            h.tag(1);
            h.vector(v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_encoding_separates_what_concatenation_would_not() {
        let fp = |parts: &[&str]| {
            let mut h = Hasher::new("t");
            parts.iter().for_each(|p| h.str(p));
            h.finish()
        };
        assert_ne!(fp(&["ab", "c"]), fp(&["a", "bc"]));
        assert_eq!(fp(&["ab", "c"]), fp(&["ab", "c"]));
        let mut a = Hasher::new("x");
        let mut b = Hasher::new("y");
        a.u64(1);
        b.u64(1);
        assert_ne!(a.finish(), b.finish(), "domains keep caches apart");
        assert_ne!(
            file_read(&Ok(b"x".to_vec())),
            file_read(&Err("x".to_string()))
        );
        // The two lanes differ: the fingerprint is not one hash twice.
        let f = file_read(&Ok(b"plate".to_vec())).0;
        assert_ne!(f as u64, (f >> 64) as u64);
    }
}

#[cfg(test)]
mod assembly_key {
    use super::*;
    use crate::model::GeometryBytes;

    fn key(text: &str) -> Fingerprint {
        let parsed = crate::syntax::parse(text);
        let (model, _, diagnostics) = crate::model::lower(&parsed.file, &GeometryBytes::new());
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        assembly(&model, Fingerprint(0))
    }

    const PLATES: &str = "\
plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
plate b = extrude(outline: [(100,0,0), (200,0,0), (200,100,0), (100,100,0)], thickness: 10);
sequence [a, b];
";

    #[test]
    fn a_side_to_side_default_is_an_input_of_the_assembly() {
        // The assembly gives up a default seam between plates a crossing
        // links only when no `side_to_side` default is written
        // (`assembly::plan`): writing one must change the key.
        let with =
            format!("{PLATES}joints {{\n    side_to_side: finger(count: 1, width: 30);\n}}\n");
        let other =
            format!("{PLATES}joints {{\n    side_to_side: finger(count: 2, width: 30);\n}}\n");
        assert_ne!(key(PLATES), key(&with));
        // Its parameters are the joints stage's, not the assembly's.
        assert_eq!(key(&with), key(&other));
    }
}
