//! LinuxCNC: `%` … `%`, `T1 M6`; 5 axes through the machine's TCP
//! kinematics (switchable kinematics with tool-centre-point control).

use super::Dialect;

pub(super) const DIALECT: Dialect = Dialect {
    start: |_| vec!["%".into()],
    tool: |_| vec!["T1 M6".into()],
    end: || vec!["M30".into(), "%".into()],
    five_axis_mode: "TCP kinematics: tool-centre-point mode on",
};
