//! Writing a document's artefacts from one of its solves, beside the source
//! (`<stem>.out`, or the file's `output`), exactly as `platesd build` does.
//!
//! Never from a model with errors: the driver refuses, and the user is told
//! that the artefacts on disk are stale rather than silently left with them.

use std::path::Path;
use std::sync::Mutex;

use serde_json::{Value, json};

use crate::driver::{self, Source};
use crate::output::WriteOutcome;
use crate::solve::Solution;

/// Writes run one at a time: two documents may share an output directory
/// (`output "…";`), and the writer's temporary names are per file, not per
/// writer.
static WRITING: Mutex<()> = Mutex::new(());

/// What became of a request to write artefacts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Written (only changed files are rewritten).
    Written {
        /// The source's file name.
        name: String,
        /// The output directory.
        dir: String,
        /// Files rewritten.
        written: usize,
        /// Files already up to date.
        unchanged: usize,
    },
    /// Not written: the model has errors.
    Stale {
        /// The source's file name.
        name: String,
        /// How many errors.
        errors: usize,
    },
    /// Writing failed.
    Failed(String),
}

impl Outcome {
    /// The sentence for the user.
    pub fn message(&self) -> String {
        match self {
            Outcome::Written {
                name,
                dir,
                written,
                unchanged,
            } => format!("built `{name}` → {dir} ({written} written, {unchanged} unchanged)"),
            Outcome::Stale { name, errors } => format!(
                "`{name}` has {errors} {}: nothing written, its artefacts are stale",
                if *errors == 1 { "error" } else { "errors" }
            ),
            Outcome::Failed(reason) => reason.clone(),
        }
    }

    /// The answer to `platesd.build`: the message, or
    /// `{"message", "ok": false}` when nothing was written (editors/README.md).
    pub fn reply(&self) -> Value {
        match self {
            Outcome::Written { .. } => Value::String(self.message()),
            _ => json!({"message": self.message(), "ok": false}),
        }
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// [`Outcome::Stale`] if `solution` has errors: then nothing may be written.
pub fn stale(solution: &Solution, path: &Path) -> Option<Outcome> {
    let errors = solution.diagnostics.iter().filter(|d| d.is_error()).count();
    (errors > 0).then(|| Outcome::Stale {
        name: file_name(path),
        errors,
    })
}

/// Writes the artefacts of `solution`, solved from `text`, the source of the
/// file `path`. Blocking (file I/O): run it on the blocking pool.
pub fn write(solution: &Solution, path: &Path, text: &str) -> Outcome {
    if let Some(stale) = stale(solution, path) {
        return stale;
    }
    let name = file_name(path);
    let dir = driver::output_dir(path, solution.model.output.as_deref(), None);
    let source = Source {
        path: path.to_path_buf(),
        display: name.clone(),
        text: text.to_string(),
    };
    // A panic in an earlier write poisons the lock but leaves nothing to
    // repair: each write starts afresh.
    let _guard = WRITING.lock().unwrap_or_else(|p| p.into_inner());
    match driver::write_artefacts(solution, &source, &dir) {
        Ok(files) => {
            let written = files
                .iter()
                .filter(|(_, o)| *o == WriteOutcome::Written)
                .count();
            Outcome::Written {
                name,
                dir: dir.display().to_string(),
                written,
                unchanged: files.len() - written,
            }
        }
        Err(e) => Outcome::Failed(format!(
            "cannot write the artefacts of `{name}` to `{}`: {e}",
            dir.display(),
        )),
    }
}
