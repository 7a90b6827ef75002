//! The solver's answer, an insertion vector with its margin, and the
//! rounding allowances that every part of the solver shares (constraints,
//! candidates, selection). A leaf: it depends on nothing else of the
//! assembly, so the modules that share these do not depend on one another
//! for them.

use crate::geometry::Vector3;

/// How far (radians, or cosine for planes) a vector may miss a constraint and
/// still satisfy it. An insertion domain that only touches a boundary, such
/// as two opposite hemispheres, is then reliably feasible with margin 0
/// instead of flickering with rounding.
pub const TOLERANCE: f64 = 1e-9;

/// The insertion vector of a step and how much room it leaves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Insertion {
    /// Unit insertion vector.
    pub vector: Vector3,
    /// Smallest angular margin (radians) of `vector` to the boundary of any
    /// inequality constraint, never negative; π when there is no inequality.
    pub margin: f64,
}

/// Margins closer than this (radians) count as equal. It only has to cover
/// rounding noise, so it is far below [`TOLERANCE`]: a tie never costs more
/// than 1e-12 rad of margin.
pub const TIE: f64 = 1e-12;

/// Rounding allowance of a cosine test (dot products of unit vectors are
/// good to a few 1e-16); candidates it lets through are checked exactly.
pub const COS_SLACK: f64 = 1e-14;
