//! Memory that grows linearly with the plates (issues 12 and 14): the
//! assembly steps name their plates as ranges of one list, never a copy of
//! the placed group per step.

mod common;

use std::fmt::Write as _;
use std::process::Command;

use common::Project;

/// `n` separate 10 × 10 × 1 mm plates, 50 mm apart, and no sequence: every
/// plate is one step, into a fixed group of all the plates before it.
fn independent_plates(n: usize) -> String {
    let mut s = String::new();
    for i in 0..n {
        let (x, y) = ((i % 200) as f64 * 50.0, (i / 200) as f64 * 50.0);
        let _ = writeln!(
            s,
            "plate p{i} = extrude(outline: [({x}, {y}, 0), ({}, {y}, 0), ({}, {}, 0), ({x}, {}, 0)], thickness: 1);",
            x + 10.0,
            x + 10.0,
            y + 10.0,
            y + 10.0
        );
    }
    s
}

#[test]
fn twenty_thousand_independent_plates_check_within_a_linear_memory_bound() {
    if !cfg!(target_os = "linux")
        || Command::new("sh")
            .arg("-c")
            .arg("ulimit -v")
            .output()
            .is_err()
    {
        println!("skipped: needs a POSIX sh with `ulimit -v` (Linux)");
        return;
    }
    let n = 20_000;
    let p = Project::new(&[("m.plates", &independent_plates(n))]);
    // Copies of the fixed group in each step would need n²/2 plate ids of
    // 8 bytes: 1.6 GB. What the model needs is linear: its plates, 20,000
    // warnings (each plate touches nothing placed, P0302) and the
    // binary's own address space fit well in 1 GiB.
    const LIMIT_KIB: u64 = 1024 * 1024;
    let bin = assert_cmd::cargo::cargo_bin("platesd");
    let out = Command::new("sh")
        .current_dir(p.dir.path())
        .arg("-c")
        .arg(format!(
            "ulimit -v {LIMIT_KIB} && exec \"$0\" check m.plates --message-format json"
        ))
        .arg(&bin)
        .output()
        .expect("sh runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "status {:?}, stderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let support = stdout.lines().filter(|l| l.contains("\"P0302\"")).count();
    assert_eq!(support, n - 1, "every step but none touches nothing");
}

#[path = "common/grid.rs"]
mod grid;

/// FNV-1a, 64 bits: a fingerprint that does not change with the toolchain.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The two-layer grid of the growth benchmark builds byte for byte the
/// same model.json and report.md as before the assembly stage indexed its
/// obstacles (issue 12): 4,050 plates in an optimised build (`cargo test
/// --release --test scale`, which CI runs), 128 in a debug one, whose joints
/// stage would take minutes at 4,050.
#[test]
fn a_generated_grid_builds_the_same_model_json_and_report() {
    let side = if cfg!(debug_assertions) { 8 } else { 45 };
    let text = grid::two_layer_grid(side);
    let p = Project::new(&[("grid.plates", &text)]);
    p.platesd(&["build", "grid.plates", "--quiet"]).success();
    let mut summary = format!("{} plates\n", 2 * side * side);
    for name in ["model.json", "report.md"] {
        let bytes = std::fs::read(p.path("grid.out").join(name)).expect("built");
        let _ = writeln!(
            summary,
            "{name}: {} bytes, fnv1a64 {:016x}",
            bytes.len(),
            fnv1a(&bytes)
        );
    }
    let report = std::fs::read_to_string(p.path("grid.out/report.md")).unwrap();
    summary.push_str("report.md begins:\n");
    for line in report.lines().take(12) {
        let _ = writeln!(summary, "  {line}");
    }
    insta::assert_snapshot!(format!("grid_{}_plates", 2 * side * side), summary);
}

/// The CLI's one-shot engine (`Engine::one_shot`, issue 12) keeps no
/// contact per pair, and solves as the caching engine does: the same
/// solution, the same pairs counted as run.
#[test]
fn a_one_shot_engine_keeps_no_pair_and_solves_alike() {
    use platesd::engine::{DiskFiles, Engine};
    use platesd::solve::Timings;
    let text = grid::two_layer_grid(4);
    let path = std::path::Path::new("/nonexistent/grid.plates");
    let (mut cached, mut one_shot) = (Engine::new(), Engine::one_shot());
    let (mut t1, mut t2) = (Timings::default(), Timings::default());
    let a = cached.solve(path, &text, &DiskFiles, &mut t1);
    let b = one_shot.solve(path, &text, &DiskFiles, &mut t2);
    assert!(!a.solution.has_errors(), "{:?}", a.solution.diagnostics);
    assert_eq!(a.solution.contacts.as_deref().map(Vec::len), Some(97));
    assert_eq!(*a.solution, *b.solution);
    assert!(cached.cache_sizes().pairs > 0);
    assert_eq!(one_shot.cache_sizes().pairs, 0);
    assert_eq!(
        cached.counters().to_string(),
        one_shot.counters().to_string()
    );
}
