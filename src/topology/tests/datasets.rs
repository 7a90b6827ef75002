//! Contacts of the IBOIS datasets (`tests/data/ibois`, from the `compas_wood` repository, MIT: see its README and LICENSE), pair counts
//! and type histograms as a snapshot, printed beside the wood library's
//! figures (the datasets' README). docs/topology.md explains every
//! difference.

use std::collections::BTreeMap;
use std::fmt::Write;

use crate::import::{Format, import};
use crate::model::ContactType;
use crate::model::Tolerance;
use crate::model::plate::{GeometryTolerance, PlateGeometry};
use crate::topology::{Contact, detect};

/// File, plates, wood's pairs, wood's types (README table).
const WOOD: &[(&str, usize, usize, &str)] = &[
    ("type_plates_name_top_to_side_box.xml", 6, 12, "20: 12"),
    ("type_plates_name_top_to_side_pairs.xml", 18, 9, "20: 9"),
    ("type_plates_name_top_to_top_pairs.xml", 24, 12, "40: 12"),
    ("type_plates_name_cross_corners.xml", 20, 11, "30: 11"),
    (
        "type_plates_name_cross_square_reciprocal_two_sides.xml",
        24,
        38,
        "30: 38",
    ),
    (
        "type_plates_name_cross_vda_hexshell.xml",
        143,
        303,
        "12: 101, 30: 202",
    ),
    (
        "type_plates_name_side_to_side_edge_outofplane_box.xml",
        6,
        12,
        "11: 12",
    ),
    (
        "type_plates_name_side_to_side_edge_outofplane_tetra.xml",
        4,
        6,
        "11: 6",
    ),
    (
        "type_plates_name_side_to_side_edge_outofplane_icosahedron.xml",
        20,
        30,
        "11: 30",
    ),
    (
        "type_plates_name_side_to_side_edge_inplane_hilti_9_quads.xml",
        9,
        12,
        "12: 12",
    ),
    (
        "type_plates_name_side_to_side_edge_inplane_hexshell.xml",
        23,
        50,
        "12: 50",
    ),
    (
        "type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box.xml",
        4,
        5,
        "11: 1, 20: 4",
    ),
    (
        "type_plates_name_hexbox_and_corner.xml",
        11,
        21,
        "11: 5, 12: 2, 20: 14",
    ),
    (
        "type_plates_name_joint_linking_vidychapel_one_layer.xml",
        42,
        66,
        "11: 66",
    ),
];

/// The plates of a dataset, validated with the default tolerances, except
/// `vidychapel`, whose plate 36 is warped by 2.18 mm (a real defect the
/// defaults report): it is read with `planarity: 2.5mm, angle: 1.5deg`.
pub(crate) fn plates(file: &str) -> Vec<PlateGeometry> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ibois")
        .join(file);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let tol = if file.contains("vidychapel") {
        GeometryTolerance {
            planarity: 2.5,
            angle: 1.5f64.to_radians(),
        }
    } else {
        GeometryTolerance::default()
    };
    import(Format::Xml, &bytes, 1.0)
        .unwrap()
        .into_iter()
        .enumerate()
        .map(|(k, p)| PlateGeometry::new(&format!("{file}.{k}"), p.loops.unwrap(), &tol).unwrap())
        .collect()
}

pub(crate) fn contacts(plates: &[PlateGeometry]) -> Vec<Contact> {
    let refs: Vec<Option<&PlateGeometry>> = plates.iter().map(Some).collect();
    detect(&refs, &Tolerance::default())
}

/// Our types in wood's codes, to compare like with like: side_to_side in
/// plane 12, out of plane 11; side_to_face and edgewise 20; intersecting 30;
/// face_to_face 40.
fn wood_code(c: &Contact) -> u32 {
    match c.kind {
        ContactType::SideToSide if c.in_plane() == Some(true) => 12,
        ContactType::SideToSide => 11,
        ContactType::SideToFace | ContactType::Edgewise => 20,
        ContactType::Intersecting => 30,
        ContactType::FaceToFace => 40,
    }
}

fn histogram<K: Ord + std::fmt::Display>(keys: impl Iterator<Item = K>) -> String {
    let mut h: BTreeMap<K, usize> = BTreeMap::new();
    for k in keys {
        *h.entry(k).or_default() += 1;
    }
    h.iter()
        .map(|(k, n)| format!("{k}: {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn dataset_contacts_against_wood() {
    let mut snapshot = String::new();
    println!(
        "{:<62} {:>6} {:>5} {:>5}  {:<24} {:<24} ours by type",
        "file", "plates", "wood", "ours", "wood types", "ours (wood codes)"
    );
    for &(file, count, wood_pairs, wood_types) in WOOD {
        let plates = plates(file);
        assert_eq!(plates.len(), count, "{file}");
        let found = contacts(&plates);
        assert!(
            found
                .windows(2)
                .all(|w| (w[0].a, w[0].b) < (w[1].a, w[1].b))
        );
        // The type's data and the type agree, and a male plate is one of
        // the pair.
        for c in &found {
            assert_eq!(c.kind, c.geometry.kind(), "{file}: {c:?}");
            assert!(c.male().is_none_or(|m| m == c.a || m == c.b), "{file}");
        }
        let codes = histogram(found.iter().map(wood_code));
        let kinds = histogram(found.iter().map(|c| c.kind.as_str()));
        println!(
            "{file:<62} {count:>6} {wood_pairs:>5} {:>5}  {wood_types:<24} {codes:<24} {kinds}",
            found.len()
        );
        writeln!(
            snapshot,
            "{file}: {} pairs; {kinds}; in wood codes {codes}",
            found.len()
        )
        .unwrap();
    }
    insta::assert_snapshot!(snapshot);
}

/// Our pairs, one JSON line per dataset, for the pair-by-pair comparison
/// with wood's output in docs/topology.md. `cargo test --lib
/// dump_dataset_pairs -- --ignored --nocapture`.
#[test]
#[ignore]
fn dump_dataset_pairs() {
    for &(file, ..) in WOOD {
        let found = contacts(&plates(file));
        let pairs: Vec<String> = found
            .iter()
            .map(|c| {
                format!(
                    "[{},{},{},\"{}\",{:.1}]",
                    c.a,
                    c.b,
                    wood_code(c),
                    c.kind.as_str(),
                    c.area
                )
            })
            .collect();
        println!(
            "PAIRS {{\"file\":\"{file}\",\"pairs\":[{}]}}",
            pairs.join(",")
        );
    }
}

/// The example box (`examples/box/box.xml`): a floor and four walls standing
/// on its edges, the end walls between the side walls. Every corner is a box
/// corner: eight `edgewise` contacts, none in the IBOIS files.
#[test]
fn the_example_box_has_edgewise_corners() {
    let bytes = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/box/box.xml"),
    )
    .unwrap();
    let tol = GeometryTolerance::default();
    let plates: Vec<PlateGeometry> = import(Format::Xml, &bytes, 1.0)
        .unwrap()
        .into_iter()
        .map(|p| PlateGeometry::new("box", p.loops.unwrap(), &tol).unwrap())
        .collect();
    let found = contacts(&plates);
    let summary: Vec<(usize, usize, &str, Option<usize>)> = found
        .iter()
        .map(|c| (c.a, c.b, c.kind.as_str(), c.male()))
        .collect();
    assert_eq!(
        summary,
        vec![
            (0, 1, "edgewise", Some(1)),
            (0, 2, "edgewise", Some(2)),
            (0, 3, "edgewise", Some(3)),
            (0, 4, "edgewise", Some(4)),
            (1, 2, "edgewise", Some(2)),
            (1, 4, "edgewise", Some(4)),
            (2, 3, "edgewise", Some(2)),
            (3, 4, "edgewise", Some(4)),
        ],
        "{found:#?}"
    );
    for c in &found {
        let (edge, inward) = (c.edge().unwrap(), c.inward().unwrap());
        assert!(edge.dot(&inward).abs() < 1e-9 && (inward.norm() - 1.0).abs() < 1e-9);
    }
}
