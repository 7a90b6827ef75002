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
        for face in [Face::Top, Face::Bottom] {
            check_face(&out, face, &owner, &hole_owner).map_err(|contacts| Overlap {
                plate,
                side: None,
                contacts,
            })?;
        }
        Ok(out)
    }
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
) -> Result<(), (usize, Option<usize>)> {
    use crate::geometry::intersect::first_contact;
    use crate::geometry::polygon::contains;
    use crate::geometry::{Frame, Point2};
    let Some(frame) = Frame::from_z(c.top[0], c.normal) else {
        return Ok(());
    };
    let pick = |t: &Vec<Point3>, b: &Vec<Point3>| -> Vec<Point3> {
        match face {
            Face::Top => t.clone(),
            Face::Bottom => b.clone(),
        }
    };
    // Rings without consecutive repeats, with each vertex's owner.
    let mut rings: Vec<Vec<Point2>> = Vec::new();
    let mut owners: Vec<Vec<Option<usize>>> = Vec::new();
    let mut push = |pts: Vec<Point3>, own: Vec<Option<usize>>| {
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
    let refs: Vec<&[Point2]> = rings.iter().map(Vec::as_slice).collect();
    if let Some((e, f)) = first_contact(&refs, 1e-9 * extent)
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
                return blame(Some(*w), *other).map_or(Ok(()), Err);
            }
        }
    }
    Ok(())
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
