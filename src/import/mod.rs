//! Geometry import: the bytes of a geometry file to raw plates (pairs of
//! loops), one reader per format. Pure: the driver reads the file.
//!
//! A problem with the file as a whole (not UTF-8, bad syntax, a bad number,
//! a size limit) is an [`ImportError`] and yields no plate. A problem with
//! one plate's shape is that plate's [`PlateError`], so that one bad plate
//! does not hide the others; [`PlateGeometry::new`](crate::model::plate::PlateGeometry::new)
//! then checks the loops that were recovered.

use std::fmt;

use crate::diagnostics::{Code, code};
use crate::model::plate::{GeometryTolerance, Loops, PlateError};

mod json;
mod mesh;
mod obj;
mod xml;

/// Size limits. They keep a malformed or hostile file from exhausting
/// memory or time, with a clear error (P0901) rather than a crash.
pub mod limits {
    /// Largest geometry file, in bytes: the readers hold the whole document
    /// in memory, several times its size. A million XML plates take ~1 GB.
    pub const MAX_FILE_BYTES: usize = 1 << 30;
    /// Most plates in one file: a hundred times the largest buildings the
    /// toolchain is meant for (tens of thousands of plates), while a plate's
    /// validated geometry (~1 KB) keeps memory near a gigabyte.
    pub const MAX_PLATES: usize = 1_000_000;
    /// Most vertices in one loop. Real outlines, joints included, have
    /// hundreds; a loop this long is a discretised curve, which the plate
    /// hypothesis excludes (paper, section 3.1: no curved edges), and the
    /// checks on it would run for seconds.
    pub const MAX_LOOP_VERTICES: usize = 100_000;
    /// Most holes in one plate, for the same reason (each hole is compared
    /// with every other one).
    pub const MAX_HOLES: usize = 10_000;
    /// Most faces in one OBJ object: a triangulated plate whose loops are at
    /// the vertex limit has about four faces per outline vertex.
    pub const MAX_OBJ_FACES: usize = 4 * MAX_LOOP_VERTICES;
    /// The largest coordinate magnitude read, in millimetres. Far beyond
    /// any building, and far below the square root of the largest float
    /// (1.3e154), so that the areas, cross products and volumes of the
    /// checks stay finite: `1e308` made them `inf` and `NaN` (issue 14).
    pub const MAX_COORDINATE_MM: f64 = 1e100;
}

/// A geometry file format, chosen by the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// The IBOIS polyline-pair XML: consecutive `<Polyline>` pairs, bottom
    /// then top, one pair per plate.
    Xml,
    /// Wavefront OBJ: each object (`o`) or group (`g`) one closed planar-faced
    /// polyhedron; n-gons or triangles, holes allowed. Of the two parallel
    /// faces found, the top is the one whose outward normal has the larger
    /// z component (then y, then x).
    Obj,
    /// The platesd JSON plate list: `{"plates": [{"name", "top", "bottom",
    /// "holes"}]}`.
    Json,
}

impl Format {
    /// The format of a path by its extension, case-insensitive (`.xml`,
    /// `.obj`, `.json`); `None` for any other extension or none.
    pub fn from_path(path: &str) -> Option<Format> {
        let ext = std::path::Path::new(path).extension()?.to_str()?;
        match ext.to_ascii_lowercase().as_str() {
            "xml" => Some(Format::Xml),
            "obj" => Some(Format::Obj),
            "json" => Some(Format::Json),
            _ => None,
        }
    }

    /// The extension, lower case, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Xml => "xml",
            Format::Obj => "obj",
            Format::Json => "json",
        }
    }
}

/// One plate as read from a file, not yet validated.
#[derive(Clone, Debug, PartialEq)]
pub struct RawPlate {
    /// The name the file gives the plate (OBJ object or group, JSON `name`).
    pub id: Option<String>,
    /// 1-based line in the geometry file where the plate starts.
    pub line: Option<u32>,
    /// The plate's loops, or why they could not be recovered.
    pub loops: Result<Loops, PlateError>,
}

/// Why a geometry file could not be read at all.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ImportError {
    /// P0402 (malformed), P0409 (no plate) or P0901 (a limit).
    pub code: Code,
    /// What is wrong, and where in the file's structure.
    pub message: String,
    /// 1-based line in the geometry file, where known.
    pub line: Option<u32>,
    /// 1-based column (in characters), where known.
    pub column: Option<u32>,
}

impl ImportError {
    pub(crate) fn new(code: Code, message: impl Into<String>) -> Self {
        ImportError {
            code,
            message: message.into(),
            line: None,
            column: None,
        }
    }

    pub(crate) fn malformed(message: impl Into<String>) -> Self {
        ImportError::new(code::GEOMETRY_MALFORMED, message)
    }

    pub(crate) fn at(mut self, line: u32, column: u32) -> Self {
        self.line = Some(line);
        self.column = Some(column);
        self
    }

    pub(crate) fn at_line(mut self, line: u32) -> Self {
        self.line = Some(line);
        self
    }
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.code, self.message)?;
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, " (line {l}, column {c})"),
            (Some(l), None) => write!(f, " (line {l})"),
            _ => Ok(()),
        }
    }
}

impl std::error::Error for ImportError {}

/// Reads the plates of a geometry file. `scale`: millimetres per file unit
/// (1.0 for mm, 1000.0 for m). OBJ faces are merged with the default
/// [`GeometryTolerance`]; see [`import_with_tolerance`].
pub fn import(format: Format, bytes: &[u8], scale: f64) -> Result<Vec<RawPlate>, ImportError> {
    import_with_tolerance(format, bytes, scale, &GeometryTolerance::default())
}

/// [`import`] with the tolerances the OBJ reader uses to merge coplanar
/// faces (`planarity`) and to match top and bottom (`angle`); they should be
/// those the plates are then validated with. XML and JSON ignore them.
pub fn import_with_tolerance(
    format: Format,
    bytes: &[u8],
    scale: f64,
    tol: &GeometryTolerance,
) -> Result<Vec<RawPlate>, ImportError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(ImportError::malformed(format!(
            "the unit scale must be a positive number of millimetres, not {scale}"
        )));
    }
    if bytes.len() > limits::MAX_FILE_BYTES {
        return Err(ImportError::new(
            code::LIMIT_EXCEEDED,
            format!(
                "the file has {} bytes, more than the limit of {} (1 GiB)",
                bytes.len(),
                limits::MAX_FILE_BYTES
            ),
        ));
    }
    let text = utf8(bytes)?;
    let plates = match format {
        Format::Xml => xml::read(text, scale)?,
        Format::Obj => obj::read(text, scale, tol)?,
        Format::Json => json::read(text, scale)?,
    };
    if plates.is_empty() {
        return Err(ImportError::new(
            code::EMPTY_GEOMETRY,
            format!("the {} file contains no plate", format.extension()),
        ));
    }
    unique_ids(&plates)?;
    Ok(plates)
}

/// P0402 if two plates of a file share an id (OBJ object or group, JSON
/// `name`): `IMPORT.ID` would name two plates, and the second would shadow
/// the first without a word.
fn unique_ids(plates: &[RawPlate]) -> Result<(), ImportError> {
    let mut seen: std::collections::HashMap<&str, Option<u32>> = Default::default();
    for p in plates {
        let Some(id) = p.id.as_deref() else { continue };
        if let Some(first) = seen.insert(id, p.line) {
            let first = first.map_or(String::new(), |l| format!(" (first at line {l})"));
            let e = ImportError::malformed(format!(
                "two plates are named `{}`{first}; a plate's name must be unique in its file",
                xml::shorten(id)
            ));
            return Err(match p.line {
                Some(l) => e.at_line(l),
                None => e,
            });
        }
    }
    Ok(())
}

/// The text of a file that must be UTF-8; the error points at the first bad
/// byte. A leading byte-order mark (the IBOIS files have one) is dropped.
fn utf8(bytes: &[u8]) -> Result<&str, ImportError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        // The prefix is valid UTF-8 by definition of `valid_up_to`.
        let good = std::str::from_utf8(good).unwrap_or_default();
        let (line, column) = line_column(good, good.len());
        ImportError::malformed(format!(
            "the file is not UTF-8 text: byte {} is not valid UTF-8",
            e.valid_up_to()
        ))
        .at(line, column)
    })
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub(crate) fn line_column(text: &str, offset: usize) -> (u32, u32) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[start..].chars().count() + 1;
    (saturate(line), saturate(column))
}

/// A count as a `u32` line or column, saturating (a 4-billion-line file is
/// over the size limit anyway).
pub(crate) fn saturate(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Two points of a file closer than this (mm, one micrometre) are the same
/// point written twice: exporters round each copy independently.
const REPEAT: f64 = 1e-3;

/// Drops the closing vertex of a loop that repeats its first one (the IBOIS
/// polylines are closed that way).
pub(crate) fn drop_closing_vertex(points: &mut Vec<crate::geometry::Point3>) {
    if points.len() >= 2 && (points[0] - points[points.len() - 1]).norm() <= REPEAT {
        points.pop();
    }
}

/// Drops index `i` from both loops wherever both repeat their previous
/// vertex there (cyclically). The IBOIS `vidychapel` outlines do that: the
/// side face between such a pair has no area, and dropping it from both
/// loops keeps `top[i]` joined to `bottom[i]`. A repeat in one loop only is
/// left for validation to report (P0407).
pub(crate) fn drop_repeated_pairs(
    top: &mut Vec<crate::geometry::Point3>,
    bottom: &mut Vec<crate::geometry::Point3>,
) {
    if top.len() != bottom.len() {
        return;
    }
    let same = |a: &crate::geometry::Point3, b: &crate::geometry::Point3| (a - b).norm() <= REPEAT;
    let (mut t, mut b) = (Vec::with_capacity(top.len()), Vec::with_capacity(top.len()));
    for (p, q) in top.iter().zip(bottom.iter()) {
        if let (Some(lp), Some(lq)) = (t.last(), b.last())
            && same(lp, p)
            && same(lq, q)
        {
            continue;
        }
        t.push(*p);
        b.push(*q);
    }
    while t.len() > 1 && same(&t[0], &t[t.len() - 1]) && same(&b[0], &b[b.len() - 1]) {
        t.pop();
        b.pop();
    }
    *top = t;
    *bottom = b;
}

/// A coordinate scaled to millimetres, or why it is refused.
pub(crate) fn scaled(value: f64, scale: f64) -> Result<f64, &'static str> {
    let v = value * scale;
    if !v.is_finite() {
        Err("not a finite number")
    } else if v.abs() > limits::MAX_COORDINATE_MM {
        Err("beyond ±1e100 mm, where areas and volumes overflow")
    } else {
        Ok(v)
    }
}

#[cfg(test)]
mod tests;
