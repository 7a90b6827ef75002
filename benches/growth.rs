//! How `platesd check` grows with the plates (issue 12): the two-layer
//! grid of `tests/common/grid.rs` (100 × 100 × 10 mm plates, dowels on
//! faces, one finger on sides, a full sequence) at 1k, 4k, 16k, 64k and
//! 100k plates, each checked by the release binary as a child process.
//! Prints, per size, every stage's time (`--timings`), the wall time and
//! the child's peak RSS (`getrusage` of the children, `ru_maxrss`), then
//! each stage's exponent: the slope of log time against log plates,
//! fitted by least squares over the sizes run.
//!
//! `cargo bench --bench growth` runs every size (about five minutes and
//! 10 GB on a 2-core machine); `PLATESD_GROWTH_MAX=20000` stops at the
//! largest size not above 20,000 plates. Run as a test (a debug build) it
//! checks grids of 8 and 32 plates. Figures in docs/benchmarks.md.

#[path = "common/fit.rs"]
mod fit;
#[path = "../tests/common/grid.rs"]
mod grid;

use std::collections::BTreeMap;
use std::process::Command;
use std::time::Instant;

/// Plates per layer side: 968, 4,050, 15,842, 64,082 and 100,352 plates.
const SIDES: [usize; 5] = [22, 45, 89, 179, 224];
/// Run as a test: 8 and 32 plates.
const TEST_SIDES: [usize; 2] = [2, 4];

/// One size's figures.
struct Run {
    plates: usize,
    /// (stage, ms), in the order `--timings` prints them.
    stages: Vec<(String, f64)>,
    wall_ms: f64,
    /// The child's CPU time (user and system), ms: on a machine that other
    /// work shares, closer to the run's own cost than the wall time.
    cpu_ms: Option<f64>,
    peak_rss_kib: Option<u64>,
}

fn main() {
    let max: usize = std::env::var("PLATESD_GROWTH_MAX")
        .ok()
        .and_then(|m| m.replace('_', "").parse().ok())
        .unwrap_or(usize::MAX);
    let sides: Vec<usize> = if cfg!(debug_assertions) {
        TEST_SIDES.to_vec()
    } else {
        SIDES.to_vec()
    }
    .into_iter()
    .filter(|s| 2 * s * s <= max)
    .collect();
    if cfg!(debug_assertions) {
        assert!(fit_is_a_slope(), "the exponent fit is off");
    }
    let bin = env!("CARGO_BIN_EXE_platesd");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let mut runs = Vec::new();
    for side in sides {
        let path = dir.path().join(format!("grid{side}.plates"));
        std::fs::write(&path, grid::two_layer_grid(side)).expect("written");
        let run = check(bin, &path, 2 * side * side);
        print_run(&run);
        std::fs::remove_file(&path).ok();
        runs.push(run);
    }
    print_exponents(&runs);
}

/// `platesd check --timings FILE` as a child.
fn check(bin: &str, path: &std::path::Path, plates: usize) -> Run {
    let before = children_peak_rss_kib();
    let cpu_before = children_cpu_ms();
    let start = Instant::now();
    let out = Command::new(bin)
        .arg("check")
        .arg("--timings")
        .arg("--quiet")
        .arg(path)
        .output()
        .expect("platesd runs");
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "platesd check failed: {stderr}");
    let stages = stderr
        .lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("timing: ")?;
            let (stage, ms) = rest.strip_suffix(" ms")?.split_once(' ')?;
            Some((stage.to_string(), ms.parse().ok()?))
        })
        .collect();
    // The children's peak is the largest of any child so far: each size is
    // larger than the one before, so it is this child's (a smaller peak
    // than an earlier one is not told apart and left out).
    let after = children_peak_rss_kib();
    Run {
        plates,
        stages,
        wall_ms,
        cpu_ms: children_cpu_ms().zip(cpu_before).map(|(a, b)| a - b),
        peak_rss_kib: after.filter(|a| before.is_none_or(|b| *a > b)),
    }
}

/// The resource use of every waited-for child so far.
#[cfg(unix)]
#[expect(
    unsafe_code,
    reason = "`getrusage` is how a finished child's peak RSS and CPU time are read"
)]
fn children() -> Option<libc::rusage> {
    // SAFETY: `getrusage` fills the struct it is given and reads nothing else.
    unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        (libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) == 0).then_some(usage)
    }
}

/// The largest resident set of any waited-for child, KiB (Linux units).
#[cfg(unix)]
fn children_peak_rss_kib() -> Option<u64> {
    u64::try_from(children()?.ru_maxrss).ok().filter(|&k| k > 0)
}

/// The CPU time (user and system) of the waited-for children, ms.
#[cfg(unix)]
fn children_cpu_ms() -> Option<f64> {
    let u = children()?;
    let ms = |t: libc::timeval| t.tv_sec as f64 * 1e3 + t.tv_usec as f64 / 1e3;
    Some(ms(u.ru_utime) + ms(u.ru_stime))
}

#[cfg(not(unix))]
fn children_peak_rss_kib() -> Option<u64> {
    None
}

#[cfg(not(unix))]
fn children_cpu_ms() -> Option<f64> {
    None
}

fn print_run(run: &Run) {
    let stages: Vec<String> = run
        .stages
        .iter()
        .map(|(s, ms)| format!("{s} {ms:.1}"))
        .collect();
    let rss = run
        .peak_rss_kib
        .map_or("?".to_string(), |k| format!("{:.0} MB", k as f64 / 1024.0));
    let cpu = run
        .cpu_ms
        .map_or("?".to_string(), |ms| format!("{ms:.1} ms"));
    println!(
        "{} plates: wall {:.1} ms, CPU {cpu}, peak RSS {rss}; {}",
        run.plates,
        run.wall_ms,
        stages.join(", ")
    );
}

fn print_exponents(runs: &[Run]) {
    let mut by_stage: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
    let mut order: Vec<&str> = Vec::new();
    for run in runs {
        for (stage, ms) in &run.stages {
            if !order.contains(&stage.as_str()) {
                order.push(stage);
            }
            by_stage
                .entry(stage)
                .or_default()
                .push((run.plates as f64, *ms));
        }
    }
    let mut parts = Vec::new();
    for stage in order {
        // Stages under a millisecond at every size measure the clock.
        let points = &by_stage[stage];
        if points.iter().all(|&(_, ms)| ms < 1.0) {
            continue;
        }
        if let Some(e) = fit::exponent(points) {
            parts.push(format!("{stage} {e:.2}"));
        }
    }
    let wall: Vec<(f64, f64)> = runs.iter().map(|r| (r.plates as f64, r.wall_ms)).collect();
    if let Some(e) = fit::exponent(&wall) {
        parts.push(format!("wall {e:.2}"));
    }
    let cpu: Vec<(f64, f64)> = runs
        .iter()
        .filter_map(|r| Some((r.plates as f64, r.cpu_ms?)))
        .collect();
    if let Some(e) = fit::exponent(&cpu) {
        parts.push(format!("CPU {e:.2}"));
    }
    let rss: Vec<(f64, f64)> = runs
        .iter()
        .filter_map(|r| Some((r.plates as f64, r.peak_rss_kib? as f64)))
        .collect();
    if let Some(e) = fit::exponent(&rss) {
        parts.push(format!("peak RSS {e:.2}"));
    }
    if !parts.is_empty() {
        println!("exponents: {}", parts.join(", "));
    }
}

/// The fit itself, checked when the bench runs as a test: a line of
/// slope 1 and one of slope 2 (no figure of a run is asserted).
fn fit_is_a_slope() -> bool {
    let line: Vec<(f64, f64)> = [1.0, 10.0, 100.0].iter().map(|&x| (x, 3.0 * x)).collect();
    let square: Vec<(f64, f64)> = [1.0, 10.0, 100.0].iter().map(|&x| (x, x * x)).collect();
    fit::exponent(&line).is_some_and(|e| (e - 1.0).abs() < 1e-9)
        && fit::exponent(&square).is_some_and(|e| (e - 2.0).abs() < 1e-9)
}
