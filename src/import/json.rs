//! The platesd JSON plate list:
//! `{"plates": [{"name": "p0", "top": [[x,y,z], …], "bottom": [[x,y,z], …],
//! "holes": [{"top": […], "bottom": […]}]}]}`, `name` and `holes` optional.
//!
//! Loops are listed without a closing repeat; one is tolerated and dropped.
//! Unknown keys are errors: a misspelt `"hoels"` must not silently lose the
//! holes.

use serde_json::Value;
use serde_json::value::RawValue;

use super::{
    ImportError, RawPlate, drop_closing_vertex, drop_repeated_pairs, limits, saturate, scaled,
};
use crate::diagnostics::code;
use crate::geometry::Point3;
use crate::model::plate::{HoleLoops, Loops};

/// Reads the plates of a JSON document.
pub(super) fn read(text: &str, scale: f64) -> Result<Vec<RawPlate>, ImportError> {
    // serde_json refuses nesting deeper than 128, so no input can overflow
    // the stack here.
    let doc: Value = serde_json::from_str(text).map_err(|e| {
        let mut message = format!("the JSON is malformed: {e}");
        // serde_json appends "at line L column C"; it goes in the fields.
        if let Some(i) = message.rfind(" at line ") {
            message.truncate(i);
        }
        let error = ImportError::malformed(message);
        if e.line() > 0 {
            error.at(saturate(e.line()), saturate(e.column()))
        } else {
            error
        }
    })?;
    let Value::Object(top) = &doc else {
        return Err(structure(
            "the document must be an object with a `plates` array",
        ));
    };
    if let Some(k) = top.keys().find(|k| *k != "plates") {
        return Err(structure(format!(
            "the document has an unknown key `{k}`; it takes only `plates`"
        )));
    }
    let Some(Value::Array(list)) = top.get("plates") else {
        return Err(structure("the document must have a `plates` array"));
    };
    if list.len() > limits::MAX_PLATES {
        return Err(ImportError::new(
            code::LIMIT_EXCEEDED,
            format!(
                "the file has {} plates, more than the limit of {}",
                list.len(),
                limits::MAX_PLATES
            ),
        ));
    }
    let lines = plate_lines(text);
    let mut plates = Vec::with_capacity(list.len());
    for (i, value) in list.iter().enumerate() {
        let line = lines.as_ref().and_then(|l| l.get(i).copied());
        let at = |e: ImportError| match line {
            Some(l) => e.at_line(l),
            None => e,
        };
        plates.push(plate(value, i, scale, line).map_err(at)?);
    }
    Ok(plates)
}

fn structure(message: impl Into<String>) -> ImportError {
    ImportError::malformed(message)
}

/// The 1-based line where each plate's object starts, found by borrowing
/// each plate's raw text (a slice of `text`, so its offset is its place).
fn plate_lines(text: &str) -> Option<Vec<u32>> {
    #[derive(serde::Deserialize)]
    struct Doc<'a> {
        #[serde(borrow)]
        plates: Vec<&'a RawValue>,
    }
    let doc: Doc = serde_json::from_str(text).ok()?;
    let base = text.as_ptr() as usize;
    // One index for all plates: a line count per plate from the start of
    // the text would make a large file quadratic.
    let index = crate::line_index::LineIndex::new(text);
    doc.plates
        .iter()
        .map(|raw| {
            let offset = (raw.get().as_ptr() as usize).checked_sub(base)?;
            (offset <= text.len()).then(|| saturate(index.line(offset) as usize + 1))
        })
        .collect()
}

fn plate(value: &Value, i: usize, scale: f64, line: Option<u32>) -> Result<RawPlate, ImportError> {
    let path = format!("plates[{i}]");
    let Value::Object(obj) = value else {
        return Err(structure(format!(
            "{path} must be an object with `top` and `bottom` loops"
        )));
    };
    if let Some(k) = obj
        .keys()
        .find(|k| !matches!(k.as_str(), "name" | "top" | "bottom" | "holes"))
    {
        return Err(structure(format!(
            "{path} has an unknown key `{k}`; a plate takes `name`, `top`, `bottom` and `holes`"
        )));
    }
    let id = match obj.get("name") {
        None => None,
        Some(Value::String(s)) => Some(s.clone()),
        Some(_) => return Err(structure(format!("{path}.name must be a string"))),
    };
    let mut top = points(obj.get("top"), &format!("{path}.top"), scale)?;
    let mut bottom = points(obj.get("bottom"), &format!("{path}.bottom"), scale)?;
    drop_repeated_pairs(&mut top, &mut bottom);
    let holes = match obj.get("holes") {
        None => Vec::new(),
        Some(Value::Array(hs)) => {
            if hs.len() > limits::MAX_HOLES {
                return Err(ImportError::new(
                    code::LIMIT_EXCEEDED,
                    format!(
                        "{path} has {} holes, more than the limit of {}",
                        hs.len(),
                        limits::MAX_HOLES
                    ),
                ));
            }
            hs.iter()
                .enumerate()
                .map(|(j, h)| hole(h, &format!("{path}.holes[{j}]"), scale))
                .collect::<Result<_, _>>()?
        }
        Some(_) => return Err(structure(format!("{path}.holes must be an array"))),
    };
    Ok(RawPlate {
        id,
        line,
        loops: Ok(Loops { top, bottom, holes }),
    })
}

fn hole(value: &Value, path: &str, scale: f64) -> Result<HoleLoops, ImportError> {
    let Value::Object(obj) = value else {
        return Err(structure(format!(
            "{path} must be an object with `top` and `bottom` loops"
        )));
    };
    if let Some(k) = obj.keys().find(|k| !matches!(k.as_str(), "top" | "bottom")) {
        return Err(structure(format!(
            "{path} has an unknown key `{k}`; a hole takes `top` and `bottom`"
        )));
    }
    let mut top = points(obj.get("top"), &format!("{path}.top"), scale)?;
    let mut bottom = points(obj.get("bottom"), &format!("{path}.bottom"), scale)?;
    drop_repeated_pairs(&mut top, &mut bottom);
    Ok(HoleLoops { top, bottom })
}

fn points(value: Option<&Value>, path: &str, scale: f64) -> Result<Vec<Point3>, ImportError> {
    let Some(value) = value else {
        return Err(structure(format!("{path} is missing")));
    };
    let Value::Array(list) = value else {
        return Err(structure(format!(
            "{path} must be an array of points [x, y, z]"
        )));
    };
    if list.len() > limits::MAX_LOOP_VERTICES + 1 {
        return Err(ImportError::new(
            code::LIMIT_EXCEEDED,
            format!(
                "{path} has {} points, more than the limit of {} for one loop",
                list.len(),
                limits::MAX_LOOP_VERTICES
            ),
        ));
    }
    let mut out = Vec::with_capacity(list.len());
    for (k, p) in list.iter().enumerate() {
        let xyz = match p {
            Value::Array(c) if c.len() == 3 => {
                let mut xyz = [0.0; 3];
                for (slot, v) in xyz.iter_mut().zip(c) {
                    let Some(v) = v.as_f64() else {
                        return Err(structure(format!(
                            "{path}[{k}] must be an array of three numbers"
                        )));
                    };
                    *slot = scaled(v, scale).map_err(|why| {
                        structure(format!("a coordinate of {path}[{k}] is {v}: {why}"))
                    })?;
                }
                xyz
            }
            _ => {
                return Err(structure(format!(
                    "{path}[{k}] must be an array of three numbers"
                )));
            }
        };
        out.push(Point3::new(xyz[0], xyz[1], xyz[2]));
    }
    drop_closing_vertex(&mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plates_with_names_and_holes() {
        let text = r#"{"plates": [
  {"name": "a", "bottom": [[0,0,0],[100,0,0],[100,100,0],[0,100,0]],
   "top": [[0,0,10],[100,0,10],[100,100,10],[0,100,10]],
   "holes": [{"bottom": [[10,10,0],[20,10,0],[20,20,0]], "top": [[10,10,10],[20,10,10],[20,20,10]]}]},
  {"bottom": [[0,0,0],[1,0,0],[1,1,0],[0,0,0]], "top": [[0,0,1],[1,0,1],[1,1,1]]}
]}"#;
        let plates = read(text, 1.0).unwrap();
        assert_eq!(plates.len(), 2);
        assert_eq!(plates[0].id.as_deref(), Some("a"));
        assert_eq!(plates[0].line, Some(2));
        assert_eq!(plates[1].line, Some(5));
        let l = plates[0].loops.as_ref().unwrap();
        assert_eq!(l.holes.len(), 1);
        assert_eq!(l.holes[0].top[2], Point3::new(20.0, 20.0, 10.0));
        assert_eq!(plates[1].loops.as_ref().unwrap().bottom.len(), 3);
    }

    #[test]
    fn wrong_structure_is_named_by_its_path() {
        let cases = [
            (r#"[1]"#, "must be an object"),
            (r#"{"plate": []}"#, "unknown key `plate`"),
            (
                r#"{"plates": [{"top": [], "bottom": [[0,0]]}]}"#,
                "plates[0].bottom[0] must be an array of three numbers",
            ),
            (
                r#"{"plates": [{"top": [[0,0,"1"]], "bottom": []}]}"#,
                "plates[0].top[0] must be",
            ),
            (
                r#"{"plates": [{"bottom": []}]}"#,
                "plates[0].top is missing",
            ),
            (
                r#"{"plates": [{"top": [], "bottom": [], "name": 3}]}"#,
                "plates[0].name must be a string",
            ),
            (
                r#"{"plates": [{"top": [], "bottom": [], "holes": [{"top": [], "bot": []}]}]}"#,
                "plates[0].holes[0] has an unknown key `bot`",
            ),
        ];
        for (text, words) in cases {
            let e = read(text, 1.0).unwrap_err();
            assert_eq!(e.code, code::GEOMETRY_MALFORMED);
            assert!(e.message.contains(words), "{text}: {}", e.message);
        }
    }

    #[test]
    fn syntax_errors_have_a_position() {
        let e = read("{\"plates\": [\n  {\"top\": [1, }", 1.0).unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(e.column.is_some());
        assert!(!e.message.contains(" at line "), "{}", e.message);
        let e = read("{\"plates\": [[[[", 1.0).unwrap_err();
        assert_eq!(e.code, code::GEOMETRY_MALFORMED);
    }
}
