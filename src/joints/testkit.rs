//! Hand-made plate pairs and the checks every joint's tests share: build a
//! pair, find its contact, make the joint with a chosen insertion vector,
//! rule the two plates' meshes, measure volumes and sweep the moving part.

use crate::geometry::{Point3, Vector3};
use crate::mesh::{Mesh, plate_mesh};
use crate::model::params::{Checked, ParamValue};
use crate::model::plate::{GeometryTolerance, Loops, extrude};
use crate::model::settings::Tolerance;
use crate::model::{Joint, JointKind, PlateGeometry};
use crate::topology::{self, Contact};

use super::{JointContext, JointError, JointGeometry, PlateContours, PlateEdit, generate};

/// A plate from its loops (panics on an invalid plate: test input).
pub fn plate(loops: Loops) -> PlateGeometry {
    let tol = GeometryTolerance::default();
    PlateGeometry::new("test", loops, &tol).expect("a valid test plate")
}

/// A plate extruded from `outline` by `thickness` (the bottom is `outline`).
pub fn slab(outline: &[[f64; 3]], thickness: f64) -> PlateGeometry {
    let pts: Vec<Point3> = outline
        .iter()
        .map(|c| Point3::new(c[0], c[1], c[2]))
        .collect();
    plate(extrude(&pts, thickness, &[]).expect("a valid extrusion"))
}

/// An axis-aligned box plate `[x0, x1] × [y0, y1] × [z0, z1]`, its normal
/// along the axis of its smallest extent.
pub fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> PlateGeometry {
    let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let axis = (0..3)
        .min_by(|&a, &b| d[a].total_cmp(&d[b]))
        .expect("three axes");
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let corner = |a: f64, b: f64| {
        let mut p = lo;
        p[u] = a;
        p[v] = b;
        p
    };
    let outline = [
        corner(lo[u], lo[v]),
        corner(hi[u], lo[v]),
        corner(hi[u], hi[v]),
        corner(lo[u], hi[v]),
    ];
    slab(&outline, d[axis])
}

/// A joint of `kind` with the given numeric arguments (lengths in mm,
/// angles in radians, counts as numbers).
pub fn joint(kind: JointKind, args: &[(&'static str, f64)]) -> Joint {
    let mut checked = Checked::default();
    for (name, v) in args {
        let name = kind
            .schema()
            .iter()
            .find(|p| p.name == *name)
            .unwrap_or_else(|| panic!("`{name}` is not a parameter of {kind:?}"))
            .name;
        checked.values.insert(name, ParamValue::Number(*v));
        checked.given.insert(name);
    }
    Joint {
        kind,
        args: checked,
    }
}

/// The one contact between two plates (panics if there is not exactly one).
pub fn contact(a: &PlateGeometry, b: &PlateGeometry) -> Contact {
    let contacts = topology::detect(&[Some(a), Some(b)], &Tolerance::default());
    assert_eq!(
        contacts.len(),
        1,
        "expected one contact, found {contacts:?}"
    );
    contacts.into_iter().next().expect("one contact")
}

/// A joint built on a hand-made pair: its geometry, the two plates' final
/// contours and meshes (index 0 is plate `a`, 1 plate `b`).
pub struct Built {
    /// The contact.
    pub contact: Contact,
    /// The joint's geometry.
    pub geometry: JointGeometry,
    /// The contours of `a` and `b` after the joint.
    pub contours: [PlateContours; 2],
    /// The meshes of `a` and `b` after the joint (pockets not cut).
    pub meshes: [Mesh; 2],
    /// The meshes of `a` and `b` before the joint.
    pub before: [Mesh; 2],
}

/// Builds `joint` between plates `a` (index 0) and `b` (index 1), plate
/// `moving` (0 or 1) travelling along `insertion` into place.
pub fn build(
    a: &PlateGeometry,
    b: &PlateGeometry,
    joint: &Joint,
    moving: usize,
    insertion: Vector3,
) -> Result<Built, JointError> {
    let contact = contact(a, b);
    let tolerance = Tolerance::default();
    let ctx = JointContext {
        index: 0,
        contact: &contact,
        joint,
        a,
        b,
        moving,
        insertion: insertion.normalize(),
        first: 0,
        tolerance: &tolerance,
    };
    let geometry = generate(&ctx)?;
    let edits: Vec<PlateEdit> = geometry
        .edits
        .iter()
        .map(|(plate, edit)| PlateEdit {
            plate: *plate,
            contact: 0,
            edit: edit.clone(),
        })
        .collect();
    let contours = [
        PlateContours::with_edits(a, 0, &edits).expect("no overlap"),
        PlateContours::with_edits(b, 1, &edits).expect("no overlap"),
    ];
    let mesh = |c: &PlateContours| plate_mesh(c).expect("a mesh");
    let meshes = [mesh(&contours[0]), mesh(&contours[1])];
    let before = [mesh(&PlateContours::of(a)), mesh(&PlateContours::of(b))];
    Ok(Built {
        contact,
        geometry,
        contours,
        meshes,
        before,
    })
}

/// The generalised winding number of `p` with respect to a closed mesh: 1
/// inside, 0 outside.
pub fn winding(m: &Mesh, p: &Point3) -> f64 {
    let mut total = 0.0;
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.vertices[i as usize] - p);
        let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
        if la < 1e-12 || lb < 1e-12 || lc < 1e-12 {
            return 0.5;
        }
        let num = a.dot(&b.cross(&c));
        let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
        total += 2.0 * num.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

fn point_triangle_distance(p: &Point3, a: &Point3, b: &Point3, c: &Point3) -> f64 {
    // Ericson, Real-Time Collision Detection, 5.1.5.
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.norm();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.norm();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).norm();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.norm();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).norm();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).norm();
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (p - (a + ab * v + ac * w)).norm()
}

/// How deep `p` lies inside the closed mesh `m`: its distance to the
/// surface when inside, 0 outside.
pub fn depth(m: &Mesh, p: &Point3) -> f64 {
    if winding(m, p) < 0.5 {
        return 0.0;
    }
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            point_triangle_distance(p, &a, &b, &c)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Sample points of a mesh: its vertices, points along its edges and its
/// triangles' centroids.
pub fn samples(m: &Mesh, per_edge: usize) -> Vec<Point3> {
    let mut out = m.vertices.clone();
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.vertices[i as usize]);
        out.push(Point3::from((a.coords + b.coords + c.coords) / 3.0));
        for (p, q) in [(a, b), (b, c), (c, a)] {
            for k in 1..per_edge {
                out.push(p + (q - p) * (k as f64 / per_edge as f64));
            }
        }
    }
    out
}

/// The deepest penetration found when `moving` travels along `direction`
/// (unit) into place through `fixed`: `moving` is sampled at positions
/// `-s·direction` for `s` in `(0, travel]` (`steps` positions), and both
/// meshes' samples are tested against the other. 0 means no collision.
pub fn sweep_penetration(
    moving: &Mesh,
    fixed: &Mesh,
    direction: &Vector3,
    travel: f64,
    steps: usize,
) -> f64 {
    let sm = samples(moving, 6);
    let sf = samples(fixed, 6);
    let mut worst: f64 = 0.0;
    for k in 1..=steps {
        let d = -direction * (travel * k as f64 / steps as f64);
        let shifted = Mesh {
            vertices: moving.vertices.iter().map(|p| p + d).collect(),
            triangles: moving.triangles.clone(),
        };
        for p in &sm {
            worst = worst.max(depth(fixed, &(p + d)));
        }
        for p in &sf {
            worst = worst.max(depth(&shifted, p));
        }
    }
    worst
}

/// The contours of a joint's plates as a snapshot reads them: for each
/// plate (named by `names`) its outline, then each hole, one line per
/// vertex, top and bottom, to 3 decimals (a `-0.000` written `0.000`). The
/// one table every joint's snapshot uses.
pub fn table(contours: &[PlateContours], names: &[&str]) -> String {
    use std::fmt::Write as _;
    let r = |x: f64| {
        let s = format!("{x:.3}");
        if s == "-0.000" {
            "0.000".to_string()
        } else {
            s
        }
    };
    let p = |q: &Point3| format!("{} {} {}", r(q.x), r(q.y), r(q.z));
    let mut out = String::new();
    for (name, c) in names.iter().zip(contours) {
        let loops = std::iter::once(("outline".to_string(), &c.top, &c.bottom)).chain(
            c.holes
                .iter()
                .enumerate()
                .map(|(i, h)| (format!("hole {i}"), &h.top, &h.bottom)),
        );
        for (what, top, bottom) in loops {
            let _ = writeln!(out, "== {name} {what} ({} points)", top.len());
            for (t, b) in top.iter().zip(bottom) {
                let _ = writeln!(out, "top  {} | bottom {}", p(t), p(b));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn winding_and_depth_of_a_box() {
        let g = cuboid([0.0, 0.0, 0.0], [100.0, 50.0, 10.0]);
        let m = plate_mesh(&PlateContours::of(&g)).unwrap();
        assert!((winding(&m, &Point3::new(50.0, 25.0, 5.0)) - 1.0).abs() < 1e-9);
        assert!(winding(&m, &Point3::new(150.0, 25.0, 5.0)).abs() < 1e-9);
        assert!((depth(&m, &Point3::new(50.0, 25.0, 4.0)) - 4.0).abs() < 1e-9);
        // A box moved into its place through empty space never collides…
        let other = cuboid([0.0, 0.0, 10.0], [100.0, 50.0, 20.0]);
        let mo = plate_mesh(&PlateContours::of(&other)).unwrap();
        assert_eq!(sweep_penetration(&mo, &m, &-Vector3::z(), 30.0, 10), 0.0);
        // …but one sliding through it does.
        assert!(sweep_penetration(&mo, &m, &Vector3::z(), 30.0, 10) > 1.0);
    }

    #[test]
    fn the_table_lists_each_loop_of_each_plate() {
        let g = cuboid([0.0, 0.0, 0.0], [100.0, 50.0, 10.0]);
        let c = PlateContours::of(&g);
        let t = table(std::slice::from_ref(&c), &["a"]);
        assert!(t.starts_with("== a outline (4 points)\ntop  "), "{t}");
        assert_eq!(t.lines().count(), 5);
        assert!(!t.contains("-0.000"), "{t}");
    }
}
