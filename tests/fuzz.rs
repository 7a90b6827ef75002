//! Mutation fuzzing of the whole pipeline (issue 14): real example sources
//! and geometry files (XML, OBJ, JSON) are mutated byte-wise (flips,
//! insertions of tokens that break things, deletions, duplications) and
//! solved in-process, from parsing through the meshes. Each case must return
//! without a panic, within a time bound and within a memory bound; the
//! memory is measured by this binary's own counting allocator.
//!
//! A normal `#[test]` with a fixed number of cases, so that it runs in CI
//! on every push and keeps the suite fast. `PLATESD_FUZZ_CASES=N` runs
//! more (locally, for a longer hunt).

use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use platesd::solve::{self, Timings};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Counts the bytes allocated now and the most ever allocated at once.
struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator unchanged; the
// counters are only statistics.
#[expect(
    unsafe_code,
    reason = "a global allocator is an unsafe trait: the memory bound is measured here"
)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `System::alloc`, with the caller's layout.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) };
        CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// One case may take this long. A solve of the examples takes tens of
/// milliseconds in a debug build; this bound only catches hangs and
/// super-linear blow-ups, on a loaded CI machine too.
const TIME: Duration = Duration::from_secs(20);
/// One case may allocate this much beyond what was live before it. The
/// examples' solves peak at a few MiB.
const MEMORY: usize = 512 << 20;

/// The tests of this binary share the allocator's counters: one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

fn cases() -> u32 {
    std::env::var("PLATESD_FUZZ_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(48)
}

fn read(relative: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Tokens that break things when inserted anywhere.
const TOKENS: &[&str] = &[
    ";",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\"",
    "\r",
    "\n",
    "\r\n",
    "//",
    "/*",
    "*/",
    "1e308",
    "-1e308",
    "1e-320",
    "18446744073709551617",
    "0",
    "-0",
    "NaN",
    "inf",
    "1e306m",
    "deg",
    "\u{1b}[2J",
    "\u{feff}",
    "é",
    "\0",
    "plate",
    "module",
    "sequence",
    "import",
    "contact",
    "none",
    "default",
    "insertion",
    "cone((0,0,1), 180deg)",
    "halflap(depth: 0.999999)",
    "<x>1</x>",
    "<point>",
    "</point>",
    "</Polyline>",
    "<Polyline>",
    "v 1e308 0 0\n",
    "f 1 2 3\n",
    "o a\n",
    "{\"name\": \"a\"}",
    "[[0,0,0]]",
    "\"plates\"",
];

/// One byte-level change, positions as fractions of the length.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(prop::sample::Index, u8),
    Insert(prop::sample::Index, &'static str),
    Delete(prop::sample::Index, usize),
    Duplicate(prop::sample::Index, usize, prop::sample::Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<prop::sample::Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<prop::sample::Index>(), prop::sample::select(TOKENS))
            .prop_map(|(i, t)| Mutation::Insert(i, t)),
        (any::<prop::sample::Index>(), 1usize..64).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (
            any::<prop::sample::Index>(),
            1usize..256,
            any::<prop::sample::Index>()
        )
            .prop_map(|(i, n, at)| Mutation::Duplicate(i, n, at)),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let len = bytes.len().max(1);
    match m {
        Mutation::Flip(i, b) if !bytes.is_empty() => {
            let i = i.index(len);
            bytes[i] ^= b | 1;
        }
        Mutation::Flip(..) => {}
        Mutation::Insert(i, t) => {
            let i = i.index(len + 1).min(bytes.len());
            bytes.splice(i..i, t.bytes());
        }
        Mutation::Delete(i, n) => {
            let i = i.index(len).min(bytes.len());
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
        Mutation::Duplicate(i, n, at) => {
            let i = i.index(len).min(bytes.len());
            let end = (i + n).min(bytes.len());
            let piece = bytes[i..end].to_vec();
            let at = at.index(bytes.len() + 1);
            bytes.splice(at..at, piece);
        }
    }
}

/// Solves `text` with `files` as the geometry it may import (by path as
/// written), checking the bounds; the error says which was broken.
fn solve_bounded(text: &str, files: &BTreeMap<String, Vec<u8>>) -> Result<(), String> {
    let before = CURRENT.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let start = Instant::now();
    let mut timings = Timings::default();
    let parsed = solve::parse(text, &mut timings);
    let geometry = parsed
        .imports
        .iter()
        .map(|(path, _)| {
            let bytes = files
                .get(path)
                .cloned()
                .ok_or_else(|| "no such file".to_string());
            (path.clone(), bytes)
        })
        .collect();
    let solution = solve::solve(parsed, &geometry, &mut timings);
    // What people read must be renderable: every span inside the text.
    for d in &solution.diagnostics {
        let _ = platesd::render::human(d, "fuzz.plates", text);
    }
    let took = start.elapsed();
    let peak = PEAK.load(Ordering::Relaxed).saturating_sub(before);
    drop(solution);
    if took > TIME {
        return Err(format!("took {took:?}"));
    }
    if peak > MEMORY {
        return Err(format!("allocated {} MiB", peak >> 20));
    }
    Ok(())
}

/// Runs `cases()` mutated versions of `seed` through `check`.
fn fuzz(seed: Vec<u8>, check: impl Fn(&[u8]) -> Result<(), String>) {
    let _serial = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        max_shrink_iters: 64,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let result = runner.run(&prop::collection::vec(mutation(), 1..8), |mutations| {
        let mut bytes = seed.clone();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        check(&bytes).map_err(TestCaseError::fail)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn mutated_sources_solve_within_bounds() {
    let box_xml = read("examples/box/box.xml");
    let hilti_xml = read("examples/hilti/hilti.xml");
    let files: BTreeMap<String, Vec<u8>> = [
        ("box.xml".to_string(), box_xml),
        ("hilti.xml".to_string(), hilti_xml),
    ]
    .into_iter()
    .collect();
    for example in [
        "examples/box/box.plates",
        "examples/beam/beam.plates",
        "examples/pavilion/pavilion.plates",
        "examples/hilti/hilti.plates",
    ] {
        fuzz(read(example), |bytes| {
            solve_bounded(&String::from_utf8_lossy(bytes), &files)
                .map_err(|e| format!("{example}: {e}"))
        });
    }
}

/// A cube of 100 × 100 × 20 as OBJ, one object.
const CUBE_OBJ: &str = "o slab
v 0 0 0\nv 100 0 0\nv 100 100 0\nv 0 100 0
v 0 0 20\nv 100 0 20\nv 100 100 20\nv 0 100 20
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8
";

/// Two stacked plates as the JSON plate list.
const STACK_JSON: &str = r#"{"plates": [
  {"name": "a", "bottom": [[0,0,0],[100,0,0],[100,100,0],[0,100,0]], "top": [[0,0,10],[100,0,10],[100,100,10],[0,100,10]]},
  {"name": "b", "bottom": [[0,0,10],[100,0,10],[100,100,10],[0,100,10]], "top": [[0,0,20],[100,0,20],[100,100,20],[0,100,20]],
   "holes": [{"bottom": [[40,40,10],[40,60,10],[60,60,10],[60,40,10]], "top": [[40,40,20],[40,60,20],[60,60,20],[60,40,20]]}]}
]}"#;

#[test]
fn mutated_geometry_files_import_within_bounds() {
    let seeds: [(&str, Vec<u8>); 4] = [
        ("g.xml", read("examples/box/box.xml")),
        (
            "g.xml",
            read("tests/data/ibois/type_plates_name_side_to_side_edge_outofplane_tetra.xml"),
        ),
        ("g.obj", CUBE_OBJ.as_bytes().to_vec()),
        ("g.json", STACK_JSON.as_bytes().to_vec()),
    ];
    for (name, seed) in seeds {
        let text = format!("import \"{name}\" as g;\n");
        fuzz(seed, |bytes| {
            let files = [(name.to_string(), bytes.to_vec())].into_iter().collect();
            solve_bounded(&text, &files).map_err(|e| format!("{name}: {e}"))
        });
    }
}
