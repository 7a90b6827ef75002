//! Geometry import: bytes of a geometry file to raw plates.
