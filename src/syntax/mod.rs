//! The `.plates` syntax: a pest grammar (`grammar/plates.pest`) and a typed
//! syntax tree with byte spans.

pub mod ast;
