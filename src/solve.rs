//! The pipeline, stage after stage, as pure functions of their inputs. The
//! drivers (CLI, watcher, language server) read the files and write the
//! artefacts; everything in between happens here.

use std::sync::Arc;
use std::time::Instant;

use crate::assembly::{Assembly, assemble};
use crate::diagnostics::{self, Diagnostic};
use crate::fabrication::{self, Fabrication};
use crate::joints::{self, Joints};
use crate::memo::Work;
use crate::mesh::{self, Meshes};
use crate::model::{
    self, FromBytes, GeometryBytes, GeometryStage, Model, PlateGeometry, SourceMap,
};
use crate::robot;
use crate::syntax::{self, ast};
use crate::topology::{self, Contact};

/// Wall-clock time spent in each stage, in order, for `--timings`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings {
    /// (stage, milliseconds)
    pub stages: Vec<(&'static str, f64)>,
}

impl Timings {
    /// Runs `f` and records its duration under `stage`.
    pub fn time<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.stages
            .push((stage, start.elapsed().as_secs_f64() * 1000.0));
        out
    }
}

/// A parsed source: the first stage's result, from which the driver learns
/// which geometry files to read.
#[derive(Clone, Debug)]
pub struct Parsed {
    /// The syntax tree.
    pub file: ast::File,
    /// Syntax errors.
    pub diagnostics: Vec<Diagnostic>,
    /// The geometry files to read: (path as written, span of the path).
    pub imports: Vec<(String, diagnostics::Span)>,
}

/// Parses `text`.
pub fn parse(text: &str, timings: &mut Timings) -> Parsed {
    let parsed = timings.time("parse", || syntax::parse(text));
    let imports = model::imports(&parsed.file);
    Parsed {
        file: parsed.file,
        diagnostics: parsed.diagnostics,
        imports,
    }
}

/// Everything the pipeline knows about one source.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The syntax tree.
    pub file: ast::File,
    /// The lowered model (as complete as the errors allow); shared, so that
    /// a solve that reuses it (an edit of comments) copies no plate.
    pub model: Arc<Model>,
    /// Where the model's entities are written in this text: the stages'
    /// diagnostics are located through it.
    pub source_map: SourceMap,
    /// The contacts between plates (topology stage), when every plate has
    /// a valid geometry; sorted by (a, b).
    pub contacts: Option<Arc<Vec<Contact>>>,
    /// The steps and their insertion vectors (assembly stage), when the
    /// stages before it reported no error: assembling a model with broken
    /// names or values would only report consequences of those errors.
    pub assembly: Option<Arc<Assembly>>,
    /// The joints (joints stage) and every plate's final contours, when
    /// the stages before it reported no error.
    pub joints: Option<Arc<Joints>>,
    /// Every plate's final solid (mesh stage), when the joints were built
    /// without error.
    pub meshes: Option<Arc<Meshes>>,
    /// Every plate's toolpaths (fabrication stage), when the solids were
    /// built without error.
    pub fabrication: Option<Arc<Fabrication>>,
    /// The robot's trajectories (robot stage), when the file has a `robot`
    /// statement, the solids were built and every frame is reachable.
    pub robot: Option<Arc<robot::Trajectories>>,
    /// Every diagnostic, sorted by position.
    pub diagnostics: Vec<Diagnostic>,
}

impl Solution {
    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Lowers a parsed source with the bytes of its geometry files: every
/// stage, nothing reused.
pub fn solve(parsed: Parsed, geometry: &GeometryBytes, timings: &mut Timings) -> Solution {
    let (model, source_map, lowered) = lower(&parsed.file, &mut FromBytes(geometry), timings);
    let contacts = topology_plates(&model)
        .map(|plates| timings.time("topology", || topology::detect(&plates, &model.tolerance)));
    let assembly = match &contacts {
        Some(contacts) if assembly_allowed(&parsed.diagnostics, &lowered) => {
            Some(timings.time("assembly", || assemble(&model, contacts)))
        }
        _ => None,
    };
    let (solution, _, _) = finish(
        parsed,
        (Arc::new(model), source_map),
        lowered,
        contacts.map(Arc::new),
        assembly.map(|(a, found)| (Arc::new(a), found)),
        Reuse::default(),
        timings,
    );
    let (mut solution, _, _) = fabricate(solution, &fabrication::Memo::default(), timings);
    robot_stage(&mut solution, robot::RobotMemo::default(), timings);
    solution
}

/// Results of an earlier solve that the joints and mesh stages may take
/// from, for the inputs that did not change (the engine's; `solve` has
/// none).
#[derive(Clone, Debug, Default)]
pub struct Reuse {
    /// The earlier joints.
    pub joints: Option<Arc<Joints>>,
    /// The earlier solids.
    pub meshes: Option<Arc<Meshes>>,
    /// Whether the model, the contacts and the steps are
    /// those the earlier joints were built from: then joints and solids
    /// without failures are taken whole.
    pub unchanged: bool,
    /// When the engine proved the plates, the contacts and the steps those
    /// the earlier joints were built from, and that only the joints of
    /// these contacts changed (their `contact` statements or their type's
    /// default): the joints stage places those again and what follows from
    /// them ([`joints::rebuild`]), not every joint.
    pub changed: Option<Vec<usize>>,
    /// The earlier solve's queries of the joints and mesh stages.
    pub memos: Memos,
}

/// The queries of the joints and mesh stages of one solve, for the next
/// to take again (each a [`crate::memo::Table`] keyed on the item's own
/// inputs: a joint on its contact, plates, parameters and step; a plate's
/// contours and fit checks on its joints; a solid on its contours).
#[derive(Clone, Debug, Default)]
pub struct Memos {
    /// The joints stage's.
    pub joints: joints::Memo,
    /// The mesh stage's.
    pub solids: mesh::Memo,
}

/// How many joints and solids [`finish`] built, and how many it took again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Worked {
    /// Joints.
    pub joints: Work,
    /// Plate solids.
    pub solids: Work,
    /// Joints placed (see [`joints::rebuild`]): all of them when the stage
    /// built from nothing.
    pub placed: u64,
}

// The stages one by one, for drivers that cache some of them (the engine).

/// The lowering stage: names, units, values; imports and plate validations
/// are asked of `geometry`.
pub fn lower(
    file: &ast::File,
    geometry: &mut dyn GeometryStage,
    timings: &mut Timings,
) -> (Model, SourceMap, Vec<Diagnostic>) {
    timings.time("model", || model::lower_with(file, geometry))
}

/// The plates the topology stage reads, indexed like the model's, or `None`
/// when a plate has no valid geometry (the stage is then skipped: contacts
/// of a model with holes in it would be wrong, not partial).
pub fn topology_plates(model: &Model) -> Option<Vec<Option<&PlateGeometry>>> {
    model
        .geometry_complete()
        .then(|| model.plates.iter().map(|p| p.geometry.as_ref()).collect())
}

/// Whether the assembly stage runs: only without errors from parsing and
/// lowering (its findings would be consequences of them).
pub fn assembly_allowed(parsed: &[Diagnostic], lowered: &[Diagnostic]) -> bool {
    !parsed.iter().chain(lowered).any(Diagnostic::is_error)
}

/// The solution from each stage's result: the diagnostics of parsing,
/// lowering and assembly gathered; then, when none of them is an error, the
/// joints and the plate solids; all diagnostics located through
/// `source_map` and sorted. Returns the memos of this solve (`reuse`'s,
/// when the stages did not run or were taken whole) and the work done.
pub fn finish(
    parsed: Parsed,
    (model, source_map): (Arc<Model>, SourceMap),
    lowered: Vec<Diagnostic>,
    contacts: Option<Arc<Vec<Contact>>>,
    assembly: Option<(Arc<Assembly>, Vec<Diagnostic>)>,
    reuse: Reuse,
    timings: &mut Timings,
) -> (Solution, Memos, Worked) {
    let mut diagnostics = parsed.diagnostics;
    diagnostics.extend(lowered);
    let assembly = assembly.map(|(assembly, found)| {
        diagnostics.extend(found);
        assembly
    });
    let clean = !diagnostics.iter().any(Diagnostic::is_error);
    let whole = match (&reuse.joints, &reuse.meshes) {
        (Some(j), Some(m)) if reuse.unchanged && clean => {
            (joints::reusable_whole(j) && mesh::reusable_whole(m)).then(|| (j.clone(), m.clone()))
        }
        _ => None,
    };
    if let Some((joints, meshes)) = whole {
        timings.stages.push(("joints", 0.0));
        timings.stages.push(("mesh", 0.0));
        source_map.locate(&mut diagnostics);
        diagnostics::sort(&mut diagnostics);
        // Taken whole: every joint and solid is a hit.
        let worked = Worked {
            joints: Work {
                runs: 0,
                hits: joints.joints.iter().filter(|j| j.is_some()).count() as u64,
            },
            solids: Work {
                runs: 0,
                hits: meshes.meshes.iter().filter(|m| m.is_some()).count() as u64,
            },
            placed: 0,
        };
        let solution = Solution {
            file: parsed.file,
            model,
            source_map,
            contacts,
            assembly,
            joints: Some(joints),
            meshes: Some(meshes),
            fabrication: None,
            robot: None,
            diagnostics,
        };
        return (solution, reuse.memos, worked);
    }
    let Memos {
        joints: mut joints_memo,
        solids: mut solids_memo,
    } = reuse.memos;
    let mut worked = Worked::default();
    let joints = match (&contacts, &assembly) {
        (Some(contacts), Some(assembly)) if clean => {
            let (joints, found, memo, work, placed) = timings.time("joints", || {
                let memo = match (&reuse.changed, &reuse.joints) {
                    (Some(changed), Some(earlier)) => {
                        match joints::rebuild(
                            &model,
                            contacts,
                            assembly,
                            earlier,
                            std::mem::take(&mut joints_memo),
                            changed,
                        ) {
                            Ok(rebuilt) => return rebuilt,
                            Err(memo) => memo,
                        }
                    }
                    _ => std::mem::take(&mut joints_memo),
                };
                let (joints, found, memo, work) = joints::build(&model, contacts, assembly, &memo);
                let placed = memo.placed() as u64;
                (joints, found, memo, work, placed)
            });
            (joints_memo, worked.joints, worked.placed) = (memo, work, placed);
            diagnostics.extend(found);
            Some(Arc::new(joints))
        }
        _ => None,
    };
    let meshes = match &joints {
        Some(joints) if !diagnostics.iter().any(Diagnostic::is_error) => {
            let (meshes, found, memo, work) =
                timings.time("mesh", || mesh::plate_solids(&model, joints, &solids_memo));
            (solids_memo, worked.solids) = (memo, work);
            diagnostics.extend(found);
            Some(Arc::new(meshes))
        }
        _ => None,
    };
    source_map.locate(&mut diagnostics);
    diagnostics::sort(&mut diagnostics);
    let solution = Solution {
        file: parsed.file,
        model,
        source_map,
        contacts,
        assembly,
        joints,
        meshes,
        fabrication: None,
        robot: None,
        diagnostics,
    };
    let memos = Memos {
        joints: joints_memo,
        solids: solids_memo,
    };
    (solution, memos, worked)
}

/// The fabrication stage after [`finish`]: every plate's toolpaths, when
/// the solids were built without error, its diagnostics merged and
/// sorted. `earlier` holds the plans of an earlier solve (the engine's;
/// `solve` passes an empty one); returned with this solve's memo and the
/// work done.
pub fn fabricate(
    mut solution: Solution,
    earlier: &fabrication::Memo,
    timings: &mut Timings,
) -> (Solution, fabrication::Memo, Work) {
    let ready = solution.meshes.is_some() && !solution.has_errors();
    let (Some(contacts), Some(joints)) = (&solution.contacts, &solution.joints) else {
        return (solution, fabrication::Memo::default(), Default::default());
    };
    if !ready {
        return (solution, fabrication::Memo::default(), Default::default());
    }
    let (fab, found, memo, work) = timings.time("fabrication", || {
        fabrication::plan(&solution.model, contacts, joints, earlier)
    });
    solution.fabrication = Some(Arc::new(fab));
    let mut found = found;
    solution.source_map.locate(&mut found);
    solution.diagnostics.extend(found);
    diagnostics::sort(&mut solution.diagnostics);
    (solution, memo, work)
}

/// [`fabricate`] for a solution whose joints and solids were taken whole
/// from the solve that planned `earlier`, which raised no fabrication
/// diagnostic: every plan is that solve's (their inputs are the same), with
/// the machine as this text writes it (located through its source map). Costs
/// nothing per plate, where the memo would still build and look up a key
/// for each.
pub fn fabricate_whole(
    mut solution: Solution,
    earlier: &Fabrication,
    timings: &mut Timings,
) -> Solution {
    let fab = timings.time("fabrication", || Fabrication {
        machine: solution.model.machine.clone().unwrap_or_default(),
        declared: solution.model.machine.is_some(),
        plates: earlier.plates.clone(),
        unplanned: earlier.unplanned.clone(),
    });
    solution.fabrication = Some(Arc::new(fab));
    solution
}

/// The robot stage (paper 5.3) on a finished solution: when it has solids
/// and no error, every module's trajectories, taken from `memo` for the
/// modules whose inputs did not change; its diagnostics join the
/// solution's. Returns the next memo (`memo` itself when the stage does
/// not run, for when it comes back) and the work done; the engine keeps
/// the memo, `solve` starts from an empty one.
pub fn robot_stage(
    solution: &mut Solution,
    memo: robot::RobotMemo,
    timings: &mut Timings,
) -> (robot::RobotMemo, Work) {
    let ready =
        solution.model.robot.is_some() && solution.meshes.is_some() && !solution.has_errors();
    let (Some(contacts), Some(assembly), Some(joints), true) = (
        &solution.contacts,
        &solution.assembly,
        &solution.joints,
        ready,
    ) else {
        return (memo, Work::default());
    };
    let (trajectories, found, next, work) = timings.time("robot", || {
        robot::plan(&solution.model, contacts, assembly, joints, &memo)
    });
    solution.robot = trajectories.map(Arc::new);
    if !found.is_empty() {
        let mut found = found;
        solution.source_map.locate(&mut found);
        solution.diagnostics.extend(found);
        diagnostics::sort(&mut solution.diagnostics);
    }
    (next, work)
}
