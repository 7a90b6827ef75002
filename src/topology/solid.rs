//! A plate's solid as convex prisms, for the tests that need volumes:
//! crossing plates, distances, insertion paths.
//!
//! The bottom face (outline and holes) is cut into convex polygons
//! ([`convex_pieces`]); each polygon, taken on both the bottom and the top
//! loops (vertex `i` of the bottom is joined to vertex `i` of the top,
//! section 3.1 (3)), is a convex prism. Its sides along the plate's own
//! sides are the plate's planar sides; its inner cuts join a bottom
//! diagonal to the matching top diagonal, exactly planar for extruded
//! plates and within a fraction of the bevel for bevelled ones. A convex
//! plate without holes is one prism, the plate itself.

use nalgebra::Matrix3;

use super::faces::{is_sound, side_quad};
use crate::geometry::bridge::{self, Bounds, Convex};
use crate::geometry::decompose::{LoopVertex, convex_pieces};
use crate::geometry::polygon::newell_normal;
use crate::geometry::{Point2, Point3, Vector3};
use crate::model::plate::PlateGeometry;

/// The loops of a solid: ring 0 the outline, ring `1 + j` hole `j`.
pub(super) struct Rings {
    pub top: Vec<Vec<Point3>>,
    pub bottom: Vec<Vec<Point3>>,
}

impl Rings {
    /// The plate's own loops.
    pub fn of(g: &PlateGeometry) -> Rings {
        Rings {
            top: std::iter::once(g.top.clone())
                .chain(g.holes.iter().map(|h| h.top.clone()))
                .collect(),
            bottom: std::iter::once(g.bottom.clone())
                .chain(g.holes.iter().map(|h| h.bottom.clone()))
                .collect(),
        }
    }

    fn at(&self, v: LoopVertex) -> Option<(Point3, Point3)> {
        let t = self.top.get(v.ring)?.get(v.index)?;
        let b = self.bottom.get(v.ring)?.get(v.index)?;
        Some((*t, *b))
    }
}

/// One convex prism: `k` top vertices then the `k` matching bottom ones.
pub(super) struct Piece {
    /// `2k` points: `top[0..k]`, then `bottom[0..k]`.
    pub points: Vec<Point3>,
    /// Outward planes as (unit normal, offset, whether it is a face or side
    /// of the plate rather than an inner cut).
    pub planes: Vec<(Vector3, f64, bool)>,
    /// Its box.
    pub bounds: Bounds,
}

impl Piece {
    /// The number of vertices of each of its two loops.
    pub fn k(&self) -> usize {
        self.points.len() / 2
    }

    /// Its edges as pairs of point indices: top loop, bottom loop, and the
    /// side edges joining them.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let k = self.k();
        (0..k).flat_map(move |i| {
            let j = (i + 1) % k;
            [(i, j), (k + i, k + j), (i, k + i)]
        })
    }

    /// Whether `p` lies inside or on it, within `eps`.
    pub fn contains(&self, p: &Point3, eps: f64) -> bool {
        self.planes
            .iter()
            .all(|(n, d, _)| n.dot(&p.coords) - d <= eps)
    }
}

/// The convex pieces of a plate's solid with the loops `rings` (the plate's
/// own, or an offset of them with the same vertex order), cut as the plate's
/// bottom face is. Empty for a degenerate plate.
pub(super) fn pieces(g: &PlateGeometry, rings: &Rings) -> Vec<Piece> {
    let flat: Vec<Vec<Point2>> = std::iter::once(&g.bottom)
        .chain(g.holes.iter().map(|h| &h.bottom))
        .map(|l| l.iter().map(|p| g.frame.to_plane(p)).collect())
        .collect();
    let refs: Vec<&[Point2]> = flat.iter().map(|l| &l[..]).collect();
    let ring_len: Vec<usize> = flat.iter().map(|l| l.len()).collect();
    convex_pieces(&refs)
        .into_iter()
        .filter_map(|verts| piece(g, rings, &verts, &ring_len))
        .collect()
}

fn piece(
    g: &PlateGeometry,
    rings: &Rings,
    verts: &[LoopVertex],
    ring_len: &[usize],
) -> Option<Piece> {
    let k = verts.len();
    let mut top = Vec::with_capacity(k);
    let mut bottom = Vec::with_capacity(k);
    for v in verts {
        let (t, b) = rings.at(*v)?;
        top.push(t);
        bottom.push(b);
    }
    let mut planes = Vec::with_capacity(k + 2);
    let mean = |l: &[Point3]| l.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / l.len() as f64;
    planes.push((g.normal, g.normal.dot(&mean(&top)), true));
    planes.push((-g.normal, -g.normal.dot(&mean(&bottom)), true));
    for i in 0..k {
        let j = (i + 1) % k;
        let quad = side_quad(&top, &bottom, i);
        let n = newell_normal(&quad).try_normalize(0.0)?;
        let (vi, vj) = (verts[i], verts[j]);
        // A side of the plate when the two vertices follow each other on
        // the same loop; otherwise an inner cut.
        let real = vi.ring == vj.ring && (vi.index + 1) % ring_len[vi.ring].max(1) == vj.index;
        planes.push((n, n.dot(&mean(&quad)), real));
    }
    let mut points = top;
    points.extend(bottom);
    let bounds = Bounds::of(&points)?;
    Some(Piece {
        points,
        planes,
        bounds,
    })
}

/// Per-plate pieces, built the first time a pair needs them.
pub(super) struct Cache {
    pieces: Vec<Option<Vec<Piece>>>,
}

impl Cache {
    pub fn new(n: usize) -> Cache {
        Cache {
            pieces: (0..n).map(|_| None).collect(),
        }
    }

    /// The pieces of plates `i` and `j`, whose geometries are `gi` and `gj`.
    pub fn pair(
        &mut self,
        (i, gi): (usize, &PlateGeometry),
        (j, gj): (usize, &PlateGeometry),
    ) -> (&[Piece], &[Piece]) {
        let n = i.max(j) + 1;
        if n > self.pieces.len() {
            self.pieces.resize_with(n, || None);
        }
        for (id, g) in [(i, gi), (j, gj)] {
            if self.pieces[id].is_none() {
                self.pieces[id] = Some(pieces(g, &Rings::of(g)));
            }
        }
        let get = |id: usize| self.pieces[id].as_deref().unwrap_or(&[]);
        (get(i), get(j))
    }
}

/// The loops of the plate moved inwards by `d` on every face and side: each
/// vertex is where the three offset planes that meet there cross (the plate's
/// vertices are trivalent, section 3.1 (2)). Where two consecutive sides are
/// coplanar, the vertex moves by `d` along both normals instead. `None` if the
/// result is not finite.
pub(super) fn shrunk(g: &PlateGeometry, d: f64) -> Option<Rings> {
    let mut rings = Rings::of(g);
    let top_plane = (g.normal, g.normal.dot(&g.top_plane.origin.coords) - d);
    let bottom_plane = (-g.normal, -g.normal.dot(&g.bottom_plane.origin.coords) - d);
    let (tops, bottoms) = (rings.top.clone(), rings.bottom.clone());
    for (r, (t, b)) in tops.iter().zip(&bottoms).enumerate() {
        let n = t.len();
        let sides: Vec<(Vector3, f64)> = (0..n)
            .map(|i| {
                let q = side_quad(t, b, i);
                let m = newell_normal(&q)
                    .try_normalize(0.0)
                    .unwrap_or_else(Vector3::zeros);
                (m, m.dot(&q[0].coords) - d)
            })
            .collect();
        for i in 0..n {
            let (prev, next) = (sides[(i + n - 1) % n], sides[i]);
            rings.top[r][i] = corner(top_plane, prev, next, t[i], d)?;
            rings.bottom[r][i] = corner(bottom_plane, prev, next, b[i], d)?;
        }
    }
    Some(rings)
}

/// The point on three planes `(n, offset)`, or `v` moved by `d` inwards
/// along the first plane's normal and the mean side normal when the planes
/// do not meet in one point.
fn corner(
    f: (Vector3, f64),
    s1: (Vector3, f64),
    s2: (Vector3, f64),
    v: Point3,
    d: f64,
) -> Option<Point3> {
    let m = Matrix3::from_rows(&[f.0.transpose(), s1.0.transpose(), s2.0.transpose()]);
    let rhs = Vector3::new(f.1, s1.1, s2.1);
    // Sides meeting at less than about a degree: the solve would move the
    // vertex far along their common line.
    let p = if m.determinant().abs() > 1e-2 {
        m.try_inverse().map(|inv| Point3::from(inv * rhs))
    } else {
        None
    };
    let p = p.unwrap_or_else(|| {
        let side = (s1.0 + s2.0)
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros);
        v - f.0 * d - side * d
    });
    p.coords.iter().all(|c| c.is_finite()).then_some(p)
}

/// The convex pieces of a solid as parry polyhedra.
pub(super) fn convex(pieces: &[Piece]) -> Vec<Convex> {
    pieces
        .iter()
        .filter_map(|p| Convex::hull(&p.points))
        .collect()
}

/// The minimum distance between two plates' solids (see
/// [`super::plate_distance`]).
pub(super) fn distance(a: &PlateGeometry, b: &PlateGeometry) -> f64 {
    if !is_sound(a) || !is_sound(b) {
        return f64::INFINITY;
    }
    let pa = convex(&pieces(a, &Rings::of(a)));
    let pb = convex(&pieces(b, &Rings::of(b)));
    if pa.is_empty() || pb.is_empty() {
        return f64::INFINITY;
    }
    let mut best = f64::INFINITY;
    for p in &pa {
        for q in &pb {
            // The boxes' gap is a lower bound: skip pairs that cannot win.
            let gap = box_gap(&p.bounds, &q.bounds);
            if gap >= best {
                continue;
            }
            if let Some(d) = bridge::distance(p, q) {
                best = best.min(d.max(0.0));
            }
        }
    }
    best
}

/// The distance between two boxes (0 if they overlap).
fn box_gap(a: &Bounds, b: &Bounds) -> f64 {
    let v = Vector3::from_fn(|k, _| (a.min[k] - b.max[k]).max(b.min[k] - a.max[k]).max(0.0));
    v.norm()
}

/// The length of the longest stretch of an edge of either plate that lies
/// on the other plate's solid, within `eps` mm: how long the line is along
/// which two plates that touch without a common face meet (0 for a point).
pub(super) fn touching_length(a: &PlateGeometry, b: &PlateGeometry, eps: f64) -> f64 {
    if !is_sound(a) || !is_sound(b) {
        return 0.0;
    }
    let pa = pieces(a, &Rings::of(a));
    let pb = pieces(b, &Rings::of(b));
    let mut best = 0.0f64;
    for (edges, solid) in [(&pa, &pb), (&pb, &pa)] {
        for p in edges {
            for (u, w) in p.edges() {
                for q in solid {
                    best = best.max(clipped_length(p.points[u], p.points[w], q, eps));
                }
            }
        }
    }
    best
}

/// The length of the part of the segment `u w` inside the convex piece `q`
/// grown by `eps` (Cyrus–Beck clipping against its planes).
fn clipped_length(u: Point3, w: Point3, q: &Piece, eps: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let dir = w - u;
    for (n, d, _) in &q.planes {
        let (su, sd) = (n.dot(&u.coords) - d - eps, n.dot(&dir));
        if sd.abs() < 1e-15 {
            if su > 0.0 {
                return 0.0;
            }
            continue;
        }
        let t = -su / sd;
        if sd > 0.0 {
            hi = hi.min(t);
        } else {
            lo = lo.max(t);
        }
        if lo >= hi {
            return 0.0;
        }
    }
    (hi - lo) * dir.norm()
}
