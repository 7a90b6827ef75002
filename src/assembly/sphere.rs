//! Spherical geometry behind the insertion-vector solver: unit vectors,
//! geodesic angles, points on arcs and circles, and the points where a few
//! caps have the same angular margin. Everything here is closed form; no
//! iteration, no sampling.

use crate::geometry::Vector3;

/// Unit vector along `v`; `None` for a zero, infinite or NaN vector.
pub(crate) fn unit(v: &Vector3) -> Option<Vector3> {
    if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
        return None;
    }
    let n = v.norm();
    // In this range `normalize` neither underflows nor overflows, and using it
    // (rather than our own division) keeps a forced direction bit-identical
    // to `d.normalize()`.
    if n.is_finite() && n > 1e-150 {
        return Some(v.normalize());
    }
    let m = v.amax();
    if m == 0.0 {
        return None;
    }
    Some((v / m).normalize())
}

/// The coordinates of `v`. The solver's inner loops work on plain arrays:
/// in debug builds nalgebra's generic operations cost many calls each.
pub(crate) fn coords(v: &Vector3) -> [f64; 3] {
    v.data.0[0]
}

/// Dot product of coordinate arrays.
pub(crate) fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Geodesic angle between unit vectors given as coordinates, in [0, π].
pub(crate) fn angle3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let c = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    // atan2 of sine and cosine is accurate everywhere, unlike acos near 0
    // and π.
    dot3(&c, &c).sqrt().atan2(dot3(a, b))
}

/// Geodesic angle between unit vectors, in [0, π].
pub(crate) fn angle(u: &Vector3, v: &Vector3) -> f64 {
    angle3(&coords(u), &coords(v))
}

/// The point at angle `s` from unit `a` along the great circle towards unit
/// `b`; `None` when `a` and `b` are parallel (no unique great circle).
pub(crate) fn toward(a: &Vector3, b: &Vector3, s: f64) -> Option<Vector3> {
    // m × a is b − (a·b)a, computed without the cancellation of the dot form.
    let w = a.cross(b).cross(a);
    let n = w.norm();
    if n.is_nan() || n <= f64::MIN_POSITIVE {
        return None;
    }
    unit(&(a * s.cos() + w * (s.sin() / n)))
}

/// A deterministic unit vector perpendicular to unit `a`: the most upward one
/// (the projection of +z), or the projection of +x when `a` is nearly
/// vertical. Used where every direction in a circle is equally good, so that
/// ties prefer insertion from above.
pub(crate) fn upward_perpendicular(a: &Vector3) -> Vector3 {
    let from_z = Vector3::z() - a * a.z;
    // 1e-6: below this the projection of +z turns with every rounding error
    // of a; the projection of +x is then well conditioned.
    let p = if from_z.norm() >= 1e-6 {
        from_z
    } else {
        Vector3::x() - a * a.x
    };
    unit(&p).unwrap_or_else(Vector3::x)
}

/// Calls `emit` with the (at most two) unit vectors `v` with `v · a = ca` and
/// `v · b = cb`, for unit `a`, `b` not parallel: the crossings of two circles.
pub(crate) fn circle_crossings(
    a: &Vector3,
    ca: f64,
    b: &Vector3,
    cb: f64,
    emit: &mut impl FnMut(Vector3),
) {
    let m = a.cross(b);
    let s2 = m.norm_squared();
    if s2.is_nan() || s2 <= 1e-24 {
        return;
    }
    let g = a.dot(b);
    let x = (ca - cb * g) / s2;
    let y = (cb - ca * g) / s2;
    let p = a * x + b * y;
    let h = 1.0 - p.norm_squared();
    // Tangent circles give h ≈ 0 with either sign; the small slack keeps the
    // touching point instead of losing it to rounding.
    if h.is_nan() || h <= -1e-12 {
        return;
    }
    let z = (h.max(0.0) / s2).sqrt();
    for sign in [1.0, -1.0] {
        if let Some(v) = unit(&(p + m * (sign * z))) {
            emit(v);
        }
        if z == 0.0 {
            break;
        }
    }
}

/// One row of the equal-margin system: `v · a = cos(r − t)` written as the
/// linear form `(a, −cos r, −sin r) · (v, cos t, sin t) = 0`, or a plane
/// `v · n = 0` as `(n, 0, 0)`.
pub(crate) type Row = [f64; 5];

/// The row of a cap with unit axis `a` and radius `r`.
pub(crate) fn cap_row(a: &Vector3, r: f64) -> Row {
    [a.x, a.y, a.z, -r.cos(), -r.sin()]
}

/// The row of the plane `v · n = 0`.
pub(crate) fn plane_row(n: &Vector3) -> Row {
    [n.x, n.y, n.z, 0.0, 0.0]
}

/// Calls `emit` with every unit `v` for which some `t` satisfies the three
/// rows (and with `−v`, which solves them with `t + π`): the points where
/// three caps, or two caps on a great circle, have equal margin `t`. Some
/// points solve only the cosine form (a margin of the wrong branch); callers
/// evaluate every point's true margins, so they cost time, never exactness.
///
/// Emits nothing when the system is degenerate (rank below 3, or a whole
/// circle of solutions). The solver's exactness argument shows that such a
/// triple never holds an isolated optimum (see `candidates`).
///
/// Method: `(v, cos t, sin t)` lies in the 2-dimensional null space of the
/// 3×5 matrix; on it `|v|² = cos²t + sin²t` is a quadratic form `zᵀGz = 0` in
/// two unknowns, solved through the eigenvectors of the 2×2 matrix G.
pub(crate) fn equal_margin_points(rows: &[Row; 3], emit: &mut impl FnMut(Vector3)) {
    let Some([n1, n2]) = null_space(rows) else {
        return;
    };
    let v = |x: &Row| Vector3::new(x[0], x[1], x[2]);
    let (v1, v2) = (v(&n1), v(&n2));
    let (u1, u2) = ([n1[3], n1[4]], [n2[3], n2[4]]);
    let dot2 = |p: &[f64; 2], q: &[f64; 2]| p[0] * q[0] + p[1] * q[1];
    let g11 = v1.dot(&v1) - dot2(&u1, &u1);
    let g22 = v2.dot(&v2) - dot2(&u2, &u2);
    let g12 = v1.dot(&v2) - dot2(&u1, &u2);
    let mean = 0.5 * (g11 + g22);
    let radius = (0.5 * (g11 - g22)).hypot(g12);
    let (lo, hi) = (mean - radius, mean + radius);
    // G's entries are O(1) with rounding errors near 1e-16; 1e-13 separates
    // "definite" and "identically zero" from genuine sign changes.
    const EPS: f64 = 1e-13;
    if lo > EPS || hi < -EPS || (lo.abs() <= EPS && hi.abs() <= EPS) {
        return;
    }
    let theta = 0.5 * (2.0 * g12).atan2(g11 - g22);
    let e_hi = [theta.cos(), theta.sin()];
    let e_lo = [-e_hi[1], e_hi[0]];
    let (lo, hi) = (lo.min(0.0), hi.max(0.0));
    let c = (hi / (hi - lo)).sqrt();
    let s = (-lo / (hi - lo)).sqrt();
    for sign in [1.0, -1.0] {
        let z = [
            e_lo[0] * c + sign * e_hi[0] * s,
            e_lo[1] * c + sign * e_hi[1] * s,
        ];
        let p = v1 * z[0] + v2 * z[1];
        // |p|² is 1/2 at a true solution; a much shorter p is rounding noise.
        if p.norm_squared() > 1e-3
            && let Some(p) = unit(&p)
        {
            emit(p);
            emit(-p);
        }
        if s == 0.0 {
            break;
        }
    }
}

/// An orthonormal basis of the null space of a 3×5 matrix of rank 3, by
/// Gaussian elimination with full pivoting; `None` below rank 3.
fn null_space(rows: &[Row; 3]) -> Option<[Row; 2]> {
    let mut m = *rows;
    let mut cols = [0, 1, 2, 3, 4];
    for r in 0..3 {
        let (mut bi, mut bj, mut best) = (r, r, 0.0);
        for (i, row) in m.iter().enumerate().skip(r) {
            for (j, x) in row.iter().enumerate().skip(r) {
                if x.abs() > best {
                    (bi, bj, best) = (i, j, x.abs());
                }
            }
        }
        // Rows have norm at most √2; a pivot this small means rank < 3 up to
        // rounding (NaN entries never become pivots).
        if best.is_nan() || best <= 1e-14 {
            return None;
        }
        m.swap(r, bi);
        for row in m.iter_mut() {
            row.swap(r, bj);
        }
        cols.swap(r, bj);
        let pivot_row = m[r];
        for row in m.iter_mut().skip(r + 1) {
            let f = row[r] / pivot_row[r];
            for j in r..5 {
                row[j] -= f * pivot_row[j];
            }
        }
    }
    let mut basis = [[0.0; 5]; 2];
    for (b, free) in basis.iter_mut().zip([3, 4]) {
        let mut x = [0.0; 5];
        x[free] = 1.0;
        for r in (0..3).rev() {
            let mut s = m[r][free];
            for j in r + 1..3 {
                s += m[r][j] * x[j];
            }
            x[r] = -s / m[r][r];
        }
        for (k, &c) in cols.iter().enumerate() {
            b[c] = x[k];
        }
    }
    // Gram–Schmidt: with an orthonormal basis, solutions have |v|² = 1/2.
    let dot = |p: &Row, q: &Row| p.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
    let n0 = dot(&basis[0], &basis[0]).sqrt();
    basis[0].iter_mut().for_each(|x| *x /= n0);
    let d = dot(&basis[0], &basis[1]);
    let b0 = basis[0];
    basis[1].iter_mut().zip(b0).for_each(|(x, y)| *x -= d * y);
    let n1 = dot(&basis[1], &basis[1]).sqrt();
    if !(n1 > 1e-12 && n0.is_finite()) {
        return None;
    }
    basis[1].iter_mut().for_each(|x| *x /= n1);
    Some(basis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn margin(v: &Vector3, a: &Vector3, r: f64) -> f64 {
        r - angle(v, a)
    }

    #[test]
    fn three_hemispheres_meet_at_the_octant_centre() {
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
        let rows = axes.map(|a| cap_row(&a, FRAC_PI_2));
        let mut found = Vec::new();
        equal_margin_points(&rows, &mut |v| found.push(v));
        let centre = Vector3::new(1.0, 1.0, 1.0).normalize();
        assert!(
            found.iter().any(|v| (v - centre).norm() < 1e-14),
            "{found:?}"
        );
        for v in &found {
            let m: Vec<f64> = axes.iter().map(|a| margin(v, a, FRAC_PI_2)).collect();
            assert!((m[0] - m[1]).abs() < 1e-12 && (m[1] - m[2]).abs() < 1e-12);
        }
    }

    #[test]
    fn coplanar_axes_still_solve() {
        // +x, −x and +z all lie in the xz-plane: the matrix of axes is singular.
        let caps = [
            (Vector3::x(), FRAC_PI_2),
            (-Vector3::x(), FRAC_PI_2),
            (Vector3::z(), FRAC_PI_4),
        ];
        let rows = caps.map(|(a, r)| cap_row(&a, r));
        let mut found = Vec::new();
        equal_margin_points(&rows, &mut |v| found.push(v));
        // Equal margins t: the equator ring (t = 0) meets the 45° cap at t = 0
        // on its edge: v = (0, ±1/√2, 1/√2).
        let want = Vector3::new(0.0, 1.0, 1.0).normalize();
        assert!(found.iter().any(|v| (v - want).norm() < 1e-12), "{found:?}");
    }

    #[test]
    fn duplicate_rows_are_degenerate() {
        let r = cap_row(&Vector3::z(), FRAC_PI_2);
        let mut n = 0;
        equal_margin_points(&[r, r, cap_row(&Vector3::x(), 1.0)], &mut |_| n += 1);
        assert_eq!(n, 0);
    }

    #[test]
    fn circles_cross() {
        let mut found = Vec::new();
        circle_crossings(&Vector3::z(), 0.0, &Vector3::x(), 0.0, &mut |v| {
            found.push(v)
        });
        assert_eq!(found.len(), 2);
        assert!(found.iter().all(|v| v.x.abs() < 1e-15 && v.z.abs() < 1e-15));
        // Tangent circles keep their touching point.
        let mut tangent = Vec::new();
        circle_crossings(&Vector3::z(), 0.0, &Vector3::x(), 1.0, &mut |v| {
            tangent.push(v)
        });
        assert_eq!(tangent.len(), 1);
        assert!((tangent[0] - Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn toward_and_angle() {
        let v = toward(&Vector3::z(), &Vector3::x(), FRAC_PI_4).expect("not parallel");
        assert!((v - Vector3::new(1.0, 0.0, 1.0).normalize()).norm() < 1e-15);
        assert!(toward(&Vector3::z(), &-Vector3::z(), 1.0).is_none());
        assert_eq!(angle(&Vector3::z(), &-Vector3::z()), PI);
        let p = upward_perpendicular(&Vector3::z());
        assert_eq!(p, Vector3::x());
        let q = upward_perpendicular(&Vector3::x());
        assert_eq!(q, Vector3::z());
    }
}
