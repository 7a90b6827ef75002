use platesd::model::GeometryBytes;
use platesd::solve::{self, Timings};
use std::fmt::Write;

fn main() {
    let src = model(23, 100.0);
    eprintln!("{} bytes", src.len());
    for _ in 0..3 {
        let mut t = Timings::default();
        let parsed = solve::parse(&src, &mut t);
        let s = solve::solve(parsed, &GeometryBytes::new(), &mut t);
        eprintln!(
            "{:?} plates {} contacts {:?} diags {}",
            t.stages,
            s.model.plates.len(),
            s.contacts.as_ref().map(|c| c.len()),
            s.diagnostics.len()
        );
        for d in s.diagnostics.iter().take(5) {
            eprintln!("{} {}", d.code, d.message);
        }
    }
}

fn model(k: usize, pitch: f64) -> String {
    let mut s = String::from("units mm;\ntolerance(distance: 0.1mm, angle: 0.5deg);\n");
    let mut seq = Vec::new();
    for (layer, (shift, z)) in [(0.0, 0.0), (50.0, 10.0)].into_iter().enumerate() {
        let mut names = Vec::new();
        for i in 0..k {
            for j in 0..k {
                let (x, y) = (i as f64 * pitch + shift, j as f64 * pitch + shift);
                let name = format!("p{layer}_{i}_{j}");
                let _ = writeln!(
                    s,
                    "plate {name} = extrude(outline: [({x}, {y}, {z}), ({}, {y}, {z}), ({}, {}, {z}), ({x}, {}, {z})], thickness: 10);",
                    x + 100.0,
                    x + 100.0,
                    y + 100.0,
                    y + 100.0
                );
                names.push(name);
            }
        }
        seq.push(format!("[{}]", names.join(", ")));
    }
    let _ = writeln!(s, "sequence [{}];", seq.join(", "));
    s.push_str("joints {\n    face_to_face: dowel(count: 2);\n    side_to_side: finger(count: 4, width: 30);\n}\n");
    s.push_str("contact(p1_0_0, p0_0_0): default insertion cone((0, 0, -1), 30deg);\n");
    s
}
