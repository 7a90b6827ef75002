//! Explaining a step without insertion vector (paper section 4.3: "if the
//! intersection of the constraints returns no result for one assembly step,
//! the solver asks the user to modify one of the solver inputs"). We say
//! which contacts conflict and which single contact, relaxed, would fix the
//! step.

use super::constraint::Constraint;
use super::solver::{Insertion, solve_all};

fn feasible(groups: &[Vec<Constraint>], chosen: &[usize]) -> bool {
    solve_all(chosen.iter().flat_map(|&g| &groups[g])).is_some()
}

/// Deletion filter: given the constraint groups of a step's contacts (one
/// group per contact) whose intersection is empty, a minimal subset of group
/// indices whose intersection is still empty (removing any one of them makes
/// it feasible), ascending. Deterministic: groups are tried for removal in
/// index order. Empty when the step is in fact feasible.
///
/// A group that is infeasible on its own (two different forced directions,
/// or a malformed constraint) comes back alone.
///
/// Cost: `groups.len() + 1` solves.
pub fn minimal_conflict(groups: &[Vec<Constraint>]) -> Vec<usize> {
    deletion_filter(groups.len(), |chosen| feasible(groups, chosen))
}

/// The deletion filter itself, for any notion of feasibility of a subset of
/// `n` groups (the assembly stage reconciles measured equalities first):
/// a minimal infeasible subset, ascending; empty when all `n` together are
/// feasible. `feasible` must be monotone: dropping groups never makes a
/// feasible subset infeasible.
pub fn deletion_filter(n: usize, feasible: impl Fn(&[usize]) -> bool) -> Vec<usize> {
    let mut kept: Vec<usize> = (0..n).collect();
    if feasible(&kept) {
        return Vec::new();
    }
    // Invariant: `kept` is infeasible. Removing only keeps it that way, and
    // since dropping constraints can only enlarge an intersection, a group
    // whose removal made a superset of the final set feasible also makes the
    // final set feasible: the result is minimal.
    let mut i = 0;
    while i < kept.len() {
        let trial: Vec<usize> = kept.iter().copied().filter(|&g| g != kept[i]).collect();
        if feasible(&trial) {
            i += 1;
        } else {
            kept = trial;
        }
    }
    kept
}

/// For an infeasible step: each single group whose removal makes the rest
/// feasible, with the insertion vector and margin then obtained, in index
/// order. (On a feasible step every group qualifies.)
///
/// Cost: `groups.len()` solves.
pub fn single_relaxations(groups: &[Vec<Constraint>]) -> Vec<(usize, Insertion)> {
    (0..groups.len())
        .filter_map(|skip| {
            let rest = groups
                .iter()
                .enumerate()
                .filter(move |&(g, _)| g != skip)
                .flat_map(|(_, group)| group);
            solve_all(rest).map(|ins| (skip, ins))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vector3;

    fn half(x: f64, y: f64, z: f64) -> Constraint {
        Constraint::HalfSpace {
            normal: Vector3::new(x, y, z),
        }
    }

    #[test]
    fn a_trapped_plate() {
        // Contact 1 (a narrow cone around +x) conflicts both with contact 3
        // (the hemisphere around −x) and with contact 2 (a forced direction
        // near +y); contact 0 is harmless.
        let groups = vec![
            vec![half(0.0, 0.0, 1.0)],
            vec![Constraint::Cone {
                axis: Vector3::x(),
                half_angle: 0.5,
            }],
            vec![Constraint::Direction(Vector3::new(0.0, 1.0, 0.1))],
            vec![half(-1.0, 0.0, 0.0)],
        ];
        // Index order: 0 and then 2 are dropped, {1, 3} remains.
        assert_eq!(minimal_conflict(&groups), vec![1, 3]);
        let fixes = single_relaxations(&groups);
        assert_eq!(fixes.iter().map(|f| f.0).collect::<Vec<_>>(), vec![1]);
        // Without contact 1 the forced direction is the answer, touching the
        // −x hemisphere's boundary.
        assert_eq!(fixes[0].1.vector, Vector3::new(0.0, 1.0, 0.1).normalize());
        assert_eq!(fixes[0].1.margin, 0.0);
    }

    #[test]
    fn feasible_step_has_no_conflict() {
        let groups = vec![vec![half(0.0, 0.0, 1.0)], vec![half(1.0, 0.0, 0.0)]];
        assert!(minimal_conflict(&groups).is_empty());
        assert_eq!(single_relaxations(&groups).len(), 2);
    }

    #[test]
    fn self_contradictory_contact_stands_alone() {
        let groups = vec![
            vec![half(0.0, 0.0, 1.0)],
            vec![
                Constraint::Direction(Vector3::x()),
                Constraint::Direction(Vector3::y()),
            ],
        ];
        assert_eq!(minimal_conflict(&groups), vec![1]);
        assert_eq!(single_relaxations(&groups).len(), 1);
    }

    #[test]
    fn three_way_conflict_is_minimal() {
        // Any two of these cones overlap; all three do not.
        let cone = |x: f64, y: f64| Constraint::Cone {
            axis: Vector3::new(x, y, 0.0),
            half_angle: 1.1,
        };
        let groups = vec![
            vec![cone(1.0, 0.0)],
            vec![half(0.0, 0.0, 1.0)],
            vec![cone(-0.5, 0.866)],
            vec![cone(-0.5, -0.866)],
        ];
        let conflict = minimal_conflict(&groups);
        assert_eq!(conflict, vec![0, 2, 3]);
        for skip in &conflict {
            let rest: Vec<Vec<Constraint>> = conflict
                .iter()
                .filter(|g| *g != skip)
                .map(|&g| groups[g].clone())
                .collect();
            assert!(minimal_conflict(&rest).is_empty());
        }
    }
}
