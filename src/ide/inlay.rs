//! `textDocument/inlayHint`: after each sequence or module item that is an
//! assembly step, the step's insertion vector and margin, as
//! ` ↓(0.00, 0.00, -1.00) 90°`.

use crate::diagnostics::Span;
use crate::geometry::{Vector3, vector_text};
use crate::ide::Analysis;
use crate::ide::describe::{degrees, step_summary};
use crate::model::Locus;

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

/// A hint shown after a place of the current text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InlayHint {
    /// The place (a byte offset of the current text).
    pub offset: usize,
    /// What is shown.
    pub label: String,
    /// What a hover over it shows.
    pub tooltip: String,
}

/// The hints inside `wanted` of the current text, from the latest solve
/// (the server asks for one of the current text): never the last good
/// model's, whose vectors would not be those of the text shown.
pub fn inlay_hints(a: &Analysis, wanted: Span) -> Vec<InlayHint> {
    let view = &a.latest;
    let Some(assembly) = &view.solution().assembly else {
        return Vec::new();
    };
    let mut hints = plan_hints(a, wanted);
    hints.extend(assembly.steps.iter().filter_map(|st| {
        let insertion = st.insertion.as_ref()?;
        let written = Locus::Element(st.step.module, st.step.written);
        let at = view
            .rebase
            .to_new(view.solution().source_map.span(written))?;
        if at.end < wanted.start || at.end > wanted.end {
            return None;
        }
        Some(InlayHint {
            offset: at.end,
            label: format!(
                " {}{} {}",
                arrow(&insertion.vector),
                vector_text(&insertion.vector),
                degrees(insertion.margin)
            ),
            tooltip: step_summary(st),
        })
    }));
    hints
}

/// After each `auto`, the order the planner found: ` [a, b, c, …]`.
fn plan_hints(a: &Analysis, wanted: Span) -> Vec<InlayHint> {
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
            let at = view
                .rebase
                .to_new(s.source_map.span(Locus::Auto(plan.module)))?;
            if at.end < wanted.start || at.end > wanted.end {
                return None;
            }
            let names =
                crate::ide::actions::planned_items(&s.model, &s.source_map, &sequence, plan.module);
            let mut shown: Vec<String> = names.iter().take(SHOWN).cloned().collect();
            if names.len() > SHOWN {
                shown.push(format!("… ({} in all)", names.len()));
            }
            Some(InlayHint {
                offset: at.end,
                label: format!(" [{}]", shown.join(", ")),
                tooltip: format!(
                    "the assembly order `auto` found ({} discarded contacts)",
                    plan.discarded.len()
                ),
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
