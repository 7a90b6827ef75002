//! Tests of [`format`]: exact layouts of small inputs, snapshots of messy
//! files, the properties on every example, and the helpers the property
//! tests share (a span-free view of the syntax tree, the comments of a
//! source found independently of the formatter, the checks themselves).

use super::format;
use crate::syntax::parse;

/// The syntax tree's debug print with every span removed: two sources with
/// the same `shape` say the same thing.
pub(super) fn shape(src: &str) -> String {
    let parsed = parse(src);
    assert!(parsed.diagnostics.is_empty(), "{:?}", parsed.diagnostics);
    let tree = format!("{:?}", parsed.file);
    let mut out = String::with_capacity(tree.len());
    let mut rest = tree.as_str();
    while let Some(at) = rest.find("Span { start: ") {
        out.push_str(&rest[..at]);
        rest = &rest[at..];
        let end = rest.find('}').map_or(rest.len(), |e| e + 1);
        out.push('_');
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// The comments of `src`, sorted, each with trailing whitespace removed
/// from its lines (as the formatter does). A scanner of its own, so that a
/// comment the formatter's lexing missed would show.
pub(super) fn comments(src: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut chars = src.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' => {
                while let Some((_, c)) = chars.next() {
                    match c {
                        '\\' => {
                            chars.next();
                        }
                        '"' | '\n' => break,
                        _ => {}
                    }
                }
            }
            '/' if matches!(chars.peek(), Some((_, '/'))) => {
                let end = src[i..].find('\n').map_or(src.len(), |e| i + e);
                found.push(&src[i..end]);
                while chars.peek().is_some_and(|&(j, _)| j < end) {
                    chars.next();
                }
            }
            '/' if matches!(chars.peek(), Some((_, '*'))) => {
                let end = src[i + 2..].find("*/").map_or(src.len(), |e| i + e + 4);
                found.push(&src[i..end]);
                while chars.peek().is_some_and(|&(j, _)| j < end) {
                    chars.next();
                }
            }
            _ => {}
        }
    }
    let mut found: Vec<String> = found
        .iter()
        .map(|c| c.lines().map(str::trim_end).collect::<Vec<_>>().join("\n"))
        .collect();
    found.sort();
    found
}

/// Formats `src` (which must parse cleanly) and checks every property of
/// the result; returns it.
pub(super) fn check(src: &str) -> String {
    let once = match format(src) {
        Ok(text) => text,
        Err(d) => panic!("refused a clean source: {d:?}\n{src}"),
    };
    let twice = format(&once).unwrap_or_else(|d| panic!("output does not parse: {d:?}\n{once}"));
    assert_eq!(twice, once, "not idempotent; input:\n{src}");
    assert_eq!(shape(&once), shape(src), "the tree changed:\n{once}");
    assert_eq!(comments(&once), comments(src), "comments changed:\n{once}");
    assert!(once.is_empty() || once.ends_with('\n') && !once.ends_with("\n\n"));
    assert!(!once.starts_with('\n'));
    // Two empty lines in a row only inside a block comment.
    if !comments(src).iter().any(|c| c.contains("\n\n")) {
        assert!(!once.contains("\n\n\n"), "{once}");
    }
    for line in once.lines() {
        assert_eq!(line, line.trim_end(), "trailing whitespace in {once:?}");
    }
    once
}

fn fmt(src: &str) -> String {
    check(src)
}

#[test]
fn spaces_tokens_canonically() {
    assert_eq!(fmt("units   mm ;"), "units mm;\n");
    assert_eq!(
        fmt("plate a=box . 1;plate b = box .* ;"),
        "plate a = box.1;\nplate b = box.*;\n"
    );
    assert_eq!(fmt("plate c=box.\"my id\";"), "plate c = box.\"my id\";\n");
    assert_eq!(fmt("contact ( a ,b , ) :none;"), "contact(a, b): none;\n");
    assert_eq!(
        fmt("contact(a,b):default insertion cone( (0,0,-1),30deg );"),
        "contact(a, b): default insertion cone((0, 0, -1), 30deg);\n"
    );
    assert_eq!(fmt("sequence[a,[b,c,],];"), "sequence [a, [b, c]];\n");
    assert_eq!(
        fmt("import\"x.obj\"as x ( units:m );"),
        "import \"x.obj\" as x(units: m);\n"
    );
    assert_eq!(
        fmt("machine m();output\"o\";"),
        "machine m();\noutput \"o\";\n"
    );
}

#[test]
fn keeps_numbers_strings_and_names_as_written() {
    let src =
        "tolerance(distance: 0.10mm, angle: 2.5E-2rad, area: 1e3);\noutput \"a\\\"b\\\\ é\";\n";
    assert_eq!(fmt(src), src);
}

#[test]
fn empty_and_comment_only_files() {
    assert_eq!(fmt(""), "");
    assert_eq!(fmt(" \n\n\t\n"), "");
    assert_eq!(
        fmt("\n\n// only   \n\n\n/* me */\n\n"),
        "// only\n\n/* me */\n"
    );
    assert_eq!(fmt("// no newline"), "// no newline\n");
}

#[test]
fn normalises_line_endings_and_drops_a_byte_order_mark() {
    assert_eq!(
        fmt("\u{FEFF}units mm;\r\n\r\n\r\nsequence [a];\r\n"),
        "units mm;\n\nsequence [a];\n"
    );
}

#[test]
fn breaks_a_long_list_one_item_per_line() {
    let items: Vec<String> = (0..12).map(|i| format!("wall_{i}")).collect();
    let src = format!("module walls = [{}];", items.join(", "));
    let mut want = String::from("module walls = [\n");
    for item in &items {
        want.push_str(&format!("    {item},\n"));
    }
    want.push_str("];\n");
    assert_eq!(fmt(&src), want);
    // Exactly 100 columns fit; 101 do not.
    let mut items = vec!["abcdefgh"; 8];
    items.push("abcdef");
    let fits = format!("module m = [{}];", items.join(", "));
    assert_eq!(fits.len(), 100);
    assert_eq!(fmt(&fits), format!("{fits}\n"));
    let long = fits.replace("abcdef]", "abcdefg]");
    assert_eq!(fmt(&long).lines().count(), 11);
}

#[test]
fn breaks_the_outer_list_first_and_keeps_points_whole() {
    let src = "plate lid = extrude(outline: [(0, 0, 400), (500, 0, 400), (500, 400, 400), (0, 400, 400)], thickness: 20);";
    assert_eq!(
        fmt(src),
        "plate lid = extrude(\n    outline: [(0, 0, 400), (500, 0, 400), (500, 400, 400), (0, 400, 400)],\n    thickness: 20,\n);\n"
    );
    // A point longer than the line stays whole.
    let long = format!("robot r(base: ({0}, {0}, {0}));", "1".repeat(40));
    let out = fmt(&long);
    assert!(
        out.contains(&format!("base: ({0}, {0}, {0}),", "1".repeat(40))),
        "{out}"
    );
}

#[test]
fn lays_out_joints_blocks_one_entry_per_line() {
    assert_eq!(fmt("joints{}"), "joints {}\n");
    assert_eq!(
        fmt("joints { edgewise:   dovetail(count:3) ; side_to_side : finger;}"),
        "joints {\n    edgewise: dovetail(count: 3);\n    side_to_side: finger;\n}\n"
    );
    assert_eq!(
        fmt("joints {\n\n  a: b;\n\n\n  // c\n  d: e;\n\n}"),
        "joints {\n    a: b;\n\n    // c\n    d: e;\n}\n"
    );
}

#[test]
fn keeps_comments_where_they_are() {
    assert_eq!(fmt("units mm;   // unit  \n"), "units mm; // unit\n");
    assert_eq!(
        fmt("sequence [a, // first\n b];"),
        "sequence [\n    a, // first\n    b,\n];\n"
    );
    // A comment written before its comma still ends the line.
    assert_eq!(
        fmt("sequence [a // first\n , b];"),
        "sequence [\n    a, // first\n    b,\n];\n"
    );
    assert_eq!(
        fmt("sequence [\n// own\na, b /* inline */, c\n// last\n];"),
        "sequence [\n    // own\n    a,\n    b,\n    /* inline */ c,\n    // last\n];\n"
    );
    assert_eq!(
        fmt("units /* c */ mm /* d */;"),
        "units /* c */ mm /* d */;\n"
    );
    assert_eq!(fmt("sequence [a /* c */];"), "sequence [a /* c */];\n");
}

#[test]
fn keeps_one_blank_line_between_statements() {
    assert_eq!(
        fmt("\n\nunits mm;\n\n\n\n// about a\n\nplate a = b.1;\nplate c = b.2;"),
        "units mm;\n\n// about a\n\nplate a = b.1;\nplate c = b.2;\n"
    );
}

#[test]
fn refuses_a_file_with_syntax_errors() {
    for broken in [
        "units mm",
        "plate = box.1;",
        "output \"x;",
        "/* open",
        "sequence [a,,b];",
    ] {
        let parsed = parse(broken);
        assert!(!parsed.diagnostics.is_empty());
        assert_eq!(format(broken), Err(parsed.diagnostics), "{broken}");
    }
}

#[test]
fn format_parsed_is_format_with_the_parse_given() {
    for src in [MESSY, "units mm", ""] {
        assert_eq!(super::format_parsed(src, &parse(src)), format(src));
    }
    // The parse of another source: an error, never a panic or lost text.
    let other = parse("units mm; sequence [a];");
    assert!(super::format_parsed("units mm;", &other).is_err());
}

#[test]
fn the_language_examples_are_stable() {
    for src in [
        include_str!("../syntax/testdata/box.plates"),
        include_str!("../syntax/testdata/minimal.plates"),
    ] {
        check(src);
    }
}

#[test]
fn the_examples_are_stable() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let mut seen = 0;
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        for file in std::fs::read_dir(entry.path())
            .into_iter()
            .flatten()
            .flatten()
        {
            let path = file.path();
            if path.extension().is_some_and(|e| e == "plates") {
                let src = std::fs::read_to_string(&path).unwrap_or_default();
                check(&src);
                seen += 1;
            }
        }
    }
    assert!(seen >= 4, "found {seen} examples in {dir}");
}

/// A file written without care: every kind of statement and comment.
const MESSY: &str = include_str!("testdata/messy.plates");

#[test]
fn snapshot_of_a_messy_file() {
    insta::assert_snapshot!(check(MESSY));
}

#[test]
fn snapshot_of_the_language_example() {
    insta::assert_snapshot!(check(include_str!("../syntax/testdata/box.plates")));
}

/// How long formatting a 1,000-statement file takes. Ignored: a timing, not
/// a test; run it in release with
/// `cargo test --release --lib format::tests::speed -- --ignored --nocapture`.
#[test]
#[ignore]
fn speed() {
    let mut src = String::from("units mm; // the unit\n");
    for i in 0..1000 {
        src.push_str(&match i % 4 {
            0 => format!("plate p{i} = extrude(outline: [(0, 0, {i}), (500, 0, {i}), (500, 400, {i}), (0, 400, {i})], thickness: 20);\n"),
            1 => format!("// plate {i}\ncontact(p{}, p{i}): tenon(count: 2, width: 50mm) insertion cone((0, 0, -1), 30deg);\n", i - 1),
            2 => format!("module m{i} = [p{}, [p{}, p{i}]];\n", i - 2, i - 1),
            _ => format!("joints {{ edgewise: dovetail(count: 3); side_to_face: tenon; }} /* {i} */\n"),
        });
    }
    let runs = 20;
    let start = std::time::Instant::now();
    for _ in 0..runs {
        std::hint::black_box(format(std::hint::black_box(&src)).is_ok());
    }
    let per = start.elapsed() / runs;
    let start = std::time::Instant::now();
    for _ in 0..runs {
        std::hint::black_box(parse(std::hint::black_box(&src)));
    }
    let parse_only = start.elapsed() / runs;
    let parsed = parse(&src);
    let start = std::time::Instant::now();
    for _ in 0..runs {
        std::hint::black_box(super::format_parsed(&src, std::hint::black_box(&parsed)).is_ok());
    }
    let without_parse = start.elapsed() / runs;
    println!(
        "{} bytes, 1001 statements: format {per:?}, parse alone {parse_only:?}, \
         format_parsed {without_parse:?}",
        src.len()
    );
}
