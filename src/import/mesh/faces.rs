//! Plate faces from mesh faces: coplanar merging, the choice of top and
//! bottom, and the boundary loops of a face (steps 3 to 5 of the module
//! above).

use std::collections::{BTreeMap, VecDeque};

use super::{Solid, err};
use crate::diagnostics::code;
use crate::geometry::polygon::{newell_normal, vertex_mean};
use crate::geometry::{Point3, Vector3};
use crate::model::measure::{deg, mm2};
use crate::model::plate::{GeometryTolerance, PlateError};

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

/// A plate face: adjacent mesh faces in one plane.
pub(super) struct Region {
    pub(super) faces: Vec<usize>,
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
pub(super) fn merge(s: &Solid, tol: &GeometryTolerance) -> (Vec<Region>, Vec<usize>) {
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
pub(super) fn top_and_bottom(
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
pub(super) fn boundary(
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
