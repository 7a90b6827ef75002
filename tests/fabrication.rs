//! Fabrication end to end (FABRICATION.md): the programs `build` writes
//! are read back by LinuxCNC's `rs274` (where installed) and by the
//! `gcode` crate, and the cut is simulated from the program text alone
//! against the solids in `mesh/`: none of this reads platesd's own
//! toolpath code.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{Project, examples};
use serde_json::Value;

type P3 = [f64; 3];

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: P3) -> f64 {
    dot(a, a).sqrt()
}
fn unit(a: P3) -> P3 {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// A plate's tool-side set-up from model.json (as FABRICATION.md defines
/// it) and its solid from the STL: triangles in set-up coordinates.
struct Plate {
    triangles: Vec<[P3; 3]>,
    thickness: f64,
}

fn read_stl(path: &Path) -> Vec<[P3; 3]> {
    let b = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(b[80..84].try_into().unwrap()) as usize;
    (0..n)
        .map(|t| {
            let at = 84 + 50 * t + 12;
            let v = |k: usize| {
                let f = |c: usize| {
                    let o = at + 12 * k + 4 * c;
                    f32::from_le_bytes(b[o..o + 4].try_into().unwrap()) as f64
                };
                [f(0), f(1), f(2)]
            };
            [v(0), v(1), v(2)]
        })
        .collect()
}

fn plate_in_setup(out: &Path, name: &str) -> Plate {
    let model: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    let plate = model["plates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == name)
        .unwrap();
    let pt = |v: &Value| -> P3 {
        [
            v[0].as_f64().unwrap(),
            v[1].as_f64().unwrap(),
            v[2].as_f64().unwrap(),
        ]
    };
    let bottom: Vec<P3> = plate["bottom"].as_array().unwrap().iter().map(pt).collect();
    let z = unit(pt(&plate["normal"]));
    let n = bottom.len();
    let mut best = (0, 0.0);
    for i in 0..n {
        let e = sub(bottom[(i + 1) % n], bottom[i]);
        let l = norm(sub(
            e,
            [z[0] * dot(e, z), z[1] * dot(e, z), z[2] * dot(e, z)],
        ));
        if l > best.1 + 1e-6 {
            best = (i, l);
        }
    }
    let e = sub(bottom[(best.0 + 1) % n], bottom[best.0]);
    let x = unit(sub(
        e,
        [z[0] * dot(e, z), z[1] * dot(e, z), z[2] * dot(e, z)],
    ));
    let y = cross(z, x);
    let o = bottom[best.0];
    let stl = read_stl(&out.join(format!("mesh/{name}.stl")));
    let local = |p: P3| {
        let d = sub(p, o);
        [dot(d, x), dot(d, y), dot(d, z)]
    };
    let mut tris: Vec<[P3; 3]> = stl.iter().map(|t| t.map(local)).collect();
    let (mx, my) = tris
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::INFINITY), |(a, b), p| {
            (a.min(p[0]), b.min(p[1]))
        });
    for t in &mut tris {
        for p in t {
            p[0] -= mx;
            p[1] -= my;
        }
    }
    let thickness = tris.iter().flatten().map(|p| p[2]).fold(0.0, f64::max);
    Plate {
        triangles: tris,
        thickness,
    }
}

/// The section of a solid by the plane z = h: segments in the plane.
fn slice(tris: &[[P3; 3]], h: f64) -> Vec<([f64; 2], [f64; 2])> {
    let mut out = Vec::new();
    for t in tris {
        let mut pts = Vec::new();
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if (a[2] - h) * (b[2] - h) < 0.0 {
                let s = (h - a[2]) / (b[2] - a[2]);
                pts.push([a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s]);
            }
        }
        if pts.len() == 2 {
            out.push((pts[0], pts[1]));
        }
    }
    out
}

fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx * dx + dy * dy;
    let t = if l > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - t * dx).powi(2) + (p[1] - a[1] - t * dy).powi(2)).sqrt()
}

/// One motion read back from a program: G0 or G1, and the modal position
/// after it (X Y Z B C; B and C 0 when absent).
#[derive(Clone, Copy, Debug)]
struct Motion {
    rapid: bool,
    at: [f64; 5],
}

/// The motions of a program, parsed by the `gcode` crate.
fn motions(text: &str) -> Vec<Motion> {
    let program = gcode::parse(text).unwrap_or_else(|e| panic!("not G-code: {e:?}"));
    let mut at = [0.0; 5];
    let mut out = Vec::new();
    for block in &program.blocks {
        for code in &block.codes {
            if let gcode::Code::General(g) = code {
                let major = g.number.major();
                if major == 0 || major == 1 {
                    let mut moved = false;
                    for arg in &g.args {
                        if let gcode::Value::Literal(v) = arg.value {
                            let k = match arg.letter {
                                'X' => 0,
                                'Y' => 1,
                                'Z' => 2,
                                'B' => 3,
                                'C' => 4,
                                _ => continue,
                            };
                            at[k] = v as f64;
                            moved = true;
                        }
                    }
                    if moved {
                        out.push(Motion {
                            rapid: major == 0,
                            at,
                        });
                    }
                }
            }
        }
    }
    out
}

fn build(p: &Project, file: &str) -> PathBuf {
    let out = p.path("out");
    p.platesd(&["build", file, "--output", out.to_str().unwrap()])
        .success();
    out
}

fn programs(out: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(out.join("gcode"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

/// A floor with a wall standing on it: the wall's tenon goes through a
/// mortise in the floor (an inner loop with four inside corners, and two
/// inside corners at the tenon's shoulders). Vertical sides: 3 axes.
fn wall_on_floor(machine: &str) -> String {
    format!(
        "units mm;\n\
         plate floor = extrude(outline: [(0, 0, 0), (500, 0, 0), (500, 400, 0), (0, 400, 0)], thickness: 20);\n\
         plate wall = extrude(outline: [(0, 180, 20), (500, 180, 20), (500, 180, 300), (0, 180, 300)], thickness: 20);\n\
         sequence [floor, wall];\n\
         {machine}\n"
    )
}

fn box_with(machine: &str) -> Project {
    let text = std::fs::read_to_string(examples().join("box/box.plates")).unwrap();
    let xml = std::fs::read_to_string(examples().join("box/box.xml")).unwrap();
    let text = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("machine "))
        .collect::<Vec<_>>()
        .join("\n");
    Project::new(&[
        ("box.plates", &format!("{text}\n{machine}\n")),
        ("box.xml", &xml),
    ])
}

#[test]
fn rs274_reads_every_linuxcnc_program_without_error() {
    if Command::new("rs274").arg("-h").output().is_err() {
        eprintln!(
            "SKIPPED: `rs274` is not installed (Debian: apt-get install --no-install-recommends linuxcnc-uspace)"
        );
        return;
    }
    let mut read = 0;
    for project in [
        box_with("machine router(post: linuxcnc, axes: 5, tool: 12mm);"),
        Project::new(&[(
            "m.plates",
            &wall_on_floor("machine router(post: linuxcnc, axes: 3, tool: 10mm, notch: tbone);"),
        )]),
    ] {
        let file = if project.path("box.plates").exists() {
            "box.plates"
        } else {
            "m.plates"
        };
        let out = build(&project, file);
        for nc in programs(&out) {
            let run = Command::new("rs274")
                .args(["-n", "2", "-g"])
                .arg(&nc)
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&run.stdout);
            assert!(
                run.status.success(),
                "rs274 refused {}: {}{}",
                nc.display(),
                stdout,
                String::from_utf8_lossy(&run.stderr)
            );
            assert!(stdout.contains("STRAIGHT_FEED"), "{stdout}");
            assert!(stdout.contains("PROGRAM_END"), "{stdout}");
            read += 1;
        }
    }
    assert_eq!(read, 8, "six box plates and two of the wall model");
}

/// What every dialect's program must hold (FABRICATION.md's table).
fn check_dialect(text: &str, post: &str, axes: u32, safe: f64) {
    let lines: Vec<&str> = text.lines().collect();
    match post {
        "linuxcnc" => {
            assert_eq!(lines[0], "%");
            assert_eq!(*lines.last().unwrap(), "%");
            assert!(lines.contains(&"T1 M6"));
        }
        "fanuc" => {
            assert_eq!(lines[0], "%");
            assert!(
                lines[1].starts_with('O') && lines[1].len() == 5,
                "{}",
                lines[1]
            );
            assert!(lines.contains(&"T1 M6"));
            assert!(lines.contains(&if axes == 5 { "G43.4 H1" } else { "G43 H1" }));
            assert_eq!(*lines.last().unwrap(), "%");
        }
        _ => {
            assert!(!text.contains('%') && !text.contains("M6"));
            assert_eq!(*lines.last().unwrap(), "M2");
        }
    }
    assert!(lines.contains(&"G21 G90 G94 G17"));
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with('S') && l.ends_with("M3"))
    );
    let end = if post == "grbl" { "M2" } else { "M30" };
    let m5 = lines.iter().position(|l| *l == "M5").unwrap();
    let m30 = lines.iter().position(|l| *l == end).unwrap();
    assert!(m5 < m30);
    // At most 3 decimals in every word.
    for l in lines.iter().filter(|l| !l.starts_with('(')) {
        for w in l.split_whitespace() {
            if let Some((_, frac)) = w.split_once('.') {
                assert!(frac.len() <= 3 || w.starts_with("G43"), "{w} in {l}");
            }
        }
    }
    // Rapids only at the safe height, once away from the start.
    for m in motions(text).iter().filter(|m| m.rapid) {
        assert!(m.at[2] >= safe - 1e-3, "a rapid at z {}", m.at[2]);
    }
    if axes == 3 {
        assert!(!text.contains(" B") && !text.contains(" C"));
    }
}

#[test]
fn every_dialect_is_read_back_by_a_gcode_parser_and_keeps_the_contract() {
    for (post, axes) in [
        ("linuxcnc", 5),
        ("fanuc", 5),
        ("linuxcnc", 3),
        ("fanuc", 3),
        ("grbl", 3),
    ] {
        let p = Project::new(&[(
            "m.plates",
            &wall_on_floor(&format!(
                "machine router(post: {post}, axes: {axes}, tool: 10mm, safe_height: 25mm);"
            )),
        )]);
        let out = build(&p, "m.plates");
        let files = programs(&out);
        assert_eq!(files.len(), 2);
        for nc in files {
            let text = std::fs::read_to_string(&nc).unwrap();
            check_dialect(&text, post, axes, 20.0 + 25.0);
            assert!(text.contains("(contour contour)"));
        }
    }
}

#[test]
fn three_axis_tool_centre_never_gouges_and_reaches_every_inside_corner() {
    let r = 5.0;
    let run = |notch: &str| {
        let p = Project::new(&[(
            "m.plates",
            &wall_on_floor(&format!(
                "machine router(post: linuxcnc, axes: 3, tool: 10mm, notch: {notch});"
            )),
        )]);
        let out = build(&p, "m.plates");
        let mut plates = Vec::new();
        for name in ["floor", "wall"] {
            let plate = plate_in_setup(&out, name);
            let text = std::fs::read_to_string(out.join(format!("gcode/{name}.nc"))).unwrap();
            // The last pass: the feeds at the lowest level.
            let ms = motions(&text);
            let low = ms.iter().map(|m| m.at[2]).fold(f64::INFINITY, f64::min);
            let mut path = Vec::new();
            for w in ms.windows(2) {
                if !w[1].rapid && (w[0].at[2] - low).abs() < 1e-6 && (w[1].at[2] - low).abs() < 1e-6
                {
                    path.push(([w[0].at[0], w[0].at[1]], [w[1].at[0], w[1].at[1]]));
                }
            }
            assert!(
                (low + 1.0).abs() < 1e-6,
                "the last pass is 1 mm (overcut) below the table"
            );
            plates.push((plate, path));
        }
        (p, plates)
    };
    let samples = |path: &[([f64; 2], [f64; 2])]| -> Vec<[f64; 2]> {
        let mut v = Vec::new();
        for (a, b) in path {
            let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let n = (l / 0.5).ceil().max(1.0) as usize;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                v.push([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]);
            }
        }
        v
    };
    let (_keep_plain, plain) = run("none");
    let (_keep_notched, notched) = run("dogbone");
    let mut corners_found = 0;
    for ((plain_plate, plain_path), (plate, path)) in plain.iter().zip(&notched) {
        // No gouge: the tool centre stays r from the final (notched) section.
        let section = slice(&plate.triangles, plate.thickness / 2.0);
        assert!(!section.is_empty());
        for s in samples(path) {
            let d = section
                .iter()
                .map(|(a, b)| seg_dist(s, *a, *b))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d >= r - 0.1,
                "the tool centre at {s:?} is {d:.3} mm from the section"
            );
        }
        // The corners the plain offset leaves round are those a notch must
        // reach: the section's vertices farther than r from its path.
        let plain_section = slice(&plain_plate.triangles, plain_plate.thickness / 2.0);
        let plain_samples = samples(plain_path);
        let notched_samples = samples(path);
        let near = |pts: &[[f64; 2]], v: [f64; 2]| {
            pts.iter()
                .map(|s| ((s[0] - v[0]).powi(2) + (s[1] - v[1]).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min)
        };
        let mut corners: Vec<[f64; 2]> = Vec::new();
        for (a, b) in &plain_section {
            for v in [*a, *b] {
                if near(&plain_samples, v) > r + 0.5
                    && !corners
                        .iter()
                        .any(|c| (c[0] - v[0]).abs() + (c[1] - v[1]).abs() < 1e-3)
                {
                    corners.push(v);
                }
            }
        }
        for c in &corners {
            let d = near(&notched_samples, *c);
            assert!(
                d <= r + 0.05,
                "the notched path misses the corner {c:?} by {d:.3} mm"
            );
        }
        corners_found += corners.len();
    }
    // The mortise's four corners and the tenon's two shoulders.
    assert_eq!(corners_found, 6);
}

#[test]
fn five_axis_tool_axis_lies_on_the_offset_ruled_lines_of_the_leaning_sides() {
    let r = 6.0;
    let p = box_with("machine router(post: linuxcnc, axes: 5, tool: 12mm);");
    let out = build(&p, "box.plates");
    let mut tilted = 0;
    let mut checked = 0;
    for name in ["box.1", "box.2"] {
        let plate = plate_in_setup(&out, name);
        let text = std::fs::read_to_string(out.join(format!("gcode/{name}.nc"))).unwrap();
        let ms = motions(&text);
        let low = ms.iter().map(|m| m.at[2]).fold(f64::INFINITY, f64::min);
        let sides: Vec<(P3, P3)> = plate
            .triangles
            .iter()
            .filter_map(|t| {
                let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
                (norm(n) > 1e-6).then(|| (t[0], unit(n)))
            })
            .filter(|(_, n)| n[2].abs() < 0.9)
            .collect();
        let vertices: Vec<P3> = plate.triangles.iter().flatten().copied().collect();
        for m in ms
            .iter()
            .filter(|m| !m.rapid && (m.at[2] - low).abs() < 1e-6)
        {
            let (b, c) = (m.at[3].to_radians(), m.at[4].to_radians());
            let axis = [b.sin() * c.cos(), b.sin() * c.sin(), b.cos()];
            let tip = [m.at[0], m.at[1], m.at[2]];
            let mid = [
                tip[0] + axis[0] * (plate.thickness / 2.0 - tip[2]) / axis[2],
                tip[1] + axis[1] * (plate.thickness / 2.0 - tip[2]) / axis[2],
                plate.thickness / 2.0,
            ];
            let on_side = sides.iter().find(|(o, n)| {
                dot(axis, *n).abs() < 0.02 && (dot(sub(tip, *o), *n).abs() - r).abs() < 0.1
            });
            match on_side {
                Some((_, n)) => {
                    let tilt = axis[2].clamp(-1.0, 1.0).acos();
                    let lean = n[2].abs().asin();
                    assert!(
                        tilt >= lean - 0.01,
                        "tilt {tilt} below the side's lean {lean}"
                    );
                    if tilt > 1f64.to_radians() {
                        tilted += 1;
                    }
                }
                None => {
                    // A notch: the tool's edge at a corner of the solid.
                    let d = vertices
                        .iter()
                        .map(|v| norm(sub(*v, mid)))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        d <= r + 0.5,
                        "{name}: a pose {m:?} neither on a side nor at a corner"
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(
        checked > 20 && tilted > 0,
        "{checked} poses, {tilted} tilted"
    );
}

#[test]
fn a_rebuild_writes_byte_identical_programs() {
    let p = box_with("machine router(post: fanuc, axes: 5, notch: tbone);");
    let out = build(&p, "box.plates");
    let first: Vec<Vec<u8>> = programs(&out)
        .iter()
        .map(|f| std::fs::read(f).unwrap())
        .collect();
    std::fs::remove_dir_all(&out).unwrap();
    let out = build(&p, "box.plates");
    let second: Vec<Vec<u8>> = programs(&out)
        .iter()
        .map(|f| std::fs::read(f).unwrap())
        .collect();
    assert_eq!(first.len(), 6);
    assert_eq!(first, second);
}

#[test]
fn model_json_and_report_give_each_plates_program() {
    let p = Project::new(&[(
        "m.plates",
        &wall_on_floor("machine router(post: grbl, axes: 3, tool: 10mm);"),
    )]);
    let out = build(&p, "m.plates");
    let model: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    let f = &model["plates"][0]["fabrication"];
    assert_eq!(f["program"], "gcode/floor.nc");
    assert_eq!(f["stock"][0].as_f64(), Some(500.0));
    assert_eq!(f["notches"].as_i64(), Some(4));
    assert!(f["time_s"].as_f64().unwrap() > 0.0 && f["length_mm"].as_f64().unwrap() > 1800.0);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Fabrication"));
    assert!(report.contains("| **total** | | | 3 |"), "{report}");
}

/// The diagnostics of `check` on `text`: (code, severity, line).
fn findings(text: &str, extra: &[(&str, &str)]) -> Vec<(String, String, u64)> {
    let mut files = vec![("m.plates", text)];
    files.extend_from_slice(extra);
    let p = Project::new(&files);
    p.diagnostics("m.plates")
        .iter()
        .map(|d| {
            (
                d["code"].as_str().unwrap_or("").to_string(),
                d["severity"].as_str().unwrap_or("").to_string(),
                d["span"]["start"]["line"]
                    .as_u64()
                    .or_else(|| d["line"].as_u64())
                    .unwrap_or(0),
            )
        })
        .collect()
}

fn line_of(text: &str, needle: &str) -> u64 {
    text.lines().position(|l| l.contains(needle)).unwrap() as u64 + 1
}

fn assert_refused(text: &str, code: &str, needle: &str) {
    let found = findings(text, &[]);
    assert!(
        found
            .iter()
            .any(|(c, s, l)| c == code && s == "error" && *l == line_of(text, needle)),
        "expected {code} at `{needle}`: {found:?}"
    );
}

#[test]
fn a_slot_narrower_than_the_tool_is_refused_at_its_joint() {
    let text = format!(
        "{}joints {{ side_to_face: tenon(width: 30mm); }}\n",
        wall_on_floor("machine router(axes: 3, tool: 25mm);")
    );
    assert_refused(&text, "P0701", "joints {");
}

#[test]
fn a_leaning_side_is_refused_on_three_axes() {
    let p = box_with("machine router(axes: 3);");
    let text = std::fs::read_to_string(p.path("box.plates")).unwrap();
    let found = findings(
        &text,
        &[(
            "box.xml",
            &std::fs::read_to_string(p.path("box.xml")).unwrap(),
        )],
    );
    assert!(
        found.iter().any(|(c, s, l)| c == "P0702"
            && s == "error"
            && *l == line_of(&text, "edgewise: dovetail")),
        "{found:?}"
    );
}

#[test]
fn a_tilt_beyond_max_tilt_is_refused() {
    let p = box_with("machine router(axes: 5, max_tilt: 1deg);");
    let text = std::fs::read_to_string(p.path("box.plates")).unwrap();
    let found = findings(
        &text,
        &[(
            "box.xml",
            &std::fs::read_to_string(p.path("box.xml")).unwrap(),
        )],
    );
    assert!(
        found.iter().any(|(c, s, _)| c == "P0703" && s == "error"),
        "{found:?}"
    );
}

#[test]
fn a_plate_larger_than_the_bed_is_refused_at_the_plate() {
    let text = wall_on_floor("machine router(axes: 3, tool: 10mm, bed: (450mm, 450mm));");
    assert_refused(&text, "P0704", "plate floor");
}

#[test]
fn a_blind_cut_on_the_table_face_is_refused_until_the_plate_is_flipped() {
    // A stub tenon: the mortise in the floor is a pocket opening on its top.
    let stub = "joints { side_to_face: tenon(length: 10mm); }\n";
    let plain = format!(
        "{}{stub}",
        wall_on_floor("machine router(axes: 3, tool: 10mm);")
    );
    let flipped = format!(
        "{}{stub}",
        wall_on_floor("machine router(axes: 3, tool: 10mm, flip: [floor]);")
    );
    let errors = |t: &str| {
        findings(t, &[])
            .into_iter()
            .filter(|(c, s, _)| c == "P0705" && s == "error")
            .map(|f| f.2)
            .collect::<Vec<_>>()
    };
    assert!(errors(&plain).is_empty(), "{:?}", findings(&plain, &[]));
    assert_eq!(errors(&flipped), vec![line_of(&flipped, "joints {")]);
}

#[test]
fn grbl_with_five_axes_is_refused_at_the_machine_line() {
    let text = wall_on_floor("machine router(post: grbl, axes: 5);");
    assert_refused(&text, "P0706", "machine router");
}

#[test]
fn notch_none_warns_that_a_sharp_tenon_will_not_fit() {
    let text = wall_on_floor("machine router(axes: 3, tool: 10mm, notch: none);");
    let found = findings(&text, &[]);
    assert!(
        found.iter().any(|(c, s, _)| c == "P0707" && s == "warning"),
        "{found:?}"
    );
    assert!(!found.iter().any(|(_, s, _)| s == "error"));
}

#[test]
fn one_small_program_per_dialect() {
    // An L-shaped plate: one inside corner, one notch.
    for (post, axes) in [("linuxcnc", 5), ("fanuc", 5), ("grbl", 3)] {
        let text = format!(
            "units mm;\nplate l = extrude(outline: [(0, 0, 0), (80, 0, 0), (80, 30, 0), (30, 30, 0), (30, 60, 0), (0, 60, 0)], thickness: 12);\n\
             machine router(post: {post}, axes: {axes}, tool: 8mm, stepdown: 7mm, notch: tbone);\n"
        );
        let p = Project::new(&[("l.plates", &text)]);
        let out = build(&p, "l.plates");
        let program = std::fs::read_to_string(out.join("gcode/l.nc")).unwrap();
        insta::assert_snapshot!(format!("program_{post}"), program);
    }
}

/// The volume of a closed triangle soup (about its first vertex), mm³,
/// and whether it is closed and manifold: with vertices welded by their
/// coordinates, every directed edge is run once and its reverse once.
fn volume_and_closed(tris: &[[P3; 3]]) -> (f64, bool) {
    let o = tris[0][0];
    let volume = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|p| sub(p, o));
            dot(a, cross(b, c)) / 6.0
        })
        .sum();
    let key = |p: P3| p.map(|c| (c as f32).to_bits());
    let mut edges = std::collections::HashMap::new();
    for t in tris {
        for k in 0..3 {
            *edges
                .entry((key(t[k]), key(t[(k + 1) % 3])))
                .or_insert(0u32) += 1;
        }
    }
    let closed = edges
        .iter()
        .all(|(&(a, b), &n)| a != b && n == 1 && edges.get(&(b, a)) == Some(&1));
    (volume, closed)
}

#[test]
fn the_solids_in_mesh_show_the_notches_of_blind_pockets() {
    // A stub tenon: the floor's mortise is a blind pocket 10 mm deep, its
    // inside corners cut by the 10 mm tool with dog-bones.
    let stub = "joints { side_to_face: tenon(length: 10mm); }\n";
    let floor = |notch: &str| {
        let text = format!(
            "{}{stub}",
            wall_on_floor(&format!(
                "machine router(axes: 3, tool: 10mm, notch: {notch});"
            ))
        );
        let p = Project::new(&[("m.plates", &text)]);
        let out = build(&p, "m.plates");
        let model: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap())
                .unwrap();
        let notches = model["plates"][0]["fabrication"]["notches"]
            .as_u64()
            .unwrap();
        (read_stl(&out.join("mesh/floor.stl")), notches)
    };
    let (plain, none) = floor("none");
    let (notched, corners) = floor("dogbone");
    assert_eq!(none, 0);
    assert!(corners >= 4 && corners % 4 == 0, "{corners} notches");
    let (v0, closed0) = volume_and_closed(&plain);
    let (v1, closed1) = volume_and_closed(&notched);
    assert!(closed0 && closed1, "closed: {closed0} {closed1}");
    // The pocket's depth, read from the solid: its floor is the one level
    // strictly between the plate's faces (z = 0 and z = 20).
    let mut levels: Vec<f64> = notched
        .iter()
        .flatten()
        .map(|p| p[2])
        .filter(|z| *z > 1e-3 && *z < 20.0 - 1e-3)
        .collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup_by(|a, b| (*a - *b).abs() < 1e-3);
    assert_eq!(levels.len(), 1, "{levels:?}");
    let depth = 20.0 - levels[0];
    // A dog-bone at a right-angled corner removes the two circular segments
    // of the tool's circle (radius r, through the corner, centred on the
    // bisector) beyond the pocket's walls, each a quarter turn of the arc
    // in 8 of its 16 chords: r²/2 · (8 sin(π/16) − 1) each.
    let r: f64 = 5.0;
    let notch_area = 2.0 * r * r / 2.0 * (8.0 * (std::f64::consts::PI / 16.0).sin() - 1.0);
    let expected = v0 - corners as f64 * notch_area * depth;
    assert!(
        (v1 - expected).abs() < 0.01 * (v0 - expected),
        "notched {v1:.1} mm³, unnotched {v0:.1} mm³ less {corners} notches of {:.1} mm³: {expected:.1} mm³",
        notch_area * depth
    );
}
