//! A plate's faces, prepared once per plate (paper, section 2.1: attributes
//! computed at instantiation) so that the pair tests only read them: each
//! face's outward plane, box and centre, and its loops counter-clockwise
//! about its outward normal.

use super::FaceRef;
use crate::geometry::bridge::Bounds;
use crate::geometry::polygon::newell_normal;
use crate::geometry::{Point3, Vector3};
use crate::model::plate::PlateGeometry;

/// Coordinates beyond this (mm, a million kilometres) are not a building:
/// such plates are skipped rather than fed to the integer grids of the
/// polygon libraries, whose precision they would exhaust.
const FAR: f64 = 1e12;

/// One face of a plate.
pub(super) struct Face {
    /// Which face.
    pub which: FaceRef,
    /// Outward unit normal.
    pub normal: Vector3,
    /// `normal · p` for the points `p` of the face's plane.
    pub offset: f64,
    /// The mean of its vertices, on its plane.
    pub center: Point3,
    /// The largest distance of a vertex from `center`.
    pub radius: f64,
    /// Its box.
    pub bounds: Bounds,
}

/// A plate with its faces.
pub(super) struct Prepared<'a> {
    /// The plate.
    pub plate: &'a PlateGeometry,
    /// Its box.
    pub bounds: Bounds,
    /// Top, bottom, sides, hole sides, in that order.
    pub faces: Vec<Face>,
}

impl<'a> Prepared<'a> {
    /// `None` for a degenerate plate: loops of fewer than three vertices or
    /// of different lengths, non-finite or absurdly far coordinates, or a
    /// face without a normal.
    pub fn new(plate: &'a PlateGeometry) -> Option<Prepared<'a>> {
        let rings_ok = std::iter::once((&plate.top, &plate.bottom))
            .chain(plate.holes.iter().map(|h| (&h.top, &h.bottom)))
            .all(|(t, b)| t.len() >= 3 && t.len() == b.len());
        let finite = |v: &Vector3| v.iter().all(|c| c.is_finite());
        if !rings_ok || !finite(&plate.normal) || plate.normal.norm() < 0.5 {
            return None;
        }
        let bounds = Bounds::of(plate.top.iter().chain(&plate.bottom))?;
        if bounds
            .min
            .iter()
            .chain(bounds.max.iter())
            .any(|c| c.abs() > FAR)
        {
            return None;
        }
        let mut faces = Vec::with_capacity(2 + plate.top.len());
        for which in [FaceRef::Top, FaceRef::Bottom] {
            let normal = if which == FaceRef::Top {
                plate.normal
            } else {
                -plate.normal
            };
            let (loop_, origin) = if which == FaceRef::Top {
                (&plate.top, plate.top_plane.origin)
            } else {
                (&plate.bottom, plate.bottom_plane.origin)
            };
            let mut f = face(which, normal, loop_)?;
            // The fitted plane, not the vertex mean: a slightly warped face
            // (within the planarity tolerance) is measured from its plane.
            f.offset = normal.dot(&origin.coords);
            faces.push(f);
        }
        let n = plate.top.len();
        for i in 0..n {
            let which = FaceRef::Side(i);
            let quad = side_quad(&plate.top, &plate.bottom, i);
            // A side too small to have a normal can touch nothing.
            if let Some(normal) = newell_normal(&quad).try_normalize(0.0) {
                faces.extend(face(which, normal, &quad));
            }
        }
        for (hole, h) in plate.holes.iter().enumerate() {
            for side in 0..h.top.len() {
                let quad = side_quad(&h.top, &h.bottom, side);
                if let Some(normal) = newell_normal(&quad).try_normalize(0.0) {
                    let which = FaceRef::HoleSide { hole, side };
                    faces.extend(face(which, normal, &quad));
                }
            }
        }
        Some(Prepared {
            plate,
            bounds,
            faces,
        })
    }
}

/// Whether a plate is sound enough for the solid tests (the checks of
/// [`Prepared::new`]).
pub(super) fn is_sound(plate: &PlateGeometry) -> bool {
    Prepared::new(plate).is_some()
}

/// Side `i` of a ring as a loop counter-clockwise about its outward normal:
/// `top[i], bottom[i], bottom[i+1], top[i+1]` (the reverse of the order
/// [`FaceRef::Side`] names the corners in). Outlines run counter-clockwise
/// and holes clockwise about the plate normal, so for both the material lies
/// to the left of `top[i] → top[i+1]` seen from above and this order faces
/// outwards.
pub(super) fn side_quad(top: &[Point3], bottom: &[Point3], i: usize) -> [Point3; 4] {
    let j = (i + 1) % top.len();
    [top[i], bottom[i], bottom[j], top[j]]
}

/// Calls `visit` on each loop of a face, counter-clockwise about the face's
/// outward normal: the outline first, then the holes (clockwise about it).
/// A side that does not exist is no loop.
pub(super) fn visit_loops(
    plate: &PlateGeometry,
    which: FaceRef,
    mut visit: impl FnMut(&mut dyn Iterator<Item = Point3>),
) {
    match which {
        FaceRef::Top => {
            visit(&mut plate.top.iter().copied());
            for h in &plate.holes {
                visit(&mut h.top.iter().copied());
            }
        }
        // The bottom's loops run counter-clockwise about the plate normal;
        // about the bottom's outward normal they run reversed.
        FaceRef::Bottom => {
            visit(&mut plate.bottom.iter().rev().copied());
            for h in &plate.holes {
                visit(&mut h.bottom.iter().rev().copied());
            }
        }
        FaceRef::Side(i) => {
            if i < plate.top.len() && plate.top.len() == plate.bottom.len() {
                visit(&mut side_quad(&plate.top, &plate.bottom, i).into_iter());
            }
        }
        FaceRef::HoleSide { hole, side } => {
            if let Some(h) = plate.holes.get(hole)
                && side < h.top.len()
                && h.top.len() == h.bottom.len()
            {
                visit(&mut side_quad(&h.top, &h.bottom, side).into_iter());
            }
        }
    }
}

/// A face from its outward normal and outline.
fn face(which: FaceRef, normal: Vector3, outline: &[Point3]) -> Option<Face> {
    let bounds = Bounds::of(outline)?;
    let n = outline.len() as f64;
    let mean = outline
        .iter()
        .fold(Vector3::zeros(), |s, p| s + (p - outline[0]))
        / n;
    let vertex_mean = outline[0] + mean;
    let offset = normal.dot(&vertex_mean.coords);
    let radius = outline
        .iter()
        .map(|p| (p - vertex_mean).norm())
        .fold(0.0, f64::max);
    Some(Face {
        which,
        normal,
        offset,
        center: vertex_mean,
        radius,
        bounds,
    })
}
