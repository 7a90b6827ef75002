//! What a step that closes some contacts admits (paper section 4.3): the
//! insertion domain of each contact given its moving plate, the
//! constraints they make together (facing slidable contacts merged into a
//! plane, equalities reconciled), the step's insertion vector and its
//! minimal conflict.
//!
//! Shared by the stage (`insertion`) and the planner (`plan`), which asks
//! the same questions of steps it only tries; neither depends on the other
//! through it.

use crate::assembly::conflict::deletion_filter;
use crate::assembly::constraint::Constraint;
use crate::assembly::contact_domains::{
    default_domain_along, reconcile_equalities, written_domain,
};
use crate::assembly::solver::{Insertion, solve};
use crate::geometry::Vector3;
use crate::model::{ContactAction, ContactType, Model, PlateGeometry, PlateId};
use crate::topology::Contact;
use crate::topology::sweep::{Pieces, first_obstruction_cached};

/// What every step of a model shares: the model, its contacts and
/// plates, and which `contact` statement speaks of each contact.
pub(super) struct Context<'a> {
    pub model: &'a Model,
    pub contacts: &'a [Contact],
    pub plates: Vec<Option<&'a PlateGeometry>>,
    pub decl_of: Vec<Option<usize>>,
    /// Per contact: the chosen travel of plate `a` relative to `b` of an
    /// `intersecting` contact (see [`crate::joints::crossings`]).
    pub crossings: Vec<Option<Vector3>>,
}

impl Context<'_> {
    /// The constraint groups of a step's `closed` contacts (each with its
    /// moving plate) and whether each may slide along its zone.
    pub(super) fn groups(
        &self,
        closed: &[(usize, PlateId)],
    ) -> (Vec<(Vec<Constraint>, bool)>, Vec<bool>) {
        let groups: Vec<(Vec<Constraint>, bool)> = closed
            .iter()
            .map(|&(c, moving)| domain(self, c, moving))
            .collect();
        let slidable = closed
            .iter()
            .zip(&groups)
            .map(|(&(c, _), (_, written))| {
                !written && self.contacts[c].kind != ContactType::SideToFace
            })
            .collect();
        (groups, slidable)
    }

    /// The insertion vector of a step closing `closed` (each contact with
    /// its moving plate), as the stage computes it; `None` when there is
    /// none.
    pub fn insertion(&self, closed: &[(usize, PlateId)]) -> Option<Insertion> {
        let (groups, slidable) = self.groups(closed);
        let only: Vec<Vec<Constraint>> = groups.into_iter().map(|(g, _)| g).collect();
        feasible(
            &only,
            &slidable,
            &all_but(only.len(), None),
            self.model.tolerance.angle,
        )
    }

    /// The contacts of `closed` (indices into it) that conflict, as a
    /// minimal set: dropping any one of them leaves a direction.
    pub fn conflict(&self, closed: &[(usize, PlateId)]) -> Vec<usize> {
        let (groups, slidable) = self.groups(closed);
        let only: Vec<Vec<Constraint>> = groups.into_iter().map(|(g, _)| g).collect();
        let angle = self.model.tolerance.angle;
        deletion_filter(only.len(), |chosen| {
            feasible(&only, &slidable, chosen, angle).is_some()
        })
    }

    /// [`Context::obstruction`] with the plates' convex pieces kept in
    /// `pieces` across calls.
    pub fn obstruction_cached(
        &self,
        moving: &[PlateId],
        fixed: &[PlateId],
        v: Vector3,
        pieces: &mut Pieces,
    ) -> Option<usize> {
        let with = |ps: &[PlateId]| -> Vec<(usize, &PlateGeometry)> {
            ps.iter()
                .filter_map(|&p| self.plates[p].map(|g| (p, g)))
                .collect()
        };
        let fixed_geoms = with(fixed);
        first_obstruction_cached(
            &with(moving),
            &fixed_geoms,
            v,
            &self.model.tolerance,
            pieces,
        )
        .and_then(|hit| fixed.iter().position(|&p| p == fixed_geoms[hit].0))
    }
}

/// The domain of one contact in one step, given its moving plate: its
/// written constraint, or its type's default.
pub(super) fn domain(ctx: &Context<'_>, c: usize, moving: PlateId) -> (Vec<Constraint>, bool) {
    let (model, contacts, plates) = (ctx.model, ctx.contacts, &ctx.plates);
    let written = ctx.decl_of[c].and_then(|d| match &model.contacts[d].action {
        ContactAction::Keep {
            insertion: Some(w), ..
        } => Some(w),
        _ => None,
    });
    match written {
        Some(w) => (written_domain(w), true),
        None => (
            default_domain_along(&contacts[c], moving, plates, ctx.crossings[c]),
            false,
        ),
    }
}

/// The constraints of a step from the `chosen` groups of its contacts: opposite half-spaces of contacts that may slide along their zone
/// become one plane, and measured equalities are reconciled.
///
/// Two such contacts facing each other (a wall slid between two parallel
/// walls, a plate between two others) leave an arc of directions, the
/// paper's "bidimensional" locus (section 3.3): the step is then solved on
/// that arc, and its margin measured along it, rather than reported as a
/// margin of 0 on a sphere. A through-tenon (`side_to_face`) cannot slide
/// along its mortise, so its approach half-space stays strict; so does any
/// constraint written in the file.
pub(super) fn prepared(
    groups: &[Vec<Constraint>],
    slidable: &[bool],
    chosen: &[usize],
    angle: f64,
) -> Vec<Constraint> {
    let mut included = vec![false; groups.len()];
    for &i in chosen {
        if let Some(x) = included.get_mut(i) {
            *x = true;
        }
    }
    // Every half-space of a slidable contact, as (group, index, normal).
    let halves: Vec<(usize, usize, Vector3)> = groups
        .iter()
        .enumerate()
        .filter(|(i, _)| included[*i] && slidable[*i])
        .flat_map(|(i, g)| {
            g.iter().enumerate().filter_map(move |(k, c)| match c {
                Constraint::HalfSpace { normal } => Some((i, k, normal.normalize())),
                _ => None,
            })
        })
        .collect();
    // A half-space facing another group's within the angle tolerance
    // becomes a plane (the cosine computed once, not per pair).
    let opposite = -angle.cos();
    let merged: std::collections::HashSet<(usize, usize)> = facing(&halves, opposite)
        .into_iter()
        .map(|h| (halves[h].0, halves[h].1))
        .collect();
    let mut flat: Vec<Constraint> = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        if !included[i] {
            continue;
        }
        for (k, c) in g.iter().enumerate() {
            match c {
                Constraint::HalfSpace { normal } if merged.contains(&(i, k)) => {
                    flat.push(Constraint::Plane { normal: *normal })
                }
                _ => flat.push(*c),
            }
        }
    }
    reconcile_equalities(&flat, angle)
}

/// The half-spaces of `halves` (group, index, unit normal) that face one
/// of another group: `n · m <= opposite` for some `m` of another group.
///
/// Unit normals are bucketed on a grid of cells as wide as the largest
/// distance between `m` and `−n` that the test allows, so that each is
/// tested against the normals in the 27 cells around its opposite only:
/// testing every pair took time growing with the square of a step's
/// contacts (a module of 8,000 plates set onto another closes 16,000).
fn facing(halves: &[(usize, usize, Vector3)], opposite: f64) -> Vec<usize> {
    // |m + n|² = 2 + 2 n·m for unit vectors: the test is a distance.
    let reach = (2.0 + 2.0 * opposite).max(0.0).sqrt();
    if !reach.is_finite() {
        return Vec::new();
    }
    let cell = (reach * (1.0 + 1e-6) + 1e-9).max(1e-6);
    let at = |v: &Vector3| v.map(|c| (c / cell).floor() as i64);
    let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> =
        std::collections::HashMap::new();
    for (h, (_, _, n)) in halves.iter().enumerate() {
        // A non-finite normal faces nothing (its dot products are NaN).
        if n.iter().all(|c| c.is_finite()) {
            let c = at(n);
            grid.entry((c.x, c.y, c.z)).or_default().push(h);
        }
    }
    let mut out = Vec::new();
    for (h, (i, _, n)) in halves.iter().enumerate() {
        if !n.iter().all(|c| c.is_finite()) {
            continue;
        }
        let c = at(&-n);
        let found = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dz| {
                    grid.get(&(c.x + dx, c.y + dy, c.z + dz))
                        .is_some_and(|cell| {
                            cell.iter().any(|&g| {
                                let (j, _, m) = &halves[g];
                                j != i && n.dot(m) <= opposite
                            })
                        })
                })
            })
        });
        if found {
            out.push(h);
        }
    }
    out
}

/// The step's insertion from its `chosen` groups.
pub(super) fn feasible(
    groups: &[Vec<Constraint>],
    slidable: &[bool],
    chosen: &[usize],
    angle: f64,
) -> Option<Insertion> {
    solve(&prepared(groups, slidable, chosen, angle))
}

/// Every group but `skip`.
pub(super) fn all_but(n: usize, skip: Option<usize>) -> Vec<usize> {
    (0..n).filter(|&i| Some(i) != skip).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// What `facing` replaced: every pair tested.
    fn every_pair(halves: &[(usize, usize, Vector3)], opposite: f64) -> Vec<usize> {
        (0..halves.len())
            .filter(|&h| {
                let (i, _, n) = &halves[h];
                halves
                    .iter()
                    .any(|(j, _, m)| j != i && n.dot(m) <= opposite)
            })
            .collect()
    }

    fn unit() -> impl Strategy<Value = Vector3> {
        // Few distinct values, so that normals often face within the
        // tolerance, or just miss it.
        let c = prop_oneof![Just(0.0), Just(1.0), Just(-1.0), -1.0..1.0f64];
        (c.clone(), c.clone(), c).prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
    }

    proptest! {
        #![proptest_config(crate::proptest_support::default())]
        #[test]
        fn facing_half_spaces_are_those_of_every_pair(
            normals in proptest::collection::vec((0..6usize, unit()), 0..40),
            angle in prop_oneof![Just(0.0), Just(0.5f64.to_radians()), 0.0..3.2f64],
        ) {
            let halves: Vec<(usize, usize, Vector3)> =
                normals.iter().enumerate().map(|(k, &(g, n))| (g, k, n)).collect();
            let opposite = -angle.cos();
            prop_assert_eq!(facing(&halves, opposite), every_pair(&halves, opposite));
        }
    }

    #[test]
    fn a_layer_set_on_another_merges_nothing_and_two_walls_face() {
        // 2,000 contacts all pushing up: none faces another.
        let up: Vec<(usize, usize, Vector3)> = (0..2000).map(|g| (g, 0, Vector3::z())).collect();
        assert!(facing(&up, -0.5f64.to_radians().cos()).is_empty());
        // Two walls a hair off parallel (within 0.5°) face; the NaN does not.
        let walls = vec![
            (0, 0, Vector3::x()),
            (1, 0, -Vector3::new(1.0, 0.005, 0.0).normalize()),
            (2, 0, Vector3::new(f64::NAN, 0.0, 0.0)),
        ];
        assert_eq!(facing(&walls, -0.5f64.to_radians().cos()), vec![0, 1]);
    }
}
