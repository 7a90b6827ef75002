//! Pipeline diagnostics as LSP diagnostics: the same code, severity and
//! words as `platesd check`, with the related spans as related information.

use tower_lsp_server::ls_types::{
    self as lsp, DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Uri,
};

use crate::diagnostics::{Diagnostic, Severity};
use crate::lsp::convert::Positions;

/// The `source` of every diagnostic the server publishes.
pub const SOURCE: &str = "platesd";

/// The message shown in the editor: the headline, the text the terminal
/// prints under the caret, and the notes, one per line. Editors show only
/// the message inline, so the label and the way out must be in it.
pub fn message(d: &Diagnostic) -> String {
    let mut m = d.message.clone();
    if !d.label.is_empty() {
        m.push('\n');
        m.push_str(&d.label);
    }
    for note in &d.notes {
        m.push_str("\nnote: ");
        m.push_str(note);
    }
    m
}

/// Converts one diagnostic of the document `uri`, whose positions `pos`
/// converts (every span of a diagnostic is in its own source).
pub fn to_lsp(d: &Diagnostic, uri: &Uri, pos: &Positions<'_>) -> lsp::Diagnostic {
    let related = d
        .related
        .iter()
        .map(|r| DiagnosticRelatedInformation {
            location: Location::new(uri.clone(), pos.range(r.span)),
            message: r.message.clone(),
        })
        .collect::<Vec<_>>();
    lsp::Diagnostic {
        range: pos.range(d.span),
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.0.to_string())),
        code_description: None,
        source: Some(SOURCE.to_string()),
        message: message(d),
        related_information: (!related.is_empty()).then_some(related),
        tags: None,
        data: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::{Span, code};
    use crate::lsp::convert::{Encoding, SourceText};
    use std::str::FromStr;

    #[test]
    fn label_notes_and_related_spans_are_kept() {
        let text = SourceText::new("sequence [a, b];\n".into());
        let d = Diagnostic::error(
            code::INFEASIBLE_STEP,
            Span::new(13, 14),
            "step 1 is infeasible",
        )
        .with_label("no direction")
        .with_related(Span::new(10, 11), "`a` is declared here")
        .with_note("discard a contact");
        let uri = Uri::from_str("file:///m.plates").unwrap();
        let l = to_lsp(&d, &uri, &text.positions(Encoding::Utf16));
        assert_eq!(
            l.message,
            "step 1 is infeasible\nno direction\nnote: discard a contact"
        );
        assert_eq!(l.code, Some(NumberOrString::String("P0301".into())));
        assert_eq!(l.range.start.character, 13);
        let related = l.related_information.unwrap();
        assert_eq!(related[0].location.range.start.character, 10);
        assert_eq!(related[0].message, "`a` is declared here");
    }
}
