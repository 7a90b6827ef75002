//! TEMPORARY interface stub.
use crate::diagnostics::Code;
use crate::model::plate::{Loops, PlateError};
pub enum Format { Xml, Obj, Json }
impl Format { pub fn from_path(_p: &str) -> Option<Format> { None } }
pub struct RawPlate { pub id: Option<String>, pub line: Option<u32>, pub loops: Result<Loops, PlateError> }
pub struct ImportError { pub code: Code, pub message: String, pub line: Option<u32>, pub column: Option<u32> }
pub fn import(_f: Format, _b: &[u8], _s: f64) -> Result<Vec<RawPlate>, ImportError> { todo!() }
