//! Choosing among candidate insertion vectors: evaluate each candidate's
//! true margins against every inequality constraint and keep the best, with
//! a deterministic tie-break.

use std::cmp::Ordering;
use std::f64::consts::PI;

use super::constraint::Cap;
use super::margin::{COS_SLACK, Insertion, TIE, TOLERANCE};
use super::sphere::{coords, dot3};
use crate::geometry::Vector3;

/// Keeps the best candidate seen so far.
///
/// Order of preference: larger margin (beyond [`TIE`]); then the larger
/// sorted vector of all margins (leximin: the second-nearest boundary as far
/// as possible, and so on), so that among equally good vectors the one
/// deepest inside the insertion domain wins; then the most upward vector
/// (largest z, then x, then y, rounded to 1e-9); then the exact bits.
/// Identical inputs offer identical candidates in identical order, so the
/// answer is bit-for-bit reproducible.
pub(crate) struct Selector<'a> {
    caps: &'a [Cap],
    axes: Vec<[f64; 3]>,
    /// Evaluation order of `caps`: the cap that rejected the last candidate is
    /// tried first. Only speed depends on it; the minimum does not.
    order: Vec<usize>,
    /// `cos(radius − threshold)` per cap, for `limits_for`: a candidate with
    /// a smaller cosine to the axis is below the threshold, found with one
    /// dot product instead of an atan2.
    limits: Vec<f64>,
    limits_for: f64,
    best: Option<Best>,
}

struct Best {
    vector: Vector3,
    margin: f64,
    /// All margins, ascending; computed on the first tie.
    sorted: Option<Vec<f64>>,
}

impl<'a> Selector<'a> {
    /// A selector scoring candidates against `caps` (all the inequality
    /// constraints of the step, duplicates included).
    pub fn new(caps: &'a [Cap]) -> Selector<'a> {
        Selector {
            caps,
            axes: caps.iter().map(|c| coords(&c.axis)).collect(),
            order: (0..caps.len()).collect(),
            limits: vec![0.0; caps.len()],
            limits_for: f64::NAN,
            best: None,
        }
    }

    /// The margin a candidate needs to matter: within [`TIE`] of the best so
    /// far, and feasible within [`TOLERANCE`]. Candidate generators prune with
    /// it.
    pub fn threshold(&self) -> f64 {
        match &self.best {
            Some(b) => (b.margin - TIE).max(-TOLERANCE),
            None => -TOLERANCE,
        }
    }

    /// Scores unit `v` and keeps it if it beats the best so far. Ignores
    /// non-finite vectors.
    pub fn offer(&mut self, v: Vector3) {
        if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
            return;
        }
        let threshold = self.threshold();
        if threshold.to_bits() != self.limits_for.to_bits() {
            for (limit, cap) in self.limits.iter_mut().zip(self.caps) {
                let room = cap.radius - threshold;
                // The slack keeps the test conservative: near room = 0 the
                // cosine is flat, and a dot product's rounding error would
                // otherwise reject a cap's own centre.
                *limit = if room >= PI {
                    -2.0
                } else if room < 0.0 {
                    2.0
                } else {
                    room.cos() - COS_SLACK
                };
            }
            self.limits_for = threshold;
        }
        let c = coords(&v);
        for pos in 0..self.order.len() {
            let k = self.order[pos];
            if dot3(&c, &self.axes[k]) < self.limits[k] {
                self.order[..=pos].rotate_right(1);
                return;
            }
        }
        // No inequality at all: nothing bounds v, and π is the largest
        // angular distance on the sphere.
        let margin = self
            .caps
            .iter()
            .map(|cap| cap.margin(&v))
            .fold(PI, f64::min);
        // The cosine test may pass a candidate a rounding error below.
        if margin < threshold {
            return;
        }
        let wins = match &mut self.best {
            None => true,
            Some(best) => {
                if margin > best.margin + TIE {
                    true
                } else if margin < best.margin - TIE {
                    false
                } else {
                    let caps = self.caps;
                    let theirs = best
                        .sorted
                        .get_or_insert_with(|| sorted_margins(caps, &best.vector));
                    let ours = sorted_margins(caps, &v);
                    tie_break(&ours, &v, theirs, &best.vector) == Ordering::Greater
                }
            }
        };
        if wins {
            self.best = Some(Best {
                vector: v,
                margin,
                sorted: None,
            });
        }
    }

    /// The best candidate, if any was feasible. A margin within the tolerance
    /// below zero is reported as 0: the domain only touches its boundary.
    pub fn finish(self) -> Option<Insertion> {
        self.best.map(|b| Insertion {
            vector: b.vector,
            margin: if b.margin <= 0.0 { 0.0 } else { b.margin },
        })
    }
}

fn sorted_margins(caps: &[Cap], v: &Vector3) -> Vec<f64> {
    let mut m: Vec<f64> = caps.iter().map(|c| c.margin(v)).collect();
    m.sort_by(f64::total_cmp);
    m
}

/// Compares two tied candidates (see [`Selector`]).
fn tie_break(ma: &[f64], a: &Vector3, mb: &[f64], b: &Vector3) -> Ordering {
    for (x, y) in ma.iter().zip(mb) {
        if x - y > TIE {
            return Ordering::Greater;
        }
        if y - x > TIE {
            return Ordering::Less;
        }
    }
    let key = |v: &Vector3| [v.z, v.x, v.y];
    let round = |x: f64| (x * 1e9).round();
    for (x, y) in key(a).into_iter().zip(key(b)) {
        match round(x).total_cmp(&round(y)) {
            Ordering::Equal => {}
            other => return other,
        }
    }
    for (x, y) in key(a).into_iter().zip(key(b)) {
        match x.total_cmp(&y) {
            Ordering::Equal => {}
            other => return other,
        }
    }
    Ordering::Equal
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn ties_prefer_the_deeper_then_the_upward_vector() {
        let caps = [
            Cap {
                axis: Vector3::z(),
                radius: FRAC_PI_2,
            },
            Cap {
                axis: -Vector3::z(),
                radius: FRAC_PI_2,
            },
            Cap {
                axis: Vector3::x(),
                radius: FRAC_PI_2,
            },
        ];
        let mut s = Selector::new(&caps);
        s.offer(Vector3::y());
        s.offer(Vector3::x());
        s.offer(-Vector3::y());
        let best = s.finish().expect("the equator is feasible");
        assert_eq!(best.vector, Vector3::x());
        assert_eq!(best.margin, 0.0);
    }

    #[test]
    fn a_cap_centre_is_not_rejected_by_rounding() {
        // |a|² rounds below 1 for this axis, so a bare cosine test would
        // reject a itself once the threshold is just below its radius.
        let a = Vector3::new(1.0, 1.0, 7.0).normalize();
        assert!(dot3(&coords(&a), &coords(&a)) < 1.0);
        let caps = [Cap {
            axis: a,
            radius: 0.5,
        }];
        let mut s = Selector::new(&caps);
        let near = (a + Vector3::new(1e-9, 0.0, 0.0)).normalize();
        s.offer(near);
        s.offer(a);
        assert_eq!(s.finish().map(|b| b.vector), Some(a));
    }

    #[test]
    fn infeasible_candidates_are_dropped() {
        let caps = [Cap {
            axis: Vector3::z(),
            radius: 0.1,
        }];
        let mut s = Selector::new(&caps);
        s.offer(Vector3::x());
        s.offer(Vector3::new(f64::NAN, 0.0, 0.0));
        assert!(s.finish().is_none());
    }
}
