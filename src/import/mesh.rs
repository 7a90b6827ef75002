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
use crate::geometry::polygon::{newell_normal, vertex_mean};
use crate::geometry::{Point3, Vector3};
use crate::model::measure::{deg, mm2, number};
use crate::model::plate::{GeometryTolerance, HoleLoops, Loops, PlateError};

/// cos 30°: the largest angle between a face and the plate face it joins.
const COS_30: f64 = 0.866_025_403_784_438_6;

/// The largest distance (mm) at which faces are merged into one plate
/// face, whatever the planarity tolerance. The pieces of one CAD face are
/// coplanar to rounding; the merge must stay far below any plate's
/// thickness, or a thin plate's inclined side is swallowed by its top
/// (IBOIS `vidychapel`, plate 39: 4 mm thick, sides 25° off the top,
/// within the default 2.5 mm of its plane). Validation applies the full
/// tolerance afterwards.
const MAX_MERGE_DISTANCE: f64 = 0.1;

/// A face after welding: local vertex ids and the line it came from.
struct Face {
    v: Vec<usize>,
    line: u32,
}

/// The solid being recovered.
struct Solid<'a> {
    label: &'a str,
    pts: Vec<Point3>,
    /// 1-based index in the file of each welded vertex (its first copy).
    file_index: Vec<usize>,
    faces: Vec<Face>,
    /// Directed edge to the faces running along it.
    edges: BTreeMap<(usize, usize), Vec<usize>>,
}

impl Solid<'_> {
    fn vertex(&self, i: usize) -> String {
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
    fn across(&self, a: usize, b: usize) -> usize {
        self.edges[&(b, a)][0]
    }

    fn face_edges(&self, f: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let v = &self.faces[f].v;
        (0..v.len()).map(move |i| (v[i], v[(i + 1) % v.len()]))
    }
}

fn err(c: crate::diagnostics::Code, m: String) -> PlateError {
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
    let regions = merge(&solid, tol);
    let (top, bottom) = top_and_bottom(&solid, &regions, tol)?;
    let top_loops = boundary(&solid, &regions, top, "top")?;
    let bottom_loops = boundary(&solid, &regions, bottom, "bottom")?;
    match_loops(&solid, &regions, &top_loops, &bottom_loops)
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

/// A plate face: adjacent mesh faces in one plane.
struct Region {
    faces: Vec<usize>,
    /// Sum of the faces' Newell normals: along the normal, twice the area.
    newell: Vector3,
    /// Area-weighted sum of the faces' vertex means.
    moment: Vector3,
    area: f64,
}

impl Region {
    fn normal(&self) -> Vector3 {
        self.newell
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros)
    }
}

/// Groups the faces into regions: from the largest unassigned face, grow
/// across edges to faces whose vertices all lie within `planarity` (at most
/// [`MAX_MERGE_DISTANCE`]) of the
/// region's plane (refitted with the candidate, so a slightly warped quad
/// split into two triangles stays one face) and that face about the same
/// way.
fn merge(s: &Solid, tol: &GeometryTolerance) -> (Vec<Region>, Vec<usize>) {
    let within = tol.planarity.min(MAX_MERGE_DISTANCE);
    let n = s.faces.len();
    let pts = |f: usize| s.faces[f].v.iter().map(|&i| s.pts[i]).collect::<Vec<_>>();
    let newell: Vec<Vector3> = (0..n).map(|f| newell_normal(&pts(f))).collect();
    let centre: Vec<Vector3> = (0..n)
        .map(|f| vertex_mean(&pts(f)).map_or(Vector3::zeros(), |p| p.coords))
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        newell[b]
            .norm()
            .total_cmp(&newell[a].norm())
            .then(a.cmp(&b))
    });
    let mut region_of = vec![usize::MAX; n];
    let mut regions: Vec<Region> = Vec::new();
    for &seed in &order {
        if region_of[seed] != usize::MAX {
            continue;
        }
        let r = regions.len();
        let a = newell[seed].norm() / 2.0;
        let mut region = Region {
            faces: vec![seed],
            newell: newell[seed],
            moment: centre[seed] * a,
            area: a,
        };
        region_of[seed] = r;
        let mut queue = VecDeque::from([seed]);
        while let Some(f) = queue.pop_front() {
            for (a, b) in s.face_edges(f) {
                let g = s.across(a, b);
                if region_of[g] != usize::MAX {
                    continue;
                }
                let ag = newell[g].norm() / 2.0;
                let Some(normal) = (region.newell + newell[g]).try_normalize(0.0) else {
                    continue;
                };
                let total = region.area + ag;
                let origin = if total > 0.0 {
                    (region.moment + centre[g] * ag) / total
                } else {
                    centre[g]
                };
                // Within 30° of the region: the halves of a warped quad
                // qualify, a side meeting a thin plate's top at 90° (all
                // its vertices within a loose planarity) does not.
                let facing = newell[g].dot(&normal) >= COS_30 * newell[g].norm();
                let flat = s.faces[g]
                    .v
                    .iter()
                    .all(|&i| (s.pts[i].coords - origin).dot(&normal).abs() <= within);
                if facing && flat {
                    region_of[g] = r;
                    region.faces.push(g);
                    region.newell += newell[g];
                    region.moment += centre[g] * ag;
                    region.area = total;
                    queue.push_back(g);
                }
            }
        }
        region.area = region.newell.norm() / 2.0;
        regions.push(region);
    }
    (regions, region_of)
}

/// The top and bottom regions (see the module doc for which is which).
fn top_and_bottom(
    s: &Solid,
    (regions, _): &(Vec<Region>, Vec<usize>),
    tol: &GeometryTolerance,
) -> Result<(usize, usize), PlateError> {
    let mut order: Vec<usize> = (0..regions.len()).collect();
    order.sort_by(|&a, &b| regions[b].area.total_cmp(&regions[a].area).then(a.cmp(&b)));
    if order.len() < 4 {
        return Err(err(
            code::DEGENERATE_PLATE,
            format!(
                "{} has {} planar faces; a plate has at least four",
                s.label,
                order.len()
            ),
        ));
    }
    let first = order[0];
    let na = regions[first].normal();
    let angle = |r: usize| {
        let nb = regions[r].normal();
        na.cross(&nb).norm().atan2(-na.dot(&nb))
    };
    // The largest face and the largest face parallel and opposite to it.
    // Not simply the two largest: in a plate of nearly square section
    // (IBOIS `cross_corners`, plate 17) a side can edge out the bottom.
    let Some(second) = order[1..].iter().copied().find(|&r| angle(r) <= tol.angle) else {
        let runner_up = order[1];
        return Err(err(
            code::FACES_NOT_PARALLEL,
            format!(
                "the largest face of {} ({}) has no parallel face opposite it (tolerance {}); the next largest ({}) makes an angle of {} with it",
                s.label,
                mm2(regions[first].area),
                deg(tol.angle),
                mm2(regions[runner_up].area),
                deg(angle(runner_up))
            ),
        ));
    };
    let nb = regions[second].normal();
    let key = |n: &Vector3| [n.z, n.y, n.x];
    let (ka, kb) = (key(&na), key(&nb));
    let a_is_top = ka
        .iter()
        .zip(&kb)
        .find(|(x, y)| (*x - *y).abs() > 1e-9)
        .is_none_or(|(x, y)| x > y);
    Ok(if a_is_top {
        (first, second)
    } else {
        (second, first)
    })
}

/// The boundary loops of a region: the outline first (counter-clockwise
/// about the outward normal), then the holes.
fn boundary(
    s: &Solid,
    (regions, region_of): &(Vec<Region>, Vec<usize>),
    r: usize,
    which: &str,
) -> Result<Vec<Vec<usize>>, PlateError> {
    let mut next: BTreeMap<usize, usize> = BTreeMap::new();
    for &f in &regions[r].faces {
        for (a, b) in s.face_edges(f) {
            if region_of[s.across(a, b)] != r && next.insert(a, b).is_some() {
                return Err(err(
                    code::DEGENERATE_PLATE,
                    format!(
                        "the {which} face of {} touches itself at {}",
                        s.label,
                        s.vertex(a)
                    ),
                ));
            }
        }
    }
    let normal = regions[r].normal();
    let mut outer = Vec::new();
    let mut holes = Vec::new();
    let mut done = vec![false; s.pts.len()];
    for &start in next.keys() {
        if done[start] {
            continue;
        }
        let mut ring = vec![start];
        let mut v = next[&start];
        while v != start {
            // `next` is a permutation of its keys on a closed manifold.
            match next.get(&v) {
                Some(&w) if ring.len() <= next.len() => {
                    ring.push(v);
                    v = w;
                }
                _ => {
                    return Err(err(
                        code::NOT_CLOSED,
                        format!("the {which} face of {} has an open boundary", s.label),
                    ));
                }
            }
        }
        for &v in &ring {
            done[v] = true;
        }
        let pts: Vec<Point3> = ring.iter().map(|&i| s.pts[i]).collect();
        if newell_normal(&pts).dot(&normal) > 0.0 {
            outer.push(ring);
        } else {
            holes.push(ring);
        }
    }
    if outer.len() != 1 {
        return Err(err(
            code::DEGENERATE_PLATE,
            format!(
                "the {which} face of {} has {} outlines instead of one",
                s.label,
                outer.len()
            ),
        ));
    }
    // Start each loop at its vertex listed first in the file.
    let mut loops = outer;
    loops.extend(holes);
    for ring in &mut loops {
        let k = (0..ring.len())
            .min_by_key(|&k| s.file_index[ring[k]])
            .unwrap_or(0);
        ring.rotate_left(k);
    }
    Ok(loops)
}

/// Pairs each top loop with the bottom loop its side edges reach (P0405).
fn match_loops(
    s: &Solid,
    (_, region_of): &(Vec<Region>, Vec<usize>),
    top: &[Vec<usize>],
    bottom: &[Vec<usize>],
) -> Result<Loops, PlateError> {
    let nv = s.pts.len();
    const NONE: u8 = 0;
    const TOP: u8 = 1;
    const BOTTOM: u8 = 2;
    let mut side = vec![NONE; nv];
    for &v in top.iter().flatten() {
        side[v] = TOP;
    }
    for &v in bottom.iter().flatten() {
        if side[v] == TOP {
            return Err(err(
                code::DEGENERATE_PLATE,
                format!(
                    "{} of {} is on both the top and the bottom face",
                    s.vertex(v),
                    s.label
                ),
            ));
        }
        side[v] = BOTTOM;
    }
    // A vertex on neither face must be inside one face (all its faces in
    // one region), e.g. an extra point of a triangulation.
    let mut region_at = vec![usize::MAX; nv];
    for (f, face) in s.faces.iter().enumerate() {
        for &v in &face.v {
            if side[v] == NONE {
                if region_at[v] == usize::MAX {
                    region_at[v] = region_of[f];
                } else if region_at[v] != region_of[f] {
                    return Err(err(
                        code::VERTEX_CORRESPONDENCE,
                        format!(
                            "{} of {} lies on an edge between side faces but on neither the top nor the bottom face; each side edge must join a top vertex to a bottom vertex",
                            s.vertex(v),
                            s.label
                        ),
                    ));
                }
            }
        }
    }
    // Side edges: top–bottom edges between two different plate faces.
    let mut partner: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for &(a, b) in s.edges.keys() {
        let pair = (side[a], side[b]);
        let crosses = pair == (TOP, BOTTOM) || pair == (BOTTOM, TOP);
        if crosses && region_of[s.edges[&(a, b)][0]] != region_of[s.across(a, b)] {
            // Each undirected edge is seen twice; record it from its top end.
            if side[a] == TOP {
                partner[a].push(b);
                partner[b].push(a);
            }
        }
    }
    for &v in top.iter().chain(bottom).flatten() {
        if partner[v].len() != 1 {
            let (this, other) = if side[v] == TOP {
                ("top", "bottom")
            } else {
                ("bottom", "top")
            };
            return Err(err(
                code::VERTEX_CORRESPONDENCE,
                format!(
                    "{this} {} of {} is joined to {} {other} vertices by side edges; it must be joined to exactly one",
                    s.vertex(v),
                    s.label,
                    partner[v].len()
                ),
            ));
        }
    }
    let mut bottom_next = vec![usize::MAX; nv];
    for ring in bottom {
        for k in 0..ring.len() {
            bottom_next[ring[k]] = ring[(k + 1) % ring.len()];
        }
    }
    let mut pairs = Vec::with_capacity(top.len());
    for ring in top {
        let below: Vec<usize> = ring.iter().map(|&t| partner[t][0]).collect();
        for k in 0..ring.len() {
            let j = (k + 1) % ring.len();
            // The bottom boundary runs the other way round (its outward
            // normal is opposite), so the partner of the next top vertex
            // comes just before.
            if bottom_next[below[j]] != below[k] {
                return Err(err(
                    code::VERTEX_CORRESPONDENCE,
                    format!(
                        "the side edges of {} from top {} and top {} do not reach consecutive bottom vertices",
                        s.label,
                        s.vertex(ring[k]),
                        s.vertex(ring[j])
                    ),
                ));
            }
        }
        let p = |l: &[usize]| l.iter().map(|&i| s.pts[i]).collect::<Vec<_>>();
        pairs.push((p(ring), p(&below)));
    }
    let mut pairs = pairs.into_iter();
    let (top, bottom) = pairs.next().expect("invariant: a top face has one outline");
    Ok(Loops {
        top,
        bottom,
        holes: pairs
            .map(|(top, bottom)| HoleLoops { top, bottom })
            .collect(),
    })
}
