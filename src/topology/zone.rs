//! Face-pair tests (section 4.1, "if the intersection returns neither a
//! surface nor a volume, the pair is discarded"): the contact zone of two
//! plates as the overlap of two of their faces that lie on one plane,
//! facing each other.

use super::faces::{Face, Prepared, visit_loops};
use super::{NOISE, Tolerance};
use crate::geometry::Frame;
use crate::geometry::boolean::{Intersector, Region};

/// Buffers reused across pairs, so that the hot loop allocates only for
/// the pairs that do touch.
pub(super) struct Workspace {
    pub x: Intersector,
    /// The crossing test's buffers.
    pub crossing: super::crossing::Scratch,
}

impl Workspace {
    pub fn new() -> Workspace {
        Workspace {
            x: Intersector::new(),
            crossing: super::crossing::Scratch::default(),
        }
    }
}

/// The tolerances in the form the tests use.
#[derive(Clone, Copy)]
pub(super) struct Limits {
    /// Largest gap, mm, rounding included.
    pub distance: f64,
    /// Sine of the largest angle between normals that still counts as
    /// parallel.
    pub sin_angle: f64,
    /// Smallest zone area, mm².
    pub area: f64,
}

impl Limits {
    /// From the file's tolerances; a NaN or negative value counts as zero
    /// (the model stage refuses those, but this stage must not misbehave).
    pub fn new(tol: &Tolerance) -> Limits {
        let clean = |v: f64| if v.is_finite() && v > 0.0 { v } else { 0.0 };
        // The angle a hair above the tolerance: exactly antiparallel faces
        // of a tolerance of zero differ by rounding.
        let angle = (clean(tol.angle) + 1e-9).min(std::f64::consts::FRAC_PI_2);
        Limits {
            distance: clean(tol.distance) + NOISE,
            sin_angle: angle.sin(),
            area: clean(tol.area),
        }
    }
}

/// The best pair of faces of two plates in contact.
pub(super) struct FaceOverlap {
    /// Index of the face of `a` in its face list.
    pub fi: usize,
    /// Index of the face of `b`.
    pub gi: usize,
    /// The plane coordinates the overlap was computed in: `a`'s face's
    /// plane, `z` its outward normal.
    pub frame: Frame,
    /// The pieces of the overlap, largest first (never empty).
    pub regions: Vec<Region>,
    /// Their total area, mm².
    pub area: f64,
}

/// The face pair of `a` and `b` with the largest overlap above the area
/// tolerance whose faces are opposite within the angle tolerance and apart
/// by no more than the distance tolerance at the zone's centre. `None` when
/// no face of one touches a face of the other over an area.
pub(super) fn best_face_contact(
    ws: &mut Workspace,
    a: &Prepared<'_>,
    b: &Prepared<'_>,
    lim: &Limits,
) -> Option<FaceOverlap> {
    let mut best: Option<FaceOverlap> = None;
    for (fi, f) in a.faces.iter().enumerate() {
        let reach = f.bounds.inflated(lim.distance);
        if !reach.overlaps(&b.bounds) {
            continue;
        }
        for (gi, g) in b.faces.iter().enumerate() {
            if !facing(f, g, lim) || !reach.overlaps(&g.bounds) {
                continue;
            }
            let Some(found) = overlap(ws, a, b, fi, gi, lim) else {
                continue;
            };
            if best.as_ref().is_none_or(|b| found.area > b.area) {
                best = Some(found);
            }
        }
    }
    best
}

/// Whether two faces are opposite within the angle tolerance and each one's
/// centre lies near the other's plane (allowing for the tilt the angle
/// tolerance permits across the face): cheap tests before any polygon work.
fn facing(f: &Face, g: &Face, lim: &Limits) -> bool {
    if f.normal.dot(&g.normal) >= 0.0 || f.normal.cross(&g.normal).norm() > lim.sin_angle {
        return false;
    }
    let dg = (f.normal.dot(&g.center.coords) - f.offset).abs();
    let df = (g.normal.dot(&f.center.coords) - g.offset).abs();
    dg <= lim.distance + g.radius * lim.sin_angle && df <= lim.distance + f.radius * lim.sin_angle
}

/// The overlap of face `fi` of `a` and face `gi` of `b`, both projected into
/// the plane of the first, if it is a contact.
fn overlap(
    ws: &mut Workspace,
    a: &Prepared<'_>,
    b: &Prepared<'_>,
    fi: usize,
    gi: usize,
    lim: &Limits,
) -> Option<FaceOverlap> {
    let (f, g) = (&a.faces[fi], &b.faces[gi]);
    let origin = f.center - f.normal * (f.normal.dot(&f.center.coords) - f.offset);
    let frame = Frame::from_z(origin, f.normal)?;
    ws.x.clear();
    visit_loops(a.plate, f.which, |l| {
        ws.x.add_subject(l.map(|p| frame.to_plane(&p)))
    });
    // `g` runs counter-clockwise about its own normal, opposite to `f`'s.
    visit_loops(b.plate, g.which, |l| {
        ws.x.add_clip_reversed(l.map(|p| frame.to_plane(&p)))
    });
    let regions = ws.x.intersect();
    let area: f64 = regions.iter().map(|r| r.area).sum();
    if area.is_nan() || area <= lim.area {
        return None;
    }
    // The gap, measured at the zone's centre: a tilt within the angle
    // tolerance opens the faces apart towards the zone's far ends.
    let center = frame.from_plane(&regions.first()?.centroid);
    let gap = g.normal.dot(&center.coords) - g.offset;
    if gap.is_nan() || gap.abs() > lim.distance {
        return None;
    }
    Some(FaceOverlap {
        fi,
        gi,
        frame,
        regions,
        area,
    })
}
