//! Property tests: on generated valid files, laid out at random with
//! comments between any two tokens, [`format`] is idempotent, keeps the
//! syntax tree and every comment; on broken files it refuses, and never
//! panics on anything.

use proptest::prelude::*;

use super::format;
use super::tests::check;
use crate::syntax::parse;

/// Tokens of one generated piece of source.
type Toks = Vec<String>;

fn pick(options: &'static [&'static str]) -> impl Strategy<Value = String> + Clone {
    prop::sample::select(options).prop_map(str::to_string)
}

fn name() -> impl Strategy<Value = String> + Clone {
    pick(&[
        "a", "b", "wall_1", "x-2", "lid", "box", "_p", "dowel", "cone",
    ])
}

fn number() -> impl Strategy<Value = String> + Clone {
    pick(&[
        "0", "12", "-0.5", "1e3", "2.5E-2", "0.10mm", "30deg", "1.5cm", "2m", "0.5rad", "-1200",
    ])
}

fn string() -> impl Strategy<Value = String> + Clone {
    // Strings holding comment markers and escapes, which must stay strings.
    pick(&[
        "\"box.xml\"",
        "\"a\\\"b\\\\\"",
        "\"é ∎\"",
        "\"\"",
        "\"/* not */ // either\"",
    ])
}

/// Keys may be keywords (`units: m`).
fn key() -> impl Strategy<Value = String> + Clone {
    pick(&[
        "count", "width", "units", "outline", "plate", "none", "stack",
    ])
}

fn point() -> impl Strategy<Value = Toks> + Clone {
    (number(), number(), number()).prop_map(|(x, y, z)| toks(&["(", &x, ",", &y, ",", &z, ")"]))
}

fn toks(parts: &[&str]) -> Toks {
    parts.iter().map(|s| s.to_string()).collect()
}

/// `open v, v, … close`, with an optional trailing comma.
fn bracketed(open: &str, close: &str, items: Vec<Toks>, trailing: bool) -> Toks {
    let mut out = vec![open.to_string()];
    for (i, item) in items.iter().enumerate() {
        if i > 0 {
            out.push(",".into());
        }
        out.extend(item.iter().cloned());
    }
    if trailing && !items.is_empty() {
        out.push(",".into());
    }
    out.push(close.into());
    out
}

fn value() -> BoxedStrategy<Toks> {
    let leaf = prop_oneof![
        number().prop_map(|n| vec![n]),
        string().prop_map(|s| vec![s]),
        prop_oneof![name(), pick(&["none", "default"])].prop_map(|n| vec![n]),
        point(),
    ];
    leaf.prop_recursive(3, 32, 6, |inner| {
        prop_oneof![
            (prop::collection::vec(inner.clone(), 0..6), any::<bool>())
                .prop_map(|(items, t)| bracketed("[", "]", items, t)),
            (prop::collection::vec(inner.clone(), 1..3), any::<bool>())
                .prop_map(|(items, t)| bracketed("(", ")", items, t)),
            (name(), args(inner)).prop_map(|(n, mut a)| {
                a.insert(0, n);
                a
            }),
        ]
    })
    .boxed()
}

/// An argument list: positional values first, then `key: value`.
fn args(value: BoxedStrategy<Toks>) -> impl Strategy<Value = Toks> + Clone {
    (
        prop::collection::vec(value.clone(), 0..3),
        prop::collection::vec((key(), value), 0..5),
        any::<bool>(),
    )
        .prop_map(|(positional, named, t)| {
            let mut items = positional;
            for (k, mut v) in named {
                v.splice(0..0, [k, ":".to_string()]);
                items.push(v);
            }
            bracketed("(", ")", items, t)
        })
}

fn plate_ref() -> impl Strategy<Value = Toks> + Clone {
    prop_oneof![
        name().prop_map(|n| vec![n]),
        (name(), pick(&["0", "12", "plate", "top", "\"an id\"", "*"])).prop_map(|(n, tail)| vec![
            n,
            ".".into(),
            tail
        ]),
    ]
}

fn item_list() -> impl Strategy<Value = Toks> + Clone {
    plate_ref()
        .prop_recursive(3, 24, 6, |inner| {
            (prop::collection::vec(inner, 0..6), any::<bool>())
                .prop_map(|(items, t)| bracketed("[", "]", items, t))
        })
        .prop_map(|item| {
            if item.first().is_some_and(|t| t == "[") {
                item
            } else {
                bracketed("[", "]", vec![item], false)
            }
        })
}

/// A joint or constraint: a name and optional arguments.
fn call() -> impl Strategy<Value = Toks> + Clone {
    (name(), prop::option::of(args(value()))).prop_map(|(n, a)| {
        let mut out = vec![n];
        out.extend(a.unwrap_or_default());
        out
    })
}

fn statement() -> impl Strategy<Value = Toks> {
    let end = |mut t: Toks| {
        t.push(";".into());
        t
    };
    prop_oneof![
        name().prop_map(move |n| end(toks(&["units", &n]))),
        args(value()).prop_map(move |a| end([vec!["tolerance".into()], a].concat())),
        (string(), name(), prop::option::of(args(value()))).prop_map(move |(s, n, a)| {
            end([toks(&["import", &s, "as", &n]), a.unwrap_or_default()].concat())
        }),
        (
            name(),
            prop_oneof![
                (name(), args(value())).prop_map(|(n, a)| [vec![n], a].concat()),
                plate_ref()
            ]
        )
            .prop_map(move |(n, v)| end([toks(&["plate", &n, "="]), v].concat())),
        (name(), item_list()).prop_map(move |(n, l)| end([toks(&["module", &n, "="]), l].concat())),
        item_list().prop_map(move |l| end([vec!["sequence".into()], l].concat())),
        prop::collection::vec((name(), call()), 0..4).prop_map(|entries| {
            let mut out = toks(&["joints", "{"]);
            for (ty, joint) in entries {
                out.extend([ty, ":".into()]);
                out.extend(joint);
                out.push(";".into());
            }
            out.push("}".into());
            out
        }),
        (plate_ref(), plate_ref(), any::<bool>(), contact_spec()).prop_map(
            move |(a, b, t, spec)| {
                let mut out = bracketed("(", ")", vec![a, b], t);
                out.insert(0, "contact".into());
                out.push(":".into());
                end([out, spec].concat())
            }
        ),
        (pick(&["machine", "robot"]), name(), args(value())).prop_map(move |(kw, n, a)| end([
            vec![kw, n],
            a
        ]
        .concat())),
        string().prop_map(move |s| end(toks(&["output", &s]))),
    ]
}

fn contact_spec() -> impl Strategy<Value = Toks> {
    prop_oneof![
        Just(vec!["none".to_string()]),
        (
            prop_oneof![Just(vec!["default".to_string()]), call()],
            prop::option::of(call())
        )
            .prop_map(|(joint, insertion)| match insertion {
                Some(c) => [joint, vec!["insertion".into()], c].concat(),
                None => joint,
            }),
    ]
}

/// What may separate two tokens. The empty separator is used only next to
/// punctuation, where tokens cannot run together.
const TRIVIA: &[&str] = &[
    " ",
    "",
    "\n",
    "\n\n\n",
    "  \t",
    " /* c */ ",
    "/*c*/",
    " // t\n",
    "\n// own\n",
    "\n\n// own\n\n",
    "\r\n",
    "/* multi\n   line  */",
    "\n/* own */ ",
    " // a\n// b\n",
];

fn is_punct(t: &str) -> bool {
    t.len() == 1 && ";,:=.*()[]{}".contains(t)
}

/// A file: statements' tokens joined by the chosen trivia.
fn layout(statements: &[Toks], trivia: &[usize]) -> String {
    let all: Vec<&String> = statements.iter().flatten().collect();
    let mut src = String::new();
    for (i, t) in all.iter().enumerate() {
        let mut sep = TRIVIA[trivia[i % trivia.len()]];
        let glued = i > 0 && (is_punct(all[i - 1]) || is_punct(t));
        if sep.is_empty() && !glued && i > 0 {
            sep = " ";
        }
        src.push_str(sep);
        src.push_str(t);
    }
    src.push_str(TRIVIA[trivia[all.len() % trivia.len()]]);
    src
}

proptest! {
    #![proptest_config(crate::proptest_support::config(256))]

    #[test]
    fn generated_files(
        statements in prop::collection::vec(statement(), 0..8),
        trivia in prop::collection::vec(0..TRIVIA.len(), 1..64),
    ) {
        let src = layout(&statements, &trivia);
        let parsed = parse(&src);
        prop_assert!(parsed.diagnostics.is_empty(), "generator bug: {:?}\n{src}", parsed.diagnostics);
        check(&src);
    }

    #[test]
    fn generated_files_without_comments(
        statements in prop::collection::vec(statement(), 0..12),
        trivia in prop::collection::vec(prop::sample::select(&[0usize, 1, 2, 4][..]), 1..8),
    ) {
        // Only spaces and line breaks: the layout alone, with long lines.
        let src = layout(&statements, &trivia);
        prop_assert!(parse(&src).diagnostics.is_empty(), "generator bug:\n{src}");
        check(&src);
    }

    #[test]
    fn broken_files_are_refused(
        statements in prop::collection::vec(statement(), 1..5),
        trivia in prop::collection::vec(0..TRIVIA.len(), 1..16),
        cut in 0.0..1.0f64,
        insert in pick(&["", ";", ",", "(", "]", "\"", "/*", "plate", "12in"]),
    ) {
        // Cut a valid file somewhere and insert a stray token.
        let src = layout(&statements, &trivia);
        let mut at = (cut * src.len() as f64) as usize;
        while !src.is_char_boundary(at) {
            at -= 1;
        }
        let src = format!("{}{insert}{}", &src[..at], &src[at..]);
        let parsed = parse(&src);
        if parsed.diagnostics.iter().any(|d| d.is_error()) {
            prop_assert_eq!(format(&src), Err(parsed.diagnostics));
        } else {
            check(&src);
        }
    }

    #[test]
    fn never_panics(src in "\\PC{0,200}") {
        if let Ok(out) = format(&src) {
            check(&out);
        }
    }
}
