//! The I/O around the pipeline, shared by the CLI, the watcher and the
//! language server: reading a source and its geometry files, choosing the
//! output directory, writing the artefacts of an error-free solution.

use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

use crate::diagnostics::{Code, code};
use crate::line_index::LineIndex;
use crate::model::GeometryBytes;
use crate::output::publish::{Artefact, PublishError};
use crate::output::{self, WriteOutcome};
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

/// Why a source could not be read: a coded message for the user, located
/// where a place in the file is to blame (a byte that is not UTF-8).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReadError {
    /// P0001 (missing, unreadable, a directory), P0411 (not a regular
    /// file), P0109 (not UTF-8) or P0901 (too large).
    pub code: Code,
    /// What is wrong.
    pub message: String,
    /// 1-based line and column (in characters) of the culprit, if any.
    pub at: Option<(u32, u32)>,
    /// The way out.
    pub help: &'static str,
}

impl std::fmt::Display for ReadError {
    /// `P0411: message (line L, column C)`, on one line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.code, self.message)?;
        if let Some((line, column)) = self.at {
            write!(f, " (line {line}, column {column})")?;
        }
        Ok(())
    }
}

impl ReadError {
    /// The terminal form: `error[CODE]: message`, then `  --> file:L:C`
    /// where located, then the way out.
    pub fn human(&self, display: &str) -> String {
        let mut out = format!("error[{}]: {}\n", self.code, self.message);
        if let Some((line, column)) = self.at {
            out.push_str(&format!("  --> {display}:{line}:{column}\n"));
        }
        out.push_str(&format!("  = help: {}\n", self.help));
        out
    }
}

/// Reads a source file: a regular file (not a device or FIFO, which would
/// never end or block), at most [`MAX_SOURCE_BYTES`] long, UTF-8.
pub fn read_source(path: &Path) -> Result<Source, ReadError> {
    let display = path.display().to_string();
    let unreadable = |message: String| ReadError {
        code: code::SOURCE_UNREADABLE,
        message,
        at: None,
        help: "check the path and the file's permissions",
    };
    let bytes = read_regular_file(path, MAX_SOURCE_BYTES).map_err(|e| match e {
        FileError::Io(e) => unreadable(format!("cannot read `{display}`: {}", io_reason(&e))),
        FileError::Directory => {
            unreadable(format!("`{display}` is a directory, not a `.plates` file"))
        }
        FileError::NotRegular(kind) => ReadError {
            code: code::NOT_A_REGULAR_FILE,
            message: format!("`{display}` is {kind}, not a regular file"),
            at: None,
            help: "give the path of a `.plates` file; devices, FIFOs and sockets are never read",
        },
        FileError::TooLarge => ReadError {
            code: code::LIMIT_EXCEEDED,
            message: format!(
                "`{display}` is larger than {} MiB, the largest source platesd reads",
                MAX_SOURCE_BYTES / (1024 * 1024)
            ),
            at: None,
            help: "split the model into several files that import the same geometry",
        },
    })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let valid = e.utf8_error().valid_up_to();
        // The prefix is valid UTF-8 by definition of `valid_up_to`.
        let good = std::str::from_utf8(&bytes[..valid]).unwrap_or_default();
        let pos = LineIndex::new(good).line_col(good, good.len());
        ReadError {
            code: code::NOT_UTF8,
            message: format!(
                "`{display}` is not UTF-8 text: byte {valid} (0x{:02X}) is not valid UTF-8",
                bytes[valid]
            ),
            at: Some((pos.line + 1, pos.col + 1)),
            help: "save the file as UTF-8 (most editors offer it under \"encoding\")",
        }
    })?;
    Ok(Source {
        path: path.to_path_buf(),
        display,
        text,
    })
}

/// Why [`read_regular_file`] read nothing.
#[derive(Debug)]
pub enum FileError {
    /// The OS refused or the file is missing.
    Io(io::Error),
    /// The path is a directory.
    Directory,
    /// The path is a device, FIFO or socket; the words say which ("a
    /// character device").
    NotRegular(&'static str),
    /// The file is longer than the limit (found while reading, so that a
    /// file that grows, or lies about its size, is caught as well).
    TooLarge,
}

/// Reads a regular file of at most `limit` bytes. Anything else is refused
/// before it is opened: a device (`/dev/zero` never ends), a FIFO (blocks
/// until a writer comes) or a socket; a symbolic link is judged by what it
/// points to. The limit is enforced while reading, not only by the
/// metadata, which says 0 for many special files.
pub fn read_regular_file(path: &Path, limit: u64) -> Result<Vec<u8>, FileError> {
    let meta = fs::metadata(path).map_err(FileError::Io)?;
    if meta.is_dir() {
        return Err(FileError::Directory);
    }
    if !meta.is_file() {
        return Err(FileError::NotRegular(special_kind(&meta)));
    }
    if meta.len() > limit {
        return Err(FileError::TooLarge);
    }
    let file = fs::File::open(path).map_err(FileError::Io)?;
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    // One byte past the limit tells a file at the limit from a longer one.
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(FileError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(FileError::TooLarge);
    }
    Ok(bytes)
}

/// What a path that is neither a file nor a directory is, in words.
fn special_kind(meta: &fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    let _ = meta;
    "a special file"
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

/// Reads one geometry file, refusing directories, devices, FIFOs and
/// files over [`MAX_GEOMETRY_BYTES`]; the error is a reason for the user.
/// A file that is not regular starts its reason with `P0411`, which
/// lowering turns into that code.
pub fn read_geometry_file(path: &Path) -> Result<Vec<u8>, String> {
    read_regular_file(path, MAX_GEOMETRY_BYTES).map_err(|e| match e {
        FileError::Io(e) => io_reason(&e),
        FileError::Directory => "it is a directory".into(),
        FileError::NotRegular(kind) => {
            format!(
                "{}: it is {kind}, not a regular file",
                code::NOT_A_REGULAR_FILE
            )
        }
        FileError::TooLarge => format!(
            "it is larger than the {} MiB platesd reads",
            MAX_GEOMETRY_BYTES / (1024 * 1024)
        ),
    })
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
/// sorted by path. Pure: the same solution gives the same bytes. Holds
/// every artefact at once: [`write_artefacts`] encodes them one at a time
/// instead (see [`artefact_list`]).
pub fn artefacts(solution: &Solution, source_name: &str, text: &str) -> Vec<(String, Vec<u8>)> {
    artefact_list(solution, source_name, text)
        .iter()
        .map(|a| (a.path.clone(), a.bytes().into_owned()))
        .collect()
}

/// The artefacts of an error-free solution, sorted by path, each encoded
/// only when its bytes are asked for, so that publishing holds one at a
/// time. Pure: the same solution gives the same bytes.
pub fn artefact_list<'a>(
    solution: &'a Solution,
    source_name: &'a str,
    text: &'a str,
) -> Vec<Artefact<'a>> {
    let contacts = solution.contacts.as_deref().map(Vec::as_slice);
    let programs = std::rc::Rc::new(program_names(solution));
    let json_programs = programs.clone();
    let mut files = vec![Artefact::encoded("model.json", move || {
        output::model_json::model_json(
            &solution.model,
            source_name,
            contacts,
            solution.assembly.as_deref(),
            solution.joints.as_deref(),
            solution
                .fabrication
                .as_deref()
                .map(|f| (f, &json_programs[..])),
            solution.robot.as_deref(),
        )
        .into_bytes()
    })];
    if let (Some(contacts), Some(assembly)) = (contacts, &solution.assembly) {
        let programs = programs.clone();
        files.push(Artefact::encoded("report.md", move || {
            let mut report = output::report::report(
                &solution.model,
                source_name,
                text,
                contacts,
                assembly,
                solution.joints.as_deref(),
                &solution.diagnostics,
            );
            if let Some(f) = &solution.fabrication {
                report.push_str(&output::report::fabrication_section(
                    &solution.model,
                    f,
                    &programs,
                ));
            }
            if let Some(robot) = &solution.robot {
                report.push_str(&output::report::robot(robot));
            }
            report.into_bytes()
        }));
    }
    if let Some(meshes) = &solution.meshes {
        let solids = notched_solids(solution, &meshes.meshes);
        files.extend(mesh_files(solution, solids));
    }
    files.extend(gcode_files(solution, &programs, source_name));
    if let Some(robot) = &solution.robot {
        files.extend(robot_files(robot));
    }
    files.sort_by(|a, b| a.path.cmp(&b.path));
    files
}

/// `gcode/<plate>.nc` for every plate with a program (the fabrication
/// stage's plan), by plate index; the stems as [`mesh_names`] gives them.
fn program_names(solution: &Solution) -> Vec<Option<String>> {
    let Some(f) = &solution.fabrication else {
        return Vec::new();
    };
    let planned: Vec<(usize, &str)> = f
        .plates
        .iter()
        .enumerate()
        .filter(|(_, p)| p.is_some())
        .map(|(p, _)| (p, solution.model.plates[p].name.as_str()))
        .collect();
    let mut out = vec![None; f.plates.len()];
    for ((p, _), name) in planned.iter().zip(mesh_names(planned.iter().copied())) {
        out[*p] = Some(format!("gcode/{name}.nc"));
    }
    out
}

/// The programs, one per plate with a plan, in the file's dialect.
fn gcode_files<'a>(
    solution: &'a Solution,
    programs: &[Option<String>],
    source_name: &'a str,
) -> Vec<Artefact<'a>> {
    let Some(f) = &solution.fabrication else {
        return Vec::new();
    };
    let mut number = 0;
    f.plates
        .iter()
        .zip(programs)
        .enumerate()
        .filter_map(|(p, (plan, path))| {
            let (plan, path) = (plan.as_ref()?, path.as_ref()?);
            number += 1;
            let n = number;
            Some(Artefact::encoded(path.clone(), move || {
                crate::fabrication::post::program(
                    plan,
                    &f.machine,
                    &solution.model.plates[p].name,
                    source_name,
                    n,
                )
                .into_bytes()
            }))
        })
        .collect()
}

/// Every plate's solid, with the notches the tool cuts where its plan has
/// any (FABRICATION.md: the solids in `mesh/` show the notched shape).
fn notched_solids(
    solution: &Solution,
    meshes: &[Option<std::sync::Arc<crate::mesh::Mesh>>],
) -> Vec<Option<std::sync::Arc<crate::mesh::Mesh>>> {
    let plans = solution.fabrication.as_ref().map(|f| &f.plates);
    meshes
        .iter()
        .enumerate()
        .map(|(p, m)| {
            let notched = plans
                .and_then(|ps| ps.get(p))
                .and_then(|plan| plan.as_ref()?.notched.as_ref())
                .and_then(|c| crate::mesh::plate_solid(c).ok());
            notched.map(std::sync::Arc::new).or_else(|| m.clone())
        })
        .collect()
}

/// `robot/<module>.json` and the module's program (`.mod` for ABB arms,
/// `.src` for KUKA arms) for every program of the robot stage.
fn robot_files(robot: &crate::robot::Trajectories) -> Vec<Artefact<'_>> {
    let mut files = Vec::new();
    for p in &robot.programs {
        let stem = output::files::sanitize_file_name(&p.module);
        files.push(Artefact::encoded(format!("robot/{stem}.json"), move || {
            crate::robot::posts::program_json(p).into_bytes()
        }));
        // The extension is the arm's (as `posts::program_file` gives it);
        // the text is made when written.
        let ext = match p.arm.vendor {
            crate::robot::models::Vendor::Abb => "mod",
            crate::robot::models::Vendor::Kuka => "src",
        };
        files.push(Artefact::encoded(
            format!("robot/{stem}.{ext}"),
            move || crate::robot::posts::program_file(p).1.into_bytes(),
        ));
    }
    files
}

/// `mesh/<plate>.stl` for every plate with a solid and `mesh/model.glb` for
/// all of them. See [`mesh_names`] for plates whose names clash. Each file
/// is encoded when it is written, from the solids shared among them.
fn mesh_files(
    solution: &Solution,
    meshes: Vec<Option<std::sync::Arc<crate::mesh::Mesh>>>,
) -> Vec<Artefact<'_>> {
    let model = &solution.model;
    let with_mesh: Vec<(
        usize,
        &crate::model::Plate,
        std::sync::Arc<crate::mesh::Mesh>,
    )> = model
        .plates
        .iter()
        .zip(meshes)
        .enumerate()
        .filter_map(|(p, (plate, mesh))| Some((p, plate, mesh?)))
        .collect();
    let names = mesh_names(
        with_mesh
            .iter()
            .map(|(p, plate, _)| (*p, plate.name.as_str())),
    );
    let mut files = Vec::new();
    for ((_, plate, mesh), name) in with_mesh.iter().zip(names) {
        let (plate, mesh) = (*plate, mesh.clone());
        files.push(Artefact::encoded(format!("mesh/{name}.stl"), move || {
            output::stl::stl(&mesh, &plate.name)
        }));
    }
    files.push(Artefact::encoded("mesh/model.glb", move || {
        // The dowels are parts: one node each in the model's glb, meshed
        // only while it is encoded.
        let parts = match (&solution.contacts, &solution.joints) {
            (Some(c), Some(j)) => crate::mesh::dowels(model, c, j),
            _ => Vec::new(),
        };
        let all: Vec<(&str, &crate::mesh::Mesh)> = with_mesh
            .iter()
            .map(|(_, plate, mesh)| (plate.name.as_str(), &**mesh))
            .chain(parts.iter().map(|(name, mesh)| (name.as_str(), mesh)))
            .collect();
        output::glb::glb(&all)
    }));
    files
}

/// The file stems of plates' meshes, one per `(index, name)`, distinct even
/// where sanitising makes names equal (`a_`, `a `, `a?`) and compared
/// without case (`A` and `a` are one file on macOS and Windows). Each
/// plate whose sanitised name is free (first come, in plate order) keeps
/// it; every other one gets its plate index appended (`a_.2`), then a
/// counter too if even that is taken (`a_.2.1`), never the name another
/// plate has. Deterministic: the same plates give the same names.
pub fn mesh_names<'a>(plates: impl IntoIterator<Item = (usize, &'a str)>) -> Vec<String> {
    let bases: Vec<(usize, String)> = plates
        .into_iter()
        .map(|(p, name)| (p, output::files::sanitize_file_name(name)))
        .collect();
    let key = |s: &str| s.to_lowercase();
    let mut taken = std::collections::BTreeSet::new();
    // Natural names first, so that a fallback never takes a plate's own.
    let natural: Vec<bool> = bases.iter().map(|(_, b)| taken.insert(key(b))).collect();
    bases
        .iter()
        .zip(natural)
        .map(|((p, base), natural)| {
            if natural {
                return base.clone();
            }
            let mut name = format!("{base}.{p}");
            let mut n = 1;
            while !taken.insert(key(&name)) {
                name = format!("{base}.{p}.{n}");
                n += 1;
            }
            name
        })
        .collect()
}

/// Writes the artefacts of `solution` into `dir` (see
/// [`publish`](output::publish)). Refuses (and writes nothing) when the
/// solution has errors, so that a stale or half-made artefact can never
/// look current.
pub fn write_artefacts(
    solution: &Solution,
    source: &Source,
    dir: &Path,
) -> Result<Vec<(String, WriteOutcome)>, PublishError> {
    if solution.has_errors() {
        return Err(PublishError {
            code: code::WRITE_FAILED,
            message: "the model has errors; no artefact is written".into(),
            help: "fix the errors first".into(),
            written: Vec::new(),
            not_written: Vec::new(),
        });
    }
    let name = source
        .path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let files = artefact_list(solution, &name, &source.text);
    let base = base_dir(&source.path);
    let inputs: Vec<PathBuf> = std::iter::once(source.path.clone())
        .chain(solution.model.imports.iter().map(|i| base.join(&i.path)))
        .collect();
    output::publish::publish(dir, &name, &files, &inputs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_holds_while_reading() {
        // `/proc` files say they are empty and are not.
        let path = Path::new("/proc/self/status");
        if !path.exists() {
            eprintln!("skipped: no /proc");
            return;
        }
        assert_eq!(fs::metadata(path).unwrap().len(), 0);
        assert!(matches!(
            read_regular_file(path, 16),
            Err(FileError::TooLarge)
        ));
        assert!(read_regular_file(path, 1 << 20).is_ok_and(|b| b.len() > 16));
    }

    #[test]
    fn a_file_at_the_limit_is_read_and_one_byte_more_is_not() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        fs::write(&path, b"12345").unwrap();
        assert_eq!(read_regular_file(&path, 5).unwrap(), b"12345");
        assert!(matches!(
            read_regular_file(&path, 4),
            Err(FileError::TooLarge)
        ));
        assert!(matches!(
            read_regular_file(dir.path(), 4),
            Err(FileError::Directory)
        ));
    }

    #[test]
    fn mesh_names_are_distinct_and_natural_names_win() {
        let names = mesh_names([(0, "a_.2"), (1, "a_"), (2, "a "), (3, "A_"), (4, "b")]);
        assert_eq!(names, ["a_.2", "a_", "a_.2.1", "A_.3", "b"]);
        // Deterministic.
        assert_eq!(
            names,
            mesh_names([(0, "a_.2"), (1, "a_"), (2, "a "), (3, "A_"), (4, "b")])
        );
    }
}
