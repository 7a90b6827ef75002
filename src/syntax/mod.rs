//! The `.plates` syntax: a pest grammar (`grammar/plates.pest`) and a typed
//! syntax tree with byte spans.

pub mod ast;

// TEMPORARY stub until the parser lands.
use crate::diagnostics::Diagnostic;
/// The result of parsing.
pub struct Parsed { pub file: ast::File, pub diagnostics: Vec<Diagnostic> }
/// Parses a source text.
pub fn parse(_source: &str) -> Parsed { todo!() }
