//! What `check`, `build` and `watch` print: each diagnostic in the chosen
//! format, the stage timings, and one summary line per solved source.

use std::io::Write;
use std::path::Path;

use crate::driver::{self, Source};
use crate::engine::Counters;
use crate::line_index::LineIndex;
use crate::output::WriteOutcome;
use crate::render::{self, MessageFormat};
use crate::solve::{Solution, Timings};

/// How a solving command prints.
#[derive(Clone, Copy, Debug)]
pub struct Printer {
    /// Human diagnostics on stderr, or JSON lines on stdout.
    pub format: MessageFormat,
    /// Errors only: no warnings, no summary.
    pub quiet: bool,
    /// Print `timing:` lines to stderr.
    pub timings: bool,
}

/// How many errors and warnings a solution has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Errors.
    pub errors: usize,
    /// Warnings.
    pub warnings: usize,
}

/// `1 plate`, `2 plates`.
pub fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

impl Printer {
    /// Prints the diagnostics of `solution` (warnings only when not quiet)
    /// and returns their counts.
    pub fn diagnostics(&self, solution: &Solution, source: &Source) -> Counts {
        let index = LineIndex::new(&source.text);
        let mut counts = Counts::default();
        for d in &solution.diagnostics {
            if d.is_error() {
                counts.errors += 1;
            } else {
                counts.warnings += 1;
                if self.quiet {
                    continue;
                }
            }
            match self.format {
                MessageFormat::Human => {
                    let _ = write!(
                        std::io::stderr().lock(),
                        "{}",
                        render::human(d, &source.display, &source.text)
                    );
                }
                MessageFormat::Json => {
                    let _ = writeln!(
                        std::io::stdout().lock(),
                        "{}",
                        render::json(d, &source.display, &source.text, &index)
                    );
                }
            }
        }
        counts
    }

    /// The `timing:` lines of one solve: each stage, then what the caches
    /// gave (`timing: cache parse=run lower=run …`, see [`Counters`]).
    pub fn timings(&self, timings: &Timings, cache: &Counters) {
        if !self.timings {
            return;
        }
        let mut err = std::io::stderr().lock();
        for (stage, ms) in &timings.stages {
            let _ = writeln!(err, "timing: {stage} {ms:.3} ms");
        }
        let _ = writeln!(err, "timing: cache {cache}");
    }

    /// A summary or status line, on stderr, unless quiet or printing JSON.
    pub fn status(&self, line: &str) {
        if !self.quiet && self.format == MessageFormat::Human {
            let _ = writeln!(std::io::stderr().lock(), "{line}");
        }
    }
}

/// `checked `m.plates`: 6 plates, 0 errors, 1 warning` (`verb` first).
pub fn summary(verb: &str, source: &Source, solution: &Solution, counts: Counts) -> String {
    format!(
        "{verb} `{}`: {}, {}, {}",
        source.display,
        plural(solution.model.plates.len(), "plate", "plates"),
        plural(counts.errors, "error", "errors"),
        plural(counts.warnings, "warning", "warnings"),
    )
}

/// ` → DIR (1 written, 1 unchanged)`, after a build's summary.
pub fn written(dir: &Path, written: &[(String, WriteOutcome)]) -> String {
    let changed = written
        .iter()
        .filter(|(_, o)| *o == WriteOutcome::Written)
        .count();
    format!(
        " → {} ({} written, {} unchanged)",
        dir.display(),
        changed,
        written.len() - changed
    )
}

/// Prints `error: cannot write artefacts to DIR: reason`.
pub fn write_failed(dir: &Path, e: &std::io::Error) {
    let _ = writeln!(
        std::io::stderr().lock(),
        "error: cannot write artefacts to `{}`: {}",
        dir.display(),
        driver::io_reason(e)
    );
}
