//! Wavefront OBJ: every object (`o`) or group (`g`) is one plate, a closed
//! polyhedron with planar faces, given as n-gons or triangulated.
//!
//! Read: `v x y z` (a fourth weight and vertex colours are ignored), `f`
//! with `v`, `v/vt`, `v//vn` or `v/vt/vn` references, negative (relative)
//! indices, `\` line continuations and `#` comments. Vertices are global to
//! the file, as OBJ defines them. `o` and `g` both start a new plate named
//! by the rest of the line; faces before any of them form an unnamed plate;
//! an object or group without faces is no plate. Other statements (`vt`,
//! `vn`, `s`, `usemtl`, `l`, …) do not describe plate faces and are skipped.
//!
//! The faces of each plate are then turned back into a top and a bottom
//! loop by [`super::mesh`].

use super::{ImportError, RawPlate, limits, mesh, saturate, scaled};
use crate::diagnostics::code;
use crate::geometry::Point3;
use crate::model::plate::GeometryTolerance;

/// One object or group: its name, where it starts, its faces as 0-based
/// indices into the file's vertices, each with its line.
struct Object {
    name: Option<String>,
    line: u32,
    faces: Vec<(Vec<usize>, u32)>,
}

/// Reads the plates of an OBJ file.
pub(super) fn read(
    text: &str,
    scale: f64,
    tol: &GeometryTolerance,
) -> Result<Vec<RawPlate>, ImportError> {
    let mut vertices: Vec<Point3> = Vec::new();
    let mut objects: Vec<Object> = Vec::new();
    for (line_no, line) in logical_lines(text) {
        let content = line.split('#').next().unwrap_or("");
        let mut tokens = tokens(content);
        let Some((_, keyword)) = tokens.next() else {
            continue;
        };
        let col = |offset: usize| saturate(content[..offset].chars().count() + 1);
        match keyword {
            "v" => {
                let mut xyz = [0.0; 3];
                for (k, slot) in xyz.iter_mut().enumerate() {
                    let Some((at, t)) = tokens.next() else {
                        return Err(ImportError::malformed(format!(
                            "a vertex needs three coordinates; this one has {k}"
                        ))
                        .at(line_no, col(content.len())));
                    };
                    *slot = t
                        .parse::<f64>()
                        .map_err(|_| "not a finite number")
                        .and_then(|v| scaled(v, scale))
                        .map_err(|why| {
                            ImportError::malformed(format!("`{}` is {why}", super::xml::shorten(t)))
                                .at(line_no, col(at))
                        })?;
                }
                vertices.push(Point3::new(xyz[0], xyz[1], xyz[2]));
            }
            "f" => {
                let mut face = Vec::new();
                for (at, t) in tokens {
                    let index = t.split('/').next().unwrap_or("");
                    let resolved = index.parse::<i64>().ok().and_then(|i| {
                        let n = vertices.len() as i64;
                        let k = if i < 0 { n + i } else { i - 1 };
                        (0..n).contains(&k).then_some(k as usize)
                    });
                    let Some(k) = resolved else {
                        return Err(ImportError::malformed(format!(
                            "`{}` does not refer to one of the {} vertices defined so far",
                            super::xml::shorten(t),
                            vertices.len()
                        ))
                        .at(line_no, col(at)));
                    };
                    face.push(k);
                }
                if face.len() < 3 {
                    return Err(ImportError::malformed(format!(
                        "a face needs at least three vertices; this one has {}",
                        face.len()
                    ))
                    .at(line_no, 1));
                }
                if objects.is_empty() {
                    objects.push(Object {
                        name: None,
                        line: line_no,
                        faces: Vec::new(),
                    });
                }
                let current = objects.last_mut().expect("invariant: an object was pushed");
                if current.faces.len() >= limits::MAX_OBJ_FACES {
                    return Err(ImportError::new(
                        code::LIMIT_EXCEEDED,
                        format!(
                            "an object has more than {} faces, the limit for one plate",
                            limits::MAX_OBJ_FACES
                        ),
                    )
                    .at(line_no, 1));
                }
                current.faces.push((face, line_no));
            }
            "o" | "g" => {
                // Drop the previous object if it had no face (an `o` line
                // followed by a `g` line names one plate, not two).
                if objects.last().is_some_and(|o| o.faces.is_empty()) {
                    objects.pop();
                }
                if objects.len() >= limits::MAX_PLATES {
                    return Err(ImportError::new(
                        code::LIMIT_EXCEEDED,
                        format!("the file has more than {} objects", limits::MAX_PLATES),
                    )
                    .at(line_no, 1));
                }
                let name: Vec<&str> = tokens.map(|(_, t)| t).collect();
                objects.push(Object {
                    name: (!name.is_empty()).then(|| name.join(" ")),
                    line: line_no,
                    faces: Vec::new(),
                });
            }
            _ => {}
        }
    }
    let mut plates = Vec::with_capacity(objects.len());
    for (k, object) in objects.into_iter().enumerate() {
        if object.faces.is_empty() {
            continue;
        }
        let label = match &object.name {
            Some(n) => format!("`{n}`"),
            None => format!("plate {k}"),
        };
        let loops = mesh::recover(&label, &vertices, &object.faces, tol);
        plates.push(RawPlate {
            id: object.name,
            line: Some(object.line),
            loops,
        });
    }
    Ok(plates)
}

/// Lines with their 1-based numbers, a trailing `\` joining a line to the
/// next (the joined line keeps the number of its first part).
fn logical_lines(text: &str) -> impl Iterator<Item = (u32, String)> + '_ {
    let mut raw = text.split('\n').enumerate().peekable();
    std::iter::from_fn(move || {
        let (i, first) = raw.next()?;
        let mut line = first.strip_suffix('\r').unwrap_or(first).to_string();
        while line.ends_with('\\') {
            line.pop();
            line.push(' ');
            match raw.next() {
                Some((_, next)) => line.push_str(next.strip_suffix('\r').unwrap_or(next)),
                None => break,
            }
        }
        Some((saturate(i + 1), line))
    })
}

/// Whitespace-separated tokens with their byte offsets.
fn tokens(s: &str) -> impl Iterator<Item = (usize, &str)> {
    s.split(|c: char| c.is_ascii_whitespace())
        .scan(0usize, |offset, t| {
            let at = *offset;
            *offset += t.len() + 1;
            Some((at, t))
        })
        .filter(|(_, t)| !t.is_empty())
}

#[cfg(test)]
mod tests;
