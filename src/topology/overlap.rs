//! Plates whose solids overlap: a modelling mistake, not a contact.
//!
//! Plates meet over a face (section 4.1: the contact zone is shared by two
//! faces) or cross each other (`intersecting`, Fig. 4), and crossing plates
//! are joined by half-laps (Fig. 15), which slot each plate into the other:
//! each must run through the other from one side to the other. Two solids
//! that share volume in any other way are a mistake in the model — a plate
//! extruded the wrong way (the outline's orientation decides which side
//! `extrude` grows), a plate given twice, one nested in the other — and
//! every later stage would only report consequences of it. Found here:
//!
//! - parallel plates whose volumes cross by more than `tolerance.distance`
//!   (coincident, nested, stacked into each other): the crossing test of
//!   Fig. 9 is only asked of non-parallel plates, so they have no contact;
//! - `intersecting` pairs where a plate does not pass through the other,
//!   reaching beyond both of its faces (a wall that runs into a corner
//!   post, a lid sunk into the walls), which no half-lap can join.

use super::broad::candidate_pairs;
use super::crossing::crossing_extent;
use super::solid::Cache;
use super::zone::Limits;
use super::{Contact, prepare};
use crate::model::plate::PlateGeometry;
use crate::model::{ContactType, PlateId, Tolerance};

/// Two plates whose solids overlap.
#[derive(Clone, Debug, PartialEq)]
pub struct Overlap {
    /// The first plate, `a < b`.
    pub a: PlateId,
    /// The second plate.
    pub b: PlateId,
    /// How deep the solids cross, mm: the smallest width of the shared
    /// volume across the plates' faces and sides.
    pub depth: f64,
    /// Whether the plates are parallel (coincident, nested or stacked into
    /// each other) rather than crossing without passing through.
    pub parallel: bool,
}

/// The overlapping pairs of `plates`, sorted by `(a, b)`. `contacts` are
/// the topology stage's for the same plates, sorted by `(a, b)`.
pub fn overlaps(
    plates: &[Option<&PlateGeometry>],
    contacts: &[Contact],
    tol: &Tolerance,
) -> Vec<Overlap> {
    let prepared = prepare(plates, |_| true);
    let lim = Limits::new(tol);
    let mut solids = Cache::new(prepared.len());
    let mut found = Vec::new();
    for (i, j) in candidate_pairs(&prepared, lim.distance) {
        let (Some(Some(a)), Some(Some(b))) = (prepared.get(i), prepared.get(j)) else {
            continue;
        };
        let contact = contacts
            .binary_search_by(|c| (c.a, c.b).cmp(&(i, j)))
            .ok()
            .map(|k| &contacts[k]);
        let parallel = a.plate.normal.cross(&b.plate.normal).norm() <= lim.sin_angle;
        let suspect = match contact {
            // Faces in contact: the plates meet, they do not overlap.
            Some(c) if c.kind != ContactType::Intersecting => false,
            Some(_) => {
                !passes_through(a.plate, b.plate, &lim) || !passes_through(b.plate, a.plate, &lim)
            }
            None => parallel,
        };
        if !suspect {
            continue;
        }
        let (depth, _, _) = crossing_extent(&mut solids, a, b, (i, j));
        // A face may stand off its plane by the planarity tolerance, so two
        // plates that meet may cross by as much: only a deeper crossing is
        // an overlap (the Vidy chapel's plate 36, warped by 2.18 mm and read
        // with `planarity: 2.5mm`, crosses its neighbour by 2.3 mm).
        if depth.is_finite() && depth > lim.distance.max(tol.planarity) {
            found.push(Overlap {
                a: i,
                b: j,
                depth,
                parallel,
            });
        }
    }
    found
}

/// Whether `p` reaches beyond both faces of `q` (by more than the distance
/// tolerance): then `q` can be slotted into `p` across `p`'s whole width.
fn passes_through(p: &PlateGeometry, q: &PlateGeometry, lim: &Limits) -> bool {
    let n = q.normal;
    let bottom = n.dot(&q.bottom_plane.origin.coords);
    let top = bottom + q.thickness;
    let (lo, hi) =
        p.top
            .iter()
            .chain(&p.bottom)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                let s = n.dot(&x.coords);
                (lo.min(s), hi.max(s))
            });
    hi > top + lim.distance && lo < bottom - lim.distance
}
