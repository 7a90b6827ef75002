//! Inputs that must not eat the machine or mislead: special files, sizes,
//! bytes that are not text (issue 14, "Resources" and "Messages").

mod common;

use std::time::Duration;

use assert_cmd::Command;
use common::Project;
use predicates::prelude::*;

/// A bound no sane run of these tests comes near: a hang fails, not blocks.
const LIMIT: Duration = Duration::from_secs(20);

/// `platesd ARGS` in `p`'s directory, killed after [`LIMIT`].
fn platesd(p: &Project, args: &[&str]) -> assert_cmd::assert::Assert {
    Command::cargo_bin("platesd")
        .unwrap()
        .current_dir(p.dir.path())
        .args(args)
        .timeout(LIMIT)
        .assert()
}

/// Makes a FIFO with `mkfifo`, or says why the test skips.
#[cfg(unix)]
fn mkfifo(path: &std::path::Path) -> bool {
    match std::process::Command::new("mkfifo").arg(path).status() {
        Ok(s) if s.success() => true,
        other => {
            eprintln!("skipped: `mkfifo` is not available ({other:?})");
            false
        }
    }
}

#[cfg(unix)]
#[test]
fn a_device_given_as_source_is_refused_not_read() {
    let p = Project::new(&[]);
    if !std::path::Path::new("/dev/zero").exists() {
        eprintln!("skipped: no /dev/zero");
        return;
    }
    platesd(&p, &["check", "/dev/zero"])
        .code(2)
        .stderr(predicate::str::contains(
            "error[P0411]: `/dev/zero` is a character device, not a regular file",
        ));
    std::os::unix::fs::symlink("/dev/zero", p.path("zero.plates")).unwrap();
    platesd(&p, &["build", "zero.plates"])
        .code(2)
        .stderr(predicate::str::contains("error[P0411]").and(predicate::str::contains("help:")));
}

#[cfg(unix)]
#[test]
fn a_fifo_given_as_source_does_not_block() {
    let p = Project::new(&[]);
    if !mkfifo(&p.path("pipe.plates")) {
        return;
    }
    platesd(&p, &["check", "pipe.plates"])
        .code(2)
        .stderr(predicate::str::contains(
            "is a FIFO (named pipe), not a regular file",
        ));
}

#[cfg(unix)]
#[test]
fn devices_fifos_and_links_to_them_imported_are_refused() {
    let p = Project::new(&[(
        "m.plates",
        "import \"/dev/zero\" as z;\nimport \"link.json\" as l;\nimport \"pipe.xml\" as f;\n",
    )]);
    std::os::unix::fs::symlink("/dev/zero", p.path("link.json")).unwrap();
    let fifo = mkfifo(&p.path("pipe.xml"));
    let diagnostics = {
        let out = Command::cargo_bin("platesd")
            .unwrap()
            .current_dir(p.dir.path())
            .args(["check", "m.plates", "--message-format", "json"])
            .timeout(LIMIT)
            .assert()
            .code(1);
        let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        stdout
            .lines()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
            .collect::<Vec<_>>()
    };
    let refused: Vec<_> = diagnostics
        .iter()
        .filter(|d| d["code"] == "P0411")
        .map(|d| d["line"].as_u64().unwrap())
        .collect();
    // `/dev/zero` has no geometry extension (P0221); the others are refused
    // before a byte is read.
    assert_eq!(diagnostics[0]["code"], "P0221");
    assert_eq!(
        refused,
        if fifo { vec![2, 3] } else { vec![2] },
        "{diagnostics:#?}"
    );
    assert!(
        diagnostics[1]["message"]
            .as_str()
            .unwrap()
            .contains("it is a character device, not a regular file"),
        "{diagnostics:#?}"
    );
}

#[test]
fn a_source_that_is_not_utf8_gets_a_code_a_line_and_a_column() {
    let p = Project::new(&[]);
    std::fs::write(p.path("latin1.plates"), b"units mm;\n// caf\xE9\n").unwrap();
    platesd(&p, &["check", "latin1.plates"]).code(2).stderr(
        predicate::str::contains("error[P0109]: `latin1.plates` is not UTF-8 text")
            .and(predicate::str::contains("--> latin1.plates:2:7")),
    );
}

/// The JSON diagnostics of `platesd check FILE`, within [`LIMIT`].
fn diagnostics(p: &Project, file: &str) -> Vec<serde_json::Value> {
    let out = platesd(p, &["check", file, "--message-format", "json"]);
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn square_json(names: &[&str]) -> String {
    let square = |x: f64, z: f64| {
        serde_json::json!([
            [x, 0, z],
            [x + 100.0, 0, z],
            [x + 100.0, 100, z],
            [x, 100, z]
        ])
    };
    let plates: Vec<_> = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let x = 200.0 * i as f64;
            serde_json::json!({"name": n, "bottom": square(x, 0.0), "top": square(x, 10.0)})
        })
        .collect();
    serde_json::json!({ "plates": plates }).to_string()
}

#[test]
fn a_duplicate_import_brings_no_plate() {
    let mut text = String::new();
    for _ in 0..40 {
        text.push_str("import \"p.json\" as shell;\n");
    }
    let p = Project::new(&[("m.plates", &text), ("p.json", &square_json(&["a", "b"]))]);
    let d = diagnostics(&p, "m.plates");
    assert_eq!(d.iter().filter(|d| d["code"] == "P0202").count(), 39);
    // The summary counts the plates of the model: those of the first import.
    platesd(&p, &["check", "m.plates"]).stderr(predicate::str::contains(
        "checked `m.plates`: 2 plates, 39 errors",
    ));
}

#[test]
fn duplicate_ids_and_repeated_coordinates_are_errors() {
    let obj = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no a\nv 0 0 5\nv 1 0 5\nv 0 1 5\nf 4 5 6\n";
    let xml = "<?xml version=\"1.0\"?><Plates><Polyline><point><x>0</x><x>1</x><y>0</y><z>0</z></point></Polyline><Polyline/></Plates>";
    let p = Project::new(&[
        ("j.plates", "import \"p.json\" as p;\n"),
        ("p.json", &square_json(&["a", "b", "a"])),
        ("o.plates", "import \"p.obj\" as p;\n"),
        ("p.obj", obj),
        ("x.plates", "import \"p.xml\" as p;\n"),
        ("p.xml", xml),
    ]);
    let json = diagnostics(&p, "j.plates");
    assert_eq!(json[0]["code"], "P0402", "{json:#?}");
    assert!(
        json[0]["message"]
            .as_str()
            .unwrap()
            .contains("two plates are named `a`"),
        "{json:#?}"
    );
    let obj = diagnostics(&p, "o.plates");
    assert!(
        obj[0]["message"]
            .as_str()
            .unwrap()
            .contains("two plates are named `a` (first at line 1)"),
        "{obj:#?}"
    );
    let xml = diagnostics(&p, "x.plates");
    assert!(
        xml[0]["message"]
            .as_str()
            .unwrap()
            .contains("has <x> twice"),
        "{xml:#?}"
    );
}

#[test]
fn overflowing_values_get_true_messages() {
    let plate = |thickness: &str| {
        format!(
            "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: {thickness});\n"
        )
    };
    let p = Project::new(&[
        ("t.plates", &plate("1e306m")),
        (
            "d.plates",
            &format!(
                "{}{}contact(a, b): default insertion direction((1e308, 1e308, 1e308));\n",
                plate("10"),
                plate("10")
                    .replace("plate a", "plate b")
                    .replace(", 0)", ", 10)")
            ),
        ),
        (
            "c.plates",
            &format!(
                "{}joints {{ edgewise: dovetail(count: 18446744073709551617); }}\n",
                plate("10")
            ),
        ),
    ]);
    let t = diagnostics(&p, "t.plates");
    assert_eq!(t[0]["code"], "P0212", "{t:#?}");
    assert!(
        t[0]["message"].as_str().unwrap().contains("too large"),
        "{t:#?}"
    );
    let d = diagnostics(&p, "d.plates");
    assert!(
        d.iter()
            .all(|d| !d["message"].as_str().unwrap().contains("zero vector")),
        "{d:#?}"
    );
    let c = diagnostics(&p, "c.plates");
    assert_eq!(c[0]["code"], "P0212", "{c:#?}");
    assert!(
        c[0]["message"]
            .as_str()
            .unwrap()
            .contains("whole number is too large"),
        "{c:#?}"
    );
}

#[test]
fn a_lone_cr_is_a_line_break() {
    let text = "units mm;\r// a comment\rsequence [nowhere];\r";
    let p = Project::new(&[("m.plates", text)]);
    // The comment ends at its `\r`: the sequence is read, and its unknown
    // name is placed on line 3 in both formats.
    let d = diagnostics(&p, "m.plates");
    assert_eq!(d[0]["code"], "P0201", "{d:#?}");
    assert_eq!(
        (d[0]["line"].as_u64(), d[0]["column"].as_u64()),
        (Some(3), Some(11))
    );
    platesd(&p, &["check", "m.plates"])
        .code(1)
        .stderr(predicate::str::contains("--> m.plates:3:11"));
    // The formatter keeps the comment and the statement after it.
    platesd(&p, &["fmt", "m.plates"]).success();
    let formatted = std::fs::read_to_string(p.path("m.plates")).unwrap();
    assert!(
        formatted.contains("// a comment") && formatted.contains("sequence [nowhere];"),
        "{formatted:?}"
    );
}

#[test]
fn a_blocked_best_direction_gives_way_to_a_free_one() {
    // `m` lies on `floor` under `roof`, placed first; the contact allows
    // every direction. The best-margin one (the cone's axis) is blocked;
    // others of the domain are free, and one of them is taken.
    let slab = |name: &str, z0: u32| {
        format!(
            "plate {name} = extrude(outline: [(0, 0, {z0}), (100, 0, {z0}), (100, 100, {z0}), (0, 100, {z0})], thickness: 10);\n"
        )
    };
    let text = format!(
        "{}{}{}contact(floor, m): default insertion cone((0, 0, 1), 180deg);\nsequence [floor, roof, m];\n",
        slab("floor", 0),
        slab("m", 10),
        slab("roof", 30)
    );
    let p = Project::new(&[("m.plates", &text)]);
    let d = diagnostics(&p, "m.plates");
    assert!(d.iter().all(|d| d["code"] != "P0304"), "{d:#?}");
    assert!(d.iter().all(|d| d["severity"] != "error"), "{d:#?}");
}

#[test]
fn huge_plates_name_their_size_and_print_no_panic() {
    let slab = |name: &str, z: u32| {
        format!(
            "plate {name} = extrude(outline: [(0, 0, {z}), (1e9, 0, {z}), (1e9, 1e9, {z}), (0, 1e9, {z})], thickness: 10);\n"
        )
    };
    let text = format!("{}{}", slab("a", 0), slab("b", 10));
    let p = Project::new(&[("m.plates", &text)]);
    let out = platesd(&p, &["check", "m.plates"]).code(1);
    let err = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("error[P0608]"), "{err}");
    assert!(
        err.contains("mm across") && err.contains("too large for its details"),
        "{err}"
    );
    assert!(!err.contains("contours cross"), "{err}");
}

#[test]
fn coordinates_that_overflow_are_refused_by_the_importers() {
    let obj = "o slab\nv 0 0 0\nv 1e308 0 0\nv 1e308 1e308 0\nv 0 1e308 0\nv 0 0 20\nv 1e308 0 20\nv 1e308 1e308 20\nv 0 1e308 20\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    let p = Project::new(&[("m.plates", "import \"g.obj\" as g;\n"), ("g.obj", obj)]);
    let d = diagnostics(&p, "m.plates");
    assert_eq!(d[0]["code"], "P0402", "{d:#?}");
    let message = d[0]["message"].as_str().unwrap();
    assert!(message.contains("`1e308` is beyond ±1e100 mm"), "{message}");
    assert!(
        !message.contains("inf") && !message.contains("NaN"),
        "{message}"
    );
}
