//! The model: plates and the structures built from them (paper, section 2.1:
//! a plate's attributes are computed once, when it is instantiated).

pub(crate) mod measure;
pub mod plate;
