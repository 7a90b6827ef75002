//! The I/O around the pipeline, shared by the CLI, the watcher and the
//! language server: reading a source and its geometry files, choosing the
//! output directory, writing the artefacts of an error-free solution.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::model::GeometryBytes;
use crate::output::{self, ArtefactWriter, WriteOutcome};
use crate::solve::{Parsed, Solution};

/// The largest geometry file read. A real building's geometry is a few
/// megabytes; a file this large is far more likely a wrong path (a video, a
/// disk image) than a model, and reading it would stall the editor.
pub const MAX_GEOMETRY_BYTES: u64 = 512 * 1024 * 1024;

/// The largest `.plates` source read (the parser has its own, equal, limit).
pub const MAX_SOURCE_BYTES: u64 = 16 * 1024 * 1024;

/// A `.plates` source read from disk.
#[derive(Clone, Debug)]
pub struct Source {
    /// The path as given.
    pub path: PathBuf,
    /// How diagnostics name the file (the path as given).
    pub display: String,
    /// The text.
    pub text: String,
}

/// Reads a source file; the error is a sentence for the user.
pub fn read_source(path: &Path) -> Result<Source, String> {
    let display = path.display().to_string();
    let meta =
        fs::metadata(path).map_err(|e| format!("cannot read `{display}`: {}", io_reason(&e)))?;
    if meta.is_dir() {
        return Err(format!("`{display}` is a directory, not a `.plates` file"));
    }
    if meta.len() > MAX_SOURCE_BYTES {
        return Err(format!(
            "`{display}` is {} MiB; the largest source platesd reads is {} MiB",
            meta.len() / (1024 * 1024),
            MAX_SOURCE_BYTES / (1024 * 1024)
        ));
    }
    let bytes =
        fs::read(path).map_err(|e| format!("cannot read `{display}`: {}", io_reason(&e)))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        format!(
            "`{display}` is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })?;
    Ok(Source {
        path: path.to_path_buf(),
        display,
        text,
    })
}

/// A short reason for an I/O error, without the OS error number.
pub fn io_reason(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::NotFound => "no such file".into(),
        io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => {
            let s = e.to_string();
            match s.find(" (os error") {
                Some(i) => s[..i].to_string(),
                None => s,
            }
        }
    }
}

/// The directory geometry paths are relative to.
pub fn base_dir(source: &Path) -> PathBuf {
    match source.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Reads every geometry file a parsed source imports, relative to `base`.
pub fn read_geometry(base: &Path, parsed: &Parsed) -> GeometryBytes {
    let mut out = GeometryBytes::new();
    for (path, _) in &parsed.imports {
        if out.contains_key(path) {
            continue;
        }
        out.insert(path.clone(), read_geometry_file(&base.join(path)));
    }
    out
}

/// Reads one geometry file, refusing directories and files over
/// [`MAX_GEOMETRY_BYTES`]; the error is a reason for the user.
pub fn read_geometry_file(path: &Path) -> Result<Vec<u8>, String> {
    match fs::metadata(path) {
        Err(e) => Err(io_reason(&e)),
        Ok(m) if m.is_dir() => Err("it is a directory".into()),
        Ok(m) if m.len() > MAX_GEOMETRY_BYTES => Err(format!(
            "it is {} MiB, more than the {} MiB platesd reads",
            m.len() / (1024 * 1024),
            MAX_GEOMETRY_BYTES / (1024 * 1024)
        )),
        Ok(_) => fs::read(path).map_err(|e| io_reason(&e)),
    }
}

/// The output directory: `--output` if given, else the file's `output`
/// (relative to the source), else `<stem>.out` beside the source.
pub fn output_dir(source: &Path, declared: Option<&str>, overridden: Option<&Path>) -> PathBuf {
    if let Some(o) = overridden {
        return o.to_path_buf();
    }
    let base = base_dir(source);
    match declared {
        Some(d) => base.join(d),
        None => {
            let stem = source
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "model".into());
            base.join(format!("{stem}.out"))
        }
    }
}

/// The artefacts of an error-free solution, as (relative path, bytes),
/// sorted by path. Pure: the same solution gives the same bytes.
pub fn artefacts(solution: &Solution, source_name: &str, text: &str) -> Vec<(String, Vec<u8>)> {
    let contacts = solution.contacts.as_deref();
    let mut files = vec![(
        "model.json".to_string(),
        output::model_json(
            &solution.model,
            source_name,
            contacts,
            solution.assembly.as_ref(),
            solution.joints.as_deref(),
        )
        .into_bytes(),
    )];
    if let (Some(contacts), Some(assembly)) = (contacts, &solution.assembly) {
        files.push((
            "report.md".to_string(),
            output::report::report(
                &solution.model,
                source_name,
                text,
                contacts,
                assembly,
                solution.joints.as_deref(),
                &solution.diagnostics,
            )
            .into_bytes(),
        ));
    }
    if let Some(meshes) = &solution.meshes {
        // The dowels are parts: one node each in the model's glb.
        let parts = match (&solution.contacts, &solution.joints) {
            (Some(c), Some(j)) => crate::mesh::dowels(&solution.model, c, j),
            _ => Vec::new(),
        };
        files.extend(mesh_files(&solution.model, &meshes.meshes, &parts));
    }
    files.sort_by(|a, b| a.0.cmp(&b.0));
    files
}

/// `mesh/<plate>.stl` for every plate with a solid and `mesh/model.glb` for
/// all of them. Two plates whose sanitised names clash get their index
/// appended (`a_b.stl`, `a_b.2.stl`), so that no file overwrites another.
fn mesh_files(
    model: &crate::model::Model,
    meshes: &[Option<std::sync::Arc<crate::mesh::Mesh>>],
    parts: &[(String, crate::mesh::Mesh)],
) -> Vec<(String, Vec<u8>)> {
    let mut taken = std::collections::BTreeSet::new();
    let mut files = Vec::new();
    let mut all = Vec::new();
    for (p, (plate, mesh)) in model.plates.iter().zip(meshes).enumerate() {
        let Some(mesh) = mesh else { continue };
        let base = output::files::sanitize_file_name(&plate.name);
        let mut name = format!("mesh/{base}.stl");
        if !taken.insert(name.clone()) {
            name = format!("mesh/{base}.{p}.stl");
            taken.insert(name.clone());
        }
        files.push((name, output::stl::stl(mesh, &plate.name)));
        all.push((plate.name.as_str(), &**mesh));
    }
    all.extend(parts.iter().map(|(name, mesh)| (name.as_str(), mesh)));
    files.push(("mesh/model.glb".to_string(), output::glb::glb(&all)));
    files
}

/// Writes the artefacts of `solution` into `dir`. Refuses (and writes
/// nothing) when the solution has errors, so that a stale or half-made
/// artefact can never look current.
pub fn write_artefacts(
    solution: &Solution,
    source: &Source,
    dir: &Path,
) -> io::Result<Vec<(String, WriteOutcome)>> {
    if solution.has_errors() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the model has errors; no artefact is written",
        ));
    }
    let name = source
        .path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let files = artefacts(solution, &name, &source.text);
    let writer = ArtefactWriter::new(dir)?;
    let written = files
        .iter()
        .map(|(rel, bytes)| writer.write(rel, bytes).map(|o| (rel.clone(), o)))
        .collect::<io::Result<Vec<_>>>()?;
    // The meshes of plates that were renamed or removed would look current.
    let keep = files.iter().map(|(rel, _)| rel.clone()).collect();
    writer.prune("mesh", "stl", &keep)?;
    Ok(written)
}
