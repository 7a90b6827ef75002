//! One `contact` statement lowered alone, for an editor's edit within it
//! (the engine's `relower.rs`): what [`super::lower_with`] makes of that
//! statement, when nothing else in the file depends on it.

use super::{Lowering, arguments, contact_joint_span};
use crate::model::geometry::FromBytes;
use crate::model::params::ArgSpans;
use crate::model::source_map::{Argument, ContactSpans, SourceMap};
use crate::model::units::{LengthUnit, Units};
use crate::model::{ContactAction, GeometryBytes};
use crate::syntax::ast::{self, Statement};

/// What lowering makes of one `contact` statement: its joint and insertion
/// constraint, and what the source map holds of it.
#[derive(Debug)]
pub struct LoweredContact {
    pub action: ContactAction,
    /// The statement's, its joint's and its insertion's spans.
    pub spans: ContactSpans,
    /// The spans of the joint's arguments, by parameter.
    pub args: ArgSpans,
    /// The statement's entries of the argument index, in source order.
    pub index: Vec<Argument>,
}

/// Statement `k` of `file`, a `contact` statement, lowered in a model whose
/// length unit is `units`. `None` when full lowering could give anything
/// else for it: not a `contact` statement, an error or warning in it (the
/// full lowering words those), or a `units` statement after it (which
/// checks whether the statements before it write numbers).
pub fn contact_statement(file: &ast::File, k: usize, units: LengthUnit) -> Option<LoweredContact> {
    let statement = file.statements.get(k)?;
    let Statement::Contact { spec, span, .. } = statement else {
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
    let (action, args, insertion) = lw.contact_action(spec)?;
    lw.diagnostics.is_empty().then(|| LoweredContact {
        action,
        spans: ContactSpans {
            statement: *span,
            joint: contact_joint_span(spec),
            insertion,
        },
        args,
        index: arguments(std::slice::from_ref(statement)),
    })
}
