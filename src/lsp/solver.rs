//! The seam between the server and whatever solves a source.
//!
//! The server programs against [`Solver::solve`], [`Files`] and [`Snapshot`]
//! only, which are exactly the API of the incremental engine (`src/engine/`,
//! written on another branch). Until it lands, [`pipeline`] implements them
//! with the non-incremental pipeline. Swapping the engine in is this one
//! line:
//!
//! ```text
//! pub use pipeline::{Files, Snapshot, Solver};
//!   becomes
//! pub use crate::engine::{Engine as Solver, Files, Snapshot};
//! ```
//!
//! (and `pipeline` may then be deleted).

pub use pipeline::{Files, Snapshot, Solver};

/// The non-incremental stand-in for the engine: parse, read the imports
/// through [`Files`] relative to the source's directory (as
/// `driver::read_geometry` does from disk), solve.
pub mod pipeline {
    use std::path::{Path, PathBuf};
    use std::sync::Arc;

    use crate::driver;
    use crate::lsp::convert::normalize;
    use crate::model::GeometryBytes;
    use crate::solve::{self, Solution, Timings};

    /// Where a solve reads the geometry files a source imports: the language
    /// server reads the editor's open buffers first, then the disk.
    pub trait Files {
        /// The bytes of the file at `path` (absolute), or why they cannot be
        /// read (a sentence for a diagnostic).
        fn read(&self, path: &Path) -> Result<Vec<u8>, String>;
    }

    /// What one solve knows about a source.
    #[derive(Clone, Debug)]
    pub struct Snapshot {
        /// The solution.
        pub solution: Arc<Solution>,
        /// The absolute paths of the geometry files the source imports
        /// (whether they could be read or not): a change to one of them
        /// makes the solution stale.
        pub dependencies: Vec<PathBuf>,
    }

    /// Solves sources from scratch, each time.
    #[derive(Debug, Default)]
    pub struct Solver {
        // The engine keeps its caches here; the pipeline has none.
        _private: (),
    }

    impl Solver {
        /// A solver with empty caches.
        pub fn new() -> Solver {
            Solver::default()
        }

        /// Solves the source `text` of the file `path` (absolute; imports
        /// are relative to its directory), reading geometry through `files`.
        pub fn solve(
            &mut self,
            path: &Path,
            text: &str,
            files: &dyn Files,
            timings: &mut Timings,
        ) -> Snapshot {
            let parsed = solve::parse(text, timings);
            let base = driver::base_dir(path);
            let mut geometry = GeometryBytes::new();
            let mut dependencies = Vec::new();
            timings.time("read-geometry", || {
                for (import, _) in &parsed.imports {
                    if geometry.contains_key(import) {
                        continue;
                    }
                    let full = normalize(&base.join(import));
                    geometry.insert(import.clone(), files.read(&full));
                    dependencies.push(full);
                }
            });
            let solution = solve::solve(parsed, &geometry, timings);
            Snapshot {
                solution: Arc::new(solution),
                dependencies,
            }
        }
    }
}
