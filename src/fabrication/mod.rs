//! The fabrication stage (paper section 5.2, Fig. 17; FABRICATION.md):
//! from every plate's final contours, its set-up on the table, its cuts in
//! the contract's order (inner loops, dowel holes and pockets, surfaces,
//! the outer contour), each in passes down by `stepdown` with notches at
//! the inside corners, and the refusals (P07xx) of what the machine cannot
//! cut. The G-code itself is written by [`post`], one module per dialect.
//!
//! Pure: a plate's plan is a function of its contours, the joints that
//! shaped them and the machine; the engine keeps the plans of the last
//! solve in a [`Memo`] so that an edit re-plans only the plates it touched.

pub mod post;
pub mod setup;
pub mod toolpath;

use std::collections::HashMap;
use std::hash::Hash;
use std::sync::Arc;

use crate::diagnostics::{Code, Diagnostic, code};
use crate::geometry::{Plane, Point3, Vector3};
use crate::joints::{ContourEdit, JointGeometry, Joints, PlateContours, Solid};
use crate::memo::Fingerprint as Key;
use crate::memo::{self, Bits, Same};
use crate::model::plate::HoleLoops;
use crate::model::{JointKind, Locus, Machine, Model};
use crate::topology::Contact;

pub use setup::Setup;
pub use toolpath::{Cut, CutKind, Move, Notch, Pose};

/// The rapid rate assumed for machining times, mm/min (stated in every
/// program's header and in docs/fabrication.md).
pub const RAPID_MM_PER_MIN: f64 = 15000.0;

/// Chords of a notch's arc in the notched solids.
const NOTCH_CHORDS: usize = 16;

/// One plate's plan: set-up, stock, cuts and their totals.
#[derive(Clone, Debug, PartialEq)]
pub struct PlatePlan {
    /// Model to set-up coordinates.
    pub setup: Setup,
    /// The stock: length (x), width (y), thickness (z), mm.
    pub stock: [f64; 3],
    /// The cuts, in order.
    pub cuts: Vec<Cut>,
    /// Passes over all loop cuts (a surface counts one).
    pub passes: usize,
    /// Notches over all cuts.
    pub notches: usize,
    /// Tool-tip path length, feeds and rapids, mm.
    pub length_mm: f64,
    /// Machining time from the feeds, rapids at [`RAPID_MM_PER_MIN`], s.
    pub time_s: f64,
    /// The plate's contours with the notches cut in (model coordinates),
    /// when it has any: the solid in `mesh/` is built from them.
    pub notched: Option<Arc<PlateContours>>,
}

/// Where a finding is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum At {
    /// The plate's declaration.
    Plate,
    /// The `contact`/`joints` line of the joint of this contact.
    Contact(usize),
    /// The `machine` statement (or its `axes` key).
    Machine,
}

/// A refusal or a warning of the fabrication stage, before it is located.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    /// P07xx.
    pub code: Code,
    /// Whether it is an error (else a warning).
    pub error: bool,
    /// Where it is written.
    pub at: At,
    /// What is wrong.
    pub message: String,
    /// The way out.
    pub note: String,
}

/// A plate's outcome: its plan when nothing was refused, and the findings.
#[derive(Clone, Debug, PartialEq)]
pub struct Planned {
    /// The plan, `None` when refused.
    pub plan: Option<Arc<PlatePlan>>,
    /// Refusals and warnings.
    pub findings: Vec<Finding>,
    /// The first refusal as the report lists a plate the default machine
    /// cannot cut ("P0701: …"), written once with the plan.
    pub refusal: Option<Arc<str>>,
}

/// The result of the fabrication stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Fabrication {
    /// The machine the plans are for (the file's, or the defaults).
    pub machine: Machine,
    /// Whether the file declares its machine.
    pub declared: bool,
    /// Every plate's plan, in plate order (`None`: refused, or no solid).
    pub plates: Vec<Option<Arc<PlatePlan>>>,
    /// Without a `machine` statement: the plates the default machine
    /// cannot cut, with the first refusal (no diagnostic is raised for a
    /// machine nobody declared; the report lists them).
    pub unplanned: Vec<(usize, Arc<str>)>,
}

/// What a plate's plan reads: the inputs of [`plan_plate`], gathered only
/// for the plates the [`Memo`] does not hold.
#[derive(Clone, Debug)]
pub struct PlateInputs {
    plate: usize,
    contours: Arc<PlateContours>,
    /// The joints that shaped the plate: (contact, kind, geometry, plate
    /// names of the contact).
    joints: Vec<(usize, JointKind, Arc<JointGeometry>, String)>,
    machine: MachineKey,
    flipped: bool,
    /// The face on the table as the input gives it (the set-up's x).
    face: Vec<Point3>,
    angle_tolerance: f64,
}

/// A plate's key in the [`Memo`]: its index, its contours (the allocation,
/// kept alive by the memo) and a 128-bit fingerprint of every other input
/// of its plan. The fingerprint is made of data already at hand: the
/// joints stage's key of the plate ([`Joints::plate_keys`]: its geometry,
/// so both faces, and the key of every joint that edits it with its
/// contact), the machine and the angle tolerance (hashed once per solve),
/// whether the plate is flipped, and the contacts of the joints on it with
/// the names of their plates (the names its cuts and refusals are written
/// with). Building it allocates nothing and hashes no coordinate.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PlateKey {
    plate: usize,
    contours: Same<PlateContours>,
    inputs: u128,
}

/// The machine's values a plan reads.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct MachineKey {
    axes: u32,
    tool: Bits,
    stepdown: Bits,
    safe_height: Bits,
    overcut: Bits,
    max_tilt: Bits,
    feed: Bits,
    plunge: Bits,
    notch: Notch,
    bed: Option<(Bits, Bits)>,
}

/// The stage's memo: plans by their inputs.
pub type Memo = memo::Memo<PlateKey, Arc<Planned>>;

/// The fabrication stage: every plate's plan, the diagnostics (located),
/// the memo of this solve's plans and the work done. `earlier` is the memo
/// of an earlier solve (empty for none).
pub fn plan(
    model: &Model,
    contacts: &[Contact],
    joints: &Joints,
    earlier: &Memo,
) -> (Fabrication, Vec<Diagnostic>, Memo, memo::Work) {
    let declared = model.machine.is_some();
    let machine = model.machine.clone().unwrap_or_default();
    let mut diagnostics = Vec::new();
    if machine.post == "grbl" && machine.axes == 5 {
        diagnostics.push(
            Diagnostic::error_at(
                code::POST_AXES_CONFLICT,
                Locus::MachineArgs(&["axes", "post"]),
                "`post: grbl` drives 3 axes, and this machine has 5",
            )
            .with_label("grbl has no rotary axes")
            .with_note("use `post: linuxcnc` or `post: fanuc` for 5 axes, or write `axes: 3`"),
        );
        let plates = vec![None; model.plates.len()];
        return (
            Fabrication {
                machine,
                declared,
                plates,
                unplanned: Vec::new(),
            },
            diagnostics,
            Memo::default(),
            memo::Work::default(),
        );
    }
    let mkey = machine_key(&machine);
    // What every plate's plan reads alike, hashed once.
    let shared = {
        let mut k = Key::new("fabrication");
        mkey.hash(&mut k);
        k.f(model.tolerance.angle);
        k.finish()
    };
    // The contacts with a joint on each plate, in contact order (one list
    // for all plates: `touching[start[p]..start[p + 1]]`).
    let with_joint = |i: &usize| joints.joints.get(*i).is_some_and(Option::is_some);
    let mut start = vec![0usize; model.plates.len() + 1];
    for (_, c) in contacts.iter().enumerate().filter(|(i, _)| with_joint(i)) {
        for p in [c.a, c.b] {
            start[p + 1] += 1;
        }
    }
    for p in 0..model.plates.len() {
        start[p + 1] += start[p];
    }
    let mut touching = vec![0usize; start[model.plates.len()]];
    let mut filled = start.clone();
    for (i, c) in contacts.iter().enumerate().filter(|(i, _)| with_joint(i)) {
        for p in [c.a, c.b] {
            touching[filled[p]] = i;
            filled[p] += 1;
        }
    }
    let touching = |p: usize| &touching[start[p]..start[p + 1]];
    // Each plate's name, hashed once.
    let names: Vec<u128> = model
        .plates
        .iter()
        .map(|plate| Key::new("name").s(&plate.name).finish())
        .collect();
    let mut index = Vec::new();
    let keys: Vec<PlateKey> = (0..model.plates.len())
        .filter_map(|p| {
            let contours = joints.contours.get(p)?.as_ref()?;
            let plate = joints.plate_keys.get(p).copied().flatten()?;
            index.push(p);
            let mut k = Key::new("fabrication plate");
            for &i in touching(p) {
                let (a, b) = (names[contacts[i].a], names[contacts[i].b]);
                k.u(i as u64)
                    .u(a as u64)
                    .u((a >> 64) as u64)
                    .u(b as u64)
                    .u((b >> 64) as u64);
            }
            k.u(plate as u64)
                .u((plate >> 64) as u64)
                .u(shared as u64)
                .u((shared >> 64) as u64)
                .u(u64::from(machine.flip.contains(&p)));
            Some(PlateKey {
                plate: p,
                contours: Same(contours.clone()),
                inputs: k.finish(),
            })
        })
        .collect();
    let (planned, next, work) = earlier.map_par(keys, |k| {
        let touching = touching(k.plate);
        Arc::new(plan_plate(&inputs(
            model, contacts, joints, touching, &machine, &mkey, k,
        )))
    });
    let mut plates = vec![None; model.plates.len()];
    let mut unplanned = Vec::new();
    for (p, outcome) in index.into_iter().zip(planned) {
        plates[p] = outcome.plan.clone();
        if !declared {
            // Nobody asked for this machine: the plate is listed in the
            // report without a program, with the reason, and the file
            // stays free of fabrication diagnostics.
            if let Some(why) = &outcome.refusal {
                unplanned.push((p, why.clone()));
            }
            continue;
        }
        for f in &outcome.findings {
            let at = match f.at {
                At::Plate => Locus::Plate(p),
                At::Contact(i) => contact_locus(model, contacts, i).unwrap_or(Locus::Plate(p)),
                At::Machine => Locus::Machine,
            };
            let d = if f.error {
                Diagnostic::error_at(f.code, at, f.message.clone())
            } else {
                Diagnostic::warning_at(f.code, at, f.message.clone())
            };
            diagnostics.push(d.with_note(f.note.clone()));
        }
    }
    (
        Fabrication {
            machine,
            declared,
            plates,
            unplanned,
        },
        diagnostics,
        next,
        work,
    )
}

/// The plans of plates given by their final contours alone (no joint
/// names their cuts, so every hole is an inner loop), each laid on its
/// bottom face: the stage's work without a model, for benchmarks and
/// tools.
pub fn plan_contours(
    contours: &[Arc<PlateContours>],
    machine: &Machine,
    angle_tolerance: f64,
) -> Vec<Arc<Planned>> {
    let mkey = machine_key(machine);
    contours
        .iter()
        .enumerate()
        .map(|(p, c)| {
            Arc::new(plan_plate(&PlateInputs {
                plate: p,
                contours: c.clone(),
                joints: Vec::new(),
                machine: mkey.clone(),
                flipped: false,
                face: c.bottom.clone(),
                angle_tolerance,
            }))
        })
        .collect()
}

/// The inputs of the plan of the plate of `key`, on which the joints of
/// the contacts `touching` are.
fn inputs(
    model: &Model,
    contacts: &[Contact],
    joints: &Joints,
    touching: &[usize],
    machine: &Machine,
    mkey: &MachineKey,
    key: &PlateKey,
) -> PlateInputs {
    let p = key.plate;
    let flipped = machine.flip.contains(&p);
    PlateInputs {
        plate: p,
        contours: key.contours.0.clone(),
        joints: touching
            .iter()
            .filter_map(|&i| {
                let (c, j) = (&contacts[i], joints.joints[i].as_ref()?);
                Some((
                    i,
                    j.joint.kind,
                    j.geometry.clone(),
                    format!("{}-{}", model.plates[c.a].name, model.plates[c.b].name),
                ))
            })
            .collect(),
        machine: mkey.clone(),
        flipped,
        face: model.plates[p]
            .geometry
            .as_ref()
            .map(|g| if flipped { &g.top } else { &g.bottom })
            .cloned()
            .unwrap_or_default(),
        angle_tolerance: model.tolerance.angle,
    }
}

fn machine_key(machine: &Machine) -> MachineKey {
    MachineKey {
        axes: machine.axes,
        tool: Bits(machine.tool),
        stepdown: Bits(machine.stepdown),
        safe_height: Bits(machine.safe_height),
        overcut: Bits(machine.overcut),
        max_tilt: Bits(machine.max_tilt),
        feed: Bits(machine.feed),
        plunge: Bits(machine.plunge),
        notch: Notch::from_name(machine.notch),
        bed: machine.bed.map(|(l, w)| (Bits(l), Bits(w))),
    }
}

/// The `contact` statement of contact `i`, else its type's `joints` entry.
fn contact_locus(model: &Model, contacts: &[Contact], i: usize) -> Option<Locus> {
    let c = contacts.get(i)?;
    model
        .contacts
        .iter()
        .position(|d| (d.a, d.b) == (c.a, c.b) || (d.a, d.b) == (c.b, c.a))
        .map(Locus::Contact)
        .or_else(|| {
            model
                .joint_defaults
                .contains_key(&c.kind)
                .then_some(Locus::JointDefault(c.kind))
        })
}

/// Point → contact whose joint put it into the plate's contours.
/// Which contact owns each point of a plate's contours, by its bits. Only
/// looked up, never iterated, so the hasher is free: a multiply–rotate
/// over the three words instead of SipHash (fabrication hashed hundreds of
/// points per plate).
type Owners = HashMap<[u64; 3], usize, std::hash::BuildHasherDefault<PointHasher>>;

/// The hasher of [`Owners`].
#[derive(Default)]
struct PointHasher(u64);

impl std::hash::Hasher for PointHasher {
    fn finish(&self) -> u64 {
        let x = self.0 ^ (self.0 >> 29);
        x.wrapping_mul(0xBF58_476D_1CE4_E5B9) ^ (x >> 32)
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(w));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(23) ^ v).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }

    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
}

fn bits(p: &Point3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

fn owners(key: &PlateInputs) -> (Owners, Vec<(usize, JointKind, String)>) {
    // Sized once: a plate's joints put hundreds of points into it.
    let points: usize = key
        .joints
        .iter()
        .flat_map(|(_, _, g, _)| &g.edits)
        .filter(|(plate, _)| *plate == key.plate)
        .map(|(_, edit)| match edit {
            ContourEdit::Outline { points, .. } => 2 * points.len(),
            ContourEdit::Hole(h) => h.top.len() + h.bottom.len(),
            ContourEdit::Pocket(s) => s.vertices.len(),
        })
        .sum();
    let mut out = Owners::with_capacity_and_hasher(points, Default::default());
    let mut named = Vec::with_capacity(key.joints.len());
    for (i, kind, g, names) in &key.joints {
        named.push((*i, *kind, names.clone()));
        for (plate, edit) in &g.edits {
            if *plate != key.plate {
                continue;
            }
            match edit {
                ContourEdit::Outline { points, .. } => {
                    for (t, b) in points {
                        out.insert(bits(t), *i);
                        out.insert(bits(b), *i);
                    }
                }
                ContourEdit::Hole(h) => {
                    for q in h.top.iter().chain(&h.bottom) {
                        out.insert(bits(q), *i);
                    }
                }
                ContourEdit::Pocket(s) => {
                    for q in &s.vertices {
                        out.insert(bits(q), *i);
                    }
                }
            }
        }
    }
    (out, named)
}

/// A loop of the plate in set-up coordinates, with its model points.
struct SetupLoop {
    ring: toolpath::Ring,
    /// The contact that owns each vertex, if a joint's.
    owner: Vec<Option<usize>>,
    /// Whether each vertex of the upper face is off its plane (a chamfer).
    off: Vec<bool>,
    /// Whether the loop was reversed to put the tool on its right.
    reversed: bool,
}

struct Planner<'a> {
    key: &'a PlateInputs,
    setup: Setup,
    thickness: f64,
    r: f64,
    owners: Owners,
    joints: Vec<(usize, JointKind, String)>,
    findings: Vec<Finding>,
}

impl Planner<'_> {
    fn refuse(&mut self, code: Code, at: At, message: String, note: &str) {
        if !self.findings.iter().any(|f| f.code == code && f.at == at) {
            self.findings.push(Finding {
                code,
                error: true,
                at,
                message,
                note: note.into(),
            });
        }
    }

    fn owner_of(&self, p: &Point3) -> Option<usize> {
        self.owners.get(&bits(p)).copied()
    }

    fn joint(&self, contact: usize) -> Option<&(usize, JointKind, String)> {
        self.joints.iter().find(|j| j.0 == contact)
    }

    /// Whether the cut of contact `owner` belongs to a dowel joint.
    fn is_dowel(&self, owner: Option<usize>) -> bool {
        owner
            .and_then(|o| self.joint(o))
            .is_some_and(|j| j.1 == JointKind::Dowel)
    }

    fn at(&self, owner: Option<usize>) -> At {
        owner.map_or(At::Plate, At::Contact)
    }

    /// A loop `low`/`high` (table face / other face) in set-up coordinates,
    /// tool on the right; `outer` for the outline. Upper points off their
    /// face's plane (chamfers) are carried along their ruled line to it.
    fn setup_loop(
        &self,
        low: &[Point3],
        high: &[Point3],
        outer: bool,
        plane: &crate::geometry::Plane,
        flat: f64,
    ) -> SetupLoop {
        let s = &self.setup;
        let mut lo: Vec<Point3> = low.iter().map(|p| s.to_setup(p)).collect();
        let mut hi: Vec<Point3> = Vec::with_capacity(high.len());
        let mut off = Vec::with_capacity(high.len());
        let mut owner: Vec<Option<usize>> = Vec::with_capacity(high.len());
        for (k, h) in high.iter().enumerate() {
            let q = s.to_setup(h);
            let is_off = plane.signed_distance(h).abs() > 1e-6 + 2.0 * flat;
            off.push(is_off);
            owner.push(self.owner_of(h).or_else(|| self.owner_of(&low[k])));
            let q = if is_off && (q.z - lo[k].z).abs() > 1e-9 {
                lo[k] + (q - lo[k]) * ((self.thickness - lo[k].z) / (q.z - lo[k].z))
            } else {
                q
            };
            hi.push(q);
        }
        let area = toolpath::signed_area(&lo);
        let reversed = (area > 0.0) != outer;
        if reversed {
            lo.reverse();
            hi.reverse();
            off.reverse();
            owner.reverse();
        }
        SetupLoop {
            ring: toolpath::Ring { low: lo, high: hi },
            owner,
            off,
            reversed,
        }
    }

    fn name(&self, owner: Option<usize>, fallback: &str) -> String {
        owner.and_then(|c| self.joint(c)).map_or_else(
            || fallback.to_string(),
            |(_, kind, names)| format!("{} {names}", kind.as_str()),
        )
    }

    /// Checks a loop (gaps, leaning sides, tilts) and cuts it.
    fn loop_cut(&mut self, l: &SetupLoop, kind: CutKind, fallback: &str) -> Option<Cut> {
        let m = &self.key.machine;
        let n = l.ring.low.len();
        // Gaps narrower than the tool, at either face.
        for pts in [&l.ring.low, &l.ring.high] {
            if let Some((w, i, j)) = toolpath::narrowest_gap(pts, 2.0 * self.r) {
                let owner = l.owner[i].or(l.owner[j]);
                let what = self.name(owner, fallback);
                self.refuse(
                    code::NARROWER_THAN_TOOL,
                    self.at(owner),
                    format!(
                        "`{what}`: a gap {w:.1} mm wide is narrower than the tool (⌀ {:.1} mm)",
                        2.0 * self.r
                    ),
                    "use a smaller `tool` in the `machine` statement, or widen the joint's gaps",
                );
            }
        }
        let tol = self.key.angle_tolerance;
        let five = m.axes == 5;
        let mut refused = false;
        for k in 0..n {
            let next = (k + 1) % n;
            if l.off[k] || l.off[next] {
                continue;
            }
            let lean = toolpath::side_lean(&l.ring, k, next);
            if !five && lean > tol {
                let owner = l.owner[k].or(l.owner[next]);
                let side = if l.reversed { n - 1 - k } else { k };
                self.refuse(
                    code::SIDE_LEANS_3_AXIS,
                    self.at(owner),
                    format!(
                        "side {side} of `{}` leans {:.1}° from vertical; a 3-axis machine cannot cut it",
                        self.name(owner, fallback),
                        lean.to_degrees()
                    ),
                    "set `axes: 5` in the `machine` statement",
                );
                refused = true;
            }
        }
        let notch = m.notch;
        let (stations, notches) = if five {
            toolpath::loop_5axis(&l.ring, self.r, notch, tol)
        } else {
            let low: Vec<Point3> = l
                .ring
                .low
                .iter()
                .map(|p| Point3::new(p.x, p.y, 0.0))
                .collect();
            toolpath::loop_3axis(&low, self.r, self.thickness, notch, tol)
        };
        if five {
            for s in &stations {
                let axis = (s.high - s.low).normalize();
                let tilt = axis.z.clamp(-1.0, 1.0).acos();
                if tilt > m.max_tilt.0 + 1e-9 {
                    self.refuse(
                        code::TILT_BEYOND_MAX,
                        At::Plate,
                        format!(
                            "`{}` needs the tool tilted {:.1}°, beyond `max_tilt` ({:.1}°)",
                            self.name(None, fallback),
                            tilt.to_degrees(),
                            m.max_tilt.0.to_degrees()
                        ),
                        "raise `max_tilt` in the `machine` statement if the head allows it, or change the joint's angle",
                    );
                    refused = true;
                    break;
                }
            }
        }
        if notch == Notch::None {
            let corners = toolpath::inside_corners(&l.ring.low, tol);
            if let Some(owner) = corners.iter().find_map(|c| l.owner[c.vertex]) {
                self.findings.push(Finding {
                    code: code::CORNERS_LEFT_ROUND,
                    error: false,
                    at: At::Contact(owner),
                    message: format!(
                        "`notch: none` leaves the inside corners of `{}` round, {:.1} mm in radius: a sharp mating part will not fit",
                        self.name(Some(owner), fallback),
                        self.r
                    ),
                    note: "use `notch: dogbone` or `notch: tbone` in the `machine` statement".into(),
                });
            }
        }
        if refused {
            return None;
        }
        let levels = toolpath::levels(self.thickness, -m.overcut.0, m.stepdown.0);
        let safe = self.thickness + m.safe_height.0;
        let moves = toolpath::loop_moves(&stations, &levels, safe);
        let z = *levels.last().unwrap_or(&0.0);
        let last_pass = stations.iter().map(|s| s.at(z).tip).collect();
        let owner = if kind == CutKind::Contour {
            None
        } else {
            l.owner.iter().find_map(|o| *o)
        };
        Some(Cut {
            name: self.name(owner, fallback),
            kind,
            moves,
            passes: levels.len(),
            notches,
            last_pass,
        })
    }

    /// A dowel hole along its axis, from the upper face down to `depth`
    /// (`None`: through, to the overcut).
    fn dowel_cut(
        &mut self,
        upper: &[Point3],
        lower: &[Point3],
        owner: Option<usize>,
        through: bool,
    ) -> Option<Cut> {
        let m = &self.key.machine;
        let c = |ps: &[Point3]| {
            let s = ps.iter().fold(Vector3::zeros(), |a, p| a + p.coords);
            Point3::from(s / ps.len().max(1) as f64)
        };
        let (cu, cl) = (c(upper), c(lower));
        let axis = (cu - cl).try_normalize(1e-12)?;
        let radius = upper
            .iter()
            .map(|p| {
                let d = p - cu;
                (d - axis * d.dot(&axis)).norm()
            })
            .sum::<f64>()
            / upper.len().max(1) as f64;
        let name = self.name(owner, "dowel hole");
        if radius < self.r - 1e-6 {
            self.refuse(
                code::NARROWER_THAN_TOOL,
                self.at(owner),
                format!(
                    "`{name}`: a hole ⌀ {:.1} mm is narrower than the tool (⌀ {:.1} mm)",
                    2.0 * radius,
                    2.0 * self.r
                ),
                "use a smaller `tool` in the `machine` statement, or a larger dowel `radius`",
            );
            return None;
        }
        let tilt = axis.z.clamp(-1.0, 1.0).acos();
        if m.axes == 3 && tilt > self.key.angle_tolerance {
            self.refuse(
                code::SIDE_LEANS_3_AXIS,
                self.at(owner),
                format!(
                    "`{name}`: the hole leans {:.1}° from vertical; a 3-axis machine cannot drill it",
                    tilt.to_degrees()
                ),
                "set `axes: 5` in the `machine` statement, or give the dowels no `angle`",
            );
            return None;
        }
        if tilt > m.max_tilt.0 + 1e-9 {
            self.refuse(
                code::TILT_BEYOND_MAX,
                self.at(owner),
                format!(
                    "`{name}` needs the tool tilted {:.1}°, beyond `max_tilt` ({:.1}°)",
                    tilt.to_degrees(),
                    m.max_tilt.0.to_degrees()
                ),
                "raise `max_tilt` in the `machine` statement if the head allows it, or reduce the dowels' `angle`",
            );
            return None;
        }
        let on = |z: f64| cl + axis * ((z - cl.z) / axis.z);
        let entry = on(self.thickness);
        let exit = if through { on(-m.overcut.0) } else { cl };
        let rho = (radius - self.r).max(0.0);
        let safe = self.thickness + m.safe_height.0;
        let moves = toolpath::helix(
            entry,
            exit,
            if rho < 0.01 { 0.0 } else { rho },
            m.stepdown.0,
            safe,
        );
        let passes = ((entry - exit).norm() / m.stepdown.0 - 1e-9)
            .ceil()
            .max(1.0) as usize;
        Some(Cut {
            name,
            kind: CutKind::Hole,
            moves,
            passes,
            notches: 0,
            last_pass: Vec::new(),
        })
    }
}

/// One plate's plan (or refusals) from its inputs.
pub fn plan_plate(key: &PlateInputs) -> Planned {
    let (plan, findings) = plan_or_refuse(key);
    let refusal = findings
        .iter()
        .find(|f| f.error)
        .map(|f| Arc::from(format!("{}: {}", f.code, f.message)));
    Planned {
        plan,
        findings,
        refusal,
    }
}

/// The plan when nothing was refused, and the findings.
fn plan_or_refuse(key: &PlateInputs) -> (Option<Arc<PlatePlan>>, Vec<Finding>) {
    let c = &*key.contours;
    let Some(setup) = Setup::of(c, &key.face, key.flipped) else {
        return (None, Vec::new());
    };
    let (owners, joints) = owners(key);
    let mut all: Vec<Point3> = setup::all_points(c).map(|p| setup.to_setup(p)).collect();
    all.retain(|p| p.z.is_finite());
    let max = |f: fn(&Point3) -> f64| all.iter().map(f).fold(0.0, f64::max);
    let stock = [max(|p| p.x), max(|p| p.y), max(|p| p.z)];
    let thickness = stock[2];
    let mut pl = Planner {
        key,
        setup,
        thickness,
        r: key.machine.tool.0 / 2.0,
        owners,
        joints,
        findings: Vec::new(),
    };
    pl.check_bed(&stock);
    let faces = Faces::of(c, key.flipped);
    let mut cuts = Vec::new();
    pl.holes(&mut cuts);
    pl.pockets(&mut cuts);
    // 3. Surfaces: chamfers and guiding slopes on the upper face.
    let outline = pl.setup_loop(
        faces.low_outline,
        faces.high_outline,
        true,
        faces.high_plane,
        faces.high_flat,
    );
    pl.surfaces(&faces, &mut cuts);
    // 4. The outer contour, last.
    if let Some(cut) = pl.loop_cut(&outline, CutKind::Contour, "contour") {
        cuts.push(cut);
    }
    if pl.findings.iter().any(|f| f.error) {
        return (None, pl.findings);
    }
    let notches = cuts.iter().map(|c| c.notches).sum();
    let passes = cuts.iter().map(|c| c.passes).sum();
    let (length_mm, time_s) = totals(&cuts, key.machine.feed.0, key.machine.plunge.0);
    let dowel_holes: Vec<bool> = c
        .holes
        .iter()
        .map(|h| pl.is_dowel(h.top.iter().find_map(|p| pl.owner_of(p))))
        .collect();
    let dowel_pockets: Vec<bool> = c
        .pockets
        .iter()
        .map(|s| pl.is_dowel(s.vertices.iter().find_map(|p| pl.owner_of(p))))
        .collect();
    let notched = (notches > 0).then(|| {
        Arc::new(notched_contours(
            c,
            &pl.setup,
            pl.r,
            key,
            (&dowel_holes, &dowel_pockets),
        ))
    });
    (
        Some(Arc::new(PlatePlan {
            setup: pl.setup,
            stock,
            cuts,
            passes,
            notches,
            length_mm,
            time_s,
            notched,
        })),
        pl.findings,
    )
}

/// The plate's two faces as set up: the one on the table (low) and the
/// one the tool works from (high), with their outlines and flatness.
struct Faces<'a> {
    low_outline: &'a [Point3],
    high_outline: &'a [Point3],
    high_plane: &'a Plane,
    high_flat: f64,
    low_plane: &'a Plane,
    low_flat: f64,
}

impl<'a> Faces<'a> {
    fn of(c: &'a PlateContours, flipped: bool) -> Faces<'a> {
        let (low_outline, high_outline, high_plane, high_flat, low_plane, low_flat) = if flipped {
            (
                &c.top,
                &c.bottom,
                &c.bottom_plane,
                c.flatness.1,
                &c.top_plane,
                c.flatness.0,
            )
        } else {
            (
                &c.bottom,
                &c.top,
                &c.top_plane,
                c.flatness.0,
                &c.bottom_plane,
                c.flatness.1,
            )
        };
        Faces {
            low_outline,
            high_outline,
            high_plane,
            high_flat,
            low_plane,
            low_flat,
        }
    }
}

impl Planner<'_> {
    /// Refuses a plate whose stock is larger than the machine's bed.
    fn check_bed(&mut self, stock: &[f64; 3]) {
        let key = self.key;
        if let Some((l, w)) = key.machine.bed {
            let (l, w) = (l.0, w.0);
            let fits = (stock[0] <= l + 1e-6 && stock[1] <= w + 1e-6)
                || (stock[0] <= w + 1e-6 && stock[1] <= l + 1e-6);
            if !fits {
                self.refuse(
                    code::LARGER_THAN_BED,
                    At::Plate,
                    format!(
                        "the plate's stock is {:.1} x {:.1} mm, larger than the machine's bed ({l:.1} x {w:.1} mm)",
                        stock[0], stock[1]
                    ),
                    "use a machine with a larger `bed`, or split the plate",
                );
            }
        }
    }

    /// Steps 1 and 2 of the cut order: the inner loops, then the dowel
    /// holes (set aside while the loops are cut), into `cuts`.
    fn holes(&mut self, cuts: &mut Vec<Cut>) {
        let (key, c) = (self.key, &*self.key.contours);
        let faces = Faces::of(c, key.flipped);
        let (high_plane, high_flat) = (faces.high_plane, faces.high_flat);
        let hole_faces = |h: &HoleLoops| {
            if key.flipped {
                (h.top.clone(), h.bottom.clone())
            } else {
                (h.bottom.clone(), h.top.clone())
            }
        };
        let mut holes = Vec::new();
        // 1. Inner loops; dowel holes are set aside for 2.
        for (k, h) in c.holes.iter().enumerate() {
            let (low, high) = hole_faces(h);
            let owner = high.iter().chain(&low).find_map(|p| self.owner_of(p));
            let dowel = self.is_dowel(owner);
            if dowel {
                holes.push((high.clone(), low.clone(), owner, true));
                continue;
            }
            let l = self.setup_loop(&low, &high, false, high_plane, high_flat);
            if let Some(cut) = self.loop_cut(&l, CutKind::InnerLoop, &format!("hole {}", k + 1)) {
                cuts.push(cut);
            }
        }
        // 2. Dowel holes and blind pockets.
        for (high, low, owner, through) in holes {
            let (u, l) = (
                high.iter()
                    .map(|p| self.setup.to_setup(p))
                    .collect::<Vec<_>>(),
                low.iter()
                    .map(|p| self.setup.to_setup(p))
                    .collect::<Vec<_>>(),
            );
            if let Some(cut) = self.dowel_cut(&u, &l, owner, through) {
                cuts.push(cut);
            }
        }
    }

    /// The rest of step 2: blind pockets (stub mortises, and dowels' blind
    /// holes), into `cuts`; refused where a pocket opens only on the face
    /// on the table or is narrower than the tool.
    fn pockets(&mut self, cuts: &mut Vec<Cut>) {
        let (key, c, thickness) = (self.key, &*self.key.contours, self.thickness);
        for (k, s) in c.pockets.iter().enumerate() {
            let n = s.vertices.len() / 2;
            let owner = s.vertices.iter().find_map(|p| self.owner_of(p));
            let a: Vec<Point3> = s.vertices[..n]
                .iter()
                .map(|p| self.setup.to_setup(p))
                .collect();
            let b: Vec<Point3> = s.vertices[n..]
                .iter()
                .map(|p| self.setup.to_setup(p))
                .collect();
            let at_face = |ps: &[Point3], z: f64| ps.iter().any(|p| (p.z - z).abs() < 0.5);
            let (mouth, floor) = if at_face(&a, thickness) {
                (a, b)
            } else if at_face(&b, thickness) {
                (b, a)
            } else {
                let what = self.name(owner, &format!("pocket {}", k + 1));
                self.refuse(
                    code::OPENS_ON_TABLE_FACE,
                    self.at(owner),
                    format!(
                        "`{what}` opens only on the face on the table; it cannot be cut in this set-up"
                    ),
                    "lay the plate the other face down: add it to `flip: [...]` in the `machine` statement",
                );
                continue;
            };
            let dowel = self.is_dowel(owner);
            if dowel {
                if let Some(cut) = self.dowel_cut(&mouth, &floor, owner, false) {
                    cuts.push(cut);
                }
                continue;
            }
            // A blind pocket (a stub mortise): the loop at the mouth, down to
            // the floor, then its floor cleared by a snake.
            let depth = floor.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
            let mut mouth = mouth;
            if toolpath::signed_area(&mouth) > 0.0 {
                mouth.reverse();
            }
            let name = self.name(owner, &format!("pocket {}", k + 1));
            if let Some((w, _, _)) = toolpath::narrowest_gap(&mouth, 2.0 * self.r) {
                self.refuse(
                    code::NARROWER_THAN_TOOL,
                    self.at(owner),
                    format!(
                        "`{name}`: a pocket {w:.1} mm wide is narrower than the tool (⌀ {:.1} mm)",
                        2.0 * self.r
                    ),
                    "use a smaller `tool` in the `machine` statement, or widen the joint",
                );
                continue;
            }
            let flat: Vec<Point3> = mouth.iter().map(|p| Point3::new(p.x, p.y, 0.0)).collect();
            let (stations, notches) =
                toolpath::loop_3axis(&flat, self.r, 1.0, key.machine.notch, key.angle_tolerance);
            let m = &key.machine;
            let levels = toolpath::levels(thickness, depth, m.stepdown.0);
            let safe = thickness + m.safe_height.0;
            let mut moves = toolpath::loop_moves(&stations, &levels, safe);
            let inner: Vec<Point3> = stations
                .iter()
                .map(|s| Point3::new(s.low.x, s.low.y, depth))
                .collect();
            moves.extend(toolpath::snake(&inner, Vector3::x(), self.r, safe, |p| {
                Pose {
                    tip: p,
                    axis: Vector3::z(),
                }
            }));
            cuts.push(Cut {
                name,
                kind: CutKind::Hole,
                moves,
                passes: levels.len(),
                notches,
                last_pass: stations
                    .iter()
                    .map(|s| Point3::new(s.low.x, s.low.y, depth))
                    .collect(),
            });
        }
    }

    /// Step 3: the surfaces, chamfers and guiding slopes on the upper face,
    /// each snaked; refused where one lies on the face on the table or
    /// needs a tilt beyond the head's.
    fn surfaces(&mut self, faces: &Faces, cuts: &mut Vec<Cut>) {
        let (key, thickness) = (self.key, self.thickness);
        let Faces {
            low_outline,
            high_outline,
            high_plane,
            high_flat,
            low_plane,
            low_flat,
        } = *faces;
        let n = high_outline.len();
        let low_off = low_outline
            .iter()
            .position(|p| low_plane.signed_distance(p).abs() > 1e-6 + 2.0 * low_flat);
        if let Some(i) = low_off {
            let owner = self.owner_of(&low_outline[i]);
            let what = self.name(owner, "a chamfer");
            self.refuse(
                code::OPENS_ON_TABLE_FACE,
                self.at(owner),
                format!(
                    "`{what}` has a surface on the face on the table; it cannot be cut in this set-up"
                ),
                "lay the plate the other face down: add it to `flip: [...]` in the `machine` statement",
            );
        }
        let upper: Vec<Point3> = high_outline
            .iter()
            .map(|p| self.setup.to_setup(p))
            .collect();
        let off: Vec<bool> = high_outline
            .iter()
            .map(|p| high_plane.signed_distance(p).abs() > 1e-6 + 2.0 * high_flat)
            .collect();
        let mut i = 0;
        while n > 0 && i < n {
            if !off[i] || off[(i + n - 1) % n] && i != 0 {
                i += 1;
                continue;
            }
            // A run of off-plane points from i, with its on-plane neighbours.
            let start = (i + n - 1) % n;
            let mut face = vec![upper[start]];
            let mut j = i;
            while off[j % n] && face.len() <= n {
                face.push(upper[j % n]);
                j += 1;
            }
            face.push(upper[j % n]);
            let owner = self.owner_of(&high_outline[i]);
            let mut normal = toolpath::newell(&face);
            if normal.z < 0.0 {
                normal = -normal;
            }
            let tilt = normal.z.clamp(-1.0, 1.0).acos();
            let m = &key.machine;
            let name = self.name(owner, "chamfer");
            let five = m.axes == 5;
            if five && tilt > m.max_tilt.0 + 1e-9 {
                self.refuse(
                    code::TILT_BEYOND_MAX,
                    self.at(owner),
                    format!(
                        "`{name}`: surfacing needs the tool tilted {:.1}°, beyond `max_tilt` ({:.1}°)",
                        tilt.to_degrees(),
                        m.max_tilt.0.to_degrees()
                    ),
                    "raise `max_tilt` in the `machine` statement if the head allows it",
                );
            } else {
                let r = self.r;
                let along = face[face.len() - 1] - face[0];
                let safe = thickness + m.safe_height.0;
                let moves = toolpath::snake(&face, along, r, safe, |p| {
                    if five {
                        Pose {
                            tip: p,
                            axis: normal,
                        }
                    } else {
                        // A flat end vertical over a slope: lifted so that its
                        // uphill edge does not dig in.
                        Pose {
                            tip: p + Vector3::z() * (r * tilt.tan()),
                            axis: Vector3::z(),
                        }
                    }
                });
                cuts.push(Cut {
                    name,
                    kind: CutKind::Surface,
                    moves,
                    passes: 1,
                    notches: 0,
                    last_pass: Vec::new(),
                });
            }
            i = j;
            if j >= n {
                break;
            }
        }
    }
}

/// Tool-tip path length and time of `cuts`, from the last pose of one
/// move to the next (the first move from the first pose).
pub fn totals(cuts: &[Cut], feed: f64, plunge: f64) -> (f64, f64) {
    let mut length = 0.0;
    let mut minutes = 0.0;
    let mut at: Option<Point3> = None;
    for m in cuts.iter().flat_map(|c| &c.moves) {
        let to = m.pose().tip;
        if let Some(from) = at {
            let d = (to - from).norm();
            length += d;
            minutes += d / match m {
                Move::Rapid(_) => RAPID_MM_PER_MIN,
                Move::Plunge(_) => plunge,
                Move::Feed(_) => feed,
            };
        }
        at = Some(to);
    }
    (length, minutes * 60.0)
}

/// The plate's contours with the notches the tool cuts at the inside
/// corners of its outline, through holes and blind pockets (model
/// coordinates): each corner replaced by the arc of the tool's circle about
/// the notch centre, on both faces of the plate or both loops of the
/// pocket. Dowel holes and dowel pockets (the `dowels` flags) are round
/// and keep their shape.
fn notched_contours(
    c: &PlateContours,
    setup: &Setup,
    r: f64,
    key: &PlateInputs,
    dowels: (&[bool], &[bool]),
) -> PlateContours {
    let (dowel_holes, dowel_pockets) = dowels;
    let notch = key.machine.notch;
    let tol = key.angle_tolerance;
    let back = |p: &Point3| setup.origin + setup.x * p.x + setup.y * p.y + setup.z * p.z;
    // Notch one matched loop pair; `outer` puts the tool outside.
    let notch_pair =
        |top: &[Point3], bottom: &[Point3], outer: bool| -> (Vec<Point3>, Vec<Point3>) {
            let t: Vec<Point3> = top.iter().map(|p| setup.to_setup(p)).collect();
            let b: Vec<Point3> = bottom.iter().map(|p| setup.to_setup(p)).collect();
            // The tool is on the right of a loop running clockwise about z for
            // holes and counter-clockwise for the outline.
            let reversed = (toolpath::signed_area(&b) > 0.0) != outer;
            let order: Vec<usize> = if reversed {
                (0..b.len()).rev().collect()
            } else {
                (0..b.len()).collect()
            };
            let tb: Vec<Point3> = order.iter().map(|&i| t[i]).collect();
            let bb: Vec<Point3> = order.iter().map(|&i| b[i]).collect();
            let corners = toolpath::inside_corners(&bb, tol);
            let mut nt = Vec::with_capacity(bb.len());
            let mut nb = Vec::with_capacity(bb.len());
            for i in 0..bb.len() {
                let hit = corners.iter().any(|c| c.vertex == i);
                let arcs = hit
                    .then(|| toolpath::neighbours(&bb, i))
                    .flatten()
                    .and_then(|(p, q)| {
                        let arc = |l: &[Point3]| {
                            let centre = toolpath::notch_centre(&l[p], &l[i], &l[q], r, notch)?;
                            Some(toolpath::notch_outline(
                                &l[p],
                                &l[i],
                                &l[q],
                                &centre,
                                r,
                                NOTCH_CHORDS,
                            ))
                        };
                        Some((arc(&tb)?, arc(&bb)?))
                    });
                match arcs {
                    Some((at, ab)) => {
                        nt.extend(at.iter().map(&back));
                        nb.extend(ab.iter().map(&back));
                    }
                    None => {
                        nt.push(back(&tb[i]));
                        nb.push(back(&bb[i]));
                    }
                }
            }
            if reversed {
                nt.reverse();
                nb.reverse();
            }
            (nt, nb)
        };
    let mut out = c.clone();
    let (top, bottom) = notch_pair(&c.top, &c.bottom, true);
    out.top = top;
    out.bottom = bottom;
    for (h, _) in out.holes.iter_mut().zip(dowel_holes).filter(|(_, d)| !**d) {
        let (t, b) = notch_pair(&h.top, &h.bottom, false);
        h.top = t;
        h.bottom = b;
    }
    // A blind pocket is the prism ruled between its mouth and its floor
    // (`Solid::ruled`: the first half of its vertices one loop, the second
    // the other); the tool is inside it, as in a hole.
    for (s, _) in out
        .pockets
        .iter_mut()
        .zip(dowel_pockets)
        .filter(|(_, d)| !**d)
    {
        let n = s.vertices.len() / 2;
        if n < 3 || s.vertices.len() != 2 * n || s.faces.len() != n + 2 {
            continue;
        }
        let (t, b) = notch_pair(&s.vertices[..n], &s.vertices[n..], false);
        if t.len() != n {
            *s = Solid::ruled(&t, &b);
        }
    }
    out
}

#[cfg(test)]
mod tests;
