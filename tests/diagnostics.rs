//! Every diagnostic code, triggered by a bad input, at its expected place.

mod common;

use common::Project;

/// Three separate 100 × 100 × 10 plates `a`, `b`, `c` (no contacts).
const PLATES: &str = "
plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);
plate b = extrude(outline: [(200, 0, 0), (300, 0, 0), (300, 100, 0), (200, 100, 0)], thickness: 10);
plate c = extrude(outline: [(400, 0, 0), (500, 0, 0), (500, 100, 0), (400, 100, 0)], thickness: 10);
";

const BOX_XML: &str = include_str!("../examples/box/box.xml");

/// `nth` for the last occurrence.
const LAST: usize = usize::MAX;

/// 1-based (line, column in scalar values) of the `nth` occurrence of `needle`.
fn position(src: &str, needle: &str, nth: usize) -> (u64, u64) {
    let found: Vec<usize> = src.match_indices(needle).map(|(i, _)| i).collect();
    let pick = if nth == LAST {
        found.last()
    } else {
        found.get(nth)
    };
    let offset = *pick.unwrap_or_else(|| panic!("`{needle}` #{nth} not in source"));
    let before = &src[..offset];
    let line = before.matches('\n').count() as u64 + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() as u64 + 1;
    (line, col)
}

/// Asserts that checking `src` (with `files` beside it) reports `code` at the
/// `nth` occurrence of `needle`, with the given severity.
fn expect_at(
    src: &str,
    files: &[(&str, &str)],
    code: &str,
    needle: &str,
    nth: usize,
    severity: &str,
) {
    let mut all = vec![("main.plates", src)];
    all.extend_from_slice(files);
    let p = Project::new(&all);
    let diags = p.diagnostics("main.plates");
    let (line, col) = position(src, needle, nth);
    let found = diags.iter().any(|d| {
        d["code"] == code && d["line"] == line && d["column"] == col && d["severity"] == severity
    });
    assert!(
        found,
        "expected {severity} {code} at {line}:{col} (`{needle}`), got:\n{}",
        diags
            .iter()
            .map(|d| d.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    );
    for d in &diags {
        assert_eq!(d["file"], "main.plates");
    }
}

/// The error `code` at the last occurrence of `needle`.
fn error_at(src: &str, code: &str, needle: &str) {
    expect_at(src, &[], code, needle, LAST, "error");
}

fn with_plates(rest: &str) -> String {
    format!("{PLATES}{rest}")
}

#[test]
fn p0201_unknown_name_with_suggestion() {
    let src = with_plates("sequence [a, b, cc];\n");
    error_at(&src, "P0201", "cc];");
    let p = Project::new(&[("main.plates", &src)]);
    let d = p.diagnostics("main.plates");
    assert!(
        d.iter().any(|d| d["notes"][0] == "did you mean `c`?"),
        "{d:?}"
    );
}

#[test]
fn p0202_duplicate_name() {
    let src =
        with_plates("plate a = extrude(outline: [(0,0,50), (1,0,50), (1,1,50)], thickness: 1);\n");
    expect_at(&src, &[], "P0202", "a = extrude", 1, "error");
}

#[test]
fn p0203_plate_twice_in_sequence() {
    let src = with_plates("sequence [a, b, c, a];\n");
    expect_at(&src, &[], "P0203", "a]", 0, "error");
}

#[test]
fn p0204_module_used_twice() {
    let src = with_plates("module m = [a, b];\nsequence [m, [c, m]];\n");
    expect_at(&src, &[], "P0204", "m]]", 0, "error");
}

#[test]
fn p0205_module_unused_and_p0206_plate_missing() {
    let src = with_plates("module m = [a];\nsequence [b, c];\n");
    expect_at(&src, &[], "P0205", "m = [a]", 0, "warning");
    expect_at(&src, &[], "P0206", "a = extrude", 0, "warning");
}

#[test]
fn p0207_units_after_lengths() {
    let src = format!("tolerance(distance: 0.1);\nunits cm;\n{PLATES}");
    error_at(&src, "P0207", "units cm;");
    let twice = format!("units mm;\nunits cm;\n{PLATES}");
    error_at(&twice, "P0207", "units cm;");
}

#[test]
fn p0208_unknown_tolerance() {
    error_at(
        &with_plates("tolerance(distanse: 0.2);\n"),
        "P0208",
        "distanse",
    );
}

#[test]
fn p0209_unknown_joint() {
    error_at(
        &with_plates("contact(a, b): dowl(count: 2);\n"),
        "P0209",
        "dowl",
    );
}

#[test]
fn p0210_unknown_parameter() {
    error_at(
        &with_plates("contact(a, b): dowel(cont: 2);\n"),
        "P0210",
        "cont",
    );
}

#[test]
fn p0211_wrong_kind_or_unit() {
    error_at(
        &with_plates("contact(a, b): tenon(width: 30deg);\n"),
        "P0211",
        "30deg",
    );
    error_at(
        &with_plates("contact(a, b): dovetail(spread: 30mm);\n"),
        "P0211",
        "30mm",
    );
    error_at(
        &with_plates("contact(a, b): dowel(count: 2.5);\n"),
        "P0211",
        "2.5",
    );
}

#[test]
fn p0212_out_of_range() {
    error_at(
        &with_plates("contact(a, b): dowel(count: 65);\n"),
        "P0212",
        "65",
    );
    error_at(
        &with_plates("contact(a, b): dowel(count: 0);\n"),
        "P0212",
        "0);",
    );
    error_at(
        &with_plates("contact(a, b): tenon(width: -5);\n"),
        "P0212",
        "-5",
    );
    error_at(
        &with_plates("contact(a, b): dowel(radius: 0);\n"),
        "P0212",
        "0);",
    );
    error_at(
        &with_plates("contact(a, b): halflap(depth: 1.5);\n"),
        "P0212",
        "1.5",
    );
    error_at(
        &with_plates("machine m(post: heidenhain);\n"),
        "P0212",
        "heidenhain",
    );
}

#[test]
fn p0213_missing_argument() {
    error_at(
        "plate a = extrude(outline: [(0,0,0), (1,0,0), (1,1,0)]);\n",
        "P0213",
        "extrude",
    );
}

#[test]
fn p0214_duplicate_argument() {
    expect_at(
        &with_plates("contact(a, b): dowel(count: 1, count: 2);\n"),
        &[],
        "P0214",
        "count",
        1,
        "error",
    );
}

#[test]
fn p0215_joint_does_not_fit_the_contact_type() {
    error_at(
        &with_plates("joints { edgewise: finger(count: 2); }\n"),
        "P0215",
        "finger",
    );
}

#[test]
fn p0216_unknown_contact_type() {
    error_at(
        &with_plates("joints { edgwise: dovetail; }\n"),
        "P0216",
        "edgwise",
    );
}

#[test]
fn p0217_duplicate_statement() {
    error_at(
        &with_plates("sequence [a, b, c];\nsequence [c, b, a];\n"),
        "P0217",
        "sequence [c",
    );
}

#[test]
fn p0218_duplicate_contact_or_same_plate() {
    error_at(&with_plates("contact(a, a): none;\n"), "P0218", "a, a)");
    error_at(
        &with_plates("contact(a, b): none;\ncontact(b, a): dowel;\n"),
        "P0218",
        "contact(b, a)",
    );
}

#[test]
fn p0219_no_such_plate_in_import() {
    let src = "import \"box.xml\" as box;\nsequence [box.0, box.9];\n";
    expect_at(src, &[("box.xml", BOX_XML)], "P0219", "9]", 0, "error");
}

#[test]
fn p0220_empty_module() {
    error_at(&with_plates("sequence [a, [], b];\n"), "P0220", "[]");
}

#[test]
fn p0221_unsupported_format() {
    error_at("import \"box.step\" as b;\n", "P0221", "\"box.step\"");
}

#[test]
fn p0222_bad_constraint() {
    error_at(
        &with_plates("contact(a, b): default insertion cone((0, 0, 0), 30deg);\n"),
        "P0222",
        "(0, 0, 0)",
    );
    error_at(
        &with_plates("contact(a, b): default insertion cylinder((0, 0, 1));\n"),
        "P0222",
        "cylinder",
    );
}

#[test]
fn p0223_module_cycle() {
    let src = with_plates("module m = [a, n];\nmodule n = [b, m];\nsequence [m, c];\n");
    error_at(&src, "P0223", "m = [a");
}

#[test]
fn p0401_geometry_unreadable() {
    error_at("import \"missing.xml\" as m;\n", "P0401", "\"missing.xml\"");
}

#[test]
fn p0402_geometry_malformed() {
    let truncated = &BOX_XML[..BOX_XML.len() / 2];
    expect_at(
        "import \"t.xml\" as t;\n",
        &[("t.xml", truncated)],
        "P0402",
        "\"t.xml\"",
        0,
        "error",
    );
    let bad_number = BOX_XML.replacen("<x>500</x>", "<x>5O0</x>", 1);
    expect_at(
        "import \"n.xml\" as n;\n",
        &[("n.xml", &bad_number)],
        "P0402",
        "\"n.xml\"",
        0,
        "error",
    );
    let bad_json = "{\"plates\": [{\"top\": [[0, 0]]}]}";
    expect_at(
        "import \"j.json\" as j;\n",
        &[("j.json", bad_json)],
        "P0402",
        "\"j.json\"",
        0,
        "error",
    );
}

#[test]
fn p0403_face_not_planar() {
    let src = "plate w = loft(\n  top: [(0,0,10), (100,0,10), (100,100,14), (0,100,10)],\n  bottom: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)],\n);\n";
    error_at(src, "P0403", "loft(");
}

#[test]
fn p0404_faces_not_parallel() {
    let src = "plate w = loft(\n  top: [(0,0,10), (100,0,20), (100,100,20), (0,100,10)],\n  bottom: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)],\n);\n";
    error_at(src, "P0404", "loft(");
}

#[test]
fn p0405_vertex_correspondence() {
    let src = "plate w = loft(\n  top: [(0,0,10), (100,0,10), (100,100,10)],\n  bottom: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)],\n);\n";
    error_at(src, "P0405", "loft(");
}

#[test]
fn p0406_not_closed() {
    // A box without its top face.
    let obj = "o open\nv 0 0 0\nv 100 0 0\nv 100 100 0\nv 0 100 0\nv 0 0 10\nv 100 0 10\nv 100 100 10\nv 0 100 10\nf 4 3 2 1\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    expect_at(
        "import \"open.obj\" as o;\n",
        &[("open.obj", obj)],
        "P0406",
        "\"open.obj\"",
        0,
        "error",
    );
}

#[test]
fn p0407_degenerate_plate() {
    error_at(
        "plate d = extrude(outline: [(0,0,0), (1,0,0), (2,0,0)], thickness: 10);\n",
        "P0407",
        "extrude(",
    );
}

#[test]
fn p0408_bad_hole() {
    let src = "plate h = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10,\n  holes: [[(150,10,0), (160,10,0), (160,20,0)]]);\n";
    error_at(src, "P0408", "extrude(");
}

#[test]
fn p0409_empty_geometry() {
    let empty = "<?xml version=\"1.0\"?><input_polylines></input_polylines>";
    expect_at(
        "import \"e.xml\" as e;\n",
        &[("e.xml", empty)],
        "P0409",
        "\"e.xml\"",
        0,
        "error",
    );
}

#[test]
fn p0101_syntax_error_says_what_is_expected() {
    let src = with_plates("sequence [a, b c];\n");
    let p = Project::new(&[("main.plates", &src)]);
    let d = p.diagnostics("main.plates");
    let e = d
        .iter()
        .find(|d| d["code"] == "P0101")
        .expect("a syntax error");
    let (line, col) = position(&src, "c];", LAST);
    assert_eq!(
        (e["line"].as_u64(), e["column"].as_u64()),
        (Some(line), Some(col)),
        "{e}"
    );
    let text = format!("{} {}", e["message"], e["label"]);
    assert!(
        !text.contains("Rule") && !text.contains("item_list"),
        "pest rule names leak: {text}"
    );
}

#[test]
fn p0102_unterminated_string() {
    error_at("import \"box.xml as b;\n", "P0102", "\"box.xml");
}

#[test]
fn p0103_unterminated_comment() {
    error_at(
        &with_plates("/* never closed\nsequence [a];\n"),
        "P0103",
        "/*",
    );
}

#[test]
fn p0104_bad_number() {
    error_at(
        &with_plates("contact(a, b): dowel(radius: 1.2.3);\n"),
        "P0104",
        "1.2.3",
    );
}

#[test]
fn p0105_bad_unit() {
    // The caret is on the unknown unit.
    error_at(
        &with_plates("contact(a, b): dowel(radius: 12in);\n"),
        "P0105",
        "in);",
    );
}

#[test]
fn p0106_keyword_as_name() {
    error_at(
        "plate module = extrude(outline: [(0,0,0), (1,0,0), (1,1,0)], thickness: 1);\n",
        "P0106",
        "module =",
    );
}

#[test]
fn p0107_bad_escape() {
    error_at("import \"box\\n.xml\" as b;\n", "P0107", "\\n");
}

#[test]
fn p0108_too_many_errors() {
    let src: String = (0..150).map(|i| format!("plate p{i} = ;\n")).collect();
    let p = Project::new(&[("main.plates", &src)]);
    let d = p.diagnostics("main.plates");
    assert!(d.iter().any(|d| d["code"] == "P0108"), "no P0108");
    assert!(d.len() <= 101, "{} diagnostics", d.len());
}

#[test]
fn p0901_limit_exceeded() {
    // The caret is on the 65th bracket, the first one too deep.
    let deep = format!("sequence {}a{};\n", "[".repeat(100), "]".repeat(100));
    let src = with_plates(&deep);
    let first_too_deep = format!("{}a", "[".repeat(36));
    error_at(&src, "P0901", &first_too_deep);
}

#[test]
fn every_registered_code_has_a_test_here() {
    let this = [
        include_str!("diagnostics.rs"),
        include_str!("assembly.rs"),
        include_str!("joints.rs"),
        include_str!("newcomer.rs"),
        include_str!("fabrication.rs"),
        include_str!("robot.rs"),
    ]
    .concat();
    let missing: Vec<&str> = platesd::diagnostics::code::REGISTRY
        .iter()
        .map(|(c, _, _)| c.0)
        .filter(|c| !this.contains(&format!("\"{c}\"")))
        .collect();
    assert!(missing.is_empty(), "codes without a test: {missing:?}");
}

#[test]
fn p0410_a_side_larger_than_the_top_is_a_warning() {
    // 100 × 20 outline, 50 thick: the sides along x (100 × 50) are larger.
    let src = "plate beam = extrude(outline: [(0,0,0), (100,0,0), (100,20,0), (0,20,0)], thickness: 50);\n";
    expect_at(src, &[], "P0410", "extrude(", 0, "warning");
}

/// `platesd ARGS` in `p`, its stderr.
fn stderr_of(p: &Project, args: &[&str], exit: i32) -> String {
    let out = p.platesd(args).code(exit);
    String::from_utf8_lossy(&out.get_output().stderr).into_owned()
}

#[test]
fn p0109_source_not_utf8() {
    let p = Project::new(&[]);
    std::fs::write(p.path("m.plates"), b"units mm;\n\xFF").unwrap();
    let err = stderr_of(&p, &["check", "m.plates"], 2);
    assert!(
        err.contains(&format!("error[{}]", "P0109")) && err.contains("--> m.plates:2:1"),
        "{err}"
    );
}

#[cfg(unix)]
#[test]
fn p0411_not_a_regular_file() {
    let p = Project::new(&[("main.plates", "import \"n.json\" as n;\n")]);
    std::os::unix::fs::symlink("/dev/null", p.path("n.json")).unwrap();
    let d = p.diagnostics("main.plates");
    assert_eq!(d[0]["code"], "P0411", "{d:?}");
    assert_eq!(
        (d[0]["line"].as_u64(), d[0]["column"].as_u64()),
        (Some(1), Some(8))
    );
}

const TWO_PLATES: &str = "plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);\nplate b = extrude(outline: [(0,0,10), (100,0,10), (100,100,10), (0,100,10)], thickness: 10);\n";

#[test]
fn p1001_foreign_files_in_the_output() {
    let p = Project::new(&[("m.plates", TWO_PLATES), ("m.out/model.json", "{}")]);
    let err = stderr_of(&p, &["build", "m.plates"], 2);
    assert!(
        err.contains(&format!("error[{}]", "P1001")) && err.contains("`model.json`"),
        "{err}"
    );
}

#[test]
fn p1002_two_sources_share_an_output() {
    let p = Project::new(&[("a.plates", TWO_PLATES), ("b.plates", TWO_PLATES)]);
    let err = stderr_of(&p, &["build", "a.plates", "b.plates", "--output", "o"], 2);
    assert!(err.contains(&format!("error[{}]", "P1002")), "{err}");
}

#[test]
fn p1003_an_artefact_overwrites_an_input() {
    let src = format!("{TWO_PLATES}output \"mesh/..\";\n");
    let p = Project::new(&[("report.md", &src)]);
    let err = stderr_of(&p, &["build", "report.md"], 2);
    assert!(
        err.contains(&format!("error[{}]", "P1003")) && err.contains("`report.md`"),
        "{err}"
    );
}

#[test]
fn p1004_a_write_fails_partway() {
    let p = Project::new(&[
        ("m.plates", TWO_PLATES),
        (
            "m.out/platesd-manifest.json",
            "{\"format\": \"platesd-manifest\", \"version\": 1, \"files\": [\"report.md\"]}",
        ),
        ("m.out/report.md/x", ""),
    ]);
    let err = stderr_of(&p, &["build", "m.plates"], 2);
    assert!(
        err.contains(&format!("error[{}]", "P1004")) && err.contains("not written: report.md"),
        "{err}"
    );
}
