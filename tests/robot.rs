//! The robot stage end to end (ROBOT.md, "How it is checked"): the frames
//! where the contract puts them, the written joints checked by forward
//! kinematics written out here independently of the solver crate, the
//! stack order, no configuration flip along linear moves, refusals at the
//! `robot` line with nothing written, RAPID through `rapidchecker`, and
//! byte-identical rebuilds.

mod common;

use std::path::{Path, PathBuf};

use common::{Project, examples};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;

/// An arm's kinematics written out (OPW geometry: Brandstötter et al.
/// 2014), mm and radians: J1 about the base's z; the shoulder `a1` ahead
/// and `c1` up; J2 and J3 about y, with the lower arm `c2` and the forearm
/// `c3` (offset `a2` from the elbow); the wrist J4 about the forearm, J5
/// about y, `c4` to the flange, J6 about the flange's z.
struct Chain {
    a1: f64,
    a2: f64,
    b: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    c4: f64,
    offsets: [f64; 6],
    signs: [f64; 6],
}

/// The IRB 6400 of ROBOT.md's table.
const IRB6400: Chain = Chain {
    a1: 240.0,
    a2: -225.0,
    b: 0.0,
    c1: 800.0,
    c2: 1050.0,
    c3: 1520.0,
    c4: 200.0,
    offsets: [0.0, 0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0],
    signs: [1.0; 6],
};

/// The KR 150 R3100-2 as published with the OPW solver.
const KR150: Chain = Chain {
    a1: 330.0,
    a2: -115.0,
    b: 0.0,
    c1: 645.0,
    c2: 1350.0,
    c3: 1420.0,
    c4: 215.0,
    offsets: [0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
    signs: [-1.0, 1.0, 1.0, -1.0, 1.0, -1.0],
};

impl Chain {
    /// The flange in the base frame for controller angles in degrees.
    fn flange(&self, joints: &[f64]) -> Isometry3<f64> {
        let q: Vec<f64> = (0..6)
            .map(|i| joints[i].to_radians() * self.signs[i] - self.offsets[i])
            .collect();
        let rz = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
        let ry = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a);
        let t = |x: f64, y: f64, z: f64| {
            Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
        };
        let r = |u: UnitQuaternion<f64>| Isometry3::from_parts(Translation3::identity(), u);
        r(rz(q[0]))
            * t(self.a1, self.b, self.c1)
            * r(ry(q[1]))
            * t(0.0, 0.0, self.c2)
            * r(ry(q[2]))
            * t(self.a2, 0.0, self.c3)
            * r(rz(q[3]))
            * r(ry(q[4]))
            * t(0.0, 0.0, self.c4)
            * r(rz(q[5]))
    }
}

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

fn quat(v: &Value) -> UnitQuaternion<f64> {
    let q: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// Builds `file` into `out`; panics unless it succeeds.
fn build(file: &Path, out: &Path) {
    let o = assert_cmd::Command::cargo_bin("platesd")
        .unwrap()
        .args([
            "build",
            file.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn read_json(path: PathBuf) -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap()
}

/// The box example with its robot statement replaced by `robot`.
fn box_with(robot: &str) -> Project {
    let text = std::fs::read_to_string(examples().join("box/box.plates")).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("robot "))
        .expect("the box's robot");
    let text = text.replace(line, robot);
    let xml = std::fs::read_to_string(examples().join("box/box.xml")).unwrap();
    Project::new(&[("box.plates", &text), ("box.xml", &xml)])
}

/// Every frame of `program`: the chain's flange at the written joints,
/// with the base and the tool offset, is the frame within 0.1 mm and 0.1°.
/// Returns the number of frames checked.
fn check_forward(program: &Value, chain: &Chain) -> usize {
    let base = v3(&program["base"]);
    let tool = v3(&program["tool"]);
    let mut n = 0;
    for plate in program["plates"].as_array().unwrap() {
        for f in plate["frames"].as_array().unwrap() {
            let joints: Vec<f64> = f["joints"]
                .as_array()
                .unwrap()
                .iter()
                .map(|j| j.as_f64().unwrap())
                .collect();
            let flange = chain.flange(&joints);
            let tcp = flange * Point3::from(tool);
            let position = Point3::from(base + tcp.coords);
            let want = Point3::from(v3(&f["position"]));
            let err = (position - want).norm();
            assert!(err < 0.1, "{} {}: {err} mm off", plate["plate"], f["name"]);
            let angle = flange
                .rotation
                .angle_to(&quat(&f["orientation"]))
                .to_degrees();
            assert!(
                angle < 0.1,
                "{} {}: {angle}° off",
                plate["plate"],
                f["name"]
            );
            n += 1;
        }
    }
    n
}

#[test]
fn forward_kinematics_of_the_written_joints_gives_every_frame() {
    let mut checked = 0;
    for (example, modules) in [
        ("box", vec!["sequence"]),
        ("pavilion", vec!["west", "east"]),
        ("arch", vec!["arch_1"]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        build(
            &examples().join(example).join(format!("{example}.plates")),
            dir.path(),
        );
        for m in modules {
            let program = read_json(dir.path().join(format!("robot/{m}.json")));
            assert_eq!(program["model"], "abb_irb6400");
            checked += check_forward(&program, &IRB6400);
        }
    }
    // 6 + 2 + 2 + 13 plates, ten frames each.
    assert_eq!(checked, 230);
}

/// The box assembled by a KUKA arm with a 150 mm gripper.
const KUKA_BOX: &str = "robot arm(model: kuka_kr150_r3100, base: (-800, -1000, 300), stack: (-1500, -600, 0), safe: (0, -1000, 1500), tool: (0, 0, 150));";

#[test]
fn a_kuka_arm_gets_a_krl_program_whose_joints_give_every_frame() {
    let p = box_with(KUKA_BOX);
    let out = p.path("out");
    build(&p.path("box.plates"), &out);
    let program = read_json(out.join("robot/sequence.json"));
    assert_eq!(program["tool"], serde_json::json!([0.0, 0.0, 150.0]));
    assert_eq!(check_forward(&program, &KR150), 60);
    let krl = std::fs::read_to_string(out.join("robot/sequence.src")).unwrap();
    assert!(krl.starts_with("DEF platesd_sequence()"), "{krl}");
    assert!(krl.trim_end().ends_with("END"));
    assert_eq!(krl.matches("PTP AX").count(), 6 * 4);
    assert_eq!(krl.matches("LIN PX").count(), 6 * 6);
    assert!(!out.join("robot/sequence.mod").exists());
}

#[test]
fn frames_sit_where_the_contract_puts_them() {
    let p = box_with(
        "robot arm(base: (-800, -1000, 300), stack: (-1500, -600, 0), approach: 120mm, retreat: 15mm);",
    );
    let out = p.path("out");
    build(&p.path("box.plates"), &out);
    let program = read_json(out.join("robot/sequence.json"));
    let model = read_json(out.join("model.json"));
    let (a, r) = (120.0, 15.0);
    let z = Vector3::z();
    let plates = program["plates"].as_array().unwrap();
    assert_eq!(plates.len(), 6);
    let names: Vec<&str> = plates
        .iter()
        .map(|p| p["plate"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["floor", "box.1", "box.2", "box.3", "box.4", "lid"]);
    // The first plate has no step: straight down.
    assert_eq!(plates[0]["step"], Value::Null);
    assert_eq!(plates[0]["insertion"], serde_json::json!([0.0, 0.0, -1.0]));
    let close = |a: Vector3<f64>, b: Vector3<f64>, what: &str| {
        assert!((a - b).norm() < 1e-4, "{what}: {a:?} against {b:?}");
    };
    for plate in plates {
        let f = plate["frames"].as_array().unwrap();
        let frame_names: Vec<&str> = f.iter().map(|f| f["name"].as_str().unwrap()).collect();
        assert_eq!(
            frame_names,
            [
                "safe",
                "above_pick",
                "pick",
                "lift",
                "safe",
                "above_goal",
                "near_goal",
                "goal",
                "release",
                "clear"
            ]
        );
        let moves: Vec<&str> = f.iter().map(|f| f["move"].as_str().unwrap()).collect();
        assert_eq!(
            moves,
            [
                "joint", "joint", "linear", "linear", "joint", "joint", "linear", "linear",
                "linear", "linear"
            ]
        );
        let pos = |i: usize| v3(&f[i]["position"]);
        let v = v3(&plate["insertion"]);
        let what = plate["plate"].as_str().unwrap();
        // Safe: the flange at zero joints, 1960 mm ahead and 2075 mm up.
        close(
            pos(0),
            Vector3::new(-800.0 + 1960.0, -1000.0, 300.0 + 2075.0),
            what,
        );
        close(pos(4), pos(0), what);
        close(pos(1), pos(2) + z * a, what);
        close(pos(3), pos(2) + z * a, what);
        close(pos(6), pos(7) - v * a, what);
        close(pos(5), pos(6) + z * a, what);
        let tool_z = quat(&f[7]["orientation"]) * Vector3::z();
        close(pos(8), pos(7) - tool_z * r, what);
        close(pos(9), pos(8) + z * a, what);
        // The pick frames look straight down, the place frames into the
        // plate's top face at its centroid (these plates are rectangles).
        for frame in &f[..5] {
            close(quat(&frame["orientation"]) * Vector3::z(), -z, what);
        }
        let m = model["plates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == plate["plate"])
            .unwrap();
        close(tool_z, -v3(&m["normal"]), what);
        let top: Vec<Vector3<f64>> = m["top"].as_array().unwrap().iter().map(v3).collect();
        let centroid = top.iter().sum::<Vector3<f64>>() / top.len() as f64;
        close(pos(7), centroid, what);
        assert_eq!(
            m["robot"],
            serde_json::json!({"module": "sequence", "frames": 10, "reachable": true})
        );
    }
}

#[test]
fn the_stack_has_the_first_plate_on_top_each_on_the_one_below() {
    let dir = tempfile::tempdir().unwrap();
    build(&examples().join("arch/arch.plates"), dir.path());
    let program = read_json(dir.path().join("robot/arch_1.json"));
    let model = read_json(dir.path().join("model.json"));
    let thickness = |name: &Value| {
        model["plates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| &p["name"] == name)
            .unwrap()["thickness"]
            .as_f64()
            .unwrap()
    };
    let plates = program["plates"].as_array().unwrap();
    assert_eq!(plates.len(), 13);
    let picks: Vec<Vector3<f64>> = plates
        .iter()
        .map(|p| v3(&p["frames"][2]["position"]))
        .collect();
    for (i, pick) in picks.iter().enumerate() {
        assert_eq!(plates[i]["plate"], format!("a1_{i}"));
        assert!((pick.x - 1300.0).abs() < 1e-6 && (pick.y + 1800.0).abs() < 1e-6);
        let below = if i + 1 < picks.len() {
            picks[i + 1].z
        } else {
            0.0
        };
        assert!(
            (pick.z - below - thickness(&plates[i]["plate"])).abs() < 1e-6,
            "plate {i}"
        );
    }
    // 13 plates of 40 mm.
    assert!((picks[0].z - 520.0).abs() < 1e-6);
}

#[test]
fn no_linear_move_flips_the_configuration() {
    for example in ["box", "pavilion", "arch"] {
        let dir = tempfile::tempdir().unwrap();
        build(
            &examples().join(example).join(format!("{example}.plates")),
            dir.path(),
        );
        for entry in std::fs::read_dir(dir.path().join("robot")).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "json") {
                continue;
            }
            let program = read_json(path);
            for plate in program["plates"].as_array().unwrap() {
                let f = plate["frames"].as_array().unwrap();
                for i in 1..f.len() {
                    if f[i]["move"] != "linear" {
                        continue;
                    }
                    let joints = |k: usize| -> Vec<f64> {
                        f[k]["joints"]
                            .as_array()
                            .unwrap()
                            .iter()
                            .map(|j| j.as_f64().unwrap())
                            .collect()
                    };
                    let (a, b) = (joints(i - 1), joints(i));
                    // A 100 mm move turns no joint by more than 20°, and
                    // the wrist stays on its side of the singularity.
                    for j in 0..6 {
                        assert!(
                            (a[j] - b[j]).abs() < 20.0,
                            "{} {} joint {}: {} → {}",
                            plate["plate"],
                            f[i]["name"],
                            j + 1,
                            a[j],
                            b[j]
                        );
                    }
                    assert_eq!(a[4].signum(), b[4].signum());
                    assert_eq!(f[i]["configuration"], f[i - 1]["configuration"]);
                }
            }
        }
    }
}

/// The diagnostics of `platesd check` on the project's box, and whether
/// `build` wrote anything.
fn refused(p: &Project) -> (Vec<Value>, bool) {
    let d = p.diagnostics("box.plates");
    let out = p.path("out");
    let o = assert_cmd::Command::cargo_bin("platesd")
        .unwrap()
        .args([
            "build",
            p.path("box.plates").to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    (d, out.exists())
}

#[test]
fn a_frame_out_of_reach_is_an_error_at_the_robot_line_and_nothing_is_written() {
    let p = box_with("robot arm(base: (-8000, -1000, 300), stack: (-1500, -600, 0));");
    let (d, written) = refused(&p);
    assert!(!written);
    let e = d
        .iter()
        .find(|d| d["code"] == "P0804")
        .expect("out of reach");
    assert_eq!(e["severity"], "error");
    assert_eq!(e["line"], 33);
    let m = e["message"].as_str().unwrap();
    assert!(
        m.contains("module `sequence`")
            && m.contains("from the base, the abb_irb6400 reaches 3.03 m"),
        "{m}"
    );
    assert!(m.contains("of `floor`"), "{m}");
    assert!(
        e["notes"].to_string().contains("move `stack` (or `base`)"),
        "{}",
        e["notes"]
    );
}

#[test]
fn an_approach_shorter_than_the_joints_engagement_is_an_error() {
    let p =
        box_with("robot arm(base: (-800, -1000, 300), stack: (-1500, -600, 0), approach: 5mm);");
    let (d, written) = refused(&p);
    assert!(!written);
    let e = d
        .iter()
        .find(|d| d["code"] == "P0803")
        .expect("short approach");
    assert_eq!(e["line"], 33);
    let m = e["message"].as_str().unwrap();
    assert!(
        m.contains("`approach` is 5 mm") && m.contains("engage over 20.0 mm"),
        "{m}"
    );
    assert!(m.contains("`near_goal` of `box.1`, step 4"), "{m}");
}

#[test]
fn an_unknown_module_and_a_missing_stack_are_errors() {
    let p = box_with("robot arm(modules: [wals]);");
    let d = p.diagnostics("box.plates");
    assert!(d.iter().any(|d| d["code"] == "P0801"), "{d:?}");
    let p = box_with("robot arm(stack: (-1500, -600, 0), modules: [wals]);");
    let d = p.diagnostics("box.plates");
    let e = d
        .iter()
        .find(|d| d["code"] == "P0802")
        .expect("unknown module");
    assert!(e["notes"].to_string().contains("did you mean `walls`?"));
}

/// A Python with `rapidchecker`, if one is installed: `RAPIDCHECKER_PYTHON`,
/// the venvs `.ci/run` makes, or `python3`.
fn rapidchecker() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let candidates = std::env::var_os("RAPIDCHECKER_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([
            root.join(".ci/venv/bin/python"),
            root.join("target/rapid-venv/bin/python"),
            PathBuf::from("python3"),
        ]);
    candidates.into_iter().find(|python| {
        std::process::Command::new(python)
            .args(["-c", "import rapidchecker"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

#[test]
fn rapid_modules_pass_rapidchecker() {
    let Some(python) = rapidchecker() else {
        eprintln!(
            "skipped: no Python with `rapidchecker` (pip install rapidchecker, or run .ci/run)"
        );
        return;
    };
    for (example, module) in [
        ("box", "sequence"),
        ("pavilion", "west"),
        ("arch", "arch_1"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        build(
            &examples().join(example).join(format!("{example}.plates")),
            dir.path(),
        );
        let file = dir.path().join(format!("robot/{module}.mod"));
        let o = std::process::Command::new(&python)
            .args(["-m", "rapidchecker"])
            .arg(&file)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{example}: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // The checker does refuse a broken module.
    let dir = tempfile::tempdir().unwrap();
    build(&examples().join("box/box.plates"), dir.path());
    let file = dir.path().join("robot/sequence.mod");
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replacen("ConfJ \\On;", "ConfJ \\On", 1);
    std::fs::write(&file, text).unwrap();
    let o = std::process::Command::new(&python)
        .args(["-m", "rapidchecker"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(!o.status.success());
}

#[test]
fn rebuilding_gives_byte_identical_programs() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let file = examples().join("arch/arch.plates");
    build(&file, a.path());
    build(&file, b.path());
    for name in ["arch_1.json", "arch_1.mod"] {
        let x = std::fs::read(a.path().join("robot").join(name)).unwrap();
        let y = std::fs::read(b.path().join("robot").join(name)).unwrap();
        assert!(x == y, "{name} differs");
    }
    let manifest = std::fs::read_to_string(a.path().join("platesd-manifest.json")).unwrap();
    assert!(manifest.contains("robot/arch_1.mod"), "{manifest}");
}

#[test]
fn snapshot_of_the_pavilions_rapid_module() {
    let dir = tempfile::tempdir().unwrap();
    build(&examples().join("pavilion/pavilion.plates"), dir.path());
    insta::assert_snapshot!(std::fs::read_to_string(dir.path().join("robot/west.mod")).unwrap());
}

#[test]
fn snapshot_of_a_krl_program() {
    let p = box_with(KUKA_BOX);
    build(&p.path("box.plates"), &p.path("out"));
    insta::assert_snapshot!(std::fs::read_to_string(p.path("out/robot/sequence.src")).unwrap());
}

/// Where the box's arm stands decides which frame fails, and how: each
/// refusal (and the warning) at the `robot` line, with its figure.
#[test]
fn joint_limits_singularities_flips_and_near_limits_are_reported_with_their_figures() {
    for (base, code, severity, words) in [
        (
            "(-1000, -600, 0)",
            "P0805",
            "error",
            "`above_pick` of `floor` (its first plate): joint 3 at",
        ),
        ("(-1000, -1000, 0)", "P0806", "error", "joint 5 at"),
        (
            "(250, -600, 0)",
            "P0807",
            "error",
            "would change the arm's configuration (cfx",
        ),
        ("(-1000, -1000, 500)", "P0808", "warning", "from its limit"),
    ] {
        let p = box_with(&format!(
            "robot arm(base: {base}, stack: (-1500, -600, 0));"
        ));
        let d = p.diagnostics("box.plates");
        let e = d
            .iter()
            .find(|d| d["code"] == code)
            .unwrap_or_else(|| panic!("{code} for base {base}: {d:?}"));
        assert_eq!(e["severity"], severity, "{e}");
        assert_eq!(e["line"], 33);
        let m = e["message"].as_str().unwrap();
        assert!(
            m.starts_with("module `sequence`: `") && m.contains(words),
            "{m}"
        );
    }
}
