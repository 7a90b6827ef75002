//! Fanuc: `%`, `O####` … `%`, `T1 M6` and `G43 H1` (3 axes) or
//! `G43.4 H1` (tool-centre-point control, 5 axes).

use super::Dialect;

pub(super) const DIALECT: Dialect = Dialect {
    start: |number| vec!["%".into(), format!("O{:04}", number % 10000)],
    tool: |axes| {
        vec![
            "T1 M6".into(),
            if axes == 5 { "G43.4 H1" } else { "G43 H1" }.into(),
        ]
    },
    end: || vec!["G49".into(), "M30".into(), "%".into()],
    five_axis_mode: "tool-centre-point control G43.4 H1",
};
