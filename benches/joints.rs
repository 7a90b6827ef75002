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

use platesd::joints::PlateContours;
use platesd::mesh::{Mesh, plate_solid};

fn main() {
    divan::main();
}

mod common;
use common::hexshell::{joints, shell};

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
