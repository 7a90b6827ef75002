//! The joints stage (paper section 5.1): for every contact closed by an
//! assembly step, the parametric joint of its type, shaped by the step's
//! insertion vector, as the paper's three lists of solids (Fig. 16) and as
//! edits of the two plates' contours.
//!
//! Each joint lives in its own module and is a pure function of a
//! [`JointContext`]; a joint that cannot be built as asked is a
//! [`JointError`], reported at the statement that asked for it, never a
//! silently clipped joint.

pub mod adapt;
pub mod construct;
pub mod contours;
pub mod crossings;
mod rebuild;
pub mod solid;
#[cfg(test)]
pub mod testkit;

mod dovetail;
mod dowel;
mod finger;
mod halflap;
mod tenon;

use std::collections::HashMap;
use std::hash::Hash;
use std::sync::Arc;

use crate::assembly::Assembly;
use crate::diagnostics::{Code, Diagnostic, code};
use crate::geometry::{Frame, Point3, Vector3};
use crate::memo::{Fingerprint, KeyMap, Table, Work};
use crate::model::params::{Checked, ParamValue};
use crate::model::plate::HoleLoops;
use crate::model::settings::Tolerance;
use crate::model::{
    ArgOwner, ContactAction, ContactType, Joint, JointKind, Locus, Model, PlateGeometry, PlateId,
};
use crate::topology::{Contact, ContactGeometry};

pub use contours::{ContourEdit, Overlap, PlateContours, PlateEdit};
pub use rebuild::rebuild;
pub use solid::Solid;

/// Everything one joint is built from.
#[derive(Clone, Copy, Debug)]
pub struct JointContext<'a> {
    /// The contact's index (into the contacts).
    pub index: usize,
    /// The contact.
    pub contact: &'a Contact,
    /// The joint and its arguments (a contact's own over its `joints`
    /// default, see [`resolve`]).
    pub joint: &'a Joint,
    /// Plate `contact.a`.
    pub a: &'a PlateGeometry,
    /// Plate `contact.b`.
    pub b: &'a PlateGeometry,
    /// The plate of the contact that belongs to the moving element.
    pub moving: PlateId,
    /// The step's insertion vector: the unit direction in which the moving
    /// element travels into place.
    pub insertion: Vector3,
    /// The contact's first plate as written (`contact(A, B)`: `A`; without
    /// a statement, `contact.a`): the half-lap's `depth` is cut into it.
    pub first: PlateId,
    /// The model's tolerances.
    pub tolerance: &'a Tolerance,
}

impl<'a> JointContext<'a> {
    /// The geometry of plate `p` (one of the contact's two).
    pub fn geometry(&self, p: PlateId) -> &'a PlateGeometry {
        if p == self.contact.a { self.a } else { self.b }
    }

    /// The contact's other plate.
    pub fn other(&self, p: PlateId) -> PlateId {
        if p == self.contact.a {
            self.contact.b
        } else {
            self.contact.a
        }
    }

    /// The unit direction in which plate `p` travels relative to the other
    /// plate of the contact as the step closes it.
    pub fn travel(&self, p: PlateId) -> Vector3 {
        if p == self.moving {
            self.insertion
        } else {
            -self.insertion
        }
    }

    /// Whether the parameter was written.
    pub fn given(&self, name: &str) -> bool {
        self.joint.args.number(name).is_some()
    }
}

/// The geometry of one joint (paper section 5.1, Fig. 16).
#[derive(Clone, Debug, PartialEq)]
pub struct JointGeometry {
    /// Which joint.
    pub kind: JointKind,
    /// Solids added to a plate (tenons, fingers, tails), with the plate.
    pub add: Vec<(PlateId, Solid)>,
    /// Solids subtracted from a plate (mortises, notches, holes, slots).
    pub subtract: Vec<(PlateId, Solid)>,
    /// Independent solids (dowels).
    pub independent: Vec<Solid>,
    /// The contour edits of the two plates.
    pub edits: Vec<(PlateId, ContourEdit)>,
}

impl JointGeometry {
    /// An empty geometry of `kind`, to be filled by a joint.
    pub fn new(kind: JointKind) -> JointGeometry {
        JointGeometry {
            kind,
            add: Vec::new(),
            subtract: Vec::new(),
            independent: Vec::new(),
            edits: Vec::new(),
        }
    }

    /// Its edits of plate `p`, as the edits of contact `index`.
    pub(crate) fn edits_on(&self, index: usize, p: PlateId) -> Vec<PlateEdit> {
        self.edits
            .iter()
            .filter(|(q, _)| *q == p)
            .map(|(plate, edit)| PlateEdit {
                plate: *plate,
                contact: index,
                edit: edit.clone(),
            })
            .collect()
    }
}

/// Why a joint cannot be built as asked.
#[derive(Clone, Debug, PartialEq)]
pub struct JointError {
    /// A P06xx code.
    pub code: Code,
    /// What is wrong, with the measured values ("too large by 38%").
    pub message: String,
    /// The parameter at fault, if one is: the diagnostic points at its
    /// argument when it was written.
    pub parameter: Option<&'static str>,
    /// How to fix it.
    pub notes: Vec<String>,
}

impl JointError {
    /// An error with `code` and `message`.
    pub fn new(code: Code, message: impl Into<String>) -> JointError {
        JointError {
            code,
            message: message.into(),
            parameter: None,
            notes: Vec::new(),
        }
    }

    /// Blames `parameter`.
    pub fn at(mut self, parameter: &'static str) -> JointError {
        self.parameter = Some(parameter);
        self
    }

    /// Adds a way out.
    pub fn note(mut self, note: impl Into<String>) -> JointError {
        self.notes.push(note.into());
        self
    }
}

/// Builds the joint of one contact.
pub fn generate(ctx: &JointContext) -> Result<JointGeometry, JointError> {
    match ctx.joint.kind {
        JointKind::Dowel => dowel::generate(ctx),
        JointKind::Tenon => tenon::generate(ctx),
        JointKind::Dovetail => dovetail::generate(ctx),
        JointKind::Finger => finger::generate(ctx),
        JointKind::Halflap => halflap::generate(ctx),
    }
}

/// A contact's joint as built.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltJoint {
    /// The joint with its resolved arguments (one per `joints` default,
    /// shared by the contacts it applies to); it holds no span, so it
    /// does not move with its text.
    pub joint: Arc<Joint>,
    /// Its geometry (shared with the solve it was first built in, when an
    /// edit left its inputs unchanged).
    pub geometry: Arc<JointGeometry>,
    /// How the default joint was adapted to fit, when it was (see
    /// [`adapt`]).
    pub adapted: Option<Arc<Adapted>>,
}

/// A default joint that did not fit its contact, and what it became.
#[derive(Clone, Debug, PartialEq)]
pub struct Adapted {
    /// What changed: "count 2 → 1, width 50 mm → 40 mm".
    pub changed: String,
    /// The joint as the designer would write it: `finger(count: 1, width: 40mm)`.
    pub written: String,
    /// Why the default did not fit.
    pub because: String,
}

/// The result of the joints stage: a pure function of the model, the
/// contacts and the steps (no cache inside; the engine keeps a [`Memo`]
/// beside it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Joints {
    /// For each contact: its joint, when the contact is closed by a solved
    /// step and the joint could be built.
    pub joints: Vec<Option<BuiltJoint>>,
    /// For each plate: its final contours; `None` when two of its joints
    /// overlap (an error says which) or it has no geometry.
    pub contours: Vec<Option<Arc<PlateContours>>>,
    /// For each plate with a geometry: the fingerprint of what its
    /// contours are built from, its geometry and every joint that edits it
    /// (the key of its contours query, and of its solid's).
    pub plate_keys: Vec<Option<u128>>,
    /// Whether any joint or contour failed (then its diagnostic depends on
    /// the text's spans, and the result cannot be reused whole).
    pub(crate) failed: bool,
}

/// The joints stage's queries, by the fingerprints of their inputs: what
/// one solve computed, for the next to take again (kept by the engine;
/// the plain pipeline starts from an empty one).
#[derive(Clone, Debug, Default)]
pub struct Memo {
    /// Each joint's outcome under [`joint_key`].
    joints: Table<Result<Arc<JointGeometry>, JointError>>,
    /// Each plate's contours under its key ([`Joints::plate_keys`]).
    contours: Table<Result<Arc<PlateContours>, Overlap>>,
    /// The fit checks that passed, under the fingerprint of what they read.
    fits: Table<()>,
    /// What the solve placed, in build order: what [`rebuild`] starts from.
    placed: rebuild::Placed,
}

impl Memo {
    /// How many results are kept (joints, contours, fit checks).
    pub fn len(&self) -> (usize, usize, usize) {
        (self.joints.len(), self.contours.len(), self.fits.len())
    }

    /// How many joints the solve that made this memo placed.
    pub fn placed(&self) -> usize {
        self.placed.placed()
    }
}

/// Where a contact's joint comes from, for diagnostics.
#[derive(Clone, Copy, Debug)]
struct Origin {
    /// The `contact` statement or `joints` entry that applies, or the step.
    at: Locus,
    /// Whether `at` is a statement that names the joint.
    written: bool,
    /// The contact's `contact` statement, whose joint's arguments come
    /// before those of its type's `joints` entry.
    decl: Option<usize>,
}

/// The joint of contact `index`, with the arguments of a `contact`
/// statement over those of the `joints` default of the same joint (a
/// statement that names another joint takes only its own arguments), and
/// where it comes from. `None` for a discarded contact.
fn resolve(
    model: &Model,
    decl: Option<(usize, &crate::model::ContactDecl)>,
    contact: &Contact,
    step: Locus,
    shared: &mut HashMap<ContactType, Arc<Joint>>,
) -> Option<(Arc<Joint>, PlateId, Origin)> {
    let index = decl.map(|(i, _)| i);
    let decl = decl.map(|(_, d)| d);
    let first = decl.map_or(contact.a, |d| d.a);
    let default = model.joint_defaults.get(&contact.kind);
    let written = match decl.map(|d| &d.action) {
        Some(ContactAction::Discard) => return None,
        Some(ContactAction::Keep { joint, .. }) => joint.as_ref(),
        None => None,
    };
    // The joint of a type's default is shared by all its contacts.
    let mut shared_default = || {
        Arc::clone(shared.entry(contact.kind).or_insert_with(|| {
            Arc::new(default.map_or_else(
                || Joint {
                    kind: contact.kind.default_joint(),
                    args: Checked::default(),
                },
                |d| d.joint.clone(),
            ))
        }))
    };
    let own = Arc::new;
    let (joint, origin) = match (written, default) {
        (Some(j), Some(d)) if d.joint.kind == j.kind => {
            let mut args: Checked = d.joint.args.clone();
            args.values
                .extend(j.args.values.iter().map(|(k, v)| (*k, v.clone())));
            args.given.extend(j.args.given.iter().copied());
            (own(Joint { kind: j.kind, args }), index.map(Locus::Contact))
        }
        (Some(j), _) => (own(j.clone()), index.map(Locus::Contact)),
        (None, Some(_)) => (shared_default(), Some(Locus::JointDefault(contact.kind))),
        (None, None) => (shared_default(), None),
    };
    let (at, written) = match (index, origin) {
        (_, Some(at)) => (at, true),
        (Some(i), None) => (Locus::Contact(i), false),
        (None, None) => (step, false),
    };
    let origin = Origin {
        at,
        written,
        decl: index,
    };
    Some((joint, first, origin))
}

/// The joints stage: every contact closed by a solved step gets its joint;
/// then every plate gets its final contours. Each joint, each plate's
/// contours and each fit check is a query keyed on its own inputs (see
/// [`joint_key`]); those `earlier` holds are taken again. Returns this
/// solve's memo (exactly the queries it asked) and the work done; the
/// result does not depend on `earlier`.
pub fn build(
    model: &Model,
    contacts: &[Contact],
    assembly: &Assembly,
    earlier: &Memo,
) -> (Joints, Vec<Diagnostic>, Memo, Work) {
    let closures: Vec<Closure> = contacts
        .iter()
        .enumerate()
        .filter_map(|(index, contact)| closure_of(assembly, index, contact))
        .collect();
    build_closing(model, contacts, &closures, earlier)
}

/// How the assembly closes contact `index`, when a solved step does.
fn closure_of(assembly: &Assembly, index: usize, contact: &Contact) -> Option<Closure> {
    let step = assembly.contact_step.get(index).copied().flatten()?;
    let solved = &assembly.steps[step];
    let insertion = solved.insertion.as_ref()?;
    Some(Closure {
        contact: index,
        moving: if assembly.moving(solved).contains(&contact.a) {
            contact.a
        } else {
            contact.b
        },
        insertion: insertion.vector,
        at: Locus::Element(solved.step.module, solved.step.written),
        turned: assembly.turned.binary_search(&index).is_ok(),
    })
}

/// How one contact is closed: the assembly step's moving plate and
/// insertion vector.
#[derive(Clone, Copy, Debug)]
pub struct Closure {
    /// The contact (index into the contacts).
    pub contact: usize,
    /// Its plate that belongs to the moving element.
    pub moving: PlateId,
    /// The step's insertion vector.
    pub insertion: Vector3,
    /// The step's moving element, where a default joint's error is
    /// reported.
    pub at: Locus,
    /// Whether the assembly turned the contact's default sense along its
    /// crossing line (see [`crossings`]): its default half-lap is reported
    /// as adapted.
    pub turned: bool,
}

/// The joints stage on contacts closed as `closures` say (the assembly's
/// steps, or any insertions a caller chose): [`build`] without the
/// assembly.
pub fn build_closing(
    model: &Model,
    contacts: &[Contact],
    closures: &[Closure],
    earlier: &Memo,
) -> (Joints, Vec<Diagnostic>, Memo, Work) {
    let mut diagnostics = Vec::new();
    let mut out = Joints {
        joints: vec![None; contacts.len()],
        ..Joints::default()
    };
    let mut work = Work::default();
    let mut memo = Memo {
        joints: Table::with_capacity(contacts.len()),
        contours: Table::with_capacity(model.plates.len()),
        fits: Table::default(),
        placed: rebuild::Placed::default(),
    };
    memo.placed.position = vec![None; contacts.len()];
    let plate_keys: Vec<Option<u128>> = model
        .plates
        .iter()
        .map(|p| p.geometry.as_ref().map(plate_key))
        .collect();
    // Per plate: (contact, contact key, geometry) of the joints that edit it.
    let mut editors: Vec<Vec<(usize, u128, Arc<JointGeometry>)>> =
        vec![Vec::new(); model.plates.len()];
    // Every contact closed by a solved step, with its joint.
    let mut pending = pending(model, contacts, closures, &plate_keys);
    // The designer's joints first, then the defaults, which adapt to them
    // (each in contact order).
    pending.sort_by_key(|p| (adapt::built_late(&p.joint), p.index));
    // Per plate: the edits of the joints accepted so far, for the defaults'
    // fit checks.
    let mut accepted = Accepted {
        edits: vec![Vec::new(); model.plates.len()],
        keys: vec![0; model.plates.len()],
        fitted: vec![false; model.plates.len()],
        unfit: vec![false; model.plates.len()],
    };
    // The fit checks that passed, by what they read: an edit far from a
    // plate takes its verdicts again instead of checking every default of
    // the model anew.
    let mut fits = Fits {
        now: Table::default(),
        earlier: &earlier.fits,
        plates: &plate_keys,
        clean: vec![Vec::new(); model.plates.len()],
    };
    // How many joints each plate is still to be fit-checked with.
    let mut remaining = vec![0usize; model.plates.len()];
    for p in &pending {
        for q in [p.contact.a, p.contact.b] {
            if let Some(r) = remaining.get_mut(q) {
                *r += 1;
            }
        }
    }
    // Every joint as asked (each contact's first attempt) reads only its
    // contact, so those neither table holds are generated first on every
    // core (`par`), each key once; the loop below takes them as it reaches
    // them, in the same order, with the same work counted.
    let mut first_attempts: KeyMap<Outcome> = {
        let mut seen = std::collections::HashSet::new();
        let missing: Vec<(u128, &Pending)> = pending
            .iter()
            .filter_map(|p| {
                let k = joint_key(&context(model, p, &p.joint), p.keys);
                let held = memo.joints.contains(&earlier.joints, k);
                (!held && seen.insert(k)).then_some((k, p))
            })
            .collect();
        let built = crate::par::map(&missing, |_, (_, p)| {
            generate(&context(model, p, &p.joint)).map(Arc::new)
        });
        missing.iter().map(|(k, _)| *k).zip(built).collect()
    };
    for p in &pending {
        let (index, contact) = (p.index, p.contact);
        let mut attempt = |joint: &Joint| -> (u128, Outcome) {
            let ctx = context(model, p, joint);
            let k = joint_key(&ctx, p.keys);
            let outcome = memo.joints.get(&earlier.joints, k, &mut work, || {
                first_attempts
                    .remove(&k)
                    .unwrap_or_else(|| generate(&ctx).map(Arc::new))
            });
            (k, outcome)
        };
        let (k, outcome, mut chosen) =
            adapted(model, contacts, p, &accepted, &mut fits, &mut attempt);
        let mut fit = false;
        if p.turned && outcome.is_ok() {
            chosen.1 = Some(Arc::new(turned(
                model,
                contact,
                &p.insertion,
                chosen.1.as_deref(),
            )));
        }
        match &outcome {
            Ok(geometry) => {
                // The fit checks see only joints that fit together: one that
                // cuts into another (an error at the end) is left out of
                // them, so that it does not refuse every default after it.
                fit = clash(model, contacts, index, (k, geometry), &accepted, &mut fits).is_ok();
                for (plate, edit) in &geometry.edits {
                    if let Some(list) = editors.get_mut(*plate)
                        && list.last().is_none_or(|(i, _, _)| *i != index)
                    {
                        list.push((index, k, Arc::clone(geometry)));
                    }
                    if let Some(list) = accepted.edits.get_mut(*plate).filter(|_| fit) {
                        list.push(PlateEdit {
                            plate: *plate,
                            contact: index,
                            edit: edit.clone(),
                        });
                        let chain = &mut accepted.keys[*plate];
                        *chain = chained(*chain, index, k);
                    }
                }
                for (plate, _) in &geometry.edits {
                    if *plate >= model.plates.len() {
                        continue;
                    }
                    if fit {
                        let chain = accepted.keys[*plate];
                        accepted.fitted[*plate] = !accepted.unfit[*plate]
                            && fits.clean[*plate].iter().any(|(c, _)| *c == chain);
                    } else {
                        accepted.unfit[*plate] = true;
                        accepted.fitted[*plate] = false;
                    }
                }
                out.joints[index] = Some(BuiltJoint {
                    joint: chosen.0,
                    geometry: Arc::clone(geometry),
                    adapted: chosen.1,
                });
            }
            Err(e) => {
                out.failed = true;
                diagnostics.push(diagnostic(model, contact, &p.joint, p.origin, e.clone()));
            }
        }
        memo.placed.record(p, k, fit, &outcome);
        // A plate's clean faces serve only the joints still to come on it.
        for q in [contact.a, contact.b] {
            if let Some(r) = remaining.get_mut(q) {
                *r = r.saturating_sub(1);
                if *r == 0
                    && let Some(c) = fits.clean.get_mut(q)
                {
                    *c = Vec::new();
                }
            }
        }
    }
    memo.fits = fits.now;
    // In contact order, whatever order they were built in: an overlap
    // blames the later contact.
    for list in &mut editors {
        list.sort_by_key(|(i, _, _)| *i);
    }
    memo.placed.editors = editors
        .iter()
        .map(|list| list.iter().map(|(i, _, _)| *i).collect())
        .collect();
    memo.placed.geometry = plate_keys.clone();
    out.plate_keys = plate_keys
        .iter()
        .enumerate()
        .map(|(p, k)| {
            let mut key = Fingerprint::new("contours");
            key.u(p as u64).k((*k)?);
            for (contact, ck, _) in &editors[p] {
                key.u(*contact as u64).k(*ck);
            }
            Some(key.finish())
        })
        .collect();
    out.contours = plate_contours(
        model,
        contacts,
        (&mut memo.contours, &earlier.contours),
        (&editors, &accepted.fitted),
        &out.plate_keys,
        &mut out.failed,
        &mut diagnostics,
    );
    (out, diagnostics, memo, work)
}

/// The contacts closed by solved steps whose plates both have geometry,
/// each with the joint it gets (its `contact` statement's, or its type's
/// default).
fn pending<'a>(
    model: &'a Model,
    contacts: &'a [Contact],
    closures: &[Closure],
    plate_keys: &[Option<u128>],
) -> Vec<Pending<'a>> {
    let statements = statements_by_pair(model);
    let mut shared = HashMap::new();
    let mut pending = Vec::new();
    for closure in closures {
        let index = closure.contact;
        let Some(contact) = contacts.get(index) else {
            continue;
        };
        let (Some(a), Some(b), Some(ka), Some(kb)) = (
            model.plates[contact.a].geometry.as_ref(),
            model.plates[contact.b].geometry.as_ref(),
            plate_keys[contact.a],
            plate_keys[contact.b],
        ) else {
            continue;
        };
        let decl = statements
            .get(&(contact.a.min(contact.b), contact.a.max(contact.b)))
            .map(|&i| (i, &model.contacts[i]));
        let Some((joint, first, origin)) = resolve(model, decl, contact, closure.at, &mut shared)
        else {
            continue;
        };
        let moving = closure.moving;
        pending.push(Pending {
            index,
            contact,
            joint,
            first,
            origin,
            moving,
            insertion: closure.insertion,
            turned: closure.turned,
            a,
            b,
            keys: (ka, kb),
        });
    }
    pending
}

/// A joint as built, or why it cannot be.
type Outcome = Result<Arc<JointGeometry>, JointError>;

/// The joint a contact gets, with how it was adapted from the one asked.
type Chosen = (Arc<Joint>, Option<Arc<Adapted>>);

/// A plate's editors: (contact, contact key, geometry) of each joint that
/// edits it.
type Editors = Vec<(usize, u128, Arc<JointGeometry>)>;

/// Each plate's contours under its key.
type ContoursTable = Table<Result<Arc<PlateContours>, Overlap>>;

/// One pending joint as built, adapted where it is a default that does
/// not fit, or cuts into a joint accepted before it: its key, its outcome
/// and the joint chosen (with how it was adapted).
fn adapted(
    model: &Model,
    contacts: &[Contact],
    p: &Pending,
    accepted: &Accepted,
    fits: &mut Fits<'_>,
    attempt: &mut dyn FnMut(&Joint) -> (u128, Outcome),
) -> (u128, Outcome, Chosen) {
    let (index, contact) = (p.index, p.contact);
    let candidates = adapt::candidates(&p.joint);
    let (mut k, mut outcome) = attempt(&p.joint);
    let mut chosen: (Arc<Joint>, Option<Arc<Adapted>>) = (Arc::clone(&p.joint), None);
    if !candidates.is_empty() {
        // A default that does not fit, or that cuts into a joint
        // accepted before it, adapts.
        let because = match &outcome {
            Ok(g) => clash(model, contacts, index, (k, g), accepted, fits).err(),
            Err(e) if adapt::adapts(p.joint.kind, e.code.0) => Some(e.message.clone()),
            Err(_) => None,
        };
        if let Some(because) = because {
            // The clash of the last candidate that could be built.
            let mut clashed = None;
            let found = candidates.iter().find_map(|(joint, changes)| {
                let (k, o) = attempt(joint);
                let g = o.as_ref().ok()?;
                if let Err(c) = clash(model, contacts, index, (k, g), accepted, fits) {
                    clashed = Some(c);
                    return None;
                }
                Some((k, o, joint, changes))
            });
            match found {
                Some((ck, o, joint, changes)) => {
                    k = ck;
                    outcome = o;
                    chosen = (
                        Arc::new(joint.clone()),
                        Some(Arc::new(Adapted {
                            changed: adapt::describe(joint.kind, changes),
                            written: adapt::written(joint.kind, changes),
                            because,
                        })),
                    );
                }
                None => {
                    let smallest = candidates
                        .last()
                        .map(|(j, ch)| adapt::written(j.kind, ch))
                        .unwrap_or_default();
                    match (clashed, &mut outcome) {
                        // Smaller, it fits its contact but not beside
                        // another joint: that is the error.
                        (Some(c), _) => {
                            outcome = Err(JointError::new(
                                code::JOINTS_OVERLAP,
                                format!("no size of the default fits: {c}"),
                            )
                            .note(format!(
                                "where another joint already links the plates (a crossing plate's half-lap), discard this contact with `contact({}, {}): none;`; else write both joints with sizes that fit side by side",
                                model.plates[contact.a].name, model.plates[contact.b].name
                            )));
                        }
                        (None, Err(e)) if p.joint.kind == JointKind::Halflap => {
                            e.notes.push(
                                "the default's other depths (0.2 to 0.8 of the crossing) do not fit either".to_string(),
                            );
                        }
                        (None, Err(e)) => {
                            e.notes.push(format!(
                                "smaller versions of the default (down to `{smallest}`) do not fit either"
                            ));
                        }
                        (None, Ok(_)) => {}
                    }
                }
            }
        }
    }
    (k, outcome, chosen)
}

/// Each plate's contours from the joints that edit it (`editors`, in
/// contact order), taken from the earlier solve where its key is the same;
/// an overlap of two joints' edits is an error. A plate `fitted` says its
/// edits' fit check found clean is not checked again.
fn plate_contours(
    model: &Model,
    contacts: &[Contact],
    (now, earlier): (&mut ContoursTable, &ContoursTable),
    (editors, fitted): (&[Editors], &[bool]),
    plate_keys: &[Option<u128>],
    failed: &mut bool,
    diagnostics: &mut Vec<Diagnostic>,
) -> Vec<Option<Arc<PlateContours>>> {
    // Only a plate whose joints changed gathers their edits: the plates
    // neither table holds, each key once, are built on every core (`par`)
    // and kept, so that the lookups below take them.
    let mut seen = std::collections::HashSet::new();
    let missing: Vec<(usize, u128, &PlateGeometry)> = model
        .plates
        .iter()
        .enumerate()
        .filter_map(|(p, plate)| {
            let g = plate.geometry.as_ref()?;
            let k = plate_keys[p]?;
            (!now.contains(earlier, k) && seen.insert(k)).then_some((p, k, g))
        })
        .collect();
    let built = crate::par::map(&missing, |_, &(p, _, g)| {
        contours_of(g, p, &editors[p], fitted)
    });
    for ((_, k, _), outcome) in missing.iter().zip(built) {
        now.insert(*k, outcome);
    }
    model
        .plates
        .iter()
        .enumerate()
        .map(|(p, plate)| {
            let g = plate.geometry.as_ref()?;
            let k = plate_keys[p]?;
            // The counters count joints: a plate's contours are not
            // counted apart.
            let mut uncounted = Work::default();
            let outcome = now.get(earlier, k, &mut uncounted, || {
                contours_of(g, p, &editors[p], fitted)
            });
            match outcome {
                Ok(c) => Some(c),
                Err(overlap) => {
                    *failed = true;
                    diagnostics.push(overlap_diagnostic(model, contacts, &overlap));
                    None
                }
            }
        })
        .collect()
}

/// Plate `p`'s contours from the joints that edit it (see
/// [`plate_contours`]).
fn contours_of(
    g: &PlateGeometry,
    p: PlateId,
    editors: &Editors,
    fitted: &[bool],
) -> Result<Arc<PlateContours>, Overlap> {
    // Only a plate whose joints changed gathers their edits.
    let edits: Vec<PlateEdit> = editors
        .iter()
        .flat_map(|(contact, _, geometry)| {
            geometry
                .edits
                .iter()
                .filter(|(plate, _)| *plate == p)
                .map(|(plate, edit)| PlateEdit {
                    plate: *plate,
                    contact: *contact,
                    edit: edit.clone(),
                })
        })
        .collect();
    // Edits whose fit check found the faces clean are not
    // checked again (see `PlateContours::with_edits_fitted`).
    if fitted.get(p).copied().unwrap_or(false) {
        let edits: Vec<&PlateEdit> = edits.iter().collect();
        PlateContours::with_edits_fitted(g, p, &edits).map(Arc::new)
    } else {
        PlateContours::with_edits(g, p, &edits).map(Arc::new)
    }
}

/// How a half-lap whose default sense the assembly turned (see
/// [`crossings`]) was adapted: the sense, with the depth when that
/// adapted too.
fn turned(
    model: &Model,
    contact: &Contact,
    insertion: &Vector3,
    depth: Option<&Adapted>,
) -> Adapted {
    let v = |x: f64| {
        let r = (x * 1000.0).round() / 1000.0;
        if r == 0.0 { 0.0 } else { r }
    };
    let along = format!(
        "({}, {}, {})",
        v(insertion.x),
        v(insertion.y),
        v(insertion.z)
    );
    let mut because = format!(
        "the senses of the crossings are chosen together so that every half-lap's slots fit beside the others': by the default sense (towards the other plate's centroid), slots of crossings of `{}` or `{}` or of their neighbours cut into each other or leave no material",
        model.plates[contact.a].name, model.plates[contact.b].name
    );
    let (mut changed, mut written) = (
        "sense along the crossing line turned: the slots open from the other ends".to_string(),
        format!("default insertion direction({along})"),
    );
    if let Some(d) = depth {
        changed = format!("{changed}, {}", d.changed);
        written = format!("{} insertion direction({along})", d.written);
        because = format!("{because}; {}", d.because);
    }
    Adapted {
        changed,
        written,
        because,
    }
}

/// A contact closed by a solved step, with its joint, waiting to be built.
struct Pending<'a> {
    index: usize,
    contact: &'a Contact,
    joint: Arc<Joint>,
    first: PlateId,
    origin: Origin,
    moving: PlateId,
    insertion: Vector3,
    turned: bool,
    a: &'a PlateGeometry,
    b: &'a PlateGeometry,
    keys: (u128, u128),
}

/// The context of pending contact `p`'s `joint`.
fn context<'a>(model: &'a Model, p: &Pending<'a>, joint: &'a Joint) -> JointContext<'a> {
    JointContext {
        index: p.index,
        contact: p.contact,
        joint,
        a: p.a,
        b: p.b,
        moving: p.moving,
        insertion: p.insertion,
        first: p.first,
        tolerance: &model.tolerance,
    }
}

/// Whether the joint `g` of contact `index` fits beside the joints
/// `accepted` so far: `Err` says what it cuts into.
fn clash(
    model: &Model,
    contacts: &[Contact],
    index: usize,
    (k, g): (u128, &JointGeometry),
    accepted: &Accepted,
    fits: &mut Fits<'_>,
) -> Result<(), String> {
    let mut plates: Vec<PlateId> = g.edits.iter().map(|(p, _)| *p).collect();
    plates.dedup();
    // Everything the verdict reads: the joint, and for each plate it edits
    // the plate's geometry and the joints accepted on it, in order.
    let mut key = Fingerprint::new("fit");
    key.u(index as u64).k(k);
    for &p in &plates {
        let geometry = fits.plates.get(p).copied().flatten().unwrap_or(0);
        let chain = accepted.keys.get(p).copied().unwrap_or(0);
        key.u(p as u64).k(geometry).k(chain);
    }
    let key = key.finish();
    if fits.now.contains(fits.earlier, key) {
        return Ok(());
    }
    for p in plates {
        let Some(geometry) = model.plates.get(p).and_then(|x| x.geometry.as_ref()) else {
            continue;
        };
        let mine: Vec<&ContourEdit> = g
            .edits
            .iter()
            .filter(|(q, _)| *q == p)
            .map(|(_, e)| e)
            .collect();
        let chain = accepted.keys.get(p).copied().unwrap_or(0);
        // The chain of the plate's accepted joints should this one be too.
        let next = mine.iter().fold(chain, |c, _| chained(c, index, k));
        // Beside joints that touch nowhere, only what this one changes is
        // checked (see `contours::fits_beside_outline`): its holes, and the
        // run of the outline its inserts replace.
        let holes_only = mine
            .iter()
            .all(|e| matches!(e, ContourEdit::Hole(_) | ContourEdit::Pocket(_)));
        let found = fits
            .clean
            .get(p)
            .and_then(|list| list.iter().find(|(c, _)| *c == chain))
            .map(|(_, clean)| clean.clone());
        // A plate's first joint: its own faces, checked alone (once).
        let clean = found.or_else(|| {
            let own = accepted
                .edits
                .get(p)
                .is_some_and(Vec::is_empty)
                .then(|| PlateContours::checked(geometry, p, &[]).ok()?.1)
                .flatten()?;
            fits.keep_clean(p, chain, own.clone());
            Some(own)
        });
        // The plate's edits with this joint's, for the checks that read
        // them all (a joint's holes beside clean faces need none).
        let new_edits = std::cell::OnceCell::new();
        let all = || -> Vec<&PlateEdit> {
            accepted
                .edits
                .get(p)
                .into_iter()
                .flatten()
                .chain(new_edits.get_or_init(|| g.edits_on(index, p)))
                .collect()
        };
        if let Some(clean) = &clean {
            let holes: Vec<&HoleLoops> = mine.iter().filter_map(|e| e.hole()).collect();
            let beside = if holes_only {
                contours::fits_beside(clean, &holes)
            } else {
                // The side overlaps come first, as in the full check.
                let (top, bottom, _) = contours::outline(geometry, p, &all())
                    .map_err(|o| overlap_message(model, contacts, &o))?;
                contours::fits_beside_outline(
                    clean,
                    Some(([&top, &bottom], geometry.normal)),
                    &holes,
                )
            };
            if let Some(after) = beside {
                fits.keep_clean(p, next, after);
                continue;
            }
        }
        match PlateContours::checked(geometry, p, &all()) {
            Err(o) => return Err(overlap_message(model, contacts, &o)),
            Ok((_, Some(clean))) => fits.keep_clean(p, next, clean),
            Ok((_, None)) => {}
        }
    }
    // Only a fit is kept: a clash's message names plates, which an edit
    // may rename without changing what the check reads.
    fits.now.insert(key, ());
    Ok(())
}

/// Per plate, the edits of the joints accepted so far (what the defaults'
/// fit checks cut beside), and a fingerprint of the chain of those joints.
struct Accepted {
    edits: Vec<Vec<PlateEdit>>,
    keys: Vec<u128>,
    /// Whether every joint that edits the plate so far was accepted and
    /// the fit check of the accepted edits found its faces clean: its
    /// final contours need no check of their faces.
    fitted: Vec<bool>,
    /// Whether a joint that edits the plate was not accepted.
    unfit: Vec<bool>,
}

/// The fit checks that passed in this solve (`now`) and in the earlier one,
/// under the fingerprint of what each read; with the plates' geometry keys.
struct Fits<'a> {
    now: Table<()>,
    earlier: &'a Table<()>,
    plates: &'a [Option<u128>],
    /// Per plate, under the chain of its accepted joints: its faces when
    /// no two of their edges touch, for checking one more joint's holes
    /// alone. The last two chains only (a default's smaller sizes are
    /// tried under the same chain), and only until the plate's last joint.
    clean: Vec<Vec<(u128, contours::CleanFaces)>>,
}

impl Fits<'_> {
    /// How many chains a plate keeps faces for: the accepted one and a
    /// candidate's.
    const CHAINS: usize = 2;

    fn keep_clean(&mut self, plate: PlateId, chain: u128, faces: contours::CleanFaces) {
        if let Some(list) = self.clean.get_mut(plate) {
            list.retain(|(c, _)| *c != chain);
            if list.len() >= Self::CHAINS {
                list.remove(0);
            }
            list.push((chain, faces));
        }
    }
}

/// The chain of a plate's accepted joints after one more edit of joint
/// `k` of contact `index`.
fn chained(chain: u128, index: usize, k: u128) -> u128 {
    Fingerprint::new("accepted")
        .k(chain)
        .u(index as u64)
        .k(k)
        .finish()
}

/// The fingerprint of a plate's geometry, as the joints read it. Every
/// field is named, so that one added to [`PlateGeometry`] must be placed
/// here: in the key, or out of it with the reason.
fn plate_key(g: &PlateGeometry) -> u128 {
    let PlateGeometry {
        top,
        bottom,
        holes,
        normal,
        thickness,
        // Derived from the loops above (`PlateGeometry::new`).
        top_plane: _,
        bottom_plane: _,
        area: _,
        volume: _,
        centroid: _,
        frame: _,
    } = g;
    let mut k = Fingerprint::new("plate");
    points(&mut k, top);
    points(&mut k, bottom);
    k.u(holes.len() as u64);
    for HoleLoops { top, bottom } in holes {
        points(&mut k, top);
        points(&mut k, bottom);
    }
    vector(&mut k, normal).f(*thickness);
    k.finish()
}

/// The fingerprint of everything one joint is built from: its context,
/// with each plate's geometry as its [`plate_key`]. Every field of the
/// context and of the contact, joint and tolerances it holds is named, so
/// that one added to them must be placed here (a field read by a joint and
/// left out of its key would reuse a wrong joint silently).
pub fn joint_key(ctx: &JointContext, plates: (u128, u128)) -> u128 {
    let JointContext {
        // The contact's index only places diagnostics; the contact itself
        // is below.
        index: _,
        contact,
        joint,
        // As `plates`.
        a: _,
        b: _,
        moving,
        insertion,
        first,
        tolerance,
    } = ctx;
    let Contact {
        a,
        b,
        kind,
        faces,
        zone,
        area,
        center,
        normal,
        frame,
        geometry,
    } = contact;
    // The type data hashed as the options it once was, so keys stay stable.
    let (male, edge, inward, line, in_plane) = match *geometry {
        ContactGeometry::FaceToFace => (None, None, None, None, None),
        ContactGeometry::SideToFace { male } => (Some(male), None, None, None, None),
        ContactGeometry::Edgewise { male, edge, inward } => {
            (Some(male), Some(edge), Some(inward), None, None)
        }
        ContactGeometry::SideToSide { edge, in_plane } => {
            (None, Some(edge), None, None, Some(in_plane))
        }
        ContactGeometry::Intersecting { line } => (None, None, None, Some(line), None),
    };
    let Joint {
        kind: joint_kind,
        args,
    } = joint;
    let Checked { values, given } = args;
    let Tolerance {
        distance,
        angle,
        area: min_area,
        planarity,
    } = tolerance;
    let mut k = Fingerprint::new("joint");
    k.u(*a as u64).u(*b as u64).s(kind.as_str());
    if let Some(m) = k.some(male) {
        k.u(m as u64);
    }
    faces.hash(&mut k);
    points(&mut k, zone);
    k.f(*area);
    point(&mut k, center);
    vector(&mut k, normal);
    let Frame { origin, x, y, z } = frame;
    point(&mut k, origin);
    for v in [x, y, z] {
        vector(&mut k, v);
    }
    for v in [edge, inward, line] {
        if let Some(v) = k.some(v.as_ref()) {
            vector(&mut k, v);
        }
    }
    if let Some(p) = k.some(in_plane) {
        k.u(u64::from(p));
    }
    k.s(joint_kind.as_str()).u(values.len() as u64);
    for (name, value) in values {
        k.s(name);
        param(&mut k, value);
    }
    k.u(given.len() as u64);
    for name in given {
        k.s(name);
    }
    k.k(plates.0).k(plates.1).u(*moving as u64);
    vector(&mut k, insertion).u(*first as u64);
    k.f(*distance).f(*angle).f(*min_area).f(*planarity);
    k.finish()
}

fn point<'k>(k: &'k mut Fingerprint, p: &Point3) -> &'k mut Fingerprint {
    k.f(p.x).f(p.y).f(p.z)
}

fn vector<'k>(k: &'k mut Fingerprint, v: &Vector3) -> &'k mut Fingerprint {
    k.f(v.x).f(v.y).f(v.z)
}

fn points(k: &mut Fingerprint, ps: &[Point3]) {
    k.u(ps.len() as u64);
    for p in ps {
        point(k, p);
    }
}

/// A joint argument's value (the spans of names aside).
fn param(k: &mut Fingerprint, value: &ParamValue) {
    match value {
        ParamValue::Number(v) => {
            k.u(0).f(*v);
        }
        ParamValue::Point(p) => {
            point(k.u(1), p);
        }
        ParamValue::Vector(v) => {
            vector(k.u(2), v);
        }
        ParamValue::Choice(c) => {
            k.u(3).s(c);
        }
        ParamValue::Points(ps) => points(k.u(4), ps),
        ParamValue::Loops(ls) => {
            k.u(5).u(ls.len() as u64);
            for l in ls {
                points(k, l);
            }
        }
        ParamValue::Size(l, w) => {
            k.u(6).f(*l).f(*w);
        }
        ParamValue::PlateList(names) | ParamValue::Names(names) => {
            let tag = if matches!(value, ParamValue::PlateList(_)) {
                7
            } else {
                8
            };
            k.u(tag).u(names.len() as u64);
            for (name, _span) in names {
                k.s(name);
            }
        }
    }
}

/// Whether the result can be reused whole by a solve whose model (spans
/// aside), contacts and steps are those it was built from: it holds no
/// failure, whose diagnostic would point into the old text.
pub fn reusable_whole(j: &Joints) -> bool {
    !j.failed
}

/// The `contact` statements by their pair of plates (smaller index first).
fn statements_by_pair(model: &Model) -> HashMap<(PlateId, PlateId), usize> {
    model
        .contacts
        .iter()
        .enumerate()
        .map(|(i, d)| ((d.a.min(d.b), d.a.max(d.b)), i))
        .collect()
}

fn pair(model: &Model, contact: &Contact) -> String {
    format!(
        "`{}` and `{}`",
        model.plates[contact.a].name, model.plates[contact.b].name
    )
}

fn diagnostic(
    model: &Model,
    contact: &Contact,
    joint: &Joint,
    origin: Origin,
    e: JointError,
) -> Diagnostic {
    let arg = e
        .parameter
        .filter(|p| joint.args.values.contains_key(p))
        .map(|p| Locus::JointArg(arg_owner(model, contact, origin, p), p));
    let mut d = Diagnostic::error_at(
        e.code,
        arg.unwrap_or(origin.at),
        format!(
            "the {} joint between {}: {}",
            joint.kind.as_str(),
            pair(model, contact),
            e.message
        ),
    );
    if arg.is_some() {
        d = d.with_related_at(origin.at, "the joint is given here");
    }
    if e.notes.is_empty() {
        d = d.with_note(format!(
            "change the joint's parameters, or discard the contact with `contact({}, {}): none;`",
            model.plates[contact.a].name, model.plates[contact.b].name
        ));
    }
    for note in e.notes {
        d = d.with_note(note);
    }
    if !origin.written {
        d = d.with_note(format!(
            "the joint is the default of `{}` contacts; write `contact({}, {}): {}(…);` to give it parameters",
            contact.kind.as_str(),
            model.plates[contact.a].name,
            model.plates[contact.b].name,
            joint.kind.as_str()
        ));
    }
    d
}

/// Whose argument `p` of a contact's joint is: its `contact` statement's
/// when the statement writes it, else its type's `joints` entry's (see
/// [`resolve`]).
fn arg_owner(model: &Model, contact: &Contact, origin: Origin, p: &str) -> ArgOwner {
    let written = origin.decl.filter(|&i| match &model.contacts[i].action {
        ContactAction::Keep { joint: Some(j), .. } => j.args.values.contains_key(p),
        _ => false,
    });
    written.map_or(ArgOwner::Default(contact.kind), ArgOwner::Contact)
}

fn overlap_diagnostic(model: &Model, contacts: &[Contact], o: &Overlap) -> Diagnostic {
    let (i, j) = o.contacts;
    let statement = |c: &Contact| {
        model
            .contacts
            .iter()
            .position(|d| (d.a, d.b) == (c.a, c.b) || (d.b, d.a) == (c.a, c.b))
    };
    let blamed = j.map_or(&contacts[i], |j| &contacts[j]);
    let at = statement(blamed).or_else(|| statement(&contacts[i]));
    let message = overlap_message(model, contacts, o);
    let mut d = Diagnostic::error_at(
        code::JOINTS_OVERLAP,
        at.map_or(Locus::PlateDecl(o.plate), Locus::Contact),
        message,
    )
        .with_note("make the joints smaller or shift one of them (`shift`, fewer or narrower pieces, stub tenons with `length`), or discard one contact with `contact(A, B): none;`");
    if let (Some(_), Some(other)) = (j, statement(&contacts[i]))
        && Some(other) != at
    {
        d = d.with_related_at(Locus::Contact(other), "the other joint is given here");
    }
    d
}

/// What an overlap cuts into, for people.
fn overlap_message(model: &Model, contacts: &[Contact], o: &Overlap) -> String {
    let (i, j) = o.contacts;
    let plate = &model.plates[o.plate].name;
    match (j, o.side) {
        (Some(j), Some(side)) => format!(
            "the joints of {} and of {} overlap on side {side} of `{plate}`",
            pair(model, &contacts[i]),
            pair(model, &contacts[j]),
        ),
        (Some(j), None) => format!(
            "the joints of {} and of {} cut into each other in `{plate}`",
            pair(model, &contacts[i]),
            pair(model, &contacts[j]),
        ),
        (None, _) => format!(
            "the joint of {} breaks the outline or a hole of `{plate}`",
            pair(model, &contacts[i]),
        ),
    }
}

#[cfg(test)]
mod scale_tests {
    use std::fmt::Write as _;

    /// The two-layer grid of the growth benchmark (`tests/common/grid.rs`):
    /// `side × side` plates of 100 × 100 × 10 mm on the floor, as many
    /// again on top, offset by half a plate; dowels on faces, one finger
    /// on sides.
    fn grid(side: usize) -> String {
        let mut s = String::from("units mm;\ntolerance(distance: 0.1mm, angle: 0.5deg);\n");
        let mut layers = [Vec::new(), Vec::new()];
        for (layer, names) in layers.iter_mut().enumerate() {
            let (o, z) = if layer == 0 { (0.0, 0.0) } else { (50.0, 10.0) };
            for i in 0..side {
                for j in 0..side {
                    let (x0, y0) = (o + 100.0 * i as f64, o + 100.0 * j as f64);
                    let (x1, y1) = (x0 + 100.0, y0 + 100.0);
                    let _ = writeln!(
                        s,
                        "plate p{layer}_{i}_{j} = extrude(outline: [({x0:?}, {y0:?}, {z:?}), ({x1:?}, {y0:?}, {z:?}), ({x1:?}, {y1:?}, {z:?}), ({x0:?}, {y1:?}, {z:?})], thickness: 10);"
                    );
                    names.push(format!("p{layer}_{i}_{j}"));
                }
            }
        }
        let _ = writeln!(
            s,
            "sequence [[{}], [{}]];",
            layers[0].join(", "),
            layers[1].join(", ")
        );
        s.push_str("joints {\n    face_to_face: dowel(count: 2, circle: 20, radius: 4);\n    side_to_side: finger(count: 1, width: 30);\n}\n");
        s
    }

    #[test]
    fn each_plates_faces_are_swept_whole_once_however_many_joints_it_has() {
        // A plate's joints are checked beside each other one by one: only
        // what each changes is checked (`contours::fits_beside_outline`),
        // and contours whose last fit check found them clean are not
        // checked again. Counted, not timed: every plate's own faces are
        // swept once (two faces), not once per joint.
        let side = 3;
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/grid.plates");
        super::contours::tests::FACES_SWEPT.with(|c| c.set(0));
        let solution = crate::engine::Engine::new()
            .solve(
                &path,
                &grid(side),
                &crate::engine::DiskFiles,
                &mut crate::solve::Timings::default(),
            )
            .solution;
        let swept = super::contours::tests::FACES_SWEPT.with(|c| c.get());
        let joints = solution.joints.as_ref().expect("joints");
        let built = joints.joints.iter().flatten().count();
        assert!(built > 4 * side * side, "{built} joints built");
        assert!(joints.contours.iter().all(Option::is_some));
        let plates = 2 * side * side;
        assert!(
            swept <= 2 * plates,
            "{swept} faces swept for {plates} plates and {built} joints"
        );
    }
}
