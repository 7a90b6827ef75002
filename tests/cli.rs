//! The command line end to end: commands, exit codes, artefacts, formats.

mod common;

use common::{Project, datasets, examples};
use predicates::prelude::*;

const GOOD: &str = "units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thickness: 10);
sequence [a, b];
";

#[test]
fn version_and_help() {
    let p = Project::new(&[]);
    p.platesd(&["--version"])
        .success()
        .stdout(predicate::str::starts_with("platesd "));
    p.platesd(&["help"])
        .success()
        .stdout(predicate::str::contains("check").and(predicate::str::contains("build")));
}

#[test]
fn usage_errors_exit_2() {
    let p = Project::new(&[]);
    p.platesd(&[]).code(2);
    p.platesd(&["check"]).code(2);
    p.platesd(&["frobnicate"]).code(2);
    p.platesd(&["check", "missing.plates"])
        .code(2)
        .stderr(predicate::str::contains(
            "cannot read `missing.plates`: no such file",
        ));
    p.platesd(&["check", "x.plates", "--message-format", "xml"])
        .code(2);
}

#[test]
fn check_writes_nothing_and_build_writes_model_json() {
    let p = Project::new(&[("m.plates", GOOD)]);
    p.platesd(&["check", "m.plates"]).success();
    assert!(!p.path("m.out").exists());
    p.platesd(&["build", "m.plates"])
        .success()
        .stderr(predicate::str::contains("1 written"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.path("m.out/model.json")).unwrap())
            .unwrap();
    assert_eq!(json["format"], "platesd-model");
    assert_eq!(json["version"], 1);
    assert_eq!(json["source"], "m.plates");
    assert_eq!(json["units"], "mm");
    assert_eq!(json["plates"].as_array().unwrap().len(), 2);
    assert_eq!(json["plates"][1]["name"], "b");
    assert_eq!(json["plates"][0]["thickness"], 10.0);
    // A second build changes nothing on disk.
    p.platesd(&["build", "m.plates"])
        .success()
        .stderr(predicate::str::contains("0 written, 1 unchanged"));
}

#[test]
fn build_with_errors_writes_nothing_and_exits_1() {
    let bad = GOOD.replace("sequence [a, b];", "sequence [a, c];");
    let p = Project::new(&[("m.plates", &bad)]);
    p.platesd(&["build", "m.plates"]).code(1).stderr(
        predicate::str::contains("error[P0201]").and(predicate::str::contains("nothing written")),
    );
    assert!(!p.path("m.out").exists());
}

#[test]
fn output_directory_from_file_and_flag() {
    let with_output = format!("{GOOD}output \"artefacts\";\n");
    let p = Project::new(&[("sub/m.plates", &with_output)]);
    p.platesd(&["build", "sub/m.plates"]).success();
    assert!(p.path("sub/artefacts/model.json").exists());
    p.platesd(&["build", "sub/m.plates", "--output", "elsewhere"])
        .success();
    assert!(p.path("elsewhere/model.json").exists());
}

#[test]
fn unwritable_output_exits_2() {
    let p = Project::new(&[("m.plates", GOOD), ("blocker", "a file, not a directory")]);
    p.platesd(&["build", "m.plates", "--output", "blocker/out"])
        .code(2);
}

#[test]
fn build_is_deterministic() {
    let p = Project::new(&[("m.plates", GOOD)]);
    p.platesd(&["build", "m.plates", "--output", "one"])
        .success();
    p.platesd(&["build", "m.plates", "--output", "two"])
        .success();
    assert_eq!(
        std::fs::read(p.path("one/model.json")).unwrap(),
        std::fs::read(p.path("two/model.json")).unwrap()
    );
}

#[test]
fn warnings_do_not_fail_and_quiet_hides_them() {
    let src = GOOD.replace("sequence [a, b];", "sequence [a];");
    let p = Project::new(&[("m.plates", &src)]);
    p.platesd(&["check", "m.plates"])
        .success()
        .stderr(predicate::str::contains("warning[P0206]"));
    p.platesd(&["check", "m.plates", "--quiet"])
        .success()
        .stderr(predicate::str::is_empty());
}

#[test]
fn timings_print_one_line_per_stage() {
    let p = Project::new(&[("m.plates", GOOD)]);
    let out = p
        .platesd(&["build", "m.plates", "--timings", "--quiet"])
        .success();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    for stage in ["read", "parse", "model", "write"] {
        assert!(
            stderr
                .lines()
                .any(|l| l.starts_with(&format!("timing: {stage} ")) && l.ends_with(" ms")),
            "{stage} missing in:\n{stderr}"
        );
    }
}

#[test]
fn several_independent_errors_are_all_reported() {
    let src = "units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10)
plate b = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thickness: 10mm);
contact(a, b): dowel(count: 99);
import \"nowhere.xml\" as n;
sequence [a, b, zz];
";
    let p = Project::new(&[("m.plates", src)]);
    let d = p.diagnostics("m.plates");
    let codes: Vec<&str> = d.iter().map(|d| d["code"].as_str().unwrap()).collect();
    for want in ["P0101", "P0212", "P0401", "P0201"] {
        assert!(codes.contains(&want), "{want} missing in {codes:?}");
    }
}

#[test]
fn json_diagnostics_have_the_documented_fields() {
    let src = GOOD.replace("sequence [a, b];", "sequence [a, bb];");
    let p = Project::new(&[("m.plates", &src)]);
    let d = p.diagnostics("m.plates");
    assert_eq!(d.len(), 1, "{d:?}");
    let d = &d[0];
    for key in [
        "severity",
        "code",
        "message",
        "file",
        "line",
        "column",
        "end_line",
        "end_column",
        "related",
        "notes",
    ] {
        assert!(d.get(key).is_some(), "{key} missing in {d}");
    }
    assert_eq!(d["line"], 4);
    assert_eq!(d["column"], 14);
    assert_eq!(d["end_column"], 16);
}

#[test]
fn every_example_builds() {
    for name in ["box", "beam", "pavilion", "hexshell"] {
        let dir = tempfile::tempdir().unwrap();
        let file = examples().join(name).join(format!("{name}.plates"));
        assert_cmd::Command::cargo_bin("platesd")
            .unwrap()
            .args([
                "build",
                file.to_str().unwrap(),
                "--output",
                dir.path().to_str().unwrap(),
            ])
            .assert()
            .success();
        assert!(dir.path().join("model.json").exists(), "{name}");
    }
}

#[test]
fn every_shared_dataset_imports_with_its_plate_count() {
    let expected = [
        ("type_plates_name_top_to_side_box.xml", 6),
        ("type_plates_name_top_to_side_pairs.xml", 18),
        ("type_plates_name_top_to_top_pairs.xml", 24),
        ("type_plates_name_cross_corners.xml", 20),
        ("type_plates_name_cross_square_reciprocal_two_sides.xml", 24),
        ("type_plates_name_cross_vda_hexshell.xml", 143),
        ("type_plates_name_side_to_side_edge_outofplane_box.xml", 6),
        ("type_plates_name_side_to_side_edge_outofplane_tetra.xml", 4),
        (
            "type_plates_name_side_to_side_edge_outofplane_icosahedron.xml",
            20,
        ),
        (
            "type_plates_name_side_to_side_edge_inplane_hilti_9_quads.xml",
            9,
        ),
        (
            "type_plates_name_side_to_side_edge_inplane_hexshell.xml",
            23,
        ),
        (
            "type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box.xml",
            4,
        ),
        ("type_plates_name_hexbox_and_corner.xml", 11),
        (
            "type_plates_name_joint_linking_vidychapel_one_layer.xml",
            42,
        ),
    ];
    let listed: Vec<String> = std::fs::read_dir(datasets())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".xml"))
        .collect();
    assert_eq!(
        listed.len(),
        expected.len(),
        "a dataset is not covered: {listed:?}"
    );
    for (file, count) in expected {
        let src = format!("import \"{}\" as d;\n", datasets().join(file).display());
        let p = Project::new(&[("d.plates", &src)]);
        p.platesd(&["build", "d.plates"]).success();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.path("d.out/model.json")).unwrap())
                .unwrap();
        assert_eq!(json["plates"].as_array().unwrap().len(), count, "{file}");
    }
}
