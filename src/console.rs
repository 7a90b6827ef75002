//! What `check`, `build` and `watch` print: each diagnostic in the chosen
//! format, the stage timings, and one summary line per solved source.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use crate::diagnostics::code;
use crate::driver::{self, Source};
use crate::engine::{Counters, DiskFiles, Engine, Snapshot};
use crate::line_index::LineIndex;
use crate::output::WriteOutcome;
use crate::output::publish::{PublishError, identity};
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

/// Prints why the artefacts of `source` were not (all) written into `dir`:
/// `error[P10xx]: …`, what was and was not written, the way out.
fn write_failed_message(source: &Source, dir: &Path, e: &PublishError) {
    let mut out = format!(
        "error[{}]: cannot write the artefacts of `{}` to `{}`: {}\n",
        e.code,
        source.display,
        dir.display(),
        e.message
    );
    if !e.written.is_empty() {
        out.push_str(&format!("  = note: up to date: {}\n", listed(&e.written)));
    }
    if !e.not_written.is_empty() {
        let what = if e.written.is_empty() {
            "nothing written"
        } else {
            "not written"
        };
        out.push_str(&format!("  = note: {what}: {}\n", listed(&e.not_written)));
    }
    out.push_str(&format!("  = help: {}\n", e.help));
    let _ = write!(std::io::stderr().lock(), "{out}");
}

/// `a, b, c and 4 more`.
fn listed(files: &[String]) -> String {
    const SHOWN: usize = 8;
    let mut s = files[..files.len().min(SHOWN)].join(", ");
    if files.len() > SHOWN {
        s.push_str(&format!(" and {} more", files.len() - SHOWN));
    }
    s
}

/// The output directories the sources of one run build into, so that two
/// of them cannot overwrite each other's artefacts (P1002). Shared by the
/// modes of one run (a `watch` keeps one for its whole life); a source may
/// build into its own directory again.
#[derive(Clone, Debug, Default)]
pub struct OutputClaims(Rc<RefCell<BTreeMap<PathBuf, PathBuf>>>);

impl OutputClaims {
    /// Claims `dir` for `source`; the source that holds it if another does.
    pub fn claim(&self, dir: &Path, source: &Path) -> Result<(), PathBuf> {
        let dir = identity(dir);
        let source_id = identity(source);
        let mut claims = self.0.borrow_mut();
        match claims.get(&dir) {
            Some(other) if *other != source_id => Err(other.clone()),
            _ => {
                claims.insert(dir, source_id);
                Ok(())
            }
        }
    }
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
        /// The directories the run's other sources build into.
        claims: OutputClaims,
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
        Mode::Build {
            output,
            watch,
            claims,
        } => {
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
            } else if let Err(other) = claims.claim(&dir, &source.path) {
                write_failed_message(
                    source,
                    &dir,
                    &PublishError {
                        code: code::OUTPUT_SHARED,
                        message: format!(
                            "`{}` already built into it in this run",
                            other.display()
                        ),
                        help: "give each source its own `output` (or build them one at a time with their own `--output`)".into(),
                        written: Vec::new(),
                        not_written: Vec::new(),
                    },
                );
                write_failed = true;
                None
            } else {
                match timings.time("write", || driver::write_artefacts(solution, source, &dir)) {
                    Ok(files) => {
                        Some(summary("built", source, solution, counts) + &written(&dir, &files))
                    }
                    Err(e) => {
                        write_failed_message(source, &dir, &e);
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
