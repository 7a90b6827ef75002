//! Assembly (paper sections 4.2–4.3): steps from the sequence, insertion
//! domains per contact, and the exact insertion vector of each step.
//!
//! - [`steps`]: the steps of a sequence, in the paper's order;
//! - [`contact_domains`]: the default insertion domain of each contact type;
//! - [`constraint`]: the insertion constraints a domain is made of;
//! - [`solver`]: the exact insertion vector of a step, with its margin;
//! - [`conflict`]: why a step has no insertion vector, as a minimal set of
//!   conflicting contacts and the relaxations that would fix it;
//! - [`plan`]: the order of the modules written `auto` (disassembly
//!   planning);
//! - `closing`: what a step closing some contacts admits, asked by the
//!   stage and the planner alike;
//! - [`insertion`]: the stage itself, and its diagnostics.
//!
//! The solver, its constraints and the conflict search are pure math: they
//! know nothing of plates, files or diagnostics.

mod candidates;
mod cells;
mod closing;
pub mod conflict;
pub mod constraint;
pub mod contact_domains;
pub mod insertion;
mod margin;
pub mod plan;
pub mod preflight;
mod select;
pub mod solver;
mod sphere;
pub mod steps;

#[cfg(test)]
mod solver_props;

pub use conflict::{minimal_conflict, single_relaxations};
pub use constraint::Constraint;
pub use insertion::{Assembly, SolvedStep, assemble};
pub use solver::{Insertion, TOLERANCE, solve};
