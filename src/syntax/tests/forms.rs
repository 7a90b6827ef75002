//! Every form of LANGUAGE.md parses to the tree it means.

use super::{BOX_EXAMPLE, MINIMAL_EXAMPLE, find, ok, text};
use crate::diagnostics::Span;
use crate::syntax::ast::*;
use crate::syntax::{MAX_NESTING, parse};

fn one(src: &str) -> String {
    let rendered = ok(src);
    assert_eq!(rendered.len(), 1, "{src:?} gave {rendered:?}");
    rendered[0].clone()
}

#[test]
fn units_and_tolerance() {
    assert_eq!(one("units mm;"), "units mm;");
    assert_eq!(one("units cm ;"), "units cm;");
    assert_eq!(one("units m;"), "units m;");
    assert_eq!(
        one("tolerance(distance: 0.1mm, angle: 0.5deg, area: 1);"),
        "tolerance(distance: 0.1mm, angle: 0.5deg, area: 1);"
    );
    assert_eq!(one("tolerance();"), "tolerance();");
}

#[test]
fn imports() {
    assert_eq!(
        one(r#"import "box.xml" as box;"#),
        r#"import "box.xml" as box;"#
    );
    assert_eq!(
        one(r#"import "dir/a b.obj" as a_1(units: m);"#),
        r#"import "dir/a b.obj" as a_1(units: m);"#
    );
    assert_eq!(
        one(r#"import "q\"uote\\.json" as j;"#),
        r#"import "q\"uote\\.json" as j;"#
    );
}

#[test]
fn plates() {
    assert_eq!(
        one("plate p = extrude(outline: [(0,0,0), (1,0,0), (1,1,0)], thickness: 20);"),
        "plate p = extrude(outline: [(0, 0, 0), (1, 0, 0), (1, 1, 0)], thickness: 20);"
    );
    assert_eq!(
        one(
            "plate p = extrude(outline: [(0,0,0)], thickness: 2cm, holes: [[(1,1,0), (2,1,0)], [(3,3,0)],],);"
        ),
        "plate p = extrude(outline: [(0, 0, 0)], thickness: 2cm, holes: [[(1, 1, 0), (2, 1, 0)], [(3, 3, 0)]]);"
    );
    assert_eq!(
        one("plate q = loft(top: [(0,0,1)], bottom: [(0,0,0)]);"),
        "plate q = loft(top: [(0, 0, 1)], bottom: [(0, 0, 0)]);"
    );
    // Any call parses; lowering rejects the unknown ones.
    assert_eq!(
        one("plate r = sweep(1, \"x\", k: v);"),
        "plate r = sweep(1, \"x\", k: v);"
    );
    assert_eq!(one("plate s = sweep();"), "plate s = sweep();");
}

#[test]
fn plate_aliases() {
    assert_eq!(one("plate lid = box.5;"), "plate lid = box.5;");
    assert_eq!(one("plate lid = box.top-2;"), "plate lid = box.\"top-2\";");
    assert_eq!(
        one("plate lid = box.\"lid 2\";"),
        "plate lid = box.\"lid 2\";"
    );
    assert_eq!(one("plate lid = other;"), "plate lid = other;");
    // Ids come from the geometry file: keywords are fine there.
    assert_eq!(one("plate lid = box.plate;"), "plate lid = box.\"plate\";");
}

#[test]
fn modules_and_sequences() {
    assert_eq!(
        one("module walls = [box.1, box.2, box.*, w.\"a b\", w.id, lid,];"),
        "module walls = [box.1, box.2, box.*, w.\"a b\", w.\"id\", lid];"
    );
    assert_eq!(
        one("sequence [[m.0,[m.1,m.2,m.3],m.4],[[m.5,[m.6,m.7]],[m.8,m.9]]];"),
        "sequence [[m.0, [m.1, m.2, m.3], m.4], [[m.5, [m.6, m.7]], [m.8, m.9]]];"
    );
    assert_eq!(one("sequence [];"), "sequence [];");
    assert_eq!(one("sequence [ box . 0 ];"), "sequence [box.0];");
}

#[test]
fn joints_blocks() {
    assert_eq!(
        one("joints { face_to_face: dowel; intersecting: halflap(depth: 0.5); }"),
        "joints { face_to_face: dowel; intersecting: halflap(depth: 0.5); }"
    );
    assert_eq!(one("joints {}"), "joints { }");
}

#[test]
fn contacts() {
    assert_eq!(one("contact(a, b): none;"), "contact(a, b): none;");
    assert_eq!(
        one("contact(box.1, box.2): tenon(count: 1);"),
        "contact(box.1, box.2): tenon(count: 1);"
    );
    assert_eq!(one("contact(a, b): dowel;"), "contact(a, b): dowel;");
    assert_eq!(
        one("contact(a, b): default insertion direction((0, 0, -1));"),
        "contact(a, b): default insertion direction((0, 0, -1));"
    );
    assert_eq!(
        one("contact(a, m.\"x\"): finger(count: 2) insertion cone((0,0,-1), 30deg);"),
        "contact(a, m.\"x\"): finger(count: 2) insertion cone((0, 0, -1), 30deg);"
    );
    assert_eq!(
        one("contact(a, b): dowel insertion cone;"),
        "contact(a, b): dowel insertion cone;"
    );
    // Added form: `default` alone keeps the default joint (a no-op, but
    // harmless and symmetric with `default insertion …`).
    assert_eq!(one("contact(a, b): default;"), "contact(a, b): default;");
}

#[test]
fn machine_robot_output() {
    assert_eq!(
        one("machine router(post: linuxcnc, axes: 5, tool: 12mm, notch: none);"),
        "machine router(post: linuxcnc, axes: 5, tool: 12mm, notch: none);"
    );
    assert_eq!(
        one("robot arm(base: (0, 0, 0), stack: (1500, -1200, 0), speed: 250,);"),
        "robot arm(base: (0, 0, 0), stack: (1500, -1200, 0), speed: 250);"
    );
    assert_eq!(one("output \"out dir\";"), "output \"out dir\";");
}

#[test]
fn values() {
    assert_eq!(
        one("tolerance(1, -0.5, 1e3, 2.5E-2, 1m, 1mm, 1e3m, 0.5e0rad, (), (1,), (1,2,3,4), [], [1,], f(g(x)), \"s\");")
            .replace(' ', ""),
        "tolerance(1,-0.5,1000,0.025,1m,1mm,1000m,0.5rad,(),(1),(1,2,3,4),[],[1],f(g(x)),\"s\");".replace(' ', "")
    );
}

#[test]
fn the_box_example() {
    let statements = ok(BOX_EXAMPLE);
    assert_eq!(
        statements,
        vec![
            "units mm;",
            "tolerance(distance: 0.1mm, angle: 0.5deg);",
            "import \"box.xml\" as box;",
            "plate lid = extrude(outline: [(0, 0, 400), (500, 0, 400), (500, 400, 400), (0, 400, 400)], thickness: 20);",
            "module walls = [box.1, box.2, box.3, box.4];",
            "sequence [box.0, walls, lid];",
            "joints { edgewise: dovetail(count: 3, width: 40, spread: 15deg); side_to_side: finger(count: 4, width: 30); side_to_face: tenon(count: 2, width: 50, spacing: 100); }",
            "contact(box.1, box.2): tenon(count: 1, width: 80);",
            "contact(box.3, box.4): none;",
            "contact(lid, box.2): default insertion cone((0, 0, -1), 30deg);",
            "machine router(post: linuxcnc, axes: 5, tool: 12mm, notch: tbone);",
            "robot arm(model: abb_irb6400, stack: (1500, -1200, 0), approach: 100mm);",
        ]
    );
}

#[test]
fn the_box_example_spans() {
    let src = BOX_EXAMPLE;
    let file = parse(src).file;
    let s = &file.statements;
    assert_eq!(s[0].span(), find(src, "units mm;", 0));
    let Statement::Plate {
        name,
        value: PlateExpr::Call(call),
        span,
    } = &s[3]
    else {
        panic!("statement 3 is the plate");
    };
    assert_eq!(name.span, find(src, "lid", 0));
    assert_eq!(span.start, find(src, "plate lid", 0).start);
    assert_eq!(span.end, find(src, ");\n\nmodule", 0).start + 2);
    assert_eq!(call.name.span, find(src, "extrude", 0));
    let args = call.args.as_ref().expect("extrude has arguments");
    assert_eq!(args.span.start, find(src, "extrude(", 0).end - 1);
    assert_eq!(args.span.end, find(src, ");\n\nmodule", 0).start + 1);
    assert_eq!(args.named[1].span, find(src, "thickness: 20", 0));
    let Value::List(points, list_span) = &args.named[0].value else {
        panic!("outline is a list");
    };
    assert_eq!(
        *list_span,
        find(
            src,
            "[(0, 0, 400), (500, 0, 400), (500, 400, 400), (0, 400, 400)]",
            0
        )
    );
    assert_eq!(points[1].span(), find(src, "(500, 0, 400)", 0));
    let Statement::Sequence {
        items: Some(items), ..
    } = &s[5]
    else {
        panic!("statement 5 is the sequence");
    };
    assert_eq!(items.span, find(src, "[box.0, walls, lid]", 0));
    let Item::Ref(PlateRef::Index {
        index: 0,
        index_span,
        span,
        ..
    }) = &items.items[0]
    else {
        panic!("box.0 is an index reference");
    };
    assert_eq!(
        (*span, *index_span),
        (
            find(src, "box.0", 1),
            Span::new(find(src, "box.0", 1).end - 1, find(src, "box.0", 1).end)
        )
    );
    let Statement::Joints { entries, span } = &s[6] else {
        panic!("statement 6 is the joints block");
    };
    assert_eq!(text(src, *span).lines().next(), Some("joints {"));
    assert!(text(src, *span).ends_with("spacing: 100);\n}"));
    assert_eq!(
        entries[1].span,
        find(src, "side_to_side: finger(count: 4, width: 30);", 0)
    );
    let Statement::Contact {
        spec:
            ContactSpec::Joint {
                joint: JointSpec::Default(d),
                insertion: Some(cone),
            },
        ..
    } = &s[9]
    else {
        panic!("statement 9 is the default-insertion contact");
    };
    assert_eq!(*d, find(src, "default", 0));
    assert_eq!(cone.span, find(src, "cone((0, 0, -1), 30deg)", 0));
    let Statement::Robot { args, .. } = &s[11] else {
        panic!("statement 11 is the robot");
    };
    let Value::Number(n) = &args.named[2].value else {
        panic!("approach is a number");
    };
    assert_eq!(
        (n.value, n.unit, n.span),
        (100.0, Some(UnitSuffix::Mm), find(src, "100mm", 0))
    );
}

#[test]
fn the_minimal_example() {
    assert_eq!(
        ok(MINIMAL_EXAMPLE),
        vec!["import \"type_plates_name_top_to_side_box.xml\" as m;"]
    );
}

#[test]
fn unicode_keeps_byte_offsets() {
    let src = "/* ünïcödé → */ output \"répertoire ✓\"; // ∎\nunits mm;";
    let file = parse(src).file;
    let Statement::Output { path, span } = &file.statements[0] else {
        panic!("output first");
    };
    assert_eq!(path.value, "répertoire ✓");
    assert_eq!(path.span, find(src, "\"répertoire ✓\"", 0));
    assert_eq!(*span, find(src, "output \"répertoire ✓\";", 0));
    assert_eq!(file.statements[1].span(), find(src, "units mm;", 0));
    ok(src);
}

#[test]
fn comments_anywhere() {
    assert_eq!(
        one(
            "plate /* a */ p // b\n = extrude(/**/ outline: [ // c\n (0,0,0)], thickness: 1 /* d */ ) ;"
        ),
        "plate p = extrude(outline: [(0, 0, 0)], thickness: 1);"
    );
    assert_eq!(
        ok("// only a comment\n/* and another */"),
        Vec::<String>::new()
    );
    assert_eq!(ok(""), Vec::<String>::new());
    assert_eq!(one("\u{FEFF}units mm;"), "units mm;");
}

#[test]
fn names_may_contain_keywords_and_dashes() {
    assert_eq!(one("plate plate-1 = units_x;"), "plate plate-1 = units_x;");
    assert_eq!(
        one("module _as = [none_1, default-2];"),
        "module _as = [none_1, default-2];"
    );
}

#[test]
fn nesting_up_to_the_limit_parses() {
    // MAX_NESTING brackets in all: the sequence's list and its nested lists.
    let depth = MAX_NESTING;
    let src = format!("sequence {}a{};", "[".repeat(depth), "]".repeat(depth));
    assert_eq!(ok(&src).len(), 1);
    let values = format!(
        "tolerance(k: {}1{});",
        "[".repeat(depth - 1),
        "]".repeat(depth - 1)
    );
    assert_eq!(ok(&values).len(), 1);
}
