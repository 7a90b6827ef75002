//! Assembly: insertion domains of contacts and the insertion vector of each
//! step (paper sections 3.3 and 4.3).
//!
//! - [`domain`]: the insertion constraints a contact contributes;
//! - [`solver`]: the exact insertion vector of a step, with its margin;
//! - [`conflict`]: why a step has no insertion vector, as a minimal set of
//!   conflicting contacts and the relaxations that would fix it.
//!
//! Pure math: nothing here knows plates, files or diagnostics.

mod candidates;
mod cells;
pub mod conflict;
pub mod domain;
mod select;
pub mod solver;
mod sphere;

#[cfg(test)]
mod solver_props;

pub use conflict::{minimal_conflict, single_relaxations};
pub use domain::Constraint;
pub use solver::{Insertion, TOLERANCE, solve};
