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
        assert!(
            import(f, b"\xff\xfe", 1.0)
                .unwrap_err()
                .message
                .contains("UTF-8")
        );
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
    (
        "type_plates_name_side_to_side_edge_outofplane_icosahedron.xml",
        20,
    ),
    (
        "type_plates_name_side_to_side_edge_inplane_hilti_9_quads.xml",
        9,
    ),
    (
        "type_plates_name_side_to_side_edge_inplane_hexshell.xml",
        23,
    ),
    (
        "type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box.xml",
        4,
    ),
    ("type_plates_name_hexbox_and_corner.xml", 11),
    (
        "type_plates_name_joint_linking_vidychapel_one_layer.xml",
        42,
    ),
];

fn dataset(file: &str) -> Vec<u8> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ibois")
        .join(file);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The defaults, except for the Vidy chapel, whose plate 36 is warped by
/// 2.18 mm (a real defect that the defaults report, see
/// `vidychapel_plate_36_is_reported`): it is read with the looser
/// tolerances a user would write for it.
fn tolerance_for(file: &str) -> GeometryTolerance {
    if file.contains("vidychapel") {
        GeometryTolerance {
            planarity: 2.5,
            angle: 1.5f64.to_radians(),
        }
    } else {
        GeometryTolerance::default()
    }
}

#[test]
fn every_dataset_imports_and_validates_with_the_defaults() {
    for &(file, count) in DATASETS {
        let tol = tolerance_for(file);
        let plates = import(Format::Xml, &dataset(file), 1.0).unwrap();
        assert_eq!(plates.len(), count, "{file}");
        for (k, p) in plates.into_iter().enumerate() {
            assert_eq!(p.line, Some(1));
            let loops = p.loops.unwrap_or_else(|e| panic!("{file} plate {k}: {e}"));
            let g = PlateGeometry::new(&format!("{file}.{k}"), loops, &tol)
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(
                g.thickness > 3.0 && g.volume > 0.0 && g.area > 0.0,
                "{file}.{k}"
            );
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
        face = face.max(
            max_deviation(&t, &l.top)
                .0
                .max(max_deviation(&b, &l.bottom).0),
        );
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
        assert!(
            face < 3.3e-5 && side < 3.3e-5 && angle < 1e-5,
            "{file}: {face} {side} {angle}"
        );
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
        for (k, p) in import(Format::Xml, &dataset(file), 1.0)
            .unwrap()
            .into_iter()
            .enumerate()
        {
            if !(file.contains("vidychapel") && k == 36) {
                PlateGeometry::new("p", p.loops.unwrap(), &strict).unwrap();
            }
        }
    }
    assert_eq!(e.code, code::FACE_NOT_PLANAR);
    assert!(
        e.message
            .contains("the bottom face of `vidychapel.36` is not planar"),
        "{}",
        e.message
    );
    assert!(e.message.contains("2.18 mm"), "{}", e.message);
}

/// A plate as OBJ text: n-gon top and bottom (outlines may be non-convex),
/// sides as quads or split into two triangles each.
fn plate_obj(
    name: &str,
    top: &[crate::geometry::Point3],
    bottom: &[crate::geometry::Point3],
    triangles: bool,
) -> String {
    let n = top.len();
    let mut s = format!("o {name}\n");
    for p in bottom.iter().chain(top) {
        s.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    // Negative indices: relative to the vertices just written.
    let b = |i: usize| format!("{}", i as i64 - 2 * n as i64);
    let t = |i: usize| format!("{}", (n + i) as i64 - 2 * n as i64);
    let top_face: Vec<String> = (0..n).map(t).collect();
    let bottom_face: Vec<String> = (0..n).rev().map(b).collect();
    s.push_str(&format!(
        "f {}\nf {}\n",
        top_face.join(" "),
        bottom_face.join(" ")
    ));
    for i in 0..n {
        let j = (i + 1) % n;
        if triangles {
            s.push_str(&format!(
                "f {} {} {}\nf {} {} {}\n",
                b(i),
                b(j),
                t(j),
                b(i),
                t(j),
                t(i)
            ));
        } else {
            s.push_str(&format!("f {} {} {} {}\n", b(i), b(j), t(j), t(i)));
        }
    }
    s
}

/// Every dataset plate written as OBJ and read back has the same volume.
/// With triangulated sides, plate 36 of `vidychapel` cannot come back: its
/// bottom vertex 4 lies exactly in the top's plane (4 mm off its own), so
/// the side triangle through it is coplanar with the top and merged into
/// it, and the OBJ reader rightly reports a vertex on both faces.
#[test]
fn every_dataset_plate_survives_a_trip_through_obj() {
    for triangles in [false, true] {
        for &(file, _) in DATASETS {
            let tol = tolerance_for(file);
            let plates = import(Format::Xml, &dataset(file), 1.0).unwrap();
            let mut text = String::new();
            let mut expected = Vec::new();
            for (k, p) in plates.into_iter().enumerate() {
                if triangles && file.contains("vidychapel") && k == 36 {
                    continue;
                }
                // Oriented canonically, so that the OBJ faces point outwards.
                let g = PlateGeometry::new("x", p.loops.unwrap(), &tol).unwrap();
                text.push_str(&plate_obj(&format!("p{k}"), &g.top, &g.bottom, triangles));
                expected.push((k, g.volume));
            }
            if triangles && file.contains("vidychapel") {
                let p36 = PlateGeometry::new("x", plates36(file), &tol).unwrap();
                let obj = plate_obj("p36", &p36.top, &p36.bottom, true);
                let e = import_with_tolerance(Format::Obj, obj.as_bytes(), 1.0, &tol).unwrap()[0]
                    .loops
                    .clone();
                let e = e.unwrap_err();
                assert_eq!(e.code, code::DEGENERATE_PLATE, "{e}");
                assert!(
                    e.message.contains("on both the top and the bottom face"),
                    "{e}"
                );
            }
            let back = import_with_tolerance(Format::Obj, text.as_bytes(), 1.0, &tol).unwrap();
            assert_eq!(back.len(), expected.len());
            for (p, (k, v)) in back.into_iter().zip(expected) {
                assert_eq!(p.id, Some(format!("p{k}")));
                let l = p.loops.unwrap_or_else(|e| panic!("{file} plate {k}: {e}"));
                let g = PlateGeometry::new("x", l, &tol)
                    .unwrap_or_else(|e| panic!("{file} plate {k}: {e}"));
                assert!(
                    (g.volume - v).abs() <= 1e-6 * v,
                    "{file} plate {k}: {} vs {v}",
                    g.volume
                );
            }
        }
    }
}

fn plates36(file: &str) -> crate::model::plate::Loops {
    import(Format::Xml, &dataset(file), 1.0).unwrap()[36]
        .loops
        .clone()
        .unwrap()
}

#[test]
fn json_plate_with_holes_validates() {
    let text = br#"{"plates": [{"name": "slab",
      "bottom": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]],
      "top": [[0,0,0.02],[1,0,0.02],[1,1,0.02],[0,1,0.02]],
      "holes": [{"bottom": [[0.2,0.2,0],[0.4,0.2,0],[0.4,0.4,0],[0.2,0.4,0]],
                 "top": [[0.2,0.2,0.02],[0.4,0.2,0.02],[0.4,0.4,0.02],[0.2,0.4,0.02]]},
                {"bottom": [[0.6,0.6,0],[0.8,0.6,0],[0.7,0.8,0]],
                 "top": [[0.6,0.6,0.02],[0.8,0.6,0.02],[0.7,0.8,0.02]]}]}]}"#;
    let plates = import(Format::Json, text, 1000.0).unwrap();
    let g = PlateGeometry::new(
        "slab",
        plates[0].loops.clone().unwrap(),
        &GeometryTolerance::default(),
    )
    .unwrap();
    assert_eq!(g.holes.len(), 2);
    assert!((g.thickness - 20.0).abs() < 1e-9);
    assert!(
        (g.area - (1e6 - 40_000.0 - 20_000.0)).abs() < 1e-6,
        "{}",
        g.area
    );
}

#[test]
fn truncated_xml_points_at_its_end() {
    let bytes = dataset("type_plates_name_top_to_side_box.xml");
    let cut = &bytes[..bytes.len() - 100];
    let e = import(Format::Xml, cut, 1.0).unwrap_err();
    assert_eq!(e.code, code::GEOMETRY_MALFORMED);
    assert_eq!(e.line, Some(1));
    assert!(e.column.unwrap() > 5000, "{e}");
}

#[test]
fn size_limits_are_errors() {
    let point = "<point><x>0</x><y>0</y><z>0</z></point>";
    let big = format!(
        "<a><Polyline>{}</Polyline><Polyline/></a>",
        point.repeat(limits::MAX_LOOP_VERTICES + 2)
    );
    let e = import(Format::Xml, big.as_bytes(), 1.0).unwrap_err();
    assert_eq!(e.code, code::LIMIT_EXCEEDED);
    assert!(
        e.message.contains("polyline 0 has more than 100000 points"),
        "{e}"
    );
    let holes = vec![r#"{"top": [], "bottom": []}"#; limits::MAX_HOLES + 1].join(",");
    let json = format!(r#"{{"plates": [{{"top": [], "bottom": [], "holes": [{holes}]}}]}}"#);
    let e = import(Format::Json, json.as_bytes(), 1.0).unwrap_err();
    assert_eq!(e.code, code::LIMIT_EXCEEDED);
    assert_eq!(e.line, Some(1));
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    const OBJ_BOX: &str = "o a\nv 0 0 0\nv 10 0 0\nv 10 5 0\nv 0 5 0\nv 0 0 2\nv 10 0 2\nv 10 5 2\nv 0 5 2\n\
        f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n\
        g b\nf -8/1/1 -5/2/2 -6/3/3\nf -8 -6 -7\nf -4 -3 -2\nf -4 -2 -1\nf -8 -7 -3\nf -8 -3 -4\n\
        f -7 -6 -2\nf -7 -2 -3\nf -6 -5 -1\nf -6 -1 -2\nf -5 -8 -4\nf -5 -4 -1\n";
    const JSON: &str = r#"{"plates": [{"name": "p", "bottom": [[0,0,0],[9,0,0],[9,9,0],[0,9,0]],
        "top": [[0,0,1],[9,0,1],[9,9,1],[0,9,1]],
        "holes": [{"bottom": [[2,2,0],[4,2,0],[4,4,0]], "top": [[2,2,1],[4,2,1],[4,4,1]]}]}]}"#;

    fn format(k: usize) -> Format {
        [Format::Xml, Format::Obj, Format::Json][k % 3]
    }

    /// Imports and validates whatever comes out; only a panic fails.
    fn run(f: Format, bytes: &[u8]) {
        if let Ok(plates) = import(f, bytes, 1.0) {
            for p in plates {
                if let Ok(l) = p.loops {
                    let _ = PlateGeometry::new("p", l, &GeometryTolerance::default());
                }
            }
        }
    }

    proptest! {
        #![proptest_config(crate::proptest_support::config(200))]

        #[test]
        fn on_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400), k in 0usize..3) {
            run(format(k), &bytes);
        }

        #[test]
        fn on_mutated_files(
            k in 0usize..3,
            edits in proptest::collection::vec(
                (any::<usize>(), proptest::sample::select(b"0123456789-.e /<>[],\"\n#fvog\\x".to_vec())),
                1..6,
            ),
            cut in any::<usize>(),
            truncate in any::<bool>(),
        ) {
            let source = match format(k) {
                Format::Xml => dataset("type_plates_name_top_to_side_box.xml"),
                Format::Obj => OBJ_BOX.as_bytes().to_vec(),
                Format::Json => JSON.as_bytes().to_vec(),
            };
            let mut bytes = source;
            for (at, b) in edits {
                let i = at % bytes.len();
                bytes[i] = b;
            }
            if truncate {
                bytes.truncate(cut % (bytes.len() + 1));
            }
            run(format(k), &bytes);
        }
    }

    #[test]
    fn the_samples_are_valid() {
        for (f, bytes) in [
            (Format::Obj, OBJ_BOX.as_bytes()),
            (Format::Json, JSON.as_bytes()),
        ] {
            for p in import(f, bytes, 1.0).unwrap() {
                PlateGeometry::new("p", p.loops.unwrap(), &GeometryTolerance::default()).unwrap();
            }
        }
    }
}
