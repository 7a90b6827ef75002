//! `platesd watch` end to end: the real binary watching a temporary
//! directory, edited the way editors save (a temporary file renamed over
//! the old one), stopped by SIGTERM.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use common::{Project, examples};

/// A bound on every wait: generous for a loaded CI machine, and a watch
/// that needs longer is broken anyway.
const PATIENCE: Duration = Duration::from_secs(20);

/// A running `platesd watch`, its stderr collected; killed when dropped.
struct Watching {
    child: Child,
    stderr: Arc<Mutex<String>>,
}

impl Watching {
    fn start(dir: &Path, args: &[&str]) -> Watching {
        Watching::start_with(dir, args, &[])
    }

    /// [`Watching::start`] with environment variables set.
    fn start_with(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Watching {
        let mut child = Command::new(env!("CARGO_BIN_EXE_platesd"))
            .envs(env.iter().copied())
            .arg("watch")
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("platesd starts");
        let stderr = Arc::new(Mutex::new(String::new()));
        let pipe = child.stderr.take().expect("piped stderr");
        let sink = Arc::clone(&stderr);
        std::thread::spawn(move || {
            for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                let mut s = sink
                    .lock()
                    .expect("the test thread does not panic holding it");
                s.push_str(&line);
                s.push('\n');
            }
        });
        Watching { child, stderr }
    }

    fn stderr(&self) -> String {
        self.stderr
            .lock()
            .expect("the reader does not panic")
            .clone()
    }

    /// Waits until stderr holds `text` `times` times.
    fn wait_for(&self, text: &str, times: usize) {
        let ok = wait(|| self.stderr().matches(text).count() >= times);
        assert!(ok, "no {times}× `{text}` in:\n{}", self.stderr());
    }

    /// SIGTERM, then the exit status.
    fn stop(mut self) -> std::process::ExitStatus {
        let pid = self.child.id().to_string();
        let sent = Command::new("kill").args(["-TERM", &pid]).status();
        assert!(sent.is_ok_and(|s| s.success()), "kill -TERM {pid}");
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().expect("the child's status") {
                return status;
            }
            assert!(start.elapsed() < PATIENCE, "platesd watch ignored SIGTERM");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Watching {
    fn drop(&mut self) {
        // Only if a test failed before `stop`: never leave it running.
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Polls `ok` until it holds or [`PATIENCE`] is spent.
fn wait(mut ok: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < PATIENCE {
        if ok() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    ok()
}

/// Saves like an editor: a temporary file beside, renamed over the old.
fn save(path: &Path, content: &str) {
    let tmp = path.with_extension("tmp~");
    std::fs::write(&tmp, content).expect("the temporary file");
    std::fs::rename(&tmp, path).expect("the rename");
}

fn read(path: &Path) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

/// The box example in a fresh directory.
fn box_project() -> (Project, PathBuf) {
    let dir = examples().join("box");
    let text = |f: &str| std::fs::read_to_string(dir.join(f)).expect("the example");
    let p = Project::new(&[
        ("box.plates", &text("box.plates")),
        ("box.xml", &text("box.xml")),
    ]);
    let model = p.path("box.out/model.json");
    (p, model)
}

#[test]
fn a_replaced_geometry_file_rebuilds_the_source_that_imports_it() {
    let (p, model) = box_project();
    let watch = Watching::start(p.dir.path(), &["."]);
    assert!(
        wait(|| read(&model).is_some()),
        "no first build:\n{}",
        watch.stderr()
    );
    watch.wait_for("watching 1 source", 1);
    let first = read(&model).expect("model.json");
    // The floor (the first two polylines' bottom loop) drops by 1 mm.
    let xml = read(&p.path("box.xml")).expect("box.xml");
    save(
        &p.path("box.xml"),
        &xml.replacen("<z>0</z>", "<z>-1</z>", 5),
    );
    assert!(
        wait(|| read(&model).is_some_and(|m| m != first)),
        "model.json did not change:\n{}",
        watch.stderr()
    );
    watch.wait_for("built `./box.plates`", 2);
    let status = watch.stop();
    assert_eq!(status.code(), Some(0), "{status:?}");
}

#[test]
fn a_source_with_an_error_leaves_the_previous_artefacts_in_place() {
    let (p, model) = box_project();
    let watch = Watching::start(p.dir.path(), &["box.plates"]);
    watch.wait_for("watching 1 source", 1);
    let good = read(&model).expect("the first build");
    let source = read(&p.path("box.plates")).expect("box.plates");
    save(&p.path("box.plates"), &format!("{source}plate ;\n"));
    watch.wait_for("nothing written; the artefacts in `./box.out` are stale", 1);
    assert!(
        watch.stderr().contains("error[P0101]"),
        "{}",
        watch.stderr()
    );
    assert_eq!(read(&model).as_deref(), Some(good.as_str()));
    // Fixed, and changed: written again.
    save(
        &p.path("box.plates"),
        &source.replace("thickness: 20", "thickness: 25"),
    );
    assert!(
        wait(|| read(&model).is_some_and(|m| m != good)),
        "not rebuilt after the fix:\n{}",
        watch.stderr()
    );
    assert_eq!(watch.stop().code(), Some(0));
}

#[test]
fn a_new_source_in_a_watched_directory_is_built() {
    let (p, _) = box_project();
    let watch = Watching::start(p.dir.path(), &["."]);
    watch.wait_for("watching 1 source", 1);
    std::fs::create_dir(p.path("more")).expect("a subdirectory");
    let lid =
        "plate lid = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0)], thickness: 10);\n";
    save(&p.path("more/lid.plates"), lid);
    assert!(
        wait(|| p.path("more/lid.out/model.json").exists()),
        "the new source was not built:\n{}",
        watch.stderr()
    );
    assert_eq!(watch.stop().code(), Some(0));
}

#[test]
fn debug_logging_prints_the_stage_timings_of_every_solve() {
    let p = Project::new(&[(
        "one.plates",
        "plate a = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 20);\n",
    )]);
    let watch = Watching::start_with(p.dir.path(), &["one.plates"], &[("PLATESD_LOG", "debug")]);
    watch.wait_for("debug: solved `", 1);
    let stderr = watch.stderr();
    for line in [
        "timing: parse ",
        "timing: topology ",
        "timing: assembly ",
        "timing: cache ",
    ] {
        assert!(stderr.contains(line), "no `{line}` in:\n{stderr}");
    }
    watch.stop();
}
