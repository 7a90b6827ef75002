//! Placeholder, replaced by the joint's construction.

use super::{JointContext, JointError, JointGeometry};
use crate::diagnostics::code;

pub fn generate(_ctx: &JointContext) -> Result<JointGeometry, JointError> {
    Err(JointError::new(code::DEGENERATE_JOINT, "not built yet"))
}
