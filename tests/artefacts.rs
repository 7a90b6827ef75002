//! A build touches only what it wrote (issue 14, "Files"): the manifest,
//! pruning by it only, foreign files, shared outputs, inputs, name clashes,
//! temporaries and a failure partway.

mod common;

use std::fs;

use common::Project;
use predicates::prelude::*;
use serde_json::{Value, json};

/// Two stacked plates `a` and `b`, then `rest`.
fn two_plates(rest: &str) -> String {
    format!(
        "units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thickness: 10);
{rest}"
    )
}

fn manifest(p: &Project, dir: &str) -> Value {
    let text = fs::read_to_string(p.path(dir).join("platesd-manifest.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn stderr(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&a.get_output().stderr).into_owned()
}

#[test]
fn the_manifest_lists_the_artefacts_and_is_written_complete() {
    let p = Project::new(&[("m.plates", &two_plates(""))]);
    p.platesd(&["build", "m.plates"]).success();
    let m = manifest(&p, "m.out");
    assert_eq!(m["format"], "platesd-manifest");
    assert_eq!(m["complete"], true);
    assert_eq!(m["source"], "m.plates");
    assert_eq!(
        m["files"],
        json!([
            "gcode/a.nc",
            "gcode/b.nc",
            "mesh/a.stl",
            "mesh/b.stl",
            "mesh/model.glb",
            "model.json",
            "report.md"
        ])
    );
    // A build that changes nothing rewrites nothing, the manifest included.
    let before = fs::metadata(p.path("m.out/platesd-manifest.json"))
        .unwrap()
        .modified()
        .unwrap();
    p.platesd(&["build", "m.plates"])
        .success()
        .stderr(predicate::str::contains("0 written, 7 unchanged"));
    let after = fs::metadata(p.path("m.out/platesd-manifest.json"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after);
}

#[test]
fn only_files_of_the_previous_manifest_are_pruned() {
    let p = Project::new(&[
        ("src/m.plates", &two_plates("output \"../victim\";\n")),
        ("victim/mesh/my_part.stl", "solid mine\nendsolid mine\n"),
        ("victim/notes.md", "mine"),
    ]);
    p.platesd(&["build", "src/m.plates"]).success();
    assert!(p.path("victim/mesh/a.stl").exists());
    assert!(
        p.path("victim/mesh/my_part.stl").exists(),
        "a foreign STL was pruned"
    );
    // Plate `b` is renamed: its old mesh goes (the manifest lists it), the
    // foreign one stays.
    fs::write(
        p.path("src/m.plates"),
        two_plates("output \"../victim\";\n").replace("plate b", "plate c"),
    )
    .unwrap();
    p.platesd(&["build", "src/m.plates"]).success();
    assert!(!p.path("victim/mesh/b.stl").exists());
    assert!(p.path("victim/mesh/c.stl").exists());
    assert!(p.path("victim/mesh/my_part.stl").exists());
    assert!(p.path("victim/notes.md").exists());
}

#[test]
fn building_into_the_source_directory_leaves_its_meshes_alone() {
    let p = Project::new(&[
        ("m.plates", &two_plates("output \".\";\n")),
        ("mesh/keep.stl", "solid keep\nendsolid keep\n"),
    ]);
    p.platesd(&["build", "m.plates"]).success();
    assert!(p.path("mesh/keep.stl").exists());
    assert!(p.path("mesh/a.stl").exists());
}

#[test]
fn foreign_files_with_an_artefacts_name_are_refused() {
    let p = Project::new(&[
        ("m.plates", &two_plates("output \"victim\";\n")),
        ("victim/mesh/a.stl", "solid mine\nendsolid mine\n"),
    ]);
    let out = p.platesd(&["build", "m.plates"]).code(2);
    let err = stderr(&out);
    assert!(err.contains("error[P1001]"), "{err}");
    assert!(err.contains("`mesh/a.stl`"), "{err}");
    assert!(err.contains("nothing written"), "{err}");
    assert_eq!(
        fs::read_to_string(p.path("victim/mesh/a.stl")).unwrap(),
        "solid mine\nendsolid mine\n"
    );
    assert!(!p.path("victim/model.json").exists());
}

#[test]
fn two_sources_into_one_output_is_an_error() {
    let p = Project::new(&[("a.plates", &two_plates("")), ("b.plates", &two_plates(""))]);
    let out = p
        .platesd(&["build", "a.plates", "b.plates", "--output", "out"])
        .code(2);
    let err = stderr(&out);
    assert!(err.contains("error[P1002]"), "{err}");
    assert!(err.contains("`b.plates`"), "{err}");
    assert!(err.contains("built `a.plates`"), "{err}");
    assert_eq!(manifest(&p, "out")["source"], "a.plates");
}

#[test]
fn a_build_never_overwrites_its_own_input() {
    let geometry = json!({"plates": [{"name": "p", "bottom": [[0, 0, 0], [100, 0, 0], [100, 100, 0], [0, 100, 0]], "top": [[0, 0, 10], [100, 0, 10], [100, 100, 10], [0, 100, 10]]}]}).to_string();
    let p = Project::new(&[
        ("m.plates", "import \"model.json\" as j;\noutput \".\";\n"),
        ("model.json", &geometry),
    ]);
    let out = p.platesd(&["build", "m.plates"]).code(2);
    let err = stderr(&out);
    assert!(err.contains("error[P1003]"), "{err}");
    assert!(err.contains("would overwrite `./model.json`"), "{err}");
    assert_eq!(fs::read_to_string(p.path("model.json")).unwrap(), geometry);
}

#[test]
fn clashing_sanitised_names_get_distinct_files() {
    let square = |x: f64, z: f64| {
        json!([
            [x, 0, z],
            [x + 100.0, 0, z],
            [x + 100.0, 100, z],
            [x, 100, z]
        ])
    };
    let plates: Vec<Value> = ["a_.2", "a_", "a ", "A_"]
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let x = 200.0 * i as f64;
            json!({"name": name, "bottom": square(x, 0.0), "top": square(x, 10.0)})
        })
        .collect();
    let p = Project::new(&[
        ("m.plates", "import \"p.json\" as p;\n"),
        ("p.json", &json!({ "plates": plates }).to_string()),
    ]);
    p.platesd(&["build", "m.plates"]).success();
    // Sanitised: `p.a_.2`, `p.a_`, `p.a_`, `p.A_`: the free names stay, the
    // third takes its index, and that is taken too, so a counter follows;
    // `A_` is `a_` to a case-insensitive file system.
    assert_eq!(
        manifest(&p, "m.out")["files"],
        json!([
            "gcode/p.A_.3.nc",
            "gcode/p.a_.2.1.nc",
            "gcode/p.a_.2.nc",
            "gcode/p.a_.nc",
            "mesh/model.glb",
            "mesh/p.A_.3.stl",
            "mesh/p.a_.2.1.stl",
            "mesh/p.a_.2.stl",
            "mesh/p.a_.stl",
            "model.json",
            "report.md"
        ])
    );
}

#[test]
fn stale_temporaries_are_cleaned() {
    let p = Project::new(&[("m.plates", &two_plates(""))]);
    p.platesd(&["build", "m.plates"]).success();
    // A build killed mid-write (no process has so large a pid).
    let temp = p.path("m.out/mesh/.a.stl.tmp-4000000000");
    fs::write(&temp, "half").unwrap();
    p.platesd(&["build", "m.plates"]).success();
    if std::path::Path::new("/proc/self").exists() {
        assert!(!temp.exists());
    } else {
        eprintln!("skipped: no /proc to tell dead builds from live ones");
    }
}

#[test]
fn a_failure_partway_says_what_was_and_was_not_written() {
    let p = Project::new(&[("m.plates", &two_plates(""))]);
    p.platesd(&["build", "m.plates"]).success();
    // `mesh/b.stl` becomes a directory that a rename cannot replace.
    fs::remove_file(p.path("m.out/mesh/b.stl")).unwrap();
    fs::create_dir_all(p.path("m.out/mesh/b.stl/x")).unwrap();
    fs::write(
        p.path("m.plates"),
        two_plates("").replace("100, 100, 10", "100, 90, 10"),
    )
    .unwrap();
    let out = p.platesd(&["build", "m.plates"]).code(2);
    let err = stderr(&out);
    assert!(err.contains("error[P1004]"), "{err}");
    assert!(
        err.contains("= note: up to date: gcode/a.nc, gcode/b.nc, mesh/a.stl\n"),
        "{err}"
    );
    assert!(
        err.contains("= note: not written: mesh/b.stl, mesh/model.glb, model.json, report.md"),
        "{err}"
    );
    assert_eq!(manifest(&p, "m.out")["complete"], false);
}
