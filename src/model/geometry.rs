//! The two expensive steps of lowering, behind a trait: reading a geometry
//! file's plates and validating one plate's loops. Both are pure functions
//! of their inputs, so an incremental driver (`crate::engine`) answers them
//! from caches, while [`FromBytes`] computes them every time.

use std::sync::Arc;

use crate::import::{self, Format, ImportError, RawPlate};
use crate::model::lower::GeometryBytes;
use crate::model::plate::{GeometryTolerance, Loops, PlateError, PlateGeometry};

/// What became of an `import`'s file.
#[derive(Clone, Debug)]
pub enum Imported {
    /// The driver could not read the file; the reason, for the user.
    Unreadable(String),
    /// The driver did not load the file at all.
    NotLoaded,
    /// The file was read but its format reader rejected it.
    Failed(ImportError),
    /// Its plates, in file order, not yet validated. Shared, so that a
    /// cache can hand out the same list to every solve.
    Plates(Arc<Vec<RawPlate>>),
}

/// Imports and validation, as the lowering asks for them.
pub trait GeometryStage {
    /// The plates of the file imported as `path` (as written in the
    /// source), read as `format` with `scale` millimetres per file unit and
    /// the tolerances the plates will be validated with.
    fn import(
        &mut self,
        path: &str,
        format: Format,
        scale: f64,
        tol: &GeometryTolerance,
    ) -> Imported;

    /// [`PlateGeometry::new`] of `loops`; `name` only words the error.
    fn validate(
        &mut self,
        name: &str,
        loops: &Loops,
        tol: &GeometryTolerance,
    ) -> Result<PlateGeometry, PlateError>;
}

/// The non-incremental stage: imports from the bytes the driver read, and
/// validates every plate anew.
pub struct FromBytes<'a>(pub &'a GeometryBytes);

impl GeometryStage for FromBytes<'_> {
    fn import(
        &mut self,
        path: &str,
        format: Format,
        scale: f64,
        tol: &GeometryTolerance,
    ) -> Imported {
        match self.0.get(path) {
            None => Imported::NotLoaded,
            Some(Err(reason)) => Imported::Unreadable(reason.clone()),
            Some(Ok(bytes)) => match import::import_with_tolerance(format, bytes, scale, tol) {
                Ok(plates) => Imported::Plates(Arc::new(plates)),
                Err(e) => Imported::Failed(e),
            },
        }
    }

    fn validate(
        &mut self,
        name: &str,
        loops: &Loops,
        tol: &GeometryTolerance,
    ) -> Result<PlateGeometry, PlateError> {
        PlateGeometry::new(name, loops.clone(), tol)
    }
}
