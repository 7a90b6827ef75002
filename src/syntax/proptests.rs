//! Property tests: whatever the input, [`parse`] returns without panicking,
//! every diagnostic points inside the source on char boundaries, the error
//! count stays within the cap, and every statement it keeps has exact spans.

use proptest::prelude::*;

use crate::syntax::tests::{BOX_EXAMPLE, check_spans};
use crate::syntax::{MAX_ERRORS, parse};

/// Runs the parser and checks the invariants that hold for every input.
fn check(src: &str) {
    let parsed = parse(src);
    let errors = parsed.diagnostics.iter().filter(|d| d.is_error()).count();
    assert!(errors <= MAX_ERRORS + 1, "{errors} errors");
    for d in &parsed.diagnostics {
        let spans = std::iter::once(d.span).chain(d.related.iter().map(|r| r.span));
        for span in spans {
            assert!(
                span.start <= span.end && span.end <= src.len(),
                "{span:?} outside {} bytes",
                src.len()
            );
            assert!(
                src.is_char_boundary(span.start) && src.is_char_boundary(span.end),
                "{span:?} splits a char"
            );
        }
        assert!(!d.message.is_empty());
        assert!(
            !d.message.contains("_stmt") && !d.message.contains("_name"),
            "rule name leaked: {}",
            d.message
        );
    }
    check_spans(src, &parsed.file);
}

/// Tokens worth inserting: the language's own, and some that break it.
const TOKENS: &[&str] = &[
    ";",
    ",",
    ":",
    "=",
    ".",
    "*",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "\\",
    "/*",
    "*/",
    "//",
    "\n",
    "plate",
    "module",
    "units",
    "joints",
    "contact",
    "none",
    "default",
    "insertion",
    "import",
    "as",
    "box.1",
    "x.*",
    "12in",
    "1e",
    "1e999",
    "-0.5mm",
    "30deg",
    "é",
    "∎",
    "\"\\q\"",
    "m.\"id\"",
    "\u{FEFF}",
    "\r\n",
];

/// One edit of a source, in chars: positions are fractions of the length so
/// that they stay valid whatever the earlier edits did.
#[derive(Clone, Debug)]
enum Edit {
    Delete(f64, usize),
    Insert(f64, String),
    Duplicate(f64, usize),
    Token(f64, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    prop_oneof![
        (at.clone(), 1..40usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        (at.clone(), "\\PC{0,8}").prop_map(|(a, s)| Edit::Insert(a, s)),
        (at.clone(), 1..80usize).prop_map(|(a, n)| Edit::Duplicate(a, n)),
        (at, 0..TOKENS.len()).prop_map(|(a, t)| Edit::Token(a, t)),
    ]
}

fn apply(src: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = src.chars().collect();
    for e in edits {
        let pos = |a: f64, len: usize| ((a * len as f64) as usize).min(len);
        match e {
            Edit::Delete(a, n) => {
                let start = pos(*a, chars.len());
                let end = (start + n).min(chars.len());
                chars.drain(start..end);
            }
            Edit::Insert(a, s) => {
                let at = pos(*a, chars.len());
                chars.splice(at..at, s.chars());
            }
            Edit::Duplicate(a, n) => {
                let start = pos(*a, chars.len());
                let end = (start + n).min(chars.len());
                let copy: Vec<char> = chars[start..end].to_vec();
                chars.splice(end..end, copy);
            }
            Edit::Token(a, t) => {
                let at = pos(*a, chars.len());
                chars.splice(at..at, TOKENS[*t].chars());
            }
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(crate::proptest_support::config(256))]

    #[test]
    fn random_text(src in "\\PC{0,200}") {
        check(&src);
    }

    #[test]
    fn random_token_soup(tokens in proptest::collection::vec(0..TOKENS.len(), 0..60), sep in " |\n|") {
        let src: Vec<&str> = tokens.iter().map(|&t| TOKENS[t]).collect();
        check(&src.join(&sep));
    }

    #[test]
    fn random_bytes_as_text(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        check(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_example(edits in proptest::collection::vec(edit(), 1..8)) {
        check(&apply(BOX_EXAMPLE, &edits));
    }
}

#[test]
fn the_example_passes_the_checks() {
    check(BOX_EXAMPLE);
    assert!(parse(BOX_EXAMPLE).diagnostics.is_empty());
}

#[test]
fn deep_nesting_of_every_bracket_kind() {
    for open in ["[", "(", "{", "sequence [", "tolerance(a: "] {
        check(&open.repeat(10_000));
    }
    check(&format!("joints {{ a: b({}); }}", "(".repeat(3_000)));
}
