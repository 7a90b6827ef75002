//! Lowering in proportion to the edit: when the parse stage re-parsed one
//! `contact` statement (`reparse.rs`) whose two plate references are
//! written as before, that statement alone is lowered
//! ([`crate::model::contact_statement`]) and put in place of its
//! declaration in the last model, and its spans in the last source map,
//! whose other spans (and the last lowering's diagnostics) are moved to the
//! new text.
//!
//! It gives what lowering the whole tree gives, or nothing, and the stage
//! lowers the whole tree: the plates, names, imports and defaults are
//! those of the last lowering (no other statement changed, the geometry
//! files read the same), the statement named the same plates (so resolves
//! to the same pair and the same duplicates), and it is declined whenever
//! the statement did not lower to a declaration before, lowers with a
//! diagnostic now, is named by a diagnostic of the last lowering (a later
//! duplicate's "first given here"), or a span cannot be moved.

use std::sync::Arc;
use std::time::Instant;

use super::Counters;
use super::spans::Mover;
use super::stages::{Lowered, Previous, Prior, Read, Reuse};
use crate::diagnostics::{Diagnostic, Span};
use crate::model::source_map::{ArgOwner, ContactSpans};
use crate::model::{self, PlateId};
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
    let units = previous.peek_model()?.units;
    let lowered = model::contact_statement(&parsed.file, splice.index, units)?;
    // The map is taken first, the model once the map has moved: a decline
    // before that leaves the previous model to the joints' diff.
    let mut map = previous.source_map()?;
    let i = map
        .contacts
        .iter()
        .position(|c| c.statement == splice.old)?;
    // What the map holds of the old statement lies in the edit: out of the
    // move, and replaced by the new statement's below. The plate
    // references' entries of the name index stay: the statement names the
    // same plates, written the same (a reference the edit touched fails
    // the move, and the whole tree is lowered).
    let old = splice.old;
    let inside = |s: Span| old.start <= s.start && s.end <= old.end;
    map.contacts[i] = ContactSpans::default();
    map.joint_args
        .retain(|(owner, _), _| *owner != ArgOwner::Contact(i));
    map.args.retain(|arg| !inside(arg.span));
    let mut diagnostics = prior.lowered.clone();
    let mut mover = Mover::new(&splice.shift);
    mover.source_map(&mut map);
    mover.diagnostics(&mut diagnostics);
    if !mover.ok {
        return None;
    }
    let model::LoweredContact {
        action,
        spans,
        args,
        index,
    } = lowered;
    let mut model = previous.model()?;
    let (a, b) = model.contacts.get(i).map(|d| (d.a, d.b))?;
    map.contacts[i] = spans;
    map.joint_args.extend(
        args.into_iter()
            .map(|(name, span)| ((ArgOwner::Contact(i), name), span)),
    );
    let at = map
        .args
        .partition_point(|arg| (arg.span.start, arg.span.end) < (spans.statement.start, 0));
    map.args.splice(at..at, index);
    Arc::make_mut(&mut model).contacts[i].action = action;
    counters.lower_runs += 1;
    counters.statement_lowerings += 1;
    timings
        .stages
        .push(("model", start.elapsed().as_secs_f64() * 1000.0));
    Some((
        Lowered {
            model,
            source_map: map,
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
