//! The engine's stages: each one either reuses its previous result (its
//! spans carried over) or calls the pipeline's own stage function from
//! `crate::solve`, `crate::topology` or `crate::assembly`, so that the
//! incremental and the plain path cannot drift apart.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::cache::{Cached, GeometryCaches, Keys, Shared};
use super::fingerprint::{self, Fingerprint};
use super::spans::{Mover, Remap, Shift, Table};
use super::{Counters, Files, reparse};
use crate::assembly::{Assembly, assemble};
use crate::diagnostics::{Diagnostic, Span};
use crate::model::{self, Model, PlateGeometry};
use crate::solve::{self, Parsed, Solution, Timings};
use crate::syntax::ast;
use crate::topology::{self, Contact};

/// What a source's latest solve left for the next one.
pub(super) struct SourceState {
    pub text: String,
    /// The syntax diagnostics of `solution.file`.
    pub parse_diagnostics: Vec<Diagnostic>,
    /// What reading each geometry file gave: the lowering's other input.
    pub files: Vec<(String, Fingerprint)>,
    pub lowered: Vec<Diagnostic>,
    /// Keys of the imports and plate validations the lowering used.
    pub used_imports: Keys,
    pub used_plates: Keys,
    /// The fingerprints of `solution.model`'s plates, when all are valid.
    pub plate_fps: Option<Vec<Fingerprint>>,
    /// The latest topology and assembly results, kept even while a solve
    /// skips the stage (an error elsewhere), for when it comes back.
    pub topology: Option<TopologyState>,
    pub assembly: Option<AssemblyState>,
    pub solution: std::sync::Arc<Solution>,
}

pub(super) struct TopologyState {
    pub key: Fingerprint,
    pub contacts: Vec<Contact>,
    /// The number of candidate pairs, and the keys of their contacts.
    pub pair_count: usize,
    pub pair_keys: Keys,
}

pub(super) struct AssemblyState {
    pub key: Fingerprint,
    /// The spans of the model it was computed for (fingerprint::assembly).
    pub spans: Vec<Span>,
    pub assembly: Assembly,
    pub diagnostics: Vec<Diagnostic>,
}

/// How the tree of this solve relates to the previous one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reuse {
    /// Parsed anew.
    None,
    /// The same text.
    Same,
    /// The same statements, moved by a trivia edit.
    Shifted(Shift),
}

/// The parse stage.
pub(super) fn parse(
    prev: Option<&SourceState>,
    text: &str,
    counters: &mut Counters,
    timings: &mut Timings,
) -> (Parsed, Reuse) {
    if let Some(p) = prev {
        let start = Instant::now();
        let reused = reuse_tree(p, text);
        if reused.is_some() {
            timings.stages.push(("parse", ms(start)));
        }
        if let Some((file, reuse)) = reused {
            counters.parse_hits += 1;
            let diagnostics = match reuse {
                Reuse::Same => p.parse_diagnostics.clone(),
                _ => Vec::new(),
            };
            let imports = model::imports(&file);
            return (
                Parsed {
                    file,
                    diagnostics,
                    imports,
                },
                reuse,
            );
        }
    }
    counters.parse_runs += 1;
    (solve::parse(text, timings), Reuse::None)
}

/// The previous tree for `text`: the same, or moved by a trivia edit.
fn reuse_tree(p: &SourceState, text: &str) -> Option<(ast::File, Reuse)> {
    if p.text == text {
        return Some((p.solution.file.clone(), Reuse::Same));
    }
    if !p.parse_diagnostics.is_empty() {
        return None;
    }
    let shift = reparse::trivia_edit(&p.text, &p.solution.file, text)?;
    let mut file = p.solution.file.clone();
    let mut mover = Mover::new(&shift);
    mover.file(&mut file);
    mover.ok.then_some((file, Reuse::Shifted(shift)))
}

/// What reading a source's geometry files gave, by the path as written.
pub(super) struct Read {
    pub files: HashMap<String, (Result<Vec<u8>, String>, Fingerprint)>,
    /// Path as written and fingerprint of what was read, in import order.
    pub order: Vec<(String, Fingerprint)>,
    /// The absolute paths, in import order.
    pub dependencies: Vec<PathBuf>,
}

/// Reads each geometry file `parsed` imports once, relative to `base`.
pub(super) fn read(base: &Path, parsed: &Parsed, files: &dyn Files) -> Read {
    let mut out = Read {
        files: HashMap::new(),
        order: Vec::new(),
        dependencies: Vec::new(),
    };
    for (path, _) in &parsed.imports {
        if out.files.contains_key(path) {
            continue;
        }
        let full = super::absolute(&base.join(path));
        let result = files.read(&full);
        let fp = fingerprint::file_read(&result);
        out.files.insert(path.clone(), (result, fp));
        out.order.push((path.clone(), fp));
        out.dependencies.push(full);
    }
    out
}

/// The lowered model of a solve and whether it was reused.
pub(super) struct Lowered {
    pub model: Model,
    pub diagnostics: Vec<Diagnostic>,
    /// The keys of the imports and plates a lowering that ran used; `None`
    /// when the previous model was reused (its keys stand).
    pub used: Option<(Keys, Keys)>,
}

/// The lowering stage: reused when the tree is the same but for spans and
/// the geometry files read the same.
pub(super) fn lower(
    prev: Option<&SourceState>,
    reuse: Reuse,
    parsed: &Parsed,
    read: &Read,
    caches: &mut GeometryCaches,
    counters: &mut Counters,
    timings: &mut Timings,
) -> Lowered {
    if let Some(p) = prev.filter(|p| reuse != Reuse::None && p.files == read.order) {
        let start = Instant::now();
        let mut model = p.solution.model.clone();
        let mut diagnostics = p.lowered.clone();
        let mut ok = true;
        if let Reuse::Shifted(shift) = reuse {
            let mut mover = Mover::new(&shift);
            mover.model(&mut model);
            mover.diagnostics(&mut diagnostics);
            ok = mover.ok;
        }
        if ok {
            timings.stages.push(("model", ms(start)));
            counters.lower_hits += 1;
            return Lowered {
                model,
                diagnostics,
                used: None,
            };
        }
    }
    counters.lower_runs += 1;
    let mut stage = Cached {
        files: &read.files,
        caches,
        counters,
        used_imports: Keys::new(),
        used_plates: Keys::new(),
    };
    let (model, diagnostics) = solve::lower(&parsed.file, &mut stage, timings);
    Lowered {
        model,
        diagnostics,
        used: Some((stage.used_imports, stage.used_plates)),
    }
}

/// The topology stage, when every plate is valid: the previous contacts if
/// no plate and no tolerance changed; else the broad phase, and the narrow
/// phase of only those candidate pairs whose two plates are new together.
/// `None` when the model has an invalid plate.
pub(super) fn topology(
    prev: Option<TopologyState>,
    prev_fps: Option<Vec<Fingerprint>>,
    lowered: &Lowered,
    pairs: &mut Shared<Option<Contact>>,
    counters: &mut Counters,
    timings: &mut Timings,
) -> Option<(Vec<Fingerprint>, TopologyState)> {
    let start = Instant::now();
    let model = &lowered.model;
    let plates = solve::topology_plates(model)?;
    let valid: Vec<&PlateGeometry> = plates.iter().copied().collect::<Option<_>>()?;
    let plate_fps = match prev_fps {
        // A reused model has the same plates.
        Some(fps) if lowered.used.is_none() => fps,
        _ => valid.iter().map(|g| fingerprint::plate(g)).collect(),
    };
    let key = fingerprint::topology(&plate_fps, &model.tolerance);
    if let Some(t) = prev.as_ref().filter(|t| t.key == key) {
        counters.broad_hits += 1;
        counters.pair_hits += t.pair_count as u64;
        timings.stages.push(("topology", ms(start)));
        return prev.map(|t| (plate_fps, t));
    }
    counters.broad_runs += 1;
    let state = {
        let tol = &model.tolerance;
        let candidates = topology::candidate_pairs(&plates, tol);
        let keys: Vec<Fingerprint> = candidates
            .iter()
            .map(|&(i, j)| fingerprint::pair(plate_fps[i], plate_fps[j], tol))
            .collect();
        // Decided before any insertion: two candidates with the same key
        // (two pairs of identical plates) are both computed or both reused.
        let hit: Vec<bool> = keys.iter().map(|k| pairs.get(k).is_some()).collect();
        let missing: Vec<(usize, usize)> = candidates
            .iter()
            .zip(&hit)
            .filter(|(_, h)| !**h)
            .map(|(&ij, _)| ij)
            .collect();
        let mut fresh = topology::contacts_of_pairs(&plates, &missing, tol).into_iter();
        let mut contacts = Vec::new();
        for ((&(i, j), key), hit) in candidates.iter().zip(&keys).zip(hit) {
            let contact = if hit {
                counters.pair_hits += 1;
                pairs.get(key).cloned().flatten().map(|c| c.reindexed(i, j))
            } else {
                counters.pair_runs += 1;
                // `missing` is `candidates` without the hits, in order.
                let c = fresh.next().flatten();
                pairs.insert(*key, c.clone());
                c
            };
            contacts.extend(contact);
        }
        TopologyState {
            key,
            contacts,
            pair_count: candidates.len(),
            pair_keys: keys.into_iter().collect(),
        }
    };
    let empty = Keys::new();
    pairs.claim(
        prev.as_ref().map_or(&empty, |t| &t.pair_keys),
        &state.pair_keys,
    );
    timings.stages.push(("topology", ms(start)));
    Some((plate_fps, state))
}

/// The assembly stage: the previous steps and diagnostics, their spans
/// moved to the current model, when its inputs are the same.
pub(super) fn assembly(
    prev: Option<AssemblyState>,
    model: &Model,
    topology: &TopologyState,
    counters: &mut Counters,
    timings: &mut Timings,
) -> AssemblyState {
    let start = Instant::now();
    let (key, spans) = fingerprint::assembly(model, topology.key);
    if let Some(mut a) = prev.filter(|a| a.key == key) {
        let moved = a.spans == spans
            || Table::new(&a.spans, &spans).is_some_and(|table| {
                let mut mover = Mover::new(&table as &dyn Remap);
                mover.assembly(&mut a.assembly);
                mover.diagnostics(&mut a.diagnostics);
                mover.ok
            });
        if moved {
            counters.assembly_hits += 1;
            a.spans = spans;
            timings.stages.push(("assembly", ms(start)));
            return a;
        }
    }
    counters.assembly_runs += 1;
    let (assembly, diagnostics) = timings.time("assembly", || assemble(model, &topology.contacts));
    AssemblyState {
        key,
        spans,
        assembly,
        diagnostics,
    }
}

/// Milliseconds since `start`, as [`Timings`] records them.
fn ms(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1000.0
}
