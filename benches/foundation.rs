//! Foundation stages: parse + import + validate.
//!
//! - the 143-plate IBOIS hexshell (`benches/data/hexshell.xml`), target < 20 ms;
//! - a generated 10,000-plate model (a 100 × 100 grid of plates in one
//!   polyline-pair file), target < 1 s.
//!
//! Run with `cargo bench --bench foundation`; figures in docs/benchmarks.md.

use platesd::model::GeometryBytes;
use platesd::solve::{self, Timings};

mod common;
use common::grid_xml;

fn main() {
    divan::main();
}

const HEXSHELL_SOURCE: &str = "import \"hexshell.xml\" as shell;\n";
const HEXSHELL_XML: &[u8] = include_bytes!("data/hexshell.xml");

fn files(file: &str, bytes: &[u8]) -> GeometryBytes {
    let mut geometry = GeometryBytes::new();
    geometry.insert(file.to_string(), Ok(bytes.to_vec()));
    geometry
}

/// Parse, then lower (names, units, import, plate validation): the stages
/// before topology.
fn run(source: &str, geometry: &GeometryBytes) -> usize {
    let mut timings = Timings::default();
    let parsed = solve::parse(source, &mut timings);
    let (model, _, diagnostics) = platesd::model::lower(&parsed.file, geometry);
    assert!(
        parsed.diagnostics.is_empty() && diagnostics.is_empty(),
        "{diagnostics:?}"
    );
    model.plates.len()
}

#[divan::bench]
fn hexshell_parse_import_validate(bencher: divan::Bencher) {
    let geometry = files("hexshell.xml", HEXSHELL_XML);
    bencher.bench(|| run(HEXSHELL_SOURCE, &geometry));
}

#[divan::bench(sample_count = 10)]
fn grid_10k_parse_import_validate(bencher: divan::Bencher) {
    let geometry = files("grid.xml", &grid_xml(100));
    bencher.bench(|| run("import \"grid.xml\" as g;\n", &geometry));
}
