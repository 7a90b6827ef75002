//! platesd: timber plate structures from a `.plates` text file to a solved
//! model and its fabrication artefacts, after Rogeau, Latteur & Weinand (2021).

// The crate's lints, each with its reason, are in Cargo.toml's `[lints]`.
#![forbid(unsafe_code)]

pub mod assembly;
pub mod console;
pub mod diagnostics;
pub mod driver;
pub mod engine;
pub mod fabrication;
pub mod format;
pub mod geometry;
pub mod ide;
pub mod import;
pub mod joints;
pub mod line_index;
pub mod lsp;
pub mod memo;
pub mod mesh;
pub mod model;
pub mod output;
pub mod par;
pub mod render;
pub mod robot;
pub mod solve;
pub mod syntax;
pub mod topology;
pub mod watch;

#[cfg(test)]
mod proptest_support;
