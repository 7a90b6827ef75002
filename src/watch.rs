//! `platesd watch PATH…` (INTERFACE.md): builds every source, then rebuilds
//! a source whenever it or a geometry file it imports changes.
//!
//! PATH is a `.plates` file or a directory (every `.plates` file under it,
//! and those created there later). The watcher follows *directories*, not
//! files: the parent of every source and of every geometry file, or the
//! given directory with everything under it. Editors save by writing a
//! temporary file and renaming it over the old one, which replaces the
//! file a file watch would follow. A burst of events is awaited until the
//! file system is quiet, then each source whose text or geometry changed
//! is solved again with one [`Engine`], so that only what changed is
//! recomputed. Artefacts are written only from an error-free solve; after
//! an error the previous ones stay, and the status line says they are stale.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use notify::event::{EventKind, MetadataKind, ModifyKind};
use notify::{RecommendedWatcher, RecursiveMode, Watcher};

use crate::console::{self, Mode, Printer};
use crate::driver;
use crate::engine::{self, Engine, absolute};
use crate::solve::Timings;

/// How long the file system must stay quiet before a rebuild. A save is a
/// burst of events within milliseconds (temporary file written, renamed,
/// metadata set); 75 ms joins a burst without making the rebuild feel late.
const QUIET: Duration = Duration::from_millis(75);

/// The longest a burst may delay a rebuild (a file being copied slowly
/// sends events all along).
const MAX_DELAY: Duration = Duration::from_secs(1);

/// How often an idle watch looks at the stop flag.
const TICK: Duration = Duration::from_millis(100);

/// Directory levels searched under a given directory: deep enough for any
/// project, and a bound on a symbolic-link loop.
const MAX_DEPTH: usize = 32;

/// What `platesd watch` was asked.
#[derive(Clone, Debug)]
pub struct Options {
    /// `.plates` files and directories.
    pub paths: Vec<PathBuf>,
    /// `--output`.
    pub output: Option<PathBuf>,
    /// How to print.
    pub printer: Printer,
}

/// One watched source.
struct Source {
    /// As given, or as found under a given directory: for messages and
    /// for the output directory, like `build`.
    path: PathBuf,
    /// Named on the command line: still watched while it is missing (an
    /// editor may be between deleting and renaming), where a file found in
    /// a directory is dropped when it goes.
    explicit: bool,
    /// Absolute paths of the geometry files its latest solve imported.
    dependencies: Vec<PathBuf>,
}

struct Watch<'a> {
    options: &'a Options,
    engine: Engine,
    /// By absolute path.
    sources: BTreeMap<PathBuf, Source>,
    /// Given directories: absolute, and as given.
    roots: Vec<(PathBuf, PathBuf)>,
    watcher: RecommendedWatcher,
    /// Directories watched by themselves (not under a root).
    watched: BTreeSet<PathBuf>,
    /// Which source builds into which output directory (P1002).
    claims: crate::console::OutputClaims,
}

/// Runs until `stop` is set; an error is a setup failure (a PATH that does
/// not exist, a watcher that cannot start), for exit code 2.
pub fn run(options: &Options, stop: &AtomicBool) -> Result<(), String> {
    let (tx, rx) = mpsc::channel();
    let watcher = notify::recommended_watcher(move |event| {
        // The receiver is gone only when the watch is over.
        let _ = tx.send(event);
    })
    .map_err(|e| format!("cannot watch files: {e}"))?;
    let mut w = Watch {
        options,
        engine: Engine::new(),
        sources: BTreeMap::new(),
        roots: Vec::new(),
        watcher,
        watched: BTreeSet::new(),
        claims: Default::default(),
    };
    for path in &options.paths {
        w.add_path(path)?;
    }
    let all: Vec<PathBuf> = w.sources.keys().cloned().collect();
    for id in &all {
        w.rebuild(id);
    }
    options.printer.status(&format!(
        "watching {} for changes (Ctrl-C to stop)",
        console::plural(w.sources.len(), "source", "sources")
    ));
    while !stop.load(Ordering::SeqCst) {
        let first = match rx.recv_timeout(TICK) {
            Ok(event) => event,
            Err(RecvTimeoutError::Timeout) => continue,
            Err(RecvTimeoutError::Disconnected) => return Err("the file watcher stopped".into()),
        };
        let changed = burst(first, &rx);
        for id in w.affected(&changed) {
            w.rebuild(&id);
        }
    }
    Ok(())
}

/// The paths a burst of events touched, from its first event until the
/// file system has been quiet for [`QUIET`].
fn burst(
    first: notify::Result<notify::Event>,
    rx: &Receiver<notify::Result<notify::Event>>,
) -> BTreeSet<PathBuf> {
    let mut paths = BTreeSet::new();
    let mut add = |event: notify::Result<notify::Event>| match event {
        Ok(e) if matters(&e.kind) => paths.extend(e.paths),
        Ok(_) => {}
        Err(e) => {
            if engine::debug_log() {
                let _ = writeln!(std::io::stderr().lock(), "debug: watch: {e}");
            }
        }
    };
    add(first);
    let start = Instant::now();
    loop {
        let left = QUIET.min(MAX_DELAY.saturating_sub(start.elapsed()));
        if left.is_zero() {
            break;
        }
        match rx.recv_timeout(left) {
            Ok(event) => add(event),
            Err(_) => break,
        }
    }
    paths
}

/// Whether an event can change what a solve reads. Not the opening and
/// reading of files (the watch's own reads would trigger rebuilds forever),
/// nor access times.
fn matters(kind: &EventKind) -> bool {
    !matches!(
        kind,
        EventKind::Access(_) | EventKind::Modify(ModifyKind::Metadata(MetadataKind::AccessTime))
    )
}

fn is_source(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "plates")
}

fn hidden(path: &Path) -> bool {
    path.file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with('.'))
}

/// The `.plates` files under `dir`, sorted, hidden directories skipped.
fn find_sources(dir: &Path, depth: usize, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| Some(e.ok()?.path())).collect();
    paths.sort();
    for p in paths {
        if hidden(&p) {
            continue;
        }
        if p.is_dir() {
            if depth < MAX_DEPTH {
                find_sources(&p, depth + 1, out);
            }
        } else if is_source(&p) {
            out.push(p);
        }
    }
}

impl Watch<'_> {
    fn add_path(&mut self, path: &Path) -> Result<(), String> {
        let meta = fs::metadata(path).map_err(|e| {
            format!(
                "cannot watch `{}`: {}",
                path.display(),
                driver::io_reason(&e)
            )
        })?;
        if !meta.is_dir() {
            self.add_source(path.to_path_buf(), true);
            return Ok(());
        }
        let root = absolute(path);
        self.watcher
            .watch(&root, RecursiveMode::Recursive)
            .map_err(|e| format!("cannot watch `{}`: {e}", path.display()))?;
        self.roots.push((root, path.to_path_buf()));
        let mut found = Vec::new();
        find_sources(path, 0, &mut found);
        for p in found {
            self.add_source(p, false);
        }
        Ok(())
    }

    fn add_source(&mut self, path: PathBuf, explicit: bool) {
        let id = absolute(&path);
        if let Some(parent) = id.parent() {
            self.watch_dir(parent);
        }
        self.sources.entry(id).or_insert(Source {
            path,
            explicit,
            dependencies: Vec::new(),
        });
    }

    /// Watches `dir` unless it already is, by itself or under a root. A
    /// directory that does not exist (a geometry file's, mistyped) is not
    /// watched: the source's error says why it cannot be read.
    fn watch_dir(&mut self, dir: &Path) {
        if self.watched.contains(dir) || self.roots.iter().any(|(r, _)| dir.starts_with(r)) {
            return;
        }
        match self.watcher.watch(dir, RecursiveMode::NonRecursive) {
            Ok(()) => {
                self.watched.insert(dir.to_path_buf());
            }
            Err(e) => {
                if engine::debug_log() {
                    let _ = writeln!(
                        std::io::stderr().lock(),
                        "debug: cannot watch `{}`: {e}",
                        dir.display()
                    );
                }
            }
        }
    }

    /// The sources to solve again after `changed`, sorted: those changed,
    /// those importing a changed file, and new `.plates` files under a root.
    fn affected(&mut self, changed: &BTreeSet<PathBuf>) -> BTreeSet<PathBuf> {
        let mut out = BTreeSet::new();
        for path in changed {
            if self.sources.contains_key(path) {
                out.insert(path.clone());
            }
            for (id, s) in &self.sources {
                if s.dependencies.contains(path) {
                    out.insert(id.clone());
                }
            }
            // A new source under a root, or a new directory there (its
            // files may have come before the watcher followed it).
            let Some(given) = self
                .roots
                .iter()
                .find_map(|(root, given)| path.strip_prefix(root).ok().map(|rel| given.join(rel)))
            else {
                continue;
            };
            let mut found = Vec::new();
            if path.is_dir() && !hidden(path) {
                find_sources(&given, 0, &mut found);
            } else if is_source(path) && !hidden(path) && path.is_file() {
                found.push(given);
            }
            for f in found {
                let id = absolute(&f);
                if !self.sources.contains_key(&id) {
                    self.add_source(f, false);
                    out.insert(id);
                }
            }
        }
        out
    }

    fn rebuild(&mut self, id: &Path) {
        let Some(watched) = self.sources.get(id) else {
            return;
        };
        let printer = &self.options.printer;
        let mut timings = Timings::default();
        let source = match timings.time("read", || driver::read_source(&watched.path)) {
            Ok(source) => source,
            Err(e) => {
                if !watched.explicit && !watched.path.exists() {
                    printer.status(&format!(
                        "`{}` is gone: no longer watched",
                        watched.path.display()
                    ));
                    self.engine.forget(id);
                    self.sources.remove(id);
                } else {
                    let display = watched.path.display().to_string();
                    let _ = write!(std::io::stderr().lock(), "{}", e.human(&display));
                }
                return;
            }
        };
        let mode = Mode::Build {
            output: self.options.output.clone(),
            watch: true,
            claims: self.claims.clone(),
        };
        let start = Instant::now();
        let before = self.engine.counters();
        // `PLATESD_LOG=debug`: every solve's stage timings and cache line,
        // as `--timings` prints them.
        let debug = engine::debug_log();
        let printer = &Printer {
            timings: printer.timings || debug,
            ..*printer
        };
        let outcome = console::solve(&mut self.engine, &source, printer, &mode, timings);
        if debug {
            let _ = writeln!(
                std::io::stderr().lock(),
                "debug: solved `{}` in {:.1} ms: {}",
                source.display,
                start.elapsed().as_secs_f64() * 1000.0,
                self.engine.counters().since(&before)
            );
        }
        let dependencies = outcome.snapshot.dependencies;
        for dep in &dependencies {
            if let Some(parent) = dep.parent() {
                self.watch_dir(parent);
            }
        }
        if let Some(s) = self.sources.get_mut(id) {
            s.dependencies = dependencies;
        }
    }
}
