//! Side edges: each top vertex joined to exactly one bottom vertex, and the
//! loops that follows (step 6 of the module above; paper, section 3.1 (3)).

use super::{Solid, err};
use crate::diagnostics::code;
use crate::model::plate::{HoleLoops, Loops, PlateError};

/// Pairs each top loop with the bottom loop its side edges reach (P0405).
pub(super) fn match_loops(
    s: &Solid,
    region_of: &[usize],
    top: &[Vec<usize>],
    bottom: &[Vec<usize>],
) -> Result<Loops, PlateError> {
    let nv = s.pts.len();
    const NONE: u8 = 0;
    const TOP: u8 = 1;
    const BOTTOM: u8 = 2;
    let mut side = vec![NONE; nv];
    for &v in top.iter().flatten() {
        side[v] = TOP;
    }
    for &v in bottom.iter().flatten() {
        if side[v] == TOP {
            return Err(err(
                code::DEGENERATE_PLATE,
                format!(
                    "{} of {} is on both the top and the bottom face",
                    s.vertex(v),
                    s.label
                ),
            ));
        }
        side[v] = BOTTOM;
    }
    // A vertex on neither face must be inside one face (all its faces in
    // one region), e.g. an extra point of a triangulation.
    let mut region_at = vec![usize::MAX; nv];
    for (f, face) in s.faces.iter().enumerate() {
        for &v in &face.v {
            if side[v] == NONE {
                if region_at[v] == usize::MAX {
                    region_at[v] = region_of[f];
                } else if region_at[v] != region_of[f] {
                    return Err(err(
                        code::VERTEX_CORRESPONDENCE,
                        format!(
                            "{} of {} lies on an edge between side faces but on neither the top nor the bottom face; each side edge must join a top vertex to a bottom vertex",
                            s.vertex(v),
                            s.label
                        ),
                    ));
                }
            }
        }
    }
    // Side edges: top–bottom edges between two different plate faces.
    let mut partner: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for &(a, b) in s.edges.keys() {
        let pair = (side[a], side[b]);
        let crosses = pair == (TOP, BOTTOM) || pair == (BOTTOM, TOP);
        if crosses && region_of[s.edges[&(a, b)][0]] != region_of[s.across(a, b)] {
            // Each undirected edge is seen twice; record it from its top end.
            if side[a] == TOP {
                partner[a].push(b);
                partner[b].push(a);
            }
        }
    }
    for &v in top.iter().chain(bottom).flatten() {
        if partner[v].len() != 1 {
            let (this, other) = if side[v] == TOP {
                ("top", "bottom")
            } else {
                ("bottom", "top")
            };
            return Err(err(
                code::VERTEX_CORRESPONDENCE,
                format!(
                    "{this} {} of {} is joined to {} {other} vertices by side edges; it must be joined to exactly one",
                    s.vertex(v),
                    s.label,
                    partner[v].len()
                ),
            ));
        }
    }
    let mut bottom_next = vec![usize::MAX; nv];
    for ring in bottom {
        for k in 0..ring.len() {
            bottom_next[ring[k]] = ring[(k + 1) % ring.len()];
        }
    }
    let mut pairs = Vec::with_capacity(top.len());
    for ring in top {
        let below: Vec<usize> = ring.iter().map(|&t| partner[t][0]).collect();
        for k in 0..ring.len() {
            let j = (k + 1) % ring.len();
            // The bottom boundary runs the other way round (its outward
            // normal is opposite), so the partner of the next top vertex
            // comes just before.
            if bottom_next[below[j]] != below[k] {
                return Err(err(
                    code::VERTEX_CORRESPONDENCE,
                    format!(
                        "the side edges of {} from top {} and top {} do not reach consecutive bottom vertices",
                        s.label,
                        s.vertex(ring[k]),
                        s.vertex(ring[j])
                    ),
                ));
            }
        }
        let p = |l: &[usize]| l.iter().map(|&i| s.pts[i]).collect::<Vec<_>>();
        pairs.push((p(ring), p(&below)));
    }
    let mut pairs = pairs.into_iter();
    let (top, bottom) = pairs.next().expect("invariant: a top face has one outline");
    Ok(Loops {
        top,
        bottom,
        holes: pairs
            .map(|(top, bottom)| HoleLoops { top, bottom })
            .collect(),
    })
}
