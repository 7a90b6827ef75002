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
        let mut out = PlateContours::of(g);
        let n = g.top.len();
        // Per side: (start, end, contact, points), start/end along the edge.
        let mut inserts: Vec<Vec<Insert>> = vec![Vec::new(); n];
        for e in edits.iter().filter(|e| e.plate == plate) {
            match &e.edit {
                ContourEdit::Outline { side, points } if *side < n && !points.is_empty() => {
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
                ContourEdit::Outline { .. } => {}
                ContourEdit::Hole(h) => out.holes.push(h.clone()),
                ContourEdit::Pocket(s) => out.pockets.push(s.clone()),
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
        out.top = top;
        out.bottom = bottom;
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
        Ok((out, clean))
    }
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
/// it might not (the caller then runs it). Since no two edges of the
/// faces touch, only the new holes' edges and containment are checked:
/// against every edge near them, not every pair of the plate's edges,
/// which a plate with many dowels checked again at every joint.
pub(crate) fn fits_beside(clean: &CleanFaces, holes: &[&HoleLoops]) -> Option<CleanFaces> {
    use crate::geometry::intersect::{first_contact, segment_distance};
    use crate::geometry::polygon::contains;
    let mut out = clean.clone();
    for (face, fr) in out.0.iter_mut().enumerate() {
        let old = fr.rings.len();
        for h in holes {
            let pts = if face == 0 { &h.top } else { &h.bottom };
            // Owners as long as the top loop, as the check pairs them.
            let ring = plane_ring(&fr.frame, pts, vec![None; h.top.len()]).0;
            fr.boxes.push(ring_box(&ring));
            fr.rings.push(ring.into());
            fr.joint_hole.push(true);
        }
        // The new holes' edges among themselves: as the sweep would test them.
        let new: Vec<&[crate::geometry::Point2]> = fr.rings[old..].iter().map(|r| &r[..]).collect();
        if first_contact(&new, fr.touch).is_some() {
            return None;
        }
        // Against the edges there were: every pair whose boxes come within
        // twice the touching distance (the sweep tests fewer).
        let slack = 2.0 * fr.touch + 1e-12;
        let near = |a: &(crate::geometry::Point2, crate::geometry::Point2),
                    b: &(crate::geometry::Point2, crate::geometry::Point2)| {
            a.0.x <= b.1.x + slack
                && b.0.x <= a.1.x + slack
                && a.0.y <= b.1.y + slack
                && b.0.y <= a.1.y + slack
        };
        let edge = |r: &[crate::geometry::Point2], e: usize| (r[e], r[(e + 1) % r.len()]);
        for n in old..fr.rings.len() {
            for o in 0..old {
                if !near(&fr.boxes[n], &fr.boxes[o]) {
                    continue;
                }
                let (rn, ro) = (&fr.rings[n], &fr.rings[o]);
                for e in 0..rn.len() {
                    let (a, b) = edge(rn, e);
                    let be = (a.inf(&b), a.sup(&b));
                    for f in 0..ro.len() {
                        let (c, d) = edge(ro, f);
                        // The older edge first, as the sweep measures.
                        if near(&be, &(c.inf(&d), c.sup(&d)))
                            // A NaN distance might be touching: checked in full.
                            && segment_distance(&c, &d, &a, &b)
                                .partial_cmp(&fr.touch)
                                .is_none_or(|o| o.is_le())
                        {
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
            if new_hole && !contains(&fr.rings[0], &p) {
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
mod tests {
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
