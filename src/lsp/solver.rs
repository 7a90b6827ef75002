//! The seam between the server and what solves a source: the incremental
//! engine (`src/engine/`). The server programs against [`Solver::solve`],
//! [`Files`] and [`Snapshot`] only, so that a keystroke in a comment
//! recomputes nothing after parsing, and a joint parameter edit recomputes
//! no contact.

pub use crate::engine::{Engine as Solver, Files, Snapshot};
