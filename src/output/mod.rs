//! Artefacts: what `build` writes, as pure functions from the solved model to
//! bytes ([`model_json`]), and the one place that writes files ([`files`]).

pub mod files;
pub mod glb;
pub mod json;
pub mod manifest;
pub mod model_json;
pub mod publish;
pub mod report;
pub mod stl;

pub use files::{ArtefactWriter, WriteOutcome, sanitize_file_name};
pub use model_json::model_json;
