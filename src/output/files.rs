//! Writing artefacts: whole files only (temporary name, then rename), only
//! when their content changed, and only below the output directory. What
//! a build may replace or remove is [`publish`](super::publish)'s to say.

use std::collections::{BTreeMap, BTreeSet};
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

    /// The path of `relative` in the directory; refused unless it is
    /// relative and made of normal components only, so that no name can
    /// lead outside the directory.
    fn target(&self, relative: &str) -> io::Result<PathBuf> {
        let rel = Path::new(relative);
        if rel.as_os_str().is_empty()
            || !rel.components().all(|c| matches!(c, Component::Normal(_)))
        {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("refusing to write `{relative}` outside the output directory"),
            ));
        }
        Ok(self.root.join(rel))
    }

    /// Writes `bytes` to `relative` (e.g. `model.json`, `mesh/a.stl`). The
    /// path must be relative and made of normal components only: anything
    /// else is refused, so that no name can lead outside the directory.
    pub fn write(&self, relative: &str, bytes: &[u8]) -> io::Result<WriteOutcome> {
        let target = self.target(relative)?;
        if holds(&target, bytes) {
            return Ok(WriteOutcome::Unchanged);
        }
        self.replace(relative, bytes)
            .map(|()| WriteOutcome::Written)
    }

    /// Whether `relative` is missing or holds other bytes than `bytes`.
    /// The file is read a block at a time, never whole, so that comparing
    /// a large artefact does not hold it twice.
    pub fn differs(&self, relative: &str, bytes: &[u8]) -> bool {
        !holds(&self.root.join(relative), bytes)
    }

    /// Writes `bytes` to `relative` whole, whatever it holds now: to a
    /// temporary name beside it, synced, then renamed over it. The path is
    /// checked as by [`write`](Self::write).
    pub fn replace(&self, relative: &str, bytes: &[u8]) -> io::Result<()> {
        self.put(relative, bytes, Sync::File)
    }

    /// Writes `bytes` to `relative` whole, as [`replace`](Self::replace)
    /// does, but leaves flushing the content to the operating system, as
    /// compilers do with their outputs: a reader sees the old file or the
    /// new one, never a part, and no `fsync` per file is paid (1,500 of
    /// them were most of a first build). A build that loses the content to
    /// a power cut is repaired by the next, which compares every file's
    /// bytes before it trusts it. Returns the directory the file went
    /// into, for [`sync_directories`](Self::sync_directories).
    pub fn replace_unsynced(&self, relative: &str, bytes: &[u8]) -> io::Result<PathBuf> {
        self.put(relative, bytes, Sync::No)?;
        let target = self.target(relative)?;
        Ok(target.parent().unwrap_or(&self.root).to_path_buf())
    }

    /// Syncs each of `dirs` once, so that the renames into them are on
    /// disk: one call per directory, not per file. Where a directory
    /// cannot be opened for syncing (some platforms), nothing is done.
    pub fn sync_directories<'a>(
        &self,
        dirs: impl IntoIterator<Item = &'a PathBuf>,
    ) -> io::Result<()> {
        for dir in dirs {
            if let Ok(d) = fs::File::open(dir) {
                d.sync_all()?;
            }
        }
        Ok(())
    }

    fn put(&self, relative: &str, bytes: &[u8], sync: Sync) -> io::Result<()> {
        let target = self.target(relative)?;
        let dir = target.parent().unwrap_or(&self.root);
        fs::create_dir_all(dir)?;
        let file_name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temp = dir.join(temporary_name(&file_name, std::process::id()));
        let result = (|| {
            let mut f = fs::File::create(&temp)?;
            f.write_all(bytes)?;
            if sync == Sync::File {
                f.sync_all()?;
            }
            fs::rename(&temp, &target)
        })();
        if result.is_err() {
            let _ = fs::remove_file(&temp);
        }
        result
    }

    /// Removes the temporaries (`.NAME.tmp-PID`) that a build killed while
    /// writing `relatives` left behind: those of processes that are gone.
    /// Another build writing now keeps its own. Best effort: a temporary
    /// that cannot be removed is harmless.
    pub fn clean_temporaries<'a>(&self, relatives: impl IntoIterator<Item = &'a String>) {
        // Each directory is listed once, whatever the number of its
        // artefacts (listing it per artefact was quadratic).
        let mut by_dir: BTreeMap<PathBuf, BTreeSet<String>> = BTreeMap::new();
        for relative in relatives {
            let target = self.root.join(relative);
            if let (Some(dir), Some(name)) = (target.parent(), target.file_name()) {
                by_dir
                    .entry(dir.to_path_buf())
                    .or_default()
                    .insert(name.to_string_lossy().into_owned());
            }
        }
        for (dir, names) in by_dir {
            let Ok(entries) = fs::read_dir(&dir) else {
                continue;
            };
            for entry in entries.flatten() {
                let file_name = entry.file_name();
                let Some((name, pid)) = file_name.to_str().and_then(temporary_of) else {
                    continue;
                };
                if names.contains(name) && pid != std::process::id() && !process_alive(pid) {
                    let _ = fs::remove_file(entry.path());
                }
            }
        }
    }
}

/// Whether the regular file at `path` holds exactly `bytes`: its length
/// first, then its content a block at a time. Anything unreadable holds
/// nothing.
fn holds(path: &Path, bytes: &[u8]) -> bool {
    use std::io::Read;
    let Ok(mut f) = fs::File::open(path) else {
        return false;
    };
    match f.metadata() {
        Ok(m) if m.is_file() && m.len() == bytes.len() as u64 => {}
        _ => return false,
    }
    let mut block = vec![0u8; 64 * 1024];
    let mut rest = bytes;
    loop {
        let n = match f.read(&mut block) {
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(_) => return false,
        };
        if n == 0 {
            return rest.is_empty();
        }
        if n > rest.len() || block[..n] != rest[..n] {
            return false;
        }
        rest = &rest[n..];
    }
}

/// Whether a write syncs its file before the rename.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sync {
    File,
    No,
}

/// The temporary a write goes to before it is renamed over `file_name`.
fn temporary_name(file_name: &str, pid: u32) -> String {
    format!(".{file_name}.tmp-{pid}")
}

/// The file name and the process of a [`temporary_name`], if `name` is one.
fn temporary_of(name: &str) -> Option<(&str, u32)> {
    let (file, pid) = name.strip_prefix('.')?.rsplit_once(".tmp-")?;
    Some((file, pid.parse().ok()?))
}

/// Whether process `pid` runs. Where that cannot be told (no `/proc`),
/// every process is taken to run, so that no temporary of a live build is
/// removed.
fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.join("self").exists() || proc.join(pid.to_string()).exists()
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
    fn cleans_the_temporaries_of_dead_builds_only() {
        let dir = tempfile::tempdir().unwrap();
        let w = ArtefactWriter::new(dir.path()).unwrap();
        w.write("mesh/a.stl", b"x").unwrap();
        // No process has a pid this large (Linux caps pids at 2^22).
        let dead = dir
            .path()
            .join(format!("mesh/{}", temporary_name("a.stl", 4_000_000_000)));
        let live = dir.path().join(format!(
            "mesh/{}",
            temporary_name("a.stl", std::process::id())
        ));
        let other = dir.path().join("mesh/.notes.tmp-1");
        for f in [&dead, &live, &other] {
            fs::write(f, b"half").unwrap();
        }
        w.clean_temporaries(&["mesh/a.stl".to_string()]);
        assert_eq!(dead.exists(), !Path::new("/proc/self").exists());
        assert!(live.exists() && other.exists());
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
