//! platesd: timber plate structures from a `.plates` text file to a solved
//! model and its fabrication artefacts, after Rogeau, Latteur & Weinand (2021).

pub mod diagnostics;
pub mod geometry;
pub mod import;
pub mod model;
pub mod syntax;
pub mod topology;
pub mod line_index;
pub mod solve;
pub mod output;
pub mod render;
pub mod driver;
