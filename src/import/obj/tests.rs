use super::*;
use crate::model::plate::{Loops, PlateError, PlateGeometry};

/// OBJ text from vertices and 0-based faces, optionally triangulated.
fn obj(name: &str, v: &[[f64; 3]], faces: &[Vec<usize>], triangulate: bool) -> String {
    let mut s = format!("o {name}\n");
    for p in v {
        s.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
    }
    for f in faces {
        let polys: Vec<Vec<usize>> = if triangulate {
            (1..f.len() - 1)
                .map(|i| vec![f[0], f[i], f[i + 1]])
                .collect()
        } else {
            vec![f.clone()]
        };
        for p in polys {
            let idx: Vec<String> = p.iter().map(|i| format!("{}", i + 1)).collect();
            s.push_str(&format!("f {}\n", idx.join(" ")));
        }
    }
    s
}

/// A box: bottom 0..4 (counter-clockwise about +z), top 4..8, outward faces.
fn box_mesh(x: f64, y: f64, z: f64) -> (Vec<[f64; 3]>, Vec<Vec<usize>>) {
    let mut v = Vec::new();
    for h in [0.0, z] {
        v.extend([[0.0, 0.0, h], [x, 0.0, h], [x, y, h], [0.0, y, h]]);
    }
    let mut f = vec![vec![0, 3, 2, 1], vec![4, 5, 6, 7]];
    for i in 0..4 {
        let j = (i + 1) % 4;
        f.push(vec![i, j, j + 4, i + 4]);
    }
    (v, f)
}

fn one(text: &str) -> Result<Loops, PlateError> {
    let mut plates = read(text, 1.0, &GeometryTolerance::default()).unwrap();
    assert_eq!(plates.len(), 1);
    plates.remove(0).loops
}

fn valid(text: &str) -> PlateGeometry {
    PlateGeometry::new("t", one(text).unwrap(), &GeometryTolerance::default()).unwrap()
}

#[test]
fn ngon_box() {
    let (v, f) = box_mesh(100.0, 50.0, 20.0);
    let text = obj("lid", &v, &f, false);
    let plates = read(&text, 1.0, &GeometryTolerance::default()).unwrap();
    assert_eq!(plates[0].id.as_deref(), Some("lid"));
    assert_eq!(plates[0].line, Some(1));
    let loops = plates[0].loops.as_ref().unwrap();
    assert_eq!(loops.top.len(), 4);
    assert!(loops.top.iter().all(|p| p.z == 20.0));
    assert!(loops.bottom.iter().all(|p| p.z == 0.0));
    for (t, b) in loops.top.iter().zip(&loops.bottom) {
        assert_eq!((t.x, t.y), (b.x, b.y));
    }
    let g = valid(&text);
    assert!((g.thickness - 20.0).abs() < 1e-9 && (g.area - 5000.0).abs() < 1e-9);
}

#[test]
fn triangulated_box_is_merged_back() {
    let (v, f) = box_mesh(100.0, 50.0, 20.0);
    let g = valid(&obj("b", &v, &f, true));
    assert_eq!(g.top.len(), 4);
    assert!((g.volume - 100_000.0).abs() < 1e-6);
}

#[test]
fn unwelded_faces_with_slashes_and_negative_indices() {
    // Every face written with its own copies of its vertices, `v/vt/vn`.
    let (v, f) = box_mesh(10.0, 10.0, 2.0);
    let mut s = String::from("# exported\ng slab\nvt 0 0\nvn 0 0 1\n");
    for face in &f {
        for &i in face {
            s.push_str(&format!("v {} {} {}\n", v[i][0], v[i][1], v[i][2]));
        }
        let refs: Vec<String> = (0..face.len())
            .map(|k| format!("{}/1/1", k as i64 - face.len() as i64))
            .collect();
        s.push_str(&format!("f {}\n", refs.join(" ")));
    }
    let g = valid(&s);
    assert!((g.thickness - 2.0).abs() < 1e-9);
}

#[test]
fn through_hole() {
    let mut v = Vec::new();
    let ring = |v: &mut Vec<[f64; 3]>, a: f64, b: f64, z: f64| {
        v.extend([[a, a, z], [b, a, z], [b, b, z], [a, b, z]]);
    };
    // 0..4 outer bottom, 4..8 outer top, 8..12 hole bottom, 12..16 hole top.
    ring(&mut v, 0.0, 100.0, 0.0);
    ring(&mut v, 0.0, 100.0, 10.0);
    ring(&mut v, 40.0, 60.0, 0.0);
    ring(&mut v, 40.0, 60.0, 10.0);
    let mut f = Vec::new();
    for i in 0..4 {
        let j = (i + 1) % 4;
        f.push(vec![4 + i, 4 + j, 12 + j, 12 + i]); // top ring
        f.push(vec![8 + i, 8 + j, j, i]); // bottom ring
        f.push(vec![i, j, 4 + j, 4 + i]); // outer side
        f.push(vec![8 + j, 8 + i, 12 + i, 12 + j]); // hole side
    }
    for triangulate in [false, true] {
        let g = valid(&obj("ring", &v, &f, triangulate));
        assert_eq!(g.holes.len(), 1);
        assert!((g.area - 9600.0).abs() < 1e-9, "{}", g.area);
        assert!((g.volume - 96_000.0).abs() < 1e-6);
    }
}

#[test]
fn two_objects_share_the_vertex_list() {
    let (v, f) = box_mesh(10.0, 10.0, 2.0);
    let mut s = obj("a", &v, &f, false);
    s.push_str("o b\n");
    for p in &v {
        s.push_str(&format!("v {} {} {}\n", p[0] + 50.0, p[1], p[2]));
    }
    for face in &f {
        let refs: Vec<String> = face.iter().map(|&i| format!("{}", i as i64 - 8)).collect();
        s.push_str(&format!("f {}\n", refs.join(" ")));
    }
    let plates = read(&s, 1000.0, &GeometryTolerance::default()).unwrap();
    assert_eq!(plates.len(), 2);
    assert_eq!(plates[1].id.as_deref(), Some("b"));
    assert_eq!(plates[1].line, Some(16));
    let b = plates[1].loops.as_ref().unwrap();
    assert!(b.bottom.iter().all(|p| p.x >= 50_000.0));
}

#[test]
fn the_top_faces_up_then_along_y_then_x() {
    // A vertical plate, thin along x: its top is the +x face.
    let (v, f) = box_mesh(2.0, 10.0, 10.0);
    let loops = one(&obj("wall", &v, &f, false)).unwrap();
    assert!(loops.top.iter().all(|p| p.x == 2.0));
    assert!(loops.bottom.iter().all(|p| p.x == 0.0));
}

#[test]
fn open_flipped_and_split_solids_are_not_closed() {
    let (v, mut f) = box_mesh(10.0, 10.0, 2.0);
    let e = one(&obj("o", &v, &f[1..], false)).unwrap_err();
    assert_eq!(e.code, code::NOT_CLOSED);
    assert!(e.message.contains("borders only one face"), "{}", e.message);
    f[2].reverse();
    let e = one(&obj("o", &v, &f, false)).unwrap_err();
    assert_eq!(e.code, code::NOT_CLOSED);
    assert!(e.message.contains("consistently oriented"), "{}", e.message);
    f[2].reverse();
    let mut two = f.clone();
    two.extend(f.iter().map(|face| face.iter().map(|i| i + 8).collect()));
    let mut v2 = v.clone();
    v2.extend(v.iter().map(|p| [p[0] + 20.0, p[1], p[2]]));
    let e = one(&obj("o", &v2, &two, false)).unwrap_err();
    assert!(e.message.contains("more than one solid"), "{}", e.message);
}

#[test]
fn a_wedge_has_no_parallel_largest_faces() {
    // A triangular prism lying on a rectangle: top and bottom are the
    // triangles, which are smaller than the rectangles.
    let v = [
        [0.0, 0.0, 0.0],
        [10.0, 0.0, 0.0],
        [0.0, 0.0, 10.0],
        [0.0, 100.0, 0.0],
        [10.0, 100.0, 0.0],
        [0.0, 100.0, 10.0],
    ];
    let f = vec![
        vec![0, 2, 1],
        vec![3, 4, 5],
        vec![0, 1, 4, 3],
        vec![1, 2, 5, 4],
        vec![2, 0, 3, 5],
    ];
    let e = one(&obj("w", &v, &f, false)).unwrap_err();
    assert_eq!(e.code, code::FACES_NOT_PARALLEL, "{}", e.message);
    assert!(
        e.message.contains("no parallel face opposite it"),
        "{}",
        e.message
    );
    assert!(
        e.message.contains("1414 mm²") && e.message.contains("1000 mm²"),
        "{}",
        e.message
    );
}

#[test]
fn a_split_side_edge_is_a_correspondence_error() {
    // The edge from top vertex 4 down to bottom vertex 0 has a vertex in its
    // middle (8), shared by the two side faces around it.
    let (mut v, mut f) = box_mesh(10.0, 10.0, 2.0);
    v.push([0.0, 0.0, 1.0]);
    f[2] = vec![0, 1, 5, 4, 8];
    f[5] = vec![3, 0, 8, 4, 7];
    let e = one(&obj("s", &v, &f, false)).unwrap_err();
    assert_eq!(e.code, code::VERTEX_CORRESPONDENCE, "{}", e.message);
    assert!(e.message.contains("vertex 9"), "{}", e.message);
}

#[test]
fn malformed_obj_lines_have_positions() {
    let tol = GeometryTolerance::default();
    let e = read("v 0 0 0\nv 1 0 x\n", 1.0, &tol).unwrap_err();
    assert_eq!((e.line, e.column), (Some(2), Some(7)));
    assert!(e.message.contains("`x` is not a finite number"));
    let e = read("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n", 1.0, &tol).unwrap_err();
    assert_eq!((e.line, e.column), (Some(4), Some(7)));
    let e = read("v 0 0 0\nf 1 1\n", 1.0, &tol).unwrap_err();
    assert!(e.message.contains("at least three"));
    let e = read("v 0 0\n", 1.0, &tol).unwrap_err();
    assert!(e.message.contains("three coordinates"));
    assert!(read("v 0 0 0\nf 0 1 1\n", 1.0, &tol).is_err());
    // Continuations and comments.
    let (v, f) = box_mesh(10.0, 10.0, 2.0);
    let text = obj("c", &v, &f, false).replace("f 5 6 7 8", "f 5 6 \\\n 7 8 # top");
    assert!(one(&text).is_ok());
}

#[test]
fn names_come_from_the_last_o_or_g_before_the_faces() {
    let (v, f) = box_mesh(10.0, 10.0, 2.0);
    let text = obj("Cube", &v, &f, false).replace("o Cube\n", "o Cube\ng Cube mat\n");
    let plates = read(&text, 1.0, &GeometryTolerance::default()).unwrap();
    assert_eq!(plates.len(), 1);
    assert_eq!(plates[0].id.as_deref(), Some("Cube mat"));
    assert_eq!(plates[0].line, Some(2));
    let text = obj("x", &v, &f, false).replace("o x\n", "");
    let plates = read(&text, 1.0, &GeometryTolerance::default()).unwrap();
    assert_eq!((plates[0].id.clone(), plates[0].line), (None, Some(9)));
    assert!(plates[0].loops.is_ok());
}
