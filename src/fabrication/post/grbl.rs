//! Grbl: 3 axes, no program frame, no tool change, ends with `M2`.

use super::Dialect;

pub(super) const DIALECT: Dialect = Dialect {
    start: |_| Vec::new(),
    tool: |_| Vec::new(),
    end: || vec!["M2".into()],
    five_axis_mode: "",
};
