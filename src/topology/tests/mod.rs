//! Contact detection on hand-made plates: each contact type of Fig. 4 on a
//! pair built for it, and the pairs that must not be contacts.

mod datasets;
mod sweep;

use super::{
    Contact, FaceRef, candidate_pairs, contact_between, contacts_of_pairs, detect, plate_distance,
};
use crate::geometry::{Point3, Vector3};
use crate::model::plate::{GeometryTolerance, PlateGeometry, extrude, loft};
use crate::model::{ContactType, Tolerance};

/// A rectangular plate filling the box `min`–`max`, its thickness along
/// world axis `axis` (0 x, 1 y, 2 z), its normal along that axis.
pub(super) fn cuboid(min: [f64; 3], max: [f64; 3], axis: usize) -> PlateGeometry {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    // (u, v, axis) is right-handed, so this outline runs counter-clockwise
    // about +axis.
    let corner = |a: f64, b: f64| {
        let mut p = [0.0; 3];
        p[axis] = min[axis];
        p[u] = a;
        p[v] = b;
        Point3::new(p[0], p[1], p[2])
    };
    let outline = [
        corner(min[u], min[v]),
        corner(max[u], min[v]),
        corner(max[u], max[v]),
        corner(min[u], max[v]),
    ];
    let loops = extrude(&outline, max[axis] - min[axis], &[]).unwrap();
    PlateGeometry::new("p", loops, &GeometryTolerance::default()).unwrap()
}

/// A horizontal slab `[x0, x1] × [y0, y1] × [z0, z1]`.
pub(super) fn slab(x: [f64; 2], y: [f64; 2], z: [f64; 2]) -> PlateGeometry {
    cuboid([x[0], y[0], z[0]], [x[1], y[1], z[1]], 2)
}

fn tol() -> Tolerance {
    Tolerance::default()
}

fn run(plates: &[&PlateGeometry]) -> Vec<Contact> {
    let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(|p| Some(*p)).collect();
    detect(&refs, &tol())
}

fn only(plates: &[&PlateGeometry]) -> Contact {
    let c = run(plates);
    assert_eq!(c.len(), 1, "{c:#?}");
    c.into_iter().next().unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-6 * (1.0 + b.abs())
}

fn close_v(a: &Vector3, b: &Vector3) -> bool {
    (a - b).norm() < 1e-6
}

#[test]
fn stacked_slabs_are_face_to_face() {
    let a = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    let b = slab([20.0, 80.0], [20.0, 70.0], [10.0, 20.0]);
    let c = only(&[&a, &b]);
    assert_eq!(c.kind, ContactType::FaceToFace);
    assert_eq!(c.faces, (FaceRef::Top, FaceRef::Bottom));
    assert_eq!((c.a, c.b, c.male()), (0, 1, None));
    assert!(close(c.area, 60.0 * 50.0), "{}", c.area);
    assert!(close_v(&c.normal, &Vector3::z()));
    assert!((c.center - Point3::new(50.0, 45.0, 10.0)).norm() < 1e-6);
    assert_eq!(c.zone.len(), 4);
    // Counter-clockwise about the normal; the frame's x along a long edge.
    let n = crate::geometry::polygon::newell_normal(&c.zone);
    assert!(n.dot(&c.normal) > 0.0);
    assert!(close(c.frame.x.x.abs(), 1.0) && close_v(&c.frame.z, &c.normal));
    assert_eq!(c.frame.origin, c.center);
}

#[test]
fn a_wall_standing_inside_a_floor_is_side_to_face() {
    let floor = slab([0.0, 200.0], [0.0, 100.0], [0.0, 10.0]);
    // Across the floor's whole width: its short ends reach the floor's
    // edges, its long edges do not, so still a T (a through tenon).
    let wall = cuboid([90.0, 0.0, 10.0], [110.0, 100.0, 60.0], 0);
    let c = only(&[&floor, &wall]);
    assert_eq!(c.kind, ContactType::SideToFace);
    assert_eq!(c.male(), Some(1));
    assert_eq!(c.faces.0, FaceRef::Top);
    assert!(matches!(c.faces.1, FaceRef::Side(_)));
    assert!(close(c.area, 20.0 * 100.0));
    assert_eq!((c.edge(), c.inward()), (None, None));
    // The tenon plate first: the same contact, seen from the other side.
    let c = only(&[&wall, &floor]);
    assert_eq!((c.kind, c.male()), (ContactType::SideToFace, Some(0)));
    assert!(close_v(&c.normal, &-Vector3::z()));
}

#[test]
fn a_wall_on_the_floor_edge_is_edgewise() {
    let floor = slab([0.0, 200.0], [0.0, 100.0], [0.0, 10.0]);
    let wall = cuboid([0.0, 0.0, 10.0], [20.0, 100.0, 60.0], 0);
    let c = only(&[&floor, &wall]);
    assert_eq!((c.kind, c.male()), (ContactType::Edgewise, Some(1)));
    // The floor's top outline runs counter-clockwise about +z: down x = 0.
    assert!(
        close_v(&c.edge().unwrap(), &-Vector3::y()),
        "{:?}",
        c.edge()
    );
    assert!(
        close_v(&c.inward().unwrap(), &Vector3::x()),
        "{:?}",
        c.inward()
    );
}

#[test]
fn a_floor_against_a_wall_at_its_foot_is_edgewise_with_the_floor_as_tenon() {
    let wall = cuboid([-20.0, 0.0, 0.0], [0.0, 100.0, 60.0], 0);
    let floor = slab([0.0, 200.0], [0.0, 100.0], [0.0, 10.0]);
    let c = only(&[&wall, &floor]);
    assert_eq!((c.kind, c.male()), (ContactType::Edgewise, Some(1)));
    assert_eq!(c.faces.0, FaceRef::Top);
    assert!(close(c.area, 100.0 * 10.0));
    let inward = c.inward().unwrap();
    assert!(close_v(&inward, &Vector3::z()), "{inward:?}");
}

#[test]
fn neighbours_in_one_plane_are_side_to_side_in_plane() {
    let a = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    let b = slab([100.0, 200.0], [0.0, 100.0], [0.0, 10.0]);
    let c = only(&[&a, &b]);
    assert_eq!(c.kind, ContactType::SideToSide);
    assert_eq!(c.in_plane(), Some(true));
    assert!(close(c.area, 1000.0));
    assert!(close_v(&c.normal, &Vector3::x()));
    // `a`'s side 1 runs from (100, 0) to (100, 100).
    assert_eq!(c.faces.0, FaceRef::Side(1));
    assert!(close_v(&c.edge().unwrap(), &Vector3::y()));
    assert!(close_v(&c.frame.x.abs(), &Vector3::y()));
}

/// A floor and a wall meeting in a 45° mitre along the y axis.
fn mitre() -> (PlateGeometry, PlateGeometry) {
    let p = Point3::new;
    let floor = loft(
        vec![
            p(10.0, 0.0, 10.0),
            p(100.0, 0.0, 10.0),
            p(100.0, 50.0, 10.0),
            p(10.0, 50.0, 10.0),
        ],
        vec![
            p(0.0, 0.0, 0.0),
            p(100.0, 0.0, 0.0),
            p(100.0, 50.0, 0.0),
            p(0.0, 50.0, 0.0),
        ],
    );
    let wall = loft(
        vec![
            p(10.0, 0.0, 10.0),
            p(10.0, 50.0, 10.0),
            p(10.0, 50.0, 100.0),
            p(10.0, 0.0, 100.0),
        ],
        vec![
            p(0.0, 0.0, 0.0),
            p(0.0, 50.0, 0.0),
            p(0.0, 50.0, 100.0),
            p(0.0, 0.0, 100.0),
        ],
    );
    let t = GeometryTolerance::default();
    (
        PlateGeometry::new("floor", floor, &t).unwrap(),
        PlateGeometry::new("wall", wall, &t).unwrap(),
    )
}

#[test]
fn a_mitred_corner_is_side_to_side_out_of_plane() {
    let (floor, wall) = mitre();
    let c = only(&[&floor, &wall]);
    assert_eq!(c.kind, ContactType::SideToSide);
    assert_eq!(c.in_plane(), Some(false));
    assert!(close(c.area, 50.0 * 10.0 * 2f64.sqrt()), "{}", c.area);
    let e = c.edge().unwrap();
    assert!(close(e.y.abs(), 1.0), "{e:?}");
    assert!(close_v(
        &c.normal,
        &Vector3::new(-1.0, 0.0, 1.0).normalize()
    ));
}

#[test]
fn plates_apart_or_touching_on_a_line_are_not_in_contact() {
    let a = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    let apart = slab([0.0, 100.0], [0.0, 100.0], [15.0, 25.0]);
    assert!(run(&[&a, &apart]).is_empty());
    assert!(close(plate_distance(&a, &apart), 5.0));
    // Along the line x = 100, z = 10 only.
    let edge = slab([100.0, 200.0], [0.0, 100.0], [10.0, 20.0]);
    assert!(run(&[&a, &edge]).is_empty());
    assert_eq!(plate_distance(&a, &edge), 0.0);
    // At a corner point only.
    let corner = slab([100.0, 200.0], [100.0, 200.0], [10.0, 20.0]);
    assert!(run(&[&a, &corner]).is_empty());
}

#[test]
fn a_gap_within_the_distance_tolerance_is_a_contact_and_beyond_it_is_not() {
    let a = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    let near = slab([0.0, 100.0], [0.0, 100.0], [10.05, 20.0]);
    assert_eq!(only(&[&a, &near]).kind, ContactType::FaceToFace);
    let far = slab([0.0, 100.0], [0.0, 100.0], [10.15, 20.0]);
    assert!(run(&[&a, &far]).is_empty());
    // Slightly interpenetrating within the tolerance: still a contact.
    let into = slab([0.0, 100.0], [0.0, 100.0], [9.95, 20.0]);
    assert_eq!(only(&[&a, &into]).kind, ContactType::FaceToFace);
    // Side to side across a small gap.
    let side = slab([100.08, 200.0], [0.0, 100.0], [0.0, 10.0]);
    assert_eq!(only(&[&a, &side]).kind, ContactType::SideToSide);
}

#[test]
fn an_overlap_below_the_area_tolerance_is_not_a_contact() {
    let a = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    // 0.5 mm × 1 mm = 0.5 mm², below the default 1 mm².
    let b = slab([99.5, 200.0], [99.0, 200.0], [10.0, 20.0]);
    assert!(run(&[&a, &b]).is_empty());
    let c = slab([98.0, 200.0], [99.0, 200.0], [10.0, 20.0]);
    assert!(close(only(&[&a, &c]).area, 2.0));
}

#[test]
fn a_tilt_within_the_angle_tolerance_is_a_contact() {
    let a = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    // A slab turned by `deg` about the line y = 50, z = 10 it rests on.
    let tilted = |deg: f64| {
        let (sin, cos) = deg.to_radians().sin_cos();
        let turn =
            |x: f64, y: f64| Point3::new(x, 50.0 + (y - 50.0) * cos, 10.0 + (y - 50.0) * sin);
        let bottom = vec![
            turn(0.0, 25.0),
            turn(100.0, 25.0),
            turn(100.0, 75.0),
            turn(0.0, 75.0),
        ];
        let up = Vector3::new(0.0, -sin, cos) * 10.0;
        let top = bottom.iter().map(|q| q + up).collect();
        PlateGeometry::new("t", loft(top, bottom), &GeometryTolerance::default()).unwrap()
    };
    assert_eq!(only(&[&a, &tilted(0.3)]).kind, ContactType::FaceToFace);
    assert!(
        run(&[&a, &tilted(1.0)])
            .iter()
            .all(|c| c.kind != ContactType::FaceToFace)
    );
}

#[test]
fn holes_are_respected_in_the_zone_area() {
    let p = Point3::new;
    let outline = [
        p(0.0, 0.0, 0.0),
        p(100.0, 0.0, 0.0),
        p(100.0, 100.0, 0.0),
        p(0.0, 100.0, 0.0),
    ];
    let hole = vec![
        p(40.0, 40.0, 0.0),
        p(40.0, 60.0, 0.0),
        p(60.0, 60.0, 0.0),
        p(60.0, 40.0, 0.0),
    ];
    let loops = extrude(&outline, 10.0, &[hole]).unwrap();
    let a = PlateGeometry::new("a", loops, &GeometryTolerance::default()).unwrap();
    let b = slab([20.0, 80.0], [20.0, 80.0], [10.0, 20.0]);
    let c = only(&[&a, &b]);
    assert!(close(c.area, 3600.0 - 400.0), "{}", c.area);
    // A plate over the hole only touches nothing.
    let lid = slab([45.0, 55.0], [45.0, 55.0], [10.0, 20.0]);
    assert!(run(&[&a, &lid]).is_empty());
}

#[test]
fn two_plates_crossing_a_third_along_different_lines_are_intersecting() {
    let shelf = slab([0.0, 200.0], [0.0, 200.0], [0.0, 20.0]);
    let p = cuboid([45.0, 20.0, -50.0], [55.0, 100.0, 70.0], 0);
    let q = cuboid([20.0, 145.0, -50.0], [180.0, 155.0, 70.0], 1);
    let c = run(&[&shelf, &p, &q]);
    assert_eq!(c.len(), 2, "{c:#?}");
    assert!(
        c.iter()
            .all(|c| c.kind == ContactType::Intersecting && c.a == 0)
    );
    assert_eq!((c[0].b, c[1].b), (1, 2));
    assert!(close(c[0].area, 10.0 * 80.0), "{}", c[0].area);
    assert!(close(c[1].area, 10.0 * 160.0), "{}", c[1].area);
    assert!(close_v(&c[0].line().unwrap(), &Vector3::y()));
    assert!(close_v(&c[1].line().unwrap(), &-Vector3::x()));
    // The zone lies on the shelf's mid-plane.
    assert!(c.iter().all(|c| c.zone.iter().all(|z| close(z.z, 10.0))));
    assert_eq!(c[0].faces, (FaceRef::Top, FaceRef::Top));
    assert_eq!(plate_distance(&shelf, &p), 0.0);
}

#[test]
fn a_plate_dipping_into_another_is_intersecting_with_its_section_halfway() {
    let shelf = slab([0.0, 200.0], [0.0, 200.0], [0.0, 20.0]);
    // 4 mm into the shelf's top.
    let p = cuboid([45.0, 20.0, 16.0], [55.0, 100.0, 70.0], 0);
    let c = only(&[&shelf, &p]);
    assert_eq!(c.kind, ContactType::Intersecting);
    assert!(c.zone.iter().all(|z| close(z.z, 18.0)), "{:?}", c.zone);
    // Within the distance tolerance, it is the side on the face.
    let q = cuboid([45.0, 20.0, 19.95], [55.0, 100.0, 70.0], 0);
    assert_eq!(only(&[&shelf, &q]).kind, ContactType::SideToFace);
}

#[test]
fn output_is_sorted_and_skips_missing_and_degenerate_plates() {
    let a = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    let b = slab([0.0, 100.0], [0.0, 100.0], [10.0, 20.0]);
    let c = slab([100.0, 200.0], [0.0, 100.0], [0.0, 10.0]);
    let mut bad = a.clone();
    bad.top[2].x = f64::NAN;
    let mut short = a.clone();
    short.top.truncate(2);
    let plates = [Some(&c), None, Some(&a), Some(&bad), Some(&b), Some(&short)];
    let found = detect(&plates, &tol());
    let pairs: Vec<(usize, usize)> = found.iter().map(|c| (c.a, c.b)).collect();
    assert_eq!(pairs, vec![(0, 2), (2, 4)]);
    assert!(plate_distance(&bad, &a).is_infinite());
    assert!(detect(&[], &tol()).is_empty());
    // Nonsense tolerances neither panic nor invent contacts.
    let nan = Tolerance {
        distance: f64::NAN,
        angle: f64::NAN,
        area: f64::NAN,
        planarity: f64::NAN,
    };
    assert_eq!(detect(&plates, &nan).len(), 2);
}

mod never_panics {
    use super::*;
    use crate::topology::sweep::first_obstruction;
    use proptest::prelude::*;

    fn plate() -> impl Strategy<Value = PlateGeometry> {
        (
            prop::array::uniform3(-3i32..3),
            prop::array::uniform3(1i32..4),
            0usize..3,
        )
            .prop_map(|(o, s, axis)| {
                // Coordinates on a 50 mm grid: touching, crossing and
                // coincident faces are common, which is the point.
                let min = o.map(|c| c as f64 * 50.0);
                let mut max = min;
                for k in 0..3 {
                    max[k] += s[k] as f64 * if k == axis { 10.0 } else { 50.0 };
                }
                cuboid(min, max, axis)
            })
    }

    proptest! {
        #![proptest_config(crate::proptest_support::config(64))]
        #[test]
        fn contacts_are_well_formed(plates in prop::collection::vec(plate(), 0..6)) {
            let refs: Vec<&PlateGeometry> = plates.iter().collect();
            let found = run(&refs);
            prop_assert!(found.windows(2).all(|w| (w[0].a, w[0].b) < (w[1].a, w[1].b)));
            for c in &found {
                prop_assert!(c.a < c.b && c.b < plates.len());
                prop_assert!(c.area > tol().area && c.zone.len() >= 3);
                prop_assert!((c.normal.norm() - 1.0).abs() < 1e-9);
                prop_assert!(c.male().is_none_or(|m| m == c.a || m == c.b));
            }
            if let Some((m, rest)) = refs.split_first() {
                let _ = first_obstruction(&[m], rest, Vector3::new(0.3, -0.2, 1.0), &tol());
            }
        }

        /// The broad phase and the per-pair narrow phase, as the incremental
        /// engine calls them, give what `detect` gives.
        #[test]
        fn pair_by_pair_is_detect(plates in prop::collection::vec(plate(), 0..6)) {
            let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
            let whole = detect(&refs, &tol());
            let pairs = candidate_pairs(&refs, &tol());
            let batch: Vec<Contact> =
                contacts_of_pairs(&refs, &pairs, &tol()).into_iter().flatten().collect();
            prop_assert_eq!(&batch, &whole);
            let single: Vec<Contact> = pairs
                .iter()
                .filter_map(|&(i, j)| contact_between(&plates[i], &plates[j], i, j, &tol()))
                .collect();
            prop_assert_eq!(&single, &whole);
            // Found at other indices, a contact is the same but for them.
            for c in &whole {
                let moved = c.clone().reindexed(c.a + 10, c.b + 10);
                prop_assert_eq!(moved.clone().reindexed(c.a, c.b), c.clone());
            }
        }
    }
}
