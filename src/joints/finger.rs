//! The finger joint of a `side_to_side` contact (paper appendix D, "Finger
//! joint"): a complementary pattern on the two sides of the shared edge, so
//! that every finger of one plate fills a notch of the other.
//!
//! # Construction
//!
//! Plate `a` (the contact's first plate) puts side `i` on side `j` of plate
//! `b`; the two side faces coincide in the side plane Σ. The axis
//! â = the contact's `edge` runs along the line where the sides meet (as `a`'s
//! loop runs along side `i`); `u` is the position along â from the zone's
//! centre, `Π_u` the section plane through `u` perpendicular to â.
//!
//! - **Layout** (appendix D, step 4, the start locations d₁,ᵢ and d₂,ⱼ):
//!   the fingers of `a` (n₁ of width w₁) and of `b` (n₂ of width w₂)
//!   alternate along â, `s` apart; the pattern, l_j = n₁(w₁+s) + n₂(w₂+s) − s
//!   long, is centred on the part of the edge both sides share. The plate
//!   with more fingers starts with ⌊Δn/2⌋ of its extra fingers, then the two
//!   alternate, then its remaining fingers follow (Δn = |n₁ − n₂|). When
//!   Δn > 1 two fingers of one plate follow each other with no finger of the
//!   other between them. Our reading: the stretch between them is a notch of
//!   neither plate (no finger of the other plate goes there), so both plates
//!   keep their own shape there: the slot between the two fingers belongs to
//!   the other plate, which keeps its material in it, as it does beyond the
//!   two ends of the pattern. With `s = 0` the two fingers are one finger
//!   twice as wide.
//! - **Depth out of plane** (step 3, the length of the fingers): in `Π_u`
//!   the line `L = a_top ∩ Π_u`, with `s` increasing from Σ into `b`'s side,
//!   meets `b`'s slab (between its top and bottom planes) in
//!   `[s_min, s_max]`. Where `a` has a finger its top contour goes out to
//!   `s = max(0, s_max)`, where `b` has a finger (a notch of `a`) it comes
//!   back to `s = min(0, s_min)`; the same for `a`'s bottom, and for `b`'s two
//!   lines against `a`'s slab. A finger of one plate thus fills the
//!   parallelogram where the two slabs cross: its tip lies in the other
//!   plate's far face (flush), its inner face in its own plate's face, and
//!   the notch it fills is exactly the other plate's share of that
//!   parallelogram. This is the paper's l₁ = t₂/|ẑ₁·x̂₂| measured along `a`'s
//!   plane for any dihedral angle and any two thicknesses, with no special
//!   case; each point is the meeting point of three planes (the plate's
//!   face, the stopping plane, the lateral plane at `u`).
//! - **Depth in plane** (the contact's `in_plane`, the dihedral angle 150° or
//!   more): there the slabs do not cross in a parallelogram (they are
//!   parallel when the plates are coplanar, so `slab_b ∩ L` is unbounded, and
//!   the paper's step 3 divides by |ẑ₁·x̂₂| = 0). The fingers are then as long
//!   as the thicker plate is thick, measured in their plate's plane
//!   perpendicular to the edge: the tips of `a`'s fingers and the floors of
//!   `b`'s notches lie in the plane parallel to Σ at that distance into
//!   `b`, and the other way round.
//! - **Lateral faces** are the planes `Π_u` at the ends of each finger:
//!   perpendicular to â, they contain every direction the default domain
//!   allows (a half circle perpendicular to the edge).
//! - **Clearance**: each finger narrows by `clearance/2` at each lateral
//!   face, each notch widens by `clearance/2`; a lateral face at an end of
//!   the shared edge has no mating face and gets none. Tips and notch floors
//!   get none.
//! - **Fit**: fingers wider than the shared edge, or a pattern longer than
//!   it, are P0602; fingers the clearance leaves no width to are P0605;
//!   notches that would cut through the plate's outline (a plate too narrow
//!   behind its side, a notch beside a sharp corner) are P0601.
//!
//! # Insertion
//!
//! The joint's shape does not depend on the insertion vector: the lateral
//! faces contain every direction perpendicular to â, the only faces that
//! mate across the travel are the notch floors (where a finger of the other
//! plate bears), and Σ where neither plate has a finger. The relative
//! travel must therefore be perpendicular to â (within `tolerance.angle`),
//! and each plate must travel towards the finger that fills its notch
//! (`travel(p) · n ≥ 0`, `n` the outward normal of `p`'s notch floor). In
//! plane that is the default half circle. Out of plane it is narrower: the
//! directions between the two plates' planes (at a 90° box corner, the
//! quarter circle about the bisector of the two plates, not the whole half
//! circle: sliding along the mitre drives the fingers into each other). An
//! insertion outside is refused (P0607), never clipped.

use crate::diagnostics::code;
use crate::geometry::intersect::first_contact;
use crate::geometry::{Frame, Plane, Point2, Point3, Vector3, vector_text};
use crate::model::joint_params::{FingerNames, FingerParams};
use crate::model::measure::{deg, mm, too_large};
use crate::model::{JointKind, PlateGeometry, PlateId};
use crate::topology::{ContactGeometry, FaceRef};

use super::construct::{extent_along, line_plane, offset, side_plane, three_planes};
use super::{ContourEdit, JointContext, JointError, JointGeometry, Solid};

/// The parameters' names, for the diagnostics that blame one.
const NAME: FingerNames = FingerParams::NAME;

/// Positions along â closer than this are one position, mm.
const EPS: f64 = 1e-9;

/// Which plate of the contact a finger belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Owner {
    A,
    B,
}

/// A finger of the pattern along â, nominal (before the clearance).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    owner: Owner,
    lo: f64,
    hi: f64,
}

/// Where one of a plate's face lines stops in a section `Π_u`.
#[derive(Clone, Copy, Debug)]
enum Stop {
    /// On Σ: the plate keeps its side there.
    Side,
    /// Where the line meets this plane.
    At(Plane),
    /// Where the face plane (the mating plate's, at a fold) meets this
    /// plane: an in-plane finger's tip in the other plate's slab.
    Into(Plane, Plane),
}

/// The stops of a plate's (top, bottom) lines at its fingers and at its
/// notches.
#[derive(Clone, Copy, Debug)]
struct Stops {
    finger: [Stop; 2],
    notch: [Stop; 2],
}

/// What a plate does over a stretch of the edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Finger,
    Notch,
}

/// A stretch of the edge where a plate has a finger or a notch.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stretch {
    lo: f64,
    hi: f64,
    state: State,
}

/// One plate's side in the contact.
struct Side<'g> {
    plate: PlateId,
    g: &'g PlateGeometry,
    index: usize,
    /// The side's plane Σ, its normal out of the plate.
    sigma: Plane,
    /// The planes of the plate's top and bottom faces.
    faces: [Plane; 2],
    /// The side's top and bottom edges: start and vector to the end.
    edges: [(Point3, Vector3); 2],
    /// In the plate's faces, perpendicular to â, from Σ out of the plate
    /// into the other one (the direction of `s` on its lines).
    across: Vector3,
    /// Whether the plate's loop runs along +â on this side.
    forward: bool,
}

/// The plane `Π_u`: through `origin + u·â`, perpendicular to â.
fn lateral(origin: &Point3, axis: &Vector3, u: f64) -> Plane {
    Plane {
        origin: origin + axis * u,
        normal: *axis,
    }
}

fn degenerate(message: impl Into<String>) -> JointError {
    JointError::new(code::DEGENERATE_JOINT, message)
}

impl<'g> Side<'g> {
    fn new(
        plate: PlateId,
        g: &'g PlateGeometry,
        index: usize,
        axis: &Vector3,
    ) -> Result<Side<'g>, JointError> {
        let n = g.top.len();
        if index >= n || g.bottom.len() != n {
            return Err(degenerate(format!(
                "the contact names side {index} of a plate with {n} sides"
            )));
        }
        let k = (index + 1) % n;
        let sigma = side_plane(g, index);
        let across = g
            .normal
            .cross(axis)
            .try_normalize(1e-9)
            .ok_or_else(|| degenerate("the shared edge is perpendicular to a plate's faces"))?;
        let across = if across.dot(&sigma.normal) < 0.0 {
            -across
        } else {
            across
        };
        if across.dot(&sigma.normal) < 1e-6 {
            return Err(degenerate(
                "a side in contact lies in its plate's plane: there is no edge to cut fingers across",
            ));
        }
        let edges = [
            (g.top[index], g.top[k] - g.top[index]),
            (g.bottom[index], g.bottom[k] - g.bottom[index]),
        ];
        Ok(Side {
            plate,
            g,
            index,
            sigma,
            faces: [g.top_plane, g.bottom_plane],
            edges,
            across,
            forward: edges[0].1.dot(axis) > 0.0,
        })
    }

    /// The point of the side's edge `line` (0 top, 1 bottom) in `lat`.
    fn on_side(&self, line: usize, lat: &Plane) -> Result<Point3, JointError> {
        let (p, d) = self.edges[line];
        line_plane(&p, &d, lat)
            .ok_or_else(|| degenerate("a side's edge is perpendicular to the shared edge"))
    }

    /// The point where face line `line` stops at `stop` in `lat`.
    fn point(&self, line: usize, stop: &Stop, lat: &Plane) -> Result<Point3, JointError> {
        match stop {
            Stop::Side => self.on_side(line, lat),
            Stop::At(plane) => three_planes(&self.faces[line], plane, lat)
                .ok_or_else(|| degenerate("a finger's end plane is parallel to the plate's face")),
            Stop::Into(plane, face) => three_planes(face, plane, lat)
                .ok_or_else(|| degenerate("a finger's end plane is parallel to the plate's face")),
        }
    }

    /// (top, bottom) on the side in `lat`.
    fn pair_on_side(&self, lat: &Plane) -> Result<(Point3, Point3), JointError> {
        Ok((self.on_side(0, lat)?, self.on_side(1, lat)?))
    }

    /// (top, bottom) at `stops` in `lat`.
    fn pair(&self, stops: &[Stop; 2], lat: &Plane) -> Result<(Point3, Point3), JointError> {
        Ok((
            self.point(0, &stops[0], lat)?,
            self.point(1, &stops[1], lat)?,
        ))
    }

    /// The section of a finger or notch in `lat`: on Σ at the top, out (or
    /// in) to the stops, back to Σ at the bottom; points that stay on Σ are
    /// left out (the section is then a triangle).
    fn section(&self, stops: &[Stop; 2], lat: &Plane) -> Result<Vec<Point3>, JointError> {
        let (t0, b0) = self.pair_on_side(lat)?;
        let mut out = vec![t0];
        for (line, stop) in stops.iter().enumerate() {
            if matches!(stop, Stop::At(_) | Stop::Into(..)) {
                out.push(self.point(line, stop, lat)?);
            }
        }
        out.push(b0);
        Ok(out)
    }

    /// Whether the plate's top and bottom outlines, `points` inserted into
    /// the side, stay simple and clear of the plate's holes: a notch too
    /// deep for the plate, or too close to a sharp corner, cuts through
    /// another side. Consecutive repeats and the spikes left where a notch
    /// starts at a side's end (the side's end vertex stays in the loop, and
    /// the notch's lateral face runs back from it) are not crossings.
    fn stays_simple(&self, points: &[(Point3, Point3)], touch: f64) -> bool {
        let Some(frame) = Frame::from_z(self.g.top[0], self.g.normal) else {
            return false;
        };
        let flat = |l: &[Point3]| -> Vec<Point2> { l.iter().map(|p| frame.to_plane(p)).collect() };
        for line in 0..2 {
            let pick = |pair: &(Point3, Point3)| if line == 0 { pair.0 } else { pair.1 };
            let outline = if line == 0 {
                &self.g.top
            } else {
                &self.g.bottom
            };
            let mut ring: Vec<Point3> = Vec::with_capacity(outline.len() + points.len());
            for (k, p) in outline.iter().enumerate() {
                ring.push(*p);
                if k == self.index {
                    ring.extend(points.iter().map(pick));
                }
            }
            let mut rings = vec![without_spikes(flat(&ring), touch)];
            for h in &self.g.holes {
                rings.push(flat(if line == 0 { &h.top } else { &h.bottom }));
            }
            let refs: Vec<&[Point2]> = rings.iter().map(|r| r.as_slice()).collect();
            if rings[0].len() < 3 || first_contact(&refs, touch).is_some() {
                return false;
            }
        }
        true
    }
}

/// `ring` without consecutive repeats (within `eps`) and without spikes (a
/// vertex where the loop turns back on itself).
fn without_spikes(mut ring: Vec<Point2>, eps: f64) -> Vec<Point2> {
    loop {
        let n = ring.len();
        if n < 3 {
            return ring;
        }
        let found = (0..n).find(|&i| {
            let (prev, v, next) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
            let (d1, d2) = (v - prev, next - v);
            d1.norm() <= eps
                || (d1.perp(&d2).abs() <= eps * (d1.norm() + d2.norm()) && d1.dot(&d2) < 0.0)
        });
        match found {
            Some(i) => {
                ring.remove(i);
            }
            None => return ring,
        }
    }
}

/// Where the lines of plate `p` stop out of plane (appendix D, step 3, in
/// the general form of the module doc): each of `p`'s face lines in `lat`
/// against the slab of `q`.
fn section_stops(p: &Side, q: &Side, lat: &Plane, eps: f64) -> Result<Stops, JointError> {
    let mut finger = [Stop::Side; 2];
    let mut notch = [Stop::Side; 2];
    for line in 0..2 {
        let p0 = p.on_side(line, lat)?;
        // L(s) = p0 + s·across meets q's face planes at s = (o − p0)·n / (across·n).
        let mut hits: Vec<(f64, Plane)> = Vec::with_capacity(2);
        for plane in &q.faces {
            let den = p.across.dot(&plane.normal);
            if den.abs() < 1e-9 {
                return Err(degenerate(
                    "the plates are parallel: their slabs do not cross (an in-plane contact)",
                ));
            }
            hits.push(((plane.origin - p0).dot(&plane.normal) / den, *plane));
        }
        hits.sort_by(|x, y| x.0.total_cmp(&y.0));
        let ((s_min, enter), (s_max, exit)) = (hits[0], hits[1]);
        // A finger goes out to s = max(0, s_max), a notch back to min(0, s_min).
        if s_max > eps {
            finger[line] = Stop::At(exit);
        }
        if s_min < -eps {
            notch[line] = Stop::At(enter);
        }
    }
    Ok(Stops { finger, notch })
}

/// The tip plane of `p`'s fingers in plane: parallel to Σ, as far into the
/// other plate as the thicker plate is thick, measured along `p`'s plane.
fn in_plane_tip(p: &Side, thickness: f64) -> Plane {
    offset(&p.sigma, thickness * p.across.dot(&p.sigma.normal))
}

/// The fingers' order along â (appendix D, step 4): for n₁ ≥ n₂, ⌊Δn/2⌋
/// fingers of the first plate, then n₂ pairs (first, second), then the rest
/// of the first plate's; the other way round for n₁ < n₂.
fn order(n1: usize, n2: usize) -> Vec<Owner> {
    let (more, less, nm, nl) = if n1 >= n2 {
        (Owner::A, Owner::B, n1, n2)
    } else {
        (Owner::B, Owner::A, n2, n1)
    };
    let head = (nm - nl) / 2;
    let mut out = vec![more; head];
    for _ in 0..nl {
        out.push(more);
        out.push(less);
    }
    out.extend(std::iter::repeat_n(more, nm - head - nl));
    out
}

/// The nominal fingers from `start`, `spacing` apart; fingers of one plate
/// that touch (`spacing` 0) are one finger.
fn layout(owners: &[Owner], widths: (f64, f64), spacing: f64, start: f64) -> Vec<Piece> {
    let mut out: Vec<Piece> = Vec::with_capacity(owners.len());
    let mut at = start;
    for &owner in owners {
        let w = if owner == Owner::A {
            widths.0
        } else {
            widths.1
        };
        match out.last_mut() {
            Some(last) if last.owner == owner && at - last.hi <= EPS => last.hi = at + w,
            _ => out.push(Piece {
                owner,
                lo: at,
                hi: at + w,
            }),
        }
        // From the end of the finger just placed, so that touching ends are
        // the same number.
        at = out.last().map_or(at, |p| p.hi) + spacing;
    }
    out
}

/// The stretches of plate `who`: its fingers narrowed, the other plate's
/// fingers (its notches) widened, by `clearance/2` at each lateral face
/// that is not at an end `[lo, hi]` of the shared edge. Sorted, disjoint
/// (touching ones share their end exactly).
fn stretches(pieces: &[Piece], who: Owner, clearance: f64, (lo, hi): (f64, f64)) -> Vec<Stretch> {
    let half = clearance / 2.0;
    let mut out: Vec<Stretch> = Vec::with_capacity(pieces.len());
    for p in pieces {
        let (at_lo, at_hi) = (p.lo - lo <= EPS, hi - p.hi <= EPS);
        let s = if p.owner == who {
            Stretch {
                lo: if at_lo { p.lo } else { p.lo + half },
                hi: if at_hi { p.hi } else { p.hi - half },
                state: State::Finger,
            }
        } else {
            Stretch {
                lo: if at_lo { p.lo } else { (p.lo - half).max(lo) },
                hi: if at_hi { p.hi } else { (p.hi + half).min(hi) },
                state: State::Notch,
            }
        };
        match out.last_mut() {
            // Two widened notches that meet are one notch.
            Some(last)
                if last.state == State::Notch && s.state == State::Notch && s.lo <= last.hi =>
            {
                last.hi = last.hi.max(s.hi)
            }
            _ => out.push(s),
        }
    }
    out
}

/// "3 fingers of 50 mm", "2 fingers of 50 mm and 3 of 40 mm".
fn describe(n1: usize, w1: f64, n2: usize, w2: f64) -> String {
    let fingers = |n: usize| if n == 1 { "finger" } else { "fingers" };
    if (w1 - w2).abs() <= EPS {
        format!("{} {} of {}", n1 + n2, fingers(n1 + n2), mm(w1))
    } else {
        format!("{n1} {} of {} and {n2} of {}", fingers(n1), mm(w1), mm(w2))
    }
}

/// The fit checks against the shared edge, `length` long; the pattern's
/// length l_j when the fingers fit.
fn check_fit(ctx: &JointContext, p: &FingerParams, length: f64) -> Result<f64, JointError> {
    let blame_width = |other: bool| {
        if other && ctx.given(NAME.width_other) {
            NAME.width_other
        } else {
            NAME.width
        }
    };
    for (w, other) in [(p.width, false), (p.width_other, true)] {
        if w > length + EPS {
            return Err(JointError::new(
                code::FINGERS_DO_NOT_FIT,
                format!(
                    "a finger of {} is wider than the shared edge, {} long",
                    mm(w),
                    mm(length)
                ),
            )
            .at(blame_width(other))
            .note(format!("make the fingers at most {} wide", mm(length))));
        }
    }
    // Appendix D, step 4: l_j = n₁(w₁ + s) + n₂(w₂ + s) − s.
    let total = p.count as f64 * (p.width + p.spacing)
        + p.count_other as f64 * (p.width_other + p.spacing)
        - p.spacing;
    if total > length + EPS {
        let with = if p.spacing > 0.0 {
            format!(" with {} spacing", mm(p.spacing))
        } else {
            String::new()
        };
        let blame = if ctx.given(NAME.count) {
            NAME.count
        } else if ctx.given(NAME.count_other) {
            NAME.count_other
        } else if ctx.given(NAME.width) {
            NAME.width
        } else {
            NAME.count
        };
        return Err(JointError::new(
            code::FINGERS_DO_NOT_FIT,
            too_large(
                &format!(
                    "{}{with}",
                    describe(p.count, p.width, p.count_other, p.width_other)
                ),
                p.count + p.count_other,
                total,
                "shared edge",
                length,
            ),
        )
        .at(blame)
        .note("use fewer or narrower fingers, or less spacing"));
    }
    for (w, other) in [(p.width, false), (p.width_other, true)] {
        if w - p.clearance <= ctx.tolerance.distance {
            return Err(degenerate(format!(
                "fingers of {} narrowed by a clearance of {} ({} off each side) have no width left ({})",
                mm(w),
                mm(p.clearance),
                mm(p.clearance / 2.0),
                mm(w - p.clearance)
            ))
            .at(if ctx.given(NAME.clearance) {
                NAME.clearance
            } else {
                blame_width(other)
            })
            .note("make the clearance smaller than the fingers' width"));
        }
    }
    Ok(total)
}

/// Builds the finger joint of a `side_to_side` contact.
pub fn generate(ctx: &JointContext) -> Result<JointGeometry, JointError> {
    let contact = ctx.contact;
    let (ia, ib) = match contact.faces {
        (FaceRef::Side(i), FaceRef::Side(j)) => (i, j),
        (fa, fb) => {
            return Err(degenerate(format!(
                "fingers are cut into the outlines of two plates, but this contact is between {fa:?} and {fb:?}"
            ))
            .note("discard the contact with `contact(A, B): none;` or join the plates otherwise"));
        }
    };
    // Two outline sides in contact make a `side_to_side` contact.
    let ContactGeometry::SideToSide { edge, in_plane } = contact.geometry else {
        return Err(degenerate("the contact has no shared edge"));
    };
    let axis = edge
        .try_normalize(1e-12)
        .ok_or_else(|| degenerate("the contact has no shared edge"))?;
    let tol = ctx.tolerance;
    let sin_tol = tol.angle.sin();

    // Appendix D, initial parameters (their ranges are the schema's).
    let params = FingerParams::from_checked(&ctx.joint.args);
    let FingerParams {
        count: n1,
        count_other: n2,
        width: w1,
        width_other: w2,
        spacing,
        clearance,
    } = params;

    // Fingers slide across the edge, never along it.
    let travel_b = ctx.travel(contact.b);
    let along = travel_b.dot(&axis);
    if along.abs() > sin_tol {
        return Err(JointError::new(
            code::INSERTION_NOT_FOLLOWED,
            format!(
                "the insertion vector runs {} along the shared edge: the fingers' sides are perpendicular to the edge, so they slide across it, never along it",
                deg(along.abs().clamp(0.0, 1.0).asin())
            ),
        )
        .note("use the default insertion of `side_to_side` contacts, which is perpendicular to the edge, or constrain the step to such a direction"));
    }

    let sa = Side::new(contact.a, ctx.a, ia, &axis)?;
    let sb = Side::new(contact.b, ctx.b, ib, &axis)?;
    let origin = contact.center;

    // The part of the edge both sides share: the zone's extent along â,
    // within the four edges of the two sides.
    let (mut lo, mut hi) = extent_along(&contact.zone, &origin, &axis);
    for side in [&sa, &sb] {
        for (p, d) in side.edges {
            let (l, h) = extent_along(&[p, p + d], &origin, &axis);
            lo = lo.max(l);
            hi = hi.min(h);
        }
    }
    let length = hi - lo;
    if length.is_nan() || length <= tol.distance {
        return Err(degenerate(format!(
            "the two sides share {} of edge",
            mm(length.max(0.0))
        )));
    }

    let total = check_fit(ctx, &params, length)?;

    // Appendix D, step 4: the fingers, centred on the shared edge.
    let centre = (lo + hi) / 2.0;
    let pieces = layout(&order(n1, n2), (w1, w2), spacing, centre - total / 2.0);

    // Appendix D, step 3: how far the fingers go and the notches come back.
    let mid = lateral(&origin, &axis, centre);
    let (stops_a, stops_b) = stops(ctx, in_plane, &sa, &sb, &mid)?;

    // The joint follows the insertion: each plate travels towards the
    // finger that fills its notch, and across Σ where neither has a finger.
    let open_stretch = total < length - EPS || spacing > EPS;
    check_insertion(
        ctx,
        [(&sa, &stops_a), (&sb, &stops_b)],
        &mid,
        &axis,
        open_stretch,
    )?;

    let mut geometry = JointGeometry::new(JointKind::Finger);
    for (side, stops, who) in [(&sa, &stops_a, Owner::A), (&sb, &stops_b, Owner::B)] {
        let list = stretches(&pieces, who, clearance, (lo, hi));
        let points = cut_side(ctx, (side, stops, who), &list, &axis, &mid, &mut geometry)?;
        geometry.edits.push((
            side.plate,
            ContourEdit::Outline {
                side: side.index,
                points,
            },
        ));
    }
    Ok(geometry)
}

/// Appendix D, step 3: how far each plate's fingers go and its notches
/// come back (`mid`: the section across the edge at the pattern's centre).
fn stops(
    ctx: &JointContext,
    in_plane: bool,
    sa: &Side,
    sb: &Side,
    mid: &Plane,
) -> Result<(Stops, Stops), JointError> {
    let tol = ctx.tolerance;
    let sin_tol = tol.angle.sin();
    Ok(if in_plane {
        let t = ctx.a.thickness.max(ctx.b.thickness);
        let (tip_a, tip_b) = (in_plane_tip(sa, t), in_plane_tip(sb, t));
        // At a fold, a finger built in its own plate's plane would stick
        // out of the other plate's faces by about t·tan(fold) and leave an
        // equal void: its top and bottom follow the mating plate's faces
        // instead (the face on the same side), so that the finger is the
        // notch it fills and what one plate gains the other loses.
        let folded = ctx.a.normal.cross(&ctx.b.normal).norm() > sin_tol;
        let finger = |tip: Plane, own: &Side, mate: &Side| {
            if !folded {
                return [Stop::At(tip); 2];
            }
            let same = own.g.normal.dot(&mate.g.normal) >= 0.0;
            let faces = if same {
                mate.faces
            } else {
                [mate.faces[1], mate.faces[0]]
            };
            [Stop::Into(tip, faces[0]), Stop::Into(tip, faces[1])]
        };
        (
            Stops {
                finger: finger(tip_a, sa, sb),
                notch: [Stop::At(tip_b); 2],
            },
            Stops {
                finger: finger(tip_b, sb, sa),
                notch: [Stop::At(tip_a); 2],
            },
        )
    } else {
        (
            section_stops(sa, sb, mid, tol.distance)?,
            section_stops(sb, sa, mid, tol.distance)?,
        )
    })
}

/// One plate's side cut into its fingers and notches: the solids go into
/// `geometry`, and the side's new outline points are returned, refused if
/// the notches would cut through the plate's outline.
fn cut_side(
    ctx: &JointContext,
    (side, stops, who): (&Side, &Stops, Owner),
    list: &[Stretch],
    axis: &Vector3,
    mid: &Plane,
    geometry: &mut JointGeometry,
) -> Result<Vec<(Point3, Point3)>, JointError> {
    let (origin, tol) = (ctx.contact.center, ctx.tolerance);
    let mut points: Vec<(Point3, Point3)> = Vec::with_capacity(4 * list.len());
    for (k, st) in list.iter().enumerate() {
        let ends = if st.state == State::Finger {
            &stops.finger
        } else {
            &stops.notch
        };
        let (lat0, lat1) = (lateral(&origin, axis, st.lo), lateral(&origin, axis, st.hi));
        // A finger that ends on the mating plate's faces (at a fold)
        // leaves its own plate's faces at the side: its top and bottom
        // are faces of their own from the side on, so its outline
        // points start and end on the side.
        let leaves_faces = matches!(ends[0], Stop::Into(..));
        let after_previous = k > 0 && list[k - 1].hi == st.lo && !leaves_faces;
        let before_next = list.get(k + 1).is_some_and(|n| n.lo == st.hi) && !leaves_faces;
        if !after_previous {
            points.push(side.pair_on_side(&lat0)?);
        }
        points.push(side.pair(ends, &lat0)?);
        points.push(side.pair(ends, &lat1)?);
        if !before_next {
            points.push(side.pair_on_side(&lat1)?);
        }
        let (s0, s1) = (side.section(ends, &lat0)?, side.section(ends, &lat1)?);
        if s0.len() < 3 {
            return Err(degenerate(
                "a finger has no depth: the plates' slabs do not cross at the edge",
            ));
        }
        let solid = Solid::ruled(&s1, &s0);
        match st.state {
            State::Finger => geometry.add.push((side.plate, solid)),
            State::Notch => geometry.subtract.push((side.plate, solid)),
        }
    }
    if !side.forward {
        points.reverse();
    }
    if !side.stays_simple(&points, 1e-3 * tol.distance) {
        let (top, bottom) = side.pair(&stops.notch, mid)?;
        let (ot, ob) = side.pair_on_side(mid)?;
        let depth = [(top, ot), (bottom, ob)]
            .iter()
            .map(|(p, o)| -(p - o).dot(&side.across))
            .fold(0.0, f64::max);
        let which = if who == Owner::A { "first" } else { "second" };
        return Err(JointError::new(
            code::JOINT_TOO_LARGE,
            format!(
                "the notches of the {which} plate, {} deep, would cut through its outline: the plate is too narrow behind its side, or its corners too sharp",
                mm(depth)
            ),
        )
        .note("use fewer or narrower fingers away from the sharp corner, or discard the contact with `contact(A, B): none;`"));
    }
    Ok(points)
}

/// The outward normal of plate `side`'s notch floor in `lat` (pointing
/// into the finger that fills the notch), `None` where the floor has no
/// extent across the plate.
fn floor_normal(
    side: &Side,
    stops: &Stops,
    lat: &Plane,
    axis: &Vector3,
) -> Result<Option<Vector3>, JointError> {
    let (top, bottom) = side.pair(&stops.notch, lat)?;
    let (ot, ob) = side.pair_on_side(lat)?;
    if (top - ot).norm() <= EPS && (bottom - ob).norm() <= EPS {
        return Err(degenerate(
            "the fingers of the other plate would fill no notch (the plates' slabs do not cross at the edge)",
        ));
    }
    Ok((top - bottom)
        .cross(axis)
        .try_normalize(1e-9)
        .map(|n| if n.dot(&side.across) < 0.0 { -n } else { n }))
}

/// Whether the joint follows the step's insertion (see the module doc):
/// each plate `p` travels towards the finger that fills its notch,
/// `travel(p) · n ≥ 0` with `n` the outward normal of its notch floor, and,
/// where neither plate has a finger (`open_stretch`), towards the other
/// plate across Σ; all within `tolerance.angle`. Otherwise P0607, with the
/// range of directions the joint takes.
fn check_insertion(
    ctx: &JointContext,
    sides: [(&Side, &Stops); 2],
    lat: &Plane,
    axis: &Vector3,
    open_stretch: bool,
) -> Result<(), JointError> {
    let sin_tol = ctx.tolerance.angle.sin();
    let floors = [
        floor_normal(sides[0].0, sides[0].1, lat, axis)?,
        floor_normal(sides[1].0, sides[1].1, lat, axis)?,
    ];
    for (k, (side, _)) in sides.iter().enumerate() {
        let travel = ctx.travel(side.plate);
        if let Some(n) = floors[k]
            && travel.dot(&n) < -sin_tol
        {
            let which = if k == 0 { "second" } else { "first" };
            let mut e = JointError::new(
                code::INSERTION_NOT_FOLLOWED,
                format!(
                    "the insertion vector drives the fingers of the {which} plate {} into the floors of the notches they fill",
                    deg((-travel.dot(&n)).clamp(0.0, 1.0).asin())
                ),
            );
            // The relative travel v of `b` takes v · n_b ≥ 0 and
            // v · n_a ≤ 0: the wedge about n_b − n_a.
            if let [Some(na), Some(nb)] = floors
                && let Some(centre) = (nb - na).try_normalize(1e-9)
            {
                let half = (std::f64::consts::PI - nb.dot(&-na).clamp(-1.0, 1.0).acos()) / 2.0;
                let insertion = if ctx.moving == ctx.contact.b {
                    centre
                } else {
                    -centre
                };
                e = e.note(format!(
                    "out of plane, fingers slide in only between the planes of the two plates: within {} of {} (perpendicular to the edge); constrain the step's insertion there",
                    deg(half),
                    vector_text(&insertion)
                ));
            }
            return Err(e);
        }
        if open_stretch && travel.dot(&side.sigma.normal) < -sin_tol {
            return Err(JointError::new(
                code::INSERTION_NOT_FOLLOWED,
                "the insertion vector moves the two plates apart across their shared side",
            )
            .note("use the default insertion of `side_to_side` contacts"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joints::testkit::{
        Built, build, cuboid, joint, plate, slab, sweep_penetration, table,
    };
    use crate::model::ContactType;
    use crate::model::plate::loft;

    /// The section of a corner in the xz plane: the inner corner `i` (the
    /// origin), the outer corner `o`, the corner `ca` of the two slabs on
    /// `a`'s side of the mitre (a's outer face ∩ b's inner face) and `cb` on
    /// `b`'s side (a's inner face ∩ b's outer face).
    struct Section {
        o: [f64; 2],
        ca: [f64; 2],
        cb: [f64; 2],
    }

    fn triangle(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> f64 {
        ((q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1])).abs() / 2.0
    }

    impl Section {
        /// The area of `a`'s share of the parallelogram where the slabs
        /// cross (what a finger of `b` fills), mm².
        fn share_a(&self) -> f64 {
            triangle([0.0, 0.0], self.o, self.ca)
        }
        fn share_b(&self) -> f64 {
            triangle([0.0, 0.0], self.o, self.cb)
        }
    }

    /// Two plates meeting along the y axis (0 ≤ y ≤ `len`) at the interior
    /// angle `theta`, `ta` and `tb` thick, their ends mitred on the plane
    /// through the inner corner (the y axis) and the outer corner, so that
    /// the two sides coincide. Plate `a` lies along −x on z = 0 (normal +z);
    /// plate `b` leaves the edge along (−cos θ, 0, −sin θ), 100 mm long.
    fn corner(theta: f64, ta: f64, tb: f64, len: f64) -> (PlateGeometry, PlateGeometry, Section) {
        let (s, c) = theta.sin_cos();
        let b = [-c, -s];
        let bn = [s, -c];
        let lam = -(ta + tb * c) / s;
        let o = [tb * bn[0] + lam * b[0], tb * bn[1] + lam * b[1]];
        let ca = [ta * c / s, ta];
        let lb = -tb * c / s;
        let cb = [tb * bn[0] + lb * b[0], tb * bn[1] + lb * b[1]];
        let p = |x: [f64; 2], y: f64| Point3::new(x[0], y, x[1]);
        let l = 100.0;
        let a = plate(loft(
            vec![p([-l, ta], 0.0), p(o, 0.0), p(o, len), p([-l, ta], len)],
            vec![
                p([-l, 0.0], 0.0),
                p([0.0, 0.0], 0.0),
                p([0.0, 0.0], len),
                p([-l, 0.0], len),
            ],
        ));
        let far_in = [l * b[0], l * b[1]];
        let far_out = [far_in[0] + tb * bn[0], far_in[1] + tb * bn[1]];
        let bp = plate(loft(
            vec![p(o, 0.0), p(far_out, 0.0), p(far_out, len), p(o, len)],
            vec![
                p([0.0, 0.0], 0.0),
                p(far_in, 0.0),
                p(far_in, len),
                p([0.0, 0.0], len),
            ],
        ));
        (a, bp, Section { o, ca, cb })
    }

    fn dir(x: f64, y: f64, z: f64) -> Vector3 {
        Vector3::new(x, y, z).normalize()
    }

    fn finger(args: &[(&'static str, f64)]) -> crate::model::Joint {
        joint(JointKind::Finger, args)
    }

    /// Both final meshes closed with positive volume.
    fn assert_closed(b: &Built) {
        for m in &b.meshes {
            assert!(m.is_closed(), "an open mesh");
            assert!(m.volume() > 0.0);
        }
    }

    /// What each plate gains, mm³ (negative: loses).
    fn gains(b: &Built) -> [f64; 2] {
        [
            b.meshes[0].volume() - b.before[0].volume(),
            b.meshes[1].volume() - b.before[1].volume(),
        ]
    }

    /// The deepest penetration of the moving plate travelling along `d`.
    fn sweep(b: &Built, moving: usize, d: &Vector3) -> f64 {
        sweep_penetration(&b.meshes[moving], &b.meshes[1 - moving], d, 32.0, 8)
    }

    fn close(x: f64, y: f64, within: f64) -> bool {
        (x - y).abs() <= within
    }

    #[test]
    fn a_mitred_box_corner_is_side_to_side_out_of_plane() {
        let (a, b, _) = corner(90f64.to_radians(), 20.0, 20.0, 300.0);
        let c = crate::joints::testkit::contact(&a, &b);
        assert_eq!(c.kind, ContactType::SideToSide);
        assert_eq!(c.in_plane(), Some(false));
        assert_eq!(c.faces, (FaceRef::Side(1), FaceRef::Side(3)));
        assert!((c.edge().unwrap() - Vector3::y()).norm() < 1e-9);
    }

    /// The checks every corner case shares: closed meshes, each plate's
    /// change against the areas of the section (fingers `n·(w − c)` wide,
    /// notches `n·(w + c)`, none at the ends of the edge), the solids'
    /// volumes, and the sweep along the insertion.
    fn check_corner(
        (a, b, sec): &(PlateGeometry, PlateGeometry, Section),
        (n1, w1, n2, w2): (f64, f64, f64, f64),
        args: &[(&'static str, f64)],
        moving: usize,
        insertion: Vector3,
    ) -> Built {
        let built = build(a, b, &finger(args), moving, insertion).expect("a finger joint");
        assert_closed(&built);
        let c = args
            .iter()
            .find(|(k, _)| *k == "clearance")
            .map_or(0.0, |(_, v)| *v);
        let (ta, tb) = (sec.share_a(), sec.share_b());
        let [ga, gb] = gains(&built);
        let want_a = n1 * (w1 - c) * tb - n2 * (w2 + c) * ta;
        let want_b = n2 * (w2 - c) * ta - n1 * (w1 + c) * tb;
        assert!(
            close(ga, want_a, 1e-6 * want_a.abs().max(1e3)),
            "{ga} vs {want_a}"
        );
        assert!(
            close(gb, want_b, 1e-6 * want_b.abs().max(1e3)),
            "{gb} vs {want_b}"
        );
        // Complementarity: the sum is what the clearance takes, 2c per
        // finger times its section.
        let lost = 2.0 * c * (n1 * tb + n2 * ta);
        assert!(close(ga + gb, -lost, 1e-6 * lost.max(1e3)), "{}", ga + gb);
        // The solids of the three lists say the same.
        let solid = |p: PlateId, list: &[(PlateId, Solid)]| -> f64 {
            list.iter()
                .filter(|(q, _)| *q == p)
                .map(|(_, s)| s.volume())
                .sum()
        };
        let g = &built.geometry;
        assert!(close(
            solid(0, &g.add) - solid(0, &g.subtract),
            ga,
            1e-6 * ga.abs().max(1e3)
        ));
        assert!(close(
            solid(1, &g.add) - solid(1, &g.subtract),
            gb,
            1e-6 * gb.abs().max(1e3)
        ));
        assert!(
            g.add
                .iter()
                .chain(&g.subtract)
                .all(|(_, s)| s.volume() > 0.0)
        );
        if c == 0.0 {
            let p = sweep(&built, moving, &insertion);
            assert!(p < 1e-6, "the moving plate penetrates by {p} mm");
        }
        built
    }

    #[test]
    fn box_corner_of_two_20mm_plates() {
        let pair = corner(90f64.to_radians(), 20.0, 20.0, 300.0);
        let args = [
            ("count", 3.0),
            ("count_other", 2.0),
            ("width", 50.0),
            ("width_other", 30.0),
            ("spacing", 10.0),
        ];
        // Plate b moves in along the bisector of the corner.
        let bisector = dir(-1.0, 0.0, 1.0);
        let built = check_corner(&pair, (3.0, 50.0, 2.0, 30.0), &args, 1, bisector);
        // A finger of a fills the 20 × 20 square of the corner: its bottom
        // goes out to b's outer face (x = 20), its top stays on the mitre.
        let xs: Vec<f64> = built.contours[0].bottom.iter().map(|p| p.x).collect();
        assert!(xs.iter().any(|x| close(*x, 20.0, 1e-9)));
        assert!(built.contours[0].top.iter().all(|p| p.x <= 20.0 + 1e-9));
        // The wrong way: sliding along the mitre (inside the default half
        // circle, but it drives b's fingers into a's notch floors).
        assert!(sweep(&built, 1, &dir(1.0, 0.0, 1.0)) > 1.0);
    }

    #[test]
    fn corner_of_120_degrees() {
        let pair = corner(120f64.to_radians(), 20.0, 20.0, 300.0);
        let args = [("count", 2.0), ("count_other", 3.0), ("width", 40.0)];
        // Plate a moves, against b's bisector travel (−0.866, 0, 0.5).
        let insertion = dir(30f64.to_radians().cos(), 0.0, -0.5);
        let built = check_corner(&pair, (2.0, 40.0, 3.0, 40.0), &args, 0, insertion);
        assert_eq!(built.contact.in_plane(), Some(false));
        assert!(sweep(&built, 0, &-insertion) > 1.0);
    }

    #[test]
    fn plates_of_20_and_30mm() {
        let pair = corner(90f64.to_radians(), 20.0, 30.0, 300.0);
        assert!(close(pair.2.share_a(), 300.0, 1e-9));
        let args = [("count", 3.0), ("count_other", 2.0), ("width", 40.0)];
        let built = check_corner(
            &pair,
            (3.0, 40.0, 2.0, 40.0),
            &args,
            1,
            dir(-30.0, 0.0, 20.0),
        );
        // a's fingers reach b's outer face, 30 mm out.
        assert!(
            built.contours[0]
                .bottom
                .iter()
                .any(|p| close(p.x, 30.0, 1e-9))
        );
        // And at 110°, 20 and 30 mm.
        let pair = corner(110f64.to_radians(), 20.0, 30.0, 300.0);
        check_corner(&pair, (3.0, 40.0, 2.0, 40.0), &args, 1, dir(-0.8, 0.0, 0.6));
    }

    #[test]
    fn clearance_narrows_fingers_and_widens_notches() {
        let pair = corner(90f64.to_radians(), 20.0, 20.0, 300.0);
        let args = [
            ("count", 3.0),
            ("count_other", 2.0),
            ("width", 50.0),
            ("width_other", 30.0),
            ("clearance", 1.0),
        ];
        check_corner(&pair, (3.0, 50.0, 2.0, 30.0), &args, 1, dir(-1.0, 0.0, 1.0));
    }

    #[test]
    fn fingers_along_the_whole_edge_take_no_clearance_at_its_ends() {
        // 4 fingers of 50 mm on a 200 mm edge: the first and last fingers'
        // outer faces are the plates' ends.
        let (a, b, sec) = corner(90f64.to_radians(), 20.0, 20.0, 200.0);
        let c = 2.0;
        let built = build(
            &a,
            &b,
            &finger(&[("count", 2.0), ("clearance", c)]),
            1,
            dir(-1.0, 0.0, 1.0),
        )
        .unwrap();
        assert_closed(&built);
        let [ga, gb] = gains(&built);
        // a: fingers at [0, 50] and [100, 150], notches for b's at [50, 100]
        // and [150, 200]; three inner faces each side of the edge's ends.
        let t = sec.share_a();
        assert!(close(
            ga,
            (100.0 - 1.5 * c) * t - (100.0 + 1.5 * c) * t,
            1e-6
        ));
        assert!(close(gb, ga, 1e-6));
    }

    #[test]
    fn in_plane_fingers_are_as_long_as_the_plates_are_thick() {
        let a = cuboid([-200.0, 0.0, 0.0], [0.0, 300.0, 20.0]);
        let b = cuboid([0.0, 0.0, 0.0], [200.0, 300.0, 20.0]);
        let args = [("count", 3.0), ("count_other", 2.0), ("width", 40.0)];
        // Along the plates' plane, and from above: in plane every direction
        // of the default half circle is followed.
        for insertion in [dir(-1.0, 0.0, 0.0), dir(-1.0, 0.0, -1.0)] {
            let built = build(&a, &b, &finger(&args), 1, insertion).unwrap();
            assert_eq!(built.contact.in_plane(), Some(true));
            assert_closed(&built);
            // Each finger is a 20 × 20 section; a gains one more than b.
            let [ga, gb] = gains(&built);
            assert!(close(ga, 40.0 * 400.0, 1e-6), "{ga}");
            assert!(close(gb, -40.0 * 400.0, 1e-6), "{gb}");
            let xs: Vec<f64> = built.contours[0].top.iter().map(|p| p.x).collect();
            assert!(xs.iter().any(|x| close(*x, 20.0, 1e-9)));
            assert!(xs.iter().any(|x| close(*x, -20.0, 1e-9)));
            let p = sweep(&built, 1, &insertion);
            assert!(p < 1e-6, "{insertion:?}: {p}");
        }
        // Driven into each other along the plates' plane, they collide.
        let built = build(&a, &b, &finger(&args), 1, dir(-1.0, 0.0, 0.0)).unwrap();
        assert!(sweep(&built, 1, &dir(1.0, 0.0, 0.0)) > 1.0);
    }

    #[test]
    fn kinked_in_plane_plates() {
        // 165°: in plane (the wood library's type 12); the fingers are 20 mm
        // long, their tips and the notch floors they fill in one plane
        // parallel to the mitre, their faces beyond the mitre the other
        // plate's: a's finger ends on b's bottom face, 20·cos 15° from the
        // edge along x.
        let (a, b, _) = corner(165f64.to_radians(), 20.0, 20.0, 300.0);
        let args = [("count", 2.0), ("width", 60.0)];
        // Along the mitre's normal (the bisector), b travelling towards a.
        let insertion = dir(
            -(82.5f64.to_radians().sin()),
            0.0,
            82.5f64.to_radians().cos(),
        );
        let built = build(&a, &b, &finger(&args), 1, insertion).unwrap();
        assert_eq!(built.contact.in_plane(), Some(true));
        assert_closed(&built);
        let tip = built.contours[0]
            .bottom
            .iter()
            .map(|p| p.x)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(close(tip, 20.0 * 15f64.to_radians().cos(), 1e-9), "{tip}");
        let p = sweep(&built, 1, &insertion);
        assert!(p < 1e-6, "{p}");
    }

    #[test]
    fn fingers_on_a_fold_follow_the_mating_plates_faces() {
        // Two 40 mm plates folded by 10° (interior angle 170°, in plane),
        // mitred: each finger is exactly the notch it fills, so that what
        // one plate gains the other loses. Built in their own plate's
        // plane, the fingers stuck out of the other plate's faces and left
        // as much void (issue 9).
        let (a, b, _) = corner(170f64.to_radians(), 40.0, 40.0, 300.0);
        let args = [("count", 2.0), ("width", 60.0)];
        let insertion = dir(-(85f64.to_radians().sin()), 0.0, 85f64.to_radians().cos());
        let built = build(&a, &b, &finger(&args), 1, insertion).unwrap();
        assert_eq!(built.contact.in_plane(), Some(true));
        assert_closed(&built);
        let g = &built.geometry;
        let volumes = |v: &[(usize, Solid)], p: usize| -> Vec<f64> {
            let mut x: Vec<f64> = v
                .iter()
                .filter(|(q, _)| *q == p)
                .map(|(_, s)| s.volume())
                .collect();
            x.sort_by(f64::total_cmp);
            x
        };
        // Every finger of one plate has the volume of a notch of the other,
        // and the same corners.
        for (p, q) in [
            (built.contact.a, built.contact.b),
            (built.contact.b, built.contact.a),
        ] {
            let (fingers, notches) = (volumes(&g.add, p), volumes(&g.subtract, q));
            assert_eq!(fingers.len(), notches.len());
            for (f, n) in fingers.iter().zip(&notches) {
                assert!(close(*f, *n, 1e-6), "{f} vs {n}");
            }
            for (_, f) in g.add.iter().filter(|(x, _)| *x == p) {
                let fits = g.subtract.iter().filter(|(x, _)| *x == q).any(|(_, n)| {
                    f.vertices
                        .iter()
                        .all(|v| n.vertices.iter().any(|w| (v - w).norm() < 1e-6))
                });
                assert!(fits, "a finger of plate {p} is no notch of plate {q}");
            }
        }
        let [ga, gb] = gains(&built);
        assert!(close(ga + gb, 0.0, 1e-6), "{ga} + {gb}");
        assert!(sweep(&built, 1, &insertion) < 1e-6);
    }

    #[test]
    fn in_plane_plates_of_20_and_30mm() {
        let a = cuboid([-200.0, 0.0, 0.0], [0.0, 300.0, 20.0]);
        let b = cuboid([0.0, 0.0, 0.0], [200.0, 300.0, 30.0]);
        let built = build(&a, &b, &finger(&[("count", 2.0)]), 1, dir(-1.0, 0.0, 0.0)).unwrap();
        assert_closed(&built);
        // Fingers 30 mm long: a's gain 2·50·30·20, b's notches go through
        // its 30 mm: the notch above a's finger is open.
        let [ga, gb] = gains(&built);
        assert!(
            close(ga, 100.0 * 30.0 * 20.0 - 100.0 * 30.0 * 20.0, 1e-6),
            "{ga}"
        );
        assert!(
            close(gb, 100.0 * 30.0 * 30.0 - 100.0 * 30.0 * 30.0, 1e-6),
            "{gb}"
        );
        assert!(built.contours[0].top.iter().any(|p| close(p.x, 30.0, 1e-9)));
        assert!(sweep(&built, 1, &dir(-1.0, 0.0, 0.0)) < 1e-6);
    }

    #[test]
    fn unequal_counts_put_the_extra_fingers_at_the_ends() {
        use Owner::{A, B};
        assert_eq!(order(2, 2), vec![A, B, A, B]);
        assert_eq!(order(3, 2), vec![A, B, A, B, A]);
        assert_eq!(order(2, 3), vec![B, A, B, A, B]);
        assert_eq!(order(3, 1), vec![A, A, B, A]);
        assert_eq!(order(1, 5), vec![B, B, B, A, B, B]);
        // Touching fingers of one plate are one finger.
        let pieces = layout(&order(4, 1), (20.0, 30.0), 0.0, 0.0);
        let spans: Vec<(Owner, f64, f64)> = pieces.iter().map(|p| (p.owner, p.lo, p.hi)).collect();
        assert_eq!(
            spans,
            vec![(A, 0.0, 40.0), (B, 40.0, 70.0), (A, 70.0, 110.0)]
        );
        // With spacing, the stretch between two fingers of a is a notch of
        // neither: each plate keeps its share of the corner there. n1 = 4,
        // n2 = 1: a gains 4 fingers, loses 1 notch.
        let pair = corner(90f64.to_radians(), 20.0, 20.0, 300.0);
        let args = [
            ("count", 4.0),
            ("count_other", 1.0),
            ("width", 30.0),
            ("spacing", 10.0),
        ];
        let built = check_corner(&pair, (4.0, 30.0, 1.0, 30.0), &args, 1, dir(-1.0, 0.0, 1.0));
        // a's outline: 4 fingers and 1 notch, each 4 points.
        let ContourEdit::Outline { points, .. } = &built.geometry.edits[0].1 else {
            panic!("an outline edit");
        };
        assert_eq!(points.len(), 5 * 4);
        // n1 < n2 and no spacing: b's extra fingers merge at the ends.
        let args = [("count", 1.0), ("count_other", 4.0), ("width", 40.0)];
        check_corner(&pair, (1.0, 40.0, 4.0, 40.0), &args, 1, dir(-1.0, 0.0, 1.0));
    }

    #[test]
    fn the_joint_follows_a_tilted_insertion() {
        let pair = corner(90f64.to_radians(), 20.0, 20.0, 300.0);
        let args = [("count", 2.0), ("width", 60.0)];
        let bisector = check_corner(&pair, (2.0, 60.0, 2.0, 60.0), &args, 1, dir(-1.0, 0.0, 1.0));
        // 30° off the bisector, still between the two plates' planes.
        let tilted_v = dir(-(15f64.to_radians().sin()), 0.0, 15f64.to_radians().cos());
        let tilted = check_corner(&pair, (2.0, 60.0, 2.0, 60.0), &args, 1, tilted_v);
        // The lateral faces contain every direction perpendicular to the
        // edge and the notch floors every direction between the plates'
        // planes: the same fingers follow both insertions.
        assert_eq!(bisector.geometry, tilted.geometry);
        // Plate a moving instead, along the opposite of the tilted travel.
        check_corner(&pair, (2.0, 60.0, 2.0, 60.0), &args, 0, -tilted_v);
    }

    #[test]
    fn insertions_the_fingers_cannot_follow_are_refused() {
        let (a, b, _) = corner(90f64.to_radians(), 20.0, 20.0, 300.0);
        let j = finger(&[("count", 2.0)]);
        // Inside the default half circle (towards a) but not between the
        // plates' planes: b's fingers would cut into a's notch floors.
        let e = build(&a, &b, &j, 1, dir(0.3, 0.0, 1.0)).err().unwrap();
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        assert!(e.message.contains("16.699°"), "{}", e.message);
        assert!(
            e.notes[0].contains("within 45° of (-0.71, 0.00, 0.71)"),
            "{:?}",
            e.notes
        );
        // The same seen from a moving.
        let e = build(&a, &b, &j, 0, dir(-1.0, 0.0, 0.3)).err().unwrap();
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        assert!(e.notes[0].contains("(0.71, 0.00, -0.71)"), "{:?}", e.notes);
        // Along the edge.
        let e = build(&a, &b, &j, 1, dir(-1.0, 0.5, 1.0)).err().unwrap();
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
        assert!(e.message.contains("along the shared edge"), "{}", e.message);
        // Within the angle tolerance of the edge's plane it is followed.
        assert!(build(&a, &b, &j, 1, dir(-1.0, 0.001, 1.0)).is_ok());
    }

    #[test]
    fn fit_checks() {
        let (a, b, _) = corner(90f64.to_radians(), 20.0, 20.0, 180.0);
        let v = dir(-1.0, 0.0, 1.0);
        let e = build(&a, &b, &finger(&[("count", 2.0), ("width", 50.0)]), 1, v)
            .err()
            .unwrap();
        assert_eq!(e.code, code::FINGERS_DO_NOT_FIT);
        assert_eq!(
            e.message,
            "4 fingers of 50 mm need 200 mm; the shared edge is 180 mm long: too large by 11%"
        );
        assert_eq!(e.parameter, Some("count"));
        let e = build(
            &a,
            &b,
            &finger(&[
                ("count", 2.0),
                ("count_other", 1.0),
                ("width", 40.0),
                ("width_other", 30.0),
                ("spacing", 40.0),
            ]),
            1,
            v,
        )
        .err()
        .unwrap();
        assert_eq!(e.code, code::FINGERS_DO_NOT_FIT);
        assert!(
            e.message
                .starts_with("2 fingers of 40 mm and 1 of 30 mm with 40 mm spacing need 190 mm"),
            "{}",
            e.message
        );
        let e = build(&a, &b, &finger(&[("count", 1.0), ("width", 200.0)]), 1, v)
            .err()
            .unwrap();
        assert_eq!(e.code, code::FINGERS_DO_NOT_FIT);
        assert_eq!(e.parameter, Some("width"));
        assert!(
            e.message
                .contains("wider than the shared edge, 180 mm long"),
            "{}",
            e.message
        );
        let e = build(
            &a,
            &b,
            &finger(&[
                ("count", 1.0),
                ("width", 60.0),
                ("width_other", 4.0),
                ("clearance", 5.0),
            ]),
            1,
            v,
        )
        .err()
        .unwrap();
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert_eq!(e.parameter, Some("clearance"));
        assert!(
            e.message.contains("have no width left (-1 mm)"),
            "{}",
            e.message
        );
        // Exactly fitting fingers fit.
        assert!(build(&a, &b, &finger(&[("count", 2.0), ("width", 45.0)]), 1, v).is_ok());
    }

    #[test]
    fn notches_that_cut_through_the_plate_are_refused() {
        // In plane, the fingers are as long as the thicker plate is thick:
        // 20 mm notches through a plate 15 mm wide.
        let a = cuboid([-15.0, 0.0, 0.0], [0.0, 300.0, 10.0]);
        let b = cuboid([0.0, 0.0, 0.0], [200.0, 300.0, 20.0]);
        let e = build(&a, &b, &finger(&[]), 1, dir(-1.0, 0.0, 0.0))
            .err()
            .unwrap();
        assert_eq!(e.code, code::JOINT_TOO_LARGE);
        assert!(
            e.message
                .contains("the notches of the first plate, 20 mm deep, would cut through"),
            "{}",
            e.message
        );
        // A notch next to a sharp corner (31°) cuts through the next side.
        let a = slab(
            &[
                [-200.0, 0.0, 0.0],
                [0.0, 0.0, 0.0],
                [0.0, 300.0, 0.0],
                [-30.0, 250.0, 0.0],
            ],
            20.0,
        );
        let b = cuboid([0.0, 0.0, 0.0], [200.0, 300.0, 20.0]);
        let j = finger(&[("count", 2.0), ("width", 70.0)]);
        let e = build(&a, &b, &j, 1, dir(-1.0, 0.0, 0.0)).err().unwrap();
        assert_eq!(e.code, code::JOINT_TOO_LARGE);
        // Narrower fingers, in the middle of the side, fit.
        let j = finger(&[("count", 2.0), ("width", 50.0)]);
        let built = build(&a, &b, &j, 1, dir(-1.0, 0.0, 0.0)).unwrap();
        assert_closed(&built);
    }

    #[test]
    fn snapshot_of_a_box_corner() {
        let (a, b, _) = corner(90f64.to_radians(), 20.0, 20.0, 240.0);
        let built = build(
            &a,
            &b,
            &finger(&[("count", 2.0), ("width", 50.0), ("clearance", 0.5)]),
            1,
            dir(-1.0, 0.0, 1.0),
        )
        .unwrap();
        insta::assert_snapshot!(table(&built.contours, &["plate a", "plate b"]));
    }

    #[test]
    fn every_side_to_side_contact_of_the_ibois_datasets() {
        use crate::import::{Format, import};
        use crate::model::plate::GeometryTolerance;
        // Out of plane (a box, an icosahedron) and in plane (a hexagonal
        // shell of 49 mm plates): 4 fingers over 80% of each edge, plate
        // `b` moving in against the contact normal. Each joint is built
        // with closed meshes and its sweep passes, or, next to the shell's
        // 60° corners, is refused because the notches would cut through.
        for (file, built_want, refused_want) in [
            (
                "type_plates_name_side_to_side_edge_outofplane_box.xml",
                12,
                0,
            ),
            (
                "type_plates_name_side_to_side_edge_outofplane_icosahedron.xml",
                30,
                0,
            ),
            (
                "type_plates_name_side_to_side_edge_inplane_hexshell.xml",
                46,
                4,
            ),
            (
                "type_plates_name_side_to_side_edge_inplane_hilti_9_quads.xml",
                HILTI_BUILT,
                0,
            ),
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data/ibois")
                .join(file);
            let bytes = std::fs::read(&path).unwrap();
            let plates: Vec<PlateGeometry> = import(Format::Xml, &bytes, 1.0)
                .unwrap()
                .into_iter()
                .map(|p| {
                    PlateGeometry::new("p", p.loops.unwrap(), &GeometryTolerance::default())
                        .unwrap()
                })
                .collect();
            let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
            let contacts = crate::topology::detect(&refs, &crate::model::Tolerance::default());
            let (mut built, mut refused, mut in_plane) = (0, 0, 0);
            for c in contacts
                .iter()
                .filter(|c| c.kind == ContactType::SideToSide)
            {
                let (lo, hi) = extent_along(&c.zone, &c.center, &c.edge().unwrap());
                let j = finger(&[("count", 2.0), ("width", (hi - lo) / 5.0)]);
                let (a, b) = (&plates[c.a], &plates[c.b]);
                match build(a, b, &j, 1, -c.normal) {
                    Ok(joint) => {
                        assert_closed(&joint);
                        // In plane, folded or not (the hexshell kinks by up
                        // to 25°, the hilti shell by 6.7°), what one plate
                        // gains the other loses, pair by pair.
                        if joint.contact.in_plane() == Some(true) {
                            let (g, k) = (&joint.geometry, &joint.contact);
                            let sum = |v: &[(PlateId, Solid)], p: PlateId| -> f64 {
                                v.iter()
                                    .filter(|(q, _)| *q == p)
                                    .map(|(_, s)| s.volume())
                                    .sum()
                            };
                            for (p, q) in [(k.a, k.b), (k.b, k.a)] {
                                let (gained, lost) = (sum(&g.add, p), sum(&g.subtract, q));
                                assert!(
                                    (gained - lost).abs() <= 1e-6 * gained.max(1.0),
                                    "{file} {}-{}: plate {p} gains {gained} mm³, plate {q} loses {lost} mm³",
                                    c.a,
                                    c.b
                                );
                                // Not only as much: the very notch (a finger
                                // in its own plate's plane has the volume of
                                // the notch at a mitred fold, not its shape).
                                for (_, f) in g.add.iter().filter(|(x, _)| *x == p) {
                                    let fits =
                                        g.subtract.iter().filter(|(x, _)| *x == q).any(|(_, n)| {
                                            f.vertices.iter().all(|v| {
                                                n.vertices.iter().any(|w| (v - w).norm() < 1e-6)
                                            })
                                        });
                                    assert!(fits, "{file} {}-{}: a finger is no notch", c.a, c.b);
                                }
                            }
                            in_plane += 1;
                        }
                        if built == 0 {
                            let t = 2.0 * a.thickness.max(b.thickness);
                            let p = sweep_penetration(
                                &joint.meshes[1],
                                &joint.meshes[0],
                                &-c.normal,
                                t,
                                4,
                            );
                            assert!(p < 1e-6, "{file} {}-{}: {p}", c.a, c.b);
                        }
                        built += 1;
                    }
                    Err(e) => {
                        assert_eq!(
                            e.code,
                            code::JOINT_TOO_LARGE,
                            "{file} {}-{}: {}",
                            c.a,
                            c.b,
                            e.message
                        );
                        refused += 1;
                    }
                }
            }
            assert_eq!((built, refused), (built_want, refused_want), "{file}");
            assert_eq!(in_plane > 0, file.contains("inplane"), "{file}");
        }
    }

    /// The hilti shell's side_to_side contacts.
    const HILTI_BUILT: usize = 12;
}
