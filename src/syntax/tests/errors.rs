//! Every syntax error code, where it points, and how it reads.

use super::{find, ok, statement, text};
use crate::diagnostics::{Code, Diagnostic, Span, code};
use crate::syntax::ast::KEYWORDS;
use crate::syntax::{MAX_ERRORS, MAX_NESTING, MAX_SOURCE_BYTES, parse};

/// The diagnostics of `src`, asserting that no statement parsed.
fn errors(src: &str) -> Vec<Diagnostic> {
    let parsed = parse(src);
    assert!(
        parsed.file.statements.is_empty(),
        "{src:?} parsed {:?}",
        parsed.file.statements
    );
    parsed.diagnostics
}

/// The single diagnostic of `src`: its code, the text it points at, its message.
fn single(src: &str) -> (Code, String, String) {
    let d = errors(src);
    assert_eq!(d.len(), 1, "{src:?}: {d:#?}");
    (
        d[0].code,
        text(src, d[0].span).to_string(),
        d[0].message.clone(),
    )
}

#[test]
fn p0101_syntax() {
    // A statement complete but for its `;` is reported and still kept, so
    // that the name it declares is known to the rest of the file.
    let src = "units mm";
    let parsed = parse(src);
    assert_eq!(parsed.file.statements.len(), 1);
    let d = &parsed.diagnostics[0];
    assert_eq!((d.code, d.span), (code::SYNTAX, Span::new(8, 8)));
    assert_eq!(
        d.message,
        "expected `;` after the statement, found the end of the file"
    );
    assert_eq!(d.label, "expected `;`");

    let (c, at, msg) = single("sequence [a, 5];");
    assert_eq!((c, at.as_str()), (code::SYNTAX, "5"));
    assert_eq!(
        msg,
        "expected a plate name, a module name, `[` or `]`, found `5`"
    );

    let (_, at, msg) = single("tolerance(width 3);");
    assert_eq!(
        (at.as_str(), msg.as_str()),
        (
            "3",
            "expected `:` after the argument name `width`, found `3`"
        )
    );

    let (_, at, msg) = single("machine m(post: linuxcnc axes: 5);");
    assert_eq!(
        (at.as_str(), msg.as_str()),
        ("axes", "expected `,` or `)`, found `axes`")
    );

    let (_, at, msg) = single("contact(a, b): dowel(count: 1) cone();");
    assert_eq!(
        (at.as_str(), msg.as_str()),
        ("cone", "expected `insertion` or `;`, found `cone`")
    );

    let (_, at, msg) = single("joints { edgewise: dovetail }");
    assert_eq!(
        (at.as_str(), msg.as_str()),
        ("}", "expected `(` or `;`, found `}`")
    );

    let (_, at, msg) = single("plate a = box.;");
    assert_eq!(at, ";");
    assert!(
        msg.starts_with("expected a plate index, an id or `*` after `.`"),
        "{msg}"
    );

    let (_, at, msg) = single("tolerance(a: 1, (1, 2));");
    assert_eq!(
        (at.as_str(), msg.as_str()),
        ("(1, 2)", "positional argument after a named one")
    );
}

#[test]
fn p0101_unknown_statements() {
    let d = &errors("plat a = x;")[0];
    assert_eq!((d.code, d.span), (code::SYNTAX, Span::new(0, 4)));
    assert!(d.message.starts_with(
        "unknown statement `plat`: expected one of `units`, `tolerance`, `import`, `plate`"
    ));
    assert_eq!(d.notes, vec!["did you mean `plate`?"]);

    let (_, at, msg) = single("  @ units mm;");
    assert_eq!(
        (at.as_str(), msg.as_str()),
        ("@", "expected a statement, found `@`")
    );

    let (_, at, msg) = single("none;");
    assert_eq!(at, "none");
    assert!(msg.starts_with("`none` cannot start a statement"), "{msg}");

    let parsed = parse("joints { };");
    assert_eq!(parsed.file.statements.len(), 1);
    assert_eq!(parsed.diagnostics.len(), 1);
    assert_eq!(parsed.diagnostics[0].span, Span::new(10, 11));
    assert!(parsed.diagnostics[0].notes[1].contains("remove this `;`"));
}

#[test]
fn p0102_unterminated_string() {
    let src = "output \"dir;\nunits mm;";
    let parsed = parse(src);
    assert_eq!(parsed.diagnostics.len(), 1);
    let d = &parsed.diagnostics[0];
    assert_eq!(
        (d.code, text(src, d.span)),
        (code::UNTERMINATED_STRING, "\"dir;")
    );
    // The next line is still a statement.
    assert_eq!(parsed.file.statements.len(), 1);
    assert_eq!(single("output \"abc\\\"").1, "\"abc\\\"");
}

#[test]
fn p0103_unterminated_comment() {
    let src = "units mm; /* never closed\nunits cm;";
    let parsed = parse(src);
    assert_eq!(parsed.file.statements.len(), 1);
    assert_eq!(parsed.diagnostics.len(), 1);
    assert_eq!(parsed.diagnostics[0].code, code::UNTERMINATED_COMMENT);
    assert_eq!(parsed.diagnostics[0].span, find(src, "/*", 0));
}

#[test]
fn p0104_bad_number() {
    assert_eq!(single("tolerance(a: 1e999);").0, code::BAD_NUMBER);
    assert_eq!(single("tolerance(a: 1e999);").1, "1e999");
    assert_eq!(single("tolerance(a: 1.2.3);").1, "1.2.3");
    assert_eq!(single("tolerance(a: 1e);").1, "1e");
    assert_eq!(single("tolerance(a: .5);").1, ".5");
    let (c, at, msg) = single("sequence [m.99999999999999999999];");
    assert_eq!((c, at.as_str()), (code::BAD_NUMBER, "99999999999999999999"));
    assert!(msg.contains("too large"));
}

#[test]
fn p0105_bad_unit() {
    let (c, at, msg) = single("tolerance(distance: 12in);");
    assert_eq!(
        (c, at.as_str(), msg.as_str()),
        (code::BAD_UNIT, "in", "unknown unit `in`")
    );
    let d = &errors("tolerance(angle: 3dge);")[0];
    assert_eq!(
        d.notes.last().map(String::as_str),
        Some("did you mean `deg`?")
    );
}

#[test]
fn p0106_keyword_as_name() {
    let cases = [
        (
            "plate plate = x;",
            "plate",
            "`plate` is a keyword and cannot name a plate",
        ),
        (
            "module m = [a, module, b];",
            "module",
            "`module` is a keyword and cannot name a plate or a module",
        ),
        (
            "import \"x\" as as;",
            "as",
            "`as` is a keyword and cannot name an import",
        ),
        (
            "machine robot(a: 1);",
            "robot",
            "`robot` is a keyword and cannot name a machine",
        ),
        (
            "robot output(a: 1);",
            "output",
            "`output` is a keyword and cannot name a robot",
        ),
        (
            "module sequence = [a];",
            "sequence",
            "`sequence` is a keyword and cannot name a module",
        ),
        (
            "joints { joints: dowel; }",
            "joints",
            "`joints` is a keyword and cannot name a contact type",
        ),
        (
            "contact(units, a): none;",
            "units",
            "`units` is a keyword and cannot name a plate",
        ),
        (
            "machine m(post: plate);",
            "plate",
            "`plate` is a keyword and cannot be used as a value",
        ),
        (
            "tolerance(tolerance);",
            "tolerance",
            "`tolerance` is a keyword and cannot be used as a value",
        ),
    ];
    for (src, at, msg) in cases {
        let (c, got_at, got_msg) = single(src);
        assert_eq!(
            (c, got_at.as_str(), got_msg.as_str()),
            (code::KEYWORD_AS_NAME, at, msg),
            "in {src:?}"
        );
    }
    // Every keyword of the AST's list is reserved by the grammar.
    for kw in KEYWORDS {
        let src = format!("plate {kw} = x;");
        assert_eq!(single(&src).0, code::KEYWORD_AS_NAME, "{kw}");
    }
}

#[test]
fn p0107_bad_escape() {
    let src = "output \"a\\tb\\é\";";
    let d = errors(src);
    let got: Vec<_> = d.iter().map(|d| (d.code, text(src, d.span))).collect();
    assert_eq!(
        got,
        vec![(code::BAD_ESCAPE, "\\t"), (code::BAD_ESCAPE, "\\é")]
    );
}

#[test]
fn p0108_too_many_errors() {
    let src = "x;\n".repeat(MAX_ERRORS + 50);
    let d = parse(&src).diagnostics;
    assert_eq!(d.len(), MAX_ERRORS + 1);
    assert!(d[..MAX_ERRORS].iter().all(|d| d.code == code::SYNTAX));
    assert_eq!(d[MAX_ERRORS].code, code::TOO_MANY_ERRORS);
    assert_eq!(
        d[MAX_ERRORS].span,
        Span::new(3 * MAX_ERRORS, 3 * MAX_ERRORS + 1)
    );
    // Exactly MAX_ERRORS errors: no P0108.
    assert_eq!(
        parse(&"x;\n".repeat(MAX_ERRORS)).diagnostics.len(),
        MAX_ERRORS
    );
}

#[test]
fn p0901_limits() {
    let deep = format!(
        "units mm; sequence {}a{}; units cm;",
        "[".repeat(10_000),
        "]".repeat(10_000)
    );
    let parsed = parse(&deep);
    assert_eq!(parsed.file.statements.len(), 2);
    assert_eq!(parsed.diagnostics.len(), 1);
    assert_eq!(parsed.diagnostics[0].code, code::LIMIT_EXCEEDED);
    let at = 19 + MAX_NESTING;
    assert_eq!(parsed.diagnostics[0].span, Span::new(at, at + 1));

    let unclosed = "tolerance(".repeat(5_000);
    assert_eq!(parse(&unclosed).diagnostics[0].code, code::LIMIT_EXCEEDED);

    let huge = " ".repeat(MAX_SOURCE_BYTES + 1);
    let d = parse(&huge).diagnostics;
    assert_eq!(d.len(), 1);
    assert_eq!(
        (d[0].code, d[0].span),
        (code::LIMIT_EXCEEDED, Span::new(0, 0))
    );
}

#[test]
fn three_independent_errors_are_all_reported() {
    let src = "units mm;\n\
               plate a = extrude(outline: [(0,0,0)] thickness: 1);\n\
               module m = [a];\n\
               contact(a b): none;\n\
               sequence [m];\n\
               machine router(tool: 12in);\n\
               output \"out\";\n";
    let parsed = parse(src);
    let got: Vec<_> = parsed
        .diagnostics
        .iter()
        .map(|d| (d.code, text(src, d.span)))
        .collect();
    assert_eq!(
        got,
        vec![
            (code::SYNTAX, "thickness"),
            (code::SYNTAX, "b"),
            (code::BAD_UNIT, "in")
        ]
    );
    let good: Vec<String> = parsed.file.statements.iter().map(statement).collect();
    assert_eq!(
        good,
        vec![
            "units mm;",
            "module m = [a];",
            "sequence [m];",
            "output \"out\";"
        ]
    );
}

#[test]
fn missing_semicolons_and_brackets_do_not_swallow_the_file() {
    let src = "units mm\nplate a = extrude(outline: [(0, 0, 0)\nmodule m = [a];\nimport \"x\" as b(\n  units: m);";
    let parsed = parse(src);
    let got: Vec<_> = parsed
        .diagnostics
        .iter()
        .map(|d| (d.span, d.label.as_str()))
        .collect();
    assert_eq!(
        got,
        vec![
            (Span::new(8, 8), "expected `;`"),
            (Span::new(46, 46), "expected `,` or `]`"),
        ]
    );
    // `units mm` (kept despite its missing `;`), the module, the import.
    assert_eq!(parsed.file.statements.len(), 3);
    // The plate whose bracket is never closed is left out, but its name
    // is remembered.
    assert_eq!(parsed.file.unparsed_names.len(), 1);
    assert_eq!(parsed.file.unparsed_names[0].name, "a");
    ok("import \"x\" as b(\n  units: m);");
}

/// The wording of each kind of error, for review (`cargo insta review`).
#[test]
fn error_catalogue() {
    let cases = [
        "units mm",
        "units mm\nplate a = x;",
        "Plate a = x;",
        "123;",
        "units 5;",
        "tolerance(distance 0.1mm);",
        "tolerance(distance: );",
        "tolerance(a: 1 b: 2);",
        "import \"x\" m;",
        "import x as m;",
        "plate a = 5;",
        "plate a extrude();",
        "plate a = box.1a;",
        "module m = [a b];",
        "module m = a;",
        "sequence [a, [b, c];",
        "joints { edgewise dovetail; }",
        "joints { edgewise: dovetail;",
        "joints { edgewise: ; }",
        "contact(a b): none;",
        "contact(a, b) none;",
        "contact(a, b): insertion cone();",
        "contact(a, b): none insertion cone();",
        "contact(a, b): dowel plate;",
        "contact(a, b): default insertion;",
        "machine router;",
        "robot arm(stack: (1, 2, 3);",
        "output dir;",
        "tolerance(a: 1);;",
    ];
    let mut out = String::new();
    for src in cases {
        out.push_str(&format!("{src}\n"));
        for d in parse(src).diagnostics {
            out.push_str(&format!(
                "  {} {}..{} {}\n",
                d.code, d.span.start, d.span.end, d.message
            ));
            if !d.label.is_empty() {
                out.push_str(&format!("    label: {}\n", d.label));
            }
            for n in &d.notes {
                out.push_str(&format!("    note: {n}\n"));
            }
        }
    }
    insta::assert_snapshot!(out);
}

#[test]
fn the_grammar_reserves_exactly_the_ast_keywords() {
    let grammar = include_str!("../../../grammar/plates.pest");
    let block = grammar
        .split("keyword    = _{")
        .nth(1)
        .and_then(|rest| rest.split('}').next())
        .expect("the grammar has a `keyword` rule");
    let mut reserved: Vec<&str> = block.split('"').skip(1).step_by(2).collect();
    let mut keywords = KEYWORDS.to_vec();
    reserved.sort_unstable();
    keywords.sort_unstable();
    assert_eq!(reserved, keywords);
    for kw in crate::syntax::recover::STATEMENT_KEYWORDS {
        assert!(KEYWORDS.contains(&kw), "{kw}");
    }
}
