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
        .stderr(predicate::str::contains("7 written"));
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
    // model.json, report.md, a solid and a program per plate, the glTF model.
    for f in [
        "mesh/a.stl",
        "mesh/b.stl",
        "mesh/model.glb",
        "gcode/a.nc",
        "gcode/b.nc",
    ] {
        assert!(p.path("m.out").join(f).exists(), "{f}");
    }
    // A second build changes nothing on disk.
    p.platesd(&["build", "m.plates"])
        .success()
        .stderr(predicate::str::contains("0 written, 7 unchanged"));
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
    for stage in ["read", "parse", "model", "topology", "assembly", "write"] {
        assert!(
            stderr
                .lines()
                .any(|l| l.starts_with(&format!("timing: {stage} ")) && l.ends_with(" ms")),
            "{stage} missing in:\n{stderr}"
        );
    }
}

#[test]
fn timings_end_with_what_the_caches_gave() {
    let p = Project::new(&[("m.plates", GOOD)]);
    let out = p
        .platesd(&["check", "m.plates", "m.plates", "--timings", "--quiet"])
        .success();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    let cache: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("timing: cache "))
        .collect();
    // A first solve computes everything; the same file again reuses it all.
    assert_eq!(
        cache,
        [
            "timing: cache parse=run lower=run import=0/0 plates=2/0 broad=run pairs=1/0 assembly=run joints=1/0 solids=2/0 fabrication=2/0 robot=0/0",
            "timing: cache parse=hit lower=hit import=0/0 plates=0/0 broad=hit pairs=0/1 assembly=hit joints=0/1 solids=0/2 fabrication=0/2 robot=0/0",
        ],
        "{stderr}"
    );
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
    let d = d
        .iter()
        .find(|d| d["code"] == "P0201")
        .expect("the unknown name");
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
    for name in ["box", "beam", "pavilion", "hilti"] {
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
        // Plate 36 of the Vidy chapel has a bottom vertex 4 mm out of place
        // (its face is 2.18 mm off planar, 1.28° off parallel): a real
        // defect, reported by default, accepted here with looser tolerances.
        let tolerance = if file.contains("vidychapel") {
            "tolerance(planarity: 2.5mm, angle: 1.5deg);\n"
        } else {
            ""
        };
        let src = format!(
            "{tolerance}import \"{}\" as d;\n",
            datasets().join(file).display()
        );
        // Imported and validated: no geometry diagnostic (P04xx), and the
        // plate count. (In file order, some datasets cannot be assembled:
        // that is the assembly stage's business, tested elsewhere.)
        let p = Project::new(&[("d.plates", &src)]);
        let geometry: Vec<_> = p
            .diagnostics("d.plates")
            .into_iter()
            .filter(|d| d["code"].as_str().unwrap().starts_with("P04") && d["severity"] == "error")
            .collect();
        assert!(geometry.is_empty(), "{file}: {geometry:?}");
        let out = p.platesd(&["check", "d.plates"]);
        let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(
            stderr.contains(&format!("`d.plates`: {count} plates,")),
            "{file}: {stderr}"
        );
    }
}

#[test]
fn a_warped_dataset_plate_is_reported_with_its_measured_value() {
    let file = datasets().join("type_plates_name_joint_linking_vidychapel_one_layer.xml");
    let src = format!("import \"{}\" as d;\n", file.display());
    let p = Project::new(&[("d.plates", &src)]);
    let d = p.diagnostics("d.plates");
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0]["code"], "P0403");
    let message = d[0]["message"].as_str().unwrap();
    assert!(
        message.contains("`d.36`") && message.contains("2.18 mm"),
        "{message}"
    );
    assert_eq!(
        (d[0]["line"].as_u64(), d[0]["column"].as_u64()),
        (Some(1), Some(8))
    );
}

#[test]
fn units_are_converted_to_millimetres() {
    let file = examples().join("pavilion/pavilion.plates");
    let dir = tempfile::tempdir().unwrap();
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
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("model.json")).unwrap())
            .unwrap();
    assert_eq!(json["units"], "mm");
    let plates = json["plates"].as_array().unwrap();
    // `thickness: 0.04` in metres, `40mm`, `4cm`: all 40 mm.
    for p in plates {
        assert_eq!(p["thickness"], 40.0, "{}", p["name"]);
    }
    assert_eq!(plates[0]["area"], 6_000_000.0);
    assert_eq!(
        plates[0]["top"][2],
        serde_json::json!([3000.0, 2000.0, 40.0])
    );
}

#[test]
fn an_import_in_other_units_is_scaled() {
    let json = r#"{"plates": [{"name": "slab",
        "bottom": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
        "top": [[0, 0, 0.02], [1, 0, 0.02], [1, 1, 0.02], [0, 1, 0.02]]}]}"#;
    let src = "import \"slab.json\" as s(units: m);\nsequence [s.slab];\n";
    let p = Project::new(&[("m.plates", src), ("slab.json", json)]);
    p.platesd(&["build", "m.plates"]).success();
    let out: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.path("m.out/model.json")).unwrap())
            .unwrap();
    assert_eq!(out["plates"][0]["name"], "s.slab");
    assert_eq!(out["plates"][0]["thickness"], 20.0);
    assert_eq!(out["plates"][0]["area"], 1_000_000.0);
}

#[test]
fn obj_and_json_imports_name_their_plates() {
    // Two boxes as OBJ objects: one with n-gon faces, one triangulated.
    let obj = "\
o lid
v 0 0 0\nv 100 0 0\nv 100 50 0\nv 0 50 0\nv 0 0 10\nv 100 0 10\nv 100 50 10\nv 0 50 10
f 4 3 2 1\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8
o base
v 0 0 20\nv 100 0 20\nv 100 50 20\nv 0 50 20\nv 0 0 30\nv 100 0 30\nv 100 50 30\nv 0 50 30
f 12 11 10\nf 12 10 9\nf 13 14 15\nf 13 15 16\nf 9 10 14\nf 9 14 13\nf 10 11 15\nf 10 15 14
f 11 12 16\nf 11 16 15\nf 12 9 13\nf 12 13 16
";
    let json = r#"{"plates": [{"name": "ring",
        "bottom": [[0, 0, 100], [100, 0, 100], [100, 100, 100], [0, 100, 100]],
        "top": [[0, 0, 110], [100, 0, 110], [100, 100, 110], [0, 100, 110]],
        "holes": [{"bottom": [[40, 40, 100], [60, 40, 100], [60, 60, 100], [40, 60, 100]],
                   "top": [[40, 40, 110], [60, 40, 110], [60, 60, 110], [40, 60, 110]]}]},
        {"bottom": [[0, 0, 200], [10, 0, 200], [10, 10, 200]], "top": [[0, 0, 205], [10, 0, 205], [10, 10, 205]]}]}"#;
    let src = "import \"boxes.obj\" as o;\nimport \"plates.json\" as j;\nplate cover = j.1;\nsequence [o.base, o.lid, j.ring, cover];\n";
    let p = Project::new(&[("m.plates", src), ("boxes.obj", obj), ("plates.json", json)]);
    p.platesd(&["build", "m.plates"]).success();
    let out: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.path("m.out/model.json")).unwrap())
            .unwrap();
    let names: Vec<&str> = out["plates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["o.lid", "o.base", "j.ring", "cover"]);
    let plates = out["plates"].as_array().unwrap();
    assert_eq!(plates[0]["thickness"], 10.0);
    assert_eq!(plates[1]["thickness"], 10.0);
    assert_eq!(plates[1]["area"], 5000.0);
    assert_eq!(plates[2]["holes"], 1);
    assert_eq!(plates[2]["area"], 9600.0);
    assert_eq!(plates[3]["thickness"], 5.0);
}
