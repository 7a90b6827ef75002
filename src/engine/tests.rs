//! The engine gives what the plain pipeline gives, and recomputes only
//! what an edit touched (measured with its counters).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::*;
use crate::diagnostics::code;
use crate::model::{ElementKind, GeometryBytes, PlateGeometry};

/// Geometry files in memory.
#[derive(Default)]
struct Mem(HashMap<PathBuf, Vec<u8>>);

impl Files for Mem {
    fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
        self.0
            .get(path)
            .cloned()
            .ok_or_else(|| "no such file".into())
    }
}

/// The plain pipeline on the same input.
fn plain(path: &Path, text: &str, files: &dyn Files) -> Solution {
    let mut t = Timings::default();
    let parsed = solve::parse(text, &mut t);
    let base = absolute(path)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let mut geometry = GeometryBytes::new();
    for (p, _) in &parsed.imports {
        geometry.insert(p.clone(), files.read(&absolute(&base.join(p))));
    }
    solve::solve(parsed, &geometry, &mut t)
}

/// Solves with the engine, checks the result against the plain pipeline,
/// returns this solve's counters.
fn step(
    engine: &mut Engine,
    path: &Path,
    text: &str,
    files: &dyn Files,
) -> (Arc<Solution>, Counters) {
    let before = engine.counters();
    let snapshot = engine.solve(path, text, files, &mut Timings::default());
    let expected = plain(path, text, files);
    assert!(
        *snapshot.solution == expected,
        "the engine and the pipeline differ after this text:\n{text}\nengine diagnostics: {:?}\npipeline: {:?}",
        snapshot.solution.diagnostics,
        expected.diagnostics
    );
    (snapshot.solution, engine.counters().since(&before))
}

/// Two layers of `k × k` plates 100 × 100 × 10 mm, side to side in each
/// layer, the upper one shifted by half a plate onto the lower.
fn grid(k: usize) -> String {
    let mut s = String::from("units mm;\ntolerance(distance: 0.1mm, angle: 0.5deg);\n\n");
    let mut layers = Vec::new();
    for (layer, (shift, z)) in [(0.0, 0.0), (50.0, 10.0)].into_iter().enumerate() {
        let mut names = Vec::new();
        for i in 0..k {
            for j in 0..k {
                let (x, y) = (i as f64 * 100.0 + shift, j as f64 * 100.0 + shift);
                let (x1, y1) = (x + 100.0, y + 100.0);
                let name = format!("p{layer}_{i}_{j}");
                let _ = writeln!(
                    s,
                    "plate {name} = extrude(outline: [({x}, {y}, {z}), ({x1}, {y}, {z}), ({x1}, {y1}, {z}), ({x}, {y1}, {z})], thickness: 10);"
                );
                names.push(name);
            }
        }
        layers.push(format!("[{}]", names.join(", ")));
    }
    let _ = writeln!(s, "\nsequence [{}];\n", layers.join(", "));
    s.push_str("joints {\n    face_to_face: dowel(count: 2, circle: 20, radius: 4);\n    side_to_side: finger(count: 1, width: 30);\n}\n\n");
    s.push_str("contact(p1_0_0, p0_0_0): default insertion cone((0, 0, -1), 30deg);\n");
    s
}

fn source() -> PathBuf {
    absolute(Path::new("m.plates"))
}

#[test]
fn a_comment_or_blank_line_between_statements_recomputes_nothing_after_parsing() {
    let (mut engine, files, text) = (Engine::new(), Mem::default(), grid(3));
    let (first, c) = step(&mut engine, &source(), &text, &files);
    assert!(first.assembly.is_some(), "{:?}", first.diagnostics);
    assert!(first.diagnostics.is_empty(), "{:?}", first.diagnostics);
    assert_eq!(c.solid_runs, 18, "{c}");
    assert!(c.joint_runs > 0 && c.joint_hits == 0, "{c}");
    assert_eq!(
        (
            c.parse_runs,
            c.lower_runs,
            c.plate_runs,
            c.broad_runs,
            c.assembly_runs
        ),
        (1, 1, 18, 1, 1)
    );
    assert!(c.pair_runs > 0);
    let commented = text.replace("\nsequence", "// the order of assembly\n\nsequence");
    let (_, c) = step(&mut engine, &source(), &commented, &files);
    assert_eq!(
        c,
        Counters {
            parse_hits: 1,
            lower_hits: 1,
            broad_hits: 1,
            pair_hits: c.pair_hits,
            assembly_hits: 1,
            joint_hits: c.joint_hits,
            solid_hits: 18,
            fabrication_hits: 18,
            ..Counters::default()
        },
        "{c}"
    );
    assert!(c.joint_hits > 0, "{c}");
    // Typing in the comment, a key at a time.
    let mut typed = commented.clone();
    let end = typed.find("assembly\n").expect("the comment") + "assembly".len();
    for (i, ch) in " first layer".chars().enumerate() {
        typed.insert(end + i, ch);
        let (_, c) = step(&mut engine, &source(), &typed, &files);
        assert_eq!(
            (c.parse_hits, c.lower_hits, c.assembly_hits),
            (1, 1, 1),
            "{c}"
        );
    }
    // The same text again.
    let (_, c) = step(&mut engine, &source(), &typed, &files);
    assert_eq!(
        (c.parse_hits, c.lower_hits, c.assembly_hits, c.pair_runs),
        (1, 1, 1, 0)
    );
}

#[test]
fn whitespace_inside_a_statement_relowers_and_reuses_the_rest() {
    let (mut engine, files, text) = (Engine::new(), Mem::default(), grid(3));
    step(&mut engine, &source(), &text, &files);
    let spaced = text.replacen("thickness: 10);", "thickness:   10 );", 1);
    let (_, c) = step(&mut engine, &source(), &spaced, &files);
    // Only the edited statement is parsed again (`reparse.rs`), so the parse
    // counts as a hit; the tree changed, so the lowering runs.
    assert_eq!(
        (c.parse_hits, c.lower_runs, c.plate_runs, c.plate_hits),
        (1, 1, 0, 18),
        "{c}"
    );
    assert_eq!(
        (c.broad_hits, c.pair_runs, c.assembly_hits),
        (1, 0, 1),
        "{c}"
    );
}

#[test]
fn a_joint_parameter_or_a_constraint_recomputes_the_assembly_at_most() {
    let (mut engine, files, text) = (Engine::new(), Mem::default(), grid(3));
    step(&mut engine, &source(), &text, &files);
    // A default joint's parameter: the assembly does not read them.
    let dowels = text.replace("dowel(count: 2,", "dowel(count: 3,");
    let (_, c) = step(&mut engine, &source(), &dowels, &files);
    assert_eq!(
        (
            c.lower_runs,
            c.plate_runs,
            c.broad_hits,
            c.pair_runs,
            c.assembly_hits
        ),
        (1, 0, 1, 0, 1),
        "{c}"
    );
    // Only the dowels are rebuilt; the fingers are reused.
    assert!(c.joint_runs > 0 && c.joint_hits > 0, "{c}");
    let fingers = c.joint_hits;
    // A custom constraint, then a contact's own joint: the assembly only.
    let cone = dowels.replace("cone((0, 0, -1), 30deg)", "cone((0, 0, -1), 20deg)");
    let joint = cone.replace("default insertion", "dowel(count: 4, circle: 20) insertion");
    for edit in [&cone, &joint] {
        let (_, c) = step(&mut engine, &source(), edit, &files);
        assert_eq!(
            (
                c.lower_runs,
                c.plate_runs,
                c.broad_hits,
                c.pair_runs,
                c.assembly_runs
            ),
            (1, 0, 1, 0, 1),
            "{c}"
        );
    }
    // That joint's parameter: not even the assembly.
    let more = joint.replace(
        "dowel(count: 4, circle: 20)",
        "dowel(count: 5, circle: 20, radius: 5mm)",
    );
    let (solved, c) = step(&mut engine, &source(), &more, &files);
    assert_eq!(
        (c.lower_runs, c.pair_runs, c.assembly_hits),
        (1, 0, 1),
        "{c}"
    );
    // One joint and the solids of its two plates are rebuilt.
    assert!(solved.diagnostics.is_empty(), "{:?}", solved.diagnostics);
    assert_eq!(
        (c.joint_runs, c.solid_runs, c.solid_hits),
        (1, 2, 16),
        "{c}"
    );
    assert!(c.joint_hits >= fingers, "{c}");
}

#[test]
fn moving_one_plate_recomputes_its_validation_and_its_pairs_only() {
    let (mut engine, files, text) = (Engine::new(), Mem::default(), grid(3));
    step(&mut engine, &source(), &text, &files);
    // p1_1_1 (150..250 × 150..250) slides 5 mm along x, still on its four.
    let moved = text.replace(
        "[(150, 150, 10), (250, 150, 10), (250, 250, 10), (150, 250, 10)]",
        "[(155, 150, 10), (255, 150, 10), (255, 250, 10), (155, 250, 10)]",
    );
    assert_ne!(moved, text);
    let (solution, c) = step(&mut engine, &source(), &moved, &files);
    let id = solution.model.plate_by_name("p1_1_1").expect("the plate");
    let plates: Vec<Option<&PlateGeometry>> = solution
        .model
        .plates
        .iter()
        .map(|p| p.geometry.as_ref())
        .collect();
    let its_pairs = crate::topology::candidate_pairs(&plates, &solution.model.tolerance)
        .into_iter()
        .filter(|&(i, j)| i == id || j == id)
        .count() as u64;
    assert!(its_pairs >= 4);
    assert_eq!((c.plate_runs, c.plate_hits), (1, 17), "{c}");
    assert_eq!((c.broad_runs, c.pair_runs), (1, its_pairs), "{c}");
    assert_eq!(c.assembly_runs, 1, "{c}");
}

#[test]
fn an_error_keeps_the_later_stages_for_when_it_is_fixed() {
    let (mut engine, files, text) = (Engine::new(), Mem::default(), grid(2));
    step(&mut engine, &source(), &text, &files);
    // A negative thickness: a plate without geometry, no topology.
    let broken = text.replacen("thickness: 10);", "thickness: -10);", 1);
    let (s, c) = step(&mut engine, &source(), &broken, &files);
    assert!(s.has_errors() && s.contacts.is_none());
    assert_eq!(
        (c.broad_runs, c.broad_hits, c.assembly_runs, c.assembly_hits),
        (0, 0, 0, 0)
    );
    // A syntax error: topology runs, assembly does not.
    let (s, _) = step(&mut engine, &source(), &format!("{text}plate ;\n"), &files);
    assert!(s.contacts.is_some() && s.assembly.is_none());
    let (_, c) = step(&mut engine, &source(), &text, &files);
    assert_eq!((c.pair_runs, c.assembly_hits), (0, 1), "{c}");
}

#[test]
fn geometry_files_are_read_through_files_and_cached_by_their_bytes() {
    let dir = absolute(Path::new("/project"));
    let path = dir.join("box.plates");
    let xml = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/box/box.xml"))
        .expect("the example");
    let mut files = Mem::default();
    files.0.insert(dir.join("box.xml"), xml.clone());
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/box/box.plates"
    ))
    .expect("the example");
    let mut engine = Engine::new();
    let (s, c) = step(&mut engine, &path, &text, &files);
    assert!(!s.has_errors(), "{:?}", s.diagnostics);
    assert_eq!((c.import_runs, c.plate_runs), (1, 6));
    let snapshot = engine.solve(&path, &text, &files, &mut Timings::default());
    assert_eq!(snapshot.dependencies, vec![dir.join("box.xml")]);
    // The lid moves in the source: the file's plates are reused.
    let lifted = text.replace(
        "[(0, 0, 400), (500, 0, 400), (500, 400, 400), (0, 400, 400)]",
        "[(1, 0, 400), (501, 0, 400), (501, 400, 400), (1, 400, 400)]",
    );
    assert_ne!(lifted, text);
    let (_, c) = step(&mut engine, &path, &lifted, &files);
    assert_eq!(
        (c.import_hits, c.plate_runs, c.plate_hits),
        (1, 1, 5),
        "{c}"
    );
    // The file changes: read again; its unchanged plates validate from cache.
    // The floor's bottom drops by 1 mm: the floor alone is validated again.
    let changed =
        String::from_utf8(xml.clone())
            .expect("UTF-8")
            .replacen("<z>0</z>", "<z>-1</z>", 5);
    files.0.insert(dir.join("box.xml"), changed.into_bytes());
    let (s, c) = step(&mut engine, &path, &lifted, &files);
    assert!(!s.has_errors(), "{:?}", s.diagnostics);
    assert_eq!(
        (c.import_runs, c.lower_runs, c.plate_runs, c.plate_hits),
        (1, 1, 1, 5),
        "{c}"
    );
    // The file disappears: a dependency still, and an error.
    files.0.clear();
    let (s, _) = step(&mut engine, &path, &lifted, &files);
    assert!(s.has_errors());
    let snapshot = engine.solve(&path, &lifted, &files, &mut Timings::default());
    assert_eq!(snapshot.dependencies, vec![dir.join("box.xml")]);
}

#[test]
fn caches_hold_only_what_the_latest_solves_use() {
    let (mut engine, files) = (Engine::new(), Mem::default());
    let text = grid(3);
    // Each candidate pair of distinct plates has its own key.
    let pairs_of = |s: &Solution| {
        let plates: Vec<Option<&PlateGeometry>> =
            s.model.plates.iter().map(|p| p.geometry.as_ref()).collect();
        crate::topology::candidate_pairs(&plates, &s.model.tolerance).len()
    };
    for dx in 0..12 {
        let moved = text.replace(
            "[(150, 150, 10), (250, 150, 10), (250, 250, 10), (150, 250, 10)]",
            &format!(
                "[({0}, 150, 10), ({1}, 150, 10), ({1}, 250, 10), ({0}, 250, 10)]",
                150 + dx,
                250 + dx
            ),
        );
        let s = engine.solve(&source(), &moved, &files, &mut Timings::default());
        let expected = CacheSizes {
            sources: 1,
            imports: 0,
            plates: 18,
            pairs: pairs_of(&s.solution),
        };
        assert_eq!(engine.cache_sizes(), expected, "after a move of {dx} mm");
    }
    // A second source with the same plates shares their entries.
    let other = absolute(Path::new("other.plates"));
    engine.solve(&other, &text, &files, &mut Timings::default());
    assert_eq!(engine.cache_sizes().sources, 2);
    engine.forget(&source());
    engine.forget(&other);
    assert_eq!(engine.cache_sizes(), CacheSizes::default());
}

/// Each example and each IBOIS dataset: the same solution and byte for
/// byte the same artefacts as the plain pipeline.
#[test]
fn examples_and_datasets_solve_as_the_plain_pipeline() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sources: Vec<(PathBuf, String)> = [
        "beam/beam.plates",
        "box/box.plates",
        "hilti/hilti.plates",
        "pavilion/pavilion.plates",
    ]
    .iter()
    .map(|e| {
        let p = root.join("examples").join(e);
        let text = std::fs::read_to_string(&p).expect("the example");
        (p, text)
    })
    .collect();
    let datasets = root.join("tests/data/ibois");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&datasets)
        .map(|d| {
            d.filter_map(|e| Some(e.ok()?.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "xml"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    assert!(
        names.len() >= 14,
        "the IBOIS datasets in tests/data/ibois: {names:?}"
    );
    for xml in names {
        let tolerance = if xml.to_string_lossy().contains("vidychapel") {
            "tolerance(planarity: 2.5mm, angle: 1.5deg);\n"
        } else {
            ""
        };
        let text = format!("{tolerance}import \"{}\" as d;\n", xml.display());
        sources.push((datasets.join("d.plates"), text));
    }
    let mut engine = Engine::new();
    for (path, text) in &sources {
        let (solution, _) = step(&mut engine, path, text, &DiskFiles);
        let expected = plain(path, text, &DiskFiles);
        assert_eq!(
            driver::artefacts(&solution, "m.plates", text),
            driver::artefacts(&expected, "m.plates", text)
        );
        // Again, now from the caches, with a comment added.
        let again = format!("// again\n{text}");
        let (solution, c) = step(&mut engine, path, &again, &DiskFiles);
        assert_eq!(
            c.pair_runs + c.plate_runs + c.import_runs,
            0,
            "{}: {c}",
            path.display()
        );
        assert_eq!(
            driver::artefacts(&solution, "m.plates", &again),
            driver::artefacts(&plain(path, &again, &DiskFiles), "m.plates", &again)
        );
    }
}

/// Random small edits, cumulative (so through broken states and back),
/// each checked against the plain pipeline: the reparse shortcut and the
/// span maps may never show a stale location. Rounds of ten edits
/// alternate: trivia at line starts (where the gaps between statements are,
/// the shortcut's case), then anything anywhere.
#[test]
fn random_edits_always_solve_as_the_plain_pipeline() {
    let original = grid(2);
    let mut text = original.clone();
    let mut held: Option<Arc<Solution>> = None;
    let (mut engine, files) = (Engine::new(), Mem::default());
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |n: usize| {
        // xorshift64: a fixed, reproducible sequence.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    const TRIVIA: [&str; 6] = [" ", "\n", "\n\n", "// c\n", "/* c */", "\t"];
    const ANY: [&str; 8] = ["//", "/*", "*/", ";", "1", "a", ")", " // c"];
    for round in 0..160 {
        if round % 10 == 0 {
            text = original.clone();
        }
        let anything = (round / 10) % 2 == 1;
        let mut at = next(text.len() + 1);
        if !anything {
            at = text[..at].rfind('\n').map_or(0, |i| i + 1);
        }
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        if anything && next(3) == 0 && at < text.len() {
            let mut end = (at + 1 + next(4)).min(text.len());
            while !text.is_char_boundary(end) {
                end += 1;
            }
            text.replace_range(at..end, "");
        } else if anything {
            text.insert_str(at, ANY[next(ANY.len())]);
        } else {
            text.insert_str(at, TRIVIA[next(TRIVIA.len())]);
        }
        // Every other solution is still held when the next solve runs (a
        // language server's hover): its parts are copied, not moved.
        let (solution, _) = step(&mut engine, &source(), &text, &files);
        held = (round % 2 == 0).then_some(solution);
    }
    drop(held);
    // Both ways were taken: trees reused and moved, and parsed anew.
    let c = engine.counters();
    assert!(
        c.parse_hits > 60 && c.lower_hits > 60 && c.parse_runs > 60,
        "{c:?}"
    );
}

/// A language server keeps the engine behind a lock and hands snapshots to
/// other threads.
#[test]
fn the_engine_and_its_snapshots_cross_threads() {
    fn send<T: Send>() {}
    fn shared<T: Send + Sync>() {}
    send::<Engine>();
    shared::<Snapshot>();
}

/// One contact's joint parameter on a grid of 968 plates: one joint and
/// the solids of its two plates are rebuilt, everything else is taken
/// again (the defaults of `joints {}`, which this contact's joint
/// overrides, are not edited).
#[test]
fn one_contacts_joint_parameter_rebuilds_one_joint_and_two_solids_of_968_plates() {
    let (mut engine, files) = (Engine::new(), Mem::default());
    let written = "contact(p0_0_0, p0_0_1): finger(count: 1, width: 30);";
    let text = format!("{}{written}\n", grid(22));
    let mut t = Timings::default();
    let first = engine.solve(&source(), &text, &files, &mut t);
    assert!(
        !first.solution.has_errors(),
        "{:?}",
        first.solution.diagnostics
    );
    let before = engine.counters();
    let edit = text.replace(
        written,
        "contact(p0_0_0, p0_0_1): finger(count: 1, width: 25);",
    );
    let solved = engine.solve(&source(), &edit, &files, &mut t);
    let c = engine.counters().since(&before);
    assert!(
        !solved.solution.has_errors(),
        "{:?}",
        solved.solution.diagnostics
    );
    let joints = solved
        .solution
        .joints
        .as_ref()
        .map_or(0, |j| j.joints.len());
    let plates = solved.solution.model.plates.len();
    assert_eq!(plates, 968);
    assert!(joints > 1800, "{joints} joints");
    assert_eq!(
        (c.assembly_hits, c.joint_runs, c.solid_runs, c.solid_hits),
        (1, 1, 2, 966),
        "{c}"
    );
    assert!(c.joint_hits > 1800, "{c}");
    // And it is the solution of a solve from nothing.
    assert!(*solved.solution == plain(&source(), &edit, &files));
}

#[test]
fn an_edit_of_one_joint_replans_only_the_plates_it_touched() {
    let (mut engine, files) = (Engine::new(), Mem::default());
    let text = format!("{}machine router(tool: 6mm);\n", grid(3)).replace(
        "default insertion cone",
        "dowel(count: 2, circle: 20) insertion cone",
    );
    let (solved, c) = step(&mut engine, &source(), &text, &files);
    assert!(!solved.has_errors(), "{:?}", solved.diagnostics);
    let planned = solved.fabrication.as_ref().unwrap();
    assert_eq!(planned.plates.iter().filter(|p| p.is_some()).count(), 18);
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (18, 0), "{c}");
    // That contact's joint: its two plates are planned again.
    let edited = text.replace(
        "dowel(count: 2, circle: 20) insertion",
        "dowel(count: 3, circle: 20) insertion",
    );
    let (_, c) = step(&mut engine, &source(), &edited, &files);
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (2, 16), "{c}");
    // A comment: nothing.
    let (_, c) = step(
        &mut engine,
        &source(),
        &format!("{edited}// done\n"),
        &files,
    );
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (0, 18), "{c}");
    // The machine's tool: every plate.
    let tool = edited.replace("tool: 6mm", "tool: 5mm");
    let (_, c) = step(&mut engine, &source(), &tool, &files);
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (18, 0), "{c}");
}

/// A plan's key is a fingerprint of what the plan reads beyond its
/// contours: the names its cuts and refusals are written with, and the
/// face it lies on. A rename re-plans the plates whose joints name the
/// plate (it and its eight neighbours in the grid), a flip the flipped
/// plate alone; `step` checks each result against a solve from nothing.
#[test]
fn a_rename_or_a_flip_replans_exactly_the_plates_that_read_it() {
    let (mut engine, files) = (Engine::new(), Mem::default());
    // The default machine's 12 mm tool refuses every 8.2 mm dowel hole:
    // every plate is listed with a refusal that names its contact.
    let text = grid(3).replace(
        "default insertion cone",
        "dowel(count: 2, circle: 20) insertion cone",
    );
    let (solved, c) = step(&mut engine, &source(), &text, &files);
    let unplanned = &solved.fabrication.as_ref().unwrap().unplanned;
    assert_eq!(unplanned.len(), 18);
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (18, 0), "{c}");
    let renamed = text.replace("p0_1_1", "q0_1_1");
    let (solved, c) = step(&mut engine, &source(), &renamed, &files);
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (9, 9), "{c}");
    let unplanned = &solved.fabrication.as_ref().unwrap().unplanned;
    assert!(unplanned.iter().any(|(_, why)| why.contains("q0_1_1")));
    assert!(!unplanned.iter().any(|(_, why)| why.contains("p0_1_1")));
    // A declared machine that cuts them all, then one plate flipped.
    let machine = format!("{renamed}machine router(tool: 6mm);\n");
    let (solved, c) = step(&mut engine, &source(), &machine, &files);
    assert!(!solved.has_errors(), "{:?}", solved.diagnostics);
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (18, 0), "{c}");
    let flipped = machine.replace("tool: 6mm", "tool: 6mm, flip: [q0_1_1]");
    let (solved, c) = step(&mut engine, &source(), &flipped, &files);
    assert_eq!((c.fabrication_runs, c.fabrication_hits), (1, 17), "{c}");
    let plans = &solved.fabrication.as_ref().unwrap().plates;
    assert!(plans.iter().all(Option::is_some));
}

/// The robot stage is memoised per module: an edit outside a module does
/// not solve its frames again; an edit inside one solves that one only.
#[test]
fn an_edit_outside_a_module_does_not_recompute_its_robot_program() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/pavilion/pavilion.plates");
    let text = std::fs::read_to_string(&path).expect("the pavilion");
    let files = Mem::default();
    let mut engine = Engine::new();
    let (first, c) = step(&mut engine, &path, &text, &files);
    assert_eq!((c.robot_runs, c.robot_hits), (2, 0), "{c}");
    let programs = |s: &Solution| s.robot.as_ref().expect("the programs").programs.clone();
    let before = programs(&first);
    // The roof is in no module the robot assembles.
    let roof = text.replace(
        "(0, 2, 2.4)],\n    thickness: 0.04",
        "(0, 2, 2.4)],\n    thickness: 0.05",
    );
    assert_ne!(roof, text);
    let (s, c) = step(&mut engine, &path, &roof, &files);
    assert_eq!((c.robot_runs, c.robot_hits), (0, 2), "{c}");
    // Taken again, not recomputed to equal values: the same allocations.
    assert!(
        programs(&s)
            .iter()
            .zip(&before)
            .all(|(a, b)| Arc::ptr_eq(a, b))
    );
    // A panel of the east wall: the east program only.
    let east = roof.replace(
        "(3, 1, 2.4)],\n    thickness: 4cm",
        "(3, 1, 2.4)],\n    thickness: 3.5cm",
    );
    assert_ne!(east, roof);
    let (s, c) = step(&mut engine, &path, &east, &files);
    assert_eq!((c.robot_runs, c.robot_hits), (1, 1), "{c}");
    let after = programs(&s);
    assert!(Arc::ptr_eq(&after[0], &before[0]) && after[0].module == "west");
    assert!(!Arc::ptr_eq(&after[1], &before[1]));
}

#[test]
fn a_half_laps_parameters_are_an_input_of_the_assembly() {
    // Two crossings 15 mm apart on `p` (see joints::crossings): with the
    // default half-lap, the assembly turns the sense of (p, q2) so that the
    // slots fit; with its depth written, it must not, and the engine must
    // plan again rather than take the turned senses from the last solve.
    let plates = "\
plate p = extrude(outline: [(0,0,0), (0,1000,0), (0,1000,100), (0,0,100)], thickness: 20);
plate q1 = extrude(outline: [(-500,480,70), (30,480,70), (30,480,130), (-500,480,130)], thickness: 20);
plate q2 = extrude(outline: [(-50,495,-40), (1000,495,566.22), (1000,495,626.22), (-50,495,20)], thickness: 20);
sequence [q2, p, q1];
";
    let (mut engine, files) = (Engine::new(), Mem::default());
    let text = format!("{plates}contact(p, q2): halflap(clearance: 0);\n");
    let (first, _) = step(&mut engine, &source(), &text, &files);
    let turned = |s: &Solution| s.assembly.as_ref().map(|a| a.turned.clone());
    assert_eq!(turned(&first), Some(vec![1]));
    let text = format!("{plates}contact(p, q2): halflap(depth: 0.5);\n");
    let (second, c) = step(&mut engine, &source(), &text, &files);
    assert_eq!(turned(&second), Some(vec![]));
    assert_eq!((c.assembly_runs, c.assembly_hits), (1, 0), "{c}");
}

#[test]
fn writing_a_side_to_side_default_plans_the_assembly_again() {
    // The key `k` crosses the two plates of the seam (a, b): with no
    // `side_to_side` default the assembly gives the seam up (see
    // `assembly::plan`); once one is written the seam is the designer's,
    // and the engine must not take the assembly of the last solve.
    let plates = "\
plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
plate b = extrude(outline: [(100,0,0), (200,0,0), (200,100,0), (100,100,0)], thickness: 10);
plate k = extrude(outline: [(50,45,-20), (150,45,-20), (150,45,30), (50,45,30)], thickness: 10);
sequence auto;
";
    let (mut engine, files) = (Engine::new(), Mem::default());
    let (first, _) = step(&mut engine, &source(), plates, &files);
    let text = format!("{plates}joints {{\n    side_to_side: finger(count: 1, width: 30);\n}}\n");
    let (second, c) = step(&mut engine, &source(), &text, &files);
    let discarded = |s: &Solution| s.assembly.as_ref().map(|a| a.discarded.clone());
    assert_eq!(discarded(&first), Some(vec![true, false, false]));
    assert_eq!(discarded(&second), Some(vec![false, false, false]));
    assert_eq!((c.assembly_runs, c.assembly_hits), (1, 0), "{c}");
}

#[test]
fn a_reused_assembly_is_located_through_the_new_source_map_without_any_remap() {
    // `c` touches nothing: the assembly stage warns at the element `c`.
    let text = "\
units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(100, 0, 0), (200, 0, 0), (200, 100, 0), (100, 100, 0)], thickness: 10);
plate c = extrude(outline: [(500, 0, 0), (600, 0, 0), (600, 100, 0), (500, 100, 0)], thickness: 10);
sequence [a, b, c];
";
    let (mut engine, files) = (Engine::new(), Mem::default());
    let (first, _) = step(&mut engine, &source(), text, &files);
    let at = |s: &Solution, text: &str| -> Vec<(String, String)> {
        s.diagnostics
            .iter()
            .map(|d| {
                (
                    d.code.0.to_string(),
                    text[d.span.start..d.span.end].to_string(),
                )
            })
            .collect()
    };
    let expected = vec![(code::NEEDS_SUPPORT.0.to_string(), "c".to_string())];
    assert_eq!(at(&first, text), expected, "{:?}", first.diagnostics);
    // Every statement moves: by a comment (the tree moved, the model
    // reused), then by a statement (the model lowered again); the
    // assembly, and its diagnostics, are the last solve's as they are.
    let commented = format!("// an assembly with a support\n{text}");
    let (s, c) = step(&mut engine, &source(), &commented, &files);
    assert_eq!((c.lower_hits, c.assembly_hits), (1, 1), "{c}");
    assert_eq!(at(&s, &commented), expected);
    let written = format!("output \"out\";\n{commented}");
    let (s, c) = step(&mut engine, &source(), &written, &files);
    assert_eq!((c.lower_runs, c.assembly_hits), (1, 1), "{c}");
    assert_eq!(at(&s, &written), expected);
}

#[test]
fn a_step_of_a_planned_module_is_located_at_its_element_as_written() {
    // `auto` reorders the module; the first step's moving plate touches
    // only `c`, which touches nothing: the warning is at that plate as
    // written, not at the element written at the step's place.
    let text = "\
units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(100, 0, 0), (200, 0, 0), (200, 100, 0), (100, 100, 0)], thickness: 10);
plate c = extrude(outline: [(500, 0, 0), (600, 0, 0), (600, 100, 0), (500, 100, 0)], thickness: 10);
sequence auto [c, a, b];
";
    let (mut engine, files) = (Engine::new(), Mem::default());
    let (s, _) = step(&mut engine, &source(), text, &files);
    let plan = &s.assembly.as_ref().expect("assembled").plans[0];
    let support = s.diagnostics.iter().find(|d| d.code == code::NEEDS_SUPPORT);
    let support = support.unwrap_or_else(|| panic!("{:?} {:?}", plan.order, s.diagnostics));
    assert_ne!(
        plan.order[1], 1,
        "the plan reorders the step: {:?}",
        plan.order
    );
    let module = &s.model.sequence.modules[plan.module];
    let ElementKind::Plate(p) = module.elements[plan.order[1]].kind else {
        panic!("a plate");
    };
    assert_eq!(
        &text[support.span.start..support.span.end],
        s.model.plates[p].name,
        "{:?}",
        plan.order
    );
}

#[test]
fn a_reused_model_keeps_the_machine_and_robot_spans_of_the_moved_text() {
    // The machine's and the robot's spans are the source map's only: a
    // model reused across a comment is located through the moved map.
    let plates = "\
units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(100, 0, 0), (200, 0, 0), (200, 100, 0), (100, 100, 0)], thickness: 10);
sequence [a, b];
";
    for (statement, code, written) in [
        (
            "machine router(post: grbl, axes: 5);",
            code::POST_AXES_CONFLICT,
            "5",
        ),
        (
            "robot arm(stack: (0, -800, 0), modules: [nowhere]);",
            code::ROBOT_UNKNOWN_MODULE,
            "nowhere",
        ),
    ] {
        let (mut engine, files) = (Engine::new(), Mem::default());
        let text = format!("{plates}{statement}\n");
        let commented = format!("// moved\n{text}");
        for (t, lowered) in [(&text, (0, 1)), (&commented, (1, 0))] {
            let (s, c) = step(&mut engine, &source(), t, &files);
            assert_eq!((c.lower_hits, c.lower_runs), lowered, "{c}");
            let d = s.diagnostics.iter().find(|d| d.code == code);
            let d = d.unwrap_or_else(|| panic!("{:?}", s.diagnostics));
            assert!(t[d.span.start..d.span.end].contains(written), "{d:?}");
        }
    }
}

#[test]
fn a_reused_model_is_located_and_answered_through_the_moved_source_map() {
    // A line at the top moves every statement: the tree moves, the model
    // and every stage after it are reused as they are, and only the source
    // map is shifted. The diagnostics and the editor's answers (hover,
    // definition, references) must be a fresh solve's, not the old map's.
    let text = "\
units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(100, 0, 0), (200, 0, 0), (200, 100, 0), (100, 100, 0)], thickness: 10);
plate c = extrude(outline: [(500, 0, 0), (600, 0, 0), (600, 100, 0), (500, 100, 0)], thickness: 10);
sequence [a, b, c];
contact(b, a): finger(count: 1, width: 30);
";
    let (mut engine, files) = (Engine::new(), Mem::default());
    let _ = step(&mut engine, &source(), text, &files);
    let moved = format!("// a line above everything\n{text}");
    // Not `step`: this test compares for itself.
    let before = engine.counters();
    let s = engine
        .solve(&source(), &moved, &files, &mut Timings::default())
        .solution;
    let c = engine.counters().since(&before);
    assert_eq!((c.lower_hits, c.assembly_hits), (1, 1), "{c}");
    let fresh = plain(&source(), &moved, &files);
    assert!(!fresh.diagnostics.is_empty(), "`c` needs a support");
    assert_eq!(s.diagnostics, fresh.diagnostics);
    assert_eq!(s.source_map, fresh.source_map);
    let answers = |solution: &Solution| {
        let view = crate::ide::View {
            solution,
            text: &moved,
            rebase: crate::ide::Rebase::new(&moved, &moved),
        };
        let a = crate::ide::Analysis {
            path: Path::new("m.plates"),
            current: &moved,
            model: view,
            latest: view,
        };
        let at = |needle: &str| moved.rfind(needle).expect("in the text") + 1;
        (
            crate::ide::hover::hover(&a, at("width")).map(|h| (h.markdown, h.span)),
            crate::ide::navigation::definition(&a, at("b, a")),
            crate::ide::navigation::references(&a, at("a, b"), true),
        )
    };
    let (engine_answers, fresh_answers) = (answers(&s), answers(&fresh));
    assert!(engine_answers.0.is_some() && engine_answers.1.is_some());
    assert_eq!(engine_answers, fresh_answers);
    // The definition of `b` is its declaration in the moved text.
    let Some(crate::ide::navigation::Target::Here(d)) = engine_answers.1 else {
        panic!("{:?}", engine_answers.1);
    };
    assert_eq!(&moved[d.start..d.end], "b");
    assert!(d.start > moved.find("plate b").expect("declared"));
}

/// The joints of `solution` on plate `name`: contacts with a built joint
/// one of whose plates it is.
fn joints_on(solution: &Solution, names: &[&str]) -> u64 {
    let model = &solution.model;
    let plates: Vec<usize> = names
        .iter()
        .filter_map(|n| model.plate_by_name(n))
        .collect();
    let (Some(contacts), Some(joints)) = (&solution.contacts, &solution.joints) else {
        return 0;
    };
    contacts
        .iter()
        .zip(&joints.joints)
        .filter(|(c, j)| j.is_some() && (plates.contains(&c.a) || plates.contains(&c.b)))
        .count() as u64
}

/// The joints stage places again exactly what an edit reaches, each kind of
/// edit checked against a solve from nothing (`step`): one contact's joint,
/// its own joints and those after it on its two plates; a default of
/// `joints {}`, every joint of its type and those after them; an edit the
/// diff cannot narrow down (a plate moved, the sequence), every joint; a
/// comment, none.
#[test]
fn each_kind_of_edit_places_again_exactly_the_joints_it_reaches() {
    let (mut engine, files) = (Engine::new(), Mem::default());
    let written = "contact(p0_0_0, p0_0_1): finger(count: 1, width: 30);";
    let text = format!("{}{written}\n", grid(4));
    let (first, c) = step(&mut engine, &source(), &text, &files);
    assert!(!first.has_errors(), "{:?}", first.diagnostics);
    let all = first.joints.as_ref().map_or(0, |j| {
        j.joints.iter().filter(|j| j.is_some()).count() as u64
    });
    assert!(all > 50, "{all} joints");
    assert_eq!(c.joint_places, all, "{c}");
    // One contact's joint: the designer's joints come first, so every
    // default on its two plates comes after it and is checked again.
    let width = text.replace(
        written,
        "contact(p0_0_0, p0_0_1): finger(count: 1, width: 25);",
    );
    let (solved, c) = step(&mut engine, &source(), &width, &files);
    let reached = joints_on(&solved, &["p0_0_0", "p0_0_1"]);
    assert_eq!((c.joint_places, c.joint_runs), (reached, 1), "{c}");
    assert!(reached < all / 4, "{reached} of {all}");
    // And back: the same joints again, the old one taken from the memo.
    let (_, c) = step(&mut engine, &source(), &text, &files);
    assert_eq!((c.joint_places, c.joint_runs), (reached, 0), "{c}");
    // A default of `joints {}`: every face-to-face contact's joint, and
    // the joints after them on their plates.
    let dowels = text.replace("dowel(count: 2,", "dowel(count: 3,");
    let (solved, c) = step(&mut engine, &source(), &dowels, &files);
    let model = &solved.model;
    let face = solved.contacts.as_ref().map_or(0, |cs| {
        cs.iter()
            .filter(|k| k.kind == crate::model::ContactType::FaceToFace)
            .count() as u64
    });
    assert!(face > 0 && c.joint_places >= face, "{face}: {c}");
    assert!(c.joint_places <= all, "{c}");
    assert_eq!(c.assembly_hits, 1, "{c}");
    let _ = model;
    // A plate moved: the contacts change, every joint is placed.
    let moved = dowels.replace(
        "(300, 300, 0), (400, 300, 0)",
        "(300, 300, 0), (401, 300, 0)",
    );
    assert_ne!(moved, dowels);
    let (solved, c) = step(&mut engine, &source(), &moved, &files);
    let placed = solved.joints.as_ref().map_or(0, |j| {
        j.joints.iter().filter(|j| j.is_some()).count() as u64
    });
    assert_eq!(c.joint_places, placed, "{c}");
    // The sequence: the steps change, every joint is placed.
    let sequence = dowels
        .replacen("sequence [[", "sequence [[p0_0_1, ", 1)
        .replacen(", p0_0_1,", ",", 1);
    assert_ne!(sequence, dowels);
    let (_, c) = step(&mut engine, &source(), &dowels, &files);
    let (solved, c2) = step(&mut engine, &source(), &sequence, &files);
    let placed = solved.joints.as_ref().map_or(0, |j| {
        j.joints.iter().filter(|j| j.is_some()).count() as u64
    });
    assert!(c.joint_places > 0, "{c}");
    assert_eq!((c2.assembly_runs, c2.joint_places), (1, placed), "{c2}");
    // A comment: nothing.
    let comment = sequence.replace("joints {", "// a comment\njoints {");
    let (_, c) = step(&mut engine, &source(), &comment, &files);
    assert_eq!(c.joint_places, 0, "{c}");
}

/// Random edits of joints, of a `contact` statement's and of the defaults
/// of `joints {}` (sizes that fit, that must adapt, that do not fit at
/// all), each solved as the plain pipeline does (`step`), with the joints
/// stage placing again only what the edit reaches whenever it can.
#[test]
fn random_joint_edits_solve_as_the_plain_pipeline() {
    let (mut engine, files) = (Engine::new(), Mem::default());
    let written = "contact(p0_1_1, p0_1_2): finger(count: 1, width: 30);";
    let mut text = format!("{}{written}\n", grid(3));
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    let edits: [(&str, &[&str]); 4] = [
        (
            "finger(count: 1, width: 30);\n",
            &[
                "finger(count: 1, width: 20);\n",
                "finger(count: 2, width: 30);\n",
                "finger(count: 1, width: 95);\n",
                "finger(count: 1, width: 30);\n",
            ],
        ),
        (
            "dowel(count: 2, circle: 20, radius: 4)",
            &[
                "dowel(count: 3, circle: 20, radius: 4)",
                "dowel(count: 2, circle: 20, radius: 9)",
                "dowel(count: 1, radius: 4)",
                "dowel(count: 2, circle: 20, radius: 4)",
            ],
        ),
        (
            "side_to_side: finger(count: 1, width: 30)",
            &[
                "side_to_side: finger(count: 2, width: 30)",
                "side_to_side: finger(count: 1, width: 90)",
                "side_to_side: finger(count: 1, width: 30)",
            ],
        ),
        (
            "contact(p0_1_1, p0_1_2): finger",
            &[
                "contact(p0_1_1, p0_1_2): finger",
                "contact(p0_1_1, p0_1_2): finger",
            ],
        ),
    ];
    let mut current: Vec<String> = edits.iter().map(|(s, _)| s.to_string()).collect();
    let mut narrowed = 0;
    for _ in 0..24 {
        let which = next(edits.len());
        let options = edits[which].1;
        let to = options[next(options.len())].to_string();
        let at = text
            .find(&current[which])
            .unwrap_or_else(|| panic!("{} not in the text", current[which]));
        text.replace_range(at..at + current[which].len(), &to);
        current[which] = to;
        let (solved, c) = step(&mut engine, &source(), &text, &files);
        let all = solved.joints.as_ref().map_or(0, |j| j.joints.len() as u64);
        if c.joint_places < all {
            narrowed += 1;
        }
    }
    assert!(narrowed > 4, "{narrowed} edits narrowed down");
}

/// An edit within one `contact` statement lowers that statement alone,
/// put in the last model: the model, its source map and the diagnostics
/// are those of lowering the whole tree (`step` compares the solution with
/// a solve from nothing); whatever it cannot prove the same declines.
#[test]
fn an_edit_within_one_contact_statement_lowers_it_alone() {
    let (mut engine, files) = (Engine::new(), Mem::default());
    let written = "contact(p0_1_1, p0_1_2): finger(count: 1, width: 30);";
    let text = format!("{}{written}\n// the end\n", grid(3));
    step(&mut engine, &source(), &text, &files);
    // (from, to, the tree spliced, the statement lowered alone)
    let cases: [(&str, &str, u64, u64); 9] = [
        // A joint argument: that statement alone, everything after it moved.
        (
            written,
            "contact(p0_1_1, p0_1_2): finger(count: 1, width: 25);",
            1,
            1,
        ),
        // Longer: what follows moves by more.
        ("width: 25)", "width: 25.5)", 1, 1),
        // An error in it: lowered whole, for its diagnostic.
        ("width: 25.5)", "width: -4)", 1, 0),
        // Fixed again: the last lowering's diagnostic is in it, so whole.
        ("width: -4)", "width: 20)", 1, 0),
        ("width: 20)", "width: 22)", 1, 1),
        // The statement right after `joints {}` is parsed whole
        // (`reparse.rs`), so lowered whole.
        ("cone((0, 0, -1), 30deg)", "cone((0, 0, -1), 25deg)", 0, 0),
        // A statement in the middle, its joint: the default, then its own.
        (
            "contact(p0_1_1, p0_1_2): finger(count: 1, width: 22);",
            "contact(p0_1_1, p0_1_2): finger(count: 1, width: 22);\ncontact(p0_2_2, p0_2_1): default;",
            0,
            0,
        ),
        ("finger(count: 1, width: 22)", "dowel(count: 1)", 1, 1),
        // Another plate: the pair changes, lowered whole.
        ("contact(p0_1_1, p0_1_2)", "contact(p0_1_1, p0_2_1)", 1, 0),
    ];
    let mut text = text;
    for (from, to, spliced, alone) in cases {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
        let (_, c) = step(&mut engine, &source(), &text, &files);
        assert_eq!(
            (c.parse_hits, c.lower_runs, c.statement_lowerings),
            (spliced, 1, alone),
            "{from} → {to}: {c}"
        );
    }
    // A second statement on the same pair is an error that names the
    // first: an edit of the first lowers the whole tree.
    let twice = text + "contact(p0_2_1, p0_1_1): finger(count: 1);\n";
    step(&mut engine, &source(), &twice, &files);
    let edited = twice.replacen("dowel(count: 1)", "dowel(count: 2)", 1);
    assert_ne!(edited, twice);
    let (solved, c) = step(&mut engine, &source(), &edited, &files);
    assert!(solved.has_errors(), "{:?}", solved.diagnostics);
    assert_eq!((c.lower_runs, c.statement_lowerings), (1, 0), "{c}");
}
