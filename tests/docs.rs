//! The documentation that is derived from the code stays in step with it:
//! `docs/diagnostics.md` lists every diagnostic code of the registry, the
//! schema pages list every key of real `model.json` and JSON diagnostics,
//! and nothing refers to files beside the repository.
//! Run with `PLATESD_BLESS=1` to rewrite the file after adding a code.

use platesd::diagnostics::code::REGISTRY;

fn expected() -> String {
    let mut s = String::from(
        "# Diagnostic codes\n\n\
         Every diagnostic platesd reports has a stable code: `P` and four digits.\n\
         P00xx the files given on the command line, P01xx syntax, P02xx names and\n\
         values, P03xx assembly, P04xx geometry, P05xx contacts, P06xx joints,\n\
         P09xx limits, P10xx output files. This list is generated from\n\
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

/// The keys of a JSON document as paths: `plates[].name` for a key of the
/// objects in the array `plates`; arrays of numbers, strings or points are
/// leaves.
fn key_paths(v: &serde_json::Value, prefix: &str, out: &mut std::collections::BTreeSet<String>) {
    match v {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(path.clone());
                key_paths(v, &path, out);
            }
        }
        serde_json::Value::Array(items) => {
            for item in items.iter().filter(|i| i.is_object()) {
                key_paths(item, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

/// The keys a schema page documents: the first cell of each table row.
fn documented_keys(page: &str) -> std::collections::BTreeSet<String> {
    let path = format!("{}/docs/{page}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(str::to_string)
        .collect()
}

fn platesd(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    assert_cmd::Command::cargo_bin("platesd")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("platesd runs")
}

#[test]
fn model_json_doc_lists_every_key_of_real_output_and_no_other() {
    let examples = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let mut found = std::collections::BTreeSet::new();
    for name in ["box", "beam", "hilti"] {
        let out = tempfile::tempdir().unwrap();
        let file = format!("{examples}/{name}/{name}.plates");
        let run = platesd(
            out.path(),
            &["build", &file, "--output", out.path().to_str().unwrap()],
        );
        assert!(run.status.success(), "{name}: {run:?}");
        let text = std::fs::read_to_string(out.path().join("model.json")).unwrap();
        let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
        key_paths(&doc, "", &mut found);
    }
    let documented = documented_keys("model-json.md");
    let undocumented: Vec<_> = found.difference(&documented).collect();
    let unseen: Vec<_> = documented.difference(&found).collect();
    assert!(
        undocumented.is_empty() && unseen.is_empty(),
        "docs/model-json.md: keys in real output it does not list: {undocumented:?}; keys it lists that real output lacks: {unseen:?}"
    );
}

#[test]
fn json_diagnostics_doc_lists_every_key_of_real_output_and_no_other() {
    let dir = tempfile::tempdir().unwrap();
    // A duplicate name (with a related place), an unknown name (with notes).
    std::fs::write(
        dir.path().join("m.plates"),
        "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);\n\
         plate a = extrude(outline: [(0, 0, 10), (100, 0, 10), (100, 100, 10), (0, 100, 10)], thickness: 10);\n\
         sequence [a, bb];\n",
    )
    .unwrap();
    let mut found = std::collections::BTreeSet::new();
    for file in ["m.plates", "missing.plates"] {
        let run = platesd(dir.path(), &["check", file, "--message-format", "json"]);
        let stdout = String::from_utf8(run.stdout).unwrap();
        assert!(!stdout.trim().is_empty(), "{file}: no diagnostics");
        for line in stdout.lines() {
            let d: serde_json::Value =
                serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
            key_paths(&d, "", &mut found);
        }
    }
    let documented = documented_keys("diagnostics-json.md");
    let undocumented: Vec<_> = found.difference(&documented).collect();
    let unseen: Vec<_> = documented.difference(&found).collect();
    assert!(
        undocumented.is_empty() && unseen.is_empty(),
        "docs/diagnostics-json.md: keys in real output it does not list: {undocumented:?}; keys it lists that real output lacks: {unseen:?}"
    );
}

#[test]
fn nothing_in_the_repository_reads_beside_it() {
    // Written in two pieces so that this file does not match itself.
    let beside = concat!("..", "/shared");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut offenders = Vec::new();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') || name == "target" || name == "node_modules" {
                continue;
            }
            if path.is_dir() {
                dirs.push(path);
            } else if let Ok(text) = std::fs::read_to_string(&path)
                && text.contains(beside)
            {
                offenders.push(path.strip_prefix(root).unwrap().display().to_string());
            }
        }
    }
    offenders.sort();
    assert!(offenders.is_empty(), "{offenders:?} refer to `{beside}`");
}
