//! `model.json` (INTERFACE.md): the solved model, deterministic.

use crate::model::Model;
use crate::output::json::{self, Json, xyz};

/// The format tag of `model.json`.
pub const FORMAT: &str = "platesd-model";
/// The version of `model.json`'s layout.
pub const VERSION: i64 = 1;

fn points(ps: &[crate::geometry::Point3]) -> Json {
    Json::Array(ps.iter().map(|p| xyz(p.x, p.y, p.z)).collect())
}

/// The document for `model`, whose source file is called `source` (a file
/// name, never an absolute path, so that the output is the same anywhere).
/// Plates without a valid geometry are never written: `build` writes only
/// from error-free models.
pub fn model_json(model: &Model, source: &str) -> String {
    let plates = model
        .plates
        .iter()
        .filter_map(|p| {
            let g = p.geometry.as_ref()?;
            Some(Json::Object(vec![
                ("name", Json::String(p.name.clone())),
                ("thickness", Json::Number(g.thickness)),
                ("normal", xyz(g.normal.x, g.normal.y, g.normal.z)),
                ("top", points(&g.top)),
                ("bottom", points(&g.bottom)),
                ("holes", Json::Int(g.holes.len() as i64)),
                ("area", Json::Number(g.area)),
            ]))
        })
        .collect();
    let doc = Json::Object(vec![
        ("format", Json::String(FORMAT.into())),
        ("version", Json::Int(VERSION)),
        ("source", Json::String(source.into())),
        ("units", Json::String("mm".into())),
        ("plates", Json::Array(plates)),
    ]);
    json::to_string(&doc)
}
