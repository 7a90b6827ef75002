//! The two-layer grid of the scale benchmarks (issue 12): `side × side`
//! plates of 100 × 100 × 10 mm on the floor, as many again on top of them,
//! offset by half a plate in x and y, so that each upper plate rests on
//! four lower ones; a full sequence (the floor row by row, then the upper
//! layer as a module); dowels on faces and one finger on sides.
//!
//! Shared by the tests and the growth benchmark (`#[path]`-included), so
//! that the file a test checks is the file the benchmark times.

#![allow(dead_code)]

use std::fmt::Write as _;

/// The grid of `side × side` plates per layer (`2 · side²` plates).
pub fn two_layer_grid(side: usize) -> String {
    let mut s = String::new();
    s.push_str("// generated\nunits mm;\ntolerance(distance: 0.1mm, angle: 0.5deg);\n\n");
    let mut layers: [Vec<String>; 2] = [Vec::new(), Vec::new()];
    for (layer, names) in layers.iter_mut().enumerate() {
        let (offset, z) = if layer == 0 { (0.0, 0.0) } else { (50.0, 10.0) };
        for i in 0..side {
            for j in 0..side {
                let name = format!("p{layer}_{i}_{j}");
                let (x0, y0) = (offset + 100.0 * i as f64, offset + 100.0 * j as f64);
                let (x1, y1) = (x0 + 100.0, y0 + 100.0);
                let _ = writeln!(
                    s,
                    "plate {name} = extrude(outline: [({x0:?}, {y0:?}, {z:?}), ({x1:?}, {y0:?}, {z:?}), ({x1:?}, {y1:?}, {z:?}), ({x0:?}, {y1:?}, {z:?})], thickness: 10);"
                );
                names.push(name);
            }
        }
    }
    let _ = writeln!(
        s,
        "\nsequence [[{}], [{}]];\n",
        layers[0].join(", "),
        layers[1].join(", ")
    );
    s.push_str(
        "joints {\n    face_to_face: dowel(count: 2, circle: 20, radius: 4);\n    side_to_side: finger(count: 1, width: 30);\n}\n",
    );
    s
}

/// The side of the grid closest to `plates` plates.
pub fn side_for(plates: usize) -> usize {
    (((plates as f64) / 2.0).sqrt().round() as usize).max(1)
}

/// The same plates as [`two_layer_grid`], as the polyline-pair XML that the
/// `wood` library reads (`tests/data/ibois`): per plate its bottom outline,
/// then its top one, each closed by its first point, in the order of the
/// `.plates` file (the floor, then the upper layer, row by row).
pub fn two_layer_grid_xml(side: usize) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?><input_polylines>");
    for layer in 0..2 {
        let (offset, z) = if layer == 0 { (0.0, 0.0) } else { (50.0, 10.0) };
        for i in 0..side {
            for j in 0..side {
                let (x0, y0) = (offset + 100.0 * i as f64, offset + 100.0 * j as f64);
                let (x1, y1) = (x0 + 100.0, y0 + 100.0);
                for zz in [z, z + 10.0] {
                    s.push_str("<Polyline>");
                    for (x, y) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)] {
                        let _ = write!(s, "<point><x>{x:?}</x><y>{y:?}</y><z>{zz:?}</z></point>");
                    }
                    s.push_str("</Polyline>");
                }
            }
        }
    }
    s.push_str("</input_polylines>\n");
    s
}
