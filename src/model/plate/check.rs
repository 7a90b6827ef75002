//! The plate rules of section 3.1, each turned into a measured check with a
//! message that names the plate, the rule and the value.
//!
//! Checks run on the loops as given, so that the indices in messages (vertex
//! 3, side 2, hole 0; all 0-based) are those of the file or the call.

use super::{GeometryTolerance, Loops, PlateError};
use crate::diagnostics::code;
use crate::geometry::intersect::{RingEdge, first_contact};
use crate::geometry::polygon::{collinearity, contains, fit_plane, max_deviation, newell_normal};
use crate::geometry::{Frame, Plane, Point2, Point3, Vector3};
use crate::model::measure::{deg, mm};

/// Two vertices closer than this (mm) are the same vertex, and two edges of
/// a face closer than this touch. Far below any tolerance a user would
/// write, far above f64 noise for models within kilometres of the origin.
pub(super) const COINCIDENT: f64 = 1e-6;

/// Which loop pair: the outline or a hole.
#[derive(Clone, Copy)]
enum Ring {
    Outer,
    Hole(usize),
}

/// Which face a loop belongs to.
#[derive(Clone, Copy, PartialEq)]
enum Face {
    Top,
    Bottom,
}

impl Face {
    fn word(self) -> &'static str {
        match self {
            Face::Top => "top",
            Face::Bottom => "bottom",
        }
    }
}

fn loop_name(ring: Ring, face: Face) -> String {
    match ring {
        Ring::Outer => format!("the {} loop", face.word()),
        Ring::Hole(j) => format!("the {} loop of hole {j}", face.word()),
    }
}

/// `value <= limit`, false for NaN: a measurement that is not a number
/// fails its check rather than passing it.
fn within(value: f64, limit: f64) -> bool {
    value <= limit
}

fn err(c: crate::diagnostics::Code, message: String) -> PlateError {
    PlateError::new(c, message)
}

/// Checks every rule; returns the plate's unit normal from bottom to top.
pub(super) fn validate(
    name: &str,
    loops: &Loops,
    tol: &GeometryTolerance,
) -> Result<Vector3, PlateError> {
    checked(name, loops, tol).map_err(|mut e| {
        if e.code == code::FACE_NOT_PLANAR
            && let Some(d) = planarity_needed(loops)
        {
            // Rounded up to the next 0.01 mm, so that the line written
            // accepts every face of the plate.
            let limit = (d * 100.0).ceil() / 100.0;
            e.notes.push(format!(
                "its faces lie up to {} off their planes: `tolerance(planarity: {}mm);` accepts it, if a deviation that large is acceptable",
                mm(d),
                limit
            ));
        }
        e
    })
}

/// The largest distance of a vertex from its face's fitted plane, over the
/// top, the bottom, every side quad and every hole loop (against the
/// outline's face planes): the smallest planarity tolerance that accepts
/// the plate. `None` for a face with no plane.
fn planarity_needed(loops: &Loops) -> Option<f64> {
    let top = fit_plane(&loops.top)?;
    let bottom = fit_plane(&loops.bottom)?;
    let mut worst = max_deviation(&top, &loops.top)
        .0
        .max(max_deviation(&bottom, &loops.bottom).0);
    let rings = std::iter::once((&loops.top, &loops.bottom))
        .chain(loops.holes.iter().map(|h| (&h.top, &h.bottom)));
    for (t, b) in rings {
        if t.len() != b.len() {
            return None;
        }
        for (_, quad) in side_quads(t, b) {
            worst = worst.max(max_deviation(&fit_plane(&quad)?, &quad).0);
        }
    }
    for h in &loops.holes {
        worst = worst
            .max(max_deviation(&top, &h.top).0)
            .max(max_deviation(&bottom, &h.bottom).0);
    }
    Some(worst)
}

fn checked(name: &str, loops: &Loops, tol: &GeometryTolerance) -> Result<Vector3, PlateError> {
    let mut rings: Vec<(Ring, &[Point3], &[Point3])> =
        vec![(Ring::Outer, &loops.top[..], &loops.bottom[..])];
    rings.extend(
        loops
            .holes
            .iter()
            .enumerate()
            .map(|(j, h)| (Ring::Hole(j), &h.top[..], &h.bottom[..])),
    );
    for &(ring, top, bottom) in &rings {
        well_formed_loop(name, ring, Face::Top, top)?;
        well_formed_loop(name, ring, Face::Bottom, bottom)?;
        if top.len() != bottom.len() {
            let whose = match ring {
                Ring::Outer => format!("`{name}`"),
                Ring::Hole(j) => format!("hole {j} of `{name}`"),
            };
            return Err(err(
                code::VERTEX_CORRESPONDENCE,
                format!(
                    "{whose} has {} top vertices but {} bottom vertices: each top vertex must be joined to exactly one bottom vertex",
                    top.len(),
                    bottom.len()
                ),
            ));
        }
    }

    // Section 3.1 (1): all surfaces planar; top and bottom first.
    let top_plane = face_plane(name, Face::Top, &loops.top, tol)?;
    let bottom_plane = face_plane(name, Face::Bottom, &loops.bottom, tol)?;

    // Top and bottom parallel. atan2 keeps small angles accurate.
    let (nt, nb) = (top_plane.normal, bottom_plane.normal);
    let angle = nt.cross(&nb).norm().atan2(nt.dot(&nb).abs());
    if !within(angle, tol.angle) {
        return Err(err(
            code::FACES_NOT_PARALLEL,
            format!(
                "the top and bottom faces of `{name}` are not parallel: they make an angle of {} (tolerance {})",
                deg(angle),
                deg(tol.angle)
            ),
        ));
    }
    for &(ring, top, bottom) in &rings {
        same_direction(name, ring, top, bottom)?;
    }

    // The normal from bottom to top, and a positive thickness.
    let mean = (nt + nb).normalize();
    let rise = (top_plane.origin - bottom_plane.origin).dot(&mean);
    let normal = if rise < 0.0 { -mean } else { mean };
    // Any positive thickness: a veneer thinner than a loose planarity
    // tolerance is still a plate.
    if within(rise.abs(), COINCIDENT) || rise.is_nan() {
        return Err(err(
            code::DEGENERATE_PLATE,
            format!(
                "`{name}` has no thickness: its top and bottom faces are {} apart",
                mm(rise.abs())
            ),
        ));
    }

    for &(ring, top, bottom) in &rings {
        side_edges(name, ring, top, bottom)?;
        sides_planar(name, ring, top, bottom, tol)?;
    }
    // Holes lie in the faces' planes (the outline's planes, fitted above).
    for &(ring, top, bottom) in &rings[1..] {
        in_plane(name, ring, Face::Top, top, &top_plane, tol)?;
        in_plane(name, ring, Face::Bottom, bottom, &bottom_plane, tol)?;
    }

    let frame = Frame::from_z(Point3::origin(), normal)
        .expect("invariant: the normal is a finite unit vector");
    face_layout(name, Face::Top, &rings, &frame)?;
    face_layout(name, Face::Bottom, &rings, &frame)?;
    // Not checked: that top and bottom are the two largest faces. That is
    // how section 3.1 tells top from bottom in unlabelled geometry (the OBJ
    // reader applies it); here the loops say which is which, and real
    // models label beams thicker than wide (IBOIS `cross_corners`, plates
    // 10-16: sides 35% larger than the top).
    Ok(normal)
}

/// How far from the origin a vertex may lie, mm (1,000 km): at 1e9 mm a
/// double's spacing is 1.2e-7 mm, about the rounding the contact tests
/// allow (`topology::NOISE`); beyond it, coordinates are coarser than the
/// tolerances and contacts are silently missed (P0901).
pub(crate) const FARTHEST: f64 = 1e9;

/// At least three finite, distinct, non-collinear vertices (P0407), within
/// [`FARTHEST`] of the origin (P0901).
fn well_formed_loop(
    name: &str,
    ring: Ring,
    face: Face,
    points: &[Point3],
) -> Result<(), PlateError> {
    let what = loop_name(ring, face);
    let degenerate = |m: String| err(code::DEGENERATE_PLATE, m);
    if let Some(i) = points
        .iter()
        .position(|p| !p.coords.iter().all(|c| c.is_finite()))
    {
        return Err(degenerate(format!(
            "vertex {i} of {what} of `{name}` has a coordinate that is not a finite number"
        )));
    }
    if let Some(i) = points
        .iter()
        .position(|p| p.coords.iter().any(|c| c.abs() > FARTHEST))
    {
        let far = points[i].coords.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        return Err(err(
            code::LIMIT_EXCEEDED,
            format!(
                "vertex {i} of {what} of `{name}` lies {far:.3e} mm from the origin; platesd computes within {FARTHEST:.0e} mm (1,000 km) of it, \
                 beyond which coordinates are coarser than the contact tolerances: move the model near the origin"
            ),
        ));
    }
    if points.len() < 3 {
        return Err(degenerate(format!(
            "{what} of `{name}` has {} vertices; a face needs at least 3",
            points.len()
        )));
    }
    let n = points.len();
    for i in 0..n {
        let j = (i + 1) % n;
        let d = (points[j] - points[i]).norm();
        if d <= COINCIDENT {
            return Err(degenerate(format!(
                "vertices {i} and {j} of {what} of `{name}` coincide ({} apart)",
                mm(d)
            )));
        }
    }
    // Not the planarity tolerance: a narrow strip is a plate, however loose
    // the tolerance on warped faces.
    let spread = collinearity(points);
    if spread <= COINCIDENT {
        return Err(degenerate(format!(
            "{what} of `{name}` is degenerate: all its vertices lie within {} of a line",
            mm(spread)
        )));
    }
    if fit_plane(points).is_none() {
        return Err(degenerate(format!(
            "{what} of `{name}` encloses no area (it folds back onto itself)"
        )));
    }
    Ok(())
}

/// The plane of the top or bottom face, which must be planar (P0403).
fn face_plane(
    name: &str,
    face: Face,
    points: &[Point3],
    tol: &GeometryTolerance,
) -> Result<Plane, PlateError> {
    let plane = fit_plane(points).ok_or_else(|| {
        err(
            code::DEGENERATE_PLATE,
            format!("the {} face of `{name}` encloses no area", face.word()),
        )
    })?;
    let (d, i) = max_deviation(&plane, points);
    if !within(d, tol.planarity) {
        return Err(err(
            code::FACE_NOT_PLANAR,
            format!(
                "the {} face of `{name}` is not planar: its vertex {i} lies {} off the face's plane (tolerance {})",
                face.word(),
                mm(d),
                mm(tol.planarity)
            ),
        ));
    }
    Ok(plane)
}

/// Top and bottom loops run the same way, else `top[i]`–`bottom[i]` edges
/// would cross (P0405).
fn same_direction(
    name: &str,
    ring: Ring,
    top: &[Point3],
    bottom: &[Point3],
) -> Result<(), PlateError> {
    if newell_normal(top).dot(&newell_normal(bottom)) < 0.0 {
        let whose = match ring {
            Ring::Outer => "the top and bottom loops".to_string(),
            Ring::Hole(j) => format!("the top and bottom loops of hole {j}"),
        };
        return Err(err(
            code::VERTEX_CORRESPONDENCE,
            format!(
                "{whose} of `{name}` run in opposite directions, so top vertex i cannot be joined to bottom vertex i: list one of them in reverse"
            ),
        ));
    }
    Ok(())
}

/// Every side edge `top[i]`–`bottom[i]` has a length (P0407).
fn side_edges(name: &str, ring: Ring, top: &[Point3], bottom: &[Point3]) -> Result<(), PlateError> {
    for (i, (t, b)) in top.iter().zip(bottom).enumerate() {
        let d = (t - b).norm();
        if d <= COINCIDENT {
            let of = match ring {
                Ring::Outer => String::new(),
                Ring::Hole(j) => format!(" of hole {j}"),
            };
            return Err(err(
                code::DEGENERATE_PLATE,
                format!(
                    "top vertex {i}{of} of `{name}` coincides with bottom vertex {i} ({} apart): the side edge between them has no length",
                    mm(d)
                ),
            ));
        }
    }
    Ok(())
}

/// The side quads `top[i], top[i+1], bottom[i+1], bottom[i]`.
fn side_quads<'a>(
    top: &'a [Point3],
    bottom: &'a [Point3],
) -> impl Iterator<Item = (usize, [Point3; 4])> + 'a {
    let n = top.len();
    (0..n).map(move |i| {
        let j = (i + 1) % n;
        (i, [top[i], top[j], bottom[j], bottom[i]])
    })
}

fn side_name(name: &str, ring: Ring, i: usize, n: usize) -> String {
    let j = (i + 1) % n;
    let of = match ring {
        Ring::Outer => String::new(),
        Ring::Hole(h) => format!(" of hole {h}"),
    };
    format!("side {i}{of} of `{name}` (top vertices {i}, {j} to bottom vertices {j}, {i})")
}

/// Section 3.1 (1) for the side faces (P0403).
fn sides_planar(
    name: &str,
    ring: Ring,
    top: &[Point3],
    bottom: &[Point3],
    tol: &GeometryTolerance,
) -> Result<(), PlateError> {
    for (i, quad) in side_quads(top, bottom) {
        let Some(plane) = fit_plane(&quad) else {
            return Err(err(
                code::DEGENERATE_PLATE,
                format!("{} has no area", side_name(name, ring, i, top.len())),
            ));
        };
        let (d, _) = max_deviation(&plane, &quad);
        if !within(d, tol.planarity) {
            return Err(err(
                code::FACE_NOT_PLANAR,
                format!(
                    "{} is not planar: a vertex lies {} off its plane (tolerance {})",
                    side_name(name, ring, i, top.len()),
                    mm(d),
                    mm(tol.planarity)
                ),
            ));
        }
    }
    Ok(())
}

/// A hole's loop lies in its face's plane (P0408).
fn in_plane(
    name: &str,
    ring: Ring,
    face: Face,
    points: &[Point3],
    plane: &Plane,
    tol: &GeometryTolerance,
) -> Result<(), PlateError> {
    let (d, i) = max_deviation(plane, points);
    if !within(d, tol.planarity) {
        let Ring::Hole(j) = ring else { return Ok(()) };
        return Err(err(
            code::BAD_HOLE,
            format!(
                "hole {j} of `{name}` is not in the plane of the {} face: its vertex {i} lies {} off it (tolerance {})",
                face.word(),
                mm(d),
                mm(tol.planarity)
            ),
        ));
    }
    Ok(())
}

/// One face seen along the normal: a simple outline (P0407), holes that
/// neither touch it nor each other and lie inside it (P0408).
fn face_layout(
    name: &str,
    face: Face,
    rings: &[(Ring, &[Point3], &[Point3])],
    frame: &Frame,
) -> Result<(), PlateError> {
    let flat: Vec<Vec<Point2>> = rings
        .iter()
        .map(|&(_, top, bottom)| {
            let l = if face == Face::Top { top } else { bottom };
            l.iter().map(|p| frame.to_plane(p)).collect()
        })
        .collect();
    let refs: Vec<&[Point2]> = flat.iter().map(|v| &v[..]).collect();
    let f = face.word();
    if let Some((a, b)) = first_contact(&refs, COINCIDENT) {
        let edges = |e: RingEdge, g: RingEdge| format!("edges {} and {}", e.edge, g.edge);
        return Err(match (a.ring, b.ring) {
            (0, 0) => err(
                code::DEGENERATE_PLATE,
                format!(
                    "the {f} outline of `{name}` intersects itself: its {} cross or touch",
                    edges(a, b)
                ),
            ),
            (0, h) => err(
                code::BAD_HOLE,
                format!(
                    "hole {} of `{name}` crosses or touches the {f} outline (hole edge {}, outline edge {})",
                    h - 1,
                    b.edge,
                    a.edge
                ),
            ),
            (h, k) if h == k => err(
                code::BAD_HOLE,
                format!(
                    "hole {} of `{name}` intersects itself on the {f} face: its {} cross or touch",
                    h - 1,
                    edges(a, b)
                ),
            ),
            (h, k) => err(
                code::BAD_HOLE,
                format!(
                    "holes {} and {} of `{name}` cross or touch on the {f} face",
                    h - 1,
                    k - 1
                ),
            ),
        });
    }
    // No edges touch, so one vertex tells where a whole hole lies. Bounding
    // boxes first: a plate may have thousands of holes.
    let boxes: Vec<(Point2, Point2)> = flat.iter().map(|l| bounds(l)).collect();
    let inside = |k: usize, p: &Point2| {
        let (lo, hi) = boxes[k];
        lo.x <= p.x && p.x <= hi.x && lo.y <= p.y && p.y <= hi.y && contains(&flat[k], p)
    };
    for (h, hole) in flat.iter().enumerate().skip(1) {
        if !inside(0, &hole[0]) {
            return Err(err(
                code::BAD_HOLE,
                format!("hole {} of `{name}` lies outside the {f} outline", h - 1),
            ));
        }
        for k in 1..flat.len() {
            if k != h && inside(k, &hole[0]) {
                return Err(err(
                    code::BAD_HOLE,
                    format!(
                        "hole {} of `{name}` lies inside hole {} on the {f} face: holes must not overlap",
                        h - 1,
                        k - 1
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The corners of a 2D loop's bounding box.
fn bounds(points: &[Point2]) -> (Point2, Point2) {
    points.iter().fold(
        (
            Point2::new(f64::INFINITY, f64::INFINITY),
            Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        ),
        |(lo, hi), p| {
            (
                Point2::new(lo.x.min(p.x), lo.y.min(p.y)),
                Point2::new(hi.x.max(p.x), hi.y.max(p.y)),
            )
        },
    )
}
