//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use assert_cmd::Command;

/// A temporary project: files written into a fresh directory.
pub struct Project {
    pub dir: tempfile::TempDir,
}

impl Project {
    pub fn new(files: &[(&str, &str)]) -> Project {
        let dir = tempfile::tempdir().expect("a temporary directory");
        for (name, content) in files {
            let path = dir.path().join(name);
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent).unwrap();
            }
            std::fs::write(path, content).unwrap();
        }
        Project { dir }
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// `platesd ARGS` run in the project directory.
    pub fn platesd(&self, args: &[&str]) -> assert_cmd::assert::Assert {
        Command::cargo_bin("platesd")
            .unwrap()
            .current_dir(self.dir.path())
            .args(args)
            .assert()
    }

    /// The diagnostics of `platesd check FILE --message-format json`.
    pub fn diagnostics(&self, file: &str) -> Vec<serde_json::Value> {
        let out = self.platesd(&["check", file, "--message-format", "json"]);
        let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        stdout
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
            .collect()
    }
}

/// The IBOIS datasets, shipped in `tests/data/ibois` (MIT, see its README).
pub fn datasets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ibois")
}

/// The repository's examples.
pub fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}
