//! Formatting: the whole document in the canonical layout of `platesd fmt`
//! (`crate::format`), as one edit. A document with syntax errors is left
//! alone (no edit), exactly as `platesd fmt` refuses it.

use crate::diagnostics::Span;
use crate::ide::{Analysis, Edit};

/// The edits that format the current text: none when it is already
/// formatted; `None` when it cannot be formatted.
pub fn formatting(a: &Analysis) -> Option<Vec<Edit>> {
    let text = a.current;
    let formatted = crate::format::format(text).ok()?;
    if formatted == text {
        return Some(Vec::new());
    }
    Some(vec![Edit::new(Span::new(0, text.len()), formatted)])
}
