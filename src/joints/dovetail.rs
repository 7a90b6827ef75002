//! The sunrise dovetail of an `edgewise` contact (paper appendix C, "nejiri
//! arigata"): the side of the tail plate M lies on a face of the face plate
//! F along F's edge; M's tails go through F's thickness into notches cut
//! into F's edge side, and F's pins keep the rest of the joint volume.
//!
//! Every finger plane `C_j` contains the relative travel `d` of M and fans
//! about it (appendix C, steps 2 and 3): sliding along `d` is free, every
//! other direction locks. The tails stay inside M's slab (between its top
//! and bottom planes), so `d` may leave M's plane (the default domain is a
//! quarter sphere): the joint's shape follows it.

use super::construct::{
    centred_pattern, extent_along, flipped, offset, plane_spanned, side_plane, three_planes,
};
use super::{ContourEdit, JointContext, JointError, JointGeometry, Solid};
use crate::diagnostics::code;
use crate::geometry::{Plane, Point3, Vector3};
use crate::model::joint_params::{DovetailNames, DovetailParams};
use crate::model::measure::{deg, mm, too_large};
use crate::model::{JointKind, PlateGeometry, PlateId};
use crate::topology::{ContactGeometry, FaceRef};

/// The parameters' names, for the diagnostics that blame one.
const NAME: DovetailNames = DovetailParams::NAME;

/// A (top point, bottom point) pair of a contour edit.
type Pair = (Point3, Point3);

/// Builds the sunrise dovetail of an `edgewise` contact.
pub fn generate(ctx: &JointContext) -> Result<JointGeometry, JointError> {
    let r = roles(ctx)?;
    let (contact, gm, gf) = (ctx.contact, r.gm, r.gf);
    let sin_tol = ctx.tolerance.angle.sin().max(1e-9);
    let d = travel(ctx, &r, sin_tol)?;
    // Appendix C, initial parameters (their ranges are the schema's).
    let p = DovetailParams::from_checked(&ctx.joint.args);
    let (axis, centre) = (r.axis, contact.center);

    // Layout along â: n tails of width w with gap s, centred on the zone's
    // extent along the contact line (appendix C, "C: centre of the joint").
    let (lo, hi) = extent_along(&contact.zone, &centre, &axis);
    let length = hi - lo;
    let (tails, total) = centred_pattern(p.count, p.width, p.spacing, (lo + hi) / 2.0, 0.0);
    if total > length + 1e-9 {
        let pieces = if p.count == 1 {
            format!("1 finger of {}", mm(p.width))
        } else {
            format!(
                "{} fingers of {} with {} spacing",
                p.count,
                mm(p.width),
                mm(p.spacing)
            )
        };
        return Err(JointError::new(
            code::JOINT_TOO_LARGE,
            too_large(&pieces, p.count, total, "edge", length),
        )
        .at(blamed(ctx))
        .note("use fewer or narrower fingers, or less spacing"));
    }

    let fingers = finger_planes(&tails, &centre, &axis, &d, p.spread)?;
    let (m_points, f_points) = corners(&r, &fingers, p.count, p.clearance)?;
    check_widths(&m_points, &f_points, &centre, &axis, p.count, p.clearance)?;

    let mut geometry = JointGeometry::new(JointKind::Dovetail);
    for k in 0..p.count {
        let tail = &m_points[4 * k..4 * k + 4];
        geometry.add.push((r.male, ruled(tail)));
        let notch = &f_points[4 * k..4 * k + 4];
        geometry.subtract.push((r.female, ruled(notch)));
    }
    let m_points = in_loop_order(gm, r.side_m, &axis, m_points);
    let f_points = in_loop_order(gf, r.side_f, &axis, f_points);
    // Exactly within: a point a hair beyond the end of the side would fold
    // the outline back over the plate's corner.
    let noise = 1e-7;
    within_side(gm, r.side_m, &m_points, "tail plate", p.spread, noise)?;
    within_side(gf, r.side_f, &f_points, "face plate", p.spread, noise)?;
    geometry.edits.push((
        r.male,
        ContourEdit::Outline {
            side: r.side_m,
            points: m_points,
        },
    ));
    geometry.edits.push((
        r.female,
        ContourEdit::Outline {
            side: r.side_f,
            points: f_points,
        },
    ));
    Ok(geometry)
}

fn degenerate(m: String) -> JointError {
    JointError::new(code::DEGENERATE_JOINT, m)
}

fn insertion(m: String) -> JointError {
    JointError::new(code::INSERTION_NOT_FOLLOWED, m)
        .note("move the tail plate down onto the face plate, or down and inwards over its edge (the `edgewise` default domain)")
}

/// The plates of the contact in their roles, and the faces and sides the
/// joint is built on.
struct Roles<'a> {
    /// The tail plate M.
    male: PlateId,
    /// The face plate F.
    female: PlateId,
    gm: &'a PlateGeometry,
    gf: &'a PlateGeometry,
    /// M's contact side i.
    side_m: usize,
    /// F's edge side j.
    side_f: usize,
    /// F's near face (the one M stands on) and far face.
    f_near: Plane,
    f_far: Plane,
    /// F's edge side's plane.
    f_edge: Plane,
    /// M's inner face (towards F's interior).
    m_inner: Plane,
    /// â, the contact line's direction.
    axis: Vector3,
}

fn roles<'a>(ctx: &JointContext<'a>) -> Result<Roles<'a>, JointError> {
    let contact = ctx.contact;
    // Checked in this order (tail plate, faces, edge) so that each contact
    // type gets the first thing it lacks.
    let (male, along_edge) = match contact.geometry {
        ContactGeometry::Edgewise { male, edge, inward } => (male, Some((edge, inward))),
        ContactGeometry::SideToFace { male } => (male, None),
        ContactGeometry::FaceToFace
        | ContactGeometry::SideToSide { .. }
        | ContactGeometry::Intersecting { .. } => {
            return Err(degenerate(
                "the contact has no tail plate (a dovetail needs an `edgewise` contact)".into(),
            ));
        }
    };
    let female = ctx.other(male);
    let (gm, gf) = (ctx.geometry(male), ctx.geometry(female));
    let (face_m, face_f) = if male == contact.a {
        contact.faces
    } else {
        (contact.faces.1, contact.faces.0)
    };
    let FaceRef::Side(side_m) = face_m else {
        return Err(degenerate(
            "the tail plate touches the face plate with a hole's side, not an outline side".into(),
        ));
    };
    let (f_near, f_far, near_top) = match face_f {
        FaceRef::Top => (gf.top_plane, gf.bottom_plane, true),
        FaceRef::Bottom => (gf.bottom_plane, gf.top_plane, false),
        _ => {
            return Err(degenerate(
                "the face plate touches the tail plate with a side, not a face".into(),
            ));
        }
    };
    let Some((axis, inward)) = along_edge else {
        return Err(degenerate(
            "the contact has no edge direction (a dovetail needs an `edgewise` contact)".into(),
        ));
    };
    let sin_tol = ctx.tolerance.angle.sin().max(1e-9);
    let dist_tol = ctx.tolerance.distance.max(1e-6);

    // F's edge side j: the side of F's outline whose near-face edge carries
    // the zone's outer edge.
    let side_f = edge_side(
        gf,
        near_top,
        &contact.zone,
        &contact.center,
        &inward,
        &axis,
        ctx,
    )
    .ok_or_else(|| {
        degenerate(format!(
            "no side of the face plate runs along the contact zone's outer edge (within {})",
            mm(dist_tol)
        ))
    })?;
    let f_edge = side_plane(gf, side_f);

    let m_inner = if gm.top_plane.normal.dot(&inward) >= 0.0 {
        gm.top_plane
    } else {
        gm.bottom_plane
    };
    if m_inner.normal.dot(&inward).abs() < sin_tol {
        return Err(degenerate(
            "the tail plate's faces do not face the face plate's interior: they cannot bound the tails".into(),
        ));
    }
    Ok(Roles {
        male,
        female,
        gm,
        gf,
        side_m,
        side_f,
        f_near,
        f_far,
        f_edge,
        m_inner,
        axis,
    })
}

/// The relative travel d of M (the paper's v̂), refused where the tails
/// cannot follow it.
fn travel(ctx: &JointContext, r: &Roles, sin_tol: f64) -> Result<Vector3, JointError> {
    let d = ctx.travel(r.male);
    let along = d.cross(&r.axis).norm();
    if along < sin_tol {
        return Err(insertion(format!(
            "the tail plate travels along the joint's edge ({} off it): every finger plane would contain the edge, the planes are undefined",
            deg(along.clamp(0.0, 1.0).asin())
        )));
    }
    // Towards F, or along its faces (the closed hemisphere of the default
    // domain): a tail plate that slides along F's faces, inwards over its
    // edge, enters notches open at F's edge, which go through F's
    // thickness. Only a travel away from F cannot be followed.
    let crossing = -d.dot(&r.f_near.normal);
    if crossing < -sin_tol {
        return Err(insertion(format!(
            "the tail plate travels away from the face plate ({} out of its face): its tails would come through the face plate",
            deg((-crossing).clamp(-1.0, 1.0).asin())
        )));
    }
    // Inwards over the edge, never out of F's interior: M's inner face
    // would sweep through F.
    let over = d.dot(&r.m_inner.normal);
    if over < -sin_tol {
        return Err(insertion(format!(
            "the tail plate travels {} outwards across its own faces, from the face plate's interior: its inner face would cut through the face plate",
            deg((-over).clamp(-1.0, 1.0).asin())
        )));
    }
    Ok(d)
}

/// Steps 2 and 3: the finger planes C_j, j = 0..2n-1, two per tail, each
/// through the point E_j of the contact line at u_j and spanned by d and
/// â_c,j = R_d(θ_j)·â, θ_j = (π − α)/2 + j·α/(2n − 1): a fan from −α/2 to
/// +α/2 about the plane perpendicular to â. Each is oriented out of its
/// tail: the first plane of a tail faces −â, the second +â.
fn finger_planes(
    tails: &[(f64, f64)],
    centre: &Point3,
    axis: &Vector3,
    d: &Vector3,
    alpha: f64,
) -> Result<Vec<Plane>, JointError> {
    let planes = 2 * tails.len();
    let mut fingers: Vec<Plane> = Vec::with_capacity(planes);
    for j in 0..planes {
        let (a, b) = tails[j / 2];
        let u = if j % 2 == 0 { a } else { b };
        let e = centre + axis * u;
        let theta = (std::f64::consts::PI - alpha) / 2.0 + j as f64 * alpha / (planes - 1) as f64;
        let a_c = rotation(d, theta, axis);
        let mut c = plane_spanned(e, d, &a_c).ok_or_else(|| {
            insertion(format!(
                "finger plane {} is undefined: the travel lies along its direction",
                j + 1
            ))
        })?;
        let out = c.normal.dot(axis);
        if out.abs() < 1e-9 {
            return Err(degenerate(format!(
                "finger plane {} contains the joint's edge",
                j + 1
            )));
        }
        if (out > 0.0) != (j % 2 == 1) {
            c = flipped(&c);
        }
        fingers.push(c);
    }
    Ok(fingers)
}

/// The corners of the tails (M) and notches (F), each as top and bottom
/// point, four per tail. The tails shrink by clearance/2 on each lateral
/// face, the notches grow by as much (the brief's clearance rule).
fn corners(
    r: &Roles,
    fingers: &[Plane],
    n: usize,
    clearance: f64,
) -> Result<(Vec<Pair>, Vec<Pair>), JointError> {
    let (gm, gf) = (r.gm, r.gf);
    let m_planes: Vec<Plane> = fingers
        .iter()
        .map(|c| offset(c, -clearance / 2.0))
        .collect();
    let f_planes: Vec<Plane> = fingers.iter().map(|c| offset(c, clearance / 2.0)).collect();

    let corner = |a: &Plane, b: &Plane, c: &Plane, j: usize| {
        three_planes(a, b, c).ok_or_else(|| {
            degenerate(format!(
                "finger plane {} runs parallel to a face of the joint",
                j + 1
            ))
        })
    };
    // M's edit: per tail (root_a, tip_a, tip_b, root_b); root on F's near
    // face, tip on F's far face, top points on M's top plane.
    let mut m_points: Vec<Pair> = Vec::with_capacity(4 * n);
    let mut f_points: Vec<Pair> = Vec::with_capacity(4 * n);
    for k in 0..n {
        let (ca, cb) = (&m_planes[2 * k], &m_planes[2 * k + 1]);
        let m_pair = |near: &Plane, c: &Plane, j: usize| -> Result<Pair, JointError> {
            Ok((
                corner(&gm.top_plane, near, c, j)?,
                corner(&gm.bottom_plane, near, c, j)?,
            ))
        };
        m_points.push(m_pair(&r.f_near, ca, 2 * k)?);
        m_points.push(m_pair(&r.f_far, ca, 2 * k)?);
        m_points.push(m_pair(&r.f_far, cb, 2 * k + 1)?);
        m_points.push(m_pair(&r.f_near, cb, 2 * k + 1)?);
        // F's edit: per tail a notch (e_a, in_a, in_b, e_b); e on F's edge
        // side, in on M's inner face, top points on F's top plane.
        let (ca, cb) = (&f_planes[2 * k], &f_planes[2 * k + 1]);
        let f_pair = |bound: &Plane, c: &Plane, j: usize| -> Result<Pair, JointError> {
            Ok((
                corner(&gf.top_plane, bound, c, j)?,
                corner(&gf.bottom_plane, bound, c, j)?,
            ))
        };
        f_points.push(f_pair(&r.f_edge, ca, 2 * k)?);
        f_points.push(f_pair(&r.m_inner, ca, 2 * k)?);
        f_points.push(f_pair(&r.m_inner, cb, 2 * k + 1)?);
        f_points.push(f_pair(&r.f_edge, cb, 2 * k + 1)?);
    }
    Ok((m_points, f_points))
}

/// The first of the layout's parameters that was written (the fit check's
/// diagnostic points at it), else `width`.
fn blamed(ctx: &JointContext) -> &'static str {
    [NAME.count, NAME.width, NAME.spacing]
        .into_iter()
        .find(|p| ctx.given(p))
        .unwrap_or(NAME.width)
}

/// Appendix C, step 2: `a` rotated by `theta` about the unit axis `v`, by
/// the paper's matrix R(θ).
fn rotation(v: &Vector3, theta: f64, a: &Vector3) -> Vector3 {
    let (c, s) = (theta.cos(), theta.sin());
    let (v1, v2, v3) = (v.x, v.y, v.z);
    let rows = [
        Vector3::new(
            v1 * v1 * (1.0 - c) + c,
            v1 * v2 * (1.0 - c) - v3 * s,
            v1 * v3 * (1.0 - c) + v2 * s,
        ),
        Vector3::new(
            v1 * v2 * (1.0 - c) + v3 * s,
            v2 * v2 * (1.0 - c) + c,
            v2 * v3 * (1.0 - c) - v1 * s,
        ),
        Vector3::new(
            v1 * v3 * (1.0 - c) - v2 * s,
            v2 * v3 * (1.0 - c) + v1 * s,
            v3 * v3 * (1.0 - c) + c,
        ),
    ];
    Vector3::new(rows[0].dot(a), rows[1].dot(a), rows[2].dot(a))
}

/// The side of F whose edge on F's near face carries the zone's outer edge
/// (the zone's points farthest outwards): among the sides running along
/// `axis` whose edge line holds those points, the one nearest the zone's
/// centre.
fn edge_side(
    gf: &PlateGeometry,
    near_top: bool,
    zone: &[Point3],
    centre: &Point3,
    inward: &Vector3,
    axis: &Vector3,
    ctx: &JointContext,
) -> Option<usize> {
    let tol = ctx.tolerance.distance.max(1e-6);
    let sin_tol = ctx.tolerance.angle.sin().max(1e-9);
    let depth = |p: &Point3| (p - centre).dot(inward);
    let outermost = zone.iter().map(depth).fold(f64::INFINITY, f64::min);
    let outer: Vec<&Point3> = zone
        .iter()
        .filter(|p| depth(p) <= outermost + tol)
        .collect();
    if outer.is_empty() {
        return None;
    }
    let near = if near_top { &gf.top } else { &gf.bottom };
    let m = near.len();
    let mut best: Option<(f64, usize)> = None;
    for k in 0..m {
        let (p, q) = (near[k], near[(k + 1) % m]);
        let Some(dir) = (q - p).try_normalize(1e-12) else {
            continue;
        };
        if dir.cross(axis).norm() > sin_tol {
            continue;
        }
        let off_line = |x: &Point3| (x - p).cross(&dir).norm();
        if outer.iter().any(|x| off_line(x) > tol) {
            continue;
        }
        // Distance from the zone's centre, projected on the edge line, to
        // the segment.
        let t = (centre - p).dot(&dir);
        let len = (q - p).norm();
        let gap = (-t).max(t - len).max(0.0);
        if best.is_none_or(|(g, _)| gap < g) {
            best = Some((gap, k));
        }
    }
    best.map(|(_, k)| k)
}

/// The prism of one tail or notch, ruled between its top and bottom quads.
fn ruled(points: &[Pair]) -> Solid {
    let top: Vec<Point3> = points.iter().map(|p| p.0).collect();
    let bottom: Vec<Point3> = points.iter().map(|p| p.1).collect();
    Solid::ruled(&top, &bottom)
}

/// Every tail keeps a width and every pin of F between two notches a width
/// at each corner of the joint (top and bottom of each plate, both faces of
/// F or both faces of M): a spread too large for the width or the spacing,
/// or a clearance too large, leaves none.
fn check_widths(
    m_points: &[Pair],
    f_points: &[Pair],
    centre: &Point3,
    axis: &Vector3,
    n: usize,
    clearance: f64,
) -> Result<(), JointError> {
    let at = |p: &Point3| (p - centre).dot(axis);
    let min_width = 1e-6;
    let corners = ["at F's near face", "at F's far face"];
    for k in 0..n {
        let t = &m_points[4 * k..4 * k + 4];
        // (root_a, root_b) and (tip_a, tip_b), on M's top and bottom.
        for (r, (a, b)) in [(t[0], t[3]), (t[1], t[2])].into_iter().enumerate() {
            for (face, (pa, pb)) in [("top", (a.0, b.0)), ("bottom", (a.1, b.1))] {
                let width = at(&pb) - at(&pa);
                if width < min_width {
                    return Err(JointError::new(
                        code::DEGENERATE_JOINT,
                        format!(
                            "tail {} is {} wide on the tail plate's {face} face {}{}: the spread leaves it no width",
                            k + 1,
                            mm(width),
                            corners[r],
                            if clearance > 0.0 {
                                format!(" (after a clearance of {})", mm(clearance))
                            } else {
                                String::new()
                            }
                        ),
                    )
                    .at(NAME.spread)
                    .note("use a smaller spread, wider fingers or less clearance"));
                }
            }
        }
    }
    let sides = ["on the face plate's edge", "at the tail plate's inner face"];
    for k in 0..n.saturating_sub(1) {
        let (this, next) = (&f_points[4 * k..4 * k + 4], &f_points[4 * k + 4..4 * k + 8]);
        // (e_b, e_a') and (in_b, in_a'), on F's top and bottom.
        for (r, (b, a)) in [(this[3], next[0]), (this[2], next[1])]
            .into_iter()
            .enumerate()
        {
            for (face, (pb, pa)) in [("top", (b.0, a.0)), ("bottom", (b.1, a.1))] {
                let width = at(&pa) - at(&pb);
                if width < min_width {
                    return Err(JointError::new(
                        code::DEGENERATE_JOINT,
                        format!(
                            "the pin between tails {} and {} is {} wide on the face plate's {face} face {}: the spread leaves it no width",
                            k + 1,
                            k + 2,
                            mm(width),
                            sides[r]
                        ),
                    )
                    .at(NAME.spacing)
                    .note("use more spacing, a smaller spread or less clearance"));
                }
            }
        }
    }
    Ok(())
}

/// The joint's points in the running order of side `side` (from `top[side]`
/// to `top[side + 1]`): they are built along `axis`.
fn in_loop_order(
    g: &PlateGeometry,
    side: usize,
    axis: &Vector3,
    mut points: Vec<Pair>,
) -> Vec<Pair> {
    let m = g.top.len();
    if (g.top[(side + 1) % m] - g.top[side]).dot(axis) < 0.0 {
        points.reverse();
    }
    points
}

/// Every point lies within the side's extent, top points along its top
/// edge, bottom points along its bottom edge: a finger plane that leaves
/// the side before reaching the plate's far face (too large a spread, or a
/// tail too close to the end of the edge) is a joint too large.
fn within_side(
    g: &PlateGeometry,
    side: usize,
    points: &[Pair],
    plate: &str,
    alpha: f64,
    tol: f64,
) -> Result<(), JointError> {
    let m = g.top.len();
    let j = (side + 1) % m;
    for (face, start, end, top) in [
        ("top", g.top[side], g.top[j], true),
        ("bottom", g.bottom[side], g.bottom[j], false),
    ] {
        let len = (end - start).norm();
        let Some(dir) = (end - start).try_normalize(1e-12) else {
            continue;
        };
        let worst = points
            .iter()
            .map(|p| {
                let t = (if top { p.0 } else { p.1 } - start).dot(&dir);
                (-t).max(t - len)
            })
            .fold(f64::NEG_INFINITY, f64::max);
        if worst > tol {
            return Err(JointError::new(
                code::JOINT_TOO_LARGE,
                format!(
                    "the fan of finger planes (spread {}) leaves the {plate}'s side: on its {face} face a tail reaches {} beyond the end of the edge",
                    deg(alpha),
                    mm(worst)
                ),
            )
            .at(NAME.spread)
            .note("use a smaller spread, fewer or narrower fingers, or less spacing"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::Code;
    use crate::joints::PlateContours;
    use crate::joints::testkit::{
        Built, build, contact, cuboid, joint, plate, sweep_penetration, table,
    };
    use crate::mesh::Mesh;
    use crate::model::ContactType;

    /// Thickness of both plates of the hand-made pairs.
    const T: f64 = 20.0;
    /// The sweeps: far enough along any tested travel for the tails to
    /// leave F (its 20 mm at 25° off the normal), in 3 mm steps.
    const TRAVEL: f64 = 24.0;
    const STEPS: usize = 8;

    /// A box corner: the floor F (index 0) and the wall M (index 1)
    /// standing on F along F's edge y = 0, M's outer face flush with it.
    fn box_corner(length: f64) -> (PlateGeometry, PlateGeometry) {
        (
            cuboid([0.0, 0.0, 0.0], [length, 400.0, T]),
            cuboid([0.0, 0.0, T], [length, T, 300.0]),
        )
    }

    /// The wall leaning inwards over the floor at `lean` from it (90° is
    /// upright), its side on F's top cut horizontal, F's edge side bevelled
    /// to lie flush with M's outer face.
    fn leaning(lean: f64) -> (PlateGeometry, PlateGeometry) {
        let back = T / lean.tan();
        let f = plate(crate::model::plate::loft(
            vec![
                Point3::new(0.0, 0.0, T),
                Point3::new(600.0, 0.0, T),
                Point3::new(600.0, 400.0, T),
                Point3::new(0.0, 400.0, T),
            ],
            vec![
                Point3::new(0.0, -back, 0.0),
                Point3::new(600.0, -back, 0.0),
                Point3::new(600.0, 400.0, 0.0),
                Point3::new(0.0, 400.0, 0.0),
            ],
        ));
        let rise = 300.0 - T;
        let run = rise / lean.tan();
        let outer = vec![
            Point3::new(0.0, 0.0, T),
            Point3::new(600.0, 0.0, T),
            Point3::new(600.0, run, 300.0),
            Point3::new(0.0, run, 300.0),
        ];
        let foot = Vector3::new(0.0, T / lean.sin(), 0.0);
        let inner = outer.iter().map(|p| p + foot).collect();
        let m = plate(crate::model::plate::loft(outer, inner));
        (f, m)
    }

    /// Down onto F and `beta` inwards over its edge (+y), inside the
    /// `edgewise` quarter sphere.
    fn down_inwards(beta: f64) -> Vector3 {
        Vector3::new(0.0, beta.sin(), -beta.cos())
    }

    fn dovetail(extra: &[(&'static str, f64)]) -> crate::model::Joint {
        let mut args = vec![
            ("count", 2.0),
            ("width", 40.0),
            ("spacing", 20.0),
            ("spread", 20f64.to_radians()),
        ];
        for (k, v) in extra {
            args.retain(|(n, _)| n != k);
            args.push((*k, *v));
        }
        joint(JointKind::Dovetail, &args)
    }

    /// The cross-section of the joint volume perpendicular to the edge
    /// (x): its area and its centroid's offset (y, z) from the contact line.
    struct Section {
        area: f64,
        dy: f64,
        dz: f64,
    }

    /// Closed-form volumes of the tails and of the notches, for an edge
    /// along x and a travel `(0, sin β, −cos β)`: the finger plane j cuts a
    /// line along x through a point offset (Δy, Δz) from the contact line
    /// at `u_j − cot θ_j (cos β Δy + sin β Δz)` (appendix C, steps 2–3,
    /// solved by hand), so a tail's width is affine over the section and its
    /// volume is the section's area times its width at the centroid; the
    /// clearance moves each plane's intercept by `(c/2) / sin θ_j`.
    fn analytic(
        section: &Section,
        beta: f64,
        n: usize,
        w: f64,
        alpha: f64,
        clearance: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let theta =
            |j: usize| (std::f64::consts::PI - alpha) / 2.0 + j as f64 * alpha / (2 * n - 1) as f64;
        let lean = beta.cos() * section.dy + beta.sin() * section.dz;
        let mut tails = Vec::new();
        let mut notches = Vec::new();
        for k in 0..n {
            let (ta, tb) = (theta(2 * k), theta(2 * k + 1));
            let width = w - (1.0 / tb.tan() - 1.0 / ta.tan()) * lean;
            let grow = clearance / 2.0 * (1.0 / ta.sin() + 1.0 / tb.sin());
            tails.push(section.area * (width - grow));
            notches.push(section.area * (width + grow));
        }
        (tails, notches)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0)
    }

    /// F's near face (the one M stands on) and M's normal.
    fn near_face(b: &Built, f: &PlateGeometry) -> Plane {
        match b.contact.faces.0 {
            FaceRef::Top => f.top_plane,
            _ => f.bottom_plane,
        }
    }

    fn unit_normal(m: &Mesh, t: &[u32; 3]) -> Vector3 {
        let [a, b, c] = t.map(|i| m.vertices[i as usize]);
        (b - a).cross(&(c - a)).normalize()
    }

    /// Every face of the joint that is neither on one of M's faces nor on
    /// one of F's faces (the tails' and the notches' lateral faces) contains
    /// `d`; returns how many triangles of M and of F were checked.
    fn lateral_faces_contain(
        b: &Built,
        f: &PlateGeometry,
        m: &PlateGeometry,
        d: &Vector3,
        extent: f64,
    ) -> (usize, usize) {
        let near = near_face(b, f);
        let on_faces = |n: &Vector3| {
            n.dot(&f.normal).abs() > 1.0 - 1e-9 || n.dot(&m.normal).abs() > 1.0 - 1e-9
        };
        let mut tails = 0;
        for t in &b.meshes[1].triangles {
            let below = t
                .iter()
                .all(|&i| near.signed_distance(&b.meshes[1].vertices[i as usize]) < 1e-9);
            let n = unit_normal(&b.meshes[1], t);
            if below && !on_faces(&n) {
                assert!(n.dot(d).abs() < 1e-9, "a tail face has normal {n:?}");
                tails += 1;
            }
        }
        let mut notches = 0;
        for t in &b.meshes[0].triangles {
            let [p, q, r] = t.map(|i| b.meshes[0].vertices[i as usize]);
            let centroid = Point3::from((p.coords + q.coords + r.coords) / 3.0);
            let along = (centroid - b.contact.center).dot(&Vector3::x()).abs();
            let n = unit_normal(&b.meshes[0], t);
            if along < extent && !on_faces(&n) {
                assert!(n.dot(d).abs() < 1e-9, "a notch face has normal {n:?}");
                notches += 1;
            }
        }
        (tails, notches)
    }

    /// The checks every case shares: closed meshes, the volumes each plate
    /// gains or loses against the closed forms, the tails and notches as
    /// solids, the lateral faces along `d`, and the sweep along `d`.
    fn check(
        b: &Built,
        f: &PlateGeometry,
        m: &PlateGeometry,
        d: &Vector3,
        (tails, notches): (Vec<f64>, Vec<f64>),
    ) {
        for mesh in &b.meshes {
            assert!(mesh.is_closed());
            assert!(mesh.volume() > 0.0);
        }
        let gained = b.meshes[1].volume() - b.before[1].volume();
        let lost = b.before[0].volume() - b.meshes[0].volume();
        let (tv, nv): (f64, f64) = (tails.iter().sum(), notches.iter().sum());
        assert!(close(gained, tv), "M gains {gained}, the tails are {tv}");
        assert!(close(lost, nv), "F loses {lost}, the notches are {nv}");
        assert_eq!(b.geometry.add.len(), tails.len());
        for ((p, solid), v) in b.geometry.add.iter().zip(&tails) {
            assert_eq!(*p, 1);
            assert!(close(solid.volume(), *v));
        }
        for ((p, solid), v) in b.geometry.subtract.iter().zip(&notches) {
            assert_eq!(*p, 0);
            assert!(close(solid.volume(), *v));
        }
        let n = tails.len();
        let (lt, ln) = lateral_faces_contain(b, f, m, d, 100.0);
        // Two triangles per lateral face, two lateral faces per tail.
        assert!(
            lt >= 4 * n && ln >= 4 * n,
            "{lt} tail and {ln} notch triangles"
        );
        // The tail plate is the moving one in these tests: its travel is d.
        assert!(
            sweep_penetration(&b.meshes[1], &b.meshes[0], &d.normalize(), TRAVEL, STEPS) < 1e-6,
            "the tail plate collides on its way in"
        );
    }

    fn collides(b: &Built, d: &Vector3) -> f64 {
        sweep_penetration(&b.meshes[1], &b.meshes[0], &d.normalize(), TRAVEL, STEPS)
    }

    fn max_shift(a: &PlateContours, b: &PlateContours) -> f64 {
        assert_eq!(a.top.len(), b.top.len());
        a.top
            .iter()
            .zip(&b.top)
            .chain(a.bottom.iter().zip(&b.bottom))
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max)
    }

    fn code_of(r: Result<Built, JointError>) -> (Code, String) {
        match r {
            Ok(_) => panic!("the joint was built"),
            Err(e) => (e.code, e.message),
        }
    }

    const UPRIGHT: Section = Section {
        area: T * T,
        dy: 0.0,
        dz: -T / 2.0,
    };

    #[test]
    fn a_box_corner_is_edgewise_with_the_wall_as_tail_plate() {
        let (f, m) = box_corner(600.0);
        let c = contact(&f, &m);
        assert_eq!(c.kind, ContactType::Edgewise);
        assert_eq!(c.male(), Some(1));
        assert_eq!(c.faces.0, FaceRef::Top);
        assert!((c.edge().unwrap() - Vector3::x()).norm() < 1e-12);
        assert!((c.inward().unwrap() - Vector3::y()).norm() < 1e-12);
    }

    #[test]
    fn orthogonal_pair_with_the_default_insertion() {
        let (f, m) = box_corner(600.0);
        let d = -Vector3::z();
        let b = build(&f, &m, &dovetail(&[]), 1, d).unwrap();
        let alpha = 20f64.to_radians();
        // Upright planes (they contain −z): every tail is w·t1·t2.
        let expected = analytic(&UPRIGHT, 0.0, 2, 40.0, alpha, 0.0);
        assert!(expected.0.iter().all(|v| close(*v, 40.0 * T * T)));
        check(&b, &f, &m, &d, expected);
        // The tails lock every other direction: sliding in horizontally
        // over the edge, down and outwards, or along the edge collides.
        assert!(collides(&b, &Vector3::y()) > 0.5);
        assert!(collides(&b, &Vector3::new(0.0, -0.4, -1.0)) > 0.1);
        assert!(collides(&b, &Vector3::new(1.0, 0.0, -1.0)) > 1.0);
        // The sunrise fan: the outermost planes lean by ±α/2, each tail is
        // wider at M's inner face than at its outer face.
        let tails = &b.geometry.add;
        for (_, s) in tails {
            let at = |y: f64| {
                let xs: Vec<f64> = s
                    .vertices
                    .iter()
                    .filter(|p| (p.y - y).abs() < 1e-9 && (p.z - T).abs() < 1e-9)
                    .map(|p| p.x)
                    .collect();
                xs.iter().fold(f64::NEG_INFINITY, |a, b| a.max(*b))
                    - xs.iter().fold(f64::INFINITY, |a, b| a.min(*b))
            };
            assert!(at(T) > at(0.0) + 1.0);
        }
    }

    #[test]
    fn the_joint_follows_a_tilted_insertion() {
        let (f, m) = box_corner(600.0);
        let beta = 25f64.to_radians();
        let d = down_inwards(beta);
        let b = build(&f, &m, &dovetail(&[]), 1, d).unwrap();
        let alpha = 20f64.to_radians();
        check(
            &b,
            &f,
            &m,
            &d,
            analytic(&UPRIGHT, beta, 2, 40.0, alpha, 0.0),
        );
        // Its shape changed…
        let upright = build(&f, &m, &dovetail(&[]), 1, -Vector3::z()).unwrap();
        assert!(max_shift(&b.contours[1], &upright.contours[1]) > 1.0);
        assert!(max_shift(&b.contours[0], &upright.contours[0]) > 1.0);
        // …so that straight down now collides, and the upright joint does
        // not let the plate come in along the tilted vector.
        assert!(collides(&b, &-Vector3::z()) > 0.1);
        assert!(collides(&upright, &d) > 0.1);
    }

    #[test]
    fn the_face_plate_moving_makes_the_same_joint() {
        let (f, m) = box_corner(600.0);
        let d = down_inwards(10f64.to_radians());
        let tail_moves = build(&f, &m, &dovetail(&[]), 1, d).unwrap();
        let face_moves = build(&f, &m, &dovetail(&[]), 0, -d).unwrap();
        assert_eq!(tail_moves.contours, face_moves.contours);
    }

    #[test]
    fn non_orthogonal_pair_leaning_at_70_degrees() {
        let lean = 70f64.to_radians();
        let (f, m) = leaning(lean);
        let c = contact(&f, &m);
        assert_eq!(c.kind, ContactType::Edgewise);
        assert_eq!(c.male(), Some(1));
        // The section is a parallelogram: F's thickness times M's foot;
        // its centroid lies back under the contact line by t2/2 · cot φ.
        let section = Section {
            area: T * T / lean.sin(),
            dy: -T / 2.0 / lean.tan(),
            dz: -T / 2.0,
        };
        let alpha = 20f64.to_radians();
        for beta in [0.0, 25f64.to_radians()] {
            let d = down_inwards(beta);
            let b = build(&f, &m, &dovetail(&[]), 1, d).unwrap();
            check(
                &b,
                &f,
                &m,
                &d,
                analytic(&section, beta, 2, 40.0, alpha, 0.0),
            );
            assert!(collides(&b, &Vector3::y()) > 0.5);
            let other = down_inwards(25f64.to_radians() - beta);
            assert!(collides(&b, &other) > 0.1);
        }
    }

    #[test]
    fn under_a_ceiling_the_face_plates_bottom_is_the_near_face() {
        let f = cuboid([0.0, 0.0, 280.0], [600.0, 400.0, 300.0]);
        let m = cuboid([0.0, 0.0, 0.0], [600.0, T, 280.0]);
        let c = contact(&f, &m);
        assert_eq!(
            (c.kind, c.faces.0),
            (ContactType::Edgewise, FaceRef::Bottom)
        );
        let d = Vector3::z();
        let b = build(&f, &m, &dovetail(&[("count", 3.0)]), 1, d).unwrap();
        for mesh in &b.meshes {
            assert!(mesh.is_closed());
        }
        let gained = b.meshes[1].volume() - b.before[1].volume();
        let lost = b.before[0].volume() - b.meshes[0].volume();
        assert!(close(gained, 3.0 * 40.0 * T * T) && close(lost, gained));
        assert!(sweep_penetration(&b.meshes[1], &b.meshes[0], &d, TRAVEL, STEPS) < 1e-6);
        assert!(collides(&b, &Vector3::y()) > 0.5);
    }

    #[test]
    fn clearance_opens_every_mating_face() {
        let (f, m) = box_corner(600.0);
        let beta = 25f64.to_radians();
        let d = down_inwards(beta);
        let c = 1.0;
        let b = build(&f, &m, &dovetail(&[("clearance", c)]), 1, d).unwrap();
        let alpha = 20f64.to_radians();
        let (tails, notches) = analytic(&UPRIGHT, beta, 2, 40.0, alpha, c);
        // What F loses and M does not gain is the clearance times the
        // lateral faces' area: 2n faces of t1·t2 / sin θ_j each, here
        // between 4·400 and 4·400 / cos(α/2) mm³ per mm of clearance.
        let gap: f64 = notches.iter().sum::<f64>() - tails.iter().sum::<f64>();
        assert!(gap >= 4.0 * T * T * c && gap <= 4.0 * T * T * c / (alpha / 2.0).cos());
        let net = (b.meshes[1].volume() - b.before[1].volume())
            + (b.meshes[0].volume() - b.before[0].volume());
        assert!(close(-net, gap), "net change {net}, expected {}", -gap);
        check(&b, &f, &m, &d, (tails, notches));
    }

    #[test]
    fn a_pattern_longer_than_the_edge_is_too_large() {
        let (f, m) = box_corner(120.0);
        let r = build(&f, &m, &dovetail(&[("count", 3.0)]), 1, -Vector3::z());
        assert_eq!(
            code_of(r),
            (
                code::JOINT_TOO_LARGE,
                "3 fingers of 40 mm with 20 mm spacing need 160 mm; the edge is 120 mm long: too large by 33%"
                    .to_string()
            )
        );
    }

    #[test]
    fn a_fan_leaving_the_edge_is_too_large() {
        // The pattern just fits the 100 mm edge on the contact line, but the
        // outermost planes lean outwards by α/2 towards M's inner face.
        let (f, m) = box_corner(100.0);
        let (c, msg) = code_of(build(&f, &m, &dovetail(&[]), 1, -Vector3::z()));
        assert_eq!(c, code::JOINT_TOO_LARGE);
        let reach = T / 2.0 * (10f64.to_radians()).tan();
        assert!(msg.contains(&format!("reaches {}", mm(reach))), "{msg}");
        // However small the spread, nothing is clipped…
        let (c, msg) = code_of(build(
            &f,
            &m,
            &dovetail(&[("spread", 1e-3)]),
            1,
            -Vector3::z(),
        ));
        assert_eq!(c, code::JOINT_TOO_LARGE);
        assert!(msg.contains("reaches 0.005 mm"), "{msg}");
        // …and a slightly longer edge takes the fan.
        let (f, m) = box_corner(104.0);
        assert!(build(&f, &m, &dovetail(&[]), 1, -Vector3::z()).is_ok());
    }

    #[test]
    fn a_spread_that_leaves_no_width_is_degenerate() {
        let (f, m) = box_corner(600.0);
        let down = -Vector3::z();
        // A narrow tail under a wide spread closes up across M's thickness.
        let narrow = dovetail(&[
            ("count", 1.0),
            ("width", 2.0),
            ("spread", 80f64.to_radians()),
        ]);
        let (c, msg) = code_of(build(&f, &m, &narrow, 1, down));
        assert_eq!(c, code::DEGENERATE_JOINT);
        assert!(msg.starts_with("tail 1 is -"), "{msg}");
        // Without spacing, the pins between tails close up on one side.
        let (c, msg) = code_of(build(&f, &m, &dovetail(&[("spacing", 0.0)]), 1, down));
        assert_eq!(c, code::DEGENERATE_JOINT);
        assert!(msg.contains("the pin between tails 1 and 2"), "{msg}");
        // A clearance wider than the tails.
        let (c, msg) = code_of(build(&f, &m, &dovetail(&[("clearance", 40.0)]), 1, down));
        assert_eq!(c, code::DEGENERATE_JOINT);
        assert!(msg.contains("clearance of 40 mm"), "{msg}");
    }

    #[test]
    fn a_travel_the_fingers_cannot_contain_is_refused() {
        let (f, m) = box_corner(600.0);
        let j = dovetail(&[]);
        for (d, says) in [
            (Vector3::x(), "along the joint's edge"),
            (Vector3::z(), "away from the face plate"),
            (
                Vector3::new(0.0, -0.4, -1.0),
                "outwards across its own faces",
            ),
        ] {
            let (c, msg) = code_of(build(&f, &m, &j, 1, d));
            assert_eq!(c, code::INSERTION_NOT_FOLLOWED);
            assert!(msg.contains(says), "{msg}");
        }
    }

    #[test]
    fn a_travel_along_the_face_plate_over_its_edge_slides_the_tails_in() {
        // The wall pushed horizontally over the floor's edge (as the last
        // wall of a box closes between two others): parallel to the floor's
        // faces, the tails enter notches open at its edge.
        let (f, m) = box_corner(600.0);
        let d = Vector3::y();
        let b = build(&f, &m, &dovetail(&[]), 1, d).expect("the joint follows the travel");
        assert!(b.meshes.iter().all(Mesh::is_closed));
        let gained = b.meshes[1].volume() - b.before[1].volume();
        let lost = b.before[0].volume() - b.meshes[0].volume();
        assert!(gained > 0.0 && close(lost, gained), "{gained} {lost}");
        assert!(collides(&b, &d) < 1e-6, "the tails collide on their way in");
        // Lowered instead, the fanned finger planes catch on the pins.
        assert!(collides(&b, &-Vector3::z()) > 0.5);
    }

    #[test]
    fn contours_of_a_box_corner() {
        let (f, m) = box_corner(600.0);
        let b = build(&f, &m, &joint(JointKind::Dovetail, &[]), 1, -Vector3::z()).unwrap();
        insta::assert_snapshot!(table(
            &b.contours,
            &["face plate F (floor)", "tail plate M (wall)"]
        ));
    }
}
