//! Broad phase: the pairs of plates whose boxes, grown by the distance
//! tolerance, overlap. Only those can be in contact (a gap within the
//! tolerance still overlaps), and a bounding-volume tree finds them without
//! testing every pair, the n² cost the paper names as its bottleneck
//! (section 6.4).

use super::faces::Prepared;
use crate::geometry::bridge::{Bounds, BoxTree};

/// Candidate pairs `(i, j)`, `i < j`, sorted, over the plates that were
/// prepared (degenerate ones are not in the tree).
pub(super) fn candidate_pairs(
    plates: &[Option<Prepared<'_>>],
    distance: f64,
) -> Vec<(usize, usize)> {
    // Grown by the whole tolerance on each side: a superset of the pairs
    // within `distance`, and robust to a negative or NaN tolerance (no growth).
    let grow = if distance.is_finite() && distance > 0.0 {
        distance
    } else {
        0.0
    };
    let ids: Vec<usize> = (0..plates.len()).filter(|&i| plates[i].is_some()).collect();
    let boxes: Vec<Bounds> = ids
        .iter()
        .filter_map(|&i| plates[i].as_ref().map(|p| p.bounds.inflated(grow)))
        .collect();
    let tree = BoxTree::new(&boxes);
    let mut pairs: Vec<(usize, usize)> = tree
        .overlapping_pairs()
        .into_iter()
        .map(|(x, y)| (ids[x], ids[y]))
        .collect();
    // `ids` is increasing, so the mapped pairs keep `i < j` and their order.
    debug_assert!(pairs.windows(2).all(|w| w[0] < w[1]));
    pairs.dedup();
    pairs
}
