//! Snapshots of what people read: rendered diagnostics and `model.json`.
//! A change here is reviewed like code (`cargo insta review`).

mod common;

use common::{Project, examples};

fn stderr_of(p: &Project, args: &[&str]) -> String {
    let out = p.platesd(args);
    String::from_utf8(out.get_output().stderr.clone()).unwrap()
}

#[test]
fn human_diagnostics_of_a_file_with_several_mistakes() {
    let src = "units mm;
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10)
plate b = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thikness: 10mm);
plate é = loft(top: [(0, 0, 30), (1, 0, 30), (1, 1, 30)], bottom: [(0, 0, 20), (1, 0, 20)]);
contact(a, b): dowel(count: 99, radius: 30deg);
joints { edgewise: finger; }
module walls = [a, b];
sequence [walls, [a, zz]];
";
    let p = Project::new(&[("mistakes.plates", src)]);
    insta::assert_snapshot!(stderr_of(&p, &["check", "mistakes.plates"]));
}

/// The model.json `build` writes for an example.
fn model_json_of(example: &str) -> String {
    let p = Project::new(&[]);
    let file = examples().join(format!("{example}/{example}.plates"));
    let out = p.path("out");
    p.platesd(&[
        "build",
        file.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ])
    .success();
    std::fs::read_to_string(out.join("model.json")).unwrap()
}

#[test]
fn model_json_of_the_beam_example() {
    insta::assert_snapshot!(model_json_of("beam"));
}

/// With a machine (each plate's `fabrication`) and a robot (`robot`); the
/// document is streamed (issue 12), these were blessed when the stream was
/// shown byte-identical to the value tree it replaced.
#[test]
fn model_json_of_the_box_example() {
    insta::assert_snapshot!(model_json_of("box"));
}

#[test]
fn model_json_of_the_pavilion_example() {
    insta::assert_snapshot!(model_json_of("pavilion"));
}
