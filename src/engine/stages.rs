//! The engine's stages: each one either reuses its previous result (its
//! spans carried over) or calls the pipeline's own stage function from
//! `crate::solve`, `crate::topology` or `crate::assembly`, so that the
//! incremental and the plain path cannot drift apart.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use super::cache::{Cached, GeometryCaches, Keys, Shared};
use super::fingerprint::{self, Fingerprint};
use super::spans::{Mover, Shift};
use super::{Counters, Files, reparse};
use crate::assembly::{Assembly, assemble};
use crate::diagnostics::Diagnostic;
use crate::model::{self, Model, PlateGeometry};
use crate::solve::{self, Parsed, Solution, Timings};
use crate::syntax::ast;
use crate::topology::{self, Contact};

/// What a source's latest solve left for the next one.
pub(super) struct SourceState {
    pub text: String,
    /// The syntax diagnostics of `solution.file`.
    pub parse_diagnostics: Vec<Diagnostic>,
    pub prior: Prior,
    pub solution: Arc<Solution>,
    /// The joints and mesh stages' queries of this solve.
    pub memos: crate::solve::Memos,
    /// The fabrication stage's plans of this solve, by their inputs.
    pub fabrication: crate::fabrication::Memo,
    /// The robot stage's memo of that solve (per module).
    pub robot_memo: crate::robot::RobotMemo,
}

/// The stage results a solve keeps besides its solution.
pub(super) struct Prior {
    /// What reading each geometry file gave: the lowering's other input.
    pub files: Vec<(String, Fingerprint)>,
    pub lowered: Vec<Diagnostic>,
    /// Keys of the imports and plate validations the lowering used.
    pub used_imports: Keys,
    pub used_plates: Keys,
    /// The fingerprints of the model's plates, when all are valid.
    pub plate_fps: Option<Vec<Fingerprint>>,
    /// The latest topology and assembly results, kept even while a solve
    /// skips the stage (an error elsewhere), for when it comes back.
    pub topology: Option<TopologyState>,
    pub assembly: Option<AssemblyState>,
}

pub(super) struct TopologyState {
    pub key: Fingerprint,
    /// The contacts, when the solution does not hold them (see [`Previous`]).
    pub contacts: Option<Arc<Vec<Contact>>>,
    /// The number of candidate pairs, and the keys of their contacts.
    pub pair_count: usize,
    pub pair_keys: Keys,
}

pub(super) struct AssemblyState {
    pub key: Fingerprint,
    /// The assembly, when the solution does not hold it (see [`Previous`]).
    pub assembly: Option<Arc<Assembly>>,
    pub diagnostics: Vec<Diagnostic>,
}

/// The previous solution's parts, to reuse them: the model, the contacts
/// and the assembly are shared (`Arc`), so taking one copies nothing, even
/// while a snapshot still holds the solution (a language server keeping
/// the latest for hovers: an assembly lists each step's fixed group, which
/// grows with the square of the plates, 400 MB for 10,000). Only the source
/// map, which a trivia edit moves, is copied when the solution is shared.
#[derive(Default)]
pub(super) struct Previous {
    // Each taken at most once; all `None` when there was no previous solve.
    model: Option<Arc<Model>>,
    source_map: Option<model::SourceMap>,
    contacts: Option<Arc<Vec<Contact>>>,
    assembly: Option<Arc<Assembly>>,
}

impl Previous {
    pub fn new(solution: Arc<Solution>) -> Previous {
        match Arc::try_unwrap(solution) {
            Ok(s) => Previous {
                model: Some(s.model),
                source_map: Some(s.source_map),
                contacts: s.contacts,
                assembly: s.assembly,
            },
            Err(shared) => Previous {
                model: Some(Arc::clone(&shared.model)),
                source_map: Some(shared.source_map.clone()),
                contacts: shared.contacts.clone(),
                assembly: shared.assembly.clone(),
            },
        }
    }

    pub fn model(&mut self) -> Option<Arc<Model>> {
        self.model.take()
    }

    /// The previous model, when it is still here (not taken).
    pub fn peek_model(&self) -> Option<&Model> {
        self.model.as_deref()
    }

    pub fn source_map(&mut self) -> Option<model::SourceMap> {
        self.source_map.take()
    }

    pub fn contacts(&mut self) -> Option<Arc<Vec<Contact>>> {
        self.contacts.take()
    }

    pub fn assembly(&mut self) -> Option<Arc<Assembly>> {
        self.assembly.take()
    }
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
    /// One statement parsed again and spliced in, the others moved: the
    /// tree differs, so what follows runs as after a fresh parse (or
    /// lowers that statement alone, `relower.rs`).
    Spliced(Splice),
}

/// Which statement an edit re-parsed, and how the text around it moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Splice {
    /// Its index among the statements.
    pub index: usize,
    /// Its span in the old text.
    pub old: crate::diagnostics::Span,
    /// The edit.
    pub shift: Shift,
    /// Whether it is a `contact` statement before and after whose two
    /// plate references are written the same (so name the same plates).
    pub same_plates: bool,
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

/// The previous tree for `text`: the same, moved by a trivia edit, or with
/// one statement parsed again.
fn reuse_tree(p: &SourceState, text: &str) -> Option<(ast::File, Reuse)> {
    if p.text == text {
        return Some((p.solution.file.clone(), Reuse::Same));
    }
    if !p.parse_diagnostics.is_empty() {
        return None;
    }
    let Some(shift) = reparse::trivia_edit(&p.text, &p.solution.file, text) else {
        let (file, shift) = reparse::statement_edit(&p.text, &p.solution.file, text)?;
        let splice = splice(&p.text, &p.solution.file, text, &file, shift);
        return Some((file, Reuse::Spliced(splice)));
    };
    let mut file = p.solution.file.clone();
    let mut mover = Mover::new(&shift);
    mover.file(&mut file);
    mover.ok.then_some((file, Reuse::Shifted(shift)))
}

/// The [`Splice`] of an edit `shift` from `old` (tree `old_file`) to `new`
/// (tree `new_file`, one statement re-parsed).
fn splice(
    old: &str,
    old_file: &ast::File,
    new: &str,
    new_file: &ast::File,
    shift: Shift,
) -> Splice {
    let statements = &old_file.statements;
    // As `reparse::statement_edit` finds it.
    let index = statements.partition_point(|s| s.span().end <= shift.p);
    let old_span = statements
        .get(index)
        .map(ast::Statement::span)
        .unwrap_or_default();
    let refs = |file: &ast::File, text: &str| -> Option<(String, String)> {
        match file.statements.get(index)? {
            ast::Statement::Contact { a, b, .. } => Some((
                text.get(a.span().start..a.span().end)?.to_string(),
                text.get(b.span().start..b.span().end)?.to_string(),
            )),
            _ => None,
        }
    };
    let before = refs(old_file, old);
    let same_plates = before.is_some() && before == refs(new_file, new);
    Splice {
        index,
        old: old_span,
        shift,
        same_plates,
    }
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
    pub model: Arc<Model>,
    /// Where the model's entities are written in this text.
    pub source_map: model::SourceMap,
    pub diagnostics: Vec<Diagnostic>,
    /// The keys of the imports and plates a lowering that ran used; `None`
    /// when the previous model was reused (its keys stand).
    pub used: Option<(Keys, Keys)>,
}

/// The lowering stage: reused when the tree is the same but for spans and
/// the geometry files read the same.
///
/// `prior` is the previous solve's state and how the tree moved since
/// (`None`: the same text), when the tree was reused.
pub(super) fn lower(
    prior: Option<(&Prior, Option<Shift>)>,
    previous: &mut Previous,
    parsed: &Parsed,
    read: &Read,
    caches: &mut GeometryCaches,
    counters: &mut Counters,
    timings: &mut Timings,
) -> Lowered {
    if let Some((p, shift)) = prior.filter(|(p, _)| p.files == read.order) {
        let start = Instant::now();
        let mut diagnostics = p.lowered.clone();
        // The model holds no spans: taken as it is; only its map moves.
        let mut model = previous.model().zip(previous.source_map());
        if let (Some(shift), Some((_, map))) = (shift, model.as_mut()) {
            let mut mover = Mover::new(&shift);
            mover.source_map(map);
            mover.diagnostics(&mut diagnostics);
            if !mover.ok {
                model = None;
            }
        }
        if let Some((model, source_map)) = model {
            timings.stages.push(("model", ms(start)));
            counters.lower_hits += 1;
            return Lowered {
                model,
                source_map,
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
    let (model, source_map, diagnostics) = solve::lower(&parsed.file, &mut stage, timings);
    Lowered {
        model: Arc::new(model),
        source_map,
        diagnostics,
        used: Some((stage.used_imports, stage.used_plates)),
    }
}

/// What the topology stage gives: the plates' fingerprints, the state to
/// keep and the contacts.
pub(super) type Topology = (Vec<Fingerprint>, TopologyState, Arc<Vec<Contact>>);

/// The topology stage, when every plate is valid: the previous contacts if
/// no plate and no tolerance changed; else the broad phase, and the narrow
/// phase of only those candidate pairs whose two plates are new together.
/// Without `pairs` (a one-shot engine), both phases over every pair and
/// nothing kept per pair. When the model has an invalid plate, the stage is skipped and gives
/// back the previous state to keep.
pub(super) fn topology(
    prev: Option<TopologyState>,
    prev_fps: Option<Vec<Fingerprint>>,
    previous: &mut Previous,
    lowered: &Lowered,
    pairs: Option<&mut Shared<Option<Contact>>>,
    counters: &mut Counters,
    timings: &mut Timings,
) -> Result<Topology, Option<TopologyState>> {
    let start = Instant::now();
    let model = &lowered.model;
    let valid: Option<Vec<&PlateGeometry>> =
        solve::topology_plates(model).and_then(|plates| plates.into_iter().collect());
    let Some(valid) = valid else {
        // Skipped: the latest contacts wait, with their own copy, for the
        // plates to be valid again.
        return Err(prev.map(|mut t| {
            t.contacts = t.contacts.take().or_else(|| previous.contacts());
            t
        }));
    };
    let plates: Vec<Option<&PlateGeometry>> = valid.iter().copied().map(Some).collect();
    let plate_fps = match prev_fps {
        // A reused model has the same plates.
        Some(fps) if lowered.used.is_none() => fps,
        _ => valid.iter().map(|g| fingerprint::plate(g)).collect(),
    };
    let key = fingerprint::topology(&plate_fps, &model.tolerance);
    let mut prev = prev;
    if prev.as_ref().is_some_and(|t| t.key == key)
        && let Some(mut t) = prev.take()
    {
        if let Some(contacts) = t.contacts.take().or_else(|| previous.contacts()) {
            counters.broad_hits += 1;
            counters.pair_hits += t.pair_count as u64;
            timings.stages.push(("topology", ms(start)));
            return Ok((plate_fps, t, contacts));
        }
        // No copy of the contacts left (cannot happen): computed again.
        prev = Some(t);
    }
    counters.broad_runs += 1;
    let Some(pairs) = pairs else {
        let (contacts, pair_count) = topology::detect_counted(&plates, &model.tolerance);
        counters.pair_runs += pair_count as u64;
        let state = TopologyState {
            key,
            contacts: None,
            pair_count,
            pair_keys: Keys::new(),
        };
        timings.stages.push(("topology", ms(start)));
        return Ok((plate_fps, state, Arc::new(contacts)));
    };
    let (state, contacts) = narrow(&plates, &plate_fps, key, pairs, counters, model);
    let empty = Keys::new();
    pairs.claim(
        prev.as_ref().map_or(&empty, |t| &t.pair_keys),
        &state.pair_keys,
    );
    timings.stages.push(("topology", ms(start)));
    Ok((plate_fps, state, Arc::new(contacts)))
}

/// The broad phase, and the narrow phase of the candidate pairs not in the
/// cache.
fn narrow(
    plates: &[Option<&PlateGeometry>],
    plate_fps: &[Fingerprint],
    key: Fingerprint,
    pairs: &mut Shared<Option<Contact>>,
    counters: &mut Counters,
    model: &Model,
) -> (TopologyState, Vec<Contact>) {
    let tol = &model.tolerance;
    let candidates = topology::candidate_pairs(plates, tol);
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
    let mut fresh = topology::contacts_of_pairs(plates, &missing, tol).into_iter();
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
    let state = TopologyState {
        key,
        contacts: None,
        pair_count: candidates.len(),
        pair_keys: keys.into_iter().collect(),
    };
    (state, contacts)
}

/// The assembly stage: the previous steps and diagnostics as they are,
/// when its inputs are the same (they hold no span: the diagnostics name
/// entities, located through the current source map when the solve ends).
/// Returns the state to keep (without the assembly, which goes into the
/// solution).
pub(super) fn assembly(
    prev: Option<AssemblyState>,
    previous: &mut Previous,
    model: &Model,
    topology: &TopologyState,
    contacts: &[Contact],
    counters: &mut Counters,
    timings: &mut Timings,
) -> (AssemblyState, Arc<Assembly>) {
    let start = Instant::now();
    let key = fingerprint::assembly(model, topology.key);
    if let Some(mut a) = prev.filter(|a| a.key == key)
        && let Some(assembly) = a.assembly.take().or_else(|| previous.assembly())
    {
        counters.assembly_hits += 1;
        timings.stages.push(("assembly", ms(start)));
        return (a, assembly);
    }
    counters.assembly_runs += 1;
    let (assembly, diagnostics) = assemble(model, contacts);
    timings.stages.push(("assembly", ms(start)));
    let state = AssemblyState {
        key,
        assembly: None,
        diagnostics,
    };
    (state, Arc::new(assembly))
}

/// Milliseconds since `start`, as [`Timings`] records them.
fn ms(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1000.0
}
