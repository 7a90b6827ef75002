//! Insertion domains per contact (paper section 3.3, Fig. 8): the set of
//! directions in which the moving element may travel as a contact closes.
//!
//! Every domain is an intersection of half-spaces, great circles, cones and
//! single directions through the origin, so that the solver can intersect
//! the domains of a step exactly. Orientation: the moving element travels
//! *towards* the fixed one, so with `n` the contact normal pointing from the
//! fixed plate into the moving plate, every default domain lies in the
//! hemisphere `v · n ≤ 0`.

use crate::assembly::constraint::Constraint;
use crate::geometry::Vector3;
use crate::model::settings::Constraint as Written;
use crate::model::{PlateGeometry, PlateId};
use crate::topology::{Contact, ContactGeometry};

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
///   slide across the edge, never along it); out of plane (a corner), the
///   quarter of it between the two plates' planes, where the moving plate
///   approaches each plate's plane from its own side (the fingers' notch
///   floors lie in those planes);
/// - `intersecting`: the single direction along the crossing line (a
///   half-lap slides along its slot).
pub fn default_domain(
    contact: &Contact,
    moving: PlateId,
    plates: &[Option<&PlateGeometry>],
) -> Vec<Constraint> {
    default_domain_along(contact, moving, plates, None)
}

/// [`default_domain`], with an `intersecting` contact's sense chosen:
/// `crossing`, when given, is the direction in which plate `contact.a`
/// travels relative to `contact.b` along the crossing line (see
/// `joints::crossings`, which chooses it so that the half-laps' slots fit).
pub fn default_domain_along(
    contact: &Contact,
    moving: PlateId,
    plates: &[Option<&PlateGeometry>],
    crossing: Option<Vector3>,
) -> Vec<Constraint> {
    let n = normal_from_fixed(contact, moving);
    let towards_fixed = Constraint::HalfSpace { normal: -n };
    let plate_normal = |p: PlateId| plates.get(p).copied().flatten().map(|g| g.normal);
    match contact.geometry {
        ContactGeometry::FaceToFace => vec![towards_fixed],
        ContactGeometry::SideToFace { male } => {
            let mut c = vec![towards_fixed];
            if let Some(t) = plate_normal(male) {
                c.push(Constraint::Plane { normal: t });
            }
            c
        }
        ContactGeometry::Edgewise { male, inward, .. } => {
            let mut c = vec![towards_fixed];
            if let Some(t) = plate_normal(male) {
                // The tenon plate's mid-plane, its normal turned to point
                // into the face plate: the tenon plate comes in from beyond
                // the edge, so when it moves it travels inwards; when the
                // face plate moves onto a placed tenon plate, outwards.
                let into_face = if t.dot(&inward) >= 0.0 { t } else { -t };
                let along = if moving == male {
                    into_face
                } else {
                    -into_face
                };
                c.push(Constraint::HalfSpace { normal: along });
            }
            c
        }
        ContactGeometry::SideToSide { edge, in_plane } => {
            let mut c = vec![towards_fixed, Constraint::Plane { normal: edge }];
            // Out of plane (a corner), the fingers' notch floors lie in the
            // two plates' faces: the moving plate comes in between the two
            // planes, approaching each plate's plane from its own side.
            if !in_plane {
                let fixed = if moving == contact.a {
                    contact.b
                } else {
                    contact.a
                };
                let centroid = |p: PlateId| plates.get(p).copied().flatten().map(|g| g.centroid);
                if let (Some(m), Some(f)) = (centroid(moving), centroid(fixed)) {
                    for p in [moving, fixed] {
                        if let Some(n) = plate_normal(p) {
                            let s = (f - m).dot(&n);
                            if s.abs() > 1e-9 {
                                let towards = if s > 0.0 { n } else { -n };
                                c.push(Constraint::HalfSpace { normal: towards });
                            }
                        }
                    }
                }
            }
            c
        }
        ContactGeometry::Intersecting { line } => vec![Constraint::Direction(match crossing {
            Some(a) if moving == contact.a => a,
            Some(a) => -a,
            None => crossing_direction(contact, moving, line, plates),
        })],
    }
}

/// The default travel of an `intersecting` contact's plate `a` relative to
/// plate `b` along the crossing line, as when `a` moves (see
/// [`crossing_direction`]); `None` for the other contact types.
pub fn crossing_travel(contact: &Contact, plates: &[Option<&PlateGeometry>]) -> Option<Vector3> {
    match contact.geometry {
        ContactGeometry::Intersecting { line } => {
            Some(crossing_direction(contact, contact.a, line, plates))
        }
        ContactGeometry::FaceToFace
        | ContactGeometry::SideToFace { .. }
        | ContactGeometry::Edgewise { .. }
        | ContactGeometry::SideToSide { .. } => None,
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

/// Makes the equality constraints of a step consistent within the angle
/// tolerance. Planes and directions come from measured geometry (shared
/// edges, plate normals, crossing lines), so three planes that meet in one
/// line in theory (the three edges of a closing triangle) miss each other by
/// rounding, and the solver, exact to 1e-9, would call the step infeasible.
///
/// - planes whose normals all lie within `angle` of one plane meet in one
///   line: they are replaced by two exact planes through that line;
/// - planes whose normals are all within `angle` of each other are one plane;
/// - directions within `angle` of each other are one direction;
/// - a plane that a direction lies in, within `angle`, is implied by it.
///
/// Equalities that disagree by more than `angle` are left as they are, so
/// the step stays infeasible and the conflict is reported.
pub fn reconcile_equalities(constraints: &[Constraint], angle: f64) -> Vec<Constraint> {
    let sin_tol = angle.sin().max(1e-9);
    let mut out: Vec<Constraint> = constraints
        .iter()
        .filter(|c| !matches!(c, Constraint::Plane { .. } | Constraint::Direction(_)))
        .copied()
        .collect();

    // Directions: merge those within the tolerance of the first of a group.
    let mut directions: Vec<Vector3> = Vec::new();
    for c in constraints {
        if let Constraint::Direction(d) = c {
            let d = d.normalize();
            if !directions.iter().any(|e| e.dot(&d) >= angle.cos()) {
                directions.push(d);
            }
        }
    }

    let normals: Vec<Vector3> = constraints
        .iter()
        .filter_map(|c| match c {
            Constraint::Plane { normal } => Some(normal.normalize()),
            _ => None,
        })
        .filter(|n| n.iter().all(|x| x.is_finite()))
        // A plane that a direction lies in adds nothing.
        .filter(|n| !directions.iter().any(|d| d.dot(n).abs() <= sin_tol))
        .collect();
    out.extend(directions.iter().map(|d| Constraint::Direction(*d)));
    if normals.len() <= 1 {
        out.extend(
            normals
                .into_iter()
                .map(|normal| Constraint::Plane { normal }),
        );
        return out;
    }
    // The spread of the normals: eigenvalues of Σ n nᵀ. A small smallest
    // eigenvalue means the normals are nearly coplanar (the planes share a
    // line); two small ones, nearly parallel (one plane).
    let m = normals
        .iter()
        .fold(nalgebra::Matrix3::zeros(), |m, n| m + n * n.transpose());
    let eig = m.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let k = normals.len() as f64;
    // σ² of the deviation, per plane, against sin² of the tolerance.
    let small = |i: usize| eig.eigenvalues[order[i]].max(0.0) / k <= sin_tol * sin_tol;
    let axis = |i: usize| eig.eigenvectors.column(order[i]).into_owned();
    if small(0) && small(1) {
        out.push(Constraint::Plane { normal: axis(2) });
    } else if small(0) {
        out.push(Constraint::Plane { normal: axis(1) });
        out.push(Constraint::Plane { normal: axis(2) });
    } else {
        out.extend(
            normals
                .into_iter()
                .map(|normal| Constraint::Plane { normal }),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::solve;
    use crate::import::{Format, import};
    use crate::model::plate::GeometryTolerance;
    use crate::model::{ContactType, Tolerance};
    use crate::topology::detect;
    use std::collections::BTreeMap;

    /// The plates of an XML dataset (a path in the repository) and their
    /// contacts.
    fn dataset(file: &str) -> (Vec<PlateGeometry>, Vec<Contact>) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let plates: Vec<PlateGeometry> = import(Format::Xml, &bytes, 1.0)
            .unwrap()
            .into_iter()
            .enumerate()
            .map(|(k, p)| {
                let loops = p.loops.unwrap();
                PlateGeometry::new(&format!("{k}"), loops, &GeometryTolerance::default()).unwrap()
            })
            .collect();
        let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
        let contacts = detect(&refs, &Tolerance::default());
        (plates, contacts)
    }

    /// A domain in letters: H half-space, P plane, C cone, D direction.
    fn shape(domain: &[Constraint]) -> String {
        domain
            .iter()
            .map(|c| match c {
                Constraint::HalfSpace { .. } => 'H',
                Constraint::Plane { .. } => 'P',
                Constraint::Cone { .. } => 'C',
                Constraint::Direction(_) => 'D',
            })
            .collect()
    }

    #[test]
    fn each_contact_type_has_every_constraint_of_its_domain() {
        // Every type of Fig. 4 over the datasets that have it (the IBOIS
        // files have no `edgewise` contact, the example box has eight),
        // either plate moving: (type, in plane) → domain shape → count.
        let mut found: BTreeMap<(ContactType, Option<bool>), BTreeMap<String, usize>> =
            BTreeMap::new();
        for file in [
            "tests/data/ibois/type_plates_name_top_to_top_pairs.xml",
            "tests/data/ibois/type_plates_name_top_to_side_pairs.xml",
            "tests/data/ibois/type_plates_name_top_to_side_box.xml",
            "tests/data/ibois/type_plates_name_hexbox_and_corner.xml",
            "tests/data/ibois/type_plates_name_cross_corners.xml",
            "examples/box/box.xml",
        ] {
            let (plates, contacts) = dataset(file);
            let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
            for c in &contacts {
                let in_plane = match c.geometry {
                    ContactGeometry::SideToSide { in_plane, .. } => Some(in_plane),
                    _ => None,
                };
                for moving in [c.a, c.b] {
                    let domain = default_domain(c, moving, &refs);
                    *found
                        .entry((c.kind, in_plane))
                        .or_default()
                        .entry(shape(&domain))
                        .or_default() += 1;
                }
            }
        }
        let table: Vec<String> = found
            .iter()
            .map(|((kind, in_plane), shapes)| {
                let plane = match in_plane {
                    Some(true) => " in plane",
                    Some(false) => " out of plane",
                    None => "",
                };
                let shapes: Vec<String> = shapes.iter().map(|(s, n)| format!("{s} ×{n}")).collect();
                format!("{}{plane}: {}", kind.as_str(), shapes.join(", "))
            })
            .collect();
        assert_eq!(
            table,
            [
                "face_to_face: H ×24",
                "side_to_face: HP ×70",
                "edgewise: HH ×16",
                "side_to_side out of plane: HPHH ×10",
                "side_to_side in plane: HP ×4",
                "intersecting: D ×22",
            ],
            "{found:#?}"
        );
    }

    #[test]
    fn three_planes_that_nearly_share_a_line_meet_in_it() {
        // The three edges of a triangle in the plane z = 0, one of them off
        // by 1e-6 rad: in theory the planes share the z axis.
        let e = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(-0.5, 0.866_025_403_784, 1e-6),
            Vector3::new(-0.5, -0.866_025_403_784, 0.0),
        ];
        let c: Vec<Constraint> = e
            .iter()
            .map(|n| Constraint::Plane { normal: *n })
            .chain([Constraint::HalfSpace {
                normal: -Vector3::z(),
            }])
            .collect();
        assert!(solve(&c).is_none(), "exactly, the planes miss each other");
        let r = reconcile_equalities(&c, 0.5f64.to_radians());
        let s = solve(&r).expect("within the tolerance they share the z axis");
        assert!((s.vector + Vector3::z()).norm() < 1e-5, "{:?}", s.vector);
    }

    #[test]
    fn equalities_that_truly_disagree_stay_infeasible() {
        let c = [
            Constraint::Direction(Vector3::z()),
            Constraint::Direction(Vector3::new(0.0, 1.0, 1.0)),
        ];
        assert!(solve(&reconcile_equalities(&c, 0.5f64.to_radians())).is_none());
        let planes = [
            Constraint::Plane {
                normal: Vector3::x(),
            },
            Constraint::Plane {
                normal: Vector3::y(),
            },
            Constraint::Plane {
                normal: Vector3::z(),
            },
        ];
        assert!(solve(&reconcile_equalities(&planes, 0.5f64.to_radians())).is_none());
    }

    #[test]
    fn near_equal_directions_merge() {
        let c = [
            Constraint::Direction(Vector3::z()),
            Constraint::Direction(Vector3::new(1e-5, 0.0, 1.0)),
        ];
        let s = solve(&reconcile_equalities(&c, 0.5f64.to_radians())).unwrap();
        assert_eq!(s.vector, Vector3::z());
    }
}
