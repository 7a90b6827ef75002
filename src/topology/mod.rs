//! Contact detection (paper, section 4.1): which plates touch or cross, the
//! contact zone of each pair, its contact type (Fig. 4, decided as in the
//! tree of Fig. 9) and its contact frame (Fig. 10). A pure stage: validated
//! plates and tolerances in, contacts out.
//!
//! The paper intersects every pair of plates with solid Booleans, O(n²)
//! (section 6.4: 39 s for 140 plates). Here:
//!
//! 1. **Broad phase** (`broad.rs`): a bounding-volume tree over the plates'
//!    boxes grown by `tolerance.distance` yields the candidate pairs in about
//!    n log n.
//! 2. **Face pairs** (`zone.rs`): for each candidate pair, every face of one
//!    plate against every face of the other whose outward normals are
//!    opposite within `tolerance.angle`; their polygons, projected into the
//!    first face's plane, are intersected in 2D (holes respected). The pair
//!    of faces with the largest overlap wins if the overlap exceeds
//!    `tolerance.area` and the faces lie within `tolerance.distance` of each
//!    other at the zone's centre. Faces that only share a line or a point
//!    overlap with no area: no contact.
//! 3. **Crossing** (`crossing.rs`): non-parallel pairs without a face contact
//!    whose volumes overlap by more than `tolerance.distance` are
//!    `intersecting`.
//! 4. **Types** (`classify.rs`): top/bottom against top/bottom is
//!    `face_to_face`; a side on a top/bottom is `side_to_face`, or `edgewise`
//!    when the zone runs along the face plate's edge; side against side is
//!    `side_to_side`.
//!
//! [`sweep::first_obstruction`] answers the assembly stage's question of
//! which placed plate blocks an insertion path.

mod broad;
mod classify;
mod crossing;
mod faces;
mod overlap;
mod solid;
pub mod sweep;

pub use classify::IN_PLANE_DIHEDRAL;
pub use overlap::{Overlap, overlaps};
#[cfg(test)]
mod tests;
mod zone;

use crate::geometry::{Frame, Point3, Vector3};
use crate::model::plate::PlateGeometry;
use crate::model::{ContactType, PlateId, Tolerance};

/// A face of a plate (paper, Fig. 3): the two largest faces are the top and
/// the bottom, the others are sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FaceRef {
    /// The top face (outward normal along the plate's `normal`).
    Top,
    /// The bottom face (outward normal against the plate's `normal`).
    Bottom,
    /// Side `i` of the outline: the quad `top[i], top[i+1], bottom[i+1],
    /// bottom[i]` (indices cyclic).
    Side(usize),
    /// Side `side` of hole `hole`, the quad of that hole's loops built the
    /// same way.
    HoleSide {
        /// Which hole.
        hole: usize,
        /// Which side of it.
        side: usize,
    },
}

impl FaceRef {
    /// Whether this is the top or the bottom (a "face" in the paper's
    /// vocabulary, as opposed to a side).
    pub fn is_face(self) -> bool {
        matches!(self, FaceRef::Top | FaceRef::Bottom)
    }
}

/// What a contact knows beyond its zone, by contact type (paper, Fig. 4):
/// the roles and directions a joint of that type is built from. Each type
/// carries exactly the data its joints and its insertion domain need, so
/// none of it can be missing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactGeometry {
    /// Top or bottom against top or bottom.
    FaceToFace,
    /// A side of `male` on a face of the other plate (a through-tenon).
    SideToFace {
        /// The plate whose side lies on the other's face (the tenon plate).
        male: PlateId,
    },
    /// A side of `male` on a face of the other plate, the zone along that
    /// face plate's edge (section 3.1: "a particular type of side-to-face
    /// connections with the contact zone being on the plate edge").
    Edgewise {
        /// The plate whose side lies on the other's face (the tail plate).
        male: PlateId,
        /// Unit direction of the face plate's edge that the zone lies on, as
        /// that plate's face loop runs (counter-clockwise about the face's
        /// outward normal).
        edge: Vector3,
        /// Unit vector in the face plate's plane, perpendicular to `edge`,
        /// pointing into the face plate.
        inward: Vector3,
    },
    /// Side against side.
    SideToSide {
        /// Unit direction of the line along which the two sides meet (the
        /// direction of `a`'s side's top edge, in `a`'s loop order).
        edge: Vector3,
        /// Whether the two plates are in plane, meeting at a dihedral angle
        /// of at least [`IN_PLANE_DIHEDRAL`] (150°; the IBOIS wood
        /// library's type 12), or out of plane (type 11), as at a box corner.
        in_plane: bool,
    },
    /// The volumes cross.
    Intersecting {
        /// Unit direction of the crossing line, the intersection of the two
        /// plates' mid-planes, oriented as `a.normal × b.normal`.
        line: Vector3,
    },
}

impl ContactGeometry {
    /// The contact type (Fig. 4) this geometry belongs to.
    pub fn kind(&self) -> ContactType {
        match self {
            ContactGeometry::FaceToFace => ContactType::FaceToFace,
            ContactGeometry::SideToFace { .. } => ContactType::SideToFace,
            ContactGeometry::Edgewise { .. } => ContactType::Edgewise,
            ContactGeometry::SideToSide { .. } => ContactType::SideToSide,
            ContactGeometry::Intersecting { .. } => ContactType::Intersecting,
        }
    }

    /// The tenon plate of a `side_to_face` or `edgewise` contact, the one
    /// whose side lies on the other's face; no other type has one.
    pub fn male(&self) -> Option<PlateId> {
        match *self {
            ContactGeometry::SideToFace { male } | ContactGeometry::Edgewise { male, .. } => {
                Some(male)
            }
            ContactGeometry::FaceToFace
            | ContactGeometry::SideToSide { .. }
            | ContactGeometry::Intersecting { .. } => None,
        }
    }
}

/// A contact between two plates (paper, Fig. 10: one link of the adjacency
/// graph, with its contact type, contact zone and contact plane).
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// The first plate: an index into the plates given to [`detect`], `a < b`.
    pub a: PlateId,
    /// The second plate.
    pub b: PlateId,
    /// The contact type (Fig. 4), always `geometry.kind()`: kept as a field
    /// for the many readers that only name the type.
    pub kind: ContactType,
    /// The face of `a` and the face of `b` in contact. For `intersecting`,
    /// by convention `(Top, Top)`: the crossing is bounded by both faces of
    /// each plate, and the tops are the faces their frames refer to.
    pub faces: (FaceRef, FaceRef),
    /// The contact zone, in model coordinates, counter-clockwise about
    /// [`normal`](Self::normal). For face contacts it lies on `a`'s face. If
    /// the overlap of the two faces falls into several disjoint pieces, the
    /// zone is the largest piece (its outline; holes in it are counted in
    /// `area` but not drawn). For `intersecting`: the section of the crossing
    /// volume by the plane parallel to `a`'s faces halfway through the
    /// crossing's extent along `a`'s normal (`a`'s mid-plane whenever `b`
    /// crosses `a`'s whole thickness).
    pub zone: Vec<Point3>,
    /// The area of the contact, mm², over all pieces of the overlap, holes
    /// subtracted.
    pub area: f64,
    /// The area centroid of the zone (the largest piece, holes subtracted).
    pub center: Point3,
    /// Unit normal of the zone. For face contacts, the outward normal of
    /// `a`'s face in contact, pointing from `a` into `b`; for `intersecting`,
    /// `a`'s plate normal.
    pub normal: Vector3,
    /// The contact frame (Fig. 10), the joint's reference: origin at
    /// `center`, `z` along `normal`, `x` along the zone's longest edge (its
    /// direction as the zone runs counter-clockwise).
    pub frame: Frame,
    /// The data of the contact's type: roles and directions.
    pub geometry: ContactGeometry,
}

impl Contact {
    /// The same contact between the same two geometries, found at other
    /// indices: `a` and `b` replaced (the male plate follows its plate).
    pub fn reindexed(mut self, a: PlateId, b: PlateId) -> Contact {
        let moved = |m: PlateId| if m == self.a { a } else { b };
        match &mut self.geometry {
            ContactGeometry::SideToFace { male } | ContactGeometry::Edgewise { male, .. } => {
                *male = moved(*male);
            }
            ContactGeometry::FaceToFace
            | ContactGeometry::SideToSide { .. }
            | ContactGeometry::Intersecting { .. } => {}
        }
        self.a = a;
        self.b = b;
        self
    }
}

/// The type data as options, for tests that assert on one field whatever
/// the type.
#[cfg(test)]
impl Contact {
    pub(crate) fn male(&self) -> Option<PlateId> {
        self.geometry.male()
    }

    pub(crate) fn edge(&self) -> Option<Vector3> {
        match self.geometry {
            ContactGeometry::Edgewise { edge, .. } | ContactGeometry::SideToSide { edge, .. } => {
                Some(edge)
            }
            _ => None,
        }
    }

    pub(crate) fn inward(&self) -> Option<Vector3> {
        match self.geometry {
            ContactGeometry::Edgewise { inward, .. } => Some(inward),
            _ => None,
        }
    }

    pub(crate) fn line(&self) -> Option<Vector3> {
        match self.geometry {
            ContactGeometry::Intersecting { line } => Some(line),
            _ => None,
        }
    }

    pub(crate) fn in_plane(&self) -> Option<bool> {
        match self.geometry {
            ContactGeometry::SideToSide { in_plane, .. } => Some(in_plane),
            _ => None,
        }
    }
}

/// f64 rounding of coordinates within kilometres of the origin, mm: added to
/// distance tolerances so that a tolerance of zero still accepts faces that
/// coincide exactly in the model but not in floating point.
pub(crate) const NOISE: f64 = 1e-7;

/// The contacts between `plates` (section 4.1), sorted by `(a, b)`, at most
/// one per pair. `None` plates (those whose geometry was invalid) and plates
/// with degenerate geometry are skipped.
///
/// The same as [`contacts_of_pairs`] over [`candidate_pairs`], with each
/// plate's faces prepared once for both.
pub fn detect(plates: &[Option<&PlateGeometry>], tol: &Tolerance) -> Vec<Contact> {
    detect_counted(plates, tol).0
}

/// [`detect`], with the number of candidate pairs its broad phase found
/// (what the engine counts as pairs run).
pub fn detect_counted(plates: &[Option<&PlateGeometry>], tol: &Tolerance) -> (Vec<Contact>, usize) {
    let prepared = prepare(plates, |_| true);
    let lim = zone::Limits::new(tol);
    let pairs = broad::candidate_pairs(&prepared, lim.distance);
    let contacts = narrow(&prepared, &pairs, &lim)
        .into_iter()
        .flatten()
        .collect();
    (contacts, pairs.len())
}

/// The broad phase alone: the pairs `(i, j)`, `i < j`, sorted, of plates
/// whose boxes grown by `tol.distance` overlap. Only these can be in contact;
/// `None` and degenerate plates are in none.
pub fn candidate_pairs(plates: &[Option<&PlateGeometry>], tol: &Tolerance) -> Vec<(usize, usize)> {
    let prepared = prepare(plates, |_| true);
    broad::candidate_pairs(&prepared, zone::Limits::new(tol).distance)
}

/// The narrow phase of one pair: the contact of plates `a` and `b`, whose
/// indices `ia < ib` go into the contact, if they touch or cross. A pure
/// function of the two geometries and the tolerances (the indices are only
/// copied), which is what lets the incremental engine cache it per pair.
pub fn contact_between(
    a: &PlateGeometry,
    b: &PlateGeometry,
    ia: PlateId,
    ib: PlateId,
    tol: &Tolerance,
) -> Option<Contact> {
    let (pa, pb) = (faces::Prepared::new(a)?, faces::Prepared::new(b)?);
    let lim = zone::Limits::new(tol);
    let mut ws = zone::Workspace::new();
    // Local indices for the per-plate solids cache, which is sized by them.
    let mut solids = solid::Cache::new(2);
    pair_contact(&mut ws, &mut solids, (&pa, &pb), (0, 1), &lim).map(|c| c.reindexed(ia, ib))
}

/// [`contact_between`] for each of `pairs` (indices into `plates`, `i < j`),
/// in order, preparing each plate that occurs once.
pub fn contacts_of_pairs(
    plates: &[Option<&PlateGeometry>],
    pairs: &[(usize, usize)],
    tol: &Tolerance,
) -> Vec<Option<Contact>> {
    let mut wanted = vec![false; plates.len()];
    for &(i, j) in pairs {
        for k in [i, j] {
            if let Some(w) = wanted.get_mut(k) {
                *w = true;
            }
        }
    }
    let prepared = prepare(plates, |i| wanted[i]);
    narrow(&prepared, pairs, &zone::Limits::new(tol))
}

/// The faces of the plates that `keep` selects, `None` for the others and
/// for degenerate plates.
fn prepare<'a>(
    plates: &[Option<&'a PlateGeometry>],
    keep: impl Fn(usize) -> bool,
) -> Vec<Option<faces::Prepared<'a>>> {
    plates
        .iter()
        .enumerate()
        .map(|(i, p)| p.filter(|_| keep(i)).and_then(faces::Prepared::new))
        .collect()
}

/// The contact of each pair, `None` where a plate is missing or they do not touch.
fn narrow(
    prepared: &[Option<faces::Prepared<'_>>],
    pairs: &[(usize, usize)],
    lim: &zone::Limits,
) -> Vec<Option<Contact>> {
    let mut ws = zone::Workspace::new();
    let mut solids = solid::Cache::new(prepared.len());
    pairs
        .iter()
        .map(|&(i, j)| match (prepared.get(i), prepared.get(j)) {
            (Some(Some(a)), Some(Some(b))) => {
                pair_contact(&mut ws, &mut solids, (a, b), (i, j), lim)
            }
            _ => None,
        })
        .collect()
}

fn pair_contact(
    ws: &mut zone::Workspace,
    solids: &mut solid::Cache,
    (a, b): (&faces::Prepared<'_>, &faces::Prepared<'_>),
    (i, j): (PlateId, PlateId),
    lim: &zone::Limits,
) -> Option<Contact> {
    // A face contact first: crossing is only asked of pairs whose faces
    // do not touch (Fig. 9 tests surfaces before volumes).
    match zone::best_face_contact(ws, a, b, lim) {
        Some(found) => classify::face_contact(a, b, (i, j), &found, lim),
        None => crossing::intersecting(ws, solids, a, b, (i, j), lim),
    }
}

/// The minimum distance between the solids of two plates, mm: 0 when they
/// touch or cross. Infinite if either plate is degenerate. For the hint that
/// two plates meant to touch are not in contact.
pub fn plate_distance(a: &PlateGeometry, b: &PlateGeometry) -> f64 {
    solid::distance(a, b)
}

/// How long the line is along which two plates touch without a common
/// face, mm: the longest stretch of an edge of one that lies on the other's
/// solid within `tol.distance`; 0 when they touch at a point or not at all.
/// For the message that two plates meant to be in contact only meet along
/// a line (a ridge, a corner).
pub fn touching_length(a: &PlateGeometry, b: &PlateGeometry, tol: &Tolerance) -> f64 {
    solid::touching_length(a, b, zone::Limits::new(tol).distance)
}
