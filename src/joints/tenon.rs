//! The through-tenon joint of a `side_to_face` contact (paper appendix B,
//! "Parametrization of the through-tenon joint"): `count` tenons grown from
//! the contact side of the tenon plate M into mortises cut through the face
//! of the mortise plate F, shaped by the step's insertion vector.
//!
//! The paper builds the joint in two construction frames (step 1) and
//! scales the insertion vector so that a root point moved along it reaches
//! the far face (steps 2, 7, 8), with the offset `S_φ` of a plate that does
//! not stand at a right angle on the other (step 6). Here every vertex is
//! the meeting point of three planes (a lateral face, a face of M, a face of
//! F), which gives the sheared case (an insertion tilted in M's plane) and
//! the non-orthogonal case (M leaning on F at the dihedral angle φ of step
//! 4) exactly, with planar faces by construction.
//!
//! - M's side gets the tenons as a [`ContourEdit::Outline`];
//! - F gets one [`ContourEdit::Hole`] per tenon (a mortise whose lateral
//!   faces contain the travel direction, so a tilted insertion shears it),
//!   or a [`ContourEdit::Pocket`] for a stub tenon (`length` shorter than
//!   F's thickness along the insertion).

use super::construct::{
    centred_pattern, extent_along, flipped, line_plane, offset, plane_spanned, project_out,
    side_plane,
};
use super::{ContourEdit, JointContext, JointError, JointGeometry, Solid};
use crate::diagnostics::code;
use crate::geometry::intersect::{point_ring_distance, segment_distance};
use crate::geometry::polygon::{contains, newell_normal};
use crate::geometry::{Frame, Plane, Point2, Point3, Vector3};
use crate::model::joint_params::{TenonNames, TenonParams};
use crate::model::measure::{mm, too_large};
use crate::model::plate::HoleLoops;
use crate::model::{JointKind, PlateGeometry, PlateId};
use crate::topology::{ContactGeometry, FaceRef};

/// The parameters' names, for the diagnostics that blame one.
const NAME: TenonNames = TenonParams::NAME;

/// Lengths closer than this are equal (mm): rounding, not geometry.
const EPS: f64 = 1e-6;

/// The two plates of the contact in their roles.
struct Roles<'a> {
    /// The tenon plate M (the contact's `male`).
    male: PlateId,
    /// M's geometry.
    gm: &'a PlateGeometry,
    /// The mortise plate F's geometry.
    gf: &'a PlateGeometry,
    /// M's side that lies on F.
    side: usize,
    /// Whether F's near face (the one M stands on) is its top.
    near_top: bool,
}

fn roles<'a>(ctx: &JointContext<'a>) -> Result<Roles<'a>, JointError> {
    let c = ctx.contact;
    let wrong = || {
        JointError::new(
            code::DEGENERATE_JOINT,
            format!(
                "a tenon joint needs a side of one plate lying on a face of the other; this contact is `{}`",
                c.kind.as_str()
            ),
        )
        .note("use the joint of the contact's type, or discard the contact")
    };
    let male = match c.geometry {
        ContactGeometry::SideToFace { male } | ContactGeometry::Edgewise { male, .. } => male,
        ContactGeometry::FaceToFace
        | ContactGeometry::SideToSide { .. }
        | ContactGeometry::Intersecting { .. } => return Err(wrong()),
    };
    let (fm, ff) = if male == c.a {
        c.faces
    } else {
        (c.faces.1, c.faces.0)
    };
    let FaceRef::Side(side) = fm else {
        return Err(wrong());
    };
    let near_top = match ff {
        FaceRef::Top => true,
        FaceRef::Bottom => false,
        _ => return Err(wrong()),
    };
    let gm = ctx.geometry(male);
    if side >= gm.top.len() {
        return Err(wrong());
    }
    Ok(Roles {
        male,
        gm,
        gf: ctx.geometry(ctx.other(male)),
        side,
        near_top,
    })
}

/// The direction in which M travels into F (paper appendix B, steps 2–3:
/// the insertion vector's projections into the `x₁y₁` and `x₁z₁` planes of
/// M's construction frame, `z₁ = n̂₁`). Within `tolerance.angle` of M's
/// plane it is projected into it (a sheared tenon); beyond, it is kept as
/// it is and the tenon is chamfered (see [`generate`]).
fn travel_in_plane(ctx: &JointContext, r: &Roles, near: &Plane) -> Result<Vector3, JointError> {
    let v = ctx.travel(r.male);
    let n1 = r.gm.normal;
    let out_of_plane = v.dot(&n1).clamp(-1.0, 1.0).asin().abs();
    let not_followed = |message: String| JointError::new(code::INSERTION_NOT_FOLLOWED, message);
    if out_of_plane > ctx.tolerance.angle {
        return check_entry(ctx, v, near);
    }
    let d = project_out(&v, &n1)
        .ok_or_else(|| not_followed("the insertion runs along the tenon plate's normal".into()))?;
    check_entry(ctx, d, near)
}

/// `d` if it enters F through its near face.
fn check_entry(ctx: &JointContext, d: Vector3, near: &Plane) -> Result<Vector3, JointError> {
    let not_followed = |message: String| JointError::new(code::INSERTION_NOT_FOLLOWED, message);
    // The tenons enter F through its near face, whose outward normal points
    // out of F towards M.
    let entry = (-d.dot(&near.normal)).clamp(-1.0, 1.0).asin();
    let deg = |a: f64| format!("{:.1}°", a.to_degrees().abs());
    if entry <= ctx.tolerance.angle {
        let message = if entry < -ctx.tolerance.angle {
            format!(
                "the tenon plate travels away from the mortise plate ({} out of its face); the tenons cannot enter their mortises",
                deg(entry)
            )
        } else {
            format!(
                "the insertion runs {} from the mortise plate's faces; the tenons must enter the face they stand on",
                deg(entry)
            )
        };
        return Err(not_followed(message)
            .note("insert the tenon plate across the mortise plate's faces, e.g. along the mortise plate's normal"));
    }
    Ok(d)
}

/// The point common to three planes, or the error of a degenerate joint.
fn corner(a: &Plane, b: &Plane, c: &Plane) -> Result<Point3, JointError> {
    super::construct::three_planes(a, b, c).ok_or_else(|| {
        JointError::new(
            code::DEGENERATE_JOINT,
            "two faces of a tenon are parallel: the insertion runs along the tenon plate's side",
        )
    })
}

/// One tenon and its mortise: four-vertex loops matched vertex by vertex,
/// in the order (top face of M at the tenon's start, top at its end,
/// bottom at its end, bottom at its start).
struct Piece {
    /// The tenon's root footprint, on M's side.
    root: [Point3; 4],
    /// The tenon's tip footprint (F's far face, or the stub's depth).
    tip: [Point3; 4],
    /// The mortise's loop on F's near face.
    near: [Point3; 4],
    /// The mortise's loop on F's far face (through) or at the stub's depth.
    deep: [Point3; 4],
}

/// M's contact side (step 1): its top edge from `t0` along ŷ₁ = â, and its
/// bottom edge from `b0` to `b1`, found at `bu0` and `bu1` along â.
struct Side {
    t0: Point3,
    b0: Point3,
    b1: Point3,
    a_hat: Vector3,
    /// The top edge's length.
    length: f64,
    bu0: f64,
    bu1: f64,
}

impl Side {
    /// The point of the side's top edge at `u` along â.
    fn root_top(&self, u: f64) -> Point3 {
        self.t0 + self.a_hat * u
    }

    /// The point of the side's bottom edge in the section at `u` along â.
    fn root_bot(&self, u: f64) -> Point3 {
        self.b0 + (self.b1 - self.b0) * ((u - self.bu0) / (self.bu1 - self.bu0))
    }
}

/// Builds the joint (paper appendix B).
pub fn generate(ctx: &JointContext) -> Result<JointGeometry, JointError> {
    let r = roles(ctx)?;
    let (gm, gf) = (r.gm, r.gf);
    let m = gm.top.len();
    let (i, j) = (r.side, (r.side + 1) % m);

    // Step 1 (construction planes): ŷ₁ = â along M's contact side (its top
    // edge, as M's loop runs), ẑ₁ = n̂₁ (M's normal), ẑ₂ = n̂₂ (F's near face).
    let (t0, t1, b0, b1) = (gm.top[i], gm.top[j], gm.bottom[i], gm.bottom[j]);
    let edge = t1 - t0;
    let a_hat = edge
        .try_normalize(1e-12)
        .ok_or_else(|| degenerate("the tenon plate's contact side has no length".into()))?;
    let side = Side {
        t0,
        b0,
        b1,
        a_hat,
        length: edge.norm(),
        bu0: (b0 - t0).dot(&a_hat),
        bu1: (b1 - t0).dot(&a_hat),
    };
    let (near, far) = if r.near_top {
        (gf.top_plane, gf.bottom_plane)
    } else {
        (gf.bottom_plane, gf.top_plane)
    };
    let root_plane = side_plane(gm, i);

    let p = params(ctx)?;
    let d = travel_in_plane(ctx, &r, &near)?;
    let (pieces, centre) = layout(ctx, &side, &p)?;
    let (tip_plane, stub) = tip(ctx, &side, &d, &near, &far, centre + p.shift, p.length)?;
    let (built, chamfered, across) = cut(
        ctx,
        gm,
        &side,
        &d,
        &p,
        &pieces,
        &root_plane,
        &near,
        &tip_plane,
    )?;
    check_tips(ctx, gm, &side, &p, &built, chamfered, across)?;
    check_inside_face(ctx, gf, r.near_top, stub, &built)?;
    Ok(geometry(ctx, &r, &built, stub))
}

fn degenerate(message: String) -> JointError {
    JointError::new(code::DEGENERATE_JOINT, message)
}

/// The parameters (appendix B, initial parameters), refused where no tenon
/// can be made of them (their single ranges are the schema's).
fn params(ctx: &JointContext) -> Result<TenonParams, JointError> {
    let p = TenonParams::from_checked(&ctx.joint.args);
    if p.end_width > p.width + EPS {
        return Err(degenerate(format!(
            "a tenon {} wide at its end and {} at its root widens towards its tip and cannot be inserted",
            mm(p.end_width),
            mm(p.width)
        ))
        .at(NAME.end_width)
        .note("make `end_width` at most `width`"));
    }
    Ok(p)
}

/// The tenons' pattern along â, from M's corner `t0`: each tenon's start
/// and end, centred on the contact zone's extent (within the side's top and
/// bottom edges) and shifted; with the zone's centre.
fn layout(
    ctx: &JointContext,
    side: &Side,
    p: &TenonParams,
) -> Result<(Vec<(f64, f64)>, f64), JointError> {
    let (z_lo, z_hi) = extent_along(&ctx.contact.zone, &side.t0, &side.a_hat);
    let (bu0, bu1) = (side.bu0, side.bu1);
    if (bu1 - bu0).abs() < EPS {
        return Err(degenerate(
            "the bottom edge of the tenon plate's contact side has no length".into(),
        ));
    }
    let lo = z_lo.max(0.0).max(bu0.min(bu1));
    let hi = z_hi.min(side.length).min(bu0.max(bu1));
    let available = hi - lo;
    let centre = (z_lo + z_hi) / 2.0;
    let (count, w_s, spacing, shift, clearance) =
        (p.count, p.width, p.spacing, p.shift, p.clearance);
    let (pieces, total) = centred_pattern(count, w_s, spacing, centre, shift);
    let need = total + clearance;
    if need > available + EPS {
        let what = if count == 1 {
            format!("1 tenon of {}", mm(w_s))
        } else {
            format!("{count} tenons of {} with {} spacing", mm(w_s), mm(spacing))
        };
        let with = if clearance > 0.0 {
            format!(" and {} clearance", mm(clearance))
        } else {
            String::new()
        };
        let blame = if count > 1 && w_s + clearance <= available {
            NAME.count
        } else {
            NAME.width
        };
        return Err(JointError::new(
            code::JOINT_TOO_LARGE,
            too_large(
                &format!("{what}{with}"),
                count,
                need,
                "contact zone",
                available,
            ),
        )
        .at(blame)
        .note(format!(
            "the pattern must shrink by {}: fewer or narrower tenons, or less spacing",
            mm(need - available)
        )));
    }
    let start = centre + shift - need / 2.0;
    let end = centre + shift + need / 2.0;
    let beyond = (lo - start).max(end - hi);
    if beyond > EPS {
        return Err(JointError::new(
            code::JOINT_TOO_LARGE,
            format!(
                "the tenons shifted by {} reach {} beyond the end of the contact zone",
                mm(shift),
                mm(beyond)
            ),
        )
        .at(NAME.shift)
        .note(format!(
            "`shift` can move the tenons by at most {} either way",
            mm((available - need) / 2.0)
        )));
    }
    Ok((pieces, centre))
}

/// The plane of the tenons' tips and whether they are stubs: F's far face
/// for a through-tenon (the ray from a root point along d meets it,
/// appendix B steps 7–8), or `length` along the travel from the root point
/// at `at` along â (`length`: the parameter, `None` for through).
fn tip(
    ctx: &JointContext,
    side: &Side,
    d: &Vector3,
    near: &Plane,
    far: &Plane,
    at: f64,
    length: Option<f64>,
) -> Result<(Plane, bool), JointError> {
    let probe = side.root_top(at);
    let through = line_plane(&probe, d, far)
        .map(|x| (x - probe).dot(d))
        .filter(|s| *s > EPS)
        .ok_or_else(|| {
            JointError::new(
                code::INSERTION_NOT_FOLLOWED,
                "the insertion does not cross the mortise plate",
            )
            .note("insert the tenon plate towards the mortise plate's face (the `side_to_face` default domain)")
        })?;
    match length {
        Some(l) if l > through + ctx.tolerance.distance => Err(JointError::new(
            code::TENON_TOO_LONG,
            format!(
                "a tenon of {} is longer than the mortise plate is thick along the insertion ({}): too long by {}",
                mm(l),
                mm(through),
                mm(l - through)
            ),
        )
        .at(NAME.length)
        .note("shorten `length`, or leave it out for a through-tenon")),
        Some(l) if l < through - ctx.tolerance.distance => Ok((
            Plane {
                origin: probe + d * l,
                normal: near.normal,
            },
            true,
        )),
        _ => Ok((*far, false)),
    }
}

/// The tenons and their mortises, with whether the tenons are chamfered
/// and the sine of the travel's angle out of M's plane.
///
/// An insertion out of M's plane (beyond the angle tolerance) chamfers the
/// tenons (appendix B, "sheared and/or chamfered"): the face of M that the
/// travel leaves is replaced by the plane through the root's edge on that
/// face that contains the travel, so that every face of the tenon contains
/// it; the mortise is the tenon's section by F, and a tenon swept back
/// along its travel stays inside it.
#[expect(
    clippy::too_many_arguments,
    reason = "the planes and pattern of appendix B's construction, each computed once by `generate`"
)]
fn cut(
    ctx: &JointContext,
    gm: &PlateGeometry,
    side: &Side,
    d: &Vector3,
    p: &TenonParams,
    pieces: &[(f64, f64)],
    root_plane: &Plane,
    near: &Plane,
    tip_plane: &Plane,
) -> Result<(Vec<Piece>, bool, f64), JointError> {
    let (a_hat, d) = (side.a_hat, *d);
    let delta = (p.width - p.end_width) / 2.0;
    let (clearance, half) = (p.clearance, p.clearance / 2.0);
    let across = d.dot(&gm.normal);
    let chamfered = across.clamp(-1.0, 1.0).asin().abs() > ctx.tolerance.angle;
    let wall = |face: &Plane, through: Point3| -> Result<Plane, JointError> {
        let p = plane_spanned(through, &a_hat, &d).ok_or_else(|| {
            degenerate("the insertion runs along the tenon plate's contact side".into())
        })?;
        Ok(if p.normal.dot(&face.normal) < 0.0 {
            flipped(&p)
        } else {
            p
        })
    };
    let (top_face, bottom_face) = match (chamfered, across > 0.0) {
        // Travelling towards M's top side: the bottom face is chamfered.
        (true, true) => (gm.top_plane, wall(&gm.bottom_plane, side.b0)?),
        (true, false) => (wall(&gm.top_plane, side.t0)?, gm.bottom_plane),
        (false, _) => (gm.top_plane, gm.bottom_plane),
    };
    let mut built: Vec<Piece> = Vec::with_capacity(p.count);
    for &(u0, u1) in pieces {
        // The lateral face at each end of the tenon: through the side's
        // section at `u`, towards the tip point moved inwards by δ along â
        // (the taper W_s → W_e) and along d onto the tip plane.
        let lateral = |u: f64, inwards: f64, outwards: f64| -> Result<Plane, JointError> {
            let p = side.root_top(u);
            let across = side.root_bot(u) - p;
            let tip = line_plane(&(p + a_hat * inwards), &d, tip_plane).ok_or_else(|| {
                JointError::new(
                    code::INSERTION_NOT_FOLLOWED,
                    "the insertion runs along the mortise plate's faces",
                )
                .note("insert the tenon plate towards the mortise plate's face (the `side_to_face` default domain)")
            })?;
            let normal = across
                .cross(&(tip - p))
                .try_normalize(1e-12)
                .ok_or_else(|| {
                    JointError::new(
                        code::INSERTION_NOT_FOLLOWED,
                        "the insertion runs along the tenon plate's contact side",
                    )
                    .note("insert the tenon plate towards the mortise plate's face (the `side_to_face` default domain)")
                })?;
            let normal = if normal.dot(&a_hat) * outwards < 0.0 {
                -normal
            } else {
                normal
            };
            Ok(Plane { origin: p, normal })
        };
        // Outward normals: towards −â at the start, +â at the end.
        let l0 = lateral(u0, delta, -1.0)?;
        let l1 = lateral(u1, -delta, 1.0)?;
        // Clearance opens every pair of mating faces by c: the tenon's
        // lateral faces move inwards by c/2 and the mortise's ends outwards
        // by c/2; the tenon keeps its plate's faces, so the mortise's sides
        // along them move outwards by the whole c.
        let (t_l0, t_l1) = (offset(&l0, -half), offset(&l1, -half));
        let (m_l0, m_l1) = (offset(&l0, half), offset(&l1, half));
        let (m_top, m_bot) = (
            offset(&top_face, clearance),
            offset(&bottom_face, clearance),
        );
        // Corners: a lateral face, a face of M, a face of F. Where M leans
        // on F at the dihedral angle φ (appendix B step 4), M's top and
        // bottom faces cut F's face t₁ / sin φ apart, offset by
        // S_φ = √(t₁² (sin⁻² φ − 1)) (step 6) from where an upright M would
        // stand; and a tilted insertion moves the tip along â as the
        // paper's construction vectors do (steps 7–8). The intersections
        // give both exactly.
        let loop_on = |a: &Plane, b: &Plane, t: &Plane, bo: &Plane, face: &Plane| {
            Ok::<_, JointError>([
                corner(a, t, face)?,
                corner(b, t, face)?,
                corner(b, bo, face)?,
                corner(a, bo, face)?,
            ])
        };
        built.push(Piece {
            root: loop_on(&t_l0, &t_l1, &top_face, &bottom_face, root_plane)?,
            tip: loop_on(&t_l0, &t_l1, &top_face, &bottom_face, tip_plane)?,
            near: loop_on(&m_l0, &m_l1, &m_top, &m_bot, near)?,
            deep: loop_on(&m_l0, &m_l1, &m_top, &m_bot, tip_plane)?,
        });
    }
    Ok((built, chamfered, across))
}

/// Refuses tenons that a chamfer leaves no thickness at their tip, or that
/// the clearance leaves no width.
fn check_tips(
    ctx: &JointContext,
    gm: &PlateGeometry,
    side: &Side,
    p: &TenonParams,
    built: &[Piece],
    chamfered: bool,
    across: f64,
) -> Result<(), JointError> {
    if chamfered {
        let thinnest = built
            .iter()
            .map(|p| (p.tip[0] - p.tip[3]).dot(&gm.normal))
            .fold(f64::INFINITY, f64::min);
        if thinnest <= ctx.tolerance.distance {
            return Err(JointError::new(
                code::INSERTION_NOT_FOLLOWED,
                format!(
                    "the insertion leaves the tenon plate's plane by {:.1}°: chamfered to follow it, the tenons would be {} thick at their tip",
                    across.clamp(-1.0, 1.0).asin().abs().to_degrees(),
                    mm(thinnest.max(0.0))
                ),
            )
            .note("insert the tenon plate closer to its own plane (the `side_to_face` default domain keeps it there), or use stub tenons (`length`)"));
        }
    }
    let a_hat = side.a_hat;
    let narrowest = built
        .iter()
        .flat_map(|p| {
            [
                (p.root[1] - p.root[0]).dot(&a_hat),
                (p.root[2] - p.root[3]).dot(&a_hat),
                (p.tip[1] - p.tip[0]).dot(&a_hat),
                (p.tip[2] - p.tip[3]).dot(&a_hat),
            ]
        })
        .fold(f64::INFINITY, f64::min);
    if narrowest <= ctx.tolerance.distance {
        return Err(degenerate(format!(
            "a clearance of {} leaves the tenons {} wide (tenons {} wide at the root, {} at the end)",
            mm(p.clearance),
            mm(narrowest),
            mm(p.width),
            mm(p.end_width)
        ))
        .at(NAME.clearance)
        .note("make `clearance` smaller than the tenons' end width"));
    }
    Ok(())
}

/// The joint's geometry from its tenons: M's side gets them as one outline
/// edit, F a hole (or, for stubs, a pocket) per mortise.
fn geometry(ctx: &JointContext, r: &Roles, built: &[Piece], stub: bool) -> JointGeometry {
    let gf = r.gf;
    let female = ctx.other(r.male);
    let mut geometry = JointGeometry::new(JointKind::Tenon);
    let mut points = Vec::with_capacity(4 * built.len());
    for p in built {
        // The loop runs from top[i] to top[i+1]: root at the start, tip,
        // root at the end.
        points.push((p.root[0], p.root[3]));
        points.push((p.tip[0], p.tip[3]));
        points.push((p.tip[1], p.tip[2]));
        points.push((p.root[1], p.root[2]));
        geometry.add.push((r.male, Solid::ruled(&p.root, &p.tip)));
        let mortise = Solid::ruled(&p.near, &p.deep);
        geometry.subtract.push((female, mortise.clone()));
        let edit = if stub {
            ContourEdit::Pocket(mortise)
        } else {
            // F's top loop lies on its top plane, clockwise about its normal.
            let (mut top, mut bottom) = if r.near_top {
                (p.near.to_vec(), p.deep.to_vec())
            } else {
                (p.deep.to_vec(), p.near.to_vec())
            };
            if newell_normal(&top).dot(&gf.normal) > 0.0 {
                top.reverse();
                bottom.reverse();
            }
            ContourEdit::Hole(HoleLoops { top, bottom })
        };
        geometry.edits.push((female, edit));
    }
    geometry.edits.insert(
        0,
        (
            r.male,
            ContourEdit::Outline {
                side: r.side,
                points,
            },
        ),
    );
    geometry
}

/// A mortise must lie strictly inside F's faces, clear of F's holes and of
/// the other mortises (else F's contours are not a valid plate).
fn check_inside_face(
    ctx: &JointContext,
    gf: &PlateGeometry,
    near_top: bool,
    stub: bool,
    pieces: &[Piece],
) -> Result<(), JointError> {
    let Some(frame) = Frame::from_z(gf.top_plane.origin, gf.normal) else {
        return Err(JointError::new(
            code::DEGENERATE_JOINT,
            "the mortise plate has no normal",
        ));
    };
    let flat = |l: &[Point3]| l.iter().map(|p| frame.to_plane(p)).collect::<Vec<Point2>>();
    let (near_outline, far_outline) = if near_top {
        (flat(&gf.top), flat(&gf.bottom))
    } else {
        (flat(&gf.bottom), flat(&gf.top))
    };
    // F's holes on its near face and on its far face.
    let (holes_near, holes_far): (Vec<Vec<Point2>>, Vec<Vec<Point2>>) = gf
        .holes
        .iter()
        .map(|h| {
            if near_top {
                (flat(&h.top), flat(&h.bottom))
            } else {
                (flat(&h.bottom), flat(&h.top))
            }
        })
        .unzip();
    let margin = ctx.tolerance.distance;
    let breakout = |k: usize, face: &str, by: f64| {
        let how = if by > 0.0 {
            format!("by {}", mm(by))
        } else {
            "(it must lie strictly inside the face)".to_string()
        };
        JointError::new(
            code::JOINT_TOO_LARGE,
            format!(
                "the mortise of tenon {} breaks out of the mortise plate's edge {how} on its {face}",
                k + 1
            ),
        )
        .note("move the tenons away from the edge (`shift`), make them narrower, or insert closer to the mortise plate's normal (a tilted insertion moves the far side of the mortise)")
    };
    let deep_face = if stub { "stub's depth" } else { "far face" };
    let (mut placed_near, mut placed_deep): (Vec<Vec<Point2>>, Vec<Vec<Point2>>) =
        (Vec::new(), Vec::new());
    for (k, p) in pieces.iter().enumerate() {
        let near = flat(&p.near);
        let deep = flat(&p.deep);
        let mut checks = vec![
            (&near, &near_outline, "near face"),
            (&deep, &far_outline, deep_face),
        ];
        if stub {
            // The stub's end lies inside F: within both faces' outlines.
            checks.push((&deep, &near_outline, deep_face));
        }
        for (l, outline, face) in checks {
            let outside = l
                .iter()
                .filter(|q| !contains(outline, q))
                .map(|q| point_ring_distance(q, outline))
                .fold(0.0, f64::max);
            if outside > 0.0 || loops_distance(l, outline) <= margin {
                return Err(breakout(k, face, outside));
            }
        }
        // Each loop against the loops on the same face (a stub's end against
        // both faces' holes).
        let mut against: Vec<(&Vec<Point2>, &Vec<Point2>, &str)> = Vec::new();
        against.extend(
            holes_near
                .iter()
                .map(|h| (&near, h, "a hole of the mortise plate")),
        );
        against.extend(
            placed_near
                .iter()
                .map(|h| (&near, h, "the mortise of another tenon")),
        );
        against.extend(
            placed_deep
                .iter()
                .map(|h| (&deep, h, "the mortise of another tenon")),
        );
        against.extend(
            holes_far
                .iter()
                .map(|h| (&deep, h, "a hole of the mortise plate")),
        );
        if stub {
            against.extend(
                holes_near
                    .iter()
                    .map(|h| (&deep, h, "a hole of the mortise plate")),
            );
        }
        for (l, other, what) in against {
            if overlap(l, other) || loops_distance(l, other) <= margin {
                return Err(JointError::new(
                    code::JOINT_TOO_LARGE,
                    format!("the mortise of tenon {} runs into {what}", k + 1),
                )
                .note("space the tenons further apart (`spacing`), shift them (`shift`), or make them narrower"));
            }
        }
        placed_near.push(near);
        placed_deep.push(deep);
    }
    Ok(())
}

/// Whether two loops share area (a vertex of one inside the other).
fn overlap(a: &[Point2], b: &[Point2]) -> bool {
    a.iter().any(|q| contains(b, q)) || b.iter().any(|q| contains(a, q))
}

/// Distance between the boundaries of two loops (0 where they cross).
fn loops_distance(a: &[Point2], b: &[Point2]) -> f64 {
    let mut best = f64::INFINITY;
    for k in 0..a.len() {
        let (a0, a1) = (a[k], a[(k + 1) % a.len()]);
        for n in 0..b.len() {
            best = best.min(segment_distance(&a0, &a1, &b[n], &b[(n + 1) % b.len()]));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joints::testkit::{Built, build, cuboid, joint, plate, sweep_penetration, table};
    use crate::model::Joint;
    use crate::model::plate::loft;

    const T_FLOOR: f64 = 20.0;
    const T_WALL: f64 = 20.0;

    /// The mortise plate: 300 × 200 mm, 20 mm thick, its top face at z = 20.
    fn floor() -> PlateGeometry {
        cuboid([0.0, 0.0, 0.0], [300.0, 200.0, T_FLOOR])
    }

    /// A wall standing upright on the floor along x (thickness along y).
    fn wall(x0: f64, x1: f64) -> PlateGeometry {
        cuboid([x0, 90.0, T_FLOOR], [x1, 90.0 + T_WALL, 120.0])
    }

    /// The wall's upward direction when it leans at `angle` to the floor.
    fn up(angle: f64) -> Vector3 {
        Vector3::new(0.0, angle.cos(), angle.sin())
    }

    /// A wall 200 mm long leaning at `angle` to the floor about the x axis,
    /// its lower side cut level to lie on the floor's top face (it is
    /// `T_WALL / sin(angle)` wide there).
    fn leaning_wall(angle: f64) -> PlateGeometry {
        let u = up(angle);
        let b0 = Point3::new(50.0, 110.0, T_FLOOR);
        let b1 = Point3::new(250.0, 110.0, T_FLOOR);
        let bottom = vec![b0, b1, b1 + u * 100.0, b0 + u * 100.0];
        // Across the wall along −y, level: T_WALL along the wall's normal.
        let across = Vector3::new(0.0, -T_WALL / angle.sin(), 0.0);
        let top = bottom.iter().map(|p| p + across).collect();
        plate(loft(top, bottom))
    }

    fn tenon(args: &[(&'static str, f64)]) -> Joint {
        joint(JointKind::Tenon, args)
    }

    fn in_wall_plane(tilt: f64) -> Vector3 {
        Vector3::new(tilt.sin(), 0.0, -tilt.cos())
    }

    /// The wall (plate 1) moving along `v` onto the floor (plate 0).
    fn on_floor(w: &PlateGeometry, j: &Joint, v: Vector3) -> Built {
        build(&floor(), w, j, 1, v).expect("the joint builds")
    }

    fn gain(b: &Built, k: usize) -> f64 {
        b.meshes[k].volume() - b.before[k].volume()
    }

    fn holes(b: &Built) -> Vec<HoleLoops> {
        b.geometry
            .edits
            .iter()
            .filter_map(|(_, e)| match e {
                ContourEdit::Hole(h) => Some(h.clone()),
                _ => None,
            })
            .collect()
    }

    /// The deepest penetration of the wall (plate 1) moved into place along
    /// `dir` through the floor (plate 0), over 1.5 floor thicknesses.
    fn sweep(b: &Built, dir: Vector3) -> f64 {
        sweep_penetration(
            &b.meshes[1],
            &b.meshes[0],
            &dir.normalize(),
            2.0 * T_FLOOR,
            16,
        )
    }

    fn assert_closed(b: &Built) {
        for m in &b.meshes {
            assert!(m.is_closed(), "an open mesh: {m:?}");
            assert!(m.volume() > 0.0);
        }
    }

    fn err(w: &PlateGeometry, j: &Joint, v: Vector3) -> JointError {
        match build(&floor(), w, j, 1, v) {
            Err(e) => e,
            Ok(_) => panic!("the joint should fail"),
        }
    }

    #[test]
    fn upright_wall_gains_what_the_floor_loses() {
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("spacing", 40.0)]);
        let b = on_floor(&wall(50.0, 250.0), &j, -Vector3::z());
        assert_eq!(b.contact.male(), Some(1));
        assert_closed(&b);
        // Two tenons W · t_M · l_through, l_through = t_F for an insertion
        // along the floor's normal.
        let tenons = 2.0 * 50.0 * T_WALL * T_FLOOR;
        assert!((gain(&b, 1) - tenons).abs() < 1e-6, "{}", gain(&b, 1));
        assert!((gain(&b, 0) + tenons).abs() < 1e-6, "{}", gain(&b, 0));
        assert!((gain(&b, 0) + gain(&b, 1)).abs() < 1e-6);
        let added: f64 = b.geometry.add.iter().map(|(_, s)| s.volume()).sum();
        let cut: f64 = b.geometry.subtract.iter().map(|(_, s)| s.volume()).sum();
        assert!((added - tenons).abs() < 1e-6 && (cut - tenons).abs() < 1e-6);
        assert!(b.geometry.add.iter().all(|(p, _)| *p == 1));
        assert!(b.geometry.subtract.iter().all(|(p, _)| *p == 0));
        assert_eq!(holes(&b).len(), 2);
        // Each tenon reaches the floor's bottom face, within the mortise.
        let lowest = b.meshes[1]
            .vertices
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        assert!(lowest.abs() < 1e-9);
        for h in holes(&b) {
            assert!(h.top.iter().all(|p| (p.z - T_FLOOR).abs() < 1e-9));
            assert!(h.bottom.iter().all(|p| p.z.abs() < 1e-9));
            // Clockwise about the floor's normal (+z).
            assert!(newell_normal(&h.top).z < 0.0);
        }
    }

    #[test]
    fn upright_wall_slides_in_along_its_travel_only() {
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("spacing", 40.0)]);
        let b = on_floor(&wall(50.0, 250.0), &j, -Vector3::z());
        assert!(sweep(&b, -Vector3::z()) < 1e-6);
        // Coming in at a slant, the tenons hit the floor beside the mortises.
        assert!(sweep(&b, in_wall_plane(20f64.to_radians())) > 1.0);
    }

    #[test]
    fn tilted_insertion_shears_the_mortise() {
        let tilt = 20f64.to_radians();
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("spacing", 40.0)]);
        let straight = on_floor(&wall(50.0, 250.0), &j, -Vector3::z());
        let b = on_floor(&wall(50.0, 250.0), &j, in_wall_plane(tilt));
        assert_closed(&b);
        // The prisms are sheared, their volume is not (Cavalieri).
        let tenons = 2.0 * 50.0 * T_WALL * T_FLOOR;
        assert!((gain(&b, 1) - tenons).abs() < 1e-6);
        assert!((gain(&b, 0) + tenons).abs() < 1e-6);
        // Same openings on the top face, the bottom ones moved along the
        // tilt by t_F · tan(20°).
        let (h0, h1) = (holes(&straight), holes(&b));
        assert_eq!(h0.len(), h1.len());
        for (a, c) in h0.iter().zip(&h1) {
            for (p, q) in a.top.iter().zip(&c.top) {
                assert!((p - q).norm() < 1e-9);
            }
            for (p, q) in a.bottom.iter().zip(&c.bottom) {
                let moved = q - p;
                assert!(
                    (moved - Vector3::x() * T_FLOOR * tilt.tan()).norm() < 1e-9,
                    "{moved}"
                );
            }
        }
        assert!(sweep(&b, in_wall_plane(tilt)) < 1e-6);
        assert!(sweep(&b, -Vector3::z()) > 1.0);
    }

    #[test]
    fn leaning_wall_tenons_follow_the_wall() {
        // Non-orthogonal: the wall leans at φ = 60° on the floor and slides
        // down its own plane.
        let phi = 60f64.to_radians();
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("spacing", 40.0)]);
        let w = leaning_wall(phi);
        let b = on_floor(&w, &j, -up(phi));
        assert_closed(&b);
        // Root footprint W × t_M / sin φ on the floor, height t_F.
        let tenons = 2.0 * 50.0 * T_WALL / phi.sin() * T_FLOOR;
        assert!(
            (gain(&b, 1) - tenons).abs() < 1e-6,
            "{} {tenons}",
            gain(&b, 1)
        );
        assert!((gain(&b, 0) + tenons).abs() < 1e-6);
        // Across the wall the root (and the mortise's top opening) is
        // t₁ / sin φ = √(t₁² + S_φ²) wide, S_φ = √(t₁² (sin⁻² φ − 1)) (appendix
        // B step 6).
        let s_phi = (T_WALL.powi(2) * (phi.sin().powi(-2) - 1.0)).sqrt();
        for h in holes(&b) {
            let ys = h.top.iter().map(|p| p.y);
            let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
                (l.min(y), h.max(y))
            });
            assert!((hi - lo - (T_WALL.powi(2) + s_phi.powi(2)).sqrt()).abs() < 1e-9);
        }
        // The mortise leans with the wall: its bottom opening is
        // t_F · cot φ further along −y (the offset S_φ of appendix B step 6
        // is the same lean taken across the wall's thickness).
        for h in holes(&b) {
            for (p, q) in h.top.iter().zip(&h.bottom) {
                let run = q - p;
                assert!((run.y + T_FLOOR / phi.tan()).abs() < 1e-9 && run.x.abs() < 1e-9);
            }
        }
        assert!(sweep(&b, -up(phi)) < 1e-6);
        assert!(sweep(&b, -Vector3::z()) > 1.0);
    }

    #[test]
    fn leaning_wall_follows_a_tilted_in_plane_insertion() {
        let phi = 60f64.to_radians();
        let tilt = 20f64.to_radians();
        let j = tenon(&[("count", 1.0), ("width", 60.0)]);
        let w = leaning_wall(phi);
        let v = (-up(phi) * tilt.cos() + Vector3::x() * tilt.sin()).normalize();
        let straight = on_floor(&w, &j, -up(phi));
        let b = on_floor(&w, &j, v);
        assert_closed(&b);
        let tenon = 60.0 * T_WALL / phi.sin() * T_FLOOR;
        assert!((gain(&b, 1) - tenon).abs() < 1e-6);
        assert!((gain(&b, 0) + tenon).abs() < 1e-6);
        let (h0, h1) = (&holes(&straight)[0], &holes(&b)[0]);
        let moved = h1.bottom[0] - h0.bottom[0];
        // Along the wall's plane the floor is t_F / sin φ thick; the tilt
        // moves the tip along x by that times tan(tilt).
        assert!(
            (moved.x - T_FLOOR / phi.sin() * tilt.tan()).abs() < 1e-9,
            "{moved}"
        );
        assert!(sweep(&b, v) < 1e-6);
        assert!(sweep(&b, -up(phi)) > 1.0);
    }

    #[test]
    fn floor_moving_up_builds_the_same_joint() {
        let j = tenon(&[("count", 2.0), ("width", 40.0), ("spacing", 30.0)]);
        let w = wall(50.0, 250.0);
        let wall_moves = on_floor(&w, &j, in_wall_plane(0.2));
        let floor_moves = build(&floor(), &w, &j, 0, -in_wall_plane(0.2)).unwrap();
        assert_eq!(wall_moves.geometry, floor_moves.geometry);
    }

    #[test]
    fn wall_under_a_floor_cuts_the_floor_from_its_bottom_face() {
        let j = tenon(&[("count", 1.0), ("width", 80.0)]);
        let w = cuboid([50.0, 90.0, -100.0], [250.0, 110.0, 0.0]);
        let b = build(&floor(), &w, &j, 1, Vector3::new(0.3, 0.0, 1.0)).unwrap();
        assert_closed(&b);
        let tenon = 80.0 * T_WALL * T_FLOOR;
        assert!((gain(&b, 1) - tenon).abs() < 1e-6);
        assert!((gain(&b, 0) + tenon).abs() < 1e-6);
        let h = &holes(&b)[0];
        // The near face is the bottom: its loop (the tenon's root) is
        // `bottom`; the top loop is moved by the tilt.
        assert!(h.bottom.iter().all(|p| p.z.abs() < 1e-9));
        assert!(h.top.iter().all(|p| (p.z - T_FLOOR).abs() < 1e-9));
        assert!((h.top[0].x - h.bottom[0].x - 0.3 * T_FLOOR).abs() < 1e-9);
        assert!(newell_normal(&h.top).z < 0.0);
        assert!(sweep(&b, Vector3::new(0.3, 0.0, 1.0)) < 1e-6);
    }

    #[test]
    fn stub_tenon_cuts_a_pocket() {
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("length", 12.0)]);
        let b = on_floor(&wall(50.0, 250.0), &j, -Vector3::z());
        assert_closed(&b);
        assert!(holes(&b).is_empty());
        let pockets: Vec<&Solid> = b
            .geometry
            .edits
            .iter()
            .filter_map(|(p, e)| match e {
                ContourEdit::Pocket(s) if *p == 0 => Some(s),
                _ => None,
            })
            .collect();
        assert_eq!(pockets.len(), 2);
        let stub = 50.0 * T_WALL * 12.0;
        for s in &pockets {
            assert!((s.volume() - stub).abs() < 1e-6);
            // From the floor's top face down to 12 mm.
            let zs = s.vertices.iter().map(|p| p.z);
            let (lo, hi) = zs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), z| {
                (l.min(z), h.max(z))
            });
            assert!((hi - T_FLOOR).abs() < 1e-9 && (lo - (T_FLOOR - 12.0)).abs() < 1e-9);
        }
        assert_eq!(b.contours[0].pockets.len(), 2);
        assert!((gain(&b, 1) - 2.0 * stub).abs() < 1e-6);
        // The floor's through geometry is untouched (the pockets are cut by
        // a mesh Boolean later).
        assert!(gain(&b, 0).abs() < 1e-6);
        // Without clearance each pocket is exactly its tenon's prism.
        for ((_, t), s) in b.geometry.add.iter().zip(&pockets) {
            for p in &t.vertices {
                assert!(s.vertices.iter().any(|q| (p - q).norm() < 1e-9));
            }
        }
    }

    #[test]
    fn tapered_tenons_narrow_towards_the_tip() {
        let j = tenon(&[("count", 1.0), ("width", 50.0), ("end_width", 30.0)]);
        let b = on_floor(&wall(50.0, 250.0), &j, -Vector3::z());
        assert_closed(&b);
        let tenon = (50.0 + 30.0) / 2.0 * T_WALL * T_FLOOR;
        assert!((gain(&b, 1) - tenon).abs() < 1e-6);
        assert!((gain(&b, 0) + tenon).abs() < 1e-6);
        let h = &holes(&b)[0];
        let width = |l: &[Point3]| {
            let xs = l.iter().map(|p| p.x);
            xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min)
        };
        assert!((width(&h.top) - 50.0).abs() < 1e-9 && (width(&h.bottom) - 30.0).abs() < 1e-9);
        assert!(sweep(&b, -Vector3::z()) < 1e-6);
    }

    #[test]
    fn clearance_opens_a_gap_on_every_side() {
        let c = 1.0;
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("clearance", c)]);
        let b = on_floor(&wall(50.0, 250.0), &j, -Vector3::z());
        assert_closed(&b);
        // The tenons lose c/2 on each lateral face, the mortises' ends grow
        // by c/2 and their sides along the wall's faces by c: a gap of c
        // between every pair of mating faces.
        let tenons = 2.0 * (50.0 - c) * T_WALL * T_FLOOR;
        let mortises = 2.0 * (50.0 + c) * (T_WALL + 2.0 * c) * T_FLOOR;
        assert!((gain(&b, 1) - tenons).abs() < 1e-6);
        assert!((gain(&b, 0) + mortises).abs() < 1e-6);
        // What the clearance explains: 2 · t_F · ((W + c)(t + 2c) − (W − c) t),
        // every gap c wide.
        let explained = mortises - tenons;
        assert!((gain(&b, 0) + gain(&b, 1) + explained).abs() < 1e-6);
        let gaps = 2.0 * T_FLOOR * (2.0 * c * T_WALL + 2.0 * c * (50.0 + c));
        assert!((explained - gaps).abs() < 1e-6);
        let h = &holes(&b)[0];
        let ys = h.top.iter().map(|p| p.y);
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
            (l.min(y), h.max(y))
        });
        assert!((lo - (90.0 - c)).abs() < 1e-9 && (hi - (110.0 + c)).abs() < 1e-9);
        assert!(sweep(&b, -Vector3::z()) < 1e-6);
    }

    #[test]
    fn a_pattern_longer_than_the_zone_is_too_large() {
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("spacing", 50.0)]);
        let e = err(&wall(50.0, 158.7), &j, -Vector3::z());
        assert_eq!(e.code, code::JOINT_TOO_LARGE);
        assert_eq!(
            e.message,
            "2 tenons of 50 mm with 50 mm spacing need 150 mm; the contact zone is 108.7 mm long: too large by 38%"
        );
        assert_eq!(e.parameter, Some("count"));
        let j = tenon(&[("width", 120.0)]);
        let e = err(&wall(50.0, 158.7), &j, -Vector3::z());
        assert_eq!(
            (e.code, e.parameter),
            (code::JOINT_TOO_LARGE, Some("width"))
        );
        assert!(
            e.message.starts_with("1 tenon of 120 mm needs 120 mm"),
            "{}",
            e.message
        );
    }

    #[test]
    fn a_shift_off_the_zone_is_too_large() {
        let j = tenon(&[("width", 50.0), ("shift", 80.0)]);
        let e = err(&wall(50.0, 250.0), &j, -Vector3::z());
        assert_eq!(
            (e.code, e.parameter),
            (code::JOINT_TOO_LARGE, Some("shift"))
        );
        assert_eq!(
            e.message,
            "the tenons shifted by 80 mm reach 5 mm beyond the end of the contact zone"
        );
        // The same shift the other way fails alike; 70 mm fits.
        assert!(
            err(
                &wall(50.0, 250.0),
                &tenon(&[("shift", -80.0)]),
                -Vector3::z()
            )
            .parameter
                == Some("shift")
        );
        assert!(
            build(
                &floor(),
                &wall(50.0, 250.0),
                &tenon(&[("shift", 70.0)]),
                1,
                -Vector3::z()
            )
            .is_ok()
        );
    }

    #[test]
    fn a_mortise_breaking_out_of_the_floor_is_too_large() {
        // Near the floor's end, a steep tilt carries the mortise's bottom
        // opening 20 · tan 60° = 34.64 mm out, past x = 300.
        let j = tenon(&[("width", 50.0)]);
        let w = wall(200.0, 290.0);
        let e = err(&w, &j, in_wall_plane(60f64.to_radians()));
        assert_eq!(e.code, code::JOINT_TOO_LARGE);
        assert_eq!(
            e.message,
            "the mortise of tenon 1 breaks out of the mortise plate's edge by 4.641 mm on its far face"
        );
        // Tilted the other way it stays inside.
        assert!(build(&floor(), &w, &j, 1, in_wall_plane(-60f64.to_radians())).is_ok());
    }

    #[test]
    fn a_tenon_longer_than_the_floor_is_too_long() {
        let j = tenon(&[("length", 30.0)]);
        let e = err(&wall(50.0, 250.0), &j, -Vector3::z());
        assert_eq!(
            (e.code, e.parameter),
            (code::TENON_TOO_LONG, Some("length"))
        );
        assert_eq!(
            e.message,
            "a tenon of 30 mm is longer than the mortise plate is thick along the insertion (20 mm): too long by 10 mm"
        );
        // Along a tilted insertion the floor is thicker: 20 / cos 40° > 26.
        assert!(
            build(
                &floor(),
                &wall(50.0, 250.0),
                &tenon(&[("length", 26.0)]),
                1,
                in_wall_plane(40f64.to_radians())
            )
            .is_ok()
        );
        // The full length is a through tenon: a hole, not a pocket.
        let b = on_floor(
            &wall(50.0, 250.0),
            &tenon(&[("length", 20.0)]),
            -Vector3::z(),
        );
        assert_eq!(holes(&b).len(), 1);
    }

    #[test]
    fn impossible_widths_are_degenerate() {
        let e = err(
            &wall(50.0, 250.0),
            &tenon(&[("width", 40.0), ("end_width", 50.0)]),
            -Vector3::z(),
        );
        assert_eq!(
            (e.code, e.parameter),
            (code::DEGENERATE_JOINT, Some("end_width"))
        );
        let e = err(
            &wall(50.0, 250.0),
            &tenon(&[("width", 40.0), ("end_width", 20.0), ("clearance", 20.0)]),
            -Vector3::z(),
        );
        assert_eq!(
            (e.code, e.parameter),
            (code::DEGENERATE_JOINT, Some("clearance"))
        );
        // The tapered faces lean by atan(10 / 20) from â: c/2 across them is
        // c/2 · √5/2 along â, so the 20 mm end keeps 20 − 10√5 = −2.361 mm.
        assert!(
            e.message
                .starts_with("a clearance of 20 mm leaves the tenons -2.361 mm wide"),
            "{}",
            e.message
        );
        let e = err(
            &wall(50.0, 250.0),
            &tenon(&[("width", 40.0), ("clearance", 40.0)]),
            -Vector3::z(),
        );
        assert_eq!(
            (e.code, e.parameter),
            (code::DEGENERATE_JOINT, Some("clearance"))
        );
        assert!(
            e.message
                .starts_with("a clearance of 40 mm leaves the tenons 0 mm wide"),
            "{}",
            e.message
        );
    }

    #[test]
    fn insertions_a_tenon_cannot_follow() {
        let j = tenon(&[]);
        // 70° out of an upright wall: chamfered to follow it over the
        // floor's 20 mm, the 20 mm tenon would vanish before its tip.
        let steep = Vector3::new(0.0, 70f64.to_radians().sin(), -70f64.to_radians().cos());
        let e = err(&wall(50.0, 250.0), &j, steep);
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        assert!(
            e.message.starts_with(
                "the insertion leaves the tenon plate's plane by 70.0°: chamfered to follow it"
            ),
            "{}",
            e.message
        );
        assert!(!e.notes.is_empty());
        // Along the floor, and away from it.
        let e = err(&wall(50.0, 250.0), &j, Vector3::x());
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        assert!(
            e.message
                .contains("runs 0.0° from the mortise plate's faces"),
            "{}",
            e.message
        );
        let e = err(&wall(50.0, 250.0), &j, Vector3::z());
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        assert!(e.message.contains("travels away"), "{}", e.message);
        // Within the angle tolerance of the plane, the insertion is projected.
        let slightly = Vector3::new(0.0, 0.2f64.to_radians().tan(), -1.0);
        let b = on_floor(&wall(50.0, 250.0), &j, slightly);
        let straight = on_floor(&wall(50.0, 250.0), &j, -Vector3::z());
        for (p, q) in holes(&b)[0].bottom.iter().zip(&holes(&straight)[0].bottom) {
            assert!((p - q).norm() < 1e-9);
        }
    }

    #[test]
    fn an_insertion_out_of_the_tenon_plate_chamfers_the_tenon() {
        // Straight down is 30° out of a wall leaning at 60° (appendix B:
        // "sheared and/or chamfered"): the tenon's face on the side the
        // travel leaves becomes a chamfer that contains the travel.
        let angle = 60f64.to_radians();
        let w = leaning_wall(angle);
        let j = tenon(&[("width", 60.0)]);
        let down = -Vector3::z();
        let b = on_floor(&w, &j, down);
        assert_closed(&b);
        // The lateral faces and the chamfer contain the travel; the wall's
        // own face, which the travel leaves, moves into the tenon as it
        // slides back, so it need not.
        let (_, t) = &b.geometry.add[0];
        let along = t
            .faces
            .iter()
            .filter(|f| {
                let pts: Vec<Point3> = f.iter().map(|&i| t.vertices[i as usize]).collect();
                newell_normal(&pts).normalize().dot(&down).abs() < 1e-9
            })
            .count();
        assert_eq!(along, 3, "the lateral faces and the chamfer");
        // What the wall gains the floor loses: the mortise is the tenon's
        // section, and the tenon is smaller than an unchamfered one would be.
        assert!(
            (gain(&b, 1) + gain(&b, 0)).abs() < 1e-6,
            "{} {}",
            gain(&b, 1),
            gain(&b, 0)
        );
        let full = 60.0 * (T_WALL / angle.sin()) * T_FLOOR;
        assert!(
            gain(&b, 1) > 0.2 * full && gain(&b, 1) < full,
            "{} of {full}",
            gain(&b, 1)
        );
        // It slides in along the travel, not along the mirrored tilt.
        assert!(sweep(&b, down) < 1e-6);
        let mirrored = Vector3::new(
            0.0,
            -2.0 * angle.cos() * angle.sin(),
            -(2.0 * angle.cos().powi(2) - 1.0),
        );
        assert!(sweep(&b, mirrored) > 0.5);
    }

    #[test]
    fn contours_of_a_tilted_insertion() {
        let j = tenon(&[("count", 2.0), ("width", 50.0), ("spacing", 40.0)]);
        let b = on_floor(&wall(50.0, 250.0), &j, in_wall_plane(20f64.to_radians()));
        insta::assert_snapshot!(table(&b.contours, &["floor", "wall"]));
    }
}
