//! Contacts side by side with the IBOIS `wood` library (issue 12): one run
//! measures platesd's topology stage and wood's contact search on the same
//! polyline-pair XML files, interleaved (platesd, wood, platesd, wood, …),
//! and prints each one's median with their ratio, on every dataset of
//! `tests/data/ibois` and on the two-layer grids of `tests/common/grid.rs`
//! written as wood reads them (the same plates as the growth benchmark's
//! `.plates` grids): 968, 4,050 and 15,842 plates by default.
//!
//! wood runs in a Python child (`benches/wood_peer.py --serve`, wood-nano
//! 0.3.5), timed in-process there (its time includes handing the
//! polylines from Python to C++); platesd's time is `topology::detect` on
//! the plates read from the same file and validated before timing. Both
//! exclude reading the file.
//!
//! - `cargo bench --bench wood`: every dataset and the three grids, 7 runs
//!   of each side (`PLATESD_WOOD_REPS`, at least 5);
//!   `PLATESD_WOOD_MAX=110000` adds the 64,082- and 100,352-plate grids.
//! - The Python with wood-nano: `PLATESD_WOOD_PYTHON`, else
//!   `/tmp/woodvenv/bin/python` if it exists, else `python3` (set-up in
//!   `benches/wood_peer.py`). Without it the comparison is skipped, saying
//!   why.
//! - Run as a test (a debug build, `cargo test --all-targets`): checks
//!   that the XML grid gives the same plates and contacts as the `.plates`
//!   grid, then compares on the datasets and 8- and 32-plate grids, one
//!   run each, when wood is there.
//!
//! Figures in docs/benchmarks.md.

#[path = "common/fit.rs"]
mod fit;
#[path = "../tests/common/grid.rs"]
mod grid;

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::Instant;

use platesd::import::{Format, import};
use platesd::model::Tolerance;
use platesd::model::plate::{GeometryTolerance, PlateGeometry};
use platesd::topology::detect;

/// Plates per layer side: 968, 4,050, 15,842, 64,082 and 100,352 plates
/// (the growth benchmark's sizes).
const SIDES: [usize; 5] = [22, 45, 89, 179, 224];
/// Run as a test: 8 and 32 plates.
const TEST_SIDES: [usize; 2] = [2, 4];
/// The largest grid by default: up to 16k plates.
const DEFAULT_MAX: usize = 20_000;

const DATASETS: &[&str] = &[
    "type_plates_name_cross_vda_hexshell",
    "type_plates_name_joint_linking_vidychapel_one_layer",
    "type_plates_name_side_to_side_edge_inplane_hexshell",
    "type_plates_name_cross_square_reciprocal_two_sides",
    "type_plates_name_side_to_side_edge_outofplane_icosahedron",
    "type_plates_name_cross_corners",
    "type_plates_name_hexbox_and_corner",
    "type_plates_name_side_to_side_edge_inplane_hilti_9_quads",
    "type_plates_name_top_to_top_pairs",
    "type_plates_name_top_to_side_pairs",
    "type_plates_name_side_to_side_edge_outofplane_box",
    "type_plates_name_top_to_side_box",
    "type_plates_name_side_to_side_edge_outofplane_tetra",
    "type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box",
];

fn main() {
    let test = cfg!(debug_assertions);
    let env_num = |name: &str| {
        std::env::var(name)
            .ok()
            .and_then(|m| m.replace('_', "").parse::<usize>().ok())
    };
    let max = env_num("PLATESD_WOOD_MAX").unwrap_or(DEFAULT_MAX);
    let reps = if test {
        1
    } else {
        env_num("PLATESD_WOOD_REPS").unwrap_or(7).max(5)
    };
    let sides: Vec<usize> = if test { &TEST_SIDES[..] } else { &SIDES[..] }
        .iter()
        .copied()
        .filter(|s| 2 * s * s <= max)
        .collect();
    if test {
        let line: Vec<(f64, f64)> = [1.0, 10.0, 100.0].iter().map(|&x| (x, 3.0 * x)).collect();
        assert!(
            fit::exponent(&line).is_some_and(|e| (e - 1.0).abs() < 1e-9),
            "the exponent fit is off"
        );
        for &side in &sides {
            xml_grid_is_the_plates_grid(side);
        }
    }
    let mut peer = match Peer::start() {
        Ok(peer) => peer,
        Err(why) => {
            println!("wood: skipped, {why}");
            return;
        }
    };
    println!("{}; {reps} interleaved runs each", peer.version);
    if test {
        println!("(a debug build: platesd's times here are not release figures)");
    }
    println!("load before: {}", load_average());
    let dir = tempfile::tempdir().expect("a temporary directory");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ibois");
    let mut inputs: Vec<(String, PathBuf)> = DATASETS
        .iter()
        .map(|name| {
            (
                name.trim_start_matches("type_plates_name_").to_string(),
                root.join(format!("{name}.xml")),
            )
        })
        .collect();
    for &side in &sides {
        let path = dir.path().join(format!("grid{side}.xml"));
        std::fs::write(&path, grid::two_layer_grid_xml(side)).expect("written");
        inputs.push((format!("two-layer grid {side} × {side} × 2"), path));
    }
    println!("| input | plates | contacts (platesd / wood) | wood | platesd | wood / platesd |");
    println!("|---|---:|---:|---:|---:|---:|");
    let mut ratios = Vec::new();
    let mut grids = Vec::new();
    for (k, (label, path)) in inputs.iter().enumerate() {
        match compare(&mut peer, label, path, reps) {
            Ok(row) => {
                ratios.push(row.wood_ms / row.platesd_ms);
                if k >= DATASETS.len() {
                    grids.push(row);
                }
            }
            Err(why) => {
                println!("wood: stopped at {label}, {why}");
                break;
            }
        }
    }
    println!("load after: {}", load_average());
    if !ratios.is_empty() {
        let below = ratios.iter().filter(|&&r| r < 1.0).count();
        println!(
            "wood / platesd: median {:.2}×, lowest {:.2}×; platesd slower on {below} of {}",
            median(&mut ratios.clone()),
            ratios.iter().copied().fold(f64::INFINITY, f64::min),
            ratios.len()
        );
    }
    let fit = |f: fn(&Row) -> f64| {
        fit::exponent(
            &grids
                .iter()
                .map(|r| (r.plates as f64, f(r)))
                .collect::<Vec<_>>(),
        )
    };
    if let (Some(w), Some(p)) = (fit(|r| r.wood_ms), fit(|r| r.platesd_ms)) {
        println!("exponents over the grids: wood {w:.2}, platesd {p:.2}");
    }
    peer.quit();
}

/// One input's medians.
struct Row {
    plates: usize,
    wood_ms: f64,
    platesd_ms: f64,
}

/// One input: both sides timed in turn, `reps` times; prints the row and
/// returns the medians.
fn compare(peer: &mut Peer, label: &str, path: &Path, reps: usize) -> Result<Row, String> {
    let plates = plates_of(path)?;
    let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
    let tol = Tolerance::default();
    let wood_plates = peer.load(path)?;
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    let (mut contacts, mut pairs) = (0, 0);
    for _ in 0..reps {
        let start = Instant::now();
        contacts = std::hint::black_box(detect(&refs, &tol)).len();
        ours.push(start.elapsed().as_secs_f64() * 1e3);
        let (ms, n) = peer.run()?;
        theirs.push(ms);
        pairs = n;
    }
    let (a, b) = (median(&mut theirs), median(&mut ours));
    let ratio = a / b;
    println!(
        "| {label} | {} | {contacts} / {pairs} | {} | {} | {ratio:.2}× |",
        if wood_plates == plates.len() {
            plates.len().to_string()
        } else {
            format!("{} (wood {wood_plates})", plates.len())
        },
        ms(a),
        ms(b)
    );
    Ok(Row {
        plates: plates.len(),
        wood_ms: a,
        platesd_ms: b,
    })
}

/// A file's valid plates, as the topology benchmark reads them.
fn plates_of(path: &Path) -> Result<Vec<PlateGeometry>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    // The Vidy chapel's plate 36 is warped by 2.18 mm: read it as a user
    // would, with `tolerance(planarity: 2.5mm, angle: 1.5deg)`.
    let tol = if path.to_string_lossy().contains("vidychapel") {
        GeometryTolerance {
            planarity: 2.5,
            angle: 1.5f64.to_radians(),
        }
    } else {
        GeometryTolerance::default()
    };
    let raw = import(Format::Xml, &bytes, 1.0).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(raw
        .into_iter()
        .filter_map(|p| PlateGeometry::new("plate", p.loops.ok()?, &tol).ok())
        .collect())
}

/// The XML grid read by the importer is the `.plates` grid lowered: the
/// same plates, in the same order, with the same contacts.
fn xml_grid_is_the_plates_grid(side: usize) {
    let mut timings = platesd::solve::Timings::default();
    let parsed = platesd::solve::parse(&grid::two_layer_grid(side), &mut timings);
    let (model, _, diagnostics) =
        platesd::model::lower(&parsed.file, &platesd::model::GeometryBytes::new());
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let lowered: Vec<&PlateGeometry> = model
        .plates
        .iter()
        .map(|p| p.geometry.as_ref().expect("a valid plate"))
        .collect();
    let xml = grid::two_layer_grid_xml(side);
    let raw = import(Format::Xml, xml.as_bytes(), 1.0).expect("the XML grid imports");
    let read: Vec<PlateGeometry> = raw
        .into_iter()
        .map(|p| {
            PlateGeometry::new(
                "plate",
                p.loops.expect("loops"),
                &GeometryTolerance::default(),
            )
            .expect("a valid plate")
        })
        .collect();
    assert_eq!(read.len(), lowered.len(), "plates of the {side} grid");
    for (k, (a, b)) in read.iter().zip(&lowered).enumerate() {
        assert!(
            a.top == b.top && a.bottom == b.bottom && a.normal == b.normal,
            "plate {k} of the {side} grid differs: {a:?} against {b:?}"
        );
    }
    let tol = Tolerance::default();
    let a = detect(&read.iter().map(Some).collect::<Vec<_>>(), &tol);
    let b = detect(&lowered.iter().copied().map(Some).collect::<Vec<_>>(), &tol);
    assert_eq!(a, b, "contacts of the {side} grid");
    println!(
        "grid {side}: the XML gives the .plates grid's {} plates and {} contacts",
        read.len(),
        a.len()
    );
}

/// `benches/wood_peer.py --serve` in a child.
struct Peer {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
    version: String,
}

impl Peer {
    fn start() -> Result<Peer, String> {
        let python = std::env::var("PLATESD_WOOD_PYTHON").unwrap_or_else(|_| {
            let venv = "/tmp/woodvenv/bin/python";
            if Path::new(venv).exists() {
                venv.to_string()
            } else {
                "python3".to_string()
            }
        });
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/wood_peer.py");
        let mut child = Command::new(&python)
            .arg(&script)
            .arg("--serve")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("{python} does not start ({e}); set PLATESD_WOOD_PYTHON"))?;
        let stdin = child.stdin.take().ok_or("no stdin")?;
        let stdout = BufReader::new(child.stdout.take().ok_or("no stdout")?);
        let mut peer = Peer {
            child,
            stdin,
            stdout,
            version: String::new(),
        };
        let first = peer.line().map_err(|e| format!("{python}: {e}"))?;
        match first.strip_prefix("ready ") {
            Some(version) => {
                peer.version = version.to_string();
                Ok(peer)
            }
            None => {
                peer.quit();
                Err(format!(
                    "{python}: {} (set-up in benches/wood_peer.py; PLATESD_WOOD_PYTHON names the Python)",
                    first.trim_start_matches("error: ")
                ))
            }
        }
    }

    fn line(&mut self) -> Result<String, String> {
        let mut line = String::new();
        match self.stdout.read_line(&mut line) {
            Ok(0) => Err("the peer closed its output".to_string()),
            Ok(_) => Ok(line.trim_end().to_string()),
            Err(e) => Err(format!("reading the peer: {e}")),
        }
    }

    fn ask(&mut self, command: &str) -> Result<String, String> {
        writeln!(self.stdin, "{command}")
            .and_then(|()| self.stdin.flush())
            .map_err(|e| format!("writing to the peer: {e}"))?;
        let answer = self.line()?;
        match answer.strip_prefix("error: ") {
            Some(why) => Err(why.to_string()),
            None => Ok(answer),
        }
    }

    /// The file's plates as wood counts them.
    fn load(&mut self, path: &Path) -> Result<usize, String> {
        let answer = self.ask(&format!("load {}", path.display()))?;
        answer
            .strip_prefix("loaded ")
            .and_then(|n| n.parse().ok())
            .ok_or_else(|| format!("unexpected answer {answer:?}"))
    }

    /// One search: (ms, pairs).
    fn run(&mut self) -> Result<(f64, usize), String> {
        let answer = self.ask("run")?;
        let (ms, pairs) = answer
            .split_once(' ')
            .ok_or_else(|| format!("unexpected answer {answer:?}"))?;
        match (ms.parse(), pairs.parse()) {
            (Ok(ms), Ok(pairs)) => Ok((ms, pairs)),
            _ => Err(format!("unexpected answer {answer:?}")),
        }
    }

    fn quit(mut self) {
        let _ = writeln!(self.stdin, "quit");
        drop(self.stdin);
        let _ = self.child.wait();
    }
}

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        xs[n / 2]
    } else {
        (xs[n / 2 - 1] + xs[n / 2]) / 2.0
    }
}

fn ms(x: f64) -> String {
    if x >= 1000.0 {
        format!("{:.2} s", x / 1e3)
    } else if x >= 10.0 {
        format!("{x:.1} ms")
    } else if x >= 1.0 {
        format!("{x:.2} ms")
    } else {
        format!("{x:.3} ms")
    }
}

/// `/proc/loadavg`'s three load averages, or why not.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|e| format!("unknown ({e})"))
}
