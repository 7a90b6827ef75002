//! The framing layer between the client's byte stream and tower-lsp's
//! transport, so that no frame can stop the server.
//!
//! tower-lsp-server 0.23 reads its input through a `FramedRead`, which ends
//! the stream on the first decode error: one frame of `{not json`, a bad
//! `Content-Length` or a body that is not UTF-8 and the server answers
//! -32700, then stops reading and exits. So the client's bytes go through a
//! [`Framer`] first, which hands tower-lsp only messages it is known to
//! decode and turns everything else into an answer of our own, then
//! resynchronises on the next `Content-Length` header, as rust-analyzer's
//! transport does. tower-lsp's output is split back into frames
//! ([`relay`]), so that our answers go out between its frames, never inside
//! one.

use serde::Deserialize;
use serde_json::{Value, json};
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt};
use tokio::sync::mpsc::Sender;
use tower_lsp_server::jsonrpc::{Request, Response};

/// The largest message accepted. A source may have 16 MiB (the parser's
/// limit); its text, escaped in JSON (`\n`, `\"`), can take twice that in
/// a `didOpen`. A larger frame is refused without buffering it.
pub const MAX_MESSAGE: usize = 64 << 20;

/// A header block longer than this has no end of headers in sight: the
/// bytes are not a header, however they start.
const MAX_HEADER: usize = 8 << 10;

/// The header that starts a frame (matched without regard to case).
const CONTENT_LENGTH: &[u8] = b"content-length:";

/// JSON-RPC's "Parse error": the bytes are no JSON message.
pub const PARSE_ERROR: i64 = -32700;
/// JSON-RPC's "Invalid Request": JSON, but not a request or response.
pub const INVALID_REQUEST: i64 = -32600;

/// What the framer found in the input.
#[derive(Debug, PartialEq)]
pub enum Event {
    /// A message tower-lsp decodes, as a whole frame (header and body).
    Frame(Vec<u8>),
    /// A bad frame: the error answer for the client, as a whole frame.
    Reject {
        /// The answer.
        frame: Vec<u8>,
        /// Why, for the log.
        reason: String,
    },
    /// Bytes outside any frame were dropped (for the log).
    Skipped(usize),
}

#[derive(Debug)]
enum State {
    /// Looking for the next header block.
    Header,
    /// Reading a body of this many bytes; `scanned` bytes of it were
    /// already searched for a header (see [`Framer::early_header`]).
    Body { length: usize, scanned: usize },
    /// Dropping the rest of a body larger than [`MAX_MESSAGE`].
    Discard(usize),
}

/// Splits a byte stream into LSP frames, checking each body unless the
/// stream is trusted (tower-lsp's own output).
#[derive(Debug)]
pub struct Framer {
    buf: Vec<u8>,
    state: State,
    check: bool,
}

impl Framer {
    /// A framer for the client's input: each body is checked.
    pub fn checking() -> Framer {
        Framer {
            buf: Vec::new(),
            state: State::Header,
            check: true,
        }
    }

    /// A framer for our own output: bodies are passed on as they are.
    pub fn trusting() -> Framer {
        Framer {
            check: false,
            ..Framer::checking()
        }
    }

    /// Adds bytes read from the stream.
    pub fn push(&mut self, bytes: &[u8]) {
        if let State::Discard(left) = self.state {
            let dropped = left.min(bytes.len());
            self.state = match left - dropped {
                0 => State::Header,
                rest => State::Discard(rest),
            };
            self.buf.extend_from_slice(&bytes[dropped..]);
        } else {
            self.buf.extend_from_slice(bytes);
        }
    }

    /// The next event, or `None` if more bytes are needed.
    pub fn next_event(&mut self) -> Option<Event> {
        loop {
            match self.state {
                State::Discard(_) => return None,
                State::Header => {
                    let Some(start) = find_header(&self.buf, 0, true) else {
                        return self.skip(self.buf.len());
                    };
                    if start > 0 {
                        return self.skip(start);
                    }
                    let Some((end, length)) = header_end(&self.buf) else {
                        if self.buf.len() <= MAX_HEADER {
                            return None;
                        }
                        self.buf.drain(..CONTENT_LENGTH.len());
                        return Some(reject(None, PARSE_ERROR, "a header block without an end"));
                    };
                    let header = String::from_utf8_lossy(&self.buf[..end]).trim().to_owned();
                    self.buf.drain(..end);
                    match length {
                        Ok(length) if length > MAX_MESSAGE => {
                            self.state = State::Discard(length);
                            let buffered = std::mem::take(&mut self.buf);
                            self.push(&buffered);
                            return Some(reject(
                                None,
                                PARSE_ERROR,
                                &format!(
                                    "a message of {length} bytes, over the limit of {MAX_MESSAGE}"
                                ),
                            ));
                        }
                        Ok(length) => {
                            self.state = State::Body { length, scanned: 0 };
                        }
                        Err(()) => {
                            return Some(reject(
                                None,
                                PARSE_ERROR,
                                &format!("no valid Content-Length in `{}`", header.escape_debug()),
                            ));
                        }
                    }
                }
                State::Body { length, scanned } => {
                    if self.check
                        && let Some(end) = self.early_header(length, scanned)
                    {
                        // The declared length runs into the next frame: the
                        // body is what came before that frame's header.
                        let body: Vec<u8> = self.buf.drain(..end).collect();
                        self.state = State::Header;
                        let id = serde_json::from_slice::<Value>(&body)
                            .ok()
                            .and_then(|v| id_of(&v));
                        return Some(reject(
                            id,
                            INVALID_REQUEST,
                            &format!(
                                "Content-Length says {length} bytes, but the message has {end}"
                            ),
                        ));
                    }
                    if self.buf.len() < length {
                        self.state = State::Body {
                            length,
                            scanned: self.buf.len(),
                        };
                        return None;
                    }
                    let body: Vec<u8> = self.buf.drain(..length).collect();
                    self.state = State::Header;
                    if !self.check {
                        return Some(Event::Frame(frame(&body)));
                    }
                    return Some(match check(&body) {
                        Ok(()) => Event::Frame(frame(&body)),
                        Err((id, code, reason)) => reject(id, code, &reason),
                    });
                }
            }
        }
    }

    /// Drops `n` bytes outside any frame.
    fn skip(&mut self, n: usize) -> Option<Event> {
        if n == 0 {
            return None;
        }
        let blank = self.buf[..n].iter().all(u8::is_ascii_whitespace);
        self.buf.drain(..n);
        if blank {
            self.next_event()
        } else {
            Some(Event::Skipped(n))
        }
    }

    /// Where the body ends if a header starts inside the declared length
    /// and what comes before it is a whole JSON value: the length was too
    /// long. A header quoted in a message (a document's text) never counts,
    /// since the text before it ends inside a string, which does not parse.
    /// `scanned` bytes were searched before, which keeps this linear.
    fn early_header(&self, length: usize, scanned: usize) -> Option<usize> {
        let within = self.buf.len().min(length);
        let mut from = scanned.saturating_sub(CONTENT_LENGTH.len());
        while let Some(at) = find_header(&self.buf[..within], from, false) {
            if at > 0 && serde_json::from_slice::<serde::de::IgnoredAny>(&self.buf[..at]).is_ok() {
                return Some(at);
            }
            from = at + 1;
        }
        None
    }
}

/// The first offset at or after `from` where `Content-Length:` starts;
/// with `partial`, a tail of `buf` that may still become one counts too.
/// Frames follow each other without a separator (`…}Content-Length: …`),
/// so a header need not start a line.
fn find_header(buf: &[u8], from: usize, partial: bool) -> Option<usize> {
    (from..buf.len()).find(|&i| {
        let rest = &buf[i..];
        let n = CONTENT_LENGTH.len().min(rest.len());
        (partial || n == CONTENT_LENGTH.len())
            && rest[..n].eq_ignore_ascii_case(&CONTENT_LENGTH[..n])
    })
}

/// The end of the header block at the start of `buf` (after its blank
/// line) and its content length, once the block is complete.
fn header_end(buf: &[u8]) -> Option<(usize, Result<usize, ()>)> {
    let head = &buf[..buf.len().min(MAX_HEADER + 4)];
    let crlf = head
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .map(|i| i + 4);
    let lf = head.windows(2).position(|w| w == b"\n\n").map(|i| i + 2);
    let end = match (crlf, lf) {
        (Some(a), Some(b)) => a.min(b),
        (a, b) => a.or(b)?,
    };
    let mut length = Err(());
    for line in buf[..end].split(|&b| b == b'\n') {
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if line.len() >= CONTENT_LENGTH.len()
            && line[..CONTENT_LENGTH.len()].eq_ignore_ascii_case(CONTENT_LENGTH)
        {
            length = std::str::from_utf8(&line[CONTENT_LENGTH.len()..])
                .ok()
                .and_then(|v| v.trim().parse::<usize>().ok())
                .ok_or(());
        }
    }
    Some((end, length))
}

/// What tower-lsp decodes a message into: the same shape as its
/// crate-private `jsonrpc::Message`, so that a body this accepts is one it
/// accepts (down to details such as a duplicate key, which `serde` refuses
/// in a struct).
#[derive(Deserialize)]
#[serde(untagged)]
#[expect(dead_code, reason = "only whether it decodes matters")]
enum Shape {
    Response(Response),
    Request(Request),
}

/// Whether tower-lsp decodes `body`; if not, the id to answer (when it can
/// be known), the error code and why.
fn check(body: &[u8]) -> Result<(), (Option<Value>, i64, String)> {
    let text = std::str::from_utf8(body).map_err(|e| {
        (
            None,
            PARSE_ERROR,
            format!("the message is not UTF-8 (byte {})", e.valid_up_to()),
        )
    })?;
    let error = match serde_json::from_str::<Shape>(text) {
        Ok(_) => return Ok(()),
        Err(e) => e,
    };
    if !error.is_data() {
        return Err((
            None,
            PARSE_ERROR,
            format!("the message is not JSON: {error}"),
        ));
    }
    // Valid JSON, so this parses; only on this error path.
    let value: Value = serde_json::from_str(text).unwrap_or(Value::Null);
    if !value.is_object() {
        return Err((
            None,
            INVALID_REQUEST,
            "a message is a JSON object (batches are not part of LSP)".into(),
        ));
    }
    Err((
        id_of(&value),
        INVALID_REQUEST,
        "not a JSON-RPC 2.0 request, notification or response".into(),
    ))
}

/// A message's id, if it has one of a valid type.
fn id_of(message: &Value) -> Option<Value> {
    match message.get("id")? {
        id @ (Value::String(_) | Value::Number(_)) => Some(id.clone()),
        _ => None,
    }
}

/// A whole frame for `body`.
fn frame(body: &[u8]) -> Vec<u8> {
    let mut out = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
    out.extend_from_slice(body);
    out
}

fn reject(id: Option<Value>, code: i64, reason: &str) -> Event {
    let answer = json!({
        "jsonrpc": "2.0",
        "id": id.unwrap_or(Value::Null),
        "error": {"code": code, "message": reason},
    });
    Event::Reject {
        frame: frame(answer.to_string().as_bytes()),
        reason: reason.to_owned(),
    }
}

/// Reads the client's input: good frames go to tower-lsp (`service`), the
/// answers to bad ones to the output (`out`). Returns at the end of the
/// input, which closes tower-lsp's input in turn.
pub async fn read_input<I, S>(mut input: I, mut service: S, out: Sender<Vec<u8>>)
where
    I: AsyncRead + Unpin,
    S: AsyncWrite + Unpin,
{
    let mut framer = Framer::checking();
    let mut chunk = vec![0; 64 << 10];
    loop {
        let n = match input.read(&mut chunk).await {
            Ok(0) | Err(_) => break,
            Ok(n) => n,
        };
        framer.push(&chunk[..n]);
        while let Some(event) = framer.next_event() {
            match event {
                Event::Frame(bytes) => {
                    if service.write_all(&bytes).await.is_err() {
                        return;
                    }
                }
                Event::Reject { frame, reason } => {
                    eprintln!("platesd lsp: a bad message was answered with an error: {reason}");
                    let _ = out.send(frame).await;
                }
                Event::Skipped(n) => {
                    eprintln!("platesd lsp: {n} bytes outside any message were skipped");
                }
            }
        }
    }
    let _ = service.shutdown().await;
}

/// Splits tower-lsp's output into frames for the writer.
pub async fn relay<R: AsyncRead + Unpin>(mut from_service: R, out: Sender<Vec<u8>>) {
    let mut framer = Framer::trusting();
    let mut chunk = vec![0; 64 << 10];
    loop {
        let n = match from_service.read(&mut chunk).await {
            Ok(0) | Err(_) => return,
            Ok(n) => n,
        };
        framer.push(&chunk[..n]);
        while let Some(event) = framer.next_event() {
            if let Event::Frame(bytes) = event
                && out.send(bytes).await.is_err()
            {
                return;
            }
        }
    }
}

/// Writes whole frames to the client, one at a time, until every sender is
/// gone. After a write error the rest is drained, so that no sender waits.
pub async fn write_output<O: AsyncWrite + Unpin>(
    mut output: O,
    mut frames: tokio::sync::mpsc::Receiver<Vec<u8>>,
) {
    let mut broken = false;
    while let Some(frame) = frames.recv().await {
        if !broken {
            broken = output.write_all(&frame).await.is_err() || output.flush().await.is_err();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn framed(body: &str) -> Vec<u8> {
        frame(body.as_bytes())
    }

    fn events(input: &[&[u8]]) -> Vec<Event> {
        let mut f = Framer::checking();
        let mut out = Vec::new();
        for chunk in input {
            f.push(chunk);
            while let Some(e) = f.next_event() {
                out.push(e);
            }
        }
        out
    }

    fn answer(e: &Event) -> Value {
        let Event::Reject { frame, .. } = e else {
            panic!("not a rejection: {e:?}");
        };
        let body = &frame[frame.windows(4).position(|w| w == b"\r\n\r\n").unwrap() + 4..];
        serde_json::from_slice(body).unwrap()
    }

    const GOOD: &str = r#"{"jsonrpc":"2.0","id":7,"method":"shutdown"}"#;

    #[test]
    fn good_frames_pass_in_any_chunking() {
        let both = [framed(GOOD), framed(GOOD)].concat();
        let one_by_one: Vec<&[u8]> = both.chunks(1).collect();
        let got = events(&one_by_one);
        assert_eq!(
            got,
            vec![Event::Frame(framed(GOOD)), Event::Frame(framed(GOOD))]
        );
    }

    #[test]
    fn bad_bodies_are_answered_and_the_next_frame_is_read() {
        let cases: [(&[u8], i64, Value); 6] = [
            (b"{not json", PARSE_ERROR, Value::Null),
            (b"[1,2,3]", INVALID_REQUEST, Value::Null),
            (b"{\"id\": 3, \"x\": \xff}", PARSE_ERROR, Value::Null),
            (
                br#"{"jsonrpc":"2.0","id":3,"method":4}"#,
                INVALID_REQUEST,
                json!(3),
            ),
            (
                br#"{"jsonrpc":"1.0","id":"a","method":"x"}"#,
                INVALID_REQUEST,
                json!("a"),
            ),
            // serde refuses a duplicate field in a struct: so would tower-lsp.
            (
                br#"{"jsonrpc":"2.0","jsonrpc":"2.0","id":4,"method":"x"}"#,
                INVALID_REQUEST,
                json!(4),
            ),
        ];
        for (body, code, id) in cases {
            let got = events(&[&frame(body), &framed(GOOD)]);
            assert_eq!(got.len(), 2, "{got:?}");
            let a = answer(&got[0]);
            assert_eq!(a["error"]["code"], code, "{a}");
            assert_eq!(a["id"], id, "{a}");
            assert_eq!(got[1], Event::Frame(framed(GOOD)));
        }
    }

    #[test]
    fn a_bad_length_resyncs_on_the_next_header() {
        // Not a number: answered, the body skipped, the next frame read.
        let got = events(&[b"Content-Length: x\r\n\r\n{}", &framed(GOOD)]);
        assert_eq!(answer(&got[0])["error"]["code"], PARSE_ERROR);
        assert_eq!(got[1], Event::Skipped(2));
        assert_eq!(got[2], Event::Frame(framed(GOOD)));
        // Too long: the body ends where the next header starts.
        let long = format!("Content-Length: 500\r\n\r\n{GOOD}");
        let got = events(&[long.as_bytes(), &framed(GOOD)]);
        assert_eq!(answer(&got[0])["id"], 7);
        assert_eq!(got[1], Event::Frame(framed(GOOD)));
        // Too short: the truncated body is answered, its tail skipped.
        let short = format!("Content-Length: 10\r\n\r\n{GOOD}");
        let got = events(&[short.as_bytes(), &framed(GOOD)]);
        assert_eq!(answer(&got[0])["error"]["code"], PARSE_ERROR);
        assert!(matches!(got[1], Event::Skipped(_)));
        assert_eq!(got[2], Event::Frame(framed(GOOD)));
    }

    #[test]
    fn a_header_quoted_in_a_message_is_no_header() {
        let body =
            r#"{"jsonrpc":"2.0","method":"x","params":{"t":"{}Content-Length: 3\r\n\r\n{}"}}"#;
        // In chunks, so that the quoted header is seen before the end.
        let whole = framed(body);
        let (head, tail) = whole.split_at(whole.len() - 5);
        assert_eq!(events(&[head, tail]), vec![Event::Frame(framed(body))]);
    }

    #[test]
    fn an_oversized_message_is_refused_without_buffering_it() {
        let mut f = Framer::checking();
        f.push(format!("Content-Length: {}\r\n\r\n", MAX_MESSAGE + 1).as_bytes());
        let e = f.next_event().unwrap();
        assert_eq!(answer(&e)["error"]["code"], PARSE_ERROR);
        let chunk = vec![b' '; 1 << 20];
        for _ in 0..64 {
            f.push(&chunk);
            assert_eq!(f.next_event(), None);
            assert!(f.buf.is_empty());
        }
        f.push(b" ");
        f.push(&framed(GOOD));
        assert_eq!(f.next_event(), Some(Event::Frame(framed(GOOD))));
    }
}
