//! Writing artefacts: whole files only (temporary name, then rename), only
//! when their content changed, and only below the output directory.

use std::fs;
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};

/// What happened to one artefact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WriteOutcome {
    /// The file was created or its content replaced.
    Written,
    /// The file already had this content and was not touched.
    Unchanged,
}

/// Makes a plate (or module) name safe as a file name: characters outside
/// `[A-Za-z0-9._-]` become `_`, and a name made only of dots (`.`, `..`) or
/// an empty one cannot escape or vanish.
pub fn sanitize_file_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.chars().all(|c| c == '.') {
        s.replace('.', "_") + "_"
    } else {
        s
    }
}

/// Writes artefacts below one directory.
#[derive(Clone, Debug)]
pub struct ArtefactWriter {
    root: PathBuf,
}

impl ArtefactWriter {
    /// A writer for `root`, created if needed.
    pub fn new(root: impl Into<PathBuf>) -> io::Result<ArtefactWriter> {
        let root = root.into();
        fs::create_dir_all(&root)?;
        Ok(ArtefactWriter { root })
    }

    /// The output directory.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Writes `bytes` to `relative` (e.g. `model.json`, `mesh/a.stl`). The
    /// path must be relative and made of normal components only: anything
    /// else is refused, so that no name can lead outside the directory.
    pub fn write(&self, relative: &str, bytes: &[u8]) -> io::Result<WriteOutcome> {
        let rel = Path::new(relative);
        if rel.as_os_str().is_empty()
            || !rel.components().all(|c| matches!(c, Component::Normal(_)))
        {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("refusing to write `{relative}` outside the output directory"),
            ));
        }
        let target = self.root.join(rel);
        if let Ok(existing) = fs::read(&target)
            && existing == bytes
        {
            return Ok(WriteOutcome::Unchanged);
        }
        let dir = target.parent().unwrap_or(&self.root);
        fs::create_dir_all(dir)?;
        let file_name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
        let result = (|| {
            let mut f = fs::File::create(&temp)?;
            f.write_all(bytes)?;
            f.sync_all()?;
            fs::rename(&temp, &target)
        })();
        if result.is_err() {
            let _ = fs::remove_file(&temp);
        }
        result.map(|()| WriteOutcome::Written)
    }
}

impl ArtefactWriter {
    /// Removes the files of `subdir` ending in `.ext` that are not in
    /// `keep` (relative paths as given to [`write`](Self::write)): the
    /// artefacts of plates that no longer exist. Returns the removed paths.
    pub fn prune(
        &self,
        subdir: &str,
        ext: &str,
        keep: &std::collections::BTreeSet<String>,
    ) -> io::Result<Vec<String>> {
        let dir = self.root.join(subdir);
        let Ok(entries) = fs::read_dir(&dir) else {
            return Ok(Vec::new());
        };
        let mut removed = Vec::new();
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.ends_with(&format!(".{ext}")) && !n.starts_with('.'))
            .collect();
        names.sort();
        for name in names {
            let rel = format!("{subdir}/{name}");
            if !keep.contains(&rel) {
                fs::remove_file(dir.join(&name))?;
                removed.push(rel);
            }
        }
        Ok(removed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_sanitised() {
        assert_eq!(sanitize_file_name("box.0"), "box.0");
        assert_eq!(sanitize_file_name("a/b c"), "a_b_c");
        assert_eq!(sanitize_file_name(".."), "___");
        assert_eq!(sanitize_file_name(""), "_");
        assert_eq!(sanitize_file_name("dalle-é"), "dalle-_");
    }

    #[test]
    fn writes_atomically_and_only_on_change() {
        let dir = tempfile::tempdir().unwrap();
        let w = ArtefactWriter::new(dir.path().join("out")).unwrap();
        assert_eq!(w.write("model.json", b"a").unwrap(), WriteOutcome::Written);
        assert_eq!(
            w.write("model.json", b"a").unwrap(),
            WriteOutcome::Unchanged
        );
        assert_eq!(w.write("model.json", b"b").unwrap(), WriteOutcome::Written);
        assert_eq!(w.write("mesh/p.stl", b"x").unwrap(), WriteOutcome::Written);
        let names: Vec<_> = fs::read_dir(w.root())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".tmp-")), "{names:?}");
    }

    #[test]
    fn prunes_only_stale_files_of_its_kind() {
        let dir = tempfile::tempdir().unwrap();
        let w = ArtefactWriter::new(dir.path()).unwrap();
        for f in [
            "mesh/a.stl",
            "mesh/b.stl",
            "mesh/model.glb",
            "mesh/notes.txt",
        ] {
            w.write(f, b"x").unwrap();
        }
        let keep = ["mesh/a.stl".to_string()].into_iter().collect();
        assert_eq!(w.prune("mesh", "stl", &keep).unwrap(), vec!["mesh/b.stl"]);
        assert!(dir.path().join("mesh/a.stl").exists());
        assert!(dir.path().join("mesh/model.glb").exists());
        assert!(dir.path().join("mesh/notes.txt").exists());
        assert!(w.prune("nothing-here", "stl", &keep).unwrap().is_empty());
    }

    #[test]
    fn refuses_paths_outside() {
        let dir = tempfile::tempdir().unwrap();
        let w = ArtefactWriter::new(dir.path()).unwrap();
        assert!(w.write("../x", b"a").is_err());
        assert!(w.write("/etc/x", b"a").is_err());
        assert!(w.write("a/../../x", b"a").is_err());
        assert!(w.write("", b"a").is_err());
    }
}
