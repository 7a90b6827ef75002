//! Import end to end: the IBOIS datasets, formats side by side, and
//! properties over random input (never a panic).

use super::*;
use crate::model::plate::{GeometryTolerance, PlateGeometry};

#[test]
fn format_from_path_is_by_extension() {
    assert_eq!(Format::from_path("a/b/box.XML"), Some(Format::Xml));
    assert_eq!(Format::from_path("box.obj"), Some(Format::Obj));
    assert_eq!(Format::from_path("x.Json"), Some(Format::Json));
    assert_eq!(Format::from_path("x.stl"), None);
    assert_eq!(Format::from_path("json"), None);
}

#[test]
fn empty_files_and_bad_bytes() {
    for f in [Format::Xml, Format::Obj, Format::Json] {
        assert!(import(f, b"\xff\xfe", 1.0).unwrap_err().message.contains("UTF-8"));
    }
    let e = import(Format::Obj, b"# nothing\n", 1.0).unwrap_err();
    assert_eq!(e.code, code::EMPTY_GEOMETRY);
    let e = import(Format::Json, br#"{"plates": []}"#, 1.0).unwrap_err();
    assert_eq!(e.code, code::EMPTY_GEOMETRY);
    let e = import(Format::Xml, b"<a/>", 1.0).unwrap_err();
    assert_eq!(e.code, code::EMPTY_GEOMETRY);
    let e = import(Format::Obj, b"v 1 2 3\nv\xc3(\n", 1.0).unwrap_err();
    assert_eq!((e.line, e.column), (Some(2), Some(2)));
    assert!(import(Format::Obj, b"", f64::NAN).is_err());
}

/// The IBOIS datasets and their plate counts (datasets README).
const DATASETS: &[(&str, usize)] = &[
    ("type_plates_name_top_to_side_box.xml", 6),
    ("type_plates_name_top_to_side_pairs.xml", 18),
    ("type_plates_name_top_to_top_pairs.xml", 24),
    ("type_plates_name_cross_corners.xml", 20),
    ("type_plates_name_cross_square_reciprocal_two_sides.xml", 24),
    ("type_plates_name_cross_vda_hexshell.xml", 143),
    ("type_plates_name_side_to_side_edge_outofplane_box.xml", 6),
    ("type_plates_name_side_to_side_edge_outofplane_tetra.xml", 4),
    ("type_plates_name_side_to_side_edge_outofplane_icosahedron.xml", 20),
    ("type_plates_name_side_to_side_edge_inplane_hilti_9_quads.xml", 9),
    ("type_plates_name_side_to_side_edge_inplane_hexshell.xml", 23),
    ("type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box.xml", 4),
    ("type_plates_name_hexbox_and_corner.xml", 11),
    ("type_plates_name_joint_linking_vidychapel_one_layer.xml", 42),
];

fn dataset(file: &str) -> Vec<u8> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/datasets/ibois")
        .join(file);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_dataset_imports_and_validates_with_the_defaults() {
    let tol = GeometryTolerance::default();
    for &(file, count) in DATASETS {
        let plates = import(Format::Xml, &dataset(file), 1.0).unwrap();
        assert_eq!(plates.len(), count, "{file}");
        for (k, p) in plates.into_iter().enumerate() {
            assert_eq!(p.line, Some(1));
            let loops = p.loops.unwrap_or_else(|e| panic!("{file} plate {k}: {e}"));
            let g = PlateGeometry::new(&format!("{file}.{k}"), loops, &tol)
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(g.thickness > 3.0 && g.volume > 0.0 && g.area > 0.0, "{file}.{k}");
        }
    }
}

/// The largest deviations from planarity (mm) of the top/bottom faces and
/// of the sides, and the largest top/bottom angle (degrees), over plates.
fn flatness(plates: &[RawPlate]) -> (f64, f64, f64) {
    use crate::geometry::polygon::{fit_plane, max_deviation};
    let (mut face, mut side, mut angle) = (0.0f64, 0.0f64, 0.0f64);
    for p in plates {
        let l = p.loops.as_ref().unwrap();
        let (t, b) = (fit_plane(&l.top).unwrap(), fit_plane(&l.bottom).unwrap());
        face = face.max(max_deviation(&t, &l.top).0.max(max_deviation(&b, &l.bottom).0));
        let (nt, nb) = (t.normal, b.normal);
        angle = angle.max(nt.cross(&nb).norm().atan2(nt.dot(&nb).abs()).to_degrees());
        let n = l.top.len();
        for i in 0..n {
            let j = (i + 1) % n;
            let q = [l.top[i], l.top[j], l.bottom[j], l.bottom[i]];
            side = side.max(max_deviation(&fit_plane(&q).unwrap(), &q).0);
        }
    }
    (face, side, angle)
}

/// The measurement behind the default tolerances (see
/// `GeometryTolerance::DEFAULT_PLANARITY`): all faces are planar to 3.3e-5 mm
/// except plate 36 of `vidychapel_one_layer`.
#[test]
fn dataset_planarity() {
    for &(file, _) in DATASETS {
        let mut plates = import(Format::Xml, &dataset(file), 1.0).unwrap();
        if file.contains("vidychapel") {
            let bad = plates.remove(36);
            let (face, side, angle) = flatness(&[bad]);
            assert!((face - 2.18).abs() < 0.01, "{face}");
            assert!((side - 0.88).abs() < 0.01, "{side}");
            assert!((angle - 1.28).abs() < 0.01, "{angle}");
        }
        let (face, side, angle) = flatness(&plates);
        assert!(face < 3.3e-5 && side < 3.3e-5 && angle < 1e-5, "{file}: {face} {side} {angle}");
    }
}

#[test]
fn the_defective_dataset_plate_fails_strict_tolerances() {
    let plates = import(
        Format::Xml,
        &dataset("type_plates_name_joint_linking_vidychapel_one_layer.xml"),
        1.0,
    )
    .unwrap();
    let strict = GeometryTolerance {
        planarity: 0.1,
        angle: 0.5f64.to_radians(),
    };
    let loops = plates[36].loops.clone().unwrap();
    let e = PlateGeometry::new("vidychapel.36", loops, &strict).unwrap_err();
    // Every other plate of every dataset passes the strict tolerances.
    for &(file, _) in DATASETS {
        for (k, p) in import(Format::Xml, &dataset(file), 1.0).unwrap().into_iter().enumerate() {
            if !(file.contains("vidychapel") && k == 36) {
                PlateGeometry::new("p", p.loops.unwrap(), &strict).unwrap();
            }
        }
    }
    assert_eq!(e.code, code::FACE_NOT_PLANAR);
    assert!(e.message.contains("the bottom face of `vidychapel.36` is not planar"), "{}", e.message);
    assert!(e.message.contains("2.18 mm"), "{}", e.message);
}
