//! `textDocument/formatting`: the whole document in the canonical layout of
//! `platesd fmt` (`crate::format`), as one edit. A document with syntax
//! errors is left alone (no edit), exactly as `platesd fmt` refuses it.

use tower_lsp_server::ls_types::TextEdit;

use crate::diagnostics::Span;
use crate::lsp::analysis::Analysis;

/// The edits that format the document: none when it is already formatted
/// or cannot be formatted.
pub fn formatting(a: &Analysis) -> Option<Vec<TextEdit>> {
    let text = &a.current.text;
    let formatted = crate::format::format(text).ok()?;
    if &formatted == text {
        return Some(Vec::new());
    }
    let range = a
        .current
        .positions(a.encoding)
        .range(Span::new(0, text.len()));
    Some(vec![TextEdit {
        range,
        new_text: formatted,
    }])
}
