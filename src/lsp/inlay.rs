//! `textDocument/inlayHint`: after each sequence or module item that is an
//! assembly step, the step's insertion vector and margin, as
//! ` ↓(0.00, 0.00, -1.00) 90°`.

use tower_lsp_server::ls_types::{InlayHint, InlayHintLabel, InlayHintTooltip, Range};

use crate::geometry::Vector3;
use crate::lsp::analysis::Analysis;
use crate::lsp::describe::{degrees, step_summary, vector};

/// An arrow for the vector's dominant axis, to read the direction at a
/// glance: ↓ ↑ along z, → ← along x, ↗ ↙ along y (into and out of a plan).
pub fn arrow(v: &Vector3) -> char {
    let (x, y, z) = (v.x.abs(), v.y.abs(), v.z.abs());
    if z >= x && z >= y {
        if v.z < 0.0 { '↓' } else { '↑' }
    } else if x >= y {
        if v.x < 0.0 { '←' } else { '→' }
    } else if v.y < 0.0 {
        '↙'
    } else {
        '↗'
    }
}

/// The hints inside `range` of the current text, from the latest solve
/// (the server asks for one of the current text): never the last good
/// model's, whose vectors would not be those of the text shown.
pub fn inlay_hints(a: &Analysis, range: Range) -> Vec<InlayHint> {
    let view = &a.latest;
    let Some(assembly) = &view.solution().assembly else {
        return Vec::new();
    };
    let wanted = a.positions().span(range);
    let mut hints = plan_hints(a, wanted);
    hints.extend(assembly.steps.iter().filter_map(|st| {
        let insertion = st.insertion.as_ref()?;
        let at = view.rebase.to_new(st.step.span)?;
        if at.end < wanted.start || at.end > wanted.end {
            return None;
        }
        Some(InlayHint {
            position: a.positions().position(at.end),
            label: InlayHintLabel::String(format!(
                " {}{} {}",
                arrow(&insertion.vector),
                vector(&insertion.vector),
                degrees(insertion.margin)
            )),
            kind: None,
            text_edits: None,
            tooltip: Some(InlayHintTooltip::String(step_summary(st))),
            padding_left: None,
            padding_right: None,
            data: None,
        })
    }));
    hints
}

/// After each `auto`, the order the planner found: ` [a, b, c, …]`.
fn plan_hints(a: &Analysis, wanted: crate::diagnostics::Span) -> Vec<InlayHint> {
    const SHOWN: usize = 8;
    let view = &a.model;
    let s = view.solution();
    let Some(assembly) = &s.assembly else {
        return Vec::new();
    };
    let sequence = crate::assembly::plan::apply(&s.model.sequence, &assembly.plans);
    assembly
        .plans
        .iter()
        .filter_map(|plan| {
            let at = view.rebase.to_new(plan.span)?;
            if at.end < wanted.start || at.end > wanted.end {
                return None;
            }
            let names = crate::lsp::actions::planned_items(&s.model, &sequence, plan.module);
            let mut shown: Vec<String> = names.iter().take(SHOWN).cloned().collect();
            if names.len() > SHOWN {
                shown.push(format!("… ({} in all)", names.len()));
            }
            Some(InlayHint {
                position: a.positions().position(at.end),
                label: InlayHintLabel::String(format!(" [{}]", shown.join(", "))),
                kind: None,
                text_edits: None,
                tooltip: Some(InlayHintTooltip::String(format!(
                    "the assembly order `auto` found ({} discarded contacts)",
                    plan.discarded.len()
                ))),
                padding_left: None,
                padding_right: None,
                data: None,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrows_follow_the_dominant_axis() {
        assert_eq!(arrow(&Vector3::new(0.0, 0.0, -1.0)), '↓');
        assert_eq!(arrow(&Vector3::new(0.1, 0.0, 0.9)), '↑');
        assert_eq!(arrow(&Vector3::new(-1.0, 0.2, 0.0)), '←');
        assert_eq!(arrow(&Vector3::new(0.0, 1.0, 0.0)), '↗');
    }
}
