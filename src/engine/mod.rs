//! The incremental engine (ARCHITECTURE.md, "Incremental"): solves a source
//! again after an edit, recomputing only the stages whose inputs changed.
//!
//! Every stage result is kept under a fingerprint of exactly what the stage
//! reads, never of spans or comments. Up to the assembly the keys are in
//! `fingerprint.rs`: each destructures the structs it reads (a field added
//! does not compile until it is placed in or out of the key) and hashes
//! with the crate's one `memo::Fingerprint`, as the later stages' keys do:
//!
//! | stage | reused when | kept |
//! |---|---|---|
//! | parse | the text is the same, or an edit touched only comments and whitespace between statements (`reparse.rs`: the tree is moved, not parsed); an edit within one statement parses that statement alone and splices it in | the source's last tree |
//! | lowering | the tree was reused and every geometry file read the same bytes; an edit within one `contact` statement that names the same plates lowers that statement alone into the last model (`relower.rs`); otherwise it runs again, cheaply, with the two caches below | the source's last model |
//! | import | a file's bytes, format, scale and tolerances are | shared by all sources |
//! | plate validation | a plate's loops and tolerances are | shared |
//! | broad phase | every plate's geometry and the tolerances are | the source's last |
//! | contact of a pair | the two plates' geometries and the tolerances are | shared |
//! | assembly | the contacts, plates (names and origins), sequence, `contact` statements (their joints' kinds and insertions; of joint parameters only a half-lap's), the `intersecting` default, whether a `side_to_side` default is written, and the tolerances are | the source's last |
//! | joint of a contact | its contact, its two plates' geometries, its joint and arguments, its step's moving plate and insertion vector, the first plate as written and the tolerances are (`joints::joint_key`); a default's fit check, the joints accepted before it on its plates | the source's last solve's queries (`solve::Memos`) |
//! | a plate's contours | its geometry and the keys of the joints that edit it are | the source's last solve's queries |
//! | a plate's solid | its contours' key is | the source's last solve's queries |
//! | fabrication of a plate | its contours (the same allocation) and their key, the machine, the angle tolerance, its flip and the names of the plates its joints join are (`fabrication::PlateKey`) | the source's last plans |
//! | robot of a module | the `robot` statement's values and, per plate, its name, placement, step, insertion and joints are (`robot::ModuleKey`) | the source's last memo |
//!
//! So a comment recomputes nothing after parsing; a joint parameter only
//! the (cheap) lowering, that joint and the contours and solids of its two
//! plates; a custom constraint or the sequence the lowering and the
//! assembly; moving one plate its validation, the broad phase, the
//! contacts of its candidate pairs and the assembly. When the lowering and
//! the assembly were both taken again and no joint or solid failed, the
//! joints and solids are taken whole, without a query per item.
//!
//! The stages are pure functions of their inputs with no cache inside
//! their results: each per-item query takes the earlier solve's memo
//! (`memo::Table`, under a `memo::Fingerprint` of exactly the item's
//! inputs, every field of them named) and returns this solve's.
//!
//! The stages after lowering hold no spans: their diagnostics name the
//! entity they are about (`model::Locus`), located through the current
//! solve's `model::SourceMap` when the solve ends, so their results are
//! reused as they are. The syntax tree, the model and lowering's
//! diagnostics still carry spans: reused across a trivia edit, they are
//! moved to the current text (`spans/`), or lowering runs again if one
//! cannot be placed. The result is always the [`Solution`] that
//! `solve::parse` and `solve::solve` give for the same input (tested on the
//! examples and datasets). Memory is bounded: see `cache.rs`.
//!
//! Like every stage, the engine does no I/O of its own: geometry files are
//! read through [`Files`], which the driver chooses.

mod cache;
mod counters;
mod diff;
mod fingerprint;
mod relower;
mod reparse;
mod spans;
mod stages;
#[cfg(test)]
mod tests;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use counters::{Counters, debug_log};

use crate::driver;
use crate::solve::{self, Solution, Timings};
use crate::topology::Contact;
use cache::{GeometryCaches, Keys, Shared};
use stages::{Previous, Prior, Reuse, SourceState};

/// Where the engine reads geometry files: the driver decides (the disk, or
/// an editor's open buffers over the disk).
pub trait Files {
    /// The bytes of the file at the absolute `path`, or why they cannot be
    /// had, as a reason for the user ("no such file").
    fn read(&self, path: &Path) -> Result<Vec<u8>, String>;
}

/// Files as they are on disk, within [`driver::MAX_GEOMETRY_BYTES`].
#[derive(Clone, Copy, Debug, Default)]
pub struct DiskFiles;

impl Files for DiskFiles {
    fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
        driver::read_geometry_file(path)
    }
}

/// One solve's result.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The solution, shared with the engine.
    pub solution: Arc<Solution>,
    /// The absolute paths of the geometry files the source imports, in
    /// import order, whether they could be read or not: what a watcher
    /// watches.
    pub dependencies: Vec<PathBuf>,
}

/// The incremental engine; one per driver, for any number of sources.
#[derive(Default)]
pub struct Engine {
    /// By absolute source path.
    sources: HashMap<PathBuf, SourceState>,
    geometry: GeometryCaches,
    pairs: Shared<Option<Contact>>,
    counters: Counters,
    /// Each source is solved once (`Engine::one_shot`): contacts are not
    /// kept per pair.
    one_shot: bool,
}

/// How many results the engine holds, per cache (for tests and logs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheSizes {
    /// Sources with a kept solve.
    pub sources: usize,
    /// Imported files.
    pub imports: usize,
    /// Plate validations.
    pub plates: usize,
    /// Contacts of candidate pairs.
    pub pairs: usize,
}

impl Engine {
    /// An engine with empty caches.
    pub fn new() -> Engine {
        Engine::default()
    }

    /// An engine for a driver that solves each source once (`platesd
    /// check` and `build`): the topology stage computes the contacts
    /// without keeping each candidate pair's result under its key, which
    /// no later solve would ask for. The solutions are those of
    /// [`Engine::new`]; imports and plate validations are still shared by
    /// the sources.
    pub fn one_shot() -> Engine {
        Engine {
            one_shot: true,
            ..Engine::default()
        }
    }

    /// Solves the source `text` at `path` (geometry paths resolve relative
    /// to its directory), reusing every stage result whose inputs did not
    /// change.
    pub fn solve(
        &mut self,
        path: &Path,
        text: &str,
        files: &dyn Files,
        timings: &mut Timings,
    ) -> Snapshot {
        let id = absolute(path);
        let mut prev = self.sources.remove(&id);
        let start = self.counters;
        let counters = &mut self.counters;

        let (parsed, reuse) = stages::parse(prev.as_ref(), text, counters, timings);
        let base = id
            .parent()
            .map_or_else(|| PathBuf::from("/"), Path::to_path_buf);
        let read = timings.time("read-geometry", || stages::read(&base, &parsed, files));
        if reuse == Reuse::Same
            && prev.as_ref().is_some_and(|p| p.prior.files == read.order)
            && let Some(p) = prev.take()
        {
            // Nothing changed: every stage's result is the previous one.
            count_unchanged(counters, &p);
            let snapshot = Snapshot {
                solution: Arc::clone(&p.solution),
                dependencies: read.dependencies,
            };
            self.sources.insert(id, p);
            return snapshot;
        }
        let Earlier {
            robot_memo,
            reuse: earlier,
            plans: earlier_plans,
            fabrication: earlier_fabrication,
        } = Earlier::take(prev.as_mut());
        let (prior, mut previous) = match prev {
            Some(p) => (Some(p.prior), Previous::new(p.solution)),
            None => (None, Previous::default()),
        };

        let moved = match reuse {
            Reuse::None | Reuse::Spliced(_) => None,
            Reuse::Same => Some(None),
            Reuse::Shifted(shift) => Some(Some(shift)),
        };
        let relowered = relower::contact_statement(
            prior.as_ref(),
            &mut previous,
            (&parsed, &read, reuse),
            counters,
            timings,
        );
        let (lowered, relowered_pair) = match relowered {
            Some((lowered, pair)) => (lowered, Some(pair)),
            None => (
                stages::lower(
                    prior.as_ref().zip(moved),
                    &mut previous,
                    &parsed,
                    &read,
                    &mut self.geometry,
                    counters,
                    timings,
                ),
                None,
            ),
        };
        let (old_imports, old_plates, prev_fps, prev_topology, prev_assembly) = match prior {
            Some(p) => (
                Some(p.used_imports),
                Some(p.used_plates),
                p.plate_fps,
                p.topology,
                p.assembly,
            ),
            None => (None, None, None, None, None),
        };
        let (plate_fps, topology, contacts) = match stages::topology(
            prev_topology,
            prev_fps,
            &mut previous,
            &lowered,
            (!self.one_shot).then_some(&mut self.pairs),
            counters,
            timings,
        ) {
            Ok((fps, t, contacts)) => (Some(fps), Some(t), Some(contacts)),
            Err(kept) => (None, kept, None),
        };
        let allowed = solve::assembly_allowed(&parsed.diagnostics, &lowered.diagnostics);
        let (assembly, solved) = match (&topology, &contacts) {
            (Some(t), Some(c)) if allowed => {
                let (state, assembly) = stages::assembly(
                    prev_assembly,
                    &mut previous,
                    &lowered.model,
                    t,
                    c,
                    counters,
                    timings,
                );
                let diagnostics = state.diagnostics.clone();
                (Some(state), Some((assembly, diagnostics)))
            }
            // Skipped: the latest assembly waits, with its own copy.
            _ => {
                let kept = prev_assembly.map(|mut a| {
                    a.assembly = a.assembly.take().or_else(|| previous.assembly());
                    a
                });
                (kept, None)
            }
        };

        let (used_imports, used_plates) =
            claim_geometry(&mut self.geometry, lowered.used, old_imports, old_plates);
        // The model, the contacts and the steps are the last
        // solve's: its joints and solids are this one's.
        let mut earlier = earlier;
        let earlier_ptrs = (
            earlier.joints.as_ref().map(Arc::as_ptr),
            earlier.meshes.as_ref().map(Arc::as_ptr),
        );
        earlier.unchanged =
            counters.lower_hits > start.lower_hits && counters.assembly_hits > start.assembly_hits;
        earlier.changed = changed_joints(
            (&previous, relowered_pair),
            &lowered.model,
            &contacts,
            counters,
            &start,
        );
        let parse_diagnostics = parsed.diagnostics.clone();
        let (finished, memos, worked) = solve::finish(
            parsed,
            (lowered.model, lowered.source_map),
            lowered.diagnostics.clone(),
            contacts,
            solved,
            earlier,
            timings,
        );
        let (mut solution, fabrication) = fabrication_stage(
            finished,
            (earlier_fabrication, earlier_plans, &earlier_ptrs),
            counters,
            timings,
        );
        let (robot_memo, robot_work) = solve::robot_stage(&mut solution, robot_memo, timings);
        counters.robot_runs += robot_work.runs;
        counters.robot_hits += robot_work.hits;
        let solution = Arc::new(solution);
        counters.joint_runs += worked.joints.runs;
        counters.joint_hits += worked.joints.hits;
        counters.joint_places += worked.placed;
        counters.solid_runs += worked.solids.runs;
        counters.solid_hits += worked.solids.hits;
        let snapshot = Snapshot {
            solution: Arc::clone(&solution),
            dependencies: read.dependencies,
        };
        self.sources.insert(
            id,
            SourceState {
                text: text.to_string(),
                parse_diagnostics,
                prior: Prior {
                    files: read.order,
                    lowered: lowered.diagnostics,
                    used_imports,
                    used_plates,
                    plate_fps,
                    topology,
                    assembly,
                },
                solution,
                memos,
                fabrication,
                robot_memo,
            },
        );
        snapshot
    }

    /// Every run and hit since [`Engine::new`].
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Drops what only the source at `path` used (its last solve and the
    /// cache entries no other source claims).
    pub fn forget(&mut self, path: &Path) {
        let Some(state) = self.sources.remove(&absolute(path)) else {
            return;
        };
        let empty = Keys::new();
        let state = state.prior;
        self.geometry.imports.claim(&state.used_imports, &empty);
        self.geometry.plates.claim(&state.used_plates, &empty);
        if let Some(t) = &state.topology {
            self.pairs.claim(&t.pair_keys, &empty);
        }
    }

    /// How many results the engine holds.
    pub fn cache_sizes(&self) -> CacheSizes {
        CacheSizes {
            sources: self.sources.len(),
            imports: self.geometry.imports.len(),
            plates: self.geometry.plates.len(),
            pairs: self.pairs.len(),
        }
    }
}

/// When this solve lowered the source again but took the contacts and the
/// assembly again, the contacts whose joints the edit may have changed
/// (`diff.rs`): the joints stage places those again, not every joint.
/// When the lowering lowered one `contact` statement alone (`relower.rs`),
/// the contacts of its pair of plates.
fn changed_joints(
    (previous, relowered): (&Previous, Option<(usize, usize)>),
    model: &crate::model::Model,
    contacts: &Option<Arc<Vec<Contact>>>,
    counters: &Counters,
    start: &Counters,
) -> Option<Vec<usize>> {
    let taken = counters.lower_runs > start.lower_runs
        && counters.broad_hits > start.broad_hits
        && counters.assembly_hits > start.assembly_hits;
    let (true, Some(contacts)) = (taken, contacts) else {
        return None;
    };
    if let Some((a, b)) = relowered {
        let pair = (a.min(b), a.max(b));
        return Some(
            contacts
                .iter()
                .enumerate()
                .filter(|(_, c)| (c.a.min(c.b), c.a.max(c.b)) == pair)
                .map(|(i, _)| i)
                .collect(),
        );
    }
    diff::changed_joints(previous.peek_model()?, model, contacts)
}

/// Whether `solution` took the earlier joints and solids whole (the same
/// allocations).
fn earlier_whole(
    solution: &Solution,
    earlier: &(
        Option<*const crate::joints::Joints>,
        Option<*const crate::mesh::Meshes>,
    ),
) -> bool {
    let joints = solution.joints.as_ref().map(Arc::as_ptr);
    let meshes = solution.meshes.as_ref().map(Arc::as_ptr);
    joints.is_some() && (joints, meshes) == *earlier
}

/// `path` made absolute without touching the file system (symbolic links
/// and `..` are kept, `.` dropped): the key of a source and of a dependency.
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Counts, as hits, every result of the last solve that an unchanged
/// source takes again.
fn count_unchanged(counters: &mut Counters, p: &SourceState) {
    counters.lower_hits += 1;
    if p.solution.contacts.is_some() {
        counters.broad_hits += 1;
        let pairs = p.prior.topology.as_ref().map_or(0, |t| t.pair_count);
        counters.pair_hits += pairs as u64;
    }
    counters.assembly_hits += u64::from(p.solution.assembly.is_some());
    counters.joint_hits += p.solution.joints.as_ref().map_or(0, |j| {
        j.joints.iter().filter(|j| j.is_some()).count() as u64
    });
    counters.solid_hits += p.solution.meshes.as_ref().map_or(0, |m| {
        m.meshes.iter().filter(|m| m.is_some()).count() as u64
    });
    counters.fabrication_hits += p.fabrication.len() as u64;
    counters.robot_hits += p
        .solution
        .robot
        .as_ref()
        .map_or(0, |r| r.programs.len() as u64);
}

/// The fabrication stage: the last solve's plans taken whole when its
/// joints and solids are this one's and nothing failed, else plate by
/// plate from its memo.
#[expect(
    clippy::type_complexity,
    reason = "the last solve's plans, memo and joints/solids identities, read once by `solve`"
)]
fn fabrication_stage(
    finished: Solution,
    (earlier_fabrication, earlier_plans, earlier_ptrs): (
        Option<Arc<crate::fabrication::Fabrication>>,
        crate::fabrication::Memo,
        &(
            Option<*const crate::joints::Joints>,
            Option<*const crate::mesh::Meshes>,
        ),
    ),
    counters: &mut Counters,
    timings: &mut Timings,
) -> (Solution, crate::fabrication::Memo) {
    let whole = earlier_fabrication.filter(|_| {
        earlier_whole(&finished, earlier_ptrs)
            && finished.meshes.is_some()
            && !finished.has_errors()
    });
    let (solution, fabrication, planned) = match whole {
        Some(whole) => {
            // One hit per plate the memo holds, as a lookup of each
            // would count.
            let hits = earlier_plans.len() as u64;
            let solution = solve::fabricate_whole(finished, &whole, timings);
            (solution, earlier_plans, crate::memo::Work { runs: 0, hits })
        }
        None => solve::fabricate(finished, &earlier_plans, timings),
    };
    counters.fabrication_runs += planned.runs;
    counters.fabrication_hits += planned.hits;
    (solution, fabrication)
}

/// The imports and plate validations this solve used (`used`, when the
/// lowering ran), claimed in the shared caches in place of the last
/// solve's; or the last solve's, kept.
fn claim_geometry(
    geometry: &mut GeometryCaches,
    used: Option<(Keys, Keys)>,
    old_imports: Option<Keys>,
    old_plates: Option<Keys>,
) -> (Keys, Keys) {
    let empty = Keys::new();
    match used {
        Some((imports, plates)) => {
            geometry
                .imports
                .claim(old_imports.as_ref().unwrap_or(&empty), &imports);
            geometry
                .plates
                .claim(old_plates.as_ref().unwrap_or(&empty), &plates);
            (imports, plates)
        }
        None => (
            old_imports.unwrap_or_default(),
            old_plates.unwrap_or_default(),
        ),
    }
}

/// What a solve takes from the source's last one for its later stages.
struct Earlier {
    robot_memo: crate::robot::RobotMemo,
    /// The joints and solids of the last solve and its queries of them:
    /// the stages take whatever inputs did not change.
    reuse: solve::Reuse,
    plans: crate::fabrication::Memo,
    /// The last solve's plans, when it raised no fabrication diagnostic
    /// (those point into the old text): taken whole if the joints and
    /// solids are.
    fabrication: Option<Arc<crate::fabrication::Fabrication>>,
}

impl Earlier {
    fn take(prev: Option<&mut SourceState>) -> Earlier {
        let Some(p) = prev else {
            return Earlier {
                robot_memo: Default::default(),
                reuse: solve::Reuse::default(),
                plans: Default::default(),
                fabrication: None,
            };
        };
        let own = p
            .solution
            .diagnostics
            .iter()
            .any(|d| d.code.0.starts_with("P07"));
        Earlier {
            robot_memo: std::mem::take(&mut p.robot_memo),
            reuse: solve::Reuse {
                joints: p.solution.joints.clone(),
                meshes: p.solution.meshes.clone(),
                unchanged: false,
                changed: None,
                memos: std::mem::take(&mut p.memos),
            },
            plans: std::mem::take(&mut p.fabrication),
            fabrication: p.solution.fabrication.clone().filter(|_| !own),
        }
    }
}
