//! What the controller loads (ROBOT.md, "What is written"): the
//! trajectories as `robot/<module>.json`, and the program in the arm's
//! language: an ABB RAPID module (`.mod`) or a KUKA KRL program (`.src`).
//! Pure text from a [`Program`]; deterministic byte for byte.

use std::fmt::Write;

use nalgebra::UnitQuaternion;

use super::models::Vendor;
use super::{Frame, Program};
use crate::output::json::{self, Json};

/// Fraction of `speed` for the moves into contact (`pick`, `goal`).
pub const CONTACT_SPEED: f64 = 0.2;

/// Gripper output: 1 closes it on the plate, 0 opens it.
pub const GRIPPER_SIGNAL: &str = "doGripper";

/// Seconds the program waits for the gripper after switching it.
pub const GRIPPER_WAIT: f64 = 0.5;

/// The quaternion `[w, x, y, z]` with `w ≥ 0` (one of the two signs, always
/// the same).
pub fn quaternion(r: &UnitQuaternion<f64>) -> [f64; 4] {
    let q = r.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.w, s * q.i, s * q.j, s * q.k]
}

fn numbers(v: &[f64]) -> Json {
    Json::Array(v.iter().map(|&x| Json::Number(x)).collect())
}

/// `robot/<module>.json` in the contract's shape, with `engagement`,
/// `configuration` and `margin` added.
pub fn program_json(p: &Program) -> String {
    let plates = p
        .plates
        .iter()
        .map(|path| {
            let frames = path
                .frames
                .iter()
                .map(|f| {
                    Json::Object(vec![
                        ("name", Json::String(f.name.into())),
                        (
                            "move",
                            Json::String(if f.linear { "linear" } else { "joint" }.into()),
                        ),
                        ("position", numbers(f.position.coords.as_slice())),
                        ("orientation", numbers(&quaternion(&f.rotation))),
                        ("joints", numbers(&f.joints)),
                        ("configuration", Json::Int(i64::from(f.configuration))),
                        (
                            "margin",
                            Json::Object(vec![
                                ("joint", Json::Int(f.margin.0 as i64 + 1)),
                                ("degrees", Json::Number(f.margin.1)),
                            ]),
                        ),
                    ])
                })
                .collect();
            Json::Object(vec![
                ("plate", Json::String(path.name.clone())),
                (
                    "step",
                    path.step.map_or(Json::Null, |s| Json::Int(s as i64)),
                ),
                ("insertion", numbers(path.insertion.as_slice())),
                ("engagement", Json::Number(path.engagement)),
                ("frames", Json::Array(frames)),
            ])
        })
        .collect();
    let mut s = json::to_string(&Json::Object(vec![
        ("format", Json::String("platesd-robot".into())),
        ("version", Json::Int(1)),
        ("module", Json::String(p.module.clone())),
        ("model", Json::String(p.arm.name.into())),
        ("base", numbers(p.base.coords.as_slice())),
        ("tool", numbers(p.tool.as_slice())),
        ("speed", Json::Number(p.speed)),
        ("plates", Json::Array(plates)),
    ]));
    if !s.ends_with('\n') {
        s.push('\n');
    }
    s
}

/// The program's file name: `<module>.mod` or `<module>.src`.
pub fn program_file(p: &Program) -> (String, String) {
    match p.arm.vendor {
        Vendor::Abb => ("mod".into(), rapid(p)),
        Vendor::Kuka => ("src".into(), krl(p)),
    }
}

/// An identifier for the controller: letters, digits and `_`, starting
/// with a letter, at most `max` characters.
fn identifier(prefix: &str, name: &str, max: usize) -> String {
    let mut s: String = format!("{prefix}{name}")
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    s.truncate(max);
    s
}

/// A number in a program: fixed decimals, no negative zero.
fn n(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// A name in a comment: no line breaks.
fn comment(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// ABB's quarter turns of a joint (`cf1`, `cf4`, `cf6`).
fn quarter(degrees: f64) -> i64 {
    (degrees / 90.0).floor() as i64
}

fn target_name(plate: usize, frame: usize, f: &Frame) -> String {
    format!("p{:03}_{frame}_{}", plate + 1, f.name)
}

/// The ABB RAPID module: tooldata of the gripper, one robtarget per frame
/// in the base frame (`wobj0`; base at `base` with the model's axes), the
/// moves with speeds and zones, the gripper signal at `pick` and at the
/// release, a comment per plate and frame.
pub fn rapid(p: &Program) -> String {
    let mut s = String::new();
    let name = identifier("platesd_", &p.module, 32);
    let _ = writeln!(s, "MODULE {name}");
    let _ = writeln!(
        s,
        "  ! platesd robot program: module `{}`, {} plates, {}",
        comment(&p.module),
        p.plates.len(),
        p.arm.name
    );
    let _ = writeln!(
        s,
        "  ! targets in mm in the robot base frame (wobj0): the model's axes, origin at the base ({}, {}, {}) mm of the model",
        n(p.base.x, 3),
        n(p.base.y, 3),
        n(p.base.z, 3)
    );
    let _ = writeln!(
        s,
        "  ! {GRIPPER_SIGNAL} = 1 closes the gripper on a plate, 0 opens it"
    );
    let _ = writeln!(
        s,
        "  PERS tooldata tGripper := [TRUE, [[{}, {}, {}], [1, 0, 0, 0]], [1, [0, 0, 1], [1, 0, 0, 0], 0, 0, 0]];",
        n(p.tool.x, 3),
        n(p.tool.y, 3),
        n(p.tool.z, 3)
    );
    let _ = writeln!(
        s,
        "  CONST speeddata vTravel := [{}, 500, 5000, 1000];",
        n(p.speed, 1)
    );
    let _ = writeln!(
        s,
        "  CONST speeddata vContact := [{}, 100, 5000, 1000];",
        n(p.speed * CONTACT_SPEED, 1)
    );
    for (i, path) in p.plates.iter().enumerate() {
        let _ = writeln!(s, "  ! plate {}", comment(&path.name));
        for (k, f) in path.frames.iter().enumerate() {
            let local = f.position - p.base;
            let q = quaternion(&f.rotation);
            let _ = writeln!(
                s,
                "  CONST robtarget {} := [[{}, {}, {}], [{}, {}, {}, {}], [{}, {}, {}, {}], [9E9, 9E9, 9E9, 9E9, 9E9, 9E9]];",
                target_name(i, k, f),
                n(local.x, 3),
                n(local.y, 3),
                n(local.z, 3),
                n(q[0], 8),
                n(q[1], 8),
                n(q[2], 8),
                n(q[3], 8),
                quarter(f.joints[0]),
                quarter(f.joints[3]),
                quarter(f.joints[5]),
                f.configuration
            );
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "  PROC main()");
    let _ = writeln!(s, "    ConfJ \\On;");
    let _ = writeln!(s, "    ConfL \\On;");
    let _ = writeln!(s, "    SetDO {GRIPPER_SIGNAL}, 0;");
    for (i, path) in p.plates.iter().enumerate() {
        let step = path
            .step
            .map_or_else(|| "first plate".to_string(), |s| format!("step {s}"));
        let _ = writeln!(
            s,
            "    ! plate {}, {step}, insertion ({}, {}, {})",
            comment(&path.name),
            n(path.insertion.x, 4),
            n(path.insertion.y, 4),
            n(path.insertion.z, 4)
        );
        for (k, f) in path.frames.iter().enumerate() {
            let (speed, zone) = match f.name {
                "pick" | "goal" => ("vContact", "fine"),
                "release" => ("vContact", "fine"),
                "safe" => ("vTravel", "z50"),
                _ => ("vTravel", "z10"),
            };
            let instruction = if f.linear { "MoveL" } else { "MoveJ" };
            let _ = writeln!(s, "    ! {}", f.name);
            let _ = writeln!(
                s,
                "    {instruction} {}, {speed}, {zone}, tGripper;",
                target_name(i, k, f)
            );
            match f.name {
                "pick" => {
                    let _ = writeln!(s, "    SetDO {GRIPPER_SIGNAL}, 1;");
                    let _ = writeln!(s, "    WaitTime {};", n(GRIPPER_WAIT, 1));
                }
                "goal" => {
                    let _ = writeln!(s, "    ! release: open the gripper, then back off");
                    let _ = writeln!(s, "    SetDO {GRIPPER_SIGNAL}, 0;");
                    let _ = writeln!(s, "    WaitTime {};", n(GRIPPER_WAIT, 1));
                }
                _ => {}
            }
        }
    }
    let _ = writeln!(s, "  ENDPROC");
    let _ = writeln!(s, "ENDMODULE");
    s
}

/// The KUKA KRL program: every frame as axis angles (`E6AXIS`, the
/// controller's A1…A6), joint moves as `PTP` to them and linear moves as
/// `LIN` to their Cartesian pose, which the controller computes from the
/// same angles with `FORWARD` (every linear move is a pure translation,
/// so it is straight whatever the tool's frame).
pub fn krl(p: &Program) -> String {
    let mut s = String::new();
    let name = identifier("platesd_", &p.module, 24);
    let _ = writeln!(s, "DEF {name}()");
    let _ = writeln!(
        s,
        "; platesd robot program: module `{}`, {} plates, {}",
        comment(&p.module),
        p.plates.len(),
        p.arm.name
    );
    let _ = writeln!(
        s,
        "; axis angles in degrees (A1 ... A6); $BASE is the robot base, at ({}, {}, {}) mm of the model",
        n(p.base.x, 3),
        n(p.base.y, 3),
        n(p.base.z, 3)
    );
    let _ = writeln!(
        s,
        "; $OUT[1] TRUE closes the gripper on a plate, FALSE opens it"
    );
    let _ = writeln!(s, "DECL E6AXIS AX");
    let _ = writeln!(s, "DECL E6POS PX");
    let _ = writeln!(s, "DECL INT ERR");
    let _ = writeln!(s, "BAS(#INITMOV, 0)");
    let _ = writeln!(s, "$BASE = $NULLFRAME");
    let _ = writeln!(
        s,
        "$TOOL = {{X {}, Y {}, Z {}, A 0, B 0, C 0}}",
        n(p.tool.z, 3),
        n(p.tool.y, 3),
        n(-p.tool.x, 3)
    );
    let _ = writeln!(s, "$VEL.CP = {}", n(p.speed / 1000.0, 3));
    let _ = writeln!(s, "$OUT[1] = FALSE");
    for path in &p.plates {
        let step = path
            .step
            .map_or_else(|| "first plate".to_string(), |s| format!("step {s}"));
        let _ = writeln!(
            s,
            "; plate {}, {step}, insertion ({}, {}, {})",
            comment(&path.name),
            n(path.insertion.x, 4),
            n(path.insertion.y, 4),
            n(path.insertion.z, 4)
        );
        for f in &path.frames {
            let j = &f.joints;
            let _ = writeln!(s, "; {}", f.name);
            let _ = writeln!(
                s,
                "AX = {{A1 {}, A2 {}, A3 {}, A4 {}, A5 {}, A6 {}, E1 0, E2 0, E3 0, E4 0, E5 0, E6 0}}",
                n(j[0], 4),
                n(j[1], 4),
                n(j[2], 4),
                n(j[3], 4),
                n(j[4], 4),
                n(j[5], 4)
            );
            if f.linear {
                let v = if matches!(f.name, "pick" | "goal" | "release") {
                    p.speed * CONTACT_SPEED
                } else {
                    p.speed
                };
                let _ = writeln!(s, "$VEL.CP = {}", n(v / 1000.0, 3));
                let _ = writeln!(s, "PX = FORWARD(AX, ERR)");
                let _ = writeln!(s, "LIN PX");
            } else {
                let _ = writeln!(s, "PTP AX C_PTP");
            }
            match f.name {
                "pick" => {
                    let _ = writeln!(s, "$OUT[1] = TRUE");
                    let _ = writeln!(s, "WAIT SEC {}", n(GRIPPER_WAIT, 1));
                }
                "goal" => {
                    let _ = writeln!(s, "; release: open the gripper, then back off");
                    let _ = writeln!(s, "$OUT[1] = FALSE");
                    let _ = writeln!(s, "WAIT SEC {}", n(GRIPPER_WAIT, 1));
                }
                _ => {}
            }
        }
    }
    let _ = writeln!(s, "END");
    s
}
