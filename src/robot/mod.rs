//! The robot stage (paper 5.3, Fig. 18; ROBOT.md): for every module the
//! robot assembles, the stack of its plates, the ten frames and nine moves
//! of each plate from its step's insertion vector, and the joints of every
//! frame by the arm's inverse kinematics, or a refusal that says which
//! frame fails and by how much.
//!
//! Pure: [`plan`] reads the model, the steps and the joints and returns the
//! trajectories and diagnostics; the programs are written by the drivers
//! from [`posts`]. Each module's result is kept in a [`Memo`] under a key of
//! exactly what it reads ([`ModuleKey`]), so that an edit outside a module
//! does not solve its frames again.

pub mod kinematics;
pub mod models;
pub mod posts;
pub mod stack;

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::UnitQuaternion;

use crate::assembly::Assembly;
use crate::assembly::steps::module_label;
use crate::diagnostics::{Code, Diagnostic, code};
use crate::geometry::{Point3, Vector3};
use crate::joints::{JointGeometry, Joints};
use crate::memo::{Bits, Memo, Same, Work};
use crate::model::{ElementKind, Locus, Model, PlateId};
use crate::topology::Contact;
use kinematics::{Failure, Solver};
use models::Arm;
use stack::Grip;

/// The frames of one plate, in order (ROBOT.md, "Nine moves").
pub const FRAMES: [&str; 10] = [
    "safe",
    "above_pick",
    "pick",
    "lift",
    "safe",
    "above_goal",
    "near_goal",
    "goal",
    "release",
    "clear",
];

/// Whether the move to each frame is linear (else a joint move).
pub const LINEAR: [bool; 10] = [
    false, false, true, true, false, false, true, true, true, true,
];

/// The joints the first frame's solution is chosen nearest (radians).
pub const HOME: [f64; 6] = [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0];

/// A joint this close to a limit (degrees) is worth a warning.
pub const NEAR_LIMIT: f64 = 5.0;

/// One frame of a plate's trajectory, solved.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Its name in [`FRAMES`].
    pub name: &'static str,
    /// Whether the move to it is linear.
    pub linear: bool,
    /// TCP position, model coordinates, mm.
    pub position: Point3,
    /// TCP axes.
    pub rotation: UnitQuaternion<f64>,
    /// Joint angles, degrees.
    pub joints: [f64; 6],
    /// ABB's configuration number `cfx`.
    pub configuration: u8,
    /// The joint (0-based) nearest its limit, and how near, degrees.
    pub margin: (usize, f64),
}

/// The trajectory of one plate.
#[derive(Clone, Debug, PartialEq)]
pub struct PlatePath {
    /// The plate.
    pub plate: PlateId,
    /// Its name.
    pub name: String,
    /// Its step (1-based), if it has one.
    pub step: Option<usize>,
    /// The insertion vector: the step's, or straight down.
    pub insertion: Vector3,
    /// The depth over which its joints engage along `insertion`, mm.
    pub engagement: f64,
    /// The ten frames.
    pub frames: Vec<Frame>,
}

impl PlatePath {
    /// The frame nearest a joint limit: (frame index, joint, margin).
    pub fn worst(&self) -> (usize, usize, f64) {
        self.frames
            .iter()
            .enumerate()
            .map(|(i, f)| (i, f.margin.0, f.margin.1))
            .min_by(|a, b| a.2.total_cmp(&b.2))
            .unwrap_or((0, 0, f64::INFINITY))
    }
}

/// The program of one module.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// How the module is named in outputs (`robot/<module>.*`).
    pub module: String,
    /// The arm.
    pub arm: &'static Arm,
    /// Robot base, model coordinates, mm.
    pub base: Point3,
    /// TCP offset from the flange, mm.
    pub tool: Vector3,
    /// Travel speed, mm/s.
    pub speed: f64,
    /// The plates in module order.
    pub plates: Vec<PlatePath>,
}

/// The robot stage's result: one program per module, in the order the
/// `robot` statement lists them (assembly order without `modules`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectories {
    /// The programs.
    pub programs: Vec<Arc<Program>>,
}

impl Trajectories {
    /// The program and path of `plate`, if the robot assembles it.
    pub fn plate(&self, plate: PlateId) -> Option<(&Program, &PlatePath)> {
        self.programs.iter().find_map(|p| {
            p.plates
                .iter()
                .find(|path| path.plate == plate)
                .map(|path| (&**p, path))
        })
    }
}

/// Why a module gets no program, without the span (the stage's results are
/// kept across edits that move the text).
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    /// A P08xx code.
    pub code: Code,
    /// What fails, with the measured figure.
    pub message: String,
    /// The way out.
    pub note: String,
}

/// A float triple as a key.
type Bits3 = [Bits; 3];

fn bits3(v: &Vector3) -> Bits3 {
    [Bits(v.x), Bits(v.y), Bits(v.z)]
}

fn vector(b: &Bits3) -> Vector3 {
    Vector3::new(b[0].0, b[1].0, b[2].0)
}

/// What one plate's trajectory reads.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PlateKey {
    plate: PlateId,
    name: String,
    /// Grip point in place (the top face's centroid).
    grip: Bits3,
    /// The plate's x axis and normal.
    x: Bits3,
    normal: Bits3,
    thickness: Bits,
    step: Option<usize>,
    insertion: Bits3,
    /// The joints of the contacts its step closes.
    joints: Vec<Same<JointGeometry>>,
}

/// What one module's program reads: the memo's key.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ModuleKey {
    module: String,
    arm: &'static str,
    base: Bits3,
    tool: Bits3,
    stack: Bits3,
    safe: Option<Bits3>,
    approach: Bits,
    retreat: Bits,
    speed: Bits,
    plates: Vec<PlateKey>,
}

/// The robot stage's memo: each module's outcome under its key.
pub type RobotMemo = Memo<ModuleKey, Result<Arc<Program>, Refusal>>;

/// The robot stage: the trajectories of every module the `robot` statement
/// asks for, with its refusals and warnings at the `robot` statement;
/// `None` without a `robot` statement or when a module is refused. Takes
/// from `memo` the modules whose inputs did not change; returns the next
/// memo and the work done.
pub fn plan(
    model: &Model,
    contacts: &[Contact],
    assembly: &Assembly,
    joints: &Joints,
    memo: &RobotMemo,
) -> (Option<Trajectories>, Vec<Diagnostic>, RobotMemo, Work) {
    let Some(robot) = &model.robot else {
        return (None, Vec::new(), RobotMemo::default(), Work::default());
    };
    let mut diagnostics = Vec::new();
    let Some(arm) = models::arm(robot.model) else {
        return (None, diagnostics, RobotMemo::default(), Work::default());
    };
    let Some(stack) = robot.stack else {
        diagnostics.push(
            Diagnostic::error_at(
                code::ROBOT_NO_STACK,
                Locus::Robot,
                format!("`robot {}` has no `stack`", robot.name),
            )
            .with_label("the robot stage needs the point where the plates are picked")
            .with_note(format!(
                "add `stack: (x, y, z)` within reach of the base: the {} reaches {:.2} m",
                arm.name,
                arm.reach() / 1000.0
            )),
        );
        return (None, diagnostics, RobotMemo::default(), Work::default());
    };
    let sequence = &model.sequence;
    let modules: Vec<usize> = match &robot.modules {
        None => sequence.root.into_iter().collect(),
        Some(names) => {
            let mut found = Vec::new();
            for (i, name) in names.iter().enumerate() {
                match sequence
                    .modules
                    .iter()
                    .position(|m| m.name.as_deref() == Some(name.as_str()))
                {
                    Some(m) => found.push(m),
                    None => {
                        let named = sequence.modules.iter().filter_map(|m| m.name.as_deref());
                        let mut d = Diagnostic::error_at(
                            code::ROBOT_UNKNOWN_MODULE,
                            Locus::RobotModule(i),
                            format!("`{name}` is not a module of the sequence"),
                        )
                        .with_label("the robot assembles named modules");
                        d = match crate::model::names::suggest(name, named) {
                            Some(s) => d.with_note(format!("did you mean `{s}`?")),
                            None => d.with_note(
                                "declare it with `module NAME = [...];`, or leave `modules` out to assemble the whole sequence",
                            ),
                        };
                        diagnostics.push(d);
                    }
                }
            }
            found
        }
    };
    if diagnostics.iter().any(Diagnostic::is_error) {
        return (None, diagnostics, RobotMemo::default(), Work::default());
    }
    let p3 = |p: Point3| bits3(&p.coords);
    let keys: Vec<ModuleKey> = modules
        .iter()
        .map(|&m| ModuleKey {
            module: module_label(sequence, m),
            arm: arm.name,
            base: p3(robot.base),
            tool: bits3(&robot.tool),
            stack: p3(stack),
            safe: robot.safe.map(p3),
            approach: Bits(robot.approach),
            retreat: Bits(robot.retreat),
            speed: Bits(robot.speed),
            plates: plate_keys(model, contacts, assembly, joints, m),
        })
        .collect();
    let (outcomes, next, work) = memo.map(keys, program);
    let mut programs = Vec::new();
    for outcome in outcomes {
        match outcome {
            Ok(p) => {
                diagnostics.extend(near_limit(&p));
                programs.push(p);
            }
            Err(r) => diagnostics.push(
                Diagnostic::error_at(r.code, Locus::Robot, r.message)
                    .with_label("the robot writes no program while a frame fails")
                    .with_note(r.note),
            ),
        }
    }
    let failed = diagnostics.iter().any(Diagnostic::is_error);
    let trajectories = (!failed).then_some(Trajectories { programs });
    (trajectories, diagnostics, next, work)
}

/// The plates of module `m` in the order they are placed, each with its
/// step: the step whose moving element starts with it (a plate alone, or a
/// sub-module's first plate); a plate first in the module has none.
fn plate_keys(
    model: &Model,
    contacts: &[Contact],
    assembly: &Assembly,
    joints: &Joints,
    m: usize,
) -> Vec<PlateKey> {
    let sequence = &model.sequence;
    let mut inside = vec![false; sequence.modules.len()];
    let mut todo = vec![m];
    while let Some(k) = todo.pop() {
        if std::mem::replace(&mut inside[k], true) {
            continue;
        }
        for e in &sequence.modules[k].elements {
            if let ElementKind::Module(c) = e.kind {
                todo.push(c);
            }
        }
    }
    let own: Vec<_> = assembly
        .steps
        .iter()
        .filter(|s| s.step.module == m)
        .collect();
    let order: Vec<PlateId> = match (own.first(), own.last()) {
        (Some(first), Some(last)) => {
            assembly.placed[first.step.fixed.start..last.step.moving.end].to_vec()
        }
        _ => sequence.plates_of(m),
    };
    let mut step_of = BTreeMap::new();
    for s in assembly.steps.iter().filter(|s| inside[s.step.module]) {
        if let Some(&first) = assembly.moving(s).first() {
            step_of.insert(first, s);
        }
    }
    order
        .iter()
        .filter_map(|&p| {
            let g = model.plates[p].geometry.as_ref()?;
            let s = step_of.get(&p);
            let insertion = s
                .and_then(|s| s.insertion.as_ref())
                .map_or(-Vector3::z(), |i| i.vector);
            let joints = s.map_or_else(Vec::new, |s| {
                s.contacts
                    .iter()
                    .filter(|&&c| contacts.get(c).is_some_and(|c| c.a == p || c.b == p))
                    .filter_map(|&c| joints.joints.get(c)?.as_ref())
                    .map(|j| Same(j.geometry.clone()))
                    .collect()
            });
            Some(PlateKey {
                plate: p,
                name: model.plates[p].name.clone(),
                grip: bits3(&g.top_plane.origin.coords),
                x: bits3(&stack::plate_x(g)),
                normal: bits3(&g.normal),
                thickness: Bits(g.thickness),
                step: s.map(|s| s.step.index),
                insertion: bits3(&insertion),
                joints,
            })
        })
        .collect()
}

/// The depth over which the joints of `plate` engage along `v`: for each
/// joint of its step, the extent along `v` of the parts it adds to one
/// plate (tenons, fingers, tails) with the cavities that receive them in
/// the other (mortises, notches), for either plate's parts, and of its
/// dowels; the largest, mm. Interlocking combs (fingers, tails) engage
/// over one tooth's depth, not both.
pub fn engagement(joints: &[Same<JointGeometry>], plate: PlateId, v: &Vector3) -> f64 {
    let extent = |solids: &mut dyn Iterator<Item = &crate::joints::solid::Solid>| {
        let (lo, hi) = solids
            .flat_map(|s| &s.vertices)
            .map(|p| p.coords.dot(v))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
                (lo.min(d), hi.max(d))
            });
        if hi >= lo { hi - lo } else { 0.0 }
    };
    joints
        .iter()
        .map(|j| {
            let g = &j.0;
            let side = |own: bool| {
                let parts = g.add.iter().filter(move |(p, _)| (*p == plate) == own);
                let cavities = g.subtract.iter().filter(move |(p, _)| (*p == plate) != own);
                extent(&mut parts.chain(cavities).map(|(_, s)| s))
            };
            side(true)
                .max(side(false))
                .max(extent(&mut g.independent.iter()))
        })
        .fold(0.0, f64::max)
}

/// One module's program from its key, or the first frame that fails.
fn program(key: &ModuleKey) -> Result<Arc<Program>, Refusal> {
    let arm = models::arm(key.arm).ok_or_else(|| Refusal {
        code: code::ROBOT_OUT_OF_REACH,
        message: format!("no kinematics for `{}`", key.arm),
        note: "use one of the models the language reference lists".into(),
    })?;
    let base = Point3::from(vector(&key.base));
    let solver = Solver::new(arm, base, vector(&key.tool));
    let (approach, retreat) = (key.approach.0, key.retreat.0);
    let safe_point = key
        .safe
        .map_or_else(|| solver.zero_flange(), |s| Point3::from(vector(&s)));
    let places: Vec<Grip> = key
        .plates
        .iter()
        .map(|p| Grip {
            position: Point3::from(vector(&p.grip)),
            rotation: stack::axes(vector(&p.x), -vector(&p.normal)),
        })
        .collect();
    let thickness: Vec<f64> = key.plates.iter().map(|p| p.thickness.0).collect();
    let picks = stack::picks(Point3::from(vector(&key.stack)), &thickness);
    let up = Vector3::z();
    // The arm starts from its home: every joint at zero but J5 at 90°,
    // the flange looking down.
    let mut previous = HOME;
    let mut plates = Vec::new();
    for ((p, place), pick) in key.plates.iter().zip(&places).zip(&picks) {
        let v = vector(&p.insertion);
        let depth = engagement(&p.joints, p.plate, &v);
        let at = |frame: &str| at_step(&key.module, p, frame);
        if approach <= depth {
            return Err(Refusal {
                code: code::ROBOT_SHORT_APPROACH,
                message: format!(
                    "{}: `approach` is {} mm, but its joints engage over {:.1} mm along its insertion vector",
                    at("near_goal"),
                    trim(approach),
                    depth
                ),
                note: format!(
                    "lengthen `approach` beyond {:.0} mm, so that the plate starts its insertion clear of its joints",
                    depth.ceil() + 1.0
                ),
            });
        }
        let near_goal = place.position - v * approach;
        let release = place.position - place.rotation * Vector3::z() * retreat;
        let positions = [
            safe_point,
            pick.position + up * approach,
            pick.position,
            pick.position + up * approach,
            safe_point,
            near_goal + up * approach,
            near_goal,
            place.position,
            release,
            release + up * approach,
        ];
        let mut frames = Vec::with_capacity(10);
        for (i, position) in positions.iter().enumerate() {
            let rotation = if i < 5 { pick.rotation } else { place.rotation };
            let joints = solver
                .solve(position, &rotation, &previous, LINEAR[i])
                .map_err(|f| refusal(&f, &at(FRAMES[i]), i, arm))?;
            let (j, m) = solver.margin(&joints);
            frames.push(Frame {
                name: FRAMES[i],
                linear: LINEAR[i],
                position: *position,
                rotation,
                joints: joints.map(f64::to_degrees),
                configuration: solver.configuration(&joints),
                margin: (j, m),
            });
            previous = joints;
        }
        plates.push(PlatePath {
            plate: p.plate,
            name: p.name.clone(),
            step: p.step,
            insertion: v,
            engagement: depth,
            frames,
        });
    }
    Ok(Arc::new(Program {
        module: key.module.clone(),
        arm,
        base,
        tool: vector(&key.tool),
        speed: key.speed.0,
        plates,
    }))
}

/// "module `m`: `goal` of `a.3`, step 4".
fn at_step(module: &str, p: &PlateKey, frame: &str) -> String {
    match p.step {
        Some(s) => format!("module `{module}`: `{frame}` of `{}`, step {s}", p.name),
        None => format!(
            "module `{module}`: `{frame}` of `{}` (its first plate)",
            p.name
        ),
    }
}

/// The refusal of a frame that failed.
fn refusal(f: &Failure, at: &str, frame: usize, arm: &Arm) -> Refusal {
    let on_stack = (1..=3).contains(&frame);
    let move_what = if frame == 0 || frame == 4 {
        "move `safe` (or `base`)"
    } else if on_stack {
        "move `stack` (or `base`)"
    } else {
        "move `base` nearer the module"
    };
    match f {
        Failure::OutOfReach {
            distance,
            reach,
            wrist,
            span,
        } => Refusal {
            code: code::ROBOT_OUT_OF_REACH,
            message: if wrist < &span.0 {
                format!(
                    "{at}: too close to the base: its wrist centre is {:.2} m from the shoulder, the {} folds to {:.2} m",
                    wrist / 1000.0,
                    arm.name,
                    span.0 / 1000.0
                )
            } else {
                format!(
                    "{at}: {:.2} m from the base, the {} reaches {:.2} m (its wrist centre {:.2} m from the shoulder, at most {:.2} m)",
                    distance / 1000.0,
                    arm.name,
                    reach / 1000.0,
                    wrist / 1000.0,
                    span.1 / 1000.0
                )
            },
            note: format!("{move_what}, so that every frame is within reach"),
        },
        Failure::JointLimit {
            joint,
            angle,
            limits,
        } => Refusal {
            code: code::ROBOT_JOINT_LIMIT,
            message: format!(
                "{at}: joint {joint} at {:.1}°, beyond its limits {}° … {}°",
                angle,
                trim(limits.0),
                trim(limits.1)
            ),
            note: format!(
                "{move_what}, or turn the plate's x axis (its bottom face's longest edge)"
            ),
        },
        Failure::Singular { angle } => Refusal {
            code: code::ROBOT_SINGULAR,
            message: format!("{at}: joint 5 at {angle:.1}°: wrist singularity"),
            note: format!(
                "{move_what} by a few centimetres, so that the forearm is not aligned with the tool"
            ),
        },
        Failure::Flip { from, to } => Refusal {
            code: code::ROBOT_FLIP,
            message: format!(
                "{at}: the linear move to it would change the arm's configuration (cfx {from} → {to})"
            ),
            note: format!(
                "{move_what}, or shorten `approach`, so that the move stays in one configuration"
            ),
        },
    }
}

/// One warning per plate with a frame within [`NEAR_LIMIT`] of a joint
/// limit.
fn near_limit(p: &Program) -> Vec<Diagnostic> {
    p.plates
        .iter()
        .filter_map(|path| {
            let (i, j, m) = path.worst();
            (m < NEAR_LIMIT).then(|| {
                let f = &path.frames[i];
                Diagnostic::warning_at(
                    code::ROBOT_NEAR_LIMIT,
                    Locus::Robot,
                    format!(
                        "module `{}`: `{}` of `{}`: joint {} at {:.1}° is {:.1}° from its limit",
                        p.module,
                        f.name,
                        path.name,
                        j + 1,
                        f.joints[j],
                        m
                    ),
                )
                .with_note("reachable, but with little room: move `base` or `stack` to give the joint more")
            })
        })
        .collect()
}

/// A number without trailing zeros.
fn trim(v: f64) -> String {
    crate::model::params::trim(v)
}

#[cfg(test)]
mod tests;
