//! The language server, `platesd lsp`: the pipeline's diagnostics, hovers,
//! navigation, completion, inlay hints, quick fixes and artefacts, over LSP.
//!
//! # Layout
//!
//! - [`server`]: the protocol's entry points, thin: each read-only request
//!   converts its position to a byte offset, asks [`crate::ide`] (which
//!   computes every answer over the syntax tree, the model and the
//!   solution, in platesd's own types) and converts the answer back;
//! - [`state`]: the session, an actor that owns every open document
//!   ([`document`]), the settings ([`settings`]) and the solver
//!   ([`solver`], the seam where the incremental engine goes);
//! - [`convert`]: byte spans ↔ LSP positions, paths ↔ URIs, `ide`'s answers
//!   → LSP types, nowhere else; [`diagnostics`] converts the pipeline's;
//! - [`transport`]: the framing between stdio and tower-lsp;
//! - [`analysis`]: the snapshot a request reads; [`artefacts`], [`files`]
//!   and [`watching`] serve the session.

//! # Which kind of handler to write when
//!
//! - **It changes what the server knows** (a notification: text, settings,
//!   files on disk): add a [`state::Message`] variant, handle it in the
//!   session, and make the entry point in [`server`] only send it. The
//!   entry point must send synchronously, without awaiting first, so that
//!   notifications keep their order; the session applies them one at a
//!   time and owns all follow-up work (debounce, solve, publish).
//! - **It reads** (a request about a document: hover, definition,
//!   completion, …): write `fn(&ide::Analysis, offset, …) -> Option<Answer>`
//!   in the family's file of [`crate::ide`], with `Answer` a type of its
//!   own located by spans of the current text, its conversion to LSP in
//!   [`convert`], and call both from [`server`] through `Server::read`,
//!   which gets a snapshot from the session and runs the function on the
//!   blocking pool. It sees an immutable snapshot, may take its time, and
//!   a panic in it becomes an error answer. Offsets of the current text
//!   map onto the text a model was solved from through its view
//!   (`to_solved` / `to_current`).
//! - **It acts on the session's state and answers** (`platesd.build`): a
//!   [`state::Message`] carrying a oneshot sender for the answer; slow work
//!   (I/O, solving) goes to the blocking pool from the session, which
//!   never blocks.

pub mod analysis;
pub mod artefacts;
pub mod convert;
pub mod diagnostics;
pub mod document;
pub mod files;
pub mod server;
pub mod settings;
pub mod solver;
pub mod state;
pub mod transport;
pub mod watching;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use tokio::io::{AsyncRead, AsyncWrite};
use tower_lsp_server::{LspService, Server};

/// Serves one client over `input`/`output` until it sends `exit` (or closes
/// `input`). Returns whether the exit was clean, i.e. came after `shutdown`
/// (the protocol's exit code: 0 if so, 1 otherwise).
///
/// The client's bytes reach tower-lsp through [`transport`], which answers
/// bad frames itself, so that none can end the session.
pub async fn serve<I, O>(input: I, output: O) -> bool
where
    I: AsyncRead + Unpin + Send + 'static,
    O: AsyncWrite + Unpin + Send + 'static,
{
    let shut_down = Arc::new(AtomicBool::new(false));
    let flag = shut_down.clone();
    let (service, socket) = LspService::new(move |client| server::Server::new(client, flag));
    // Room for a few frames each way; a full pipe holds the sender back,
    // as a full stdout would.
    let (to_service, service_input) = tokio::io::duplex(1 << 16);
    let (service_output, from_service) = tokio::io::duplex(1 << 16);
    let (frames, outgoing) = tokio::sync::mpsc::channel(16);
    let writer = tokio::spawn(transport::write_output(output, outgoing));
    let reader = tokio::spawn(transport::read_input(input, to_service, frames.clone()));
    let relay = tokio::spawn(transport::relay(from_service, frames));
    Server::new(service_input, service_output, socket)
        .serve(service)
        .await;
    // tower-lsp has returned (after `exit`, or at the end of the input) and
    // dropped its output: the relay ends once it has passed on the last
    // frame, and the writer once it has written it.
    reader.abort();
    let _ = relay.await;
    let _ = writer.await;
    shut_down.load(Ordering::SeqCst)
}

/// Runs the server on stdin/stdout; the process's exit code.
pub fn run_stdio() -> u8 {
    // One thread for the protocol and the session; solves and writes go to
    // tokio's blocking pool.
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot start the language server: {e}");
            return 2;
        }
    };
    let clean = runtime.block_on(serve(tokio::io::stdin(), tokio::io::stdout()));
    // A solve still running on the blocking pool is not waited for: the
    // client asked us to exit, and nothing it computes would be sent.
    runtime.shutdown_background();
    if clean { 0 } else { 1 }
}
