//! Peak memory of writing a build's artefacts (issue 12): they are encoded,
//! compared and written one at a time, so that a build holds at most one
//! artefact's bytes at once, never all of them (74 MB at 1,458 plates).
//! Counted by a global allocator that records the peak of live bytes.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use platesd::driver::{self, Source};
use platesd::model::GeometryBytes;
use platesd::solve::{self, Timings};

/// The system allocator, counting the bytes live now and at most since the
/// last [`Counting::reset`].
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

impl Counting {
    /// Starts a new peak from what is live now; returns that.
    fn reset() -> usize {
        let live = LIVE.load(Ordering::SeqCst);
        PEAK.store(live, Ordering::SeqCst);
        live
    }

    fn peak() -> usize {
        PEAK.load(Ordering::SeqCst)
    }

    fn grew(size: usize) {
        let live = LIVE.fetch_add(size, Ordering::SeqCst) + size;
        PEAK.fetch_max(live, Ordering::SeqCst);
    }
}

// SAFETY: every call is forwarded to the system allocator unchanged; the
// counters are only statistics.
#[expect(
    unsafe_code,
    reason = "a global allocator is an unsafe trait: the bytes live while a build writes are counted here"
)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            Counting::grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::SeqCst);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                Counting::grew(new_size - layout.size());
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::SeqCst);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[path = "common/grid.rs"]
mod grid;

#[test]
fn a_build_holds_one_artefact_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grid.plates");
    let source = Source {
        display: path.display().to_string(),
        path,
        text: grid::two_layer_grid(6),
    };
    let mut timings = Timings::default();
    let parsed = solve::parse(&source.text, &mut timings);
    let solution = solve::solve(parsed, &GeometryBytes::new(), &mut timings);
    assert!(!solution.has_errors(), "{:?}", solution.diagnostics);
    let (largest, model_json, total, count) = {
        let files = driver::artefacts(&solution, "grid.plates", &source.text);
        let len = |name: &str| files.iter().find(|(p, _)| p == name).unwrap().1.len();
        let largest = files.iter().map(|(_, b)| b.len()).max().unwrap();
        let total: usize = files.iter().map(|(_, b)| b.len()).sum();
        (largest, len("model.json"), total, files.len())
    };
    // An STL per plate, the glb, model.json and report.md.
    assert_eq!(count, 2 * 6 * 6 + 3);

    // The glb is made from the plates' solids and the dowels' meshes, the
    // latter meshed only while it is encoded: count them.
    let dowels = {
        let base = Counting::reset();
        let parts = platesd::mesh::dowels(
            &solution.model,
            solution.contacts.as_deref().unwrap(),
            solution.joints.as_deref().unwrap(),
        );
        assert!(!parts.is_empty());
        Counting::peak() - base
    };
    for round in ["first build", "unchanged rebuild"] {
        let base = Counting::reset();
        let outcomes = driver::write_artefacts(&solution, &source, &dir.path().join("out"))
            .unwrap_or_else(|e| panic!("{}", e.message));
        let held = Counting::peak() - base;
        assert_eq!(outcomes.len(), count);
        eprintln!(
            "{round}: at most {held} bytes beside the solution; largest artefact {largest}, model.json {model_json}, dowels' meshes {dowels}, all artefacts {total}"
        );
        // The largest artefact and what it is made from (the dowels' meshes,
        // the glb's JSON chunk and document: a quarter of it at most), then
        // model.json; never all the artefacts at once.
        let bound = largest + largest / 4 + dowels + model_json;
        assert!(
            held <= bound,
            "{round}: {held} bytes held at once, more than {bound}: the largest artefact is {largest} bytes, all of them {total}"
        );
    }
}
