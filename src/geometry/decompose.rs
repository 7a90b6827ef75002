//! Convex decomposition of a planar face (an outline with holes) in 2D, by
//! i_triangle (the triangulation library of i_overlay's authors: robust to
//! holes and collinear vertices). The pieces name the input vertices, so a
//! plate can be cut into convex prisms by taking each piece's vertices on
//! both its top and bottom loops.

use i_triangle::float::triangulatable::Triangulatable;

use super::Point2;

/// A vertex of one of the loops given to [`convex_pieces`]: loop `ring`
/// (0 the outline, `1 + j` hole `j`), vertex `index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct LoopVertex {
    /// Which loop.
    pub ring: usize,
    /// Which vertex of it.
    pub index: usize,
}

/// Whether a loop is convex and counter-clockwise (collinear vertices
/// allowed).
pub fn is_convex_ccw(points: &[Point2]) -> bool {
    let n = points.len();
    if n < 3 {
        return false;
    }
    let scale = points
        .iter()
        .map(|p| (p - points[0]).norm())
        .fold(0.0, f64::max);
    // A turn this much clockwise is a measuring error, not a reflex corner.
    let eps = -1e-12 * scale * scale;
    (0..n).all(|i| {
        let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
        let (u, v) = (b - a, c - b);
        u.x * v.y - u.y * v.x >= eps
    })
}

/// Convex pieces covering the face whose outline is `rings[0]`
/// (counter-clockwise) and whose holes are `rings[1..]` (clockwise), each
/// piece counter-clockwise and made of input vertices. A convex outline
/// without holes is one piece, without calling the library.
///
/// The library works on an integer grid and returns rounded points; each is
/// matched back to the input vertex it came from. A point that matches none
/// (the library never adds vertices to a simple face, so only a defect can
/// cause this) is dropped, and a piece left with fewer than three vertices
/// with it. Empty for faces with non-finite coordinates.
pub fn convex_pieces(rings: &[&[Point2]]) -> Vec<Vec<LoopVertex>> {
    let Some(outline) = rings.first() else {
        return Vec::new();
    };
    let finite = rings
        .iter()
        .flat_map(|r| r.iter())
        .all(|p| p.x.is_finite() && p.y.is_finite());
    if !finite || outline.len() < 3 {
        return Vec::new();
    }
    if rings.len() == 1 && is_convex_ccw(outline) {
        return vec![
            (0..outline.len())
                .map(|index| LoopVertex { ring: 0, index })
                .collect(),
        ];
    }
    let shape: Vec<Vec<[f64; 2]>> = rings
        .iter()
        .map(|r| r.iter().map(|p| [p.x, p.y]).collect())
        .collect();
    let polygons = shape.triangulate().into_delaunay().to_convex_polygons();
    let lookup = Lookup::new(rings);
    polygons
        .iter()
        .filter_map(|poly| {
            let mut piece: Vec<LoopVertex> = poly
                .iter()
                .filter_map(|p| lookup.find(&Point2::new(p[0], p[1])))
                .collect();
            piece.dedup();
            if piece.len() > 1 && piece.first() == piece.last() {
                piece.pop();
            }
            (piece.len() >= 3).then_some(piece)
        })
        .collect()
}

/// Input vertices sorted by x, to match the library's rounded points.
struct Lookup {
    sorted: Vec<(Point2, LoopVertex)>,
    /// How far a rounded point may be from its input vertex: far above the
    /// library's grid step (extent / 2³⁰), far below any edge of a plate.
    reach: f64,
}

impl Lookup {
    fn new(rings: &[&[Point2]]) -> Lookup {
        let mut sorted: Vec<(Point2, LoopVertex)> = rings
            .iter()
            .enumerate()
            .flat_map(|(ring, r)| {
                r.iter()
                    .enumerate()
                    .map(move |(index, p)| (*p, LoopVertex { ring, index }))
            })
            .collect();
        sorted.sort_by(|a, b| a.0.x.total_cmp(&b.0.x).then(a.1.cmp(&b.1)));
        let (lo, hi) = sorted.iter().fold(
            (
                Point2::new(f64::MAX, f64::MAX),
                Point2::new(f64::MIN, f64::MIN),
            ),
            |(lo, hi), (p, _)| (lo.inf(p), hi.sup(p)),
        );
        let extent = (hi - lo).norm();
        Lookup {
            sorted,
            reach: 1e-6 * extent.max(1.0),
        }
    }

    fn find(&self, p: &Point2) -> Option<LoopVertex> {
        let start = self.sorted.partition_point(|(q, _)| q.x < p.x - self.reach);
        self.sorted[start..]
            .iter()
            .take_while(|(q, _)| q.x <= p.x + self.reach)
            .map(|(q, v)| ((q - p).norm(), *v))
            .filter(|(d, _)| *d <= self.reach)
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map(|(_, v)| v)
    }
}

/// The convex hull of 2D points, counter-clockwise, without collinear
/// points (Andrew's monotone chain); fewer than three points for degenerate
/// input. Non-finite points are ignored.
pub fn convex_hull(points: &[Point2]) -> Vec<Point2> {
    let mut pts: Vec<Point2> = points
        .iter()
        .filter(|p| p.x.is_finite() && p.y.is_finite())
        .copied()
        .collect();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross =
        |o: &Point2, a: &Point2, b: &Point2| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    let mut hull: Vec<Point2> = Vec::with_capacity(2 * pts.len());
    for p in &pts {
        while hull.len() >= 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(*p);
    }
    let lower = hull.len() + 1;
    for p in pts.iter().rev().skip(1) {
        while hull.len() >= lower && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(*p);
    }
    hull.pop();
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(c: &[(f64, f64)]) -> Vec<Point2> {
        c.iter().map(|&(x, y)| Point2::new(x, y)).collect()
    }

    fn area(rings: &[&[Point2]], pieces: &[Vec<LoopVertex>]) -> f64 {
        pieces
            .iter()
            .map(|p| {
                let l: Vec<Point2> = p.iter().map(|v| rings[v.ring][v.index]).collect();
                crate::geometry::polygon::signed_area(&l)
            })
            .sum()
    }

    #[test]
    fn hull_of_a_square_with_inner_and_collinear_points() {
        let h = convex_hull(&pts(&[
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 0.0),
            (2.0, 2.0),
            (1.0, 1.0),
            (0.0, 2.0),
        ]));
        assert_eq!(h, pts(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]));
        assert!(convex_hull(&pts(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)])).len() < 3);
    }

    #[test]
    fn convex_outline_is_one_piece() {
        let sq = pts(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]);
        assert!(is_convex_ccw(&sq));
        let p = convex_pieces(&[&sq]);
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].len(), 4);
    }

    #[test]
    fn l_shape_and_hole_are_covered_by_convex_pieces() {
        let l = pts(&[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]);
        assert!(!is_convex_ccw(&l));
        let p = convex_pieces(&[&l]);
        assert!((area(&[&l], &p) - 3.0).abs() < 1e-9);
        let outer = pts(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let hole = pts(&[(4.0, 4.0), (4.0, 6.0), (6.0, 6.0), (6.0, 4.0)]);
        let rings: [&[Point2]; 2] = [&outer, &hole];
        let p = convex_pieces(&rings);
        assert!((area(&rings, &p) - 96.0).abs() < 1e-9);
        for piece in &p {
            let l: Vec<Point2> = piece.iter().map(|v| rings[v.ring][v.index]).collect();
            assert!(is_convex_ccw(&l));
        }
        assert!(convex_pieces(&[&pts(&[(f64::NAN, 0.0), (1.0, 0.0), (0.0, 1.0)])]).is_empty());
    }
}
