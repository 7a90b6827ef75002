//! TEMPORARY interface stub, replaced by the real plate module.
use crate::diagnostics::Code;
use crate::geometry::{Frame, Plane, Point3, Vector3};
#[derive(Clone, Debug, PartialEq)]
pub struct Loops { pub top: Vec<Point3>, pub bottom: Vec<Point3>, pub holes: Vec<HoleLoops> }
#[derive(Clone, Debug, PartialEq)]
pub struct HoleLoops { pub top: Vec<Point3>, pub bottom: Vec<Point3> }
#[derive(Clone, Debug, PartialEq)]
pub struct PlateError { pub code: Code, pub message: String }
pub struct GeometryTolerance { pub planarity: f64, pub angle: f64 }
#[derive(Clone, Debug, PartialEq)]
pub struct PlateGeometry { pub top: Vec<Point3>, pub bottom: Vec<Point3>, pub holes: Vec<HoleLoops>, pub top_plane: Plane, pub bottom_plane: Plane, pub normal: Vector3, pub thickness: f64, pub area: f64, pub centroid: Point3, pub frame: Frame }
impl PlateGeometry { pub fn new(_name: &str, _loops: Loops, _tol: &GeometryTolerance) -> Result<PlateGeometry, PlateError> { todo!() } }
pub fn extrude(_outline: &[Point3], _thickness: f64, _holes: &[Vec<Point3>]) -> Result<Loops, PlateError> { todo!() }
pub fn loft(top: Vec<Point3>, bottom: Vec<Point3>) -> Loops { Loops { top, bottom, holes: vec![] } }
