//! `textDocument/codeAction`: quick fixes for the diagnostics under the
//! cursor, from the latest solve (the one whose diagnostics the editor shows).
//!
//! - `P0301` (infeasible step): "discard contact (A, B)" for each contact of
//!   the minimal conflict, as `contact(A, B): none;` at the end of the file
//!   (or in place of the pair's existing `contact` statement); the ones the
//!   diagnostic's notes say make the step feasible are preferred;
//! - `P0206` (plate missing from the sequence): add every missing plate at
//!   the end of the sequence;
//! - `P0305` (`auto` discarded contacts): write them as
//!   `contact(A, B): none;`;
//! - on an `auto`: write the planned order out as an explicit list.

use std::collections::HashMap;

use tower_lsp_server::ls_types::{
    CodeAction, CodeActionKind, CodeActionOrCommand, Range, TextEdit, WorkspaceEdit,
};

use crate::assembly::plan;
use crate::diagnostics::{Diagnostic, Span, code};
use crate::lsp::analysis::{Analysis, View};
use crate::lsp::diagnostics::to_lsp;
use crate::lsp::resolve::{contact_decl, plate_ref_text};
use crate::model::{ElementKind, Model, Sequence};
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
    out.extend(plan_actions(a, view, wanted));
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
        let (moving, other) = if assembly.moving(step).contains(&c.a) {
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
        Statement::Sequence { items, .. } => items.as_ref(),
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

/// How each element of `module` is written in a list, in its order in
/// `sequence`: a plate by its reference, a named module by its name, a
/// bracket as its own list.
pub fn planned_items(model: &Model, sequence: &Sequence, module: usize) -> Vec<String> {
    fn item(model: &Model, sequence: &Sequence, kind: ElementKind, depth: usize) -> String {
        match kind {
            ElementKind::Plate(p) => plate_ref_text(model, p),
            ElementKind::Module(m) => match &sequence.modules[m].name {
                Some(name) => name.clone(),
                // Depth bounds the walk even if a cycle slipped through.
                None if depth < sequence.modules.len() => format!(
                    "[{}]",
                    sequence.modules[m]
                        .elements
                        .iter()
                        .map(|e| item(model, sequence, e.kind, depth + 1))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                None => String::new(),
            },
        }
    }
    sequence.modules[module]
        .elements
        .iter()
        .map(|e| item(model, sequence, e.kind, 0))
        .collect()
}

/// For each `auto` under the cursor: write its order out as a list; and
/// for its P0305 warning, write the discarded contacts as `none`.
fn plan_actions(a: &Analysis, view: &View, wanted: Span) -> Vec<CodeAction> {
    let s = view.solution();
    let (Some(assembly), Some(contacts)) = (&s.assembly, &s.contacts) else {
        return Vec::new();
    };
    let model = &s.model;
    let sequence = plan::apply(&model.sequence, &assembly.plans);
    let mut out = Vec::new();
    for p in &assembly.plans {
        let Some(at) = view.rebase.to_new(p.span) else {
            continue;
        };
        if at.start > wanted.end || wanted.start > at.end {
            continue;
        }
        // `auto [items]`, or `auto` alone: replaced by the list.
        let list_end = s.file.statements.iter().find_map(|st| match st {
            Statement::Sequence {
                auto: Some(x),
                items,
                ..
            } if *x == p.span => Some(items.as_ref().map_or(x.end, |l| l.span.end)),
            Statement::Module {
                auto: Some(x),
                items,
                ..
            } if *x == p.span => Some(items.span.end),
            _ => None,
        });
        let Some(end) = list_end else { continue };
        let list = format!("[{}]", planned_items(model, &sequence, p.module).join(", "));
        if let Some(range) = a.range_of(view, Span::new(p.span.start, end)) {
            let mut action = fix(
                a,
                view,
                "Write the planned order out".to_string(),
                TextEdit::new(range, list),
                &[],
                false,
            );
            action.kind = Some(CodeActionKind::REFACTOR_REWRITE);
            out.push(action);
        }
        if p.discarded.is_empty() {
            continue;
        }
        let mut edits = Vec::new();
        let mut appended = Vec::new();
        for &c in &p.discarded {
            let (x, y) = (contacts[c].a, contacts[c].b);
            let statement = format!(
                "contact({}, {}): none;",
                plate_ref_text(model, x),
                plate_ref_text(model, y)
            );
            match contact_decl(model, x, y).and_then(|k| a.range_of(view, model.contacts[k].span)) {
                Some(range) => edits.push(TextEdit::new(range, statement)),
                None => appended.push(statement),
            }
        }
        if !appended.is_empty() {
            edits.push(append(a, &appended.join("\n")));
        }
        let warning: Vec<&Diagnostic> = s
            .diagnostics
            .iter()
            .filter(|d| d.code == code::PLAN_DISCARDED && d.span == p.span)
            .collect();
        let mut action = fix(
            a,
            view,
            format!(
                "Write the {} discarded contacts as `none`",
                p.discarded.len()
            ),
            edits.remove(0),
            &warning,
            true,
        );
        if let Some(changes) = action.edit.as_mut().and_then(|e| e.changes.as_mut())
            && let Some(list) = changes.get_mut(&a.uri)
        {
            list.extend(edits);
        }
        out.push(action);
    }
    out
}
