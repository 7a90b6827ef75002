//! Contact detection (the topology stage) alone, plates already validated:
//!
//! - the 143-plate IBOIS hexshell (`benches/data/hexshell.xml`), target well under
//!   10 ms;
//! - generated two-layer grids of square plates, each layer's plates side to
//!   side, the upper layer offset by half a plate so that every upper plate
//!   sits face to face on four lower ones: ~1k, ~10k (target under 1 s) and
//!   ~100k plates, to show the growth (about n log n, not n²).
//!
//! - each IBOIS dataset (`tests/data/ibois`, in the repository;
//!   a missing file is an error), for a file-by-file comparison with the wood
//!   library's own search on the same files.
//!
//! Run with `cargo bench --bench topology`; figures in docs/topology.md.

use platesd::geometry::Point3;
use platesd::import::{Format, import};
use platesd::model::Tolerance;
use platesd::model::plate::{GeometryTolerance, PlateGeometry, extrude};
use platesd::topology::detect;

fn main() {
    divan::main();
}

const HEXSHELL_XML: &[u8] = include_bytes!("data/hexshell.xml");

fn hexshell() -> Vec<PlateGeometry> {
    let tol = GeometryTolerance::default();
    import(Format::Xml, HEXSHELL_XML, 1.0)
        .expect("the example imports")
        .into_iter()
        .map(|p| {
            PlateGeometry::new("shell", p.loops.expect("valid loops"), &tol).expect("valid plate")
        })
        .collect()
}

/// Two layers of `k × k` plates, 100 × 100 × 10 mm: `2k²` plates, about
/// `4k²` side-to-side and `4k²` face-to-face contacts.
pub fn grid(k: usize) -> Vec<PlateGeometry> {
    let tol = GeometryTolerance::default();
    let mut plates = Vec::with_capacity(2 * k * k);
    for (layer, (shift, z)) in [(0.0, 0.0), (50.0, 10.0)].into_iter().enumerate() {
        for i in 0..k {
            for j in 0..k {
                let (x, y) = (i as f64 * 100.0 + shift, j as f64 * 100.0 + shift);
                let outline = [
                    Point3::new(x, y, z),
                    Point3::new(x + 100.0, y, z),
                    Point3::new(x + 100.0, y + 100.0, z),
                    Point3::new(x, y + 100.0, z),
                ];
                let loops = extrude(&outline, 10.0, &[]).expect("a square extrudes");
                let name = format!("g{layer}.{i}.{j}");
                plates.push(PlateGeometry::new(&name, loops, &tol).expect("a valid plate"));
            }
        }
    }
    plates
}

fn contacts(plates: &[PlateGeometry]) -> usize {
    let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
    detect(&refs, &Tolerance::default()).len()
}

#[divan::bench]
fn hexshell_contacts(bencher: divan::Bencher) {
    let plates = hexshell();
    assert_eq!(contacts(&plates), 303);
    bencher.bench(|| contacts(&plates));
}

#[divan::bench(args = [22, 71, 224], sample_count = 3, sample_size = 1)]
fn grid_contacts(bencher: divan::Bencher, k: usize) {
    let plates = grid(k);
    // Side to side in each layer, and each upper plate on up to four lower.
    assert_eq!(
        contacts(&plates),
        4 * k * (k - 1) + (2 * k - 1) * (2 * k - 1)
    );
    bencher.bench(|| contacts(&plates));
}

const DATASETS: &[&str] = &[
    "type_plates_name_top_to_side_box",
    "type_plates_name_top_to_side_pairs",
    "type_plates_name_top_to_top_pairs",
    "type_plates_name_cross_corners",
    "type_plates_name_cross_square_reciprocal_two_sides",
    "type_plates_name_cross_vda_hexshell",
    "type_plates_name_side_to_side_edge_outofplane_box",
    "type_plates_name_side_to_side_edge_outofplane_tetra",
    "type_plates_name_side_to_side_edge_outofplane_icosahedron",
    "type_plates_name_side_to_side_edge_inplane_hilti_9_quads",
    "type_plates_name_side_to_side_edge_inplane_hexshell",
    "type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box",
    "type_plates_name_hexbox_and_corner",
    "type_plates_name_joint_linking_vidychapel_one_layer",
];

/// A dataset's plates (the datasets ship in `tests/data/ibois`).
fn dataset(name: &str) -> Vec<PlateGeometry> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ibois")
        .join(format!("{name}.xml"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // The Vidy chapel's plate 36 is warped by 2.18 mm: read it as a user
    // would, with `tolerance(planarity: 2.5mm, angle: 1.5deg)`.
    let tol = if name.contains("vidychapel") {
        GeometryTolerance {
            planarity: 2.5,
            angle: 1.5f64.to_radians(),
        }
    } else {
        GeometryTolerance::default()
    };
    import(Format::Xml, &bytes, 1.0)
        .map(|plates| {
            plates
                .into_iter()
                .filter_map(|p| PlateGeometry::new(name, p.loops.ok()?, &tol).ok())
                .collect()
        })
        .unwrap_or_default()
}

#[divan::bench(args = DATASETS)]
fn dataset_contacts(bencher: divan::Bencher, name: &str) {
    let plates = dataset(name);
    bencher.bench(|| contacts(&plates));
}
