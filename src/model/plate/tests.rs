use super::*;
use crate::diagnostics::code;

fn p(x: f64, y: f64, z: f64) -> Point3 {
    Point3::new(x, y, z)
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64, z: f64) -> Vec<Point3> {
    vec![p(x0, y0, z), p(x1, y0, z), p(x1, y1, z), p(x0, y1, z)]
}

/// Tolerances stricter than the defaults (which are loose enough for a
/// defective dataset plate), so that small defects show.
fn tol() -> GeometryTolerance {
    GeometryTolerance {
        planarity: 0.1,
        angle: 0.5f64.to_radians(),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

fn near(a: &Point3, b: &Point3) -> bool {
    (a - b).norm() < 1e-9
}

#[track_caller]
fn fails(loops: Loops, code: Code, words: &[&str]) -> PlateError {
    let e = PlateGeometry::new("t.0", loops, &tol()).expect_err("the plate should be invalid");
    assert_eq!(e.code, code, "{}", e.message);
    assert!(e.message.contains("`t.0`"), "{}", e.message);
    for w in words {
        assert!(e.message.contains(w), "`{w}` not in: {}", e.message);
    }
    e
}

#[test]
fn extruded_box_has_its_attributes() {
    let loops = extrude(&rect(0.0, 0.0, 100.0, 50.0, 0.0), 20.0, &[]).unwrap();
    let g = PlateGeometry::new("box", loops, &tol()).unwrap();
    assert!((g.normal - Vector3::z()).norm() < 1e-12);
    assert!(close(g.thickness, 20.0));
    assert!(close(g.area, 5000.0));
    assert!(close(g.volume, 100_000.0));
    assert!(near(&g.centroid, &p(50.0, 25.0, 10.0)));
    assert!(near(&g.frame.origin, &p(50.0, 25.0, 0.0)));
    assert!((g.frame.x - Vector3::x()).norm() < 1e-12);
    assert!(near(&g.top_plane.origin, &p(50.0, 25.0, 20.0)));
    assert!((g.bottom_plane.normal + Vector3::z()).norm() < 1e-12);
    assert!(near(&g.top[2], &p(100.0, 50.0, 20.0)));
}

#[test]
fn clockwise_input_is_oriented_canonically() {
    // A clockwise outline seen from +z: its right-hand normal is -z, so the
    // extrusion goes down and the plate's normal is -z.
    let mut outline = rect(0.0, 0.0, 100.0, 50.0, 0.0);
    outline.reverse();
    let g = PlateGeometry::new("cw", extrude(&outline, 20.0, &[]).unwrap(), &tol()).unwrap();
    assert!((g.normal + Vector3::z()).norm() < 1e-12);
    assert!(near(&g.top_plane.origin, &p(50.0, 25.0, -20.0)));
    // A loft listing the same loops clockwise about its normal is reversed.
    let g = PlateGeometry::new(
        "cw",
        loft(
            rect(0.0, 0.0, 100.0, 50.0, 20.0)
                .into_iter()
                .rev()
                .collect(),
            rect(0.0, 0.0, 100.0, 50.0, 0.0).into_iter().rev().collect(),
        ),
        &tol(),
    )
    .unwrap();
    assert!((g.normal - Vector3::z()).norm() < 1e-12);
    let n = crate::geometry::polygon::newell_normal(&g.top);
    assert!(n.dot(&g.normal) > 0.0);
    assert!(near(&g.bottom[0], &p(0.0, 50.0, 0.0)));
    for (t, b) in g.top.iter().zip(&g.bottom) {
        assert!(close(t.x, b.x) && close(t.y, b.y));
    }
}

#[test]
fn loft_with_inclined_sides_is_a_frustum() {
    let top = rect(10.0, 10.0, 90.0, 90.0, 30.0);
    let bottom = rect(0.0, 0.0, 100.0, 100.0, 0.0);
    let g = PlateGeometry::new("f", loft(top, bottom), &tol()).unwrap();
    assert!(close(g.area, 6400.0));
    assert!(close(g.thickness, 30.0));
    // Frustum: h/3 (A1 + A2 + sqrt(A1 A2)).
    let v = 30.0 / 3.0 * (10_000.0 + 6400.0 + 8000.0);
    assert!(close(g.volume, v), "{}", g.volume);
    // Centroid height of a square frustum: h (A1 + 2 sqrt(A1 A2) + 3 A2) / (4 (A1 + sqrt + A2)).
    let zc = 30.0 * (10_000.0 + 2.0 * 8000.0 + 3.0 * 6400.0) / (4.0 * 24_400.0);
    assert!(near(&g.centroid, &p(50.0, 50.0, zc)), "{:?}", g.centroid);
}

#[test]
fn holes_are_subtracted_and_oriented_clockwise() {
    let outline = rect(0.0, 0.0, 100.0, 100.0, 0.0);
    let hole = rect(10.0, 10.0, 30.0, 30.0, 0.0);
    let g = PlateGeometry::new("h", extrude(&outline, 10.0, &[hole]).unwrap(), &tol()).unwrap();
    assert!(close(g.area, 10_000.0 - 400.0));
    assert!(close(g.volume, 96_000.0));
    // Moment: 10000 * 50 - 400 * 20 over 9600.
    let c = (500_000.0 - 8000.0) / 9600.0;
    assert!(near(&g.centroid, &p(c, c, 5.0)), "{:?}", g.centroid);
    assert!(near(&g.frame.origin, &p(c, c, 0.0)));
    let n = crate::geometry::polygon::newell_normal(&g.holes[0].top);
    assert!(n.dot(&g.normal) < 0.0);
}

#[test]
fn extrude_refuses_degenerate_input() {
    let r = rect(0.0, 0.0, 1.0, 1.0, 0.0);
    for t in [0.0, -3.0, f64::NAN] {
        assert_eq!(
            extrude(&r, t, &[]).unwrap_err().code,
            code::DEGENERATE_PLATE
        );
    }
    assert!(extrude(&r[..2], 1.0, &[]).is_err());
    let line = [p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0), p(2.0, 0.0, 0.0)];
    assert!(extrude(&line, 1.0, &[]).is_err());
    let l = loft(r.clone(), r.clone());
    assert_eq!((l.top.len(), l.bottom.len(), l.holes.len()), (4, 4, 0));
}

#[test]
fn warped_top_is_not_planar() {
    let mut top = rect(0.0, 0.0, 100.0, 100.0, 20.0);
    top[2].z += 2.4;
    let e = fails(
        loft(top, rect(0.0, 0.0, 100.0, 100.0, 0.0)),
        code::FACE_NOT_PLANAR,
        &["top face", "not planar", "0.6 mm", "tolerance 0.1 mm"],
    );
    assert!(e.message.contains("vertex"));
}

#[test]
fn twisted_sides_are_not_planar() {
    // The top turned by 1° about the plate's axis: every side warps.
    let (s, c) = 1f64.to_radians().sin_cos();
    let top = rect(-50.0, -50.0, 50.0, 50.0, 20.0)
        .into_iter()
        .map(|q| p(c * q.x - s * q.y, s * q.x + c * q.y, q.z))
        .collect();
    fails(
        loft(top, rect(-50.0, -50.0, 50.0, 50.0, 0.0)),
        code::FACE_NOT_PLANAR,
        &["side 0", "top vertices 0, 1", "not planar"],
    );
}

#[test]
fn tilted_top_is_not_parallel() {
    let mut top = rect(0.0, 0.0, 100.0, 100.0, 20.0);
    top[1].z += 5.0;
    top[2].z += 5.0;
    fails(
        loft(top, rect(0.0, 0.0, 100.0, 100.0, 0.0)),
        code::FACES_NOT_PARALLEL,
        &["not parallel", "2.862°", "tolerance 0.5°"],
    );
}

#[test]
fn a_beam_keeps_the_top_and_bottom_it_was_given() {
    // Sides ten times the top's area: labelled loops say which is the top.
    let loops = extrude(&rect(0.0, 0.0, 10.0, 10.0, 0.0), 100.0, &[]).unwrap();
    let g = PlateGeometry::new("beam", loops, &tol()).unwrap();
    assert!(close(g.thickness, 100.0) && close(g.area, 100.0));
}

#[test]
fn vertex_counts_and_directions_must_match() {
    let mut top = rect(0.0, 0.0, 100.0, 100.0, 20.0);
    top.insert(1, p(50.0, 0.0, 20.0));
    fails(
        loft(top, rect(0.0, 0.0, 100.0, 100.0, 0.0)),
        code::VERTEX_CORRESPONDENCE,
        &["5 top vertices but 4 bottom"],
    );
    let top = rect(0.0, 0.0, 100.0, 100.0, 20.0)
        .into_iter()
        .rev()
        .collect();
    fails(
        loft(top, rect(0.0, 0.0, 100.0, 100.0, 0.0)),
        code::VERTEX_CORRESPONDENCE,
        &["opposite directions"],
    );
}

#[test]
fn degenerate_loops_are_refused() {
    let bottom = rect(0.0, 0.0, 100.0, 100.0, 0.0);
    let two = vec![p(0.0, 0.0, 20.0), p(1.0, 0.0, 20.0)];
    fails(
        loft(two, bottom.clone()),
        code::DEGENERATE_PLATE,
        &["2 vertices"],
    );
    let mut repeated = rect(0.0, 0.0, 100.0, 100.0, 20.0);
    repeated[2] = repeated[1];
    fails(
        loft(repeated, bottom.clone()),
        code::DEGENERATE_PLATE,
        &["vertices 1 and 2", "coincide"],
    );
    let line = vec![
        p(0.0, 0.0, 20.0),
        p(50.0, 0.0, 20.0),
        p(100.0, 0.0, 20.0),
        p(70.0, 0.0, 20.0),
    ];
    fails(
        loft(line, bottom.clone()),
        code::DEGENERATE_PLATE,
        &["of a line"],
    );
    let mut nan = rect(0.0, 0.0, 100.0, 100.0, 20.0);
    nan[3].y = f64::INFINITY;
    fails(
        loft(nan, bottom.clone()),
        code::DEGENERATE_PLATE,
        &["vertex 3", "finite"],
    );
    let flat = rect(0.0, 0.0, 100.0, 100.0, 1e-7);
    fails(
        loft(flat, bottom.clone()),
        code::DEGENERATE_PLATE,
        &["no thickness", "1e-7 mm"],
    );
    // A veneer thinner than the planarity tolerance is a plate.
    let veneer = rect(0.0, 0.0, 100.0, 100.0, 0.05);
    assert!(PlateGeometry::new("v", loft(veneer, bottom), &tol()).is_ok());
}

#[test]
fn a_self_intersecting_outline_is_refused() {
    let z = |z| {
        vec![
            p(0.0, 0.0, z),
            p(100.0, 0.0, z),
            p(100.0, 60.0, z),
            p(30.0, 60.0, z),
            p(30.0, -40.0, z),
            p(0.0, -40.0, z),
        ]
    };
    fails(
        loft(z(10.0), z(0.0)),
        code::DEGENERATE_PLATE,
        &["top outline", "intersects itself", "edges 0 and 3"],
    );
}

#[track_caller]
fn hole_case(holes: Vec<Vec<Point3>>, words: &[&str]) {
    let loops = extrude(&rect(0.0, 0.0, 100.0, 100.0, 0.0), 10.0, &holes).unwrap();
    fails(loops, code::BAD_HOLE, words);
}

#[test]
fn holes_must_lie_strictly_inside_and_apart() {
    hole_case(
        vec![rect(120.0, 10.0, 130.0, 20.0, 0.0)],
        &["hole 0", "outside"],
    );
    hole_case(
        vec![rect(90.0, 10.0, 130.0, 20.0, 0.0)],
        &["hole 0", "crosses or touches the top outline"],
    );
    hole_case(
        vec![rect(0.0, 10.0, 20.0, 20.0, 0.0)],
        &["touches the top outline"],
    );
    hole_case(
        vec![
            rect(10.0, 10.0, 50.0, 50.0, 0.0),
            rect(20.0, 20.0, 30.0, 30.0, 0.0),
        ],
        &["hole 1", "inside hole 0"],
    );
    hole_case(
        vec![
            rect(10.0, 10.0, 50.0, 50.0, 0.0),
            rect(40.0, 40.0, 60.0, 60.0, 0.0),
        ],
        &["holes 0 and 1", "cross or touch"],
    );
    hole_case(
        vec![rect(10.0, 10.0, 50.0, 50.0, 5.0)],
        &["hole 0", "not in the plane of the top face", "5 mm"],
    );
}

#[test]
fn hole_loops_are_checked_like_outlines() {
    let mut l = extrude(
        &rect(0.0, 0.0, 100.0, 100.0, 0.0),
        10.0,
        &[rect(10.0, 10.0, 20.0, 20.0, 0.0)],
    )
    .unwrap();
    l.holes[0].top.pop();
    let e = fails(
        l,
        code::VERTEX_CORRESPONDENCE,
        &["hole 0", "3 top vertices"],
    );
    assert!(e.message.contains("4 bottom"));
    let mut l = extrude(
        &rect(0.0, 0.0, 100.0, 100.0, 0.0),
        10.0,
        &[rect(10.0, 10.0, 20.0, 20.0, 0.0)],
    )
    .unwrap();
    l.holes[0].top[2].x += 3.0;
    l.holes[0].top[2].y += 3.0;
    fails(l, code::FACE_NOT_PLANAR, &["side 1 of hole 0"]);
}

#[test]
fn errors_display_with_their_code() {
    let e = PlateError::new(code::BAD_HOLE, "x");
    assert_eq!(e.to_string(), "P0408: x");
}

/// A 100 × 100 × 20 plate whose top vertex 2 is moved by `dx` along x:
/// its side 1 twists (the top stays planar).
fn twisted(dx: f64) -> Loops {
    let mut top = rect(0.0, 0.0, 100.0, 100.0, 20.0);
    top[2].x += dx;
    loft(top, rect(0.0, 0.0, 100.0, 100.0, 0.0))
}

#[test]
fn the_default_planarity_accepts_sides_twisted_as_real_shells_are() {
    // Top vertex 2 moved by 1 mm along side 1: side 2 twists, its vertices
    // lying 0.25 mm off its fitted plane, as the VDA shell's worst sides.
    let loops = twisted(1.0);
    let e = PlateGeometry::new("t.0", loops.clone(), &tol()).unwrap_err();
    assert!(e.message.contains("0.25 mm off its plane"), "{}", e.message);
    PlateGeometry::new("t.0", loops, &GeometryTolerance::default()).unwrap();
}

#[test]
fn p0403_says_which_planarity_accepts_the_plate() {
    let loops = twisted(2.0);
    let e = PlateGeometry::new("t.0", loops.clone(), &GeometryTolerance::default()).unwrap_err();
    assert_eq!(e.code, code::FACE_NOT_PLANAR);
    assert_eq!(
        e.notes,
        [
            "its faces lie up to 0.499 mm off their planes: `tolerance(planarity: 0.5mm);` accepts it, if a deviation that large is acceptable"
        ]
    );
    let accepting = GeometryTolerance {
        planarity: 0.5,
        ..GeometryTolerance::default()
    };
    PlateGeometry::new("t.0", loops.clone(), &accepting).unwrap();
    let below = GeometryTolerance {
        planarity: 0.49,
        ..GeometryTolerance::default()
    };
    assert!(PlateGeometry::new("t.0", loops, &below).is_err());
}
