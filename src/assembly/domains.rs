//! Insertion domains per contact (paper section 3.3, Fig. 8): the set of
//! directions in which the moving element may travel as a contact closes.
//!
//! Every domain is an intersection of half-spaces, great circles, cones and
//! single directions through the origin, so that the solver can intersect
//! the domains of a step exactly. Orientation: the moving element travels
//! *towards* the fixed one, so with `n` the contact normal pointing from the
//! fixed plate into the moving plate, every default domain lies in the
//! hemisphere `v · n ≤ 0`.

use crate::assembly::domain::Constraint;
use crate::geometry::Vector3;
use crate::model::settings::Constraint as Written;
use crate::model::{ContactType, PlateGeometry, PlateId};
use crate::topology::Contact;

/// The contact normal pointing from the fixed plate into the moving one.
fn normal_from_fixed(contact: &Contact, moving: PlateId) -> Vector3 {
    // `Contact::normal` points from `a` into `b`.
    if moving == contact.b {
        contact.normal
    } else {
        -contact.normal
    }
}

/// The default insertion domain of `contact` when `moving` is the plate of
/// the moving element (Fig. 8, and ARCHITECTURE.md "Insertion domains"):
///
/// - `face_to_face`: the hemisphere towards the fixed plate;
/// - `side_to_face`: that hemisphere cut down to a half circle in the tenon
///   plate's plane (a through-tenon slides along its own plate);
/// - `edgewise`: a quarter sphere, the hemisphere cut by the tenon plate's
///   mid-plane, keeping the side from which the tenon plate comes in over
///   the face plate's edge (a sunrise dovetail opens towards the edge);
/// - `side_to_side`: a half circle perpendicular to the shared edge (fingers
///   slide across the edge, never along it);
/// - `intersecting`: the single direction along the crossing line (a
///   half-lap slides along its slot).
pub fn default_domain(
    contact: &Contact,
    moving: PlateId,
    plates: &[Option<&PlateGeometry>],
) -> Vec<Constraint> {
    let n = normal_from_fixed(contact, moving);
    let towards_fixed = Constraint::HalfSpace { normal: -n };
    let plate_normal = |p: PlateId| plates.get(p).copied().flatten().map(|g| g.normal);
    match contact.kind {
        ContactType::FaceToFace => vec![towards_fixed],
        ContactType::SideToFace => {
            let mut c = vec![towards_fixed];
            if let Some(t) = contact.male.and_then(plate_normal) {
                c.push(Constraint::Plane { normal: t });
            }
            c
        }
        ContactType::Edgewise => {
            let mut c = vec![towards_fixed];
            if let (Some(t), Some(inward)) = (contact.male.and_then(plate_normal), contact.inward) {
                // The tenon plate's mid-plane, its normal turned to point
                // into the face plate: the tenon plate comes in from beyond
                // the edge, so when it moves it travels inwards; when the
                // face plate moves onto a placed tenon plate, outwards.
                let into_face = if t.dot(&inward) >= 0.0 { t } else { -t };
                let along = if Some(moving) == contact.male {
                    into_face
                } else {
                    -into_face
                };
                c.push(Constraint::HalfSpace { normal: along });
            }
            c
        }
        ContactType::SideToSide => {
            let mut c = vec![towards_fixed];
            if let Some(edge) = contact.edge {
                c.push(Constraint::Plane { normal: edge });
            }
            c
        }
        ContactType::Intersecting => match contact.line {
            Some(line) => vec![Constraint::Direction(crossing_direction(
                contact, moving, line, plates,
            ))],
            None => vec![towards_fixed],
        },
    }
}

/// The sign of an `intersecting` contact's direction: towards the fixed
/// plate's centroid along the crossing line; for a symmetric cross (the
/// centroids level along the line), downwards, then along +x, +y.
fn crossing_direction(
    contact: &Contact,
    moving: PlateId,
    line: Vector3,
    plates: &[Option<&PlateGeometry>],
) -> Vector3 {
    let fixed = if moving == contact.a {
        contact.b
    } else {
        contact.a
    };
    let centroid = |p: PlateId| plates.get(p).copied().flatten().map(|g| g.centroid);
    if let (Some(m), Some(f)) = (centroid(moving), centroid(fixed)) {
        let s = (f - m).dot(&line);
        if s.abs() > 1e-6 {
            return if s > 0.0 { line } else { -line };
        }
    }
    for axis in [-Vector3::z(), Vector3::x(), Vector3::y()] {
        let s = line.dot(&axis);
        if s.abs() > 1e-9 {
            return if s > 0.0 { line } else { -line };
        }
    }
    line
}

/// A constraint written in the file, as solver constraints.
pub fn written_domain(written: &Written) -> Vec<Constraint> {
    match *written {
        Written::Cone { axis, half_angle } => vec![Constraint::Cone { axis, half_angle }],
        Written::Direction(v) => vec![Constraint::Direction(v)],
    }
}
