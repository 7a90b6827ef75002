//! Intersection of planar regions (outlines with holes) in the 2D
//! coordinates of one plane, through i_overlay, a maintained boolean
//! library that snaps to an integer grid and so handles the coincident edges
//! of touching plates exactly (ARCHITECTURE.md: no hand-rolled clipping).
//!
//! Regions are given as loops with the non-zero fill rule: outlines
//! counter-clockwise, holes clockwise, overlapping outlines of one operand
//! taken as their union.

use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::overlay::FloatOverlay;

use super::Point2;
use super::polygon::area_moments;

/// One connected piece of an intersection.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// The outer loop, counter-clockwise, without collinear vertices.
    pub outline: Vec<Point2>,
    /// The number of holes in it.
    pub holes: usize,
    /// The area, holes subtracted.
    pub area: f64,
    /// The area centroid, holes subtracted.
    pub centroid: Point2,
}

/// Loops kept between calls so that a run of intersections reuses its
/// buffers instead of allocating per call.
#[derive(Default)]
struct Loops {
    used: usize,
    loops: Vec<Vec<[f64; 2]>>,
}

impl Loops {
    fn clear(&mut self) {
        self.used = 0;
    }

    fn push(&mut self, points: impl IntoIterator<Item = Point2>) {
        if self.used == self.loops.len() {
            self.loops.push(Vec::new());
        }
        let l = &mut self.loops[self.used];
        l.clear();
        l.extend(points.into_iter().map(|p| [p.x, p.y]));
        self.used += 1;
    }

    fn active(&self) -> &[Vec<[f64; 2]>] {
        &self.loops[..self.used]
    }

    fn all_finite(&self) -> bool {
        self.active()
            .iter()
            .flatten()
            .all(|p| p[0].is_finite() && p[1].is_finite())
    }
}

/// Intersects a subject region with a clip region; reusable.
#[derive(Default)]
pub struct Intersector {
    subject: Loops,
    clip: Loops,
    overlay: Option<FloatOverlay<[f64; 2]>>,
}

impl Intersector {
    /// An intersector with empty operands.
    pub fn new() -> Intersector {
        Intersector::default()
    }

    /// Empties both operands.
    pub fn clear(&mut self) {
        self.subject.clear();
        self.clip.clear();
    }

    /// Adds a loop to the subject.
    pub fn add_subject(&mut self, points: impl IntoIterator<Item = Point2>) {
        self.subject.push(points);
    }

    /// Adds a loop to the clip.
    pub fn add_clip(&mut self, points: impl IntoIterator<Item = Point2>) {
        self.clip.push(points);
    }

    /// Adds a loop to the clip in the reverse order of `points`: for a face
    /// whose loops run counter-clockwise about a normal opposite to the
    /// plane's.
    pub fn add_clip_reversed(&mut self, points: impl IntoIterator<Item = Point2>) {
        self.clip.push(points);
        if let Some(l) = self.clip.loops.get_mut(self.clip.used - 1) {
            l.reverse();
        }
    }

    /// The subject's loops as added, for tests on the operands (such as
    /// whether an edge of the result lies on the subject's boundary).
    pub fn subject_loops(&self) -> impl Iterator<Item = impl Iterator<Item = Point2> + '_> + '_ {
        self.subject
            .active()
            .iter()
            .map(|l| l.iter().map(|p| Point2::new(p[0], p[1])))
    }

    /// The clip's loops as added.
    pub fn clip_loops(&self) -> impl Iterator<Item = impl Iterator<Item = Point2> + '_> + '_ {
        self.clip
            .active()
            .iter()
            .map(|l| l.iter().map(|p| Point2::new(p[0], p[1])))
    }

    /// The pieces of subject ∩ clip, largest area first (ties in the
    /// library's order, which is deterministic). Empty if either operand is
    /// empty or has a coordinate that is not finite.
    pub fn intersect(&mut self) -> Vec<Region> {
        if self.subject.used == 0
            || self.clip.used == 0
            || !self.subject.all_finite()
            || !self.clip.all_finite()
        {
            return Vec::new();
        }
        let (subject, clip) = (self.subject.active(), self.clip.active());
        let overlay = match &mut self.overlay {
            Some(o) => {
                o.reinit_with_subj_and_clip(subject, clip);
                o
            }
            slot => slot.insert(FloatOverlay::with_subj_and_clip(subject, clip)),
        };
        let shapes = overlay.overlay(OverlayRule::Intersect, FillRule::NonZero);
        let mut regions: Vec<Region> = shapes
            .into_iter()
            .filter_map(|shape| {
                let mut loops = shape.into_iter();
                let outline: Vec<Point2> = loops
                    .next()?
                    .iter()
                    .map(|p| Point2::new(p[0], p[1]))
                    .collect();
                let (mut area, mut moment) = moments(&outline);
                let mut holes = 0;
                for hole in loops {
                    let h: Vec<Point2> = hole.iter().map(|p| Point2::new(p[0], p[1])).collect();
                    let (a, m) = moments(&h);
                    area += a;
                    moment += m;
                    holes += 1;
                }
                (area > 0.0).then(|| Region {
                    outline,
                    holes,
                    area,
                    centroid: Point2::from(moment / area),
                })
            })
            .collect();
        regions.sort_by(|a, b| b.area.total_cmp(&a.area));
        regions
    }
}

/// Signed area and first moment about the origin of a loop.
fn moments(points: &[Point2]) -> (f64, nalgebra::Vector2<f64>) {
    let (a, m) = area_moments(points);
    match points.first() {
        Some(o) => (a, m + o.coords * a),
        None => (0.0, nalgebra::Vector2::zeros()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point2> {
        vec![
            Point2::new(x0, y0),
            Point2::new(x1, y0),
            Point2::new(x1, y1),
            Point2::new(x0, y1),
        ]
    }

    #[test]
    fn overlap_of_squares_with_a_hole() {
        let mut x = Intersector::new();
        x.add_subject(rect(0.0, 0.0, 10.0, 10.0));
        let mut hole = rect(4.0, 4.0, 6.0, 6.0);
        hole.reverse();
        x.add_subject(hole);
        x.add_clip(rect(2.0, 2.0, 8.0, 8.0));
        let r = x.intersect();
        assert_eq!(r.len(), 1);
        assert!((r[0].area - 32.0).abs() < 1e-6, "{}", r[0].area);
        assert_eq!(r[0].holes, 1);
        assert!((r[0].centroid - Point2::new(5.0, 5.0)).norm() < 1e-6);
        // Reuse: touching along an edge only gives nothing.
        x.clear();
        x.add_subject(rect(0.0, 0.0, 1.0, 1.0));
        x.add_clip(rect(1.0, 0.0, 2.0, 1.0));
        assert!(x.intersect().is_empty());
        x.clear();
        x.add_subject([
            Point2::new(f64::NAN, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(0.0, 1.0),
        ]);
        x.add_clip(rect(0.0, 0.0, 1.0, 1.0));
        assert!(x.intersect().is_empty());
    }

    #[test]
    fn disjoint_pieces_come_largest_first() {
        let mut x = Intersector::new();
        x.add_subject(rect(0.0, 0.0, 10.0, 1.0));
        x.add_clip(rect(1.0, -1.0, 2.0, 2.0));
        x.add_clip(rect(5.0, -1.0, 8.0, 2.0));
        let r = x.intersect();
        assert_eq!(r.len(), 2);
        assert!((r[0].area - 3.0).abs() < 1e-6 && (r[1].area - 1.0).abs() < 1e-6);
    }
}
