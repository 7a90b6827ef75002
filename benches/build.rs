//! `platesd build` end to end on a generated 1,458-plate model (the
//! two-layer grid of `common::model`, 27 × 27 plates per layer, with its
//! dowels and fingers): solve, artefacts, and writing them.
//!
//! - `first_build`: into an empty directory, every file created;
//! - `rebuild_unchanged`: into a directory holding the same artefacts, so
//!   nothing is written.
//!
//! Target (issue: fast first builds): a first build within 2× an unchanged
//! rebuild. Run with `cargo bench --bench build`; figures in
//! docs/benchmarks.md.

use std::path::Path;

use platesd::driver::{self, Source};
use platesd::model::GeometryBytes;
use platesd::solve::{self, Timings};

mod common;

fn main() {
    divan::main();
}

/// 27 (1,458 plates); 4 when the benchmarks run as tests (a debug build).
const PLATES_PER_SIDE: usize = if cfg!(debug_assertions) { 4 } else { 27 };

fn source(dir: &Path) -> Source {
    let path = dir.join("grid.plates");
    Source {
        display: path.display().to_string(),
        path,
        text: common::model(PLATES_PER_SIDE),
    }
}

/// What `platesd build` does after reading the source: solve, then write.
fn build(source: &Source, out: &Path) -> usize {
    let mut timings = Timings::default();
    let parsed = solve::parse(&source.text, &mut timings);
    let solution = solve::solve(parsed, &GeometryBytes::new(), &mut timings);
    assert!(!solution.has_errors(), "{:?}", solution.diagnostics);
    driver::write_artefacts(&solution, source, out)
        .map(|written| written.len())
        .unwrap_or_else(|e| panic!("{}", e.message))
}

#[divan::bench(sample_count = 10)]
fn first_build(bencher: divan::Bencher) {
    let dir = tempfile::tempdir().unwrap();
    let source = source(dir.path());
    let mut n = 0;
    bencher
        .with_inputs(|| {
            n += 1;
            dir.path().join(format!("out{n}"))
        })
        .bench_local_values(|out| build(&source, &out));
}

#[divan::bench(sample_count = 10)]
fn rebuild_unchanged(bencher: divan::Bencher) {
    let dir = tempfile::tempdir().unwrap();
    let source = source(dir.path());
    let out = dir.path().join("out");
    build(&source, &out);
    bencher.bench_local(|| build(&source, &out));
}
