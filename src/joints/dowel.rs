//! The dowel joint of a `face_to_face` contact (paper appendix A): `n_d`
//! dowels of radius `r` on a circle of diameter `D` about the contact zone's
//! centre, each leaning outwards by `α` from the plate normal, each a prism
//! on a regular `n_p`-gon, through both plates or stopping short of their far
//! faces by the offsets `s_1` and `s_2`.
//!
//! # Names
//!
//! - `ẑ` is the contact normal (from plate `a` into plate `b`), `x̂`, `ŷ` the
//!   contact frame's axes, `C_p` its origin (the zone's centre).
//! - The **top plate** is `b`, the one on the `+ẑ` side, of thickness `t_1`;
//!   the **bottom plate** is `a`, of thickness `t_2` (appendix A's "top" and
//!   "bottom"). `top_offset` `s_1` belongs to the top plate, `bottom_offset`
//!   `s_2` to the bottom plate.
//!
//! # Construction (appendix A)
//!
//! 1. Dowel `k` (`0 ≤ k < n_d`) stands at `P_k = C_p + (D/2)·radial_k` on the
//!    contact plane, `radial_k = cos(2πk/n_d)·x̂ + sin(2πk/n_d)·ŷ`, and its
//!    axis leans outwards by `α` in the radial plane: it runs along
//!    `tan α·radial_k + ẑ`, from `B_1,k` on the bottom plate's far face to
//!    `A_1,k` on the top plate's far face. (The printed formulas of step 1 are
//!    garbled; this is their reading. A central dowel, `D = 0`, leans along
//!    `x̂`, the `k = 0` direction.)
//! 2. The dowel's own frame: the axis, `e1` (the radial direction turned
//!    perpendicular to the axis) and `e2 = axis × e1` (tangential).
//! 3. Offsets: the hole stops short of the top plate's far face by `s_1` and
//!    of the bottom plate's far face by `s_2`, **measured along the plate
//!    normal** (the hole's end is the far face's plane moved inwards by the
//!    offset), so that an offset is the thickness of wood left over the hole.
//!    An offset that leaves no hole in its plate is P0605.
//! 4. The section of a dowel by a plate face is the oblique section of the
//!    prism: its extent along `radial_k` is `r_x = r / cos α` (about the
//!    circumscribed radius), `r_y = r` across.
//! 5. The prism is the regular `n_p`-gon circumscribing the circle of radius
//!    `r` perpendicular to the axis, `r_ext = r / cos(π/n_p)`, so that the
//!    discretised dowel is never thinner than `r`. The holes' polygon
//!    circumscribes `r + clearance/2` (the dowel, a bought part, keeps `r`:
//!    the diametral play is `clearance`). Every face section is the
//!    intersection of the prism's edge lines with the face's plane, so the
//!    loops on the two faces of a plate are matched vertex by vertex.
//!
//! # Output
//!
//! - A through hole (offset 0): a [`ContourEdit::Hole`] in that plate, its
//!   loops clockwise about the plate's normal; a hole that stops short
//!   (offset > 0): a [`ContourEdit::Pocket`], the prism from the contact face
//!   to the stop.
//! - `subtract`: the hole prisms, per plate; `independent`: the dowels, each
//!   the closed `n_p`-gon prism between its two ends; `add`: empty.
//!
//! # Insertion
//!
//! The two plates come together along the insertion vector (for
//! `face_to_face` any direction of the hemisphere towards the fixed plate);
//! the dowels are driven afterwards along their own axes through a plate
//! whose hole goes through, so the geometry does not depend on the
//! insertion vector. When both holes are blind the dowels must be set into
//! one plate first and the other plate slid over them: then the insertion
//! vector must run along every dowel's axis (P0607). Inclined dowels
//! (`α > 0`, `n_d ≥ 2`) have no common axis: once driven they lock the
//! plates together.
//!
//! # Fit checks
//!
//! P0605 (`DEGENERATE_JOINT`): several dowels on a circle of diameter 0, an
//! offset that leaves no hole, dowels that lean so far that their axes cross
//! inside the bottom plate, or holes that overlap one another. P0603
//! (`DOWEL_OUTSIDE_OVERLAP`): a hole that does not stay inside the contact
//! zone and inside both plates' outlines, away from their own holes, by at
//! least the model's distance tolerance.

use crate::geometry::intersect::point_segment_distance;
use std::f64::consts::PI;

use crate::diagnostics::code;
use crate::geometry::polygon::{contains, signed_area};
use crate::geometry::{Frame, Plane, Point2, Point3, Vector3};
use crate::model::joint_params::{DowelNames, DowelParams};
use crate::model::measure::{deg, mm};
use crate::model::plate::HoleLoops;
use crate::model::{ContactType, JointKind, PlateGeometry, PlateId};
use crate::topology::FaceRef;

use super::construct::{line_plane, offset};
use super::{ContourEdit, JointContext, JointError, JointGeometry, Solid};

/// The parameters' names, for the diagnostics that blame one.
const NAME: DowelNames = DowelParams::NAME;

/// One of the two plates as the dowels see it.
struct Side<'a> {
    /// The plate.
    id: PlateId,
    /// Whether this is the top plate (`b`, on the `+ẑ` side).
    is_top: bool,
    /// Its geometry.
    g: &'a PlateGeometry,
    /// "top" (plate `b`) or "bottom" (plate `a`), for messages.
    name: &'static str,
    /// Its face in contact (outward normal).
    contact: Plane,
    /// Where its holes end: its far face moved inwards by the offset
    /// (step 3), the far face itself when the offset is 0.
    end: Plane,
    /// Whether the holes stop short of the far face.
    blind: bool,
}

impl<'a> Side<'a> {
    fn new(
        id: PlateId,
        g: &'a PlateGeometry,
        face: FaceRef,
        name: &'static str,
        offset_param: &'static str,
        s: f64,
        tol: f64,
    ) -> Result<Side<'a>, JointError> {
        let (contact, far) = match face {
            FaceRef::Top => (g.top_plane, g.bottom_plane),
            FaceRef::Bottom => (g.bottom_plane, g.top_plane),
            _ => {
                return Err(JointError::new(
                    code::DEGENERATE_JOINT,
                    format!(
                        "the {name} plate touches with a side, not a face: dowels join two faces"
                    ),
                ));
            }
        };
        // Step 3: the hole stops `s` short of the far face, along the normal.
        let depth = g.thickness - s;
        if depth <= tol {
            return Err(JointError::new(
                code::DEGENERATE_JOINT,
                format!(
                    "{offset_param} {} leaves no hole in the {name} plate ({} thick)",
                    mm(s),
                    mm(g.thickness)
                ),
            )
            .at(offset_param)
            .note(format!(
                "an offset is the wood left over the hole: keep it below {}",
                mm(g.thickness - tol)
            )));
        }
        Ok(Side {
            id,
            is_top: name == "top",
            g,
            name,
            contact,
            end: offset(&far, -s),
            blind: s > 0.0,
        })
    }

    /// The loops of the plate's outline and of its own holes cut by `plane`
    /// (its side edges `bottom[i]`–`top[i]` met by the plane), in the
    /// contact frame's coordinates; the outline first.
    fn region(&self, plane: &Plane, frame: &Frame) -> Option<Vec<Vec<Point2>>> {
        let cut = |top: &[Point3], bottom: &[Point3]| -> Option<Vec<Point2>> {
            top.iter()
                .zip(bottom)
                .map(|(t, b)| line_plane(b, &(t - b), plane).map(|p| frame.to_plane(&p)))
                .collect()
        };
        std::iter::once(cut(&self.g.top, &self.g.bottom))
            .chain(self.g.holes.iter().map(|h| cut(&h.top, &h.bottom)))
            .collect()
    }
}

/// One dowel's axis and section frame (steps 1–2).
struct Dowel {
    /// `P_k`: where the axis crosses the contact plane.
    foot: Point3,
    /// `radial_k`, in the contact plane.
    radial: Vector3,
    /// The unit axis, from the bottom plate into the top plate (the
    /// reverse of the paper's `ẑ_k`, which runs from `A_1,k` to `B_1,k`).
    axis: Vector3,
    /// `radial_k` turned perpendicular to the axis (in the radial plane).
    e1: Vector3,
    /// `axis × e1`, tangential.
    e2: Vector3,
    /// The directions of the `p.sides`-gon's vertices from the axis
    /// (step 5's `e1 cos φ_j + e2 sin φ_j`): every section of the dowel and
    /// its holes reads them, so they are computed once.
    dirs: Vec<Vector3>,
}

impl Dowel {
    /// Dowel `k` of `p.count` (step 1).
    fn new(k: usize, p: &DowelParams, frame: &Frame) -> Dowel {
        let theta = 2.0 * PI * k as f64 / p.count as f64;
        let radial = frame.x * theta.cos() + frame.y * theta.sin();
        let foot = frame.origin + radial * (p.circle / 2.0);
        // Step 1: the axis leans outwards by α in the radial plane.
        let axis = (radial * p.angle.tan() + frame.z).normalize();
        // Step 2: the dowel's construction axes.
        let e1 = (radial - axis * radial.dot(&axis)).normalize();
        let e2 = axis.cross(&e1);
        let dirs = (0..p.sides)
            .map(|j| direction(&e1, &e2, j, p.sides))
            .collect();
        Dowel {
            foot,
            radial,
            axis,
            e1,
            e2,
            dirs,
        }
    }

    /// The prism's section by `plane`: the edge lines of the regular
    /// `sides`-gon circumscribing the circle of radius `r_in` about the axis
    /// (step 5), met by the plane (which gives step 4's `r_x = r / cos α` on
    /// a face). Counter-clockwise about the axis, hence about `ẑ`.
    fn section(&self, r_in: f64, sides: usize, plane: &Plane) -> Option<Vec<Point3>> {
        // Step 5: the extern radius.
        let r_ext = r_in / (PI / sides as f64).cos();
        let at = |d: Vector3| {
            let v = self.foot + d * r_ext;
            line_plane(&v, &self.axis, plane)
        };
        if sides == self.dirs.len() {
            self.dirs.iter().map(|d| at(*d)).collect()
        } else {
            (0..sides)
                .map(|j| at(direction(&self.e1, &self.e2, j, sides)))
                .collect()
        }
    }

    /// Where the axis meets `plane`.
    fn point_on(&self, plane: &Plane) -> Option<Point3> {
        line_plane(&self.foot, &self.axis, plane)
    }
}

/// The direction of vertex `j` of a regular `sides`-gon in the plane of
/// `e1` and `e2` (step 5).
fn direction(e1: &Vector3, e2: &Vector3, j: usize, sides: usize) -> Vector3 {
    let phi = 2.0 * PI * j as f64 / sides as f64;
    e1 * phi.cos() + e2 * phi.sin()
}

/// A line of the axis parallel to a face: impossible below 90°, but never a
/// panic.
fn parallel_axis() -> JointError {
    JointError::new(
        code::DEGENERATE_JOINT,
        "a dowel's axis runs parallel to a plate face",
    )
    .at(NAME.angle)
}

/// The dowel joint of a `face_to_face` contact (appendix A).
pub fn generate(ctx: &JointContext) -> Result<JointGeometry, JointError> {
    let c = ctx.contact;
    if c.kind != ContactType::FaceToFace {
        return Err(JointError::new(
            code::DEGENERATE_JOINT,
            format!(
                "dowels join two faces (a `face_to_face` contact), this contact is `{}`",
                c.kind.as_str()
            ),
        ));
    }
    // Appendix A, initial parameters (their ranges are the schema's).
    let p = DowelParams::from_checked(&ctx.joint.args);
    let frame = c.frame;
    let tol = ctx.tolerance.distance.max(1e-3);
    if p.count > 1 && p.circle <= tol {
        return Err(JointError::new(
            code::DEGENERATE_JOINT,
            format!(
                "{} dowels on a circle of {}: the dowels would coincide",
                p.count,
                mm(p.circle)
            ),
        )
        .at(NAME.circle)
        .note("give the circle the dowels stand on a diameter, or use one dowel"));
    }
    // The top plate is the one on the +ẑ side (b), the bottom plate a.
    let bottom = Side::new(
        c.a,
        ctx.a,
        c.faces.0,
        "bottom",
        NAME.bottom_offset,
        p.bottom_offset,
        tol,
    )?;
    let top = Side::new(
        c.b,
        ctx.b,
        c.faces.1,
        "top",
        NAME.top_offset,
        p.top_offset,
        tol,
    )?;
    let dowels: Vec<Dowel> = (0..p.count).map(|k| Dowel::new(k, &p, &frame)).collect();
    let r_hole = p.radius + p.clearance / 2.0;

    check_spacing(&p, &dowels, &bottom, &top, &frame, r_hole, tol)?;
    check_overlap(ctx, &p, &dowels, [&bottom, &top], &frame, r_hole, tol)?;
    check_insertion(ctx, &p, &dowels)?;

    let mut out = JointGeometry::new(JointKind::Dowel);
    for d in &dowels {
        for side in [&bottom, &top] {
            let at_contact = d
                .section(r_hole, p.sides, &side.contact)
                .ok_or_else(parallel_axis)?;
            let at_end = d
                .section(r_hole, p.sides, &side.end)
                .ok_or_else(parallel_axis)?;
            // Loops counter-clockwise about ẑ: the upper one first.
            let (upper, lower) = if side.is_top {
                (&at_end, &at_contact)
            } else {
                (&at_contact, &at_end)
            };
            let prism = Solid::ruled(upper, lower);
            let edit = if side.blind {
                ContourEdit::Pocket(prism.clone())
            } else {
                ContourEdit::Hole(hole_loops(side.g, upper, lower, &frame))
            };
            out.subtract.push((side.id, prism));
            out.edits.push((side.id, edit));
        }
        // The dowel: the n_p-gon prism of radius r between the two ends.
        let upper = d
            .section(p.radius, p.sides, &top.end)
            .ok_or_else(parallel_axis)?;
        let lower = d
            .section(p.radius, p.sides, &bottom.end)
            .ok_or_else(parallel_axis)?;
        out.independent.push(Solid::ruled(&upper, &lower));
    }
    Ok(out)
}

/// A through hole's loops for plate `g` from its upper and lower loops (in
/// `ẑ`'s sense, counter-clockwise about `ẑ`): on the plate's top and
/// bottom faces, clockwise about the plate's normal.
fn hole_loops(g: &PlateGeometry, upper: &[Point3], lower: &[Point3], frame: &Frame) -> HoleLoops {
    let up = g.normal.dot(&frame.z) > 0.0;
    let (mut t, mut b) = if up {
        (upper.to_vec(), lower.to_vec())
    } else {
        (lower.to_vec(), upper.to_vec())
    };
    // Counter-clockwise about ẑ is clockwise about a normal against ẑ.
    if up {
        t.reverse();
        b.reverse();
    }
    HoleLoops { top: t, bottom: b }
}

/// P0605: the dowels' axes must not cross inside the bottom plate, and the
/// holes must not overlap one another. The sections of two holes are the
/// same two convex polygons at every level, their centres moving apart
/// linearly with the level; so if they are apart at both ends of the holes
/// and the axes do not cross in between, they are apart everywhere.
fn check_spacing(
    p: &DowelParams,
    dowels: &[Dowel],
    bottom: &Side,
    top: &Side,
    frame: &Frame,
    r_hole: f64,
    tol: f64,
) -> Result<(), JointError> {
    if dowels.len() < 2 {
        return Ok(());
    }
    // Where the axes reach the bottom end: inwards of the joint's centre?
    let Some(lowest) = dowels[0].point_on(&bottom.end) else {
        return Err(parallel_axis());
    };
    let reach = (lowest - frame.origin).dot(&dowels[0].radial);
    if reach <= 0.0 {
        let depth = if p.angle > 0.0 {
            p.circle / 2.0 / p.angle.tan()
        } else {
            0.0
        };
        return Err(JointError::new(
            code::DEGENERATE_JOINT,
            format!(
                "the dowels lean outwards by {}, so their axes meet {} below the contact, inside the {} plate",
                deg(p.angle),
                mm(depth),
                bottom.name
            ),
        )
        .at(NAME.angle)
        .note("make the `angle` smaller, or the `circle` larger"));
    }
    for side in [bottom, top] {
        let sections: Vec<Vec<Point2>> = dowels
            .iter()
            .map(|d| {
                d.section(r_hole, p.sides, &side.end)
                    .map(|s| flat(&s, frame))
            })
            .collect::<Option<_>>()
            .ok_or_else(parallel_axis)?;
        for i in 0..sections.len() {
            for j in i + 1..sections.len() {
                let pen = penetration(&sections[i], &sections[j]);
                if pen > -tol {
                    let what = if pen > 0.0 {
                        format!("overlap by {}", mm(pen))
                    } else {
                        format!("come within {} of each other", mm(-pen))
                    };
                    return Err(JointError::new(
                        code::DEGENERATE_JOINT,
                        format!(
                            "the holes of dowels {} and {} {what} at the far end of their holes in the {} plate",
                            i + 1,
                            j + 1,
                            side.name
                        ),
                    )
                    .at(NAME.circle)
                    .note(format!(
                        "make the `circle` larger, the `radius` smaller, or use fewer dowels (the holes must stay {} apart)",
                        mm(tol)
                    )));
                }
            }
        }
    }
    Ok(())
}

/// What a hole ran into.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bound {
    /// The contact zone.
    Zone,
    /// A plate's outline.
    Outline,
    /// One of a plate's own holes.
    Hole,
}

/// P0603: every hole stays inside the contact zone and inside both plates'
/// outlines, away from their own holes, at both ends of each hole (its
/// plate's contact face and the hole's far end).
fn check_overlap(
    ctx: &JointContext,
    p: &DowelParams,
    dowels: &[Dowel],
    sides: [&Side; 2],
    frame: &Frame,
    r_hole: f64,
    tol: f64,
) -> Result<(), JointError> {
    let zone: Vec<Point2> = ctx.contact.zone.iter().map(|q| frame.to_plane(q)).collect();
    // (overshoot, dowel, bound, plate name, level)
    let mut worst: Option<(f64, usize, Bound, &str, &str)> = None;
    // The zone is recorded first and kept on a tie: "beyond the overlap"
    // reads better than "beyond the outline" where both coincide.
    let mut record = |o: f64, k: usize, b: Bound, name: &'static str, level: &'static str| {
        if worst.is_none_or(|w| o > w.0 + 1e-9) {
            worst = Some((o, k, b, name, level));
        }
    };
    for (k, d) in dowels.iter().enumerate() {
        for side in sides {
            for (plane, at_contact) in [(&side.contact, true), (&side.end, false)] {
                let level = if at_contact {
                    "contact face"
                } else {
                    "far end"
                };
                let hole = d
                    .section(r_hole, p.sides, plane)
                    .map(|s| flat(&s, frame))
                    .ok_or_else(parallel_axis)?;
                let region = side.region(plane, frame).ok_or_else(parallel_axis)?;
                if at_contact {
                    let (o, _) = overshoot(&hole, std::slice::from_ref(&zone));
                    record(o, k, Bound::Zone, side.name, level);
                }
                let (o, loop_index) = overshoot(&hole, &region);
                let bound = if loop_index == 0 {
                    Bound::Outline
                } else {
                    Bound::Hole
                };
                record(o, k, bound, side.name, level);
            }
        }
    }
    let Some((o, k, bound, name, level)) = worst else {
        return Ok(());
    };
    if o <= -tol {
        return Ok(());
    }
    let against = match bound {
        Bound::Zone => "the overlap of the two plates".to_string(),
        Bound::Outline => format!("the outline of the {name} plate"),
        Bound::Hole => format!("a hole of the {name} plate"),
    };
    let at = match (bound, level) {
        (Bound::Zone, _) => String::new(),
        (_, "contact face") => " at its contact face".to_string(),
        _ => " at the far end of its hole".to_string(),
    };
    // Within rounding of the boundary: touching.
    let touch = 1e-6;
    let message = match (bound, o) {
        (Bound::Hole, o) if o > touch => {
            format!("dowel {} reaches {} into {against}{at}", k + 1, mm(o))
        }
        (_, o) if o > touch => format!("dowel {} reaches {} beyond {against}{at}", k + 1, mm(o)),
        (_, o) if o > -touch => format!(
            "dowel {} touches the edge of {against}{at}; a hole must stay {} inside",
            k + 1,
            mm(tol)
        ),
        _ => format!(
            "dowel {} comes within {} of the edge of {against}{at}; a hole must stay {} inside",
            k + 1,
            mm(-o),
            mm(tol)
        ),
    };
    let blame = if p.circle > 0.0 {
        NAME.circle
    } else {
        NAME.radius
    };
    let mut e = JointError::new(code::DOWEL_OUTSIDE_OVERLAP, message)
        .at(blame)
        .note(format!(
            "the holes (radius {} with the clearance) must lie inside the overlap: make the `circle` or the `radius` smaller",
            mm(r_hole)
        ));
    if p.angle > 0.0 {
        e = e.note(format!(
            "the inclination of {} moves the holes' far ends outwards by thickness × tan α",
            deg(p.angle)
        ));
    }
    Err(e)
}

/// P0607: with both holes blind, the dowels are set into one plate before
/// the other comes on, so the insertion must run along every dowel's axis.
fn check_insertion(
    ctx: &JointContext,
    p: &DowelParams,
    dowels: &[Dowel],
) -> Result<(), JointError> {
    if p.top_offset <= 0.0 || p.bottom_offset <= 0.0 {
        return Ok(());
    }
    let travel = ctx.insertion;
    for (k, d) in dowels.iter().enumerate() {
        let off = d.axis.dot(&travel).abs().min(1.0).acos();
        if off > ctx.tolerance.angle {
            let mut e = JointError::new(
                code::INSERTION_NOT_FOLLOWED,
                format!(
                    "both holes are blind (top_offset {}, bottom_offset {}), so the dowels sit in one plate as the other comes on, but the insertion is {} off dowel {}'s axis",
                    mm(p.top_offset),
                    mm(p.bottom_offset),
                    deg(off),
                    k + 1
                ),
            )
            .at(NAME.top_offset)
            .note("make one offset 0, so that the dowels are driven after the plates are together");
            if p.angle > 0.0 && p.count > 1 {
                e = e.note("inclined dowels have no common axis to slide along: blind on both sides they need `angle` 0");
            }
            return Err(e);
        }
    }
    Ok(())
}

/// A loop in the contact frame's coordinates, counter-clockwise.
fn flat(points: &[Point3], frame: &Frame) -> Vec<Point2> {
    let mut q: Vec<Point2> = points.iter().map(|p| frame.to_plane(p)).collect();
    if signed_area(&q) < 0.0 {
        q.reverse();
    }
    q
}

/// The edges of a loop.
fn edges(l: &[Point2]) -> impl Iterator<Item = (Point2, Point2)> + '_ {
    (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()]))
}

/// How deep `p` lies inside the convex counter-clockwise polygon `h`
/// (negative outside).
fn convex_depth(p: &Point2, h: &[Point2]) -> f64 {
    edges(h)
        .map(|(a, b)| {
            let e = b - a;
            let n = nalgebra::Vector2::new(-e.y, e.x) / e.norm().max(f64::MIN_POSITIVE);
            (p - a).dot(&n)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The part of segment `ab` inside the convex counter-clockwise polygon
/// `h` (Cyrus–Beck), as parameters along it.
fn clip(a: &Point2, b: &Point2, h: &[Point2]) -> Option<(f64, f64)> {
    let d = b - a;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for (p, q) in edges(h) {
        let e = q - p;
        let n = nalgebra::Vector2::new(-e.y, e.x);
        let (num, den) = ((a - p).dot(&n), d.dot(&n));
        if den.abs() < 1e-300 {
            if num < 0.0 {
                return None;
            }
        } else if den > 0.0 {
            lo = lo.max(-num / den);
        } else {
            hi = hi.min(-num / den);
        }
        if lo > hi {
            return None;
        }
    }
    Some((lo, hi))
}

/// How far the convex counter-clockwise polygon `h` reaches beyond the
/// region bounded by `loops` (the first the outline, the others holes in
/// it): positive by how much, negative the margin by which it stays inside;
/// with the index of the loop that decides.
fn overshoot(h: &[Point2], loops: &[Vec<Point2>]) -> (f64, usize) {
    let mut worst = (f64::NEG_INFINITY, 0);
    let distance = |v: &Point2, l: &[Point2]| {
        edges(l)
            .map(|(a, b)| point_segment_distance(v, &a, &b))
            .fold(f64::INFINITY, f64::min)
    };
    for v in h {
        let in_outline = loops.first().is_some_and(|o| contains(o, v));
        let in_hole = loops.iter().skip(1).position(|l| contains(l, v));
        let (o, i) = match (in_outline, in_hole) {
            (false, _) => (loops.first().map_or(f64::INFINITY, |l| distance(v, l)), 0),
            (true, Some(i)) => (distance(v, &loops[i + 1]), i + 1),
            (true, None) => loops
                .iter()
                .enumerate()
                .map(|(i, l)| (-distance(v, l), i))
                .fold((f64::NEG_INFINITY, 0), |w, x| if x.0 > w.0 { x } else { w }),
        };
        if o > worst.0 {
            worst = (o, i);
        }
    }
    // A boundary edge that runs through the hole (a reflex corner of the
    // outline, a small hole inside the dowel's): its deepest point.
    for (i, l) in loops.iter().enumerate() {
        for (a, b) in edges(l) {
            let Some((lo, hi)) = clip(&a, &b, h) else {
                continue;
            };
            for s in 0..=8 {
                let t = lo + (hi - lo) * s as f64 / 8.0;
                let depth = convex_depth(&(a + (b - a) * t), h);
                if depth > worst.0 {
                    worst = (depth, i);
                }
            }
        }
    }
    worst
}

/// The penetration of two convex polygons along their best separating
/// edge normal (separating axis test): positive when they overlap, minus
/// their gap along that axis when they do not.
fn penetration(p: &[Point2], q: &[Point2]) -> f64 {
    let mut best = f64::INFINITY;
    for poly in [p, q] {
        for (a, b) in edges(poly) {
            let e = b - a;
            let Some(n) = nalgebra::Vector2::new(-e.y, e.x).try_normalize(1e-300) else {
                continue;
            };
            let range = |l: &[Point2]| {
                l.iter()
                    .map(|v| v.coords.dot(&n))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                        (lo.min(x), hi.max(x))
                    })
            };
            let ((p0, p1), (q0, q1)) = (range(p), range(q));
            best = best.min((p1 - q0).min(q1 - p0));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joints::JointError;
    use crate::joints::testkit::{
        Built, build, cuboid, joint, plate, slab, sweep_penetration, table,
    };
    use crate::mesh::Mesh;
    use crate::model::plate::{extrude, loft};

    const DEG: f64 = PI / 180.0;

    /// The stacked pair: `a` 300×300×20 under `b` 300×300×30, overlapping
    /// on 200×300 (x from 100 to 300) at z = 20.
    fn pair() -> (PlateGeometry, PlateGeometry) {
        (
            cuboid([0.0, 0.0, 0.0], [300.0, 300.0, 20.0]),
            cuboid([100.0, 0.0, 20.0], [400.0, 300.0, 50.0]),
        )
    }

    /// Area of the regular `n`-gon circumscribing a circle of radius `rho`.
    fn polygon_area(rho: f64, n: usize) -> f64 {
        n as f64 * rho * rho * (PI / n as f64).tan()
    }

    /// The analytic volume of one hole or dowel: section × length along
    /// the axis (a depth `h` along the normal is `h / cos α` along it).
    fn prism(rho: f64, n: usize, h: f64, alpha: f64) -> f64 {
        polygon_area(rho, n) * h / alpha.cos()
    }

    fn solid_mesh(solids: &[Solid]) -> Mesh {
        let mut m = Mesh::default();
        for s in solids {
            m.append(&Mesh {
                vertices: s.vertices.clone(),
                triangles: s.triangles().collect(),
            });
        }
        m
    }

    /// Builds the joint between `a` and `b`, `b` moving along `d`.
    fn make(
        a: &PlateGeometry,
        b: &PlateGeometry,
        args: &[(&'static str, f64)],
        d: Vector3,
    ) -> Result<Built, JointError> {
        build(a, b, &joint(JointKind::Dowel, args), 1, d)
    }

    fn error(a: &PlateGeometry, b: &PlateGeometry, args: &[(&'static str, f64)]) -> JointError {
        match make(a, b, args, -Vector3::z()) {
            Ok(_) => panic!("expected an error for {args:?}"),
            Err(e) => e,
        }
    }

    fn holes(b: &Built, plate: PlateId) -> usize {
        b.geometry
            .edits
            .iter()
            .filter(|(p, e)| *p == plate && matches!(e, ContourEdit::Hole(_)))
            .count()
    }

    fn pockets(b: &Built, plate: PlateId) -> Vec<&Solid> {
        b.geometry
            .edits
            .iter()
            .filter(|(p, _)| *p == plate)
            .filter_map(|(_, e)| match e {
                ContourEdit::Pocket(s) => Some(s),
                _ => None,
            })
            .collect()
    }

    /// Volume each plate lost.
    fn removed(b: &Built) -> [f64; 2] {
        [0, 1].map(|i| b.before[i].volume() - b.meshes[i].volume())
    }

    fn closed(b: &Built) {
        for m in &b.meshes {
            assert!(m.is_closed());
            assert!(m.volume() > 0.0);
        }
        for s in &b.geometry.independent {
            let m = solid_mesh(std::slice::from_ref(s));
            assert!(m.is_closed(), "a dowel is not closed");
            assert!(m.volume() > 0.0);
        }
        assert!(b.geometry.add.is_empty());
    }

    fn close(x: f64, y: f64, eps: f64) {
        assert!(
            (x - y).abs() <= eps,
            "{x} differs from {y} by more than {eps}"
        );
    }

    #[test]
    fn one_central_dowel_is_a_straight_hole_through_both_plates() {
        let (a, b) = pair();
        let built = make(&a, &b, &[("radius", 8.0)], -Vector3::z()).unwrap();
        closed(&built);
        assert_eq!((holes(&built, 0), holes(&built, 1)), (1, 1));
        assert_eq!(built.geometry.subtract.len(), 2);
        assert_eq!(built.geometry.independent.len(), 1);
        // The default 16-gon of radius 8 through 20 and 30 mm.
        let [ra, rb] = removed(&built);
        close(ra, prism(8.0, 16, 20.0, 0.0), 1e-6);
        close(rb, prism(8.0, 16, 30.0, 0.0), 1e-6);
        close(built.geometry.independent[0].volume(), ra + rb, 1e-6);
        // Centred on the zone's centre, loops clockwise about the normals.
        for c in &built.contours {
            let h = &c.holes[0];
            let mean = h.top.iter().map(|p| p.coords).sum::<Vector3>() / h.top.len() as f64;
            close(mean.x, 200.0, 1e-9);
            close(mean.y, 150.0, 1e-9);
            let f = Frame::from_z(h.top[0], c.normal).unwrap();
            let ring: Vec<Point2> = h.top.iter().map(|p| f.to_plane(p)).collect();
            assert!(signed_area(&ring) < 0.0);
        }
    }

    #[test]
    fn four_inclined_dowels_remove_their_prisms_and_the_dowels_fill_them() {
        let (a, b) = pair();
        let alpha = 15.0 * DEG;
        let args = [
            ("count", 4.0),
            ("radius", 8.0),
            ("circle", 100.0),
            ("angle", alpha),
            ("sides", 6.0),
        ];
        let built = make(&a, &b, &args, -Vector3::z()).unwrap();
        closed(&built);
        assert_eq!((holes(&built, 0), holes(&built, 1)), (4, 4));
        let [ra, rb] = removed(&built);
        close(ra, 4.0 * prism(8.0, 6, 20.0, alpha), 1e-6);
        close(rb, 4.0 * prism(8.0, 6, 30.0, alpha), 1e-6);
        let dowels: f64 = built.geometry.independent.iter().map(Solid::volume).sum();
        close(dowels, ra + rb, 1e-6);
        let sub: f64 = built
            .geometry
            .subtract
            .iter()
            .map(|(_, s)| s.volume())
            .sum();
        close(sub, ra + rb, 1e-6);
        // Each dowel leans outwards: its top end lies farther from the
        // joint's axis than its bottom end, by (t_1 + t_2)·tan α.
        let centre = built.contact.center;
        for s in &built.geometry.independent {
            let n = s.vertices.len() / 2;
            let mean = |v: &[Point3]| {
                let m = v.iter().map(|p| p.coords).sum::<Vector3>() / v.len() as f64;
                ((m - centre.coords).x.powi(2) + (m - centre.coords).y.powi(2)).sqrt()
            };
            let (upper, lower) = (mean(&s.vertices[..n]), mean(&s.vertices[n..]));
            close(upper - lower, 50.0 * alpha.tan(), 1e-9);
            close(upper, 50.0 + 30.0 * alpha.tan(), 1e-9);
        }
    }

    #[test]
    fn a_face_section_is_stretched_by_one_over_cos_alpha() {
        // Steps 4–5: along the radial direction the section of the prism by
        // the contact plane reaches r_ext / cos α, across it r_ext.
        let (a, b) = pair();
        let built = make(&a, &b, &[], -Vector3::z()).unwrap();
        let frame = built.contact.frame;
        let (r, n, alpha) = (5.0, 8, 25.0 * DEG);
        let p = DowelParams {
            count: 3,
            radius: r,
            circle: 60.0,
            angle: alpha,
            top_offset: 0.0,
            bottom_offset: 0.0,
            sides: n,
            clearance: 0.0,
        };
        let plane = Plane {
            origin: frame.origin,
            normal: frame.z,
        };
        let r_ext = r / (PI / n as f64).cos();
        for k in 0..3 {
            let d = Dowel::new(k, &p, &frame);
            close((d.foot - frame.origin).norm(), 30.0, 1e-9);
            let ring = d.section(r, n, &plane).unwrap();
            let tangent = frame.z.cross(&d.radial);
            let along = |u: &Vector3| {
                ring.iter()
                    .map(|q| (q - d.foot).dot(u))
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            close(along(&d.radial), r_ext / alpha.cos(), 1e-9);
            close(along(&tangent), r_ext, 1e-9);
            close(along(&-d.radial), r_ext / alpha.cos(), 1e-9);
        }
    }

    #[test]
    fn clearance_widens_the_holes_not_the_dowels() {
        let (a, b) = pair();
        let (alpha, c) = (15.0 * DEG, 0.4);
        let args = [
            ("count", 4.0),
            ("radius", 8.0),
            ("circle", 100.0),
            ("angle", alpha),
            ("sides", 6.0),
            ("clearance", c),
        ];
        let built = make(&a, &b, &args, -Vector3::z()).unwrap();
        closed(&built);
        let [ra, rb] = removed(&built);
        close(ra, 4.0 * prism(8.0 + c / 2.0, 6, 20.0, alpha), 1e-6);
        close(rb, 4.0 * prism(8.0 + c / 2.0, 6, 30.0, alpha), 1e-6);
        let dowels: f64 = built.geometry.independent.iter().map(Solid::volume).sum();
        close(dowels, 4.0 * prism(8.0, 6, 50.0, alpha), 1e-6);
        // The holes exceed the dowels by exactly the clearance's ring.
        let ring =
            4.0 * (polygon_area(8.0 + c / 2.0, 6) - polygon_area(8.0, 6)) * 50.0 / alpha.cos();
        close(ra + rb - dowels, ring, 1e-6);
        assert!(ra + rb > dowels);
    }

    #[test]
    fn an_offset_makes_a_blind_hole_a_pocket() {
        let (a, b) = pair();
        let alpha = 15.0 * DEG;
        let base = [
            ("count", 4.0),
            ("radius", 8.0),
            ("circle", 100.0),
            ("angle", alpha),
            ("sides", 6.0),
        ];
        // s_1 = 10: the top plate (b, 30 thick) keeps 10 mm over its pockets,
        // the bottom plate (a) is drilled through.
        let mut args = base.to_vec();
        args.push(("top_offset", 10.0));
        let built = make(&a, &b, &args, -Vector3::z()).unwrap();
        closed(&built);
        assert_eq!((holes(&built, 0), holes(&built, 1)), (4, 0));
        assert!(pockets(&built, 0).is_empty());
        let p = pockets(&built, 1);
        assert_eq!(p.len(), 4);
        for s in &p {
            close(s.volume(), prism(8.0, 6, 20.0, alpha), 1e-6);
            assert!(solid_mesh(&[(*s).clone()]).is_closed());
            // From the contact face (z = 20) to the stop (z = 40).
            let (lo, hi) = s
                .vertices
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v.z), h.max(v.z))
                });
            close(lo, 20.0, 1e-9);
            close(hi, 40.0, 1e-9);
        }
        let [ra, rb] = removed(&built);
        close(ra, 4.0 * prism(8.0, 6, 20.0, alpha), 1e-6);
        close(rb, 0.0, 1e-6);
        let dowels: f64 = built.geometry.independent.iter().map(Solid::volume).sum();
        let pocketed: f64 = p.iter().map(|s| s.volume()).sum();
        close(dowels, ra + pocketed, 1e-6);
        close(dowels, 4.0 * prism(8.0, 6, 40.0, alpha), 1e-6);

        // s_2 = 5 on its own: the bottom plate gets the pockets.
        let mut args = base.to_vec();
        args.push(("bottom_offset", 5.0));
        let built = make(&a, &b, &args, -Vector3::z()).unwrap();
        closed(&built);
        assert_eq!((holes(&built, 0), holes(&built, 1)), (0, 4));
        assert_eq!((pockets(&built, 0).len(), pockets(&built, 1).len()), (4, 0));
        for s in pockets(&built, 0) {
            close(s.volume(), prism(8.0, 6, 15.0, alpha), 1e-6);
        }
        let [_, rb] = removed(&built);
        close(rb, 4.0 * prism(8.0, 6, 30.0, alpha), 1e-6);
    }

    /// A tilted pair with slanted sides: `a` a lofted parallelogram whose top
    /// is shifted over its bottom, `b` an extruded parallelogram on `a`'s top
    /// face, both turned by 35° about (1, 2, 0.5).
    fn tilted() -> (PlateGeometry, PlateGeometry, nalgebra::Rotation3<f64>) {
        let rot = nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, 0.5)),
            35.0 * DEG,
        );
        let quad = |x0: f64, z: f64, dx: f64, dy: f64| -> Vec<Point3> {
            [(0.0, 0.0), (300.0, 0.0), (360.0, 250.0), (60.0, 250.0)]
                .iter()
                .map(|(x, y)| rot * Point3::new(x + x0 + dx, y + dy, z))
                .collect()
        };
        let a = plate(loft(quad(0.0, 20.0, 10.0, 5.0), quad(0.0, 0.0, 0.0, 0.0)));
        let b_outline: Vec<[f64; 3]> = quad(100.0, 20.0, 0.0, 0.0)
            .iter()
            .map(|p| [p.x, p.y, p.z])
            .collect();
        (a, slab(&b_outline, 30.0), rot)
    }

    #[test]
    fn tilted_plates_with_slanted_sides() {
        let (a, b, rot) = tilted();
        let n = rot * Vector3::z();
        let alpha = 10.0 * DEG;
        let args = [
            ("count", 3.0),
            ("radius", 7.0),
            ("circle", 80.0),
            ("angle", alpha),
            ("sides", 8.0),
            ("clearance", 0.2),
        ];
        let built = make(&a, &b, &args, -n).unwrap();
        assert!((built.contact.normal - n).norm() < 1e-9);
        closed(&built);
        let [ra, rb] = removed(&built);
        close(ra, 3.0 * prism(7.1, 8, 20.0, alpha), 1e-6);
        close(rb, 3.0 * prism(7.1, 8, 30.0, alpha), 1e-6);
        let dowels: f64 = built.geometry.independent.iter().map(Solid::volume).sum();
        close(dowels, 3.0 * prism(7.0, 8, 50.0, alpha), 1e-6);
        // Every hole loop lies on its plate's faces.
        for (c, g) in built.contours.iter().zip([&a, &b]) {
            for h in &c.holes {
                for (t, bo) in h.top.iter().zip(&h.bottom) {
                    assert!(g.top_plane.signed_distance(t).abs() < 1e-9);
                    assert!(g.bottom_plane.signed_distance(bo).abs() < 1e-9);
                }
            }
        }
        // b comes down onto a along -n without running into it; from below
        // it would pass through a.
        let [ma, mb] = &built.meshes;
        assert!(sweep_penetration(mb, ma, &-n, 40.0, 4) < 1e-6);
        assert!(sweep_penetration(mb, ma, &n, 40.0, 4) > 1.0);
    }

    #[test]
    fn a_top_plate_upside_down_gets_its_loops_on_its_own_faces() {
        let (a, _) = pair();
        // b's normal points down (-z): its top face is the contact face at
        // z = 20, its bottom face the far face at z = 50.
        let quad = |z: f64| -> Vec<Point3> {
            [[100.0, 0.0], [100.0, 300.0], [400.0, 300.0], [400.0, 0.0]]
                .map(|[x, y]| Point3::new(x, y, z))
                .to_vec()
        };
        let b = plate(loft(quad(20.0), quad(50.0)));
        assert!(b.normal.z < 0.0);
        let alpha = 15.0 * DEG;
        let args = [
            ("count", 4.0),
            ("radius", 8.0),
            ("circle", 100.0),
            ("angle", alpha),
            ("sides", 6.0),
        ];
        let built = make(&a, &b, &args, -Vector3::z()).unwrap();
        assert_eq!(built.contact.faces, (FaceRef::Top, FaceRef::Top));
        closed(&built);
        let [ra, rb] = removed(&built);
        close(ra, 4.0 * prism(8.0, 6, 20.0, alpha), 1e-6);
        close(rb, 4.0 * prism(8.0, 6, 30.0, alpha), 1e-6);
        let c = &built.contours[1];
        for h in &c.holes {
            assert!(h.top.iter().all(|p| (p.z - 20.0).abs() < 1e-9));
            assert!(h.bottom.iter().all(|p| (p.z - 50.0).abs() < 1e-9));
            let f = Frame::from_z(h.top[0], c.normal).unwrap();
            let ring: Vec<Point2> = h.top.iter().map(|p| f.to_plane(p)).collect();
            assert!(signed_area(&ring) < 0.0, "not clockwise about the normal");
        }
        // The same holes as with b the right way up, loops aside.
        let upright = make(&a, &pair().1, &args, -Vector3::z()).unwrap();
        close(upright.meshes[1].volume(), built.meshes[1].volume(), 1e-6);
        // A blind hole in it stops 10 mm below its far (bottom) face.
        let mut blind = args.to_vec();
        blind.push(("top_offset", 10.0));
        let built = make(&a, &b, &blind, -Vector3::z()).unwrap();
        for s in pockets(&built, 1) {
            let hi = s
                .vertices
                .iter()
                .map(|v| v.z)
                .fold(f64::NEG_INFINITY, f64::max);
            close(hi, 40.0, 1e-9);
            close(s.volume(), prism(8.0, 6, 20.0, alpha), 1e-6);
        }
    }

    #[test]
    fn the_plates_come_together_along_the_insertion_and_the_dowels_do_not_depend_on_it() {
        let (a, b) = pair();
        let args = [
            ("count", 4.0),
            ("radius", 8.0),
            ("circle", 100.0),
            ("angle", 15.0 * DEG),
            ("sides", 6.0),
            ("top_offset", 10.0),
        ];
        let straight = make(&a, &b, &args, -Vector3::z()).unwrap();
        let d = Vector3::new(0.6, 0.3, -1.0).normalize();
        let tilted = make(&a, &b, &args, d).unwrap();
        // The dowels are driven after the plates are together.
        assert_eq!(straight.geometry, tilted.geometry);
        let [ma, mb] = &tilted.meshes;
        assert!(sweep_penetration(mb, ma, &d, 60.0, 6) < 1e-6);
        assert!(sweep_penetration(mb, ma, &-d, 60.0, 6) > 1.0);
        assert!(sweep_penetration(mb, ma, &-Vector3::z(), 60.0, 6) < 1e-6);
    }

    #[test]
    fn dowels_leaning_outwards_lock_the_plates() {
        let (a, b) = pair();
        let lock = |alpha: f64| {
            let args = [
                ("count", 4.0),
                ("radius", 8.0),
                ("circle", 100.0),
                ("angle", alpha),
                ("sides", 6.0),
            ];
            let built = make(&a, &b, &args, -Vector3::z()).unwrap();
            let dowels = solid_mesh(&built.geometry.independent);
            assert!(dowels.is_closed());
            // b lifted off along +z with the dowels in place (equivalently,
            // b coming down along -z onto the dowels already standing).
            sweep_penetration(&built.meshes[1], &dowels, &-Vector3::z(), 40.0, 8)
        };
        assert!(lock(15.0 * DEG) > 1.0);
        assert!(lock(0.0) < 1e-6);
    }

    #[test]
    fn several_dowels_need_a_circle() {
        let (a, b) = pair();
        let e = error(&a, &b, &[("count", 2.0)]);
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert_eq!(e.parameter, Some("circle"));
        assert!(e.message.contains("would coincide"), "{}", e.message);
    }

    #[test]
    fn an_offset_must_leave_a_hole() {
        let (a, b) = pair();
        let e = error(&a, &b, &[("top_offset", 30.0)]);
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert_eq!(e.parameter, Some("top_offset"));
        assert!(
            e.message.contains("top plate (30 mm thick)"),
            "{}",
            e.message
        );
        let e = error(&a, &b, &[("bottom_offset", 25.0)]);
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert_eq!(e.parameter, Some("bottom_offset"));
        assert!(
            e.message.contains("bottom plate (20 mm thick)"),
            "{}",
            e.message
        );
        // Just below the thickness there is a hole.
        assert!(make(&a, &b, &[("bottom_offset", 19.0)], -Vector3::z()).is_ok());
    }

    #[test]
    fn holes_must_not_overlap_one_another() {
        let (a, b) = pair();
        // Centres 20·sin 45° = 14.1 mm apart, holes 16.2 mm across.
        let e = error(&a, &b, &[("count", 4.0), ("circle", 20.0), ("radius", 8.0)]);
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert_eq!(e.parameter, Some("circle"));
        assert!(e.message.contains("overlap by"), "{}", e.message);
        // Leaning outwards, the holes come closer in the bottom plate: apart
        // on the contact plane, they overlap at its far face.
        let args = [
            ("count", 4.0),
            ("circle", 40.0),
            ("radius", 8.0),
            ("angle", 30.0 * DEG),
        ];
        let e = error(&a, &b, &args);
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert!(e.message.contains("bottom plate"), "{}", e.message);
        assert!(make(&a, &b, &args[..3], -Vector3::z()).is_ok());
        // Leaning so far that the axes cross inside the bottom plate.
        let e = error(
            &a,
            &b,
            &[
                ("count", 2.0),
                ("circle", 20.0),
                ("radius", 2.0),
                ("angle", 60.0 * DEG),
            ],
        );
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert_eq!(e.parameter, Some("angle"));
        assert!(e.message.contains("5.774 mm below"), "{}", e.message);
    }

    #[test]
    fn holes_must_stay_inside_the_overlap() {
        let (a, b) = pair();
        // Four on a 200 mm circle: two of them sit on the zone's long edges
        // (100 mm off the centre) and reach out by r_ext = 6 / cos(π/16).
        let e = error(&a, &b, &[("count", 4.0), ("circle", 200.0)]);
        assert_eq!(e.code, code::DOWEL_OUTSIDE_OVERLAP);
        assert_eq!(e.parameter, Some("circle"));
        let reach = format!("reaches {} beyond the overlap", mm(6.0 / (PI / 16.0).cos()));
        assert!(e.message.contains(&reach), "{}", e.message);
        // One central dowel too large for the 200 mm wide zone.
        let e = error(&a, &b, &[("radius", 110.0)]);
        assert_eq!(e.code, code::DOWEL_OUTSIDE_OVERLAP);
        assert_eq!(e.parameter, Some("radius"));
        // Two along the zone's 300 mm length (the frame's x): inside on the
        // contact plane (130 + 8.2 < 150), but leaning out of the top plate's
        // far face: 130 + 30·tan 30° + 8.2 / cos 30° > 150.
        let leaning = [("count", 2.0), ("circle", 260.0), ("radius", 8.0)];
        assert!(make(&a, &b, &leaning, -Vector3::z()).is_ok());
        let mut args = leaning.to_vec();
        args.push(("angle", 30.0 * DEG));
        let e = error(&a, &b, &args);
        assert_eq!(e.code, code::DOWEL_OUTSIDE_OVERLAP);
        let r_x = 8.0 / (PI / 16.0).cos() / (30.0 * DEG).cos();
        let reach = 130.0 + 30.0 * (30.0 * DEG).tan() + r_x - 150.0;
        let expected = format!(
            "reaches {} beyond the outline of the top plate at the far end of its hole",
            mm(reach)
        );
        assert!(e.message.contains(&expected), "{}", e.message);
        // Touching the edge is not inside.
        let r_touch = 100.0 * (PI / 16.0).cos();
        let e = error(&a, &b, &[("radius", r_touch)]);
        assert_eq!(e.code, code::DOWEL_OUTSIDE_OVERLAP);
        assert!(e.message.contains("touches the edge"), "{}", e.message);
        // Closer than the distance tolerance (0.1 mm) is not inside either.
        let e = error(&a, &b, &[("radius", r_touch - 0.05)]);
        assert_eq!(e.code, code::DOWEL_OUTSIDE_OVERLAP);
        let within = format!("comes within {}", mm(0.05 / (PI / 16.0).cos()));
        assert!(e.message.contains(&within), "{}", e.message);
        assert!(make(&a, &b, &[("radius", r_touch - 0.2)], -Vector3::z()).is_ok());
    }

    #[test]
    fn holes_must_keep_away_from_a_plates_own_holes() {
        let outline = [[0.0, 0.0], [300.0, 0.0], [300.0, 300.0], [0.0, 300.0]]
            .map(|[x, y]| Point3::new(x, y, 0.0));
        // A 10 mm square hole at the zone's centre, clockwise.
        let hole = [
            [195.0, 145.0],
            [195.0, 155.0],
            [205.0, 155.0],
            [205.0, 145.0],
        ]
        .map(|[x, y]| Point3::new(x, y, 0.0))
        .to_vec();
        let a = plate(extrude(&outline, 20.0, &[hole]).unwrap());
        let (_, b) = pair();
        // The central dowel would swallow it.
        let e = error(&a, &b, &[("radius", 8.0)]);
        assert_eq!(e.code, code::DOWEL_OUTSIDE_OVERLAP);
        assert!(
            e.message.contains("into a hole of the bottom plate"),
            "{}",
            e.message
        );
        // Four on a 60 mm circle keep clear of it.
        let built = make(
            &a,
            &b,
            &[("count", 4.0), ("circle", 60.0), ("radius", 8.0)],
            -Vector3::z(),
        )
        .unwrap();
        closed(&built);
        assert_eq!(built.contours[0].holes.len(), 5);
    }

    #[test]
    fn blind_on_both_sides_the_insertion_must_follow_the_dowels() {
        let (a, b) = pair();
        let straight = [
            ("count", 4.0),
            ("radius", 8.0),
            ("circle", 100.0),
            ("top_offset", 10.0),
            ("bottom_offset", 5.0),
        ];
        let built = make(&a, &b, &straight, -Vector3::z()).unwrap();
        assert_eq!((pockets(&built, 0).len(), pockets(&built, 1).len()), (4, 4));
        let e = match make(&a, &b, &straight, Vector3::new(0.5, 0.0, -1.0)) {
            Err(e) => e,
            Ok(_) => panic!("a tilted insertion over standing dowels"),
        };
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        let mut inclined = straight.to_vec();
        inclined.push(("angle", 15.0 * DEG));
        let e = match make(&a, &b, &inclined, -Vector3::z()) {
            Err(e) => e,
            Ok(_) => panic!("inclined dowels blind on both sides"),
        };
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        assert!(e.message.contains("15°"), "{}", e.message);
    }

    #[test]
    fn contours_snapshot() {
        let (a, b) = pair();
        let args = [
            ("count", 4.0),
            ("radius", 8.0),
            ("circle", 100.0),
            ("angle", 15.0 * DEG),
            ("sides", 6.0),
        ];
        let built = make(&a, &b, &args, -Vector3::z()).unwrap();
        insta::assert_snapshot!(
            "dowel_four_inclined",
            table(&built.contours, &["plate a", "plate b"])
        );
    }
}
