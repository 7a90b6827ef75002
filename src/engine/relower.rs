//! Lowering in proportion to the edit: when the parse stage re-parsed one
//! `contact` statement (`reparse.rs`) whose two plate references are
//! written as before, that statement alone is lowered
//! ([`crate::model::contact_statement`]) and put in place of its
//! declaration in the last model, whose other spans (and the last
//! lowering's diagnostics) are moved to the new text.
//!
//! It gives what lowering the whole tree gives, or nothing, and the stage
//! lowers the whole tree: the plates, names, imports and defaults are
//! those of the last lowering (no other statement changed, the geometry
//! files read the same), the statement named the same plates (so resolves
//! to the same pair and the same duplicates), and it is declined whenever
//! the statement did not lower to a declaration before, lowers with a
//! diagnostic now, is named by a diagnostic of the last lowering (a later
//! duplicate's "first given here"), or a span cannot be moved.

use std::time::Instant;

use super::Counters;
use super::spans::Mover;
use super::stages::{Lowered, Previous, Prior, Read, Reuse};
use crate::diagnostics::{Diagnostic, Span};
use crate::model::{self, ContactAction, ContactDecl, PlateId};
use crate::solve::{Parsed, Timings};

/// The lowered model after an edit within one `contact` statement, with
/// the statement's pair of plates; `None` to lower the whole tree.
pub(super) fn contact_statement(
    prior: Option<&Prior>,
    previous: &mut Previous,
    (parsed, read, reuse): (&Parsed, &Read, Reuse),
    counters: &mut Counters,
    timings: &mut Timings,
) -> Option<(Lowered, (PlateId, PlateId))> {
    let start = Instant::now();
    let (Reuse::Spliced(splice), Some(prior)) = (reuse, prior) else {
        return None;
    };
    if !splice.same_plates || prior.files != read.order || !parsed.diagnostics.is_empty() {
        return None;
    }
    let named = |d: &Diagnostic| {
        overlaps(d.span, splice.old) || d.related.iter().any(|r| overlaps(r.span, splice.old))
    };
    if prior.lowered.iter().any(named) {
        return None;
    }
    let before = previous.peek_model()?;
    let i = before.contacts.iter().position(|d| d.span == splice.old)?;
    let (action, span, joint_span) =
        model::contact_statement(&parsed.file, splice.index, before.units)?;
    let (mut model, map) = previous.model().zip(previous.source_map())?;
    let (a, b) = (model.contacts[i].a, model.contacts[i].b);
    // The old declaration's spans lie in the edit: out of the move.
    model.contacts[i] = ContactDecl {
        a,
        b,
        action: ContactAction::Discard,
        span: Span::default(),
        joint_span: Span::default(),
    };
    let mut diagnostics = prior.lowered.clone();
    let mut mover = Mover::new(&splice.shift);
    mover.model(&mut model);
    mover.diagnostics(&mut diagnostics);
    // Of the source map, what lowering adds to the model's (the rest is
    // made from the model below).
    let model::SourceMap {
        mut machine,
        mut machine_args,
        mut robot,
        mut robot_modules,
        ..
    } = map;
    for s in machine
        .iter_mut()
        .chain(robot.iter_mut())
        .chain(machine_args.values_mut())
        .chain(robot_modules.iter_mut())
    {
        mover.span(s);
    }
    if !mover.ok {
        return None;
    }
    model.contacts[i] = ContactDecl {
        a,
        b,
        action,
        span,
        joint_span,
    };
    let source_map = model::SourceMap {
        machine,
        machine_args,
        robot,
        robot_modules,
        ..model::SourceMap::of_model(&model)
    };
    counters.lower_runs += 1;
    counters.statement_lowerings += 1;
    timings
        .stages
        .push(("model", start.elapsed().as_secs_f64() * 1000.0));
    Some((
        Lowered {
            model,
            source_map,
            diagnostics,
            // The imports and plates are the last lowering's.
            used: None,
        },
        (a, b),
    ))
}

/// Whether `a` and `b` share a byte, or an empty `a` lies within `b`.
fn overlaps(a: Span, b: Span) -> bool {
    a.start < b.end && b.start < a.end
        || (a.start == a.end && b.start <= a.start && a.start <= b.end)
}
