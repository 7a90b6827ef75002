//! The incremental engine on a generated 1,058-plate model (two layers of
//! 23 × 23 inline plates, 100 × 100 × 10 mm, side to side in each layer,
//! the upper layer offset by half a plate onto the lower: 4,049 contacts,
//! 1,057 assembly steps), after one edit, as a language server would see
//! it. Targets: (a) a joint parameter well under 50 ms, (b) a sequence edit
//! under 100 ms, (c) a comment keystroke under 5 ms. Each iteration
//! alternates between two texts, so that every solve sees an edit.
//!
//! Run with `cargo bench --bench engine`; figures in docs/benchmarks.md.

use std::cell::Cell;
use std::path::Path;

mod common;
use common::{grid_xml, model};

use platesd::engine::{DiskFiles, Engine, Files};
use platesd::solve::Timings;

fn main() {
    divan::main();
}

/// An engine that has solved `a` once, and a bench that solves `b`, `a`,
/// `b`, … with it.
fn alternate(bencher: divan::Bencher, a: &str, b: &str) {
    assert_ne!(a, b, "the edit changes the text");
    let path = Path::new("bench.plates");
    let mut engine = Engine::new();
    let first = engine.solve(path, a, &DiskFiles, &mut Timings::default());
    assert!(
        !first.solution.has_errors() && first.solution.assembly.is_some(),
        "{:?}",
        first.solution.diagnostics.iter().find(|d| d.is_error())
    );
    let flip = Cell::new(false);
    bencher.bench_local(|| {
        flip.set(!flip.get());
        let text = if flip.get() { b } else { a };
        engine.solve(path, text, &DiskFiles, &mut Timings::default())
    });
}

const K: usize = 23;

/// Every stage from nothing, for reference.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn cold_solve(bencher: divan::Bencher) {
    let text = model(K);
    bencher.bench_local(|| {
        Engine::new().solve(
            Path::new("bench.plates"),
            &text,
            &DiskFiles,
            &mut Timings::default(),
        )
    });
}

/// (a) A joint parameter of a `contact` statement: lowering again, every
/// contact and the assembly reused.
#[divan::bench(sample_count = 30, sample_size = 1)]
fn joint_parameter_edit(bencher: divan::Bencher) {
    let a = model(K);
    let b = a.replace(
        ": dowel(count: 2, circle: 20) insertion",
        ": dowel(count: 3, circle: 20) insertion",
    );
    alternate(bencher, &a, &b);
}

/// (b) Two plates swapped in the sequence: lowering and the assembly again,
/// every contact reused.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn sequence_edit(bencher: divan::Bencher) {
    let a = model(K);
    let b = a.replacen("[p1_0_0, p1_0_1,", "[p1_0_1, p1_0_0,", 1);
    alternate(bencher, &a, &b);
}

/// (c) One character typed in a comment between statements: the tree and
/// every result reused, spans moved.
#[divan::bench(sample_count = 50, sample_size = 1)]
fn comment_keystroke(bencher: divan::Bencher) {
    let a = model(K);
    let b = a.replace("then the upper.", "then the upper..");
    alternate(bencher, &a, &b);
}

/// Geometry files in memory: the same bytes whatever the path.
struct OneFile(Vec<u8>);

impl Files for OneFile {
    fn read(&self, _: &Path) -> Result<Vec<u8>, String> {
        Ok(self.0.clone())
    }
}

/// (d) One character typed in a comment of a source importing 10,000
/// plates: the file read and fingerprinted again, everything else reused.
#[divan::bench(sample_count = 20, sample_size = 1)]
fn comment_keystroke_10k_imported(bencher: divan::Bencher) {
    let files = OneFile(grid_xml(100));
    let (a, b) = (
        "// g\nimport \"grid.xml\" as g;\n",
        "// gr\nimport \"grid.xml\" as g;\n",
    );
    let path = Path::new("bench.plates");
    let mut engine = Engine::new();
    let first = engine.solve(path, a, &files, &mut Timings::default());
    assert_eq!(first.solution.model.plates.len(), 10_000);
    drop(first);
    let flip = Cell::new(false);
    bencher.bench_local(|| {
        flip.set(!flip.get());
        let text = if flip.get() { b } else { a };
        engine.solve(path, text, &files, &mut Timings::default())
    });
}

/// Plates per side and layer of the 10k benchmarks: 71 (10,082 plates); 4
/// when the benchmarks run as tests (`cargo test --benches`, a debug
/// build), so that they are exercised without a 10k-plate debug solve.
const K10: usize = if cfg!(debug_assertions) { 4 } else { 71 };

/// (e) At 10,082 plates (71 × 71 per layer), one side-to-side contact's own
/// finger width: one joint and two solids to rebuild.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn contact_finger_edit_10k(bencher: divan::Bencher) {
    let a = model(K10) + "contact(p0_0_0, p0_0_1): finger(count: 1, width: 30);\n";
    let b = a.replace(
        "contact(p0_0_0, p0_0_1): finger(count: 1, width: 30);",
        "contact(p0_0_0, p0_0_1): finger(count: 1, width: 25);",
    );
    alternate(bencher, &a, &b);
}

/// (f) At 10,082 plates, one character typed in a comment.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn comment_keystroke_10k(bencher: divan::Bencher) {
    let a = model(K10) + "contact(p0_0_0, p0_0_1): finger(count: 1, width: 30);\n";
    let b = a.replace("then the upper.", "then the upper..");
    alternate(bencher, &a, &b);
}
