//! The pipeline, stage after stage, as pure functions of their inputs. The
//! drivers (CLI, watcher, language server) read the files and write the
//! artefacts; everything in between happens here.

use std::time::Instant;

use crate::diagnostics::{self, Diagnostic};
use crate::model::{self, GeometryBytes, Model};
use crate::syntax::{self, ast};

/// Wall-clock time spent in each stage, in order, for `--timings`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings {
    /// (stage, milliseconds)
    pub stages: Vec<(&'static str, f64)>,
}

impl Timings {
    /// Runs `f` and records its duration under `stage`.
    pub fn time<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.stages
            .push((stage, start.elapsed().as_secs_f64() * 1000.0));
        out
    }
}

/// A parsed source: the first stage's result, from which the driver learns
/// which geometry files to read.
#[derive(Clone, Debug)]
pub struct Parsed {
    /// The syntax tree.
    pub file: ast::File,
    /// Syntax errors.
    pub diagnostics: Vec<Diagnostic>,
    /// The geometry files to read: (path as written, span of the path).
    pub imports: Vec<(String, diagnostics::Span)>,
}

/// Parses `text`.
pub fn parse(text: &str, timings: &mut Timings) -> Parsed {
    let parsed = timings.time("parse", || syntax::parse(text));
    let imports = model::imports(&parsed.file);
    Parsed {
        file: parsed.file,
        diagnostics: parsed.diagnostics,
        imports,
    }
}

/// Everything the pipeline knows about one source.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The syntax tree.
    pub file: ast::File,
    /// The lowered model (as complete as the errors allow).
    pub model: Model,
    /// Every diagnostic, sorted by position.
    pub diagnostics: Vec<Diagnostic>,
}

impl Solution {
    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Lowers a parsed source with the bytes of its geometry files.
pub fn solve(parsed: Parsed, geometry: &GeometryBytes, timings: &mut Timings) -> Solution {
    let (model, lower_diagnostics) = timings.time("model", || model::lower(&parsed.file, geometry));
    let mut diagnostics = parsed.diagnostics;
    diagnostics.extend(lower_diagnostics);
    diagnostics::sort(&mut diagnostics);
    Solution {
        file: parsed.file,
        model,
        diagnostics,
    }
}
