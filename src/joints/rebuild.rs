//! The joints stage again after an edit that changed only the joints of
//! some contacts (their `contact` statements, or their type's `joints`
//! default), with the plates, the contacts and the steps those of the last
//! solve: work proportional to the edit, not to the model.
//!
//! [`build_closing`] places the joints one after the other in build order,
//! and a default's fit check reads the joints accepted before it on its
//! plates (the chain of [`chained`]). So a changed joint can change the
//! verdict of a later joint on one of its plates, and that joint's outcome
//! the chains of its own plates. [`rebuild`] follows exactly that: it walks
//! the last solve's build order ([`Placed`]) and places again a joint whose
//! contact changed or that touches a *dirty* plate (one whose chain may
//! differ from the last solve's); a joint placed again with another key or
//! another verdict makes its plates dirty. Every other joint is the last
//! solve's, its key carried over, not hashed again. Then only the plates
//! whose joints were placed again get their contours anew.
//!
//! Correct by construction: whenever the record cannot prove the order the
//! same (a contact that enters or leaves the build, a joint that moves
//! between the designer's and the defaults' turn, an edit off its two
//! plates, a failure in the last solve), it declines and the caller builds
//! from nothing.

use super::*;

/// What one solve of the joints stage placed: its build order and what
/// each joint left for those after it.
#[derive(Clone, Debug, Default)]
pub(super) struct Placed {
    /// In build order: what each joint placed left, see [`Step`].
    order: Vec<Step>,
    /// Whether some joint edits a plate other than its contact's two:
    /// then [`rebuild`] declines (it follows a joint's effects through
    /// its contact's plates).
    nonlocal: bool,
    /// By contact: its position in `order`.
    pub position: Vec<Option<u32>>,
    /// By plate: the key of its geometry ([`plate_key`]).
    pub geometry: Vec<Option<u128>>,
    /// By plate: the contacts whose joints edit it, in contact order.
    pub editors: Vec<Vec<usize>>,
}

/// One joint as placed: its contact and the contact's two plates, the key
/// of its joint, whether the fit checks accepted it and whether it is
/// built among the defaults.
#[derive(Clone, Copy, Debug)]
struct Step {
    contact: usize,
    plates: [PlateId; 2],
    key: u128,
    fit: bool,
    late: bool,
}

impl Placed {
    /// How many joints were placed.
    pub fn placed(&self) -> usize {
        self.order.len()
    }

    /// Records that `p` was placed with joint key `k`.
    pub fn record(&mut self, p: &Pending, k: u128, fit: bool, outcome: &Outcome) {
        if let Some(slot) = self.position.get_mut(p.index) {
            *slot = Some(self.order.len() as u32);
        }
        let plates = [p.contact.a, p.contact.b];
        if let Ok(g) = outcome {
            self.nonlocal |= g.edits.iter().any(|(q, _)| !plates.contains(q));
        }
        self.order.push(Step {
            contact: p.index,
            plates,
            key: k,
            fit,
            late: adapt::built_late(&p.joint),
        });
    }
}

/// How many entries a memo may hold, past the last full build's, before
/// [`rebuild`] declines (the full build keeps only what it asked).
const SLACK: usize = 256;

/// The joints stage of [`build`] after an edit that changed the joints of
/// the contacts `changed` (indices into `contacts`) and nothing else the
/// stage reads: the plates, the contacts and the steps are those `earlier`
/// was built from with `memo`. Gives the result of [`build`] (its memo
/// updated in place) and how many joints it placed again, or the memo back when the record cannot prove the
/// build order unchanged.
#[expect(
    clippy::result_large_err,
    reason = "the memo handed back whole on a decline, moved once"
)]
pub fn rebuild(
    model: &Model,
    contacts: &[Contact],
    assembly: &Assembly,
    earlier: &Joints,
    memo: Memo,
    changed: &[usize],
) -> Result<(Joints, Vec<Diagnostic>, Memo, Work, u64), Memo> {
    let n_plates = model.plates.len();
    let usable = !earlier.failed
        && !memo.placed.nonlocal
        && earlier.joints.len() == contacts.len()
        && earlier.contours.len() == n_plates
        && memo.placed.position.len() == contacts.len()
        && memo.placed.geometry.len() == n_plates
        && memo.placed.editors.len() == n_plates
        && memo.joints.len() + memo.fits.len() <= 2 * memo.placed.order.len() + n_plates + SLACK;
    if !usable {
        return Err(memo);
    }
    let Memo {
        joints: mut joint_table,
        contours: mut contour_table,
        fits: fit_table,
        mut placed,
    } = memo;
    let none_joints = Table::default();
    let none_fits = Table::default();
    let none_contours = Table::default();
    let mut work = Work::default();
    let mut diagnostics = Vec::new();
    let mut out = Joints {
        joints: earlier.joints.clone(),
        contours: earlier.contours.clone(),
        plate_keys: earlier.plate_keys.clone(),
        failed: false,
    };
    let mut is_changed = vec![false; contacts.len()];
    let mut start = usize::MAX;
    for &c in changed {
        let Some(position) = placed.position.get(c).copied() else {
            return Err(Memo {
                joints: joint_table,
                contours: contour_table,
                fits: fit_table,
                placed,
            });
        };
        match position {
            Some(at) => start = start.min(at as usize),
            // A contact that was not built: whether it is now changes
            // the order.
            None => {
                if contacts
                    .get(c)
                    .and_then(|contact| closure_of(assembly, c, contact))
                    .is_some()
                {
                    return Err(Memo {
                        joints: joint_table,
                        contours: contour_table,
                        fits: fit_table,
                        placed,
                    });
                }
                continue;
            }
        }
        is_changed[c] = true;
    }
    let mut fits = Fits {
        now: fit_table,
        earlier: &none_fits,
        plates: &placed.geometry,
        // No clean faces are kept: each check reads the plate whole (the
        // same verdict, see `clash`).
        clean: Vec::new(),
    };
    let mut accepted = Accepted {
        edits: vec![Vec::new(); n_plates],
        keys: vec![0; n_plates],
        fitted: Vec::new(),
        unfit: Vec::new(),
    };
    // Plates whose accepted joints are followed, and those whose chain may
    // differ from the last solve's.
    let mut tracked = vec![false; n_plates];
    let mut dirty = vec![false; n_plates];
    // Contacts placed again, and the plates whose editors changed.
    let mut again: Vec<usize> = Vec::new();
    let mut touched: Vec<PlateId> = Vec::new();
    let mut declined = false;
    let mut order = std::mem::take(&mut placed.order);
    // The steps placed again, applied to `order` at the end (until then,
    // `follow` reads the last solve's).
    let mut updates: Vec<(usize, Step)> = Vec::new();
    for (at, step) in order.iter().enumerate().skip(start) {
        let Step {
            contact: c,
            plates,
            key: k_old,
            fit: fit_old,
            late,
        } = *step;
        // Every joint edits its contact's plates only (`nonlocal`).
        let hits_dirty = plates.iter().any(|&q| dirty[q]);
        if !is_changed[c] && !hits_dirty {
            // The last solve's joint: its edits join the chains of the
            // plates followed.
            if plates.iter().any(|&q| tracked[q])
                && fit_old
                && let Some(built) = &out.joints[c]
            {
                accept(&mut accepted, &tracked, c, k_old, &built.geometry);
            }
            continue;
        }
        let contact = &contacts[c];
        if plates != [contact.a, contact.b] {
            declined = true;
            break;
        }
        for q in plates {
            if !tracked[q] {
                follow(&mut accepted, &placed, &order, &out, q, at);
                tracked[q] = true;
            }
        }
        let Some(closure) = closure_of(assembly, c, contact) else {
            declined = true;
            break;
        };
        let pending_one = pending(model, contacts, &[closure], &placed.geometry);
        let Some(p) = pending_one.first() else {
            declined = true;
            break;
        };
        if adapt::built_late(&p.joint) != late {
            declined = true;
            break;
        }
        let mut attempt = |joint: &Joint| -> (u128, Outcome) {
            // `p` is contact `c`'s (`closure_of` names it).
            let ctx = super::context(model, p, joint);
            let k = joint_key(&ctx, p.keys);
            let outcome =
                joint_table.get(&none_joints, k, &mut work, || generate(&ctx).map(Arc::new));
            (k, outcome)
        };
        let (k, outcome, mut chosen) =
            adapted(model, contacts, p, &accepted, &mut fits, &mut attempt);
        if p.turned && outcome.is_ok() {
            chosen.1 = Some(Arc::new(turned(
                model,
                contact,
                &p.insertion,
                chosen.1.as_deref(),
            )));
        }
        again.push(c);
        let old_plates = out.joints[c]
            .as_ref()
            .map(|b| b.geometry.edits.iter().map(|(q, _)| *q).collect::<Vec<_>>())
            .unwrap_or_default();
        touched.extend(old_plates);
        let mut fit = false;
        match &outcome {
            Ok(geometry) => {
                if geometry.edits.iter().any(|(q, _)| !plates.contains(q)) {
                    declined = true;
                    break;
                }
                fit = clash(model, contacts, c, (k, geometry), &accepted, &mut fits).is_ok();
                if fit {
                    accept(&mut accepted, &tracked, c, k, geometry);
                }
                touched.extend(geometry.edits.iter().map(|(q, _)| *q));
                out.joints[c] = Some(BuiltJoint {
                    joint: chosen.0,
                    geometry: Arc::clone(geometry),
                    adapted: chosen.1,
                });
            }
            Err(e) => {
                out.failed = true;
                out.joints[c] = None;
                diagnostics.push(diagnostic(model, contact, &p.joint, p.origin, e.clone()));
            }
        }
        if k != k_old || fit != fit_old || outcome.is_err() {
            for q in plates {
                dirty[q] = true;
            }
        }
        updates.push((
            at,
            Step {
                key: k,
                fit,
                ..*step
            },
        ));
    }
    let fit_table = fits.now;
    if declined {
        placed.order = order;
        return Err(Memo {
            joints: joint_table,
            contours: contour_table,
            fits: fit_table,
            placed,
        });
    }
    for (at, step) in updates {
        order[at] = step;
    }
    placed.order = order;
    // Every joint not placed again is the last solve's: a hit each.
    let placed_ok = placed.order.len().saturating_sub(again.len());
    work.hits += placed_ok as u64;
    touched.sort_unstable();
    touched.dedup();
    for p in touched {
        contours_again(
            model,
            contacts,
            (&mut contour_table, &none_contours),
            &mut placed,
            &again,
            p,
            &mut out,
            &mut diagnostics,
        );
    }
    let memo = Memo {
        joints: joint_table,
        contours: contour_table,
        fits: fit_table,
        placed,
    };
    Ok((out, diagnostics, memo, work, again.len() as u64))
}

/// Adds joint `k` of contact `c`'s edits to the chains of the plates
/// followed, as [`build_closing`] does for an accepted joint.
fn accept(accepted: &mut Accepted, tracked: &[bool], c: usize, k: u128, geometry: &JointGeometry) {
    for (plate, edit) in &geometry.edits {
        if !tracked.get(*plate).copied().unwrap_or(false) {
            continue;
        }
        accepted.edits[*plate].push(PlateEdit {
            plate: *plate,
            contact: c,
            edit: edit.clone(),
        });
        let chain = &mut accepted.keys[*plate];
        *chain = chained(*chain, c, k);
    }
}

/// Starts following plate `q` at build position `at`: the joints placed
/// on it before, accepted, as the last solve placed them.
fn follow(
    accepted: &mut Accepted,
    placed: &Placed,
    order: &[Step],
    out: &Joints,
    q: PlateId,
    at: usize,
) {
    let mut before: Vec<(u32, usize)> = placed.editors[q]
        .iter()
        .filter_map(|&c| placed.position[c].map(|pos| (pos, c)))
        .filter(|(pos, _)| (*pos as usize) < at)
        .collect();
    before.sort_unstable();
    for (pos, c) in before {
        let Step { key: k, fit, .. } = order[pos as usize];
        if !fit {
            continue;
        }
        if let Some(built) = &out.joints[c] {
            for (plate, edit) in built.geometry.edits.iter().filter(|(p, _)| *p == q) {
                accepted.edits[q].push(PlateEdit {
                    plate: *plate,
                    contact: c,
                    edit: edit.clone(),
                });
                let chain = &mut accepted.keys[q];
                *chain = chained(*chain, c, k);
            }
        }
    }
}

/// Plate `p`'s editors and contours again, after the joints `again` were
/// placed again, as [`build_closing`] gives them.
#[expect(
    clippy::too_many_arguments,
    reason = "the parts of one rebuild, borrowed apart"
)]
fn contours_again(
    model: &Model,
    contacts: &[Contact],
    (now, earlier): (&mut ContoursTable, &ContoursTable),
    placed: &mut Placed,
    again: &[usize],
    p: PlateId,
    out: &mut Joints,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let edits_p = |c: &usize| {
        out.joints[*c]
            .as_ref()
            .is_some_and(|b| b.geometry.edits.iter().any(|(q, _)| *q == p))
    };
    let mut editors: Vec<usize> = placed.editors[p]
        .iter()
        .chain(again)
        .copied()
        .filter(|c| edits_p(c))
        .collect();
    editors.sort_unstable();
    editors.dedup();
    let (Some(g), Some(gk)) = (
        model.plates.get(p).and_then(|x| x.geometry.as_ref()),
        placed.geometry[p],
    ) else {
        placed.editors[p] = editors;
        return;
    };
    let key_of = |c: usize| {
        placed.position[c]
            .map(|pos| placed.order[pos as usize].key)
            .unwrap_or(0)
    };
    let mut key = Fingerprint::new("contours");
    key.u(p as u64).k(gk);
    for &c in &editors {
        key.u(c as u64).k(key_of(c));
    }
    let key = key.finish();
    out.plate_keys[p] = Some(key);
    let mut uncounted = Work::default();
    let outcome = now.get(earlier, key, &mut uncounted, || {
        let edits: Vec<PlateEdit> = editors
            .iter()
            .filter_map(|c| out.joints[*c].as_ref().map(|b| (*c, b)))
            .flat_map(|(contact, b)| {
                b.geometry
                    .edits
                    .iter()
                    .filter(|(plate, _)| *plate == p)
                    .map(move |(plate, edit)| PlateEdit {
                        plate: *plate,
                        contact,
                        edit: edit.clone(),
                    })
            })
            .collect();
        PlateContours::with_edits(g, p, &edits).map(Arc::new)
    });
    out.contours[p] = match outcome {
        Ok(c) => Some(c),
        Err(overlap) => {
            out.failed = true;
            diagnostics.push(overlap_diagnostic(model, contacts, &overlap));
            None
        }
    };
    placed.editors[p] = editors;
}
