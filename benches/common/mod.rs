//! Generated inputs shared by the benchmarks (each uses a part of them).
#![allow(dead_code)]

pub mod hexshell;

use std::fmt::Write as _;

/// The model with plates `k × k` per layer.
pub fn model(k: usize) -> String {
    let mut s = String::from(
        "// A generated benchmark model.\nunits mm;\ntolerance(distance: 0.1mm, angle: 0.5deg);\n\n",
    );
    let mut layers = Vec::new();
    for (layer, (shift, z)) in [(0.0, 0.0), (50.0, 10.0)].into_iter().enumerate() {
        let mut names = Vec::new();
        for i in 0..k {
            for j in 0..k {
                let (x, y) = (i as f64 * 100.0 + shift, j as f64 * 100.0 + shift);
                let (x1, y1) = (x + 100.0, y + 100.0);
                let name = format!("p{layer}_{i}_{j}");
                let _ = writeln!(
                    s,
                    "plate {name} = extrude(outline: [({x}, {y}, {z}), ({x1}, {y}, {z}), ({x1}, {y1}, {z}), ({x}, {y1}, {z})], thickness: 10);"
                );
                names.push(name);
            }
        }
        layers.push(format!("[{}]", names.join(", ")));
    }
    s.push_str("\n// The order of assembly: the lower layer, then the upper.\n");
    let _ = writeln!(s, "sequence [{}];\n", layers.join(", "));
    s.push_str("joints {\n    face_to_face: dowel(count: 2, circle: 20, radius: 4);\n    side_to_side: finger(count: 1, width: 30);\n}\n\n");
    s.push_str(
        "contact(p1_0_0, p0_0_0): dowel(count: 2, circle: 20) insertion cone((0, 0, -1), 30deg);\n",
    );
    s
}

/// A polyline-pair file of `n × n` plates, 90 × 90 × 10 mm, 100 mm apart
/// (as in the foundation benchmark).
pub fn grid_xml(n: usize) -> Vec<u8> {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?><input_polylines>");
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (i as f64 * 100.0, j as f64 * 100.0);
            for z in [0.0, 10.0] {
                s.push_str("<Polyline>");
                for (px, py) in [
                    (x, y),
                    (x + 90.0, y),
                    (x + 90.0, y + 90.0),
                    (x, y + 90.0),
                    (x, y),
                ] {
                    let _ = write!(s, "<point><x>{px}</x><y>{py}</y><z>{z}</z></point>");
                }
                s.push_str("</Polyline>");
            }
        }
    }
    s.push_str("</input_polylines>");
    s.into_bytes()
}
