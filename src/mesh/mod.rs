//! Plate solids (paper section 5.1, Fig. 16: "joints are ultimately merged
//! within the plate"): each plate as a closed, consistently oriented
//! triangle mesh, ruled between its final top and bottom contours, its two
//! faces triangulated with their holes. Only the cuts that do not go through
//! the plate (pockets) need a mesh Boolean.

pub mod boolean;
mod caught;

pub use boolean::plate_solid;

use std::collections::HashMap;
use std::sync::Arc;

use i_triangle::float::unchecked::UncheckedTriangulatable;

use crate::diagnostics::{Diagnostic, code};
use crate::geometry::{Frame, Point2, Point3, Vector3};
use crate::joints::{Joints, PlateContours};
use crate::memo::{Table, Work};
use crate::model::{Locus, Model};

/// A triangle mesh, counter-clockwise triangles seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices, mm.
    pub vertices: Vec<Point3>,
    /// The triangles, as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// Why a mesh could not be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshError(pub String);

impl Mesh {
    /// The signed volume, mm³ (positive for an outward-oriented closed mesh).
    pub fn volume(&self) -> f64 {
        let o = self
            .vertices
            .first()
            .copied()
            .unwrap_or_else(Point3::origin);
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize] - o);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// Whether every edge is shared by exactly two triangles that run it in
    /// opposite directions (closed and consistently oriented).
    pub fn is_closed(&self) -> bool {
        let mut edges: HashMap<(u32, u32), i32> = HashMap::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a == b {
                    return false;
                }
                *edges.entry((a, b)).or_insert(0) += 1;
            }
        }
        edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    /// Appends `other` (its indices offset).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }
}

/// Why the triangulation failed when the face is too large for its
/// features: the library rounds to an integer grid of 2^29 cells across
/// the face, less 3 bits of safety (i_float's adapter), so that a face
/// 1e9 mm across has cells of about 15 mm and a dowel hole of 10 mm
/// collapses. The contours crossed only on that grid; the size is to blame.
fn grid_too_coarse(rings: &[Vec<Point2>], extent: f64) -> Option<MeshError> {
    let cell = extent / f64::from(1u32 << 26);
    let shortest = rings
        .iter()
        .flat_map(|r| {
            r.iter()
                .zip(r.iter().cycle().skip(1))
                .map(|(a, b)| (b - a).norm())
        })
        .fold(f64::INFINITY, f64::min);
    (shortest < 8.0 * cell).then(|| {
        MeshError(format!(
            "a face {extent:.3e} mm across has edges of {shortest:.3} mm, too short for the triangulation's grid at that size (cells of {cell:.3} mm): the plate is too large for its details"
        ))
    })
}

/// A triangle of a face, as (ring, vertex) pairs.
type FaceTriangle = [(usize, usize); 3];

#[cfg(test)]
thread_local! {
    /// How many faces this thread triangulated (tests count them).
    static TRIANGULATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Triangles covering the planar face bounded by `rings` (the outline
/// counter-clockwise, holes clockwise, in the plane's 2D coordinates), as
/// (ring, vertex) pairs, counter-clockwise. Every input vertex is used, so
/// that the face's edges are exactly the loops' edges.
fn triangulate(rings: &[Vec<Point2>]) -> Result<Vec<FaceTriangle>, MeshError> {
    #[cfg(test)]
    TRIANGULATIONS.with(|n| n.set(n.get() + 1));
    if rings
        .iter()
        .flatten()
        .any(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        return Err(MeshError("a contour has a non-finite coordinate".into()));
    }
    if rings.first().is_none_or(|r| r.len() < 3) {
        return Err(MeshError("an outline has fewer than three vertices".into()));
    }
    let mut flat: Vec<(usize, usize)> = Vec::new();
    let shape: Vec<Vec<[f64; 2]>> = rings
        .iter()
        .enumerate()
        .map(|(r, ring)| {
            flat.extend((0..ring.len()).map(|i| (r, i)));
            ring.iter().map(|p| [p.x, p.y]).collect()
        })
        .collect();
    let extent = rings[0]
        .iter()
        .map(|p| (p - rings[0][0]).norm())
        .fold(1.0, f64::max);
    let refs: Vec<&[Point2]> = rings.iter().map(Vec::as_slice).collect();
    if let Some((e, f)) = crate::geometry::intersect::first_contact(&refs, 1e-9 * extent) {
        return Err(MeshError(format!(
            "a face's contours touch or cross (edge {} of loop {} and edge {} of loop {})",
            e.edge, e.ring, f.edge, f.ring
        )));
    }
    // The library asserts (and may panic) on contours that cross; those are
    // a joint's defect, reported as this plate's error, never a crash.
    let t = caught::catch(|| shape.unchecked_triangulate().to_triangulation::<u32>()).map_err(
        |_| {
            grid_too_coarse(rings, extent).unwrap_or_else(|| {
                MeshError("a face's contours cross each other or themselves".into())
            })
        },
    )?;
    // The points come back rounded to the library's grid; match each to the
    // input vertex it came from.
    let reach = 1e-6 * extent;
    // Input vertices sorted by x, searched in a window of ±reach; sorted
    // only when a point is not where the fast path below looks.
    let sorted = std::cell::OnceCell::new();
    let find = |q: Point2| {
        let sorted: &Vec<(f64, (usize, usize))> = sorted.get_or_init(|| {
            let mut sorted: Vec<(f64, (usize, usize))> =
                flat.iter().map(|&(r, i)| (rings[r][i].x, (r, i))).collect();
            sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            sorted
        });
        let start = sorted.partition_point(|(x, _)| *x < q.x - reach);
        sorted[start..]
            .iter()
            .take_while(|(x, _)| *x <= q.x + reach)
            .map(|&(_, (r, i))| ((rings[r][i] - q).norm(), (r, i)))
            .filter(|(d, _)| *d <= reach)
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map(|(_, v)| v)
    };
    let lookup: Vec<Option<(usize, usize)>> = t
        .points
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let q = Point2::new(p[0], p[1]);
            // Fast path: the library keeps the input order.
            if let Some(&(r, i)) = flat.get(k)
                && (rings[r][i] - q).norm() <= reach
            {
                return Some((r, i));
            }
            find(q)
        })
        .collect();
    let mut out = Vec::with_capacity(t.indices.len() / 3);
    for tri in t.indices.chunks_exact(3) {
        let mut v = [(0, 0); 3];
        for k in 0..3 {
            v[k] = lookup[tri[k] as usize]
                .ok_or_else(|| MeshError("the triangulation added a vertex to a face".into()))?;
        }
        out.push(v);
    }
    // Which input vertices the triangles use, by their place in `flat`
    // (ring by ring, in order).
    let mut start = Vec::with_capacity(rings.len());
    let mut at = 0;
    for r in rings {
        start.push(at);
        at += r.len();
    }
    let mut seen = vec![false; flat.len()];
    for &(r, i) in out.iter().flatten() {
        seen[start[r] + i] = true;
    }
    let used = seen.iter().filter(|s| **s).count();
    if used != flat.len() {
        return Err(MeshError(format!(
            "a face's triangulation left {} of its {} vertices unused (a contour touches itself or another)",
            flat.len() - used,
            flat.len()
        )));
    }
    Ok(out)
}

/// Indices of a loop's vertices in the mesh, consecutive coincident points
/// (closer than `weld`) sharing one vertex.
fn add_loop(vertices: &mut Vec<Point3>, points: &[Point3], weld: f64) -> Vec<u32> {
    let mut idx: Vec<u32> = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        if k > 0 && (p - vertices[*idx.last().unwrap() as usize]).norm() <= weld {
            idx.push(*idx.last().unwrap());
        } else {
            idx.push(vertices.len() as u32);
            vertices.push(*p);
        }
    }
    // The loop closes: a last point on the first shares its vertex.
    if idx.len() > 1 {
        let (first, last) = (idx[0], *idx.last().unwrap());
        if first != last && (vertices[first as usize] - vertices[last as usize]).norm() <= weld {
            let n = idx.len();
            for i in idx.iter_mut().rev().take_while(|i| **i == last) {
                *i = first;
            }
            if idx[n - 1] == first && last as usize == vertices.len() - 1 {
                vertices.pop();
            }
        }
    }
    idx
}

/// The unique vertices of a loop, in order (consecutive repeats removed).
fn unique(idx: &[u32]) -> Vec<u32> {
    let mut u: Vec<u32> = Vec::with_capacity(idx.len());
    for &i in idx {
        if u.last() != Some(&i) {
            u.push(i);
        }
    }
    while u.len() > 1 && u.first() == u.last() {
        u.pop();
    }
    u
}

/// Splits a face's outline (vertex indices) into the part on `plane` and
/// the detours off it: each maximal run of vertices off the plane, with the
/// on-plane vertex before and after it, in loop order (a planar face of its
/// own, e.g. a chamfer). The returned outline skips every run. An outline
/// with no vertex on the plane is returned whole.
fn split_off_plane(
    outline: &[u32],
    vertices: &[Point3],
    plane: &crate::geometry::Plane,
    eps: f64,
) -> (Vec<u32>, Vec<Vec<u32>>) {
    let n = outline.len();
    let on: Vec<bool> = outline
        .iter()
        .map(|&i| plane.signed_distance(&vertices[i as usize]).abs() <= eps)
        .collect();
    let Some(first_on) = on.iter().position(|o| *o) else {
        return (outline.to_vec(), Vec::new());
    };
    if on.iter().all(|o| *o) {
        return (outline.to_vec(), Vec::new());
    }
    let mut kept = Vec::with_capacity(n);
    let mut detours = Vec::new();
    let mut k = 0;
    while k < n {
        let i = (first_on + k) % n;
        kept.push(outline[i]);
        // A run of off-plane vertices after `i`?
        let mut run = vec![outline[i]];
        let mut j = 1;
        while j < n && !on[(i + j) % n] {
            run.push(outline[(i + j) % n]);
            j += 1;
        }
        if j > 1 {
            run.push(outline[(i + j) % n]);
            detours.push(run);
        }
        k += j;
    }
    (kept, detours)
}

/// The ruled side faces between a top loop and a bottom loop (outer
/// outlines counter-clockwise about the normal, holes clockwise: in both
/// cases the material lies to the left, so one rule orients both outwards).
fn rule(triangles: &mut Vec<[u32; 3]>, top: &[u32], bottom: &[u32]) {
    let n = top.len();
    for i in 0..n {
        let j = (i + 1) % n;
        let (ti, tj, bi, bj) = (top[i], top[j], bottom[i], bottom[j]);
        // Seen from outside: top[j] → top[i] → bottom[i] → bottom[j].
        if ti != tj {
            triangles.push([tj, ti, bi]);
        }
        if bi != bj {
            triangles.push([tj, bi, bj]);
        }
    }
}

/// The closed mesh of a plate's through geometry (outline, holes; pockets
/// are not cut here, see [`boolean`]), ruled between its contours.
pub fn plate_mesh(c: &PlateContours) -> Result<Mesh, MeshError> {
    if c.top.len() != c.bottom.len() || c.holes.iter().any(|h| h.top.len() != h.bottom.len()) {
        return Err(MeshError(
            "a top contour and its bottom contour differ in length".into(),
        ));
    }
    let weld = 1e-7
        * c.top
            .iter()
            .map(|p| (p - c.top[0]).norm())
            .fold(1.0, f64::max);
    let mut vertices = Vec::new();
    let top = add_loop(&mut vertices, &c.top, weld);
    let bottom = add_loop(&mut vertices, &c.bottom, weld);
    let holes: Vec<(Vec<u32>, Vec<u32>)> = c
        .holes
        .iter()
        .map(|h| {
            (
                add_loop(&mut vertices, &h.top, weld),
                add_loop(&mut vertices, &h.bottom, weld),
            )
        })
        .collect();
    let mut triangles = Vec::new();
    rule(&mut triangles, &top, &bottom);
    for (t, b) in &holes {
        rule(&mut triangles, t, b);
    }
    // Faces: the top seen from above, the bottom from below.
    let origin = c.top[0];
    let frame = Frame::from_z(origin, c.normal)
        .ok_or_else(|| MeshError("the plate's normal is zero".into()))?;
    // The top face's rings and triangles: a bottom face whose rings are the
    // same to the bit (a right prism's) is the same triangulation, which is
    // a function of the rings alone, so it is taken instead of computed.
    let mut first: Option<(Vec<Vec<Point2>>, Vec<FaceTriangle>)> = None;
    for (outer, inner, up, plane, flatness) in [
        (
            &top,
            holes.iter().map(|h| &h.0).collect::<Vec<_>>(),
            true,
            &c.top_plane,
            c.flatness.0,
        ),
        (
            &bottom,
            holes.iter().map(|h| &h.1).collect::<Vec<_>>(),
            false,
            &c.bottom_plane,
            c.flatness.1,
        ),
    ] {
        // Outline points off the face's plane (a chamfer) form faces of
        // their own, each closed by the edge between the two points of the
        // face it leaves; the face itself runs along that edge.
        let (outline, detours) =
            split_off_plane(&unique(outer), &vertices, plane, 1e-6 + 2.0 * flatness);
        for d in &detours {
            for k in 1..d.len().saturating_sub(1) {
                let t = [d[0], d[k], d[k + 1]];
                if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                    triangles.push(if up { t } else { [t[0], t[2], t[1]] });
                }
            }
        }
        let loops: Vec<Vec<u32>> = std::iter::once(outline)
            .chain(inner.iter().map(|l| unique(l)))
            .collect();
        let rings: Vec<Vec<Point2>> = loops
            .iter()
            .map(|l| {
                l.iter()
                    .map(|&i| frame.to_plane(&vertices[i as usize]))
                    .collect()
            })
            .collect();
        let same = |a: &[Vec<Point2>], b: &[Vec<Point2>]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(a, b)| {
                    a.len() == b.len()
                        && a.iter().zip(b).all(|(p, q)| {
                            p.x.to_bits() == q.x.to_bits() && p.y.to_bits() == q.y.to_bits()
                        })
                })
        };
        let faces = match first.take() {
            Some((seen, faces)) if same(&seen, &rings) => faces,
            _ => triangulate(&rings)?,
        };
        for &[p, q, r] in &faces {
            let t = [loops[p.0][p.1], loops[q.0][q.1], loops[r.0][r.1]];
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                continue;
            }
            triangles.push(if up { t } else { [t[0], t[2], t[1]] });
        }
        first = Some((rings, faces));
    }
    // A solve keeps every plate's solid: not the room the pushes left
    // (up to half again as much).
    vertices.shrink_to_fit();
    triangles.shrink_to_fit();
    Ok(Mesh {
        vertices,
        triangles,
    })
}

/// The result of the mesh stage (no cache inside; the engine keeps a
/// [`Memo`] beside it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Meshes {
    /// Every plate's final solid, in plate order; `None` for a plate whose
    /// contours or solid could not be built (an error says why).
    pub meshes: Vec<Option<Arc<Mesh>>>,
    /// Whether any solid failed (see [`crate::joints::reusable_whole`]).
    pub(crate) failed: bool,
}

/// The mesh stage's query: each plate's solid under the key of its
/// contours ([`Joints::plate_keys`]), from one solve for the next.
pub type Memo = Table<Result<Arc<Mesh>, MeshError>>;

/// The dowels (the independent solids of the paper's Fig. 16) as parts:
/// one closed mesh per dowel, its `n_p`-gon prism between its two end cuts
/// (the planes where its holes end), named `dowel <a>-<b> <k>` after the
/// contact's plates, in contact order.
pub fn dowels(
    model: &Model,
    contacts: &[crate::topology::Contact],
    joints: &Joints,
) -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    for (c, j) in contacts.iter().zip(&joints.joints) {
        let Some(j) = j else { continue };
        for (k, solid) in j.geometry.independent.iter().enumerate() {
            out.push((
                format!(
                    "dowel {}-{} {}",
                    model.plates[c.a].name,
                    model.plates[c.b].name,
                    k + 1
                ),
                solid_mesh(solid),
            ));
        }
    }
    out
}

/// A joint solid as a triangle mesh (its faces fanned).
pub fn solid_mesh(s: &crate::joints::Solid) -> Mesh {
    Mesh {
        vertices: s.vertices.clone(),
        triangles: s.triangles().collect(),
    }
}

/// Every plate's final solid from its contours (the mesh stage), in plate
/// order; a plate whose solid cannot be built is `None`, with a P0608 error
/// at its declaration. A solid is a query keyed on its plate's contours:
/// those `earlier` holds are taken again. Returns this solve's memo and
/// the work done; the result does not depend on `earlier`.
pub fn plate_solids(
    model: &Model,
    joints: &Joints,
    earlier: &Memo,
) -> (Meshes, Vec<Diagnostic>, Memo, Work) {
    let mut diagnostics = Vec::new();
    let mut memo = Memo::with_capacity(model.plates.len());
    let mut work = Work::default();
    let mut failed = false;
    // The solids neither this solve nor `earlier` holds, each key once,
    // built on every core (`par`), then kept: the lookups below are hits,
    // and the work counts them as the one-by-one lookups did.
    let mut missing = Vec::new();
    let mut asked = 0u64;
    let mut seen = std::collections::HashSet::new();
    for p in 0..model.plates.len() {
        let (Some(Some(c)), Some(Some(key))) = (joints.contours.get(p), joints.plate_keys.get(p))
        else {
            continue;
        };
        asked += 1;
        if !memo.contains(earlier, *key) && seen.insert(*key) {
            missing.push((*key, c));
        }
    }
    let built = crate::par::map(&missing, |_, (_, c)| plate_solid(c).map(Arc::new));
    work.runs += missing.len() as u64;
    work.hits += asked - missing.len() as u64;
    for ((key, _), solid) in missing.iter().zip(built) {
        memo.insert(*key, solid);
    }
    let mut lookups = Work::default();
    let meshes = model
        .plates
        .iter()
        .enumerate()
        .map(|(p, plate)| {
            let c = joints.contours.get(p)?.as_ref()?;
            let key = joints.plate_keys.get(p).copied().flatten()?;
            let outcome = memo.get(earlier, key, &mut lookups, || plate_solid(c).map(Arc::new));
            match outcome {
                Ok(m) => Some(m),
                Err(MeshError(why)) => {
                    failed = true;
                    diagnostics.push(
                        Diagnostic::error_at(
                            code::MESH_FAILED,
                            Locus::Plate(p),
                            format!("the solid of `{}` cannot be built: {why}", plate.name),
                        )
                        .with_note("check the joints of this plate; a contact can be discarded with `contact(A, B): none;`"),
                    );
                    None
                }
            }
        })
        .collect();
    (Meshes { meshes, failed }, diagnostics, memo, work)
}

/// Whether the result holds no failure (see
/// [`crate::joints::reusable_whole`]).
pub fn reusable_whole(m: &Meshes) -> bool {
    !m.failed
}

/// A mesh's axis-aligned bounds (min, max); `None` when empty.
pub fn bounds(m: &Mesh) -> Option<(Point3, Point3)> {
    let first = *m.vertices.first()?;
    Some(
        m.vertices
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))),
    )
}

/// The mesh's triangle normals' area-weighted sum (zero for a closed mesh).
pub fn normal_sum(m: &Mesh) -> Vector3 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            (b - a).cross(&(c - a)) / 2.0
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::PlateGeometry;

    #[test]
    fn each_dowel_is_a_closed_part_as_long_as_its_holes() {
        // Two 10 mm plates, one central dowel of r = 6 mm, 16 sides: a
        // prism 20 mm long, its ends cut by the plates' far faces.
        let src = "\
plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
plate b = extrude(outline: [(0,0,10), (100,0,10), (100,100,10), (0,100,10)], thickness: 10);
sequence [a, b];
contact(a, b): dowel(count: 2, circle: 40, angle: 10deg);
";
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/dowels.plates");
        let s = crate::engine::Engine::new()
            .solve(
                &path,
                src,
                &crate::engine::DiskFiles,
                &mut crate::solve::Timings::default(),
            )
            .solution;
        let joints = s.joints.as_deref().expect("joints");
        let parts = dowels(&s.model, s.contacts.as_deref().unwrap(), joints);
        let names: Vec<&str> = parts.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["dowel a-b 1", "dowel a-b 2"]);
        let (n, r, alpha) = (16.0, 6.0, 10f64.to_radians());
        // The section across the axis is the 16-gon circumscribing r; the
        // axis runs 20 mm along the normal, 20 / cos α along itself; the
        // end cuts are parallel, so the volume is the section times the
        // axial length.
        let section = n * r * r * (std::f64::consts::PI / n).tan();
        for (name, m) in &parts {
            assert!(m.is_closed(), "{name}");
            let v = m.volume();
            assert!(
                (v - section * 20.0 / alpha.cos()).abs() < 1e-6 * v,
                "{name}: {v}"
            );
            let (lo, hi) = bounds(m).unwrap();
            assert!(lo.z.abs() < 1e-9 && (hi.z - 20.0).abs() < 1e-9, "{name}");
        }
    }
    use crate::model::plate::{GeometryTolerance, extrude};

    fn plate(holes: &[Vec<Point3>]) -> PlateGeometry {
        let outline = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(100.0, 0.0, 0.0),
            Point3::new(100.0, 50.0, 0.0),
            Point3::new(0.0, 50.0, 0.0),
        ];
        let loops = extrude(&outline, 10.0, holes).unwrap();
        PlateGeometry::new("p", loops, &GeometryTolerance::default()).unwrap()
    }

    #[test]
    fn a_box_is_closed_with_its_volume() {
        let g = plate(&[]);
        let m = plate_mesh(&PlateContours::of(&g)).unwrap();
        assert!(m.is_closed());
        assert!((m.volume() - 50_000.0).abs() < 1e-6);
        assert_eq!(m.triangles.len(), 12);
    }

    #[test]
    fn a_hole_is_cut_and_collinear_points_are_kept() {
        let hole = vec![
            Point3::new(40.0, 20.0, 0.0),
            Point3::new(40.0, 30.0, 0.0),
            Point3::new(60.0, 30.0, 0.0),
            Point3::new(60.0, 20.0, 0.0),
        ];
        let g = plate(&[hole]);
        let mut c = PlateContours::of(&g);
        // A point in the middle of the first edge, top and bottom.
        c.top.insert(1, Point3::new(50.0, 0.0, c.top[0].z));
        c.bottom.insert(1, Point3::new(50.0, 0.0, c.bottom[0].z));
        let m = plate_mesh(&c).unwrap();
        assert!(m.is_closed());
        assert!((m.volume() - (50_000.0 - 2_000.0)).abs() < 1e-6);
        assert!(normal_sum(&m).norm() < 1e-6);
    }

    #[test]
    fn a_right_prism_is_triangulated_once_and_a_sheared_one_twice() {
        let count = |c: &PlateContours| {
            TRIANGULATIONS.with(|n| n.set(0));
            let m = plate_mesh(c).unwrap();
            assert!(m.is_closed());
            (TRIANGULATIONS.with(std::cell::Cell::get), m)
        };
        let hole = vec![
            Point3::new(40.0, 20.0, 0.0),
            Point3::new(40.0, 30.0, 0.0),
            Point3::new(60.0, 30.0, 0.0),
            Point3::new(60.0, 20.0, 0.0),
        ];
        let g = plate(&[hole]);
        let c = PlateContours::of(&g);
        let (n, m) = count(&c);
        assert_eq!(n, 1);
        // The bottom's triangles are the top's, reversed to face down.
        let top: Vec<[u32; 3]> = m
            .triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| m.vertices[i as usize].z == c.top[0].z))
            .collect();
        let bottom = m
            .triangles
            .iter()
            .filter(|t| t.iter().all(|&i| m.vertices[i as usize].z == c.bottom[0].z))
            .count();
        assert_eq!((top.len(), bottom), (8, 8));
        // A bottom loop moved sideways is another face: triangulated apart.
        let mut sheared = c.clone();
        for p in &mut sheared.bottom {
            p.x += 5.0;
        }
        for h in &mut sheared.holes {
            for p in &mut h.bottom {
                p.x += 5.0;
            }
        }
        assert_eq!(count(&sheared).0, 2);
    }

    #[test]
    fn repeated_points_collapse_a_side_to_a_triangle() {
        let g = plate(&[]);
        let mut c = PlateContours::of(&g);
        let (zt, zb) = (c.top[0].z, c.bottom[0].z);
        // A wedge notch on the first side: on top it cuts in, on the bottom
        // it stays on the edge (both bottom points coincide).
        c.top.splice(
            1..1,
            [
                Point3::new(40.0, 0.0, zt),
                Point3::new(50.0, 10.0, zt),
                Point3::new(60.0, 0.0, zt),
            ],
        );
        c.bottom.splice(
            1..1,
            [
                Point3::new(40.0, 0.0, zb),
                Point3::new(50.0, 0.0, zb),
                Point3::new(50.0, 0.0, zb),
            ],
        );
        let m = plate_mesh(&c).unwrap();
        assert!(m.is_closed(), "{m:?}");
    }
}
