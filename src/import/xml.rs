//! The IBOIS polyline-pair XML (the `wood` / `compas_wood` datasets):
//! `<Polyline>` elements of `<point><x/><y/><z/></point>`, each closed by
//! repeating its first point, consecutive pairs being the two outlines of
//! one plate. The first polyline of a pair is the bottom, the second the
//! top; [`PlateGeometry::new`](crate::model::plate::PlateGeometry::new)
//! then orients them canonically.

use roxmltree::{Document, Node, ParsingOptions};

use super::{
    ImportError, RawPlate, drop_closing_vertex, drop_repeated_pairs, limits, line_column, scaled,
};
use crate::diagnostics::code;
use crate::geometry::Point3;
use crate::model::plate::{Loops, PlateError};

/// Reads the plates of an XML document.
pub(super) fn read(text: &str, scale: f64) -> Result<Vec<RawPlate>, ImportError> {
    let options = ParsingOptions {
        // No DTD: the format has none, and entity expansion is a way to
        // blow up memory from a small file.
        allow_dtd: false,
        ..ParsingOptions::default()
    };
    let doc = Document::parse_with_options(text, options).map_err(|e| syntax_error(text, &e))?;
    // One index for the whole text: `text_pos_at` counts from the start at
    // every call, which made a 10,000-plate file quadratic (16 s).
    let index = crate::line_index::LineIndex::new(text);
    let pos = |n: &Node| {
        let p = index.line_col(text, n.range().start);
        (p.line + 1, p.col + 1)
    };
    let polylines: Vec<Node> = doc.descendants().filter(|n| is(n, "polyline")).collect();
    if polylines.len() / 2 > limits::MAX_PLATES {
        return Err(ImportError::new(
            code::LIMIT_EXCEEDED,
            format!(
                "the file has {} polyline pairs, more than the limit of {} plates",
                polylines.len() / 2,
                limits::MAX_PLATES
            ),
        ));
    }
    if polylines.len() % 2 == 1 {
        let last = polylines[polylines.len() - 1];
        let (l, c) = pos(&last);
        return Err(ImportError::malformed(format!(
            "the file has {} polylines, an odd number: polylines come in pairs (bottom, top), one pair per plate, and the last one has no partner",
            polylines.len()
        ))
        .at(l, c));
    }
    let mut plates = Vec::with_capacity(polylines.len() / 2);
    for (k, pair) in polylines.chunks_exact(2).enumerate() {
        let mut bottom = polyline(&doc, pair[0], 2 * k, scale)?;
        let mut top = polyline(&doc, pair[1], 2 * k + 1, scale)?;
        drop_repeated_pairs(&mut top, &mut bottom);
        let loops = if top.len() == bottom.len() {
            Ok(Loops {
                top,
                bottom,
                holes: Vec::new(),
            })
        } else {
            Err(PlateError {
                notes: Vec::new(),
                code: code::VERTEX_CORRESPONDENCE,
                message: format!(
                    "plate {k}: its bottom outline (polyline {}) has {} vertices but its top outline (polyline {}) has {}: each top vertex must be joined to exactly one bottom vertex",
                    2 * k,
                    bottom.len(),
                    2 * k + 1,
                    top.len()
                ),
            })
        };
        plates.push(RawPlate {
            id: None,
            line: Some(index.line(pair[0].range().start) + 1),
            loops,
        });
    }
    Ok(plates)
}

/// Whether `n` is an element named `name`, ignoring ASCII case (exporters
/// disagree on `Polyline` / `polyline`).
fn is(n: &Node, name: &str) -> bool {
    n.is_element() && n.tag_name().name().eq_ignore_ascii_case(name)
}

fn syntax_error(text: &str, e: &roxmltree::Error) -> ImportError {
    let (line, column) = match e {
        // roxmltree puts these at 1:1; the end of the text is where the
        // problem is (a truncated file).
        roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode => {
            line_column(text, text.len())
        }
        _ => (e.pos().row, e.pos().col),
    };
    ImportError::malformed(format!("the XML is malformed: {e}")).at(line, column)
}

/// The points of polyline `index`, in millimetres, without the closing
/// repeat.
fn polyline(
    doc: &Document,
    node: Node,
    index: usize,
    scale: f64,
) -> Result<Vec<Point3>, ImportError> {
    let at = |n: &Node, e: ImportError| {
        let p = doc.text_pos_at(n.range().start);
        e.at(p.row, p.col)
    };
    let mut points = Vec::new();
    for (i, point) in node.children().filter(|n| n.is_element()).enumerate() {
        if !is(&point, "point") {
            return Err(at(
                &point,
                ImportError::malformed(format!(
                    "polyline {index} contains a <{}> element where a <point> is expected",
                    point.tag_name().name()
                )),
            ));
        }
        if points.len() > limits::MAX_LOOP_VERTICES {
            return Err(at(
                &node,
                ImportError::new(
                    code::LIMIT_EXCEEDED,
                    format!(
                        "polyline {index} has more than {} points, the limit for one loop",
                        limits::MAX_LOOP_VERTICES
                    ),
                ),
            ));
        }
        let mut xyz = [0.0; 3];
        for (slot, axis) in xyz.iter_mut().zip(["x", "y", "z"]) {
            let mut found = point.children().filter(|n| is(n, axis));
            if let (Some(_), Some(again)) = (found.next(), found.next()) {
                return Err(at(
                    &again,
                    ImportError::malformed(format!(
                        "point {i} of polyline {index} has <{axis}> twice; a point has one of each coordinate"
                    )),
                ));
            }
            let Some(c) = point.children().find(|n| is(n, axis)) else {
                return Err(at(
                    &point,
                    ImportError::malformed(format!(
                        "point {i} of polyline {index} has no <{axis}> coordinate"
                    )),
                ));
            };
            let raw = c.text().unwrap_or("").trim();
            let value = raw
                .parse::<f64>()
                .map_err(|_| "not a finite number")
                .and_then(|v| scaled(v, scale));
            *slot = value.map_err(|why| {
                at(
                    &c,
                    ImportError::malformed(format!(
                        "<{axis}> of point {i} of polyline {index} is `{}`, {why}",
                        shorten(raw)
                    )),
                )
            })?;
        }
        points.push(Point3::new(xyz[0], xyz[1], xyz[2]));
    }
    drop_closing_vertex(&mut points);
    Ok(points)
}

/// A file's text quoted in a message, cut to a readable length.
pub(crate) fn shorten(s: &str) -> String {
    const MAX: usize = 40;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(MAX).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(polylines: &[&[(f64, f64, f64)]]) -> String {
        let mut s =
            String::from("\u{feff}<?xml version=\"1.0\" encoding=\"utf-8\"?><input_polylines>");
        for pl in polylines {
            s.push_str("<Polyline>");
            for (x, y, z) in pl.iter() {
                s.push_str(&format!("<point><x>{x}</x><y>{y}</y><z>{z}</z></point>"));
            }
            s.push_str("</Polyline>");
        }
        s.push_str("</input_polylines>");
        s
    }

    const SQ0: &[(f64, f64, f64)] = &[
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        (1.0, 1.0, 0.0),
        (0.0, 0.0, 0.0),
    ];
    const SQ1: &[(f64, f64, f64)] = &[
        (0.0, 0.0, 2.0),
        (1.0, 0.0, 2.0),
        (1.0, 1.0, 2.0),
        (0.0, 0.0, 2.0),
    ];

    #[test]
    fn pairs_become_plates_bottom_first() {
        let text = doc(&[SQ0, SQ1, SQ0, &SQ1[..3]]);
        let plates = read(&text, 10.0).unwrap();
        assert_eq!(plates.len(), 2);
        let l = plates[0].loops.as_ref().unwrap();
        assert_eq!(l.bottom.len(), 3);
        assert_eq!(l.top[0], Point3::new(0.0, 0.0, 20.0));
        assert_eq!(l.bottom[1], Point3::new(10.0, 0.0, 0.0));
        // The second pair lacks the closing repeat on its top: tolerated.
        assert!(plates[1].loops.is_ok());
        assert_eq!(plates[0].line, Some(1));
    }

    #[test]
    fn unequal_pairs_are_a_plate_error() {
        let four = &[
            (0.0, 0.0, 2.0),
            (1.0, 0.0, 2.0),
            (1.0, 1.0, 2.0),
            (0.0, 1.0, 2.0),
            (0.0, 0.0, 2.0),
        ];
        let plates = read(&doc(&[SQ0, four]), 1.0).unwrap();
        let e = plates[0].loops.as_ref().unwrap_err();
        assert_eq!(e.code, code::VERTEX_CORRESPONDENCE);
        assert!(
            e.message.contains("3 vertices") && e.message.contains("has 4"),
            "{}",
            e.message
        );
    }

    #[test]
    fn file_errors_have_positions() {
        let e = read(&doc(&[SQ0]), 1.0).unwrap_err();
        assert!(e.message.contains("odd number"), "{}", e.message);
        let text = doc(&[SQ0, SQ1]);
        let e = read(&text[..text.len() / 2], 1.0).unwrap_err();
        assert_eq!(e.code, code::GEOMETRY_MALFORMED);
        assert!(e.line.is_some() && e.column.is_some());
        let bad = text.replacen("<y>1</y>", "<y>1,5</y>", 1);
        let e = read(&bad, 1.0).unwrap_err();
        assert!(
            e.message.contains("`1,5`, not a finite number"),
            "{}",
            e.message
        );
        assert_eq!(e.line, Some(1));
        let missing = text.replacen("<z>0</z>", "", 1);
        let e = read(&missing, 1.0).unwrap_err();
        assert!(
            e.message.contains("point 0 of polyline 0 has no <z>"),
            "{}",
            e.message
        );
        let inf = text.replacen("<x>1</x>", "<x>1e308</x>", 1);
        assert!(read(&inf, 1000.0).is_err());
        let multi = "<a>\n<Polyline>\n<point><x>1</x><y>2</y>\n<q/></point>";
        let e = read(multi, 1.0).unwrap_err();
        assert_eq!((e.line, e.column), (Some(4), Some(13)), "{e}");
    }
}
