//! Toolpaths in set-up coordinates (paper section 5.2): loops cut with the
//! tool's flank at the tool radius from each side (Manis: each side plane
//! offset by the radius, intersected with its neighbour's and with the
//! level of the pass), dog-bone and T-bone notches at inside corners
//! (Fig. 17), helical dowel holes, and snake-like surfacing.

use crate::geometry::{Point3, Vector3};

/// The tool's pose: its tip, and its axis from the tip towards the spindle
/// (unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The tool tip (centre of the tool's end face), set-up coordinates.
    pub tip: Point3,
    /// Unit axis, tip to spindle.
    pub axis: Vector3,
}

/// One move of the tool.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Move {
    /// At the rapid rate, at `safe_height` above the stock.
    Rapid(Pose),
    /// At the plunge feed (going down into the material).
    Plunge(Pose),
    /// At the cutting feed.
    Feed(Pose),
}

impl Move {
    /// The pose the move goes to.
    pub fn pose(&self) -> &Pose {
        match self {
            Move::Rapid(p) | Move::Plunge(p) | Move::Feed(p) => p,
        }
    }
}

/// What a cut is, in the contract's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CutKind {
    /// A hole, through mortise or closed slot: tool inside.
    InnerLoop,
    /// A dowel hole or a blind pocket.
    Hole,
    /// A chamfer or guiding slope, surfaced with a snake path.
    Surface,
    /// The outer contour, last: tool outside.
    Contour,
}

impl CutKind {
    /// The word used in comments and the report.
    pub fn as_str(self) -> &'static str {
        match self {
            CutKind::InnerLoop => "inner loop",
            CutKind::Hole => "hole",
            CutKind::Surface => "surface",
            CutKind::Contour => "contour",
        }
    }
}

/// One named cut: its moves, its passes, its notches.
#[derive(Clone, Debug, PartialEq)]
pub struct Cut {
    /// E.g. `tenon m.3-m.7`, `contour`.
    pub name: String,
    /// What it is.
    pub kind: CutKind,
    /// The moves, starting and ending at the safe height.
    pub moves: Vec<Move>,
    /// Passes down by `stepdown` (1 for a surface).
    pub passes: usize,
    /// Notches at inside corners (counted once per corner, not per pass).
    pub notches: usize,
    /// The tool centre's polyline of the last pass, closed, for loops
    /// (the simulation's input): set-up coordinates at the pass's level.
    pub last_pass: Vec<Point3>,
}

/// A loop to cut: matched points on the table face (`low`) and the other
/// face (`high`), in set-up coordinates, tool side on the right of the
/// loop seen from above (outer loops counter-clockwise, inner clockwise).
#[derive(Clone, Debug)]
pub struct Ring {
    /// Points at the table face.
    pub low: Vec<Point3>,
    /// Points at the other face, `high[i]` ruled to `low[i]`.
    pub high: Vec<Point3>,
}

/// A tool line at one vertex: the offset ruled line, given by two points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    /// The line's point at the low level.
    pub low: Point3,
    /// Its point at the high level.
    pub high: Point3,
}

impl Station {
    /// The pose with the tip at height `z`.
    pub fn at(&self, z: f64) -> Pose {
        let d = self.high - self.low;
        let t = if d.z.abs() > 1e-12 {
            (z - self.low.z) / d.z
        } else {
            0.0
        };
        let axis = d.try_normalize(1e-12).unwrap_or_else(Vector3::z);
        Pose {
            tip: self.low + d * t,
            axis,
        }
    }

    /// The vertical station above `p`.
    pub fn vertical(p: Point3, height: f64) -> Station {
        Station {
            low: p,
            high: p + Vector3::z() * height,
        }
    }
}

/// A corner of a ring where the tool cannot reach (the material's angle
/// there exceeds 180°).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InsideCorner {
    /// The vertex.
    pub vertex: usize,
    /// The corner's angle on the tool side, radians (< π).
    pub angle: f64,
}

/// The signed turn at vertex `i` of a 2D loop (z ignored): positive to the
/// left.
fn turn(prev: &Point3, at: &Point3, next: &Point3) -> f64 {
    let a = at - prev;
    let b = next - at;
    a.x * b.y - a.y * b.x
}

/// The unit normal of the side `a → b` towards the tool (its right, seen
/// from above), in the plane z = const.
pub fn tool_normal(a: &Point3, b: &Point3) -> Option<Vector3> {
    Vector3::new(b.y - a.y, a.x - b.x, 0.0).try_normalize(1e-12)
}

/// The neighbours of vertex `i` that differ from it (duplicates skipped).
pub fn neighbours(points: &[Point3], i: usize) -> Option<(usize, usize)> {
    let n = points.len();
    let same = |a: &Point3, b: &Point3| (a - b).xy().norm() < 1e-9;
    let prev = (1..n)
        .map(|k| (i + n - k) % n)
        .find(|&k| !same(&points[k], &points[i]))?;
    let next = (1..n)
        .map(|k| (i + k) % n)
        .find(|&k| !same(&points[k], &points[i]))?;
    Some((prev, next))
}

/// The inside corners of a 2D loop (tool on its right) that turn by more
/// than `angle_tolerance`.
pub fn inside_corners(points: &[Point3], angle_tolerance: f64) -> Vec<InsideCorner> {
    let mut out = Vec::new();
    for i in 0..points.len() {
        let Some((p, q)) = neighbours(points, i) else {
            continue;
        };
        if (points[p] - points[i]).xy().norm() < 1e-9 {
            continue;
        }
        // Only the first of a run of equal points is the corner.
        if p != (i + points.len() - 1) % points.len() {
            continue;
        }
        let a = (points[i] - points[p]).xy().normalize();
        let b = (points[q] - points[i]).xy().normalize();
        let cross = a.x * b.y - a.y * b.x;
        let turned = cross.atan2(a.dot(&b));
        if turned < -angle_tolerance {
            out.push(InsideCorner {
                vertex: i,
                angle: std::f64::consts::PI + turned,
            });
        }
    }
    out
}

/// The 2D miter point at vertex `i`: where the sides before and after it,
/// offset by `r` towards the tool, meet (z of `points[i]`). `None` where
/// the sides are parallel (then the offset point is used).
fn miter(prev: &Point3, at: &Point3, next: &Point3, r: f64) -> Point3 {
    let (Some(n1), Some(n2)) = (tool_normal(prev, at), tool_normal(at, next)) else {
        return *at;
    };
    let s = n1 + n2;
    let c = 1.0 + n1.dot(&n2);
    if c < 1e-9 {
        return at + n2 * r;
    }
    // The miter along n1 + n2 at the distance that is r from both sides.
    at + s * (r / c)
}

/// The plane of side `k` (through `low[k]`, `low[k+1]`, `high[k]`), its
/// unit normal towards the tool, or `None` for a degenerate side.
fn side_plane(ring: &Ring, k: usize, next: usize) -> Option<(Point3, Vector3)> {
    let a = ring.low[k];
    let b = ring.low[next];
    let up = if (ring.high[k] - a).norm() > 1e-9 {
        ring.high[k] - a
    } else {
        ring.high[next] - b
    };
    let n = (b - a).cross(&up).try_normalize(1e-12)?;
    Some((a, n))
}

/// The lean of side `k` from vertical, radians.
pub fn side_lean(ring: &Ring, k: usize, next: usize) -> f64 {
    side_plane(ring, k, next).map_or(0.0, |(_, n)| n.z.abs().clamp(0.0, 1.0).asin())
}

/// The point at height `z` on the line where the planes `(p1, n1)` and
/// `(p2, n2)`, each moved by `r` along its normal, meet; `None` where
/// they are parallel.
fn offset_line_at(
    p1: &Point3,
    n1: &Vector3,
    p2: &Point3,
    n2: &Vector3,
    r: f64,
    z: f64,
) -> Option<Point3> {
    let d1 = n1.dot(&p1.coords) + r - n1.z * z;
    let d2 = n2.dot(&p2.coords) + r - n2.z * z;
    let det = n1.x * n2.y - n1.y * n2.x;
    if det.abs() < 1e-6 {
        return None;
    }
    let x = (d1 * n2.y - d2 * n1.y) / det;
    let y = (n1.x * d2 - n2.x * d1) / det;
    Some(Point3::new(x, y, z))
}

/// The swarf station at vertex `i` of `ring` (5 axes): the line where the
/// offset planes of the sides before and after it meet (Manis), between
/// the ring's two levels `z_low` and `z_high`.
pub fn swarf_station(ring: &Ring, i: usize, r: f64, z_low: f64, z_high: f64) -> Option<Station> {
    let (p, q) = neighbours(&ring.low, i)?;
    let (a1, n1) = side_plane(ring, p, i)?;
    let (a2, n2) = side_plane(ring, i, q)?;
    match (
        offset_line_at(&a1, &n1, &a2, &n2, r, z_low),
        offset_line_at(&a1, &n1, &a2, &n2, r, z_high),
    ) {
        (Some(low), Some(high)) => Some(Station { low, high }),
        // Collinear sides: the ruled line moved along the side's normal.
        _ => {
            let along = ring.high[i] - ring.low[i];
            let base = ring.low[i] + n2 * r;
            let at = |z: f64| {
                if along.z.abs() < 1e-12 {
                    Point3::new(base.x, base.y, z)
                } else {
                    base + along * ((z - base.z) / along.z)
                }
            };
            Some(Station {
                low: at(z_low),
                high: at(z_high),
            })
        }
    }
}

/// Notch kind (`machine(notch: …)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Notch {
    /// Along the corner's bisector.
    Dogbone,
    /// Along the longer of the corner's two sides.
    Tbone,
    /// Corners left round.
    None,
}

impl Notch {
    /// From the `notch` key's value.
    pub fn from_name(name: &str) -> Notch {
        match name {
            "tbone" => Notch::Tbone,
            "none" => Notch::None,
            _ => Notch::Dogbone,
        }
    }
}

/// Where the tool centre goes at an inside corner `at` (Fig. 17): its edge
/// reaches the corner. Dog-bone: along the bisector of the sides' tool
/// normals; T-bone: along the longer side, so that the notch cuts into the
/// shorter one (a mortise's ends, not its long walls).
pub fn notch_centre(
    prev: &Point3,
    at: &Point3,
    next: &Point3,
    r: f64,
    notch: Notch,
) -> Option<Point3> {
    let n1 = tool_normal(prev, at)?;
    let n2 = tool_normal(at, next)?;
    let dir = match notch {
        Notch::None => return None,
        Notch::Dogbone => (n1 + n2).try_normalize(1e-12)?,
        Notch::Tbone => {
            if (at - prev).xy().norm() >= (next - at).xy().norm() {
                n1
            } else {
                n2
            }
        }
    };
    Some(at + dir * r)
}

/// The notched outline at an inside corner: the points that replace the
/// corner `at`, from the side before it to the side after it, along the
/// circle of radius `r` about the notch centre `centre` (the material the
/// tool removes there), `segments` chords.
pub fn notch_outline(
    prev: &Point3,
    at: &Point3,
    next: &Point3,
    centre: &Point3,
    r: f64,
    segments: usize,
) -> Vec<Point3> {
    // Where the circle meets each side (besides the corner itself).
    let meet = |from: &Point3| {
        let u = (from - at).xy();
        let len = u.norm();
        if len < 1e-12 {
            return *at;
        }
        let u = u / len;
        let s = (2.0 * (centre - at).xy().dot(&u)).clamp(0.0, len);
        Point3::new(at.x + u.x * s, at.y + u.y * s, at.z)
    };
    let start = meet(prev);
    let end = meet(next);
    let angle = |p: &Point3| (p.y - centre.y).atan2(p.x - centre.x);
    let (a0, a1) = (angle(&start), angle(&end));
    // Two ways round the circle: the one through the material, i.e. away
    // from where the tool stood before the notch (the miter point).
    let m = miter(prev, at, next, r);
    let mut sweep = a1 - a0;
    while sweep <= 0.0 {
        sweep += std::f64::consts::TAU;
    }
    let mid = |s: f64| {
        let t = a0 + s / 2.0;
        Point3::new(centre.x + r * t.cos(), centre.y + r * t.sin(), at.z)
    };
    let other = sweep - std::f64::consts::TAU;
    let sweep = if (mid(sweep) - m).norm() >= (mid(other) - m).norm() {
        sweep
    } else {
        other
    };
    let mut out = vec![start];
    for k in 1..segments {
        let t = a0 + sweep * k as f64 / segments as f64;
        out.push(Point3::new(
            centre.x + r * t.cos(),
            centre.y + r * t.sin(),
            at.z,
        ));
    }
    out.push(end);
    out
}

/// The stations of a 3-axis loop: the 2D offset of `points` by `r` to the
/// tool side, vertical, with the notches; and the notch count. Sharp outer
/// corners (a miter farther than 2r) get two stations on lines tangent to
/// the circle of radius r about the corner, so that the tool never comes
/// nearer than r.
pub fn loop_3axis(
    points: &[Point3],
    r: f64,
    height: f64,
    notch: Notch,
    angle_tolerance: f64,
) -> (Vec<Station>, usize) {
    let corners = inside_corners(points, angle_tolerance);
    let mut out = Vec::with_capacity(points.len() + 2 * corners.len());
    let mut notches = 0;
    for i in 0..points.len() {
        let Some((p, q)) = neighbours(points, i) else {
            continue;
        };
        if p != (i + points.len() - 1) % points.len() {
            // A repeated point: its first copy stands for it.
            continue;
        }
        let (prev, at, next) = (&points[p], &points[i], &points[q]);
        let m = miter(prev, at, next, r);
        if turn(prev, at, next) > 0.0 && (m - at).xy().norm() > 2.0 * r {
            // Tangent lines: each side's offset carried r past the corner.
            if let (Some(n1), Some(n2)) = (tool_normal(prev, at), tool_normal(at, next)) {
                let d1 = (at - prev).xy().normalize();
                let d2 = (next - at).xy().normalize();
                let d1 = Vector3::new(d1.x, d1.y, 0.0);
                let d2 = Vector3::new(d2.x, d2.y, 0.0);
                out.push(Station::vertical(at + (n1 + d1) * r, height));
                out.push(Station::vertical(at + (n2 - d2) * r, height));
                continue;
            }
        }
        out.push(Station::vertical(m, height));
        if corners.iter().any(|c| c.vertex == i)
            && let Some(c) = notch_centre(prev, at, next, r, notch)
        {
            out.push(Station::vertical(c, height));
            out.push(Station::vertical(m, height));
            notches += 1;
        }
    }
    (out, notches)
}

/// The stations of a 5-axis loop: at every vertex the swarf line, with
/// the notches computed on both levels and joined; and the notch count.
pub fn loop_5axis(
    ring: &Ring,
    r: f64,
    notch: Notch,
    angle_tolerance: f64,
) -> (Vec<Station>, usize) {
    let z_low = ring.low.first().map_or(0.0, |p| p.z);
    let z_high = ring.high.first().map_or(0.0, |p| p.z);
    let low_corners = inside_corners(&ring.low, angle_tolerance);
    let mut out = Vec::with_capacity(ring.low.len());
    let mut notches = 0;
    for i in 0..ring.low.len() {
        let Some((p, q)) = neighbours(&ring.low, i) else {
            continue;
        };
        if p != (i + ring.low.len() - 1) % ring.low.len() {
            continue;
        }
        let Some(s) = swarf_station(ring, i, r, z_low, z_high) else {
            continue;
        };
        out.push(s);
        if low_corners.iter().any(|c| c.vertex == i)
            && let (Some(lo), Some(hi)) = (
                notch_centre(&ring.low[p], &ring.low[i], &ring.low[q], r, notch),
                notch_centre(&ring.high[p], &ring.high[i], &ring.high[q], r, notch),
            )
        {
            out.push(Station { low: lo, high: hi });
            out.push(s);
            notches += 1;
        }
    }
    (out, notches)
}

/// The pass levels from `top` down to `bottom`, each at most `stepdown`
/// deep, the last at `bottom`.
pub fn levels(top: f64, bottom: f64, stepdown: f64) -> Vec<f64> {
    let depth = top - bottom;
    if depth <= 0.0 {
        return vec![bottom];
    }
    let n = (depth / stepdown - 1e-9).ceil().max(1.0) as usize;
    (1..=n).map(|k| top - depth * k as f64 / n as f64).collect()
}

/// The moves of a closed loop cut at every level: rapid above the first
/// station, plunge, round the loop and back to its start, next level
/// below; retract at the end.
pub fn loop_moves(stations: &[Station], levels: &[f64], safe: f64) -> Vec<Move> {
    let mut moves = Vec::new();
    let Some(first) = stations.first() else {
        return moves;
    };
    let above = |p: Pose| Pose {
        tip: p.tip + p.axis * ((safe - p.tip.z) / p.axis.z.max(1e-6)),
        axis: p.axis,
    };
    moves.push(Move::Rapid(above(first.at(levels[0]))));
    for &z in levels {
        moves.push(Move::Plunge(first.at(z)));
        for s in stations.iter().skip(1) {
            moves.push(Move::Feed(s.at(z)));
        }
        moves.push(Move::Feed(first.at(z)));
    }
    let last = *levels.last().unwrap_or(&0.0);
    moves.push(Move::Rapid(above(first.at(last))));
    moves
}

/// A helix down a hole's axis: radius `rho` about the axis from `entry`
/// to `exit`, at most `pitch` per turn, 24 chords a turn, a full circle at
/// the bottom; a straight plunge where `rho` is 0. Tool axis along the
/// hole's axis.
pub fn helix(entry: Point3, exit: Point3, rho: f64, pitch: f64, safe: f64) -> Vec<Move> {
    let d = exit - entry;
    let length = d.norm();
    let down = d.try_normalize(1e-12).unwrap_or(-Vector3::z());
    let axis = -down;
    let e1 = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (e1 - axis * e1.dot(&axis)).normalize();
    let e2 = axis.cross(&e1);
    let pose = |tip: Point3| Pose { tip, axis };
    let above = |p: Point3| pose(p + axis * ((safe - p.z) / axis.z.max(1e-6)));
    let mut moves = vec![Move::Rapid(above(entry + e1 * rho))];
    if rho < 1e-6 {
        moves.push(Move::Plunge(pose(exit)));
        moves.push(Move::Rapid(above(entry)));
        return moves;
    }
    let turns = (length / pitch - 1e-9).ceil().max(1.0) as usize;
    let per = 24;
    moves.push(Move::Plunge(pose(entry + e1 * rho)));
    let total = turns * per;
    for k in 1..=total {
        let t = k as f64 / total as f64;
        let a = std::f64::consts::TAU * k as f64 / per as f64;
        let at = entry + d * t + (e1 * a.cos() + e2 * a.sin()) * rho;
        moves.push(Move::Feed(pose(at)));
    }
    for k in 1..=per {
        let a = std::f64::consts::TAU * k as f64 / per as f64;
        moves.push(Move::Feed(pose(exit + (e1 * a.cos() + e2 * a.sin()) * rho)));
    }
    moves.push(Move::Feed(pose(exit)));
    moves.push(Move::Rapid(above(exit)));
    moves
}

/// A snake path over a planar polygon `face` (set-up coordinates): lines
/// parallel to `along`, `stepover` apart, alternating direction, clipped
/// to the polygon; each line's stretch outside the polygon is skipped by a
/// retract. `pose` gives the tool's pose at a surface point.
pub fn snake(
    face: &[Point3],
    along: Vector3,
    stepover: f64,
    safe: f64,
    pose: impl Fn(Point3) -> Pose,
) -> Vec<Move> {
    let mut moves = Vec::new();
    let n = face.len();
    if n < 3 {
        return moves;
    }
    let normal = newell(face);
    let u = (along - normal * along.dot(&normal)).try_normalize(1e-12);
    let Some(u) = u else { return moves };
    let v = normal.cross(&u);
    let o = face[0];
    let uv: Vec<(f64, f64)> = face
        .iter()
        .map(|p| ((p - o).dot(&u), (p - o).dot(&v)))
        .collect();
    let (vmin, vmax) = uv
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, y)| {
            (a.min(*y), b.max(*y))
        });
    let lines = ((vmax - vmin) / stepover - 1e-9).ceil().max(1.0) as usize;
    let above = |p: Pose| Pose {
        tip: p.tip + p.axis * ((safe - p.tip.z) / p.axis.z.max(1e-6)),
        axis: p.axis,
    };
    let mut forward = true;
    let mut down = false;
    for k in 0..=lines {
        let y = vmin + (vmax - vmin) * k as f64 / lines as f64;
        let y = y.clamp(vmin + 1e-6, vmax - 1e-6);
        let mut xs = Vec::new();
        for i in 0..n {
            let (a, b) = (uv[i], uv[(i + 1) % n]);
            if (a.1 - y) * (b.1 - y) < 0.0 || (a.1 == y && b.1 != y) {
                xs.push(a.0 + (b.0 - a.0) * (y - a.1) / (b.1 - a.1));
            }
        }
        xs.sort_by(f64::total_cmp);
        let mut spans: Vec<(f64, f64)> = xs.chunks_exact(2).map(|c| (c[0], c[1])).collect();
        if !forward {
            spans.reverse();
            for s in &mut spans {
                *s = (s.1, s.0);
            }
        }
        let several = spans.len() > 1;
        for (a, b) in spans {
            let pa = pose(o + u * a + v * y);
            let pb = pose(o + u * b + v * y);
            if !down || several {
                if down {
                    moves.push(Move::Rapid(above(*moves_last(&moves))));
                }
                moves.push(Move::Rapid(above(pa)));
                moves.push(Move::Plunge(pa));
                down = true;
            } else {
                moves.push(Move::Feed(pa));
            }
            moves.push(Move::Feed(pb));
        }
        forward = !forward;
    }
    if let Some(last) = moves.last().map(|m| *m.pose()) {
        moves.push(Move::Rapid(above(last)));
    }
    moves
}

fn moves_last(moves: &[Move]) -> &Pose {
    moves
        .last()
        .map(Move::pose)
        .expect("a move before a retract")
}

/// A polygon's unit normal (Newell), z up where the polygon runs
/// counter-clockwise seen from above.
pub fn newell(face: &[Point3]) -> Vector3 {
    let mut n = Vector3::zeros();
    for i in 0..face.len() {
        let (a, b) = (face[i], face[(i + 1) % face.len()]);
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    n.try_normalize(1e-12).unwrap_or_else(Vector3::z)
}

/// Signed area of a loop seen from above (positive counter-clockwise).
pub fn signed_area(points: &[Point3]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        / 2.0
}

/// The narrowest gap between two sides of a loop that face each other
/// across the tool side (a slot, a finger gap, a mortise): (width, the
/// two sides), when narrower than `limit`.
pub fn narrowest_gap(points: &[Point3], limit: f64) -> Option<(f64, usize, usize)> {
    let n = points.len();
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        let Some(ni) = tool_normal(&a, &b) else {
            continue;
        };
        let di = (b - a).xy();
        let li = di.norm();
        let di = di / li;
        for j in 0..n {
            if j == i || j == (i + 1) % n || (j + 1) % n == i {
                continue;
            }
            let (c, d) = (points[j], points[(j + 1) % n]);
            let Some(nj) = tool_normal(&c, &d) else {
                continue;
            };
            if ni.dot(&nj) > -0.95 {
                continue;
            }
            let w = (c - a).xy().dot(&ni.xy());
            let w2 = (d - a).xy().dot(&ni.xy());
            if w <= 1e-9 || w2 <= 1e-9 {
                continue;
            }
            let (s0, s1) = ((c - a).xy().dot(&di), (d - a).xy().dot(&di));
            let (lo, hi) = (s0.min(s1).max(0.0), s0.max(s1).min(li));
            if hi - lo < 1e-6 {
                continue;
            }
            let width = w.min(w2);
            if width < limit - 1e-6 && best.is_none_or(|(bw, _, _)| width < bw) {
                best = Some((width, i, j));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point3 {
        Point3::new(x, y, 0.0)
    }

    /// An L-shaped outline, counter-clockwise: one inside corner at (50, 50).
    fn l_shape() -> Vec<Point3> {
        vec![
            p(0., 0.),
            p(100., 0.),
            p(100., 50.),
            p(50., 50.),
            p(50., 100.),
            p(0., 100.),
        ]
    }

    #[test]
    fn an_l_shape_has_one_inside_corner_of_ninety_degrees() {
        let c = inside_corners(&l_shape(), 1e-3);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].vertex, 3);
        assert!((c[0].angle - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }

    #[test]
    fn notches_bring_the_tool_edge_to_the_corner() {
        let l = l_shape();
        let r = 6.0;
        for notch in [Notch::Dogbone, Notch::Tbone] {
            let c = notch_centre(&l[2], &l[3], &l[4], r, notch).unwrap();
            assert!(((c - l[3]).norm() - r).abs() < 1e-9);
            // Into the pocket's side, not into the plate's far side.
            assert!(c.x > 50.0 - 1e-9 && c.y > 50.0 - 1e-9, "{notch:?} {c}");
        }
        let (stations, notches) = loop_3axis(&l, r, 20.0, Notch::Dogbone, 1e-3);
        assert_eq!(notches, 1);
        // Offset corners at r from both sides: (-6,-6), (106,-6), …
        assert!((stations[0].low - p(-6., -6.)).norm() < 1e-9);
        assert!(
            stations
                .iter()
                .all(|s| (s.high.z - s.low.z - 20.0).abs() < 1e-12)
        );
    }

    #[test]
    fn the_notched_outline_passes_through_the_corner_on_the_material_side() {
        let l = l_shape();
        let r = 6.0;
        for notch in [Notch::Dogbone, Notch::Tbone] {
            let c = notch_centre(&l[2], &l[3], &l[4], r, notch).unwrap();
            let o = notch_outline(&l[2], &l[3], &l[4], &c, r, 12);
            assert!(o.iter().all(|q| ((q - c).norm() - r).abs() < 1e-9));
            // The arc bulges into the material (x < 50 or y < 50 side).
            assert!(
                o.iter().any(|q| q.x < 50.0 - 1.0 || q.y < 50.0 - 1.0),
                "{notch:?}"
            );
        }
    }

    #[test]
    fn a_slot_narrower_than_the_tool_is_found() {
        // A U-shaped outline: a 10 mm slot between two fingers.
        let u = vec![
            p(0., 0.),
            p(60., 0.),
            p(60., 50.),
            p(35., 50.),
            p(35., 20.),
            p(25., 20.),
            p(25., 50.),
            p(0., 50.),
        ];
        let (w, _, _) = narrowest_gap(&u, 12.0).unwrap();
        assert!((w - 10.0).abs() < 1e-9);
        assert!(narrowest_gap(&u, 10.0).is_none());
    }

    #[test]
    fn levels_go_down_by_at_most_stepdown_to_the_overcut() {
        let l = levels(20.0, -1.0, 10.0);
        assert_eq!(l.len(), 3);
        assert!((l[2] + 1.0).abs() < 1e-12);
        assert!(l.windows(2).all(|w| w[0] - w[1] <= 10.0));
    }

    #[test]
    fn a_leaning_side_gives_a_tilted_swarf_line_at_the_radius() {
        // A square whose top is shifted by 10 mm in x over 20 mm: the
        // sides x = const lean by atan(0.5).
        let low = vec![p(0., 0.), p(100., 0.), p(100., 50.), p(0., 50.)];
        let high: Vec<Point3> = low
            .iter()
            .map(|q| Point3::new(q.x + 10.0, q.y, 20.0))
            .collect();
        let ring = Ring { low, high };
        let s = swarf_station(&ring, 1, 6.0, 0.0, 20.0).unwrap();
        let axis = (s.high - s.low).normalize();
        assert!((axis.x.atan2(axis.z) - 0.5f64.atan()).abs() < 1e-9);
        // At r from the side plane through (100,0,0) with normal (20,0,-10)/|…|.
        let n = Vector3::new(20.0, 0.0, -10.0).normalize();
        assert!(((s.low - Point3::new(100.0, 0.0, 0.0)).dot(&n) - 6.0).abs() < 1e-9);
    }
}
