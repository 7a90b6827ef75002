//! A plate's final contours (paper section 5.2: "pairs of closed polylines"):
//! its top and bottom loops with the joints' tenons, fingers and notches
//! inserted into the outline, mortises and holes as inner loops, every top
//! vertex matched to one bottom vertex, so that the fabrication stage mills
//! from the contours alone and the mesh stage rules between them.

use crate::geometry::{Point3, Vector3};
use crate::model::PlateGeometry;
use crate::model::plate::HoleLoops;

use super::solid::Solid;

/// What a joint changes in one plate's contours.
#[derive(Clone, Debug, PartialEq)]
pub enum ContourEdit {
    /// Points inserted into side `side` of the outline, between `top[side]`
    /// and `top[side + 1]` (and the same bottom vertices): pairs of (top,
    /// bottom) points, in the order the loop runs. The part of the edge
    /// between the first and the last point is replaced.
    Outline {
        /// Which side.
        side: usize,
        /// (top point, bottom point), in loop order.
        points: Vec<(Point3, Point3)>,
    },
    /// A through hole: loops on the top and bottom faces, `top[i]` joined
    /// to `bottom[i]`, clockwise about the plate normal.
    Hole(HoleLoops),
    /// A cut that does not go through the plate (a stub mortise, a blind
    /// dowel hole): subtracted from the plate's mesh by a mesh Boolean.
    Pocket(Solid),
}

impl ContourEdit {
    /// The through hole this edit cuts, if it is one.
    pub fn hole(&self) -> Option<&HoleLoops> {
        match self {
            ContourEdit::Hole(h) => Some(h),
            _ => None,
        }
    }
}

/// One edit for one plate, from one contact's joint.
#[derive(Clone, Debug, PartialEq)]
pub struct PlateEdit {
    /// The plate (index into the model's plates).
    pub plate: usize,
    /// The contact whose joint asks for it.
    pub contact: usize,
    /// The edit.
    pub edit: ContourEdit,
}

/// A plate's contours after its joints.
#[derive(Clone, Debug, PartialEq)]
pub struct PlateContours {
    /// The outline on the top face, counter-clockwise about the plate normal.
    pub top: Vec<Point3>,
    /// The outline on the bottom face, `top[i]` joined to `bottom[i]`.
    pub bottom: Vec<Point3>,
    /// Through holes: the plate's own and the joints' (mortises, dowel holes).
    pub holes: Vec<HoleLoops>,
    /// Cuts that do not go through (mesh Booleans).
    pub pockets: Vec<Solid>,
    /// The plate's normal (bottom to top).
    pub normal: Vector3,
    /// The top face's plane (outward normal). A top point off it belongs to
    /// a face of a joint that leaves the plate's faces (a chamfered tenon's
    /// chamfer), which the mesh stage builds as a face of its own.
    pub top_plane: crate::geometry::Plane,
    /// The bottom face's plane (outward normal), likewise.
    pub bottom_plane: crate::geometry::Plane,
    /// How far the plate's own top and bottom vertices lie off those planes
    /// (within the planarity tolerance): a point is off a face when it lies
    /// farther than twice that.
    pub flatness: (f64, f64),
}

/// Two joints that ask for the same part of a plate, or one joint whose cut
/// breaks the plate's own outline or holes.
#[derive(Clone, Debug, PartialEq)]
pub struct Overlap {
    /// The plate.
    pub plate: usize,
    /// The side both ask for, when they overlap on a side.
    pub side: Option<usize>,
    /// The contacts, in order; `None` for the plate's own outline or holes.
    pub contacts: (usize, Option<usize>),
}

/// An insert on one side: (start, end) along the side, the contact, the points.
type Insert<'a> = (f64, f64, usize, &'a [(Point3, Point3)]);

impl PlateContours {
    /// The contours of a plate before any joint.
    pub fn of(g: &PlateGeometry) -> PlateContours {
        PlateContours {
            top: g.top.clone(),
            bottom: g.bottom.clone(),
            holes: g.holes.clone(),
            pockets: Vec::new(),
            normal: g.normal,
            top_plane: g.top_plane,
            bottom_plane: g.bottom_plane,
            flatness: (
                g.top
                    .iter()
                    .map(|p| g.top_plane.signed_distance(p).abs())
                    .fold(0.0, f64::max),
                g.bottom
                    .iter()
                    .map(|p| g.bottom_plane.signed_distance(p).abs())
                    .fold(0.0, f64::max),
            ),
        }
    }

    /// The contours of plate `plate` with `edits` applied (the edits of
    /// other plates are skipped). Inserts on one side are ordered along the
    /// side; two that overlap are an [`Overlap`], not a silent merge.
    pub fn with_edits(
        g: &PlateGeometry,
        plate: usize,
        edits: &[PlateEdit],
    ) -> Result<PlateContours, Overlap> {
        PlateContours::with_edits_checked(g, plate, edits).map(|(c, _)| c)
    }

    /// [`PlateContours::with_edits`], with both faces' loops in their
    /// plane when no two edges of a face touch at all ([`CleanFaces`]: what
    /// [`fits_beside`] checks more holes against).
    pub(crate) fn with_edits_checked(
        g: &PlateGeometry,
        plate: usize,
        edits: &[PlateEdit],
    ) -> Result<(PlateContours, Option<CleanFaces>), Overlap> {
        let edits: Vec<&PlateEdit> = edits.iter().collect();
        PlateContours::checked(g, plate, &edits)
    }

    /// [`PlateContours::with_edits_checked`] of borrowed edits.
    pub(crate) fn checked(
        g: &PlateGeometry,
        plate: usize,
        edits: &[&PlateEdit],
    ) -> Result<(PlateContours, Option<CleanFaces>), Overlap> {
        PlateContours::built(g, plate, edits, true).map(|(c, clean)| (c, clean.flatten()))
    }

    /// [`PlateContours::with_edits`] of edits whose fit check already
    /// found both faces clean ([`CleanFaces`]) for the same edits, in any
    /// order: the inserts (ordered along each side) and the holes are the
    /// same, and a check that finds no two edges touching and every joint's
    /// hole in place finds so whatever the loops' order. Only the sides'
    /// overlaps, which come before the faces, are checked again.
    pub(crate) fn with_edits_fitted(
        g: &PlateGeometry,
        plate: usize,
        edits: &[&PlateEdit],
    ) -> Result<PlateContours, Overlap> {
        PlateContours::built(g, plate, edits, false).map(|(c, _)| c)
    }

    /// The contours with `edits` applied; with the faces checked when
    /// `check` (then `Some` of [`with_edits_checked`]'s faces).
    fn built(
        g: &PlateGeometry,
        plate: usize,
        edits: &[&PlateEdit],
        check: bool,
    ) -> Result<(PlateContours, Option<Option<CleanFaces>>), Overlap> {
        let mut out = PlateContours::of(g);
        for e in edits.iter().filter(|e| e.plate == plate) {
            match &e.edit {
                ContourEdit::Outline { .. } => {}
                ContourEdit::Hole(h) => out.holes.push(h.clone()),
                ContourEdit::Pocket(s) => out.pockets.push(s.clone()),
            }
        }
        let (top, bottom, owner) = outline(g, plate, edits)?;
        out.top = top;
        out.bottom = bottom;
        if !check {
            return Ok((out, None));
        }
        let hole_owner: Vec<Option<usize>> = std::iter::repeat_n(None, g.holes.len())
            .chain(
                edits
                    .iter()
                    .filter(|e| e.plate == plate && matches!(e.edit, ContourEdit::Hole(_)))
                    .map(|e| Some(e.contact)),
            )
            .collect();
        let mut clean = Vec::with_capacity(2);
        for face in [Face::Top, Face::Bottom] {
            let rings =
                check_face(&out, face, &owner, &hole_owner).map_err(|contacts| Overlap {
                    plate,
                    side: None,
                    contacts,
                })?;
            clean.extend(rings);
        }
        let clean = <[FaceRings; 2]>::try_from(clean).ok().map(CleanFaces);
        Ok((out, Some(clean)))
    }
}

/// A plate's outline: its top and bottom loops, and which contact put each
/// vertex there (`None`: the plate's).
pub(crate) type Outline = (Vec<Point3>, Vec<Point3>, Vec<Option<usize>>);

/// The outline of plate `plate` after `edits` (the edits of other plates
/// skipped): its top and bottom loops with the inserts ordered along each
/// side and the folds removed, and which contact put each vertex there
/// (`None`: the plate's). Two inserts that overlap on a side are an
/// [`Overlap`].
pub(crate) fn outline(
    g: &PlateGeometry,
    plate: usize,
    edits: &[&PlateEdit],
) -> Result<Outline, Overlap> {
    let n = g.top.len();
    // Per side: (start, end, contact, points), start/end along the edge.
    let mut inserts: Vec<Vec<Insert>> = vec![Vec::new(); n];
    for e in edits.iter().filter(|e| e.plate == plate) {
        if let ContourEdit::Outline { side, points } = &e.edit
            && *side < n
            && !points.is_empty()
        {
            let a = g.top[*side];
            let dir = (g.top[(side + 1) % n] - a).normalize();
            let (lo, hi) = points
                .iter()
                .map(|(t, _)| (t - a).dot(&dir))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                    (lo.min(s), hi.max(s))
                });
            inserts[*side].push((lo, hi, e.contact, points));
        }
    }
    let mut top = Vec::with_capacity(n);
    let mut bottom = Vec::with_capacity(n);
    // Which contact put each outline vertex there (`None`: the plate's).
    let mut owner: Vec<Option<usize>> = Vec::with_capacity(n);
    for (side, list) in inserts.iter_mut().enumerate() {
        top.push(g.top[side]);
        bottom.push(g.bottom[side]);
        owner.push(None);
        list.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.2.cmp(&y.2)));
        for w in list.windows(2) {
            if w[1].0 < w[0].1 {
                return Err(Overlap {
                    plate,
                    side: Some(side),
                    contacts: (w[0].2.min(w[1].2), Some(w[0].2.max(w[1].2))),
                });
            }
        }
        for (_, _, contact, points) in list.iter() {
            for (t, b) in points.iter() {
                top.push(*t);
                bottom.push(*b);
                owner.push(Some(*contact));
            }
        }
    }
    remove_folds(&mut top, &mut bottom, &mut owner);
    Ok((top, bottom, owner))
}

/// One face's loops in the face's plane, as the fit check reads them: the
/// outline first, then the holes; for a face where no two edges touch.
#[derive(Clone, Debug)]
pub(crate) struct FaceRings {
    frame: crate::geometry::Frame,
    /// Shared, so that a plate's faces with one more hole copy no loop.
    rings: Vec<std::rc::Rc<[crate::geometry::Point2]>>,
    /// Per ring: whether it is a joint's hole (the plate's own are not
    /// checked for containment).
    joint_hole: Vec<bool>,
    /// Per ring: its box, (min, max).
    boxes: Vec<(crate::geometry::Point2, crate::geometry::Point2)>,
    /// How close two edges may come (relative to the outline's size).
    touch: f64,
}

/// A plate's top and bottom [`FaceRings`] after edits whose fit check
/// found no two edges touching on either face.
#[derive(Clone, Debug)]
pub(crate) struct CleanFaces([FaceRings; 2]);

/// The box of a ring, (min, max); an empty ring's is empty (inverted).
fn ring_box(r: &[crate::geometry::Point2]) -> (crate::geometry::Point2, crate::geometry::Point2) {
    use crate::geometry::Point2;
    r.iter().fold(
        (
            Point2::new(f64::INFINITY, f64::INFINITY),
            Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}

/// Whether through holes `holes` (a joint's, on a plate whose edits so far
/// left the faces `clean`) fit as [`PlateContours::with_edits`] would
/// find: the faces with them when it would find them fitting, `None` when
/// it might not (the caller then runs it). See [`fits_beside_outline`].
pub(crate) fn fits_beside(clean: &CleanFaces, holes: &[&HoleLoops]) -> Option<CleanFaces> {
    fits_beside_outline(clean, None, holes)
}

/// The bits of a frame, compared exactly: the loops of two frames that
/// differ in a bit are not the same loops.
fn frame_bits(f: &crate::geometry::Frame) -> [u64; 12] {
    let v = [f.origin.coords, f.x, f.y, f.z];
    std::array::from_fn(|i| v[i / 3][i % 3].to_bits())
}

/// [`fits_beside`] for a joint that may also edit the outline: `outline`
/// is the plate's top and bottom outline after it (as the contours would
/// have it) with the plate's normal, `None` when the outline is unchanged.
/// Since no two edges of the `clean` faces touch, only the edges the joint
/// changes are checked, against every edge near them, and the joint's
/// holes' containment: the outline's run between its unchanged first and
/// last vertices, and the new holes. The full check, run at every joint,
/// swept every pair of the plate's edges (a plate with many joints checked
/// its whole outline again at each). `None` wherever the full check might
/// find otherwise: another frame or touching distance (the outline's
/// extent changed), a loop too short, a coordinate not finite, a pair of
/// edges close enough that the full check would test it.
pub(crate) fn fits_beside_outline(
    clean: &CleanFaces,
    outline: Option<([&[Point3]; 2], Vector3)>,
    holes: &[&HoleLoops],
) -> Option<CleanFaces> {
    use crate::geometry::intersect::{RingEdge, touches};
    use crate::geometry::polygon::contains;
    use crate::geometry::{Frame, Point2};
    let finite = |r: &[Point2]| r.iter().all(|p| p.x.is_finite() && p.y.is_finite());
    let mut out = clean.clone();
    for (face, fr) in out.0.iter_mut().enumerate() {
        // Per ring: which of its edges are new (`None`: none of them).
        let mut fresh: Vec<Option<Vec<bool>>> = vec![None; fr.rings.len()];
        if let Some((loops, normal)) = outline {
            // The frame of both faces is the top outline's first vertex's.
            let frame = Frame::from_z(*loops[0].first()?, normal)?;
            if frame_bits(&frame) != frame_bits(&fr.frame) {
                return None;
            }
            let pts = loops[face];
            let ring = plane_ring_only(&frame, pts);
            let extent = ring
                .iter()
                .map(|p| (p - ring[0]).norm())
                .fold(1.0, f64::max);
            let old = &fr.rings[0];
            let (n, m) = (old.len(), ring.len());
            if m < 3 || n < 3 || !finite(&ring) || (1e-9 * extent).to_bits() != fr.touch.to_bits() {
                return None;
            }
            let same = |a: &Point2, b: &Point2| {
                a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits()
            };
            let shorter = n.min(m);
            let pre = (0..shorter)
                .take_while(|&k| same(&old[k], &ring[k]))
                .count();
            let suf = (0..shorter - pre)
                .take_while(|&k| same(&old[n - 1 - k], &ring[m - 1 - k]))
                .count();
            if pre < m || n != m {
                // An edge is the same edge when both its ends are in the
                // unchanged first run, or in the last, or it closes the
                // loop from the last run to the first: the runs do not
                // overlap, so two such edges meet in the new loop exactly
                // where they met in the old one.
                let new: Vec<bool> = (0..m)
                    .map(|e| {
                        let kept = e + 1 < pre
                            || (e >= m - suf && e + 1 < m)
                            || (e == m - 1 && suf >= 1 && pre >= 1);
                        !kept
                    })
                    .collect();
                fresh[0] = Some(new);
            }
            fr.boxes[0] = ring_box(&ring);
            fr.rings[0] = ring.into();
        }
        let outline_changed = fresh[0].is_some();
        let old = fr.rings.len();
        for h in holes {
            let pts = if face == 0 { &h.top } else { &h.bottom };
            // Owners as long as the top loop, as the check pairs them: a
            // bottom loop longer than its top is cut to the top's length.
            let ring = plane_ring_only(&fr.frame, &pts[..pts.len().min(h.top.len())]);
            if !finite(&ring) {
                return None;
            }
            fresh.push(Some(vec![true; ring.len()]));
            fr.boxes.push(ring_box(&ring));
            fr.rings.push(ring.into());
            fr.joint_hole.push(true);
        }
        // Every pair with a new edge whose boxes come within twice the
        // touching distance (the sweep tests fewer), each pair once, the
        // earlier edge first, as the sweep tests it.
        let slack = 2.0 * fr.touch + 1e-12;
        type Box2 = (Point2, Point2);
        let near = |a: &Box2, b: &Box2| {
            a.0.x <= b.1.x + slack
                && b.0.x <= a.1.x + slack
                && a.0.y <= b.1.y + slack
                && b.0.y <= a.1.y + slack
        };
        let refs: Vec<&[Point2]> = fr.rings.iter().map(|r| &r[..]).collect();
        let edge_box = |r: usize, e: usize| {
            let ring = refs[r];
            let (a, b) = (ring[e], ring[(e + 1) % ring.len()]);
            (a.inf(&b), a.sup(&b))
        };
        let is_new = |r: usize, e: usize| fresh[r].as_ref().is_some_and(|f| f[e]);
        let mut candidates: Vec<(RingEdge, Box2)> = Vec::new();
        for (r, new) in fresh.iter().enumerate() {
            let Some(new) = new else { continue };
            let mine: Vec<(usize, Box2)> = (0..new.len())
                .filter(|&e| new[e])
                .map(|e| (e, edge_box(r, e)))
                .collect();
            // The box of the ring's new edges: only the edges near it are
            // candidates.
            let Some(all) = mine
                .iter()
                .map(|(_, b)| *b)
                .reduce(|a, b| (a.0.inf(&b.0), a.1.sup(&b.1)))
            else {
                continue;
            };
            candidates.clear();
            for q in (0..refs.len()).filter(|&q| near(&all, &fr.boxes[q])) {
                for f in 0..refs[q].len() {
                    let fb = edge_box(q, f);
                    if near(&all, &fb) {
                        candidates.push((RingEdge { ring: q, edge: f }, fb));
                    }
                }
            }
            for &(e, be) in &mine {
                let id = RingEdge { ring: r, edge: e };
                for &(other, fb) in &candidates {
                    // A pair of new edges is tested from its first.
                    if other == id || (is_new(other.ring, other.edge) && other < id) {
                        continue;
                    }
                    if near(&be, &fb) {
                        let (first, second) = if other < id { (other, id) } else { (id, other) };
                        if touches(&refs, first, second, fr.touch) {
                            return None;
                        }
                    }
                }
            }
        }
        // Containment, as the check reads it: every joint's hole inside the
        // outline and outside the other holes.
        let first = |k: usize| fr.rings[k].first().copied();
        for k in 1..fr.rings.len() {
            let Some(p) = first(k).filter(|_| fr.joint_hole[k]) else {
                continue;
            };
            let new_hole = k >= old;
            if (new_hole || outline_changed) && !contains(&fr.rings[0], &p) {
                return None;
            }
            for j in 1..fr.rings.len() {
                if j != k && (new_hole || j >= old) && contains(&fr.rings[j], &p) {
                    return None;
                }
            }
        }
    }
    Some(out)
}

/// [`plane_ring`] without the owners.
fn plane_ring_only(frame: &crate::geometry::Frame, pts: &[Point3]) -> Vec<crate::geometry::Point2> {
    use crate::geometry::Point2;
    let Some(&p0) = pts.first() else {
        return Vec::new();
    };
    let scale = pts.iter().map(|p| (p - p0).norm()).fold(1.0, f64::max);
    let mut ring: Vec<Point2> = Vec::with_capacity(pts.len());
    for p in pts {
        let q = frame.to_plane(p);
        if ring
            .last()
            .is_some_and(|l: &Point2| (l - q).norm() <= 1e-9 * scale)
        {
            continue;
        }
        ring.push(q);
    }
    while ring.len() > 1 && (ring[0] - ring[ring.len() - 1]).norm() <= 1e-9 * scale {
        ring.pop();
    }
    ring
}

/// A loop in the face's plane without consecutive repeats, with each
/// vertex's owner.
fn plane_ring(
    frame: &crate::geometry::Frame,
    pts: &[Point3],
    own: Vec<Option<usize>>,
) -> (Vec<crate::geometry::Point2>, Vec<Option<usize>>) {
    use crate::geometry::Point2;
    let scale = pts.iter().map(|p| (p - pts[0]).norm()).fold(1.0, f64::max);
    let mut ring: Vec<Point2> = Vec::new();
    let mut o: Vec<Option<usize>> = Vec::new();
    for (p, w) in pts.iter().zip(own) {
        let q = frame.to_plane(p);
        if ring
            .last()
            .is_some_and(|l: &Point2| (l - q).norm() <= 1e-9 * scale)
        {
            if w.is_some() {
                *o.last_mut().unwrap() = w;
            }
            continue;
        }
        ring.push(q);
        o.push(w);
    }
    while ring.len() > 1 && (ring[0] - ring[ring.len() - 1]).norm() <= 1e-9 * scale {
        ring.pop();
        o.pop();
    }
    (ring, o)
}

/// How vertex `k` of a loop sits between its neighbours.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Turn {
    /// The loop doubles back on itself there (a zero-width spike).
    Fold,
    /// On the straight line between its neighbours, or on one of them.
    Straight,
    /// A corner.
    Corner,
}

/// `scale` is the loop's size, for a relative tolerance; the caller
/// measures it once per loop, since measuring it here, at every vertex,
/// made the fold removal quadratic (a 40k-vertex circle took 10 s).
fn turn(p: &[Point3], k: usize, scale: f64) -> Turn {
    let n = p.len();
    let b = p[k];
    let apart = |q: &Point3| (q - b).norm() > 1e-9 * scale;
    // The nearest distinct neighbours (a coincident one is no direction).
    let Some(a) = (1..n).map(|d| p[(k + n - d) % n]).find(apart) else {
        return Turn::Straight;
    };
    let Some(c) = (1..n).map(|d| p[(k + d) % n]).find(apart) else {
        return Turn::Straight;
    };
    if (p[(k + n - 1) % n] - b).norm() <= 1e-9 * scale
        || (p[(k + 1) % n] - b).norm() <= 1e-9 * scale
    {
        return Turn::Straight;
    }
    let (u, v) = (b - a, c - b);
    if u.cross(&v).norm() > 1e-9 * u.norm() * v.norm() {
        return Turn::Corner;
    }
    if u.dot(&v) < 0.0 {
        Turn::Fold
    } else {
        Turn::Straight
    }
}

/// A loop's size for relative tolerances: the largest distance from its
/// first vertex (at least 1). It reads every vertex, so it is measured once
/// per loop, never per vertex (issue 14: per vertex, a 40k-vertex circle
/// took 10 s).
fn loop_scale(p: &[Point3]) -> f64 {
    #[cfg(test)]
    tests::SCALES_MEASURED.with(|c| c.set(c.get() + 1));
    p.iter().map(|q| (q - p[0]).norm()).fold(1.0, f64::max)
}

/// Removes the vertices where an edit leaves the outline folding back on
/// itself (a notch flush with a corner keeps the corner's vertex, and the
/// loop runs out to it and back): a vertex goes when one loop folds there
/// and the other is straight or folds too, so that top and bottom stay
/// matched and the ruled faces are unchanged.
fn remove_folds(top: &mut Vec<Point3>, bottom: &mut Vec<Point3>, owner: &mut Vec<Option<usize>>) {
    // A vertex repeated in both loops is one vertex (an edit that starts
    // at the side's own end).
    let scale = loop_scale(top);
    let mut i = 0;
    while top.len() > 3 && i < top.len() {
        let j = (i + 1) % top.len();
        if (top[i] - top[j]).norm() <= 1e-9 * scale
            && (bottom[i] - bottom[j]).norm() <= 1e-9 * scale
        {
            let keep = owner[i].or(owner[j]);
            top.remove(j);
            bottom.remove(j);
            owner.remove(j);
            let i2 = if j < i { i - 1 } else { i };
            owner[i2] = keep;
        } else {
            i += 1;
        }
    }
    // Measured once, before removing folds: removing a vertex leaves the
    // loop's size within a factor of two of this (it is measured from the
    // first vertex), which is all a relative tolerance needs.
    let (top_scale, bottom_scale) = (loop_scale(top), loop_scale(bottom));
    let mut k = 0;
    let mut since_change = 0;
    while top.len() > 3 && since_change < top.len() {
        let i = k % top.len();
        let (t, b) = (turn(top, i, top_scale), turn(bottom, i, bottom_scale));
        let fold = (t == Turn::Fold && b != Turn::Corner) || (b == Turn::Fold && t != Turn::Corner);
        if fold {
            top.remove(i);
            bottom.remove(i);
            owner.remove(i);
            since_change = 0;
            k = i + top.len() - 1;
        } else {
            since_change += 1;
            k = i + 1;
        }
    }
}

#[derive(Clone, Copy)]
enum Face {
    Top,
    Bottom,
}

/// The loops of one face after the edits must be simple and disjoint, every
/// hole inside the outline and outside the other holes: else the contacts
/// to blame (the first; the second, or `None` for the plate itself).
fn check_face(
    c: &PlateContours,
    face: Face,
    owner: &[Option<usize>],
    hole_owner: &[Option<usize>],
) -> Result<Option<FaceRings>, (usize, Option<usize>)> {
    use crate::geometry::Frame;
    use crate::geometry::intersect::first_contact;
    use crate::geometry::polygon::contains;
    #[cfg(test)]
    tests::FACES_SWEPT.with(|c| c.set(c.get() + 1));
    let Some(frame) = Frame::from_z(c.top[0], c.normal) else {
        return Ok(None);
    };
    let pick = |t: &Vec<Point3>, b: &Vec<Point3>| -> Vec<Point3> {
        match face {
            Face::Top => t.clone(),
            Face::Bottom => b.clone(),
        }
    };
    // Rings without consecutive repeats, with each vertex's owner.
    let mut rings: Vec<Vec<crate::geometry::Point2>> = Vec::new();
    let mut owners: Vec<Vec<Option<usize>>> = Vec::new();
    let mut push = |pts: Vec<Point3>, own: Vec<Option<usize>>| {
        let (ring, o) = plane_ring(&frame, &pts, own);
        rings.push(ring);
        owners.push(o);
    };
    push(pick(&c.top, &c.bottom), owner.to_vec());
    for (h, w) in c.holes.iter().zip(hole_owner) {
        push(pick(&h.top, &h.bottom), vec![*w; h.top.len()]);
    }
    let edge_owner = |ring: usize, edge: usize| {
        let o = &owners[ring];
        o[edge].or(o[(edge + 1) % o.len()])
    };
    let blame = |x: Option<usize>, y: Option<usize>| match (x, y) {
        (Some(a), Some(b)) if a != b => Some((a.min(b), Some(a.max(b)))),
        (Some(a), _) | (None, Some(a)) => Some((a, None)),
        (None, None) => None,
    };
    let extent = rings[0]
        .iter()
        .map(|p| (p - rings[0][0]).norm())
        .fold(1.0, f64::max);
    let refs: Vec<&[crate::geometry::Point2]> = rings.iter().map(Vec::as_slice).collect();
    let touching = first_contact(&refs, 1e-9 * extent);
    if let Some((e, f)) = touching
        && let Some(b) = blame(edge_owner(e.ring, e.edge), edge_owner(f.ring, f.edge))
    {
        return Err(b);
    }
    // No crossing: a new hole may still lie outside the outline or inside
    // another hole.
    for (k, w) in hole_owner.iter().enumerate() {
        let Some(w) = w else { continue };
        let ring = &rings[1 + k];
        let Some(p) = ring.first() else { continue };
        if !contains(&rings[0], p) {
            return Err((*w, None));
        }
        for (j, other) in hole_owner.iter().enumerate() {
            if j != k && contains(&rings[1 + j], p) {
                return blame(Some(*w), *other).map_or(Ok(None), Err);
            }
        }
    }
    Ok(touching.is_none().then(|| FaceRings {
        frame,
        boxes: rings.iter().map(|r| ring_box(r)).collect(),
        joint_hole: std::iter::once(false)
            .chain(hole_owner.iter().map(Option::is_some))
            .collect(),
        touch: 1e-9 * extent,
        rings: rings.into_iter().map(Into::into).collect(),
    }))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn plate() -> PlateGeometry {
        crate::joints::testkit::cuboid([0.0, 0.0, 0.0], [100.0, 50.0, 10.0])
    }

    fn notch(x0: f64, x1: f64, g: &PlateGeometry) -> ContourEdit {
        // Side 0 runs along +x at y = 0 (bottom at z = 0, top at z = 10).
        let zt = g.top[0].z;
        let zb = g.bottom[0].z;
        let p = |x: f64, y: f64| (Point3::new(x, y, zt), Point3::new(x, y, zb));
        ContourEdit::Outline {
            side: 0,
            points: vec![p(x0, 0.0), p(x0, 5.0), p(x1, 5.0), p(x1, 0.0)],
        }
    }

    thread_local! {
        /// How many times [`loop_scale`] read a whole loop on this thread.
        pub(super) static SCALES_MEASURED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
        /// How many faces [`check_face`] swept whole on this thread.
        pub(crate) static FACES_SWEPT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }

    proptest::proptest! {
        #![proptest_config(crate::proptest_support::default())]
        /// Notches and holes added one joint at a time: where the faces so
        /// far are clean, checking the joint's changes alone gives the full
        /// check's verdict (`Some` only where it fits), and the faces it
        /// returns are the full check's.
        #[test]
        fn an_outline_edit_checked_alone_beside_clean_faces_gets_the_full_verdict(
            joints in proptest::collection::vec(
                (0..3usize, -10.0..105.0f64, -10.0..55.0f64, 0.5..30.0f64, 0.5..8.0f64),
                1..12,
            ),
        ) {
            let g = plate();
            let mut edits: Vec<PlateEdit> = Vec::new();
            let mut clean = PlateContours::with_edits_checked(&g, 0, &edits).unwrap().1;
            proptest::prop_assert!(clean.is_some());
            for (i, &(kind, x, y, r, d)) in joints.iter().enumerate() {
                // Positions on a 5 mm grid now and then: notches that meet
                // a corner, each other or a hole.
                let snap = |v: f64| if i % 2 == 0 { (v / 5.0).round() * 5.0 } else { v };
                let (x, y, r) = (snap(x), snap(y), snap(r).max(0.5));
                let mut mine = Vec::new();
                if kind != 1 {
                    // A notch of depth `d` on side 0 (y = 0), or one that
                    // leaves it (past its ends).
                    let zt = g.top[0].z;
                    let zb = g.bottom[0].z;
                    let p = |x: f64, y: f64| (Point3::new(x, y, zt), Point3::new(x, y, zb));
                    mine.push(ContourEdit::Outline {
                        side: 0,
                        points: vec![p(x, 0.0), p(x, d), p(x + r, d), p(x + r, 0.0)],
                    });
                }
                if kind != 0 {
                    mine.push(square_hole(x, y, r));
                }
                let mut with = edits.clone();
                with.extend(mine.iter().map(|e| PlateEdit { plate: 0, contact: i, edit: e.clone() }));
                let full = PlateContours::with_edits_checked(&g, 0, &with);
                let holes: Vec<&HoleLoops> = mine
                    .iter()
                    .filter_map(|e| e.hole())
                    .collect();
                if let Some(c) = &clean {
                    let refs: Vec<&PlateEdit> = with.iter().collect();
                    let alone = match outline(&g, 0, &refs) {
                        Err(o) => {
                            proptest::prop_assert_eq!(full.as_ref().map(|_| ()), Err(&o));
                            None
                        }
                        Ok((top, bottom, _)) if kind != 1 => {
                            fits_beside_outline(c, Some(([&top, &bottom], g.normal)), &holes)
                        }
                        Ok(_) => fits_beside(c, &holes),
                    };
                    if let Some(after) = &alone {
                        let Ok((_, Some(faces))) = &full else {
                            return Err(proptest::test_runner::TestCaseError::fail(format!(
                                "joint {i} fits alone but the full check says {full:?}"
                            )));
                        };
                        proptest::prop_assert_eq!(format!("{after:?}"), format!("{faces:?}"));
                    }
                }
                if let Ok((_, faces)) = full {
                    edits = with;
                    clean = faces;
                }
            }
        }
    }

    #[test]
    fn a_notch_beside_clean_faces_is_checked_alone() {
        let g = plate();
        let zt = g.top[0].z;
        let zb = g.bottom[0].z;
        let p = |x: f64, y: f64| (Point3::new(x, y, zt), Point3::new(x, y, zb));
        let notch = |x0: f64, x1: f64, d: f64| PlateEdit {
            plate: 0,
            contact: 1,
            edit: ContourEdit::Outline {
                side: 0,
                points: vec![p(x0, 0.0), p(x0, d), p(x1, d), p(x1, 0.0)],
            },
        };
        let hole = PlateEdit {
            plate: 0,
            contact: 0,
            edit: square_hole(40.0, 10.0, 10.0),
        };
        let clean = PlateContours::with_edits_checked(&g, 0, std::slice::from_ref(&hole))
            .unwrap()
            .1
            .unwrap();
        let beside = |n: PlateEdit| {
            let (top, bottom, _) = outline(&g, 0, &[&hole, &n]).unwrap();
            fits_beside_outline(&clean, Some(([&top, &bottom], g.normal)), &[])
        };
        // Apart from the hole: fits; into it, onto it, through the plate:
        // the full check decides.
        assert!(beside(notch(10.0, 30.0, 5.0)).is_some());
        assert!(beside(notch(35.0, 55.0, 15.0)).is_none());
        assert!(beside(notch(35.0, 55.0, 10.0)).is_none());
        assert!(beside(notch(35.0, 55.0, 60.0)).is_none());
    }

    /// A square through hole of side `r`, corner at (x, y), clockwise
    /// about the plate normal (+z) as holes run.
    fn square_hole(x: f64, y: f64, r: f64) -> ContourEdit {
        let ring = |z: f64| {
            vec![
                Point3::new(x, y, z),
                Point3::new(x, y + r, z),
                Point3::new(x + r, y + r, z),
                Point3::new(x + r, y, z),
            ]
        };
        ContourEdit::Hole(HoleLoops {
            top: ring(10.0),
            bottom: ring(0.0),
        })
    }

    proptest::proptest! {
        #![proptest_config(crate::proptest_support::default())]
        /// Holes added one joint at a time: where the faces so far are
        /// clean, checking the new hole alone gives the full check's
        /// verdict (`Some` only where it fits), and the faces it returns
        /// are the full check's.
        #[test]
        fn a_hole_checked_alone_beside_clean_faces_gets_the_full_verdict(
            holes in proptest::collection::vec(
                (-10.0..105.0f64, -10.0..55.0f64, proptest::prop_oneof![
                    proptest::strategy::Just(5.0), 0.5..30.0f64
                ]),
                1..12,
            ),
        ) {
            let g = plate();
            let mut edits: Vec<PlateEdit> = Vec::new();
            let mut clean = PlateContours::with_edits_checked(&g, 0, &edits).unwrap().1;
            proptest::prop_assert!(clean.is_some());
            for (i, &(x, y, r)) in holes.iter().enumerate() {
                // Corners on a 5 mm grid now and then: holes that share
                // an edge or a corner, or touch the outline.
                let snap = |v: f64| if i % 2 == 0 { (v / 5.0).round() * 5.0 } else { v };
                let edit = square_hole(snap(x), snap(y), r);
                let mut with = edits.clone();
                with.push(PlateEdit { plate: 0, contact: i, edit: edit.clone() });
                let full = PlateContours::with_edits_checked(&g, 0, &with);
                let ContourEdit::Hole(h) = &edit else { unreachable!() };
                if let Some(c) = &clean {
                    let alone = fits_beside(c, &[h]);
                    if let Some(after) = &alone {
                        let Ok((_, Some(faces))) = &full else {
                            return Err(proptest::test_runner::TestCaseError::fail(format!(
                                "hole {i} fits alone but the full check says {full:?}"
                            )));
                        };
                        proptest::prop_assert_eq!(format!("{after:?}"), format!("{faces:?}"));
                    }
                }
                // Only what fits is kept, as the joints stage keeps it.
                if let Ok((_, faces)) = full {
                    edits = with;
                    clean = faces;
                }
            }
        }
    }

    #[test]
    fn a_hole_beside_clean_faces_is_checked_alone_and_refused_when_it_must_be() {
        let g = plate();
        let first = vec![PlateEdit {
            plate: 0,
            contact: 0,
            edit: square_hole(10.0, 10.0, 10.0),
        }];
        let clean = PlateContours::with_edits_checked(&g, 0, &first)
            .unwrap()
            .1
            .unwrap();
        let hole = |x, y, r| match square_hole(x, y, r) {
            ContourEdit::Hole(h) => h,
            _ => unreachable!(),
        };
        // Apart: fits; crossing the first, outside the outline, around the
        // first, inside it, touching the outline: the full check decides.
        assert!(fits_beside(&clean, &[&hole(40.0, 10.0, 10.0)]).is_some());
        assert!(fits_beside(&clean, &[&hole(15.0, 15.0, 10.0)]).is_none());
        assert!(fits_beside(&clean, &[&hole(200.0, 10.0, 10.0)]).is_none());
        assert!(fits_beside(&clean, &[&hole(5.0, 5.0, 30.0)]).is_none());
        assert!(fits_beside(&clean, &[&hole(12.0, 12.0, 2.0)]).is_none());
        assert!(fits_beside(&clean, &[&hole(90.0, 0.0, 5.0)]).is_none());
    }

    #[test]
    fn folds_are_found_in_linear_time() {
        // A 40k-vertex circle (issue 14): measuring the loop's size at every
        // vertex made fold removal quadratic (10 s). Counted, not timed: the
        // loops are measured a fixed number of times, whatever their size.
        let n = 40_000;
        let circle = |z: f64| -> Vec<Point3> {
            (0..n)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / n as f64;
                    Point3::new(1000.0 * a.cos(), 1000.0 * a.sin(), z)
                })
                .collect()
        };
        let (mut top, mut bottom) = (circle(10.0), circle(0.0));
        let mut owner = vec![None; n];
        SCALES_MEASURED.with(|c| c.set(0));
        remove_folds(&mut top, &mut bottom, &mut owner);
        assert_eq!(top.len(), n, "a circle has no fold");
        let measured = SCALES_MEASURED.with(|c| c.get());
        assert!(measured <= 3, "the loops were measured {measured} times");
    }

    #[test]
    fn a_notch_flush_with_a_corner_leaves_no_spike() {
        let g = plate();
        // A notch from the corner at x = 0: its wall is the plate's side at
        // x = 0, so the corner vertex would be a spike.
        let edits = vec![PlateEdit {
            plate: 0,
            contact: 1,
            edit: notch(0.0, 20.0, &g),
        }];
        let c = PlateContours::with_edits(&g, 0, &edits).unwrap();
        assert_eq!(c.top.len(), c.bottom.len());
        let xy: Vec<(f64, f64)> = c.top.iter().map(|p| (p.x, p.y)).collect();
        assert_eq!(
            xy,
            vec![
                (0.0, 5.0),
                (20.0, 5.0),
                (20.0, 0.0),
                (100.0, 0.0),
                (100.0, 50.0),
                (0.0, 50.0)
            ]
        );
        let m = crate::mesh::plate_mesh(&c).unwrap();
        assert!(m.is_closed());
        assert!((m.volume() - (50_000.0 - 20.0 * 5.0 * 10.0)).abs() < 1e-6);
    }

    #[test]
    fn inserts_are_ordered_along_the_side_and_overlaps_refused() {
        let g = plate();
        let edits = vec![
            PlateEdit {
                plate: 0,
                contact: 7,
                edit: notch(60.0, 80.0, &g),
            },
            PlateEdit {
                plate: 0,
                contact: 3,
                edit: notch(10.0, 30.0, &g),
            },
            PlateEdit {
                plate: 1,
                contact: 3,
                edit: notch(40.0, 50.0, &g),
            },
        ];
        let c = PlateContours::with_edits(&g, 0, &edits).unwrap();
        assert_eq!(c.top.len(), 4 + 8);
        assert_eq!(c.top[1].x, 10.0);
        assert_eq!(c.top[5].x, 60.0);
        assert_eq!(c.top.len(), c.bottom.len());
        let clash = vec![
            PlateEdit {
                plate: 0,
                contact: 1,
                edit: notch(10.0, 30.0, &g),
            },
            PlateEdit {
                plate: 0,
                contact: 2,
                edit: notch(20.0, 40.0, &g),
            },
        ];
        assert_eq!(
            PlateContours::with_edits(&g, 0, &clash),
            Err(Overlap {
                plate: 0,
                side: Some(0),
                contacts: (1, Some(2))
            })
        );
    }
}
