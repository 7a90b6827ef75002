//! The language server end to end, on the generated 1,058-plate model of
//! the engine benchmark: the time from sending `textDocument/didChange` to
//! receiving the `textDocument/publishDiagnostics` of that version, over
//! the real binary's stdio. It includes the server's 75 ms debounce (the
//! wait for the end of a burst of keystrokes), then the solve, the
//! conversion of the diagnostics and the JSON on the pipe; the figure
//! "after debounce" in docs/benchmarks.md subtracts the 75 ms.
//!
//! Run with `cargo bench --bench lsp`.

use std::cell::Cell;
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

use serde_json::{Value, json};

mod common;
use common::model;

fn main() {
    divan::main();
}

struct Server {
    child: Child,
    input: ChildStdin,
    output: BufReader<ChildStdout>,
}

impl Server {
    fn start(dir: &std::path::Path) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_platesd"))
            .arg("lsp")
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the server starts");
        let input = child.stdin.take().expect("stdin");
        let output = BufReader::new(child.stdout.take().expect("stdout"));
        Server {
            child,
            input,
            output,
        }
    }

    fn send(&mut self, message: Value) {
        let body = message.to_string();
        write!(self.input, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.input.flush().unwrap();
    }

    fn receive(&mut self) -> Value {
        let mut length = 0usize;
        loop {
            let mut line = String::new();
            self.output.read_line(&mut line).unwrap();
            let line = line.trim_end();
            if line.is_empty() {
                break;
            }
            if let Some(n) = line.strip_prefix("Content-Length: ") {
                length = n.parse().unwrap();
            }
        }
        let mut body = vec![0; length];
        self.output.read_exact(&mut body).unwrap();
        serde_json::from_slice(&body).unwrap()
    }

    /// Reads until the diagnostics of `version` arrive, answering the
    /// server's own requests (capability registrations) on the way.
    fn diagnostics_of(&mut self, version: i64) -> Value {
        loop {
            let m = self.receive();
            if m.get("id").is_some() && m.get("method").is_some() {
                self.send(json!({"jsonrpc": "2.0", "id": m["id"], "result": null}));
                continue;
            }
            if m["method"] == "textDocument/publishDiagnostics" && m["params"]["version"] == version
            {
                return m;
            }
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A server that has the model open, and a bench that sends `b`, `a`, `b`,
/// … as full-text changes and waits for each version's diagnostics.
fn alternate(bencher: divan::Bencher, a: &str, b: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.plates");
    std::fs::write(&path, a).unwrap();
    let uri = format!("file://{}", path.display());
    let mut server = Server::start(dir.path());
    server.send(
        json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {
        "capabilities": {"general": {"positionEncodings": ["utf-8"]}},
        "initializationOptions": {"artefacts": "never"}}}),
    );
    while server.receive().get("result").is_none() {}
    server.send(json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}));
    server.send(
        json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {
        "textDocument": {"uri": uri, "languageId": "plates", "version": 1, "text": a}}}),
    );
    let first = server.diagnostics_of(1);
    assert_eq!(
        first["params"]["diagnostics"],
        json!([]),
        "the model is clean"
    );
    let version = Cell::new(1i64);
    bencher.bench_local(|| {
        version.set(version.get() + 1);
        let text = if version.get() % 2 == 0 { b } else { a };
        server.send(
            json!({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {
            "textDocument": {"uri": uri, "version": version.get()},
            "contentChanges": [{"text": text}]}}),
        );
        server.diagnostics_of(version.get())
    });
}

const K: usize = 23;

#[divan::bench(sample_count = 20, sample_size = 1)]
fn joint_parameter_edit(bencher: divan::Bencher) {
    let a = model(K);
    let b = a.replace(
        ": dowel(count: 2, circle: 20) insertion",
        ": dowel(count: 3, circle: 20) insertion",
    );
    alternate(bencher, &a, &b);
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn sequence_edit(bencher: divan::Bencher) {
    let a = model(K);
    let b = a.replacen("[p1_0_0, p1_0_1,", "[p1_0_1, p1_0_0,", 1);
    alternate(bencher, &a, &b);
}

#[divan::bench(sample_count = 20, sample_size = 1)]
fn comment_keystroke(bencher: divan::Bencher) {
    let a = model(K);
    let b = a.replace("then the upper.", "then the upper..");
    alternate(bencher, &a, &b);
}

/// The two-layer grid with 71 × 71 plates per layer (10,082 plates), and
/// one side-to-side contact given its own finger; 4 × 4 when the
/// benchmarks run as tests (a debug build).
fn model_10k() -> String {
    model(if cfg!(debug_assertions) { 4 } else { 71 })
        + "contact(p0_0_0, p0_0_1): finger(count: 1, width: 30);\n"
}

/// At 10,082 plates: that one contact's finger width (only its joint and
/// the solids of its two plates change). Target: under 100 ms after the
/// debounce.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn contact_finger_edit_10k(bencher: divan::Bencher) {
    let a = model_10k();
    let b = a.replace(
        "contact(p0_0_0, p0_0_1): finger(count: 1, width: 30);",
        "contact(p0_0_0, p0_0_1): finger(count: 1, width: 25);",
    );
    alternate(bencher, &a, &b);
}

/// At 10,082 plates: one character typed in a comment. Target: under
/// 20 ms after the debounce.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn comment_keystroke_10k(bencher: divan::Bencher) {
    let a = model_10k();
    let b = a.replace("then the upper.", "then the upper..");
    alternate(bencher, &a, &b);
}
