//! The language server reads geometry as the CLI does: a FIFO or a device
//! imported by an open document is refused (P0411), never read (issue 14:
//! the server blocked, or ate memory, on open).

mod common;
#[path = "common/lsp_client.rs"]
mod lsp_client;

use common::Project;
use lsp_client::{LspClient, uri};
use serde_json::{Value, json};

#[cfg(unix)]
#[tokio::test]
async fn an_open_document_importing_a_device_or_fifo_is_diagnosed() {
    let text = "import \"zero.json\" as z;\nimport \"pipe.xml\" as p;\n";
    let p = Project::new(&[("m.plates", text)]);
    std::os::unix::fs::symlink("/dev/zero", p.path("zero.json")).unwrap();
    let fifo = std::process::Command::new("mkfifo")
        .arg(p.path("pipe.xml"))
        .status()
        .is_ok_and(|s| s.success());
    if !fifo {
        eprintln!("skipped the FIFO: `mkfifo` is not available");
    }
    let uri = uri(&p.path("m.plates"));
    let mut client = LspClient::in_memory();
    client
        .initialize(
            json!({"general": {"positionEncodings": ["utf-8"]}}),
            Value::Null,
        )
        .await;
    client
        .notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "plates", "version": 1, "text": text}}),
        )
        .await;
    let published = client.diagnostics(&uri).await;
    let codes: Vec<(u64, &str)> = published["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["range"]["start"]["line"].as_u64().unwrap(),
                d["code"].as_str().unwrap_or_default(),
            )
        })
        .collect();
    let mut expected = vec![(0, "P0411")];
    if fifo {
        expected.push((1, "P0411"));
    }
    let refused: Vec<_> = codes
        .iter()
        .copied()
        .filter(|(_, c)| *c == "P0411")
        .collect();
    assert_eq!(refused, expected, "{published:#}");
    assert!(client.shutdown().await);
}
