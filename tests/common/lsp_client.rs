//! A small LSP client for end-to-end tests. It talks to the real server, as
//! an editor would, either through an in-memory duplex (the server runs as a
//! task of the test's runtime) or over the stdio of the spawned binary.
//!
//! It answers the server's own requests (`client/registerCapability`, …)
//! and records them, keeps every other message it has read until a test
//! asks for it, and fails at shutdown if one was left unread: a test must
//! account for everything the server says.
#![allow(dead_code)]

use std::collections::VecDeque;
use std::path::Path;
use std::process::Stdio;
use std::time::Duration;

use serde_json::{Value, json};
use tokio::io::{AsyncBufReadExt, AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, BufReader};
use tokio::sync::mpsc;

/// How long a test waits for one message. Generous: a debug build solving
/// on a busy two-core machine.
pub const WAIT: Duration = Duration::from_secs(60);

enum Running {
    Task(tokio::task::JoinHandle<bool>),
    Process(tokio::process::Child),
}

/// The client end of one connection.
pub struct LspClient {
    writer: Box<dyn AsyncWrite + Unpin + Send>,
    incoming: mpsc::UnboundedReceiver<Value>,
    /// Messages read while waiting for something else, in arrival order.
    unread: VecDeque<Value>,
    next_id: i64,
    running: Option<Running>,
    /// The server's requests, each answered with `null`.
    pub server_requests: Vec<Value>,
}

/// The `file:` URI of a path.
pub fn uri(path: &Path) -> String {
    format!("file://{}", path.display())
}

/// The 0-based line and column, counted in `encoding` (`utf-8` bytes or
/// `utf-16` units), of the start of the last occurrence of `needle`.
pub fn position(text: &str, needle: &str, encoding: &str) -> Value {
    let at = text
        .rfind(needle)
        .unwrap_or_else(|| panic!("`{needle}` is not in the text"));
    position_at(text, at, encoding)
}

/// The position of byte offset `at`.
pub fn position_at(text: &str, at: usize, encoding: &str) -> Value {
    let before = &text[..at];
    let line = before.matches('\n').count();
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let col = match encoding {
        "utf-8" => at - start,
        _ => text[start..at].encode_utf16().count(),
    };
    json!({"line": line, "character": col})
}

fn spawn_reader<R: AsyncRead + Unpin + Send + 'static>(
    reader: R,
) -> mpsc::UnboundedReceiver<Value> {
    let (tx, rx) = mpsc::unbounded_channel();
    tokio::spawn(async move {
        let mut reader = BufReader::new(reader);
        loop {
            let mut length = None;
            loop {
                let mut line = String::new();
                match reader.read_line(&mut line).await {
                    Ok(0) | Err(_) => return,
                    Ok(_) => {}
                }
                let line = line.trim_end();
                if line.is_empty() {
                    break;
                }
                if let Some(v) = line.strip_prefix("Content-Length: ") {
                    length = v.parse::<usize>().ok();
                }
            }
            let Some(length) = length else { return };
            let mut body = vec![0; length];
            if reader.read_exact(&mut body).await.is_err() {
                return;
            }
            let value: Value = serde_json::from_slice(&body).expect("the server sends JSON");
            if tx.send(value).is_err() {
                return;
            }
        }
    });
    rx
}

impl LspClient {
    /// A server running in this test's runtime, connected in memory.
    pub fn in_memory() -> LspClient {
        let (client_end, server_end) = tokio::io::duplex(1 << 20);
        let (server_read, server_write) = tokio::io::split(server_end);
        let task = tokio::spawn(platesd::lsp::serve(server_read, server_write));
        let (client_read, client_write) = tokio::io::split(client_end);
        LspClient {
            writer: Box::new(client_write),
            incoming: spawn_reader(client_read),
            unread: VecDeque::new(),
            next_id: 1,
            running: Some(Running::Task(task)),
            server_requests: Vec::new(),
        }
    }

    /// `platesd lsp` as a child process, in `dir`.
    pub fn process(dir: &Path) -> LspClient {
        let mut child = tokio::process::Command::new(env!("CARGO_BIN_EXE_platesd"))
            .arg("lsp")
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .kill_on_drop(true)
            .spawn()
            .expect("platesd starts");
        let stdin = child.stdin.take().expect("a piped stdin");
        let stdout = child.stdout.take().expect("a piped stdout");
        LspClient {
            writer: Box::new(stdin),
            incoming: spawn_reader(stdout),
            unread: VecDeque::new(),
            next_id: 1,
            running: Some(Running::Process(child)),
            server_requests: Vec::new(),
        }
    }

    async fn write(&mut self, message: Value) {
        let body = message.to_string();
        let frame = format!("Content-Length: {}\r\n\r\n{body}", body.len());
        self.writer
            .write_all(frame.as_bytes())
            .await
            .expect("the server reads its input");
        self.writer
            .flush()
            .await
            .expect("the server reads its input");
    }

    /// Sends bytes as they are, framed or not (for tests of bad frames).
    pub async fn send_raw(&mut self, bytes: &[u8]) {
        self.writer
            .write_all(bytes)
            .await
            .expect("the server reads its input");
        self.writer
            .flush()
            .await
            .expect("the server reads its input");
    }

    /// The next response with `id` (`null` for the answers to messages
    /// whose id could not be read), one read earlier first.
    pub async fn response(&mut self, id: Value) -> Value {
        let matches = |m: &Value| m.get("method").is_none() && m["id"] == id;
        if let Some(i) = self.unread.iter().position(matches) {
            return self.unread.remove(i).expect("the index is in range");
        }
        loop {
            let message = self
                .read(WAIT)
                .await
                .unwrap_or_else(|| panic!("no response with id {id}; unread: {:#?}", self.unread));
            if matches(&message) {
                return message;
            }
            self.unread.push_back(message);
        }
    }

    /// Sends a notification.
    pub async fn notify(&mut self, method: &str, params: Value) {
        self.write(json!({"jsonrpc": "2.0", "method": method, "params": params}))
            .await;
    }

    /// Reads the next message from the server, answering its requests on
    /// the way; `None` after `timeout` or when the connection closes.
    async fn read(&mut self, timeout: Duration) -> Option<Value> {
        loop {
            let message = tokio::time::timeout(timeout, self.incoming.recv())
                .await
                .ok()??;
            if message.get("method").is_some() && message.get("id").is_some() {
                let answer = json!({"jsonrpc": "2.0", "id": message["id"], "result": null});
                self.server_requests.push(message);
                self.write(answer).await;
                continue;
            }
            return Some(message);
        }
    }

    /// Sends a request and returns its whole response (`result` or `error`).
    pub async fn request_raw(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.write(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}))
            .await;
        loop {
            let message = self
                .read(WAIT)
                .await
                .unwrap_or_else(|| panic!("no answer to `{method}`"));
            if message.get("method").is_none() && message["id"] == id {
                return message;
            }
            self.unread.push_back(message);
        }
    }

    /// Sends a request and returns its result; fails on an error answer.
    pub async fn request(&mut self, method: &str, params: Value) -> Value {
        let response = self.request_raw(method, params).await;
        if let Some(error) = response.get("error") {
            panic!("`{method}` failed: {error}");
        }
        response["result"].clone()
    }

    /// `initialize` with `capabilities` (and `initializationOptions`), then
    /// `initialized`; returns the server's `InitializeResult`.
    pub async fn initialize(&mut self, capabilities: Value, options: Value) -> Value {
        let result = self
            .request(
                "initialize",
                json!({"processId": null, "rootUri": null, "capabilities": capabilities, "initializationOptions": options}),
            )
            .await;
        self.notify("initialized", json!({})).await;
        result
    }

    /// The next notification `method` (one read earlier first), with its
    /// params.
    pub async fn expect(&mut self, method: &str) -> Value {
        self.expect_where(method, |_| true).await
    }

    /// The next notification `method` whose params satisfy `wanted`.
    pub async fn expect_where(&mut self, method: &str, wanted: impl Fn(&Value) -> bool) -> Value {
        let matches = |m: &Value| m["method"] == method && wanted(&m["params"]);
        if let Some(i) = self.unread.iter().position(&matches) {
            return self.unread.remove(i).expect("the index is in range")["params"].clone();
        }
        loop {
            let message = self.read(WAIT).await.unwrap_or_else(|| {
                panic!("no `{method}` notification; unread: {:#?}", self.unread)
            });
            if matches(&message) {
                return message["params"].clone();
            }
            self.unread.push_back(message);
        }
    }

    /// The next `textDocument/publishDiagnostics` for `uri`.
    pub async fn diagnostics(&mut self, uri: &str) -> Value {
        self.expect_where("textDocument/publishDiagnostics", |p| p["uri"] == uri)
            .await
    }

    /// The diagnostics of `uri` at exactly `version`, checking on the way
    /// that earlier publications come in increasing versions; returns them
    /// and how many publications were read.
    pub async fn diagnostics_of_version(&mut self, uri: &str, version: i64) -> (Value, usize) {
        let mut last = i64::MIN;
        let mut count = 0;
        loop {
            let p = self.diagnostics(uri).await;
            count += 1;
            let v = p["version"].as_i64().expect("diagnostics carry a version");
            assert!(v > last, "a publication of version {v} after {last}");
            assert!(
                v <= version,
                "a publication of version {v}, newer than {version}"
            );
            last = v;
            if v == version {
                return (p["diagnostics"].clone(), count);
            }
        }
    }

    /// Fails if the server says anything within `time` (its requests
    /// aside), or if a message read earlier is still unread.
    pub async fn expect_quiet(&mut self, time: Duration) {
        assert!(
            self.unread.is_empty(),
            "unread messages: {:#?}",
            self.unread
        );
        if let Some(m) = self.read(time).await {
            panic!("unexpected message: {m:#}");
        }
    }

    /// `shutdown`, then `exit`; waits for the server to end and fails if a
    /// message was left unread. Returns whether it ended cleanly (for a
    /// process: exit code 0).
    pub async fn shutdown(mut self) -> bool {
        let response = self.request_raw("shutdown", Value::Null).await;
        assert!(
            response.get("error").is_none(),
            "shutdown failed: {response}"
        );
        self.exit().await
    }

    /// `exit` (with or without `shutdown` before it); waits for the server
    /// to end, and fails if a message was left unread.
    pub async fn exit(mut self) -> bool {
        self.notify("exit", Value::Null).await;
        let clean = match self.running.take().expect("the server is running") {
            Running::Task(task) => tokio::time::timeout(WAIT, task)
                .await
                .expect("the server ends after `exit`")
                .expect("the server task does not panic"),
            Running::Process(mut child) => {
                drop(self.writer);
                let status = tokio::time::timeout(WAIT, child.wait())
                    .await
                    .expect("the server ends after `exit`")
                    .expect("the server's status");
                self.writer = Box::new(tokio::io::sink());
                status.code() == Some(0)
            }
        };
        // Everything the server wrote before it ended.
        while let Ok(Some(m)) =
            tokio::time::timeout(Duration::from_millis(200), self.incoming.recv()).await
        {
            if m.get("method").is_some() && m.get("id").is_some() {
                continue;
            }
            self.unread.push_back(m);
        }
        assert!(
            self.unread.is_empty(),
            "the server sent messages the test never read: {:#?}",
            self.unread
        );
        clean
    }
}
