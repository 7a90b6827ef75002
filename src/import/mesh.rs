//! From the faces of an OBJ object back to a plate's matched loops.
//!
//! 1. Weld vertices at identical positions (exporters that write every face
//!    with its own vertices), drop faces that collapse.
//! 2. Closed and consistently oriented: every edge is used by exactly two
//!    faces, once in each direction (P0406); one connected solid.
//! 3. Merge adjacent faces that lie in one plane within the planarity
//!    tolerance, capped at 0.1 mm, into the plate's faces (triangulated
//!    exports).
//! 4. Top and bottom (section 3.1: the two largest faces, parallel): the
//!    largest face and the largest face parallel and opposite to it within
//!    the angle tolerance, or P0404 if there is none. Of the two, the top is
//!    the one whose outward normal has the larger z component (ties within
//!    1e-9: larger y, then larger x), so a horizontal plate's top is up.
//! 5. Their boundaries: one outline each plus inner boundaries (holes).
//! 6. Side edges: each top vertex joined by exactly one edge between two
//!    side faces to a bottom vertex, and conversely (P0405), consecutive top
//!    vertices to consecutive bottom vertices (paper, section 3.1 (3)).

use std::collections::{BTreeMap, HashMap, VecDeque};

use crate::diagnostics::code;
use crate::geometry::Point3;
use crate::model::measure::number;
use crate::model::plate::{GeometryTolerance, Loops, PlateError};

mod faces;
mod sides;

/// A face after welding: local vertex ids and the line it came from.
pub(super) struct Face {
    pub(super) v: Vec<usize>,
    pub(super) line: u32,
}

/// The solid being recovered.
pub(super) struct Solid<'a> {
    pub(super) label: &'a str,
    pub(super) pts: Vec<Point3>,
    /// 1-based index in the file of each welded vertex (its first copy).
    pub(super) file_index: Vec<usize>,
    pub(super) faces: Vec<Face>,
    /// Directed edge to the faces running along it.
    pub(super) edges: BTreeMap<(usize, usize), Vec<usize>>,
}

impl Solid<'_> {
    pub(super) fn vertex(&self, i: usize) -> String {
        let p = self.pts[i];
        format!(
            "vertex {} ({}, {}, {})",
            self.file_index[i],
            number(p.x),
            number(p.y),
            number(p.z)
        )
    }

    /// The face on the other side of the directed edge `a → b` of a face.
    pub(super) fn across(&self, a: usize, b: usize) -> usize {
        self.edges[&(b, a)][0]
    }

    pub(super) fn face_edges(&self, f: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let v = &self.faces[f].v;
        (0..v.len()).map(move |i| (v[i], v[(i + 1) % v.len()]))
    }
}

pub(super) fn err(c: crate::diagnostics::Code, m: String) -> PlateError {
    PlateError::new(c, m)
}

/// The loops of the plate `label` made of `faces` (0-based indices into
/// `positions`, with their lines).
pub(super) fn recover(
    label: &str,
    positions: &[Point3],
    faces: &[(Vec<usize>, u32)],
    tol: &GeometryTolerance,
) -> Result<Loops, PlateError> {
    let solid = weld(label, positions, faces)?;
    closed(&solid)?;
    let regions = faces::merge(&solid, tol);
    let (top, bottom) = faces::top_and_bottom(&solid, &regions, tol)?;
    let top_loops = faces::boundary(&solid, &regions, top, "top")?;
    let bottom_loops = faces::boundary(&solid, &regions, bottom, "bottom")?;
    sides::match_loops(&solid, &regions.1, &top_loops, &bottom_loops)
}

fn weld<'a>(
    label: &'a str,
    positions: &[Point3],
    faces: &[(Vec<usize>, u32)],
) -> Result<Solid<'a>, PlateError> {
    // -0.0 and 0.0 are one position.
    let key = |p: &Point3| p.coords.map(|c| (c + 0.0).to_bits());
    let mut ids: HashMap<nalgebra::Vector3<u64>, usize> = HashMap::new();
    let mut solid = Solid {
        label,
        pts: Vec::new(),
        file_index: Vec::new(),
        faces: Vec::new(),
        edges: BTreeMap::new(),
    };
    for (face, line) in faces {
        let mut v: Vec<usize> = Vec::with_capacity(face.len());
        for &g in face {
            let id = *ids.entry(key(&positions[g])).or_insert_with(|| {
                solid.pts.push(positions[g]);
                solid.file_index.push(g + 1);
                solid.pts.len() - 1
            });
            if v.last() != Some(&id) {
                v.push(id);
            }
        }
        while v.len() > 1 && v.first() == v.last() {
            v.pop();
        }
        // A face that collapses to a segment covers nothing; its two edges
        // cancel, so dropping it keeps the surface closed.
        if v.len() >= 3 {
            solid.faces.push(Face { v, line: *line });
        }
    }
    if solid.faces.is_empty() {
        return Err(err(
            code::DEGENERATE_PLATE,
            format!("{label} has no face with three distinct vertices"),
        ));
    }
    for f in 0..solid.faces.len() {
        let es: Vec<_> = solid.face_edges(f).collect();
        for e in es {
            solid.edges.entry(e).or_default().push(f);
        }
    }
    Ok(solid)
}

/// Every edge used by exactly two faces, once each way; one piece (P0406).
fn closed(s: &Solid) -> Result<(), PlateError> {
    let not_closed = |m: String| err(code::NOT_CLOSED, m);
    for (&(a, b), fwd) in &s.edges {
        let back = s.edges.get(&(b, a)).map_or(0, Vec::len);
        if fwd.len() == 1 && back == 1 {
            continue;
        }
        let lines = |fs: &[usize]| {
            fs.iter()
                .map(|&f| s.faces[f].line.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        return Err(not_closed(if fwd.len() + back == 1 {
            format!(
                "{} is not closed: the edge from {} to {} borders only one face (line {})",
                s.label,
                s.vertex(a),
                s.vertex(b),
                lines(fwd)
            )
        } else if fwd.len() == 2 && back == 0 {
            format!(
                "{} is not consistently oriented: the faces at lines {} both run from {} to {}; every edge must be used once in each direction",
                s.label,
                lines(fwd),
                s.vertex(a),
                s.vertex(b)
            )
        } else {
            format!(
                "{} is not a simple solid: the edge between {} and {} borders {} faces instead of two",
                s.label,
                s.vertex(a),
                s.vertex(b),
                fwd.len() + back
            )
        }));
    }
    let mut seen = vec![false; s.faces.len()];
    let mut queue = VecDeque::from([0]);
    seen[0] = true;
    while let Some(f) = queue.pop_front() {
        for (a, b) in s.face_edges(f) {
            let g = s.across(a, b);
            if !seen[g] {
                seen[g] = true;
                queue.push_back(g);
            }
        }
    }
    if let Some(f) = seen.iter().position(|x| !x) {
        return Err(not_closed(format!(
            "{} is more than one solid: the face at line {} is not connected to the face at line {}",
            s.label, s.faces[f].line, s.faces[0].line
        )));
    }
    Ok(())
}
