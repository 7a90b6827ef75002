//! The pipeline, stage after stage, as pure functions of their inputs. The
//! drivers (CLI, watcher, language server) read the files and write the
//! artefacts; everything in between happens here.

use std::time::Instant;

use crate::assembly::{Assembly, assemble};
use crate::diagnostics::{self, Diagnostic};
use crate::model::{self, GeometryBytes, Model};
use crate::syntax::{self, ast};
use crate::topology::{self, Contact};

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
    /// The contacts between plates (topology stage), when every plate has
    /// a valid geometry; sorted by (a, b).
    pub contacts: Option<Vec<Contact>>,
    /// The steps and their insertion vectors (assembly stage), when the
    /// stages before it reported no error: assembling a model with broken
    /// names or values would only report consequences of those errors.
    pub assembly: Option<Assembly>,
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
    let contacts = model.geometry_complete().then(|| {
        let plates: Vec<Option<&crate::model::PlateGeometry>> =
            model.plates.iter().map(|p| p.geometry.as_ref()).collect();
        timings.time("topology", || topology::detect(&plates, &model.tolerance))
    });
    let assembly = match &contacts {
        Some(contacts) if !diagnostics.iter().any(Diagnostic::is_error) => {
            let (assembly, found) = timings.time("assembly", || assemble(&model, contacts));
            diagnostics.extend(found);
            Some(assembly)
        }
        _ => None,
    };
    diagnostics::sort(&mut diagnostics);
    Solution {
        file: parsed.file,
        model,
        contacts,
        assembly,
        diagnostics,
    }
}
