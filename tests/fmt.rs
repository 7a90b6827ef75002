//! `platesd fmt` end to end: rewriting in place, `--check`, and the files
//! it must leave alone.

mod common;

use common::{Project, examples};
use predicates::prelude::*;

const MESSY: &str =
    "units   mm ;// the unit\nsequence[a,[b,c,],];\n\n\n\njoints{edgewise:dovetail(count:3);}";
const TIDY: &str = "units mm; // the unit\nsequence [a, [b, c]];\n\njoints {\n    edgewise: dovetail(count: 3);\n}\n";

fn read(p: &Project, name: &str) -> String {
    std::fs::read_to_string(p.path(name)).unwrap()
}

#[test]
fn rewrites_files_in_place() {
    let p = Project::new(&[("a.plates", MESSY), ("b.plates", TIDY)]);
    p.platesd(&["fmt", "a.plates", "b.plates"])
        .success()
        .stdout("")
        .stderr("");
    assert_eq!(read(&p, "a.plates"), TIDY);
    assert_eq!(read(&p, "b.plates"), TIDY);
    // Nothing but the files: no temporary left behind.
    let names: Vec<_> = std::fs::read_dir(p.dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[cfg(unix)]
#[test]
fn writes_only_changed_files_and_keeps_permissions() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let p = Project::new(&[("a.plates", MESSY), ("b.plates", TIDY)]);
    std::fs::set_permissions(p.path("a.plates"), std::fs::Permissions::from_mode(0o640)).unwrap();
    let inode = |name: &str| std::fs::metadata(p.path(name)).unwrap().ino();
    let (a, b) = (inode("a.plates"), inode("b.plates"));
    p.platesd(&["fmt", "a.plates", "b.plates"]).success();
    // A rename gives the rewritten file a new inode; the tidy one is untouched.
    assert_ne!(inode("a.plates"), a);
    assert_eq!(inode("b.plates"), b);
    let mode = std::fs::metadata(p.path("a.plates"))
        .unwrap()
        .permissions()
        .mode();
    assert_eq!(mode & 0o777, 0o640);
}

#[cfg(unix)]
#[test]
fn follows_a_symbolic_link() {
    let p = Project::new(&[("real.plates", MESSY)]);
    std::os::unix::fs::symlink(p.path("real.plates"), p.path("link.plates")).unwrap();
    p.platesd(&["fmt", "link.plates"]).success();
    assert!(
        std::fs::symlink_metadata(p.path("link.plates"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(read(&p, "real.plates"), TIDY);
}

#[test]
fn check_lists_unformatted_files_and_writes_nothing() {
    let p = Project::new(&[("a.plates", MESSY), ("b.plates", TIDY)]);
    p.platesd(&["fmt", "--check", "a.plates", "b.plates"])
        .code(1)
        .stdout("a.plates\n");
    assert_eq!(read(&p, "a.plates"), MESSY);
    p.platesd(&["fmt", "--check", "b.plates"])
        .success()
        .stdout("");
}

#[test]
fn a_file_with_syntax_errors_is_reported_and_left_alone() {
    let broken = "units mm\nplate a = ;\n";
    let p = Project::new(&[("bad.plates", broken), ("a.plates", MESSY)]);
    p.platesd(&["fmt", "bad.plates", "a.plates"])
        .code(1)
        .stderr(
            predicate::str::contains("error[P0101]")
                .and(predicate::str::contains("--> bad.plates:2:"))
                .and(predicate::str::contains(
                    "`bad.plates` has 2 syntax errors: not formatted",
                )),
        );
    assert_eq!(read(&p, "bad.plates"), broken);
    // The other file is still formatted.
    assert_eq!(read(&p, "a.plates"), TIDY);
    p.platesd(&["fmt", "--check", "bad.plates"])
        .code(1)
        .stdout("")
        .stderr(predicate::str::contains("error[P0101]"));
}

#[test]
fn unreadable_files_exit_2() {
    let p = Project::new(&[("a.plates", MESSY)]);
    p.platesd(&["fmt", "missing.plates", "a.plates"])
        .code(2)
        .stderr(predicate::str::contains(
            "cannot read `missing.plates`: no such file",
        ));
    assert_eq!(read(&p, "a.plates"), TIDY);
    p.platesd(&["fmt", "--check", "missing.plates"]).code(2);
    std::fs::create_dir(p.path("dir.plates")).unwrap();
    p.platesd(&["fmt", "dir.plates"])
        .code(2)
        .stderr(predicate::str::contains("is a directory"));
    p.platesd(&["fmt"]).code(2);
}

#[test]
fn formatting_the_examples_is_stable() {
    for name in [
        "box/box.plates",
        "beam/beam.plates",
        "pavilion/pavilion.plates",
        "hilti/hilti.plates",
    ] {
        let text = std::fs::read_to_string(examples().join(name)).unwrap();
        let p = Project::new(&[("m.plates", &text)]);
        p.platesd(&["fmt", "m.plates"]).success();
        let once = read(&p, "m.plates");
        p.platesd(&["fmt", "--check", "m.plates"]).success();
        assert!(once.ends_with('\n'), "{name}");
    }
}
