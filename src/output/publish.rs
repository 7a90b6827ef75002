//! Publishing a build into its output directory, so that a build touches
//! only what it wrote:
//!
//! 1. A build never writes over one of its own inputs (P1003), nor over a
//!    file it did not write (P1001): the previous build's manifest lists
//!    what is platesd's; a directory without one holds nothing of ours.
//! 2. The manifest is rewritten as incomplete, listing the old and the new
//!    artefacts, before the first changed file is written (each whole),
//!    the stale ones pruned (only those the old manifest lists), and the
//!    manifest is written last as complete. An interrupted build leaves a
//!    manifest that says so, and lists every file the next build may
//!    replace or prune.
//! 3. A failure partway (P1004) says what was written and what was not.
//!
//! A build that changes nothing writes nothing, the manifest included.
//!
//! Artefacts come as [`Artefact`]s, encoded one at a time as they are
//! compared and written, and dropped before the next: a build holds at
//! most one artefact's bytes at once (the glb of a 1,458-plate grid is
//! 26 MB, all its artefacts 74 MB).

use std::collections::BTreeSet;
use std::fs;
use std::io;
use std::path::{Component, Path, PathBuf};

use super::files::{ArtefactWriter, WriteOutcome};
use super::manifest::{self, Manifest};
use crate::diagnostics::{Code, code};

/// One artefact: its path relative to the output directory and how to
/// get its bytes. Encoding is pure: the same artefact gives the same
/// bytes each time.
pub struct Artefact<'a> {
    /// The path below the output directory (`mesh/a.stl`).
    pub path: String,
    content: Content<'a>,
}

enum Content<'a> {
    Held(Vec<u8>),
    Encoded(Box<dyn Fn() -> Vec<u8> + 'a>),
}

impl<'a> Artefact<'a> {
    /// An artefact whose bytes are already made.
    pub fn held(path: impl Into<String>, bytes: Vec<u8>) -> Self {
        Artefact {
            path: path.into(),
            content: Content::Held(bytes),
        }
    }

    /// An artefact encoded by `encode` when it is published, so that its
    /// bytes are held only while it is compared and written.
    pub fn encoded(path: impl Into<String>, encode: impl Fn() -> Vec<u8> + 'a) -> Self {
        Artefact {
            path: path.into(),
            content: Content::Encoded(Box::new(encode)),
        }
    }

    /// The artefact's bytes.
    pub fn bytes(&self) -> std::borrow::Cow<'_, [u8]> {
        match &self.content {
            Content::Held(b) => std::borrow::Cow::Borrowed(b),
            Content::Encoded(f) => std::borrow::Cow::Owned(f()),
        }
    }
}

impl std::fmt::Debug for Artefact<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Artefact")
            .field("path", &self.path)
            .finish()
    }
}

/// Why a build's artefacts were refused or only partly written.
#[derive(Debug)]
pub struct PublishError {
    /// P1001, P1003 or P1004.
    pub code: Code,
    /// What is wrong.
    pub message: String,
    /// The way out.
    pub help: String,
    /// The artefacts that are up to date despite the failure (written
    /// before it, or unchanged), as relative paths.
    pub written: Vec<String>,
    /// The artefacts that were not written.
    pub not_written: Vec<String>,
}

impl std::fmt::Display for PublishError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.code, self.message)
    }
}

impl PublishError {
    fn refused(
        code: Code,
        message: String,
        help: impl Into<String>,
        files: &[Artefact<'_>],
    ) -> Self {
        PublishError {
            code,
            message,
            help: help.into(),
            written: Vec::new(),
            not_written: files.iter().map(|a| a.path.clone()).collect(),
        }
    }
}

/// A path as the file system names it: canonical where it exists (links
/// followed), else its nearest existing ancestor's canonical path and the
/// rest, so that two spellings of one file compare equal.
pub fn identity(path: &Path) -> PathBuf {
    if let Ok(c) = fs::canonicalize(path) {
        return c;
    }
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let parts: Vec<Component> = absolute.components().collect();
    for k in (1..parts.len()).rev() {
        let head: PathBuf = parts[..k].iter().collect();
        if let Ok(c) = fs::canonicalize(&head) {
            // What does not exist yet is no link: `..` in it is lexical.
            return parts[k..].iter().fold(c, |mut p, part| {
                match part {
                    Component::ParentDir => {
                        p.pop();
                    }
                    Component::Normal(name) => p.push(name),
                    _ => {}
                }
                p
            });
        }
    }
    absolute
}

/// Writes `files` into `dir` as the artefacts of `source` (its file name,
/// for the manifest), refusing to touch any of `inputs` (the source and
/// the geometry files it read). Each artefact is encoded, compared with
/// the file it would replace and written if it differs, then dropped,
/// before the next is encoded. Returns what became of each file.
pub fn publish(
    dir: &Path,
    source: &str,
    files: &[Artefact<'_>],
    inputs: &[PathBuf],
) -> Result<Vec<(String, WriteOutcome)>, PublishError> {
    // Messages name the directory as given; files are reached through its
    // identity, so that `mesh/..` cannot name another file than `.` does.
    let given = dir;
    let root = identity(dir);
    let dir = root.as_path();
    refuse_inputs(dir, files, inputs)?;
    let previous = previous_manifest(dir, files)?;
    let owned: BTreeSet<String> = match &previous {
        Some(m) => m.files.iter().cloned().collect(),
        None => BTreeSet::new(),
    };
    refuse_foreign(dir, files, &owned)?;
    let io_error = |e: io::Error, written: &[String]| PublishError {
        code: code::WRITE_FAILED,
        message: format!("cannot write into `{}`: {}", given.display(), reason(&e)),
        help: "check that the directory is writable and the disk not full, then build again".into(),
        written: written.to_vec(),
        not_written: files
            .iter()
            .map(|a| a.path.clone())
            .filter(|rel| !written.contains(rel))
            .collect(),
    };
    let writer = ArtefactWriter::new(dir).map_err(|e| io_error(e, &[]))?;
    let names: BTreeSet<String> = files.iter().map(|a| a.path.clone()).collect();
    writer.clean_temporaries(names.iter().chain(owned.iter()));

    let stale: Vec<&String> = owned
        .iter()
        .filter(|rel| !names.contains(*rel) && dir.join(rel).exists())
        .collect();
    let done = Manifest {
        source: source.to_string(),
        complete: true,
        files: names.iter().cloned().collect(),
    };
    // Incomplete first: it lists everything the directory may now hold.
    // It is written before the first artefact that changed, or, when none
    // did, before the stale files are pruned or the manifest replaced.
    let under_way = Manifest {
        complete: false,
        files: names.iter().chain(stale.iter().copied()).cloned().collect(),
        ..done.clone()
    };
    let mut under_way_written = false;
    // The artefacts are left to the OS to flush (no fsync each: see
    // `replace_unsynced`); their directories are synced once, before the
    // complete manifest says they are there.
    let mut changed = Vec::with_capacity(files.len());
    let mut written = Vec::new();
    let mut dirs = BTreeSet::new();
    for artefact in files {
        let rel = &artefact.path;
        let bytes = artefact.bytes();
        let c = writer.differs(rel, &bytes);
        if c {
            if !under_way_written {
                writer
                    .replace(manifest::FILE, under_way.to_json().as_bytes())
                    .map_err(|e| io_error(e, &[]))?;
                under_way_written = true;
            }
            let into = writer
                .replace_unsynced(rel, &bytes)
                .map_err(|e| io_error(e, &written))?;
            dirs.insert(into);
        }
        drop(bytes);
        changed.push(c);
        written.push(rel.clone());
    }
    let outcomes = files
        .iter()
        .zip(&changed)
        .map(|(a, c)| {
            let o = if *c {
                WriteOutcome::Written
            } else {
                WriteOutcome::Unchanged
            };
            (a.path.clone(), o)
        })
        .collect::<Vec<_>>();
    if !under_way_written {
        if stale.is_empty() && previous.as_ref() == Some(&done) {
            return Ok(outcomes);
        }
        writer
            .replace(manifest::FILE, under_way.to_json().as_bytes())
            .map_err(|e| io_error(e, &[]))?;
    }
    for rel in stale {
        fs::remove_file(dir.join(rel)).map_err(|e| io_error(e, &written))?;
    }
    writer
        .sync_directories(&dirs)
        .map_err(|e| io_error(e, &written))?;
    writer
        .replace(manifest::FILE, done.to_json().as_bytes())
        .map_err(|e| io_error(e, &written))?;
    Ok(outcomes)
}

/// P1003 if an artefact (or the manifest) would land on an input.
fn refuse_inputs(
    dir: &Path,
    files: &[Artefact<'_>],
    inputs: &[PathBuf],
) -> Result<(), PublishError> {
    let inputs: Vec<(PathBuf, &PathBuf)> = inputs.iter().map(|p| (identity(p), p)).collect();
    let targets = files
        .iter()
        .map(|a| a.path.as_str())
        .chain([manifest::FILE]);
    for rel in targets {
        let target = identity(&dir.join(rel));
        if let Some((_, input)) = inputs.iter().find(|(id, _)| *id == target) {
            return Err(PublishError::refused(
                code::OVERWRITES_INPUT,
                format!(
                    "the artefact `{rel}` would overwrite `{}`, an input of this build",
                    input.display()
                ),
                "give the build another `output` directory (the default, `<stem>.out`, is one), or rename the input",
                files,
            ));
        }
    }
    Ok(())
}

/// The previous build's manifest, if the directory has one; P1001 if a
/// file of that name is not a manifest.
fn previous_manifest(dir: &Path, files: &[Artefact<'_>]) -> Result<Option<Manifest>, PublishError> {
    let path = dir.join(manifest::FILE);
    let Ok(meta) = fs::symlink_metadata(&path) else {
        return Ok(None);
    };
    // A manifest is a few kilobytes per thousand plates.
    const LARGEST: u64 = 256 * 1024 * 1024;
    let parsed = (meta.is_file() && meta.len() <= LARGEST)
        .then(|| fs::read_to_string(&path).ok())
        .flatten()
        .and_then(|text| Manifest::parse(&text));
    match parsed {
        Some(m) => Ok(Some(m)),
        None => Err(PublishError::refused(
            code::FOREIGN_FILES,
            format!(
                "`{}` is not a platesd manifest, so `{}` is not a directory platesd built",
                path.display(),
                dir.display()
            ),
            "give the build an output directory of its own, or remove the file",
            files,
        )),
    }
}

/// P1001 if an artefact's path is taken by something the previous build
/// did not write.
fn refuse_foreign(
    dir: &Path,
    files: &[Artefact<'_>],
    owned: &BTreeSet<String>,
) -> Result<(), PublishError> {
    let foreign: Vec<&str> = files
        .iter()
        .map(|a| a.path.as_str())
        .filter(|rel| !owned.contains(*rel) && fs::symlink_metadata(dir.join(rel)).is_ok())
        .collect();
    if foreign.is_empty() {
        return Ok(());
    }
    const SHOWN: usize = 5;
    let mut listed = foreign[..foreign.len().min(SHOWN)]
        .iter()
        .map(|f| format!("`{f}`"))
        .collect::<Vec<_>>()
        .join(", ");
    if foreign.len() > SHOWN {
        listed.push_str(&format!(" and {} more", foreign.len() - SHOWN));
    }
    Err(PublishError::refused(
        code::FOREIGN_FILES,
        format!(
            "`{}` holds files platesd did not write, with the names of this build's artefacts: {listed}",
            dir.display()
        ),
        format!(
            "nothing was written; give the build an output directory of its own, or move those files away (a directory is platesd's once it holds `{}`)",
            manifest::FILE
        ),
        files,
    ))
}

fn reason(e: &io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_resolves_missing_parts_lexically() {
        let dir = tempfile::tempdir().unwrap();
        let root = fs::canonicalize(dir.path()).unwrap();
        fs::write(root.join("f"), "").unwrap();
        assert_eq!(identity(&dir.path().join("missing/../f")), root.join("f"));
        assert_eq!(identity(&dir.path().join("a/./b/../c")), root.join("a/c"));
        assert_eq!(identity(&dir.path().join("f")), root.join("f"));
    }
}
