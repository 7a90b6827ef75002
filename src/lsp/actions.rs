//! `textDocument/codeAction`: quick fixes for the diagnostics under the
//! cursor, from the latest solve (the one whose diagnostics the editor shows).
//!
//! - `P0301` (infeasible step): "discard contact (A, B)" for each contact of
//!   the minimal conflict, as `contact(A, B): none;` at the end of the file
//!   (or in place of the pair's existing `contact` statement); the ones the
//!   diagnostic's notes say make the step feasible are preferred;
//! - `P0206` (plate missing from the sequence): add every missing plate at
//!   the end of the sequence.

use std::collections::HashMap;

use tower_lsp_server::ls_types::{
    CodeAction, CodeActionKind, CodeActionOrCommand, Range, TextEdit, WorkspaceEdit,
};

use crate::diagnostics::{Diagnostic, Span, code};
use crate::lsp::analysis::{Analysis, View};
use crate::lsp::diagnostics::to_lsp;
use crate::lsp::resolve::{contact_decl, plate_ref_text};
use crate::syntax::ast::Statement;

/// The quick fixes for the diagnostics that touch `range`.
pub fn code_actions(a: &Analysis, range: Range) -> Vec<CodeActionOrCommand> {
    let view = &a.latest;
    let wanted = a.positions().span(range);
    let touches = |d: &Diagnostic| {
        view.rebase
            .to_new(d.span)
            .is_some_and(|s| s.start <= wanted.end && wanted.start <= s.end)
    };
    let mut out = Vec::new();
    let diagnostics = &view.solution().diagnostics;
    for d in diagnostics.iter().filter(|d| touches(d)) {
        if d.code == code::INFEASIBLE_STEP {
            out.extend(discard(a, view, d));
        }
    }
    if diagnostics
        .iter()
        .any(|d| d.code == code::PLATE_NOT_IN_SEQUENCE && touches(d))
    {
        out.extend(add_missing(a, view));
    }
    out.into_iter()
        .map(CodeActionOrCommand::CodeAction)
        .collect()
}

fn fix(
    a: &Analysis,
    view: &View,
    title: String,
    edit: TextEdit,
    diagnostics: &[&Diagnostic],
    preferred: bool,
) -> CodeAction {
    let positions = view.solved.source.positions(a.encoding);
    CodeAction {
        title,
        kind: Some(CodeActionKind::QUICKFIX),
        diagnostics: Some(
            diagnostics
                .iter()
                .map(|d| to_lsp(d, &a.uri, &positions))
                .collect(),
        ),
        edit: Some(WorkspaceEdit {
            changes: Some(HashMap::from([(a.uri.clone(), vec![edit])])),
            ..WorkspaceEdit::default()
        }),
        is_preferred: preferred.then_some(true),
        ..CodeAction::default()
    }
}

/// An edit that appends `line` at the end of the current text, on a line
/// of its own.
fn append(a: &Analysis, line: &str) -> TextEdit {
    let text = &a.current.text;
    let end = a.positions().position(text.len());
    let sep = if text.is_empty() || text.ends_with('\n') {
        ""
    } else {
        "\n"
    };
    TextEdit::new(Range::new(end, end), format!("{sep}{line}\n"))
}

fn discard(a: &Analysis, view: &View, d: &Diagnostic) -> Vec<CodeAction> {
    let s = view.solution();
    let (Some(assembly), Some(contacts)) = (&s.assembly, &s.contacts) else {
        return Vec::new();
    };
    let Some(step) = assembly
        .steps
        .iter()
        .find(|st| st.step.span == d.span && st.insertion.is_none())
    else {
        return Vec::new();
    };
    let model = &s.model;
    let mut out = Vec::new();
    for &ci in &step.contacts {
        let c = &contacts[ci];
        let (moving, other) = if step.step.moving.contains(&c.a) {
            (c.a, c.b)
        } else {
            (c.b, c.a)
        };
        // The diagnostic names the conflict's contacts as the assembly
        // stage writes them, moving plate first.
        let pair = format!(
            "({}, {})",
            model.plates[moving].name, model.plates[other].name
        );
        if !d.label.contains(&pair) {
            continue;
        }
        let preferred = d
            .notes
            .iter()
            .any(|n| n.starts_with(&format!("discarding contact {pair} makes")));
        let statement = format!(
            "contact({}, {}): none;",
            plate_ref_text(model, moving),
            plate_ref_text(model, other)
        );
        // A pair with a `contact` statement already: replace it, since a
        // second statement for the pair would be an error (P0218).
        let edit = match contact_decl(model, moving, other) {
            Some(k) => match a.range_of(view, model.contacts[k].span) {
                Some(range) => TextEdit::new(range, statement),
                None => continue,
            },
            None => append(a, &statement),
        };
        out.push(fix(
            a,
            view,
            format!("Discard contact {pair}"),
            edit,
            &[d],
            preferred,
        ));
    }
    out
}

fn add_missing(a: &Analysis, view: &View) -> Option<CodeAction> {
    let s = view.solution();
    let model = &s.model;
    let missing: Vec<(&Diagnostic, usize)> = s
        .diagnostics
        .iter()
        .filter(|d| d.code == code::PLATE_NOT_IN_SEQUENCE)
        .filter_map(|d| {
            let p = model.plates.iter().position(|p| {
                p.alias_span.unwrap_or(p.span) == d.span
                    && d.message == format!("plate `{}` is not in the sequence", p.name)
            })?;
            Some((d, p))
        })
        .collect();
    if missing.is_empty() {
        return None;
    }
    let items = s.file.statements.iter().find_map(|st| match st {
        Statement::Sequence { items, .. } => Some(items),
        _ => None,
    })?;
    let text = view.text();
    let close = items.span.end.checked_sub(1)?;
    let after_last = items
        .items
        .last()
        .map_or(items.span.start + 1, |i| i.span().end);
    let between = text.get(after_last..close)?;
    let names: Vec<String> = missing
        .iter()
        .map(|(_, p)| plate_ref_text(model, *p))
        .collect();
    let insert = if items.items.is_empty() {
        names.join(", ")
    } else if between.contains(',') {
        format!(" {}", names.join(", "))
    } else {
        format!(", {}", names.join(", "))
    };
    let at = a.range_of(view, Span::new(close, close))?;
    let title = match names.as_slice() {
        [one] => format!("Add `{one}` to the sequence"),
        _ => "Add the missing plates to the sequence".to_string(),
    };
    let ds: Vec<&Diagnostic> = missing.iter().map(|(d, _)| *d).collect();
    Some(fix(a, view, title, TextEdit::new(at, insert), &ds, true))
}
