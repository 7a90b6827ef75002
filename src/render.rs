//! Diagnostics for people (rustc style, with the source line and a caret)
//! and for programs (one JSON object per line), per INTERFACE.md.

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::{self, Files};
use codespan_reporting::term;

use crate::diagnostics::{Diagnostic, Severity};
use crate::line_index::LineIndex;
use crate::output::json::{Json, to_compact_string};

/// Output format of diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MessageFormat {
    /// rustc style.
    Human,
    /// One JSON object per line.
    Json,
}

fn note_text(note: &str) -> String {
    if note.starts_with("did you mean") {
        format!("help: {note}")
    } else {
        format!("note: {note}")
    }
}

/// `text` with its control characters escaped (`\n`, `\u{1b}`): a plate
/// name from a geometry file may hold a newline or an ANSI escape, which a
/// terminal would obey (clear the screen, forge a line) rather than show.
pub fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return text.into();
    }
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect::<String>()
        .into()
}

/// Renders one diagnostic in the human format. `file` is the name shown
/// after `-->`; `source` the text the spans point into. What the
/// diagnostic says is shown with its control characters escaped.
pub fn human(d: &Diagnostic, file: &str, source: &str) -> String {
    let escaped = Diagnostic {
        message: escape_controls(&d.message).into_owned(),
        label: escape_controls(&d.label).into_owned(),
        related: d
            .related
            .iter()
            .map(|r| crate::diagnostics::Related {
                span: r.span,
                at: r.at,
                message: escape_controls(&r.message).into_owned(),
            })
            .collect(),
        notes: d
            .notes
            .iter()
            .map(|n| escape_controls(n).into_owned())
            .collect(),
        ..d.clone()
    };
    let d = &escaped;
    let file = escape_controls(file);
    let files = Indexed {
        name: file.as_ref(),
        source,
        index: LineIndex::new(source),
    };
    let clamp = |s: crate::diagnostics::Span| {
        let start = s.start.min(source.len());
        start..s.end.clamp(start, source.len())
    };
    let mut labels = vec![cs::Label::primary((), clamp(d.span)).with_message(&d.label)];
    for r in &d.related {
        labels.push(cs::Label::secondary((), clamp(r.span)).with_message(&r.message));
    }
    let diag = match d.severity {
        Severity::Error => cs::Diagnostic::error(),
        Severity::Warning => cs::Diagnostic::warning(),
    }
    .with_code(d.code.0)
    .with_message(&d.message)
    .with_labels(labels)
    .with_notes(d.notes.iter().map(|n| note_text(n)).collect());
    // rustc's look (INTERFACE.md): `-->`, `|`, `=`.
    let config = term::Config {
        chars: term::Chars::ascii(),
        ..term::Config::default()
    };
    term::emit_into_string(&config, &files, &diag).unwrap_or_else(|_| {
        // The spans are clamped to the text above, so rendering cannot fail
        // on them; fall back to the headline rather than lose the message.
        format!("{}[{}]: {}\n", d.severity.as_str(), d.code, d.message)
    })
}

/// One source for codespan, its lines those of [`LineIndex`] (a lone `\r`
/// ends a line), so that `-->` says what the JSON output and the editor
/// say; codespan's own `SimpleFile` breaks lines at `\n` only.
struct Indexed<'a> {
    name: &'a str,
    source: &'a str,
    index: LineIndex,
}

impl<'a> Files<'a> for Indexed<'a> {
    type FileId = ();
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, (): ()) -> Result<&'a str, files::Error> {
        Ok(self.name)
    }

    fn source(&'a self, (): ()) -> Result<&'a str, files::Error> {
        Ok(self.source)
    }

    fn line_index(&'a self, (): (), byte_index: usize) -> Result<usize, files::Error> {
        Ok(self.index.line(byte_index) as usize)
    }

    fn line_range(
        &'a self,
        (): (),
        line_index: usize,
    ) -> Result<std::ops::Range<usize>, files::Error> {
        // One past the last line is its end (codespan asks for it).
        if line_index == self.index.line_count() {
            return Ok(self.source.len()..self.source.len());
        }
        self.index
            .line_range(line_index)
            .ok_or(files::Error::LineTooLarge {
                given: line_index,
                max: self.index.line_count() - 1,
            })
    }
}

/// Renders one diagnostic as a line of JSON (without the newline).
pub fn json(d: &Diagnostic, file: &str, source: &str, index: &LineIndex) -> String {
    let start = index.line_col(source, d.span.start);
    let end = index.line_col(source, d.span.end);
    let related = d
        .related
        .iter()
        .map(|r| {
            let at = index.line_col(source, r.span.start);
            Json::Object(vec![
                ("file", Json::String(file.into())),
                ("line", Json::Int(at.line as i64 + 1)),
                ("column", Json::Int(at.col as i64 + 1)),
                ("message", Json::String(r.message.clone())),
            ])
        })
        .collect();
    let doc = Json::Object(vec![
        ("severity", Json::String(d.severity.as_str().into())),
        ("code", Json::String(d.code.0.into())),
        ("message", Json::String(d.message.clone())),
        ("label", Json::String(d.label.clone())),
        ("file", Json::String(file.into())),
        ("line", Json::Int(start.line as i64 + 1)),
        ("column", Json::Int(start.col as i64 + 1)),
        ("end_line", Json::Int(end.line as i64 + 1)),
        ("end_column", Json::Int(end.col as i64 + 1)),
        ("related", Json::Array(related)),
        (
            "notes",
            Json::Array(d.notes.iter().map(|n| Json::String(n.clone())).collect()),
        ),
    ]);
    to_compact_string(&doc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::{Span, code};

    #[test]
    fn human_shows_line_caret_and_notes() {
        let src = "units mm;\nsequence [a, bb];\n";
        let start = src.find("bb").unwrap();
        let d = Diagnostic::error(
            code::UNKNOWN_NAME,
            Span::new(start, start + 2),
            "no plate is called `bb`",
        )
        .with_label("not found")
        .with_note("did you mean `b`?");
        let out = human(&d, "x.plates", src);
        assert!(
            out.contains("error[P0201]: no plate is called `bb`"),
            "{out}"
        );
        assert!(out.contains("x.plates:2:14"), "{out}");
        assert!(out.contains("^^ not found"), "{out}");
        assert!(out.contains("= help: did you mean `b`?"), "{out}");
    }

    #[test]
    fn a_lone_cr_ends_a_line_in_both_formats() {
        let src = "// one\rsequence [a, bb];\r";
        let start = src.find("bb").unwrap();
        let d = Diagnostic::error(code::UNKNOWN_NAME, Span::new(start, start + 2), "no `bb`");
        let out = human(&d, "x.plates", src);
        assert!(out.contains("x.plates:2:14"), "{out}");
        assert!(out.contains("2 | sequence [a, bb];\n"), "{out}");
        let v: serde_json::Value =
            serde_json::from_str(&json(&d, "x.plates", src, &LineIndex::new(src))).unwrap();
        assert_eq!(
            (v["line"].as_u64(), v["column"].as_u64()),
            (Some(2), Some(14))
        );
    }

    #[test]
    fn human_escapes_control_characters() {
        let src = "import \"a.obj\" as a;\n";
        let d = Diagnostic::error(
            code::DEGENERATE_PLATE,
            Span::new(7, 14),
            "plate `a.x\u{1b}[2J\ny`",
        )
        .with_label("\u{7}")
        .with_note("`\r`");
        let out = human(&d, "x.plates", src);
        assert!(out.contains("plate `a.x\\u{1b}[2J\\ny`"), "{out}");
        assert!(out.contains("\\u{7}") && out.contains("`\\r`"), "{out}");
        assert!(
            !out.contains('\u{1b}') && !out.contains('\u{7}') && !out.contains('\r'),
            "{out}"
        );
    }

    #[test]
    fn json_counts_columns_in_scalar_values() {
        let src = "// é\nplate é2 = x;";
        let start = src.find("x;").unwrap();
        let d = Diagnostic::error(code::UNKNOWN_NAME, Span::new(start, start + 1), "m");
        let line = json(&d, "f.plates", src, &LineIndex::new(src));
        let v: serde_json::Value = serde_json::from_str(&line).unwrap();
        assert_eq!(v["line"], 2);
        assert_eq!(v["column"], 12);
        assert_eq!(v["end_column"], 13);
    }
}
