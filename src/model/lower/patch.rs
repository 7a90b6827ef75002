//! One `contact` statement lowered alone, for an editor's edit within it
//! (the engine's `relower.rs`): what [`super::lower_with`] makes of that
//! statement, when nothing else in the file depends on it.

use super::{Lowering, contact_joint_span};
use crate::diagnostics::Span;
use crate::model::geometry::FromBytes;
use crate::model::source_map::SourceMap;
use crate::model::units::{LengthUnit, Units};
use crate::model::{ContactAction, GeometryBytes};
use crate::syntax::ast::{self, Statement};

/// Statement `k` of `file`, a `contact` statement, lowered in a model whose
/// length unit is `units`: its joint and insertion constraint, the span of
/// the statement and of its joint. `None` when full lowering could give
/// anything else for it: not a `contact` statement, an error or warning in
/// it (the full lowering words those), or a `units` statement after it
/// (which checks whether the statements before it write numbers).
pub fn contact_statement(
    file: &ast::File,
    k: usize,
    units: LengthUnit,
) -> Option<(ContactAction, Span, Span)> {
    let Statement::Contact { spec, span, .. } = file.statements.get(k)? else {
        return None;
    };
    let units_after = file.statements[k + 1..]
        .iter()
        .any(|s| matches!(s, Statement::Units { .. }));
    if units_after {
        return None;
    }
    let bytes = GeometryBytes::new();
    let mut geometry = FromBytes(&bytes);
    let mut lw = Lowering {
        units: Units { length: units },
        diagnostics: Vec::new(),
        map: SourceMap::default(),
        geometry: &mut geometry,
    };
    let action = lw.contact_action(spec)?;
    lw.diagnostics
        .is_empty()
        .then(|| (action, *span, contact_joint_span(spec)))
}
