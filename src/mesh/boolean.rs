//! The mesh Boolean for the cuts that do not go through a plate (pockets:
//! stub mortises, blind dowel holes): the plate's ruled mesh minus each
//! pocket's solid, by the `boolmesh` crate (a pure-Rust port of Manifold's
//! robust Boolean, in f64).
//!
//! Every result is checked closed and outward, and brought to a canonical
//! order (vertices sorted by coordinates, triangles by their indices), so
//! that the same input gives the same bytes whatever order the library
//! produced them in.

use boolmesh::prelude::{Manifold, OpType, compute_boolean};

use super::{Mesh, MeshError, plate_mesh};
use crate::geometry::Point3;
use crate::joints::PlateContours;
use crate::joints::Solid;

/// The mesh of a solid, its faces fanned into triangles.
fn solid_mesh(s: &Solid) -> Mesh {
    Mesh {
        vertices: s.vertices.clone(),
        triangles: s.triangles().collect(),
    }
}

/// Checks that `m` can enter a Boolean: finite, indices in range, closed,
/// outward. `what` names it in the message.
fn check_input(m: &Mesh, what: &str) -> Result<(), MeshError> {
    if m.triangles.is_empty() {
        return Err(MeshError(format!("{what} has no triangles")));
    }
    if m.vertices.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
        return Err(MeshError(format!("{what} has a non-finite coordinate")));
    }
    let n = m.vertices.len();
    if m.triangles.iter().flatten().any(|&i| i as usize >= n) {
        return Err(MeshError(format!(
            "{what} has a triangle index beyond its {n} vertices"
        )));
    }
    if !m.is_closed() {
        return Err(MeshError(format!(
            "{what} is not closed (an edge is not shared by exactly two triangles running it in opposite directions)"
        )));
    }
    let v = m.volume();
    if v.is_nan() || v <= 0.0 {
        return Err(MeshError(format!(
            "{what} is not oriented outwards (its volume is {v} mm³)"
        )));
    }
    Ok(())
}

fn to_manifold(m: &Mesh, what: &str) -> Result<Manifold, MeshError> {
    let pos: Vec<f64> = m.vertices.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    let idx: Vec<usize> = m.triangles.iter().flatten().map(|&i| i as usize).collect();
    guarded(|| Manifold::new(&pos, &idx))
        .map_err(|e| MeshError(format!("{what} was refused by the mesh Boolean: {e}")))
}

/// Runs `f`, turning a panic inside the library into an error.
fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    super::caught::catch(f).unwrap_or_else(|msg| Err(format!("it failed internally ({msg})")))
}

/// The library's mesh as ours, in canonical order: vertices sorted by
/// (x, y, z), each triangle rotated to start at its smallest index (its
/// orientation kept), triangles sorted.
fn from_manifold(m: &Manifold) -> Result<Mesh, MeshError> {
    let n = m.ps.len();
    if m.hs.len() % 3 != 0 || m.hs.iter().any(|h| h.tail >= n) {
        return Err(MeshError(
            "the mesh Boolean returned an inconsistent mesh (a half-edge without a vertex)".into(),
        ));
    }
    let points: Vec<Point3> = m.ps.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (&points[a], &points[b]);
        p.x.total_cmp(&q.x)
            .then(p.y.total_cmp(&q.y))
            .then(p.z.total_cmp(&q.z))
    });
    let mut rank = vec![0u32; n];
    for (new, &old) in order.iter().enumerate() {
        rank[old] = new as u32;
    }
    let mut triangles: Vec<[u32; 3]> =
        m.hs.chunks_exact(3)
            .map(|h| {
                let t = [rank[h[0].tail], rank[h[1].tail], rank[h[2].tail]];
                let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
                [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
            })
            .collect();
    triangles.sort_unstable();
    // Vertices no triangle uses (there should be none) are dropped.
    let mut used = vec![false; n];
    for &i in triangles.iter().flatten() {
        used[i as usize] = true;
    }
    let mut renumber = vec![u32::MAX; n];
    let mut vertices = Vec::with_capacity(n);
    for (new, &old) in order.iter().enumerate() {
        if used[new] {
            renumber[new] = vertices.len() as u32;
            vertices.push(points[old]);
        }
    }
    for t in &mut triangles {
        *t = t.map(|i| renumber[i as usize]);
    }
    Ok(Mesh {
        vertices,
        triangles,
    })
}

/// `body` minus every solid of `cuts` (each triangulated by
/// [`Solid::triangles`]). `body` and the cuts must be closed and outward;
/// so is the result, or an error says why not. Without cuts, `body` is
/// returned as it is. Deterministic: the same input gives the same mesh,
/// vertex for vertex.
pub fn subtract(body: &Mesh, cuts: &[Solid]) -> Result<Mesh, MeshError> {
    check_input(body, "the plate's mesh")?;
    if cuts.is_empty() {
        return Ok(body.clone());
    }
    let mut result = to_manifold(body, "the plate's mesh")?;
    for (k, cut) in cuts.iter().enumerate() {
        let what = format!("pocket {}", k + 1);
        let cut = solid_mesh(cut);
        check_input(&cut, &what)?;
        let q = to_manifold(&cut, &what)?;
        result = guarded(|| compute_boolean(&result, &q, OpType::Subtract)).map_err(|e| {
            // The library refuses to build an empty result.
            if e.starts_with("empty") {
                MeshError(format!(
                    "subtracting {what} removes the whole plate (the Boolean left nothing)"
                ))
            } else {
                MeshError(format!("subtracting {what}: the mesh Boolean failed: {e}"))
            }
        })?;
    }
    let mesh = from_manifold(&result)?;
    if mesh.triangles.is_empty() {
        return Err(MeshError(
            "the pockets remove the whole plate (the Boolean left nothing)".into(),
        ));
    }
    if !mesh.is_closed() {
        return Err(MeshError(
            "the mesh Boolean's result is not closed (an edge is not shared by exactly two opposite triangles)".into(),
        ));
    }
    let v = mesh.volume();
    if v.is_nan() || v <= 0.0 {
        return Err(MeshError(format!(
            "the mesh Boolean's result is not oriented outwards (its volume is {v} mm³)"
        )));
    }
    Ok(mesh)
}

/// A plate's solid: its ruled mesh ([`plate_mesh`]) minus its pockets. A
/// plate without pockets takes no Boolean at all: its mesh is
/// [`plate_mesh`]'s, unchanged.
pub fn plate_solid(c: &PlateContours) -> Result<Mesh, MeshError> {
    let mesh = plate_mesh(c)?;
    if c.pockets.is_empty() {
        Ok(mesh)
    } else {
        subtract(&mesh, &c.pockets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::bounds;
    use crate::model::PlateGeometry;
    use crate::model::plate::{GeometryTolerance, extrude};

    /// A 100 × 50 × 10 plate, bottom at z = 0.
    fn contours() -> PlateContours {
        let g = crate::joints::testkit::cuboid([0.0, 0.0, 0.0], [100.0, 50.0, 10.0]);
        PlateContours::of(&g)
    }

    /// An axis-aligned box solid.
    fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Solid {
        let ring = |z: f64| {
            vec![
                Point3::new(lo[0], lo[1], z),
                Point3::new(hi[0], lo[1], z),
                Point3::new(hi[0], hi[1], z),
                Point3::new(lo[0], hi[1], z),
            ]
        };
        Solid::ruled(&ring(hi[2]), &ring(lo[2]))
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-6 * b.abs()
    }

    #[test]
    fn an_enclosed_pocket_leaves_a_cavity() {
        let mut c = contours();
        c.pockets.push(cuboid([20.0, 10.0, 3.0], [40.0, 30.0, 7.0]));
        let m = plate_solid(&c).unwrap();
        assert!(m.is_closed());
        assert!(close(m.volume(), 50_000.0 - 1_600.0), "{}", m.volume());
    }

    #[test]
    fn a_pocket_through_the_top_is_cut_to_its_depth() {
        let mut c = contours();
        // Sticks out above the top face: a 4 mm deep blind pocket.
        c.pockets
            .push(cuboid([20.0, 10.0, 6.0], [40.0, 30.0, 15.0]));
        let m = plate_solid(&c).unwrap();
        assert!(m.is_closed());
        assert!(close(m.volume(), 50_000.0 - 1_600.0), "{}", m.volume());
        let (lo, hi) = bounds(&m).unwrap();
        assert_eq!((lo.z, hi.z), (0.0, 10.0));
    }

    #[test]
    fn two_pockets_one_from_each_face() {
        let mut c = contours();
        c.pockets
            .push(cuboid([10.0, 10.0, 5.0], [30.0, 20.0, 12.0]));
        c.pockets
            .push(cuboid([60.0, 20.0, -2.0], [90.0, 40.0, 3.0]));
        let m = plate_solid(&c).unwrap();
        assert!(m.is_closed());
        let removed = 20.0 * 10.0 * 5.0 + 30.0 * 20.0 * 3.0;
        assert!(close(m.volume(), 50_000.0 - removed), "{}", m.volume());
    }

    #[test]
    fn overlapping_pockets_remove_their_union() {
        let mut c = contours();
        c.pockets
            .push(cuboid([10.0, 10.0, 5.0], [30.0, 20.0, 12.0]));
        c.pockets
            .push(cuboid([20.0, 15.0, 5.0], [40.0, 25.0, 12.0]));
        let m = plate_solid(&c).unwrap();
        assert!(m.is_closed());
        let removed = (200.0 + 200.0 - 50.0) * 5.0;
        assert!(close(m.volume(), 50_000.0 - removed), "{}", m.volume());
    }

    #[test]
    fn a_pocket_flush_with_the_top_face_opens_it() {
        let mut c = contours();
        // The pocket's top face lies exactly in the plate's top face.
        c.pockets
            .push(cuboid([20.0, 10.0, 6.0], [40.0, 30.0, 10.0]));
        let m = plate_solid(&c).unwrap();
        assert!(m.is_closed());
        assert!(close(m.volume(), 50_000.0 - 1_600.0), "{}", m.volume());
        // No skin is left over the pocket: no triangle at z = 10 covers its
        // centre.
        let centre = Point3::new(30.0, 20.0, 10.0);
        let covered = m.triangles.iter().any(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            if [a, b, c].iter().any(|p| p.z != 10.0) {
                return false;
            }
            let side = |p: Point3, q: Point3| {
                (q.x - p.x) * (centre.y - p.y) - (q.y - p.y) * (centre.x - p.x)
            };
            let s = [side(a, b), side(b, c), side(c, a)];
            s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0)
        });
        assert!(!covered, "a skin covers the pocket");
        // The pocket's floor is there, facing up.
        assert!(m.triangles.iter().any(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            a.z == 6.0 && b.z == 6.0 && c.z == 6.0 && (b - a).cross(&(c - a)).z > 0.0
        }));
    }

    /// A regular `n`-gon about (cx, cy), counter-clockwise, at height z.
    fn ngon(n: usize, r: f64, cx: f64, cy: f64, z: f64) -> Vec<Point3> {
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                Point3::new(cx + r * a.cos(), cy + r * a.sin(), z)
            })
            .collect()
    }

    #[test]
    fn a_thousand_triangle_plate_with_four_pockets() {
        // A 251-gon, 10 mm thick: 4 · 251 − 4 = 1000 triangles.
        let loops = extrude(&ngon(251, 200.0, 0.0, 0.0, 0.0), 10.0, &[]).unwrap();
        let g = PlateGeometry::new("disc", loops, &GeometryTolerance::default()).unwrap();
        let mut c = PlateContours::of(&g);
        let body = plate_mesh(&c).unwrap();
        assert_eq!(body.triangles.len(), 1000);
        // Two blind dowel holes flush with the top, one pocket from below
        // sticking out, one enclosed cavity turned about z.
        let dowel =
            |cx: f64| Solid::ruled(&ngon(16, 4.0, cx, 0.0, 10.0), &ngon(16, 4.0, cx, 0.0, 4.0));
        c.pockets.push(dowel(-100.0));
        c.pockets.push(dowel(100.0));
        c.pockets
            .push(cuboid([-30.0, 50.0, -5.0], [30.0, 80.0, 3.0]));
        let turned: Vec<Point3> = ngon(4, 20.0, 0.0, -80.0, 0.0);
        let up = |z: f64| {
            turned
                .iter()
                .map(|p| Point3::new(p.x, p.y, z))
                .collect::<Vec<_>>()
        };
        c.pockets.push(Solid::ruled(&up(7.0), &up(3.0)));
        let removed = c.pockets[0].volume()
            + c.pockets[1].volume()
            + 60.0 * 30.0 * 3.0
            + c.pockets[3].volume();
        let m = plate_solid(&c).unwrap();
        assert!(m.is_closed());
        assert!(
            close(m.volume(), body.volume() - removed),
            "{} vs {}",
            m.volume(),
            body.volume() - removed
        );
        assert_eq!(plate_solid(&c).unwrap(), m);
    }

    #[test]
    fn without_pockets_the_solid_is_the_ruled_mesh() {
        let c = contours();
        assert_eq!(plate_solid(&c).unwrap(), plate_mesh(&c).unwrap());
        let m = plate_mesh(&c).unwrap();
        assert_eq!(subtract(&m, &[]).unwrap(), m);
    }

    #[test]
    fn the_result_is_deterministic() {
        let mut c = contours();
        c.pockets
            .push(cuboid([10.0, 10.0, 5.0], [30.0, 20.0, 12.0]));
        c.pockets
            .push(cuboid([20.0, 15.0, 5.0], [40.0, 25.0, 10.0]));
        c.pockets
            .push(cuboid([60.0, 20.0, -2.0], [90.0, 40.0, 3.0]));
        let first = plate_solid(&c).unwrap();
        for _ in 0..20 {
            assert_eq!(plate_solid(&c).unwrap(), first);
        }
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let c = contours();
        let m = plate_mesh(&c).unwrap();
        // An open cut (one face missing).
        let mut open = cuboid([20.0, 10.0, 6.0], [40.0, 30.0, 15.0]);
        open.faces.pop();
        let e = subtract(&m, &[open]).unwrap_err();
        assert!(e.0.contains("pocket 1 is not closed"), "{e:?}");
        // Inside out.
        let mut inverted = cuboid([20.0, 10.0, 6.0], [40.0, 30.0, 15.0]);
        inverted.flip();
        let e = subtract(&m, &[inverted]).unwrap_err();
        assert!(e.0.contains("not oriented outwards"), "{e:?}");
        // A non-finite coordinate.
        let mut nan = cuboid([20.0, 10.0, 6.0], [40.0, 30.0, 15.0]);
        nan.vertices[0].x = f64::NAN;
        assert!(subtract(&m, &[nan]).is_err());
        // A pocket swallowing the whole plate.
        let all = cuboid([-1.0, -1.0, -1.0], [101.0, 51.0, 11.0]);
        let e = subtract(&m, &[all]).unwrap_err();
        assert!(e.0.contains("whole plate"), "{e:?}");
        // A pocket that misses the plate leaves it as it was (volume).
        let away = cuboid([200.0, 0.0, 0.0], [210.0, 10.0, 10.0]);
        let r = subtract(&m, &[away]).unwrap();
        assert!(close(r.volume(), 50_000.0));
    }
}
