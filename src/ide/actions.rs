//! `textDocument/codeAction`: quick fixes for the diagnostics under the
//! cursor, from the latest solve (the one whose diagnostics the editor shows).
//!
//! - every diagnostic with a "did you mean `X`?" note on a misspelt name
//!   (`P0201`, `P0209`, `P0210`, `P0216`, …): "Change to `X`";
//! - `P0301` (infeasible step): "discard contact (A, B)" for each contact of
//!   the minimal conflict, as `contact(A, B): none;` at the end of the file
//!   (or in place of the pair's existing `contact` statement), and, for each
//!   written insertion constraint the notes say is in the way, "Use the
//!   default insertion of contact (A, B)", which drops the constraint and
//!   keeps the joint;
//! - `P0206` (plate missing from the sequence): add every missing plate at
//!   the end of the sequence;
//! - `P0213` (missing argument): add `NAME: ` for each missing argument, at
//!   the end of the call's arguments;
//! - `P0305` (`auto` discarded contacts): write them as
//!   `contact(A, B): none;`;
//! - on an `auto`: write the planned order out as an explicit list.
//!
//! Of the fixes of one diagnostic, only the single best is preferred (the
//! one an editor applies on "fix all" or a single key): the least change
//! that works, i.e. a relaxed constraint before a discarded contact, and of
//! those the one with the largest margin. A new family of fixes is one
//! function from a diagnostic to [`Fix`]es, called from [`code_actions`].

use crate::assembly::plan;
use crate::diagnostics::{Diagnostic, Span, code};
use crate::ide::resolve::{contact_decl, is_identifier, plate_ref_text};
use crate::ide::{Analysis, Edit, View};
use crate::model::{ElementKind, Locus, Model, Sequence, SourceMap};
use crate::syntax::ast::{Call, ContactSpec, JointSpec, Statement};

/// A candidate fix of one diagnostic, before the best one is chosen.
struct Fix {
    title: String,
    edit: Edit,
    /// How good a fix it is: the largest wins the preference; `None` for a
    /// fix that is never preferred.
    rank: Option<(u8, f64)>,
}

/// What an action is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionKind {
    /// A fix of diagnostics.
    QuickFix,
    /// A rewrite that keeps the meaning (the planned order written out).
    Rewrite,
}

/// One code action: edits of the current text.
#[derive(Clone, Debug)]
pub struct Action<'a> {
    /// What the editor offers.
    pub title: String,
    /// What it is.
    pub kind: ActionKind,
    /// The diagnostics of the latest solve it fixes (spans of that
    /// solve's text, as the editor was sent them).
    pub diagnostics: Vec<&'a Diagnostic>,
    /// Its edits, in order.
    pub edits: Vec<Edit>,
    /// Whether it is the one to apply on "fix all" or a single key.
    pub preferred: bool,
}

/// The quick fixes for the diagnostics that touch `wanted` (a span of the
/// current text), then the rewrites of the `auto`s it touches.
pub fn code_actions<'a>(a: &Analysis<'a>, wanted: Span) -> Vec<Action<'a>> {
    let view = &a.latest;
    let touches = |d: &Diagnostic| {
        view.rebase
            .to_new(d.span)
            .is_some_and(|s| s.start <= wanted.end && wanted.start <= s.end)
    };
    let mut out = Vec::new();
    let diagnostics = &view.solution().diagnostics;
    for d in diagnostics.iter().filter(|d| touches(d)) {
        let mut fixes = did_you_mean(view, d);
        if d.code == code::INFEASIBLE_STEP {
            fixes.extend(default_insertion(view, d));
            fixes.extend(discard(a, view, d));
        }
        if d.code == code::MISSING_ARGUMENT {
            fixes.extend(missing_arguments(view, d));
        }
        let best = fixes
            .iter()
            .enumerate()
            .filter_map(|(i, f)| Some((i, f.rank?)))
            .max_by(|(_, x), (_, y)| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)))
            .map(|(i, _)| i);
        for (i, f) in fixes.into_iter().enumerate() {
            out.push(fix(f.title, f.edit, &[d], best == Some(i)));
        }
    }
    if diagnostics
        .iter()
        .any(|d| d.code == code::PLATE_NOT_IN_SEQUENCE && touches(d))
    {
        out.extend(add_missing(view));
    }
    out.extend(plan_actions(a, view, wanted));
    out
}

/// "did you mean `X`?" on a diagnostic whose span is the misspelt name:
/// the name replaced by `X`. A suggestion that is not a plain name
/// (`box.lid` for an id) is left to the user.
fn did_you_mean(view: &View, d: &Diagnostic) -> Vec<Fix> {
    let written = view.text().get(d.span.start..d.span.end).unwrap_or("");
    let word = |s: &str| {
        !s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    if !word(written) {
        return Vec::new();
    }
    d.notes
        .iter()
        .filter_map(|n| n.strip_prefix("did you mean `")?.strip_suffix("`?"))
        .filter(|s| word(s) && *s != written)
        .filter_map(|s| {
            Some(Fix {
                title: format!("Change to `{s}`"),
                edit: Edit::new(view.to_current(d.span)?, s.to_string()),
                rank: Some((1, 0.0)),
            })
        })
        .collect()
}

/// The margin a note of the assembly stage promises, in degrees:
/// `… makes the step feasible (margin 12.5°)`.
fn margin_of(note: &str) -> Option<f64> {
    let tail = note.rsplit_once("(margin ")?.1;
    tail.strip_suffix("°)")?.parse().ok()
}

/// P0301's note "replacing the insertion constraint of contact (A, B) by
/// its default makes the step feasible": the contact statement without its
/// `insertion …`, its joint kept.
fn default_insertion(view: &View, d: &Diagnostic) -> Vec<Fix> {
    let s = view.solution();
    let mut out = Vec::new();
    for note in &d.notes {
        let Some(rest) = note.strip_prefix("replacing the insertion constraint of contact ") else {
            continue;
        };
        let Some((pair, _)) = rest.split_once(" by its default") else {
            continue;
        };
        let Some((pa, pb)) = pair
            .strip_prefix('(')
            .and_then(|p| p.strip_suffix(')'))
            .and_then(|p| p.split_once(", "))
        else {
            continue;
        };
        let (Some(x), Some(y)) = (s.model.plate_by_name(pa), s.model.plate_by_name(pb)) else {
            continue;
        };
        let Some(k) = contact_decl(&s.model, x, y) else {
            continue;
        };
        let span = s.source_map.contacts[k].statement;
        let Some((joint_end, insertion)) = s.file.statements.iter().find_map(|st| match st {
            Statement::Contact {
                spec:
                    ContactSpec::Joint {
                        joint,
                        insertion: Some(c),
                    },
                span: sp,
                ..
            } if *sp == span => Some((
                match joint {
                    JointSpec::Default(j) => j.end,
                    JointSpec::Joint(j) => j.span.end,
                },
                c.span,
            )),
            _ => None,
        }) else {
            continue;
        };
        let Some(range) = view.to_current(Span::new(joint_end, insertion.end)) else {
            continue;
        };
        out.push(Fix {
            title: format!("Use the default insertion of contact {pair}, keeping its joint"),
            edit: Edit::new(range, String::new()),
            rank: margin_of(note).map(|m| (3, m)),
        });
    }
    out
}

/// P0213: the missing arguments' keys, at the end of the call's arguments,
/// for the user to give their values.
fn missing_arguments(view: &View, d: &Diagnostic) -> Vec<Fix> {
    let s = view.solution();
    let Some(call) = calls(&s.file.statements).find(|c| c.name.span == d.span) else {
        return Vec::new();
    };
    let Some(args) = &call.args else {
        return Vec::new();
    };
    // The label lists them: "missing `a`" or "missing `a` and `b`".
    let names: Vec<&str> = d
        .label
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|n| is_identifier(n))
        .collect();
    if names.is_empty() {
        return Vec::new();
    }
    let Some(at) = args.span.end.checked_sub(1) else {
        return Vec::new();
    };
    let empty = args.named.is_empty() && args.positional.is_empty();
    let keys: Vec<String> = names.iter().map(|n| format!("{n}: ")).collect();
    let insert = if empty {
        keys.join(", ")
    } else {
        format!(", {}", keys.join(", "))
    };
    let Some(range) = view.to_current(Span::new(at, at)) else {
        return Vec::new();
    };
    vec![Fix {
        title: match names.as_slice() {
            [one] => format!("Add the argument `{one}`"),
            _ => format!("Add the arguments {}", keys.join(", ").trim_end()),
        },
        edit: Edit::new(range, insert),
        // The value is still to be written: a scaffold, never applied
        // unasked.
        rank: None,
    }]
}

/// Every call of the file: plates' shapes, joints, constraints.
fn calls(statements: &[Statement]) -> impl Iterator<Item = &Call> {
    statements.iter().flat_map(|st| {
        let mut out: Vec<&Call> = Vec::new();
        match st {
            Statement::Plate {
                value: crate::syntax::ast::PlateExpr::Call(c),
                ..
            } => out.push(c),
            Statement::Joints { entries, .. } => out.extend(entries.iter().map(|e| &e.joint)),
            Statement::Contact {
                spec: ContactSpec::Joint { joint, insertion },
                ..
            } => {
                if let JointSpec::Joint(c) = joint {
                    out.push(c);
                }
                out.extend(insertion.iter());
            }
            _ => {}
        }
        out
    })
}

fn fix<'a>(
    title: String,
    edit: Edit,
    diagnostics: &[&'a Diagnostic],
    preferred: bool,
) -> Action<'a> {
    Action {
        title,
        kind: ActionKind::QuickFix,
        diagnostics: diagnostics.to_vec(),
        edits: vec![edit],
        preferred,
    }
}

/// An edit that appends `line` at the end of the current text, on a line
/// of its own.
fn append(a: &Analysis, line: &str) -> Edit {
    let text = a.current;
    let end = text.len();
    let sep = if text.is_empty() || text.ends_with('\n') {
        ""
    } else {
        "\n"
    };
    Edit::new(Span::new(end, end), format!("{sep}{line}\n"))
}

fn discard(a: &Analysis, view: &View, d: &Diagnostic) -> Vec<Fix> {
    let s = view.solution();
    let (Some(assembly), Some(contacts)) = (&s.assembly, &s.contacts) else {
        return Vec::new();
    };
    let Some(step) = assembly.steps.iter().find(|st| {
        let written = Locus::Element(st.step.module, st.step.written);
        s.source_map.span(written) == d.span && st.insertion.is_none()
    }) else {
        return Vec::new();
    };
    let model = &s.model;
    let map = &s.source_map;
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
        let margin = d
            .notes
            .iter()
            .filter(|n| n.starts_with(&format!("discarding contact {pair} makes")))
            .find_map(|n| margin_of(n));
        let statement = format!(
            "contact({}, {}): none;",
            plate_ref_text(model, map, moving),
            plate_ref_text(model, map, other)
        );
        // A pair with a `contact` statement already: replace it, since a
        // second statement for the pair would be an error (P0218).
        let edit = match contact_decl(model, moving, other) {
            Some(k) => match view.to_current(s.source_map.contacts[k].statement) {
                Some(range) => Edit::new(range, statement),
                None => continue,
            },
            None => append(a, &statement),
        };
        out.push(Fix {
            title: format!("Discard contact {pair}"),
            edit,
            rank: margin.map(|m| (2, m)),
        });
    }
    out
}

fn add_missing<'a>(view: &View<'a>) -> Option<Action<'a>> {
    let s = view.solution();
    let model = &s.model;
    let map = &s.source_map;
    let missing: Vec<(&Diagnostic, usize)> = s
        .diagnostics
        .iter()
        .filter(|d| d.code == code::PLATE_NOT_IN_SEQUENCE)
        .filter_map(|d| {
            let p = model
                .plates
                .iter()
                .zip(&s.source_map.plates)
                .position(|(p, w)| {
                    w.alias.unwrap_or(w.decl) == d.span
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
        .map(|(_, p)| plate_ref_text(model, map, *p))
        .collect();
    let insert = if items.items.is_empty() {
        names.join(", ")
    } else if between.contains(',') {
        format!(" {}", names.join(", "))
    } else {
        format!(", {}", names.join(", "))
    };
    let at = view.to_current(Span::new(close, close))?;
    let title = match names.as_slice() {
        [one] => format!("Add `{one}` to the sequence"),
        _ => "Add the missing plates to the sequence".to_string(),
    };
    let ds: Vec<&Diagnostic> = missing.iter().map(|(d, _)| *d).collect();
    Some(fix(title, Edit::new(at, insert), &ds, true))
}

/// How each element of `module` is written in a list, in its order in
/// `sequence`: a plate by its reference, a named module by its name, a
/// bracket as its own list.
pub fn planned_items(
    model: &Model,
    map: &SourceMap,
    sequence: &Sequence,
    module: usize,
) -> Vec<String> {
    fn item(
        model: &Model,
        map: &SourceMap,
        sequence: &Sequence,
        kind: ElementKind,
        depth: usize,
    ) -> String {
        match kind {
            ElementKind::Plate(p) => plate_ref_text(model, map, p),
            ElementKind::Module(m) => match &sequence.modules[m].name {
                Some(name) => name.clone(),
                // Depth bounds the walk even if a cycle slipped through.
                None if depth < sequence.modules.len() => format!(
                    "[{}]",
                    sequence.modules[m]
                        .elements
                        .iter()
                        .map(|e| item(model, map, sequence, e.kind, depth + 1))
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
        .map(|e| item(model, map, sequence, e.kind, 0))
        .collect()
}

/// For each `auto` under the cursor: write its order out as a list; and
/// for its P0305 warning, write the discarded contacts as `none`.
fn plan_actions<'a>(a: &Analysis, view: &View<'a>, wanted: Span) -> Vec<Action<'a>> {
    let s = view.solution();
    let (Some(assembly), Some(contacts)) = (&s.assembly, &s.contacts) else {
        return Vec::new();
    };
    let model = &s.model;
    let map = &s.source_map;
    let sequence = plan::apply(&model.sequence, &assembly.plans);
    let mut out = Vec::new();
    for p in &assembly.plans {
        let p_span = s.source_map.span(Locus::Auto(p.module));
        let Some(at) = view.rebase.to_new(p_span) else {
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
            } if *x == p_span => Some(items.as_ref().map_or(x.end, |l| l.span.end)),
            Statement::Module {
                auto: Some(x),
                items,
                ..
            } if *x == p_span => Some(items.span.end),
            _ => None,
        });
        let Some(end) = list_end else { continue };
        let list = format!(
            "[{}]",
            planned_items(model, map, &sequence, p.module).join(", ")
        );
        if let Some(range) = view.to_current(Span::new(p_span.start, end)) {
            let mut action = fix(
                "Write the planned order out".to_string(),
                Edit::new(range, list),
                &[],
                false,
            );
            action.kind = ActionKind::Rewrite;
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
                plate_ref_text(model, map, x),
                plate_ref_text(model, map, y)
            );
            match contact_decl(model, x, y)
                .and_then(|k| view.to_current(s.source_map.contacts[k].statement))
            {
                Some(range) => edits.push(Edit::new(range, statement)),
                None => appended.push(statement),
            }
        }
        if !appended.is_empty() {
            edits.push(append(a, &appended.join("\n")));
        }
        let warning: Vec<&Diagnostic> = s
            .diagnostics
            .iter()
            .filter(|d| d.code == code::PLAN_DISCARDED && d.span == p_span)
            .collect();
        let mut action = fix(
            format!(
                "Write the {} discarded contacts as `none`",
                p.discarded.len()
            ),
            edits.remove(0),
            &warning,
            true,
        );
        action.edits.extend(edits);
        out.push(action);
    }
    out
}
