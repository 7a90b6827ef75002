//! What `check`, `build` and `watch` print: each diagnostic in the chosen
//! format, the stage timings, and one summary line per solved source.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::driver::{self, Source};
use crate::engine::{Counters, DiskFiles, Engine, Snapshot};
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
fn write_failed_message(dir: &Path, e: &std::io::Error) {
    let _ = writeln!(
        std::io::stderr().lock(),
        "error: cannot write artefacts to `{}`: {}",
        dir.display(),
        driver::io_reason(e)
    );
}

/// What a command does with a solved source.
#[derive(Clone, Debug)]
pub enum Mode {
    /// Print only.
    Check,
    /// Write the artefacts of an error-free solve (into `output`, if
    /// given); `watch` says that the artefacts left from an earlier build
    /// are stale when it cannot replace them.
    Build {
        /// `--output`.
        output: Option<PathBuf>,
        /// Whether this is `watch`.
        watch: bool,
    },
}

/// What became of one source.
#[derive(Debug)]
pub struct Outcome {
    /// The solve.
    pub snapshot: Snapshot,
    /// Its diagnostics.
    pub counts: Counts,
    /// Whether writing the artefacts failed (an I/O error of platesd's own).
    pub write_failed: bool,
}

/// Solves `source` with `engine` and prints as `mode` asks: the
/// diagnostics, then (building) writes the artefacts, then the timings,
/// then the summary line. `timings` may already hold the source's reading.
pub fn solve(
    engine: &mut Engine,
    source: &Source,
    printer: &Printer,
    mode: &Mode,
    mut timings: Timings,
) -> Outcome {
    let before = engine.counters();
    let snapshot = engine.solve(&source.path, &source.text, &DiskFiles, &mut timings);
    let cache = engine.counters().since(&before);
    let solution = &snapshot.solution;
    let counts = printer.diagnostics(solution, source);
    let mut write_failed = false;
    let line = match mode {
        Mode::Check => Some(summary("checked", source, solution, counts)),
        Mode::Build { output, watch } => {
            let dir = driver::output_dir(
                &source.path,
                solution.model.output.as_deref(),
                output.as_deref(),
            );
            if counts.errors > 0 {
                // A stale artefact is left in place, never half-replaced
                // (ARCHITECTURE.md, "Never crash, never lie"); say so.
                let stale = if *watch && dir.join("model.json").exists() {
                    format!("; the artefacts in `{}` are stale", dir.display())
                } else {
                    String::new()
                };
                Some(format!(
                    "`{}` has {}: nothing written{stale}",
                    source.display,
                    plural(counts.errors, "error", "errors")
                ))
            } else {
                match timings.time("write", || driver::write_artefacts(solution, source, &dir)) {
                    Ok(files) => {
                        Some(summary("built", source, solution, counts) + &written(&dir, &files))
                    }
                    Err(e) => {
                        write_failed_message(&dir, &e);
                        write_failed = true;
                        None
                    }
                }
            }
        }
    };
    printer.timings(&timings, &cache);
    if let Some(line) = line {
        printer.status(&line);
    }
    Outcome {
        snapshot,
        counts,
        write_failed,
    }
}
