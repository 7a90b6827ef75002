//! The documentation that is derived from the code stays in step with it:
//! `docs/diagnostics.md` lists every diagnostic code of the registry.
//! Run with `PLATESD_BLESS=1` to rewrite the file after adding a code.

use platesd::diagnostics::code::REGISTRY;

fn expected() -> String {
    let mut s = String::from(
        "# Diagnostic codes\n\n\
         Every diagnostic platesd reports has a stable code: `P` and four digits.\n\
         P01xx syntax, P02xx names and values, P03xx assembly, P04xx geometry,\n\
         P05xx contacts, P06xx joints, P09xx limits. This list is generated from\n\
         the registry in `src/diagnostics.rs` (a test keeps the two equal).\n\n\
         | code | what it means | how to fix it |\n|---|---|---|\n",
    );
    for (code, summary, fix) in REGISTRY {
        s.push_str(&format!(
            "| `{code}` | {} | {} |\n",
            summary.replace('|', "\\|"),
            fix.replace('|', "\\|")
        ));
    }
    s
}

#[test]
fn diagnostics_doc_lists_every_code() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/diagnostics.md");
    let want = expected();
    if std::env::var_os("PLATESD_BLESS").is_some() {
        std::fs::write(path, &want).unwrap();
    }
    let have = std::fs::read_to_string(path).unwrap_or_default();
    assert_eq!(
        have, want,
        "docs/diagnostics.md is stale: run with PLATESD_BLESS=1"
    );
}

#[test]
fn codes_are_unique_and_well_formed() {
    let mut seen = std::collections::BTreeSet::new();
    for (code, summary, fix) in REGISTRY {
        assert!(seen.insert(code.0), "duplicate code {code}");
        assert_eq!(code.0.len(), 5, "{code}");
        assert!(code.0.starts_with('P') && code.0[1..].chars().all(|c| c.is_ascii_digit()));
        assert!(!summary.is_empty() && !fix.is_empty(), "{code}");
    }
}
