//! Branch and bound over a fixed subdivision of the sphere (or of a great
//! circle), used only to prune the enumeration of triples (or pairs): the
//! solver's answer is always an exact candidate point, never a cell.
//!
//! Each cell is known by a bounding cap (centre `c`, radius `ρ`). Margins are
//! 1-Lipschitz in angle, so over the cell every `fₖ` lies within `ρ` of
//! `fₖ(c)`: the best margin in the cell is at most `U = minₖ fₖ(c) + ρ`, and a
//! cap can only be the smallest somewhere in it if `fₖ(c) − ρ ≤ U`. A cell
//! with `U` below the selector's threshold cannot hold a better insertion
//! vector and is dropped; one with few relevant caps is a leaf. The optimum
//! lies in some leaf, and its active caps are relevant there, so enumerating
//! the relevant combinations of every leaf loses nothing.
//!
//! This is not sampling: no cell centre is ever an answer, and a cell is only
//! dropped when it provably cannot hold one.

use std::f64::consts::{FRAC_PI_4, PI};

use super::constraint::Cap;
use super::margin::TIE;
use super::select::Selector;
use super::sphere::{angle3, coords, dot3};

/// Below this radius a cell is a leaf whatever its relevant set (caps tied at
/// one point, e.g. a symmetric fan of hemispheres, never separate).
const MIN_RADIUS: f64 = 1e-6;
/// Up to this many caps, every combination is tried directly (28 pairs, 56
/// triples).
const DIRECT: usize = 8;
/// Cells examined before giving up on pruning (see `for_each_leaf`); typical
/// steps need a few hundred.
const CELL_BUDGET: usize = 20_000;
/// Rounding slack added to every cell's radius.
const RADIUS_SLACK: f64 = 1e-12;

/// A cell: a square `[s0, s1] × [t0, t1]` of a cube face (gnomonic, so its
/// edges are great-circle arcs and it is convex), or an arc `[s0, s1]` of
/// angles on a great circle.
#[derive(Clone, Copy)]
struct Cell {
    face: usize,
    s0: f64,
    s1: f64,
    t0: f64,
    t1: f64,
}

/// Where the cells live.
pub(crate) enum Space {
    /// The whole sphere, as the six faces of a cube.
    Sphere,
    /// The great circle `e1 cos θ + e2 sin θ` (orthonormal coordinates).
    Circle { e1: [f64; 3], e2: [f64; 3] },
}

/// The cube faces as (normal, u, v), in plain coordinates: cell bounds are
/// the inner loop of the branch and bound.
const FACES: [[[f64; 3]; 3]; 6] = {
    let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let (nx, ny, nz) = ([-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]);
    [
        [z, x, y],
        [nz, x, y],
        [x, y, z],
        [nx, y, z],
        [y, z, x],
        [ny, z, x],
    ]
};

/// The unit vector towards face point `(s, t)`, `s, t ∈ [−1, 1]`.
fn face_point(face: &[[f64; 3]; 3], s: f64, t: f64) -> [f64; 3] {
    let [n, u, v] = face;
    let p = [0, 1, 2].map(|i| n[i] + u[i] * s + v[i] * t);
    // |p| ≥ 1: the face is tangent to the unit sphere.
    let len = dot3(&p, &p).sqrt();
    p.map(|x| x / len)
}

impl Space {
    fn roots(&self) -> Vec<Cell> {
        match self {
            Space::Sphere => (0..6)
                .map(|face| Cell {
                    face,
                    s0: -1.0,
                    s1: 1.0,
                    t0: -1.0,
                    t1: 1.0,
                })
                .collect(),
            Space::Circle { .. } => (0..8)
                .map(|i| Cell {
                    face: 0,
                    s0: i as f64 * FRAC_PI_4,
                    s1: (i + 1) as f64 * FRAC_PI_4,
                    t0: 0.0,
                    t1: 0.0,
                })
                .collect(),
        }
    }

    fn split(&self, c: &Cell) -> Vec<Cell> {
        let sm = 0.5 * (c.s0 + c.s1);
        match self {
            Space::Sphere => {
                let tm = 0.5 * (c.t0 + c.t1);
                [(c.s0, sm), (sm, c.s1)]
                    .into_iter()
                    .flat_map(|(s0, s1)| {
                        [(c.t0, tm), (tm, c.t1)].map(|(t0, t1)| Cell {
                            face: c.face,
                            s0,
                            s1,
                            t0,
                            t1,
                        })
                    })
                    .collect()
            }
            Space::Circle { .. } => vec![Cell { s1: sm, ..*c }, Cell { s0: sm, ..*c }],
        }
    }

    /// Centre and radius of a cap containing the cell.
    fn bounds(&self, c: &Cell) -> Option<([f64; 3], f64)> {
        match self {
            Space::Sphere => {
                let face = FACES.get(c.face)?;
                let centre = face_point(face, 0.5 * (c.s0 + c.s1), 0.5 * (c.t0 + c.t1));
                let mut radius: f64 = 0.0;
                for (s, t) in [(c.s0, c.t0), (c.s0, c.t1), (c.s1, c.t0), (c.s1, c.t1)] {
                    radius = radius.max(angle3(&centre, &face_point(face, s, t)));
                }
                Some((centre, radius + RADIUS_SLACK))
            }
            Space::Circle { e1, e2 } => {
                let m = 0.5 * (c.s0 + c.s1);
                let (cos, sin) = (m.cos(), m.sin());
                let centre = [0, 1, 2].map(|i| e1[i] * cos + e2[i] * sin);
                Some((centre, 0.5 * (c.s1 - c.s0) + RADIUS_SLACK))
            }
        }
    }
}

#[cfg(test)]
thread_local! {
    /// Tests switch the branch and bound off to compare it with trying every
    /// combination.
    pub(crate) static EXHAUSTIVE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

#[cfg(test)]
fn exhaustive() -> bool {
    EXHAUSTIVE.with(|e| e.get())
}

#[cfg(not(test))]
fn exhaustive() -> bool {
    false
}

/// A cell that survived, with its relevant caps and its bound.
struct Assessed {
    cell: Cell,
    radius: f64,
    relevant: Vec<usize>,
    bound: f64,
}

fn assess(
    space: &Space,
    cell: Cell,
    caps: &[Cap],
    axes: &[[f64; 3]],
    parent: &[usize],
    threshold: f64,
) -> Option<Assessed> {
    let (centre, radius) = space.bounds(&cell)?;
    let values: Vec<f64> = parent
        .iter()
        .map(|&k| caps[k].radius - angle3(&centre, &axes[k]))
        .collect();
    let bound = values.iter().fold(PI, |m, &f| m.min(f)) + radius;
    if bound < threshold {
        return None;
    }
    let relevant = parent
        .iter()
        .zip(&values)
        .filter(|&(_, &f)| f - radius <= bound + TIE)
        .map(|(&k, _)| k)
        .collect();
    Some(Assessed {
        cell,
        radius,
        relevant,
        bound,
    })
}

/// Calls `leaf` with the relevant caps (ascending indices into `caps`) of
/// every leaf cell of `space`: a cell where at most `leaf_size` caps are
/// relevant, or one too small to split. Leaves are visited depth first, most
/// promising cell first, so that good candidates raise the threshold early;
/// the same set may come more than once, from neighbouring cells.
pub(crate) fn for_each_leaf(
    space: &Space,
    caps: &[Cap],
    leaf_size: usize,
    sel: &mut Selector,
    mut leaf: impl FnMut(&[usize], &mut Selector),
) {
    let all: Vec<usize> = (0..caps.len()).collect();
    // So few caps that bounding cells would cost more than trying every
    // combination of them.
    if caps.len() <= DIRECT || exhaustive() {
        leaf(&all, sel);
        return;
    }
    let axes: Vec<[f64; 3]> = caps.iter().map(|c| coords(&c.axis)).collect();
    let mut stack: Vec<Assessed> = Vec::new();
    let push_sorted = |stack: &mut Vec<Assessed>, mut cells: Vec<Assessed>| {
        // Ascending, so that the best bound is popped first.
        cells.sort_by(|a, b| a.bound.total_cmp(&b.bound));
        stack.extend(cells);
    };
    let roots = space
        .roots()
        .into_iter()
        .filter_map(|c| assess(space, c, caps, &axes, &all, sel.threshold()))
        .collect();
    push_sorted(&mut stack, roots);
    let mut budget = CELL_BUDGET;
    while let Some(a) = stack.pop() {
        if budget == 0 {
            // A pathological input (caps tied along a whole curve) would split
            // cells down to MIN_RADIUS all along it. Trying every
            // combination instead stays exact and bounded.
            leaf(&all, sel);
            return;
        }
        budget -= 1;
        // Fewer than two relevant caps: only single candidates, offered
        // elsewhere.
        if a.bound < sel.threshold() || a.relevant.len() < 2 {
            continue;
        }
        if a.relevant.len() > leaf_size && a.radius >= MIN_RADIUS {
            let t = sel.threshold();
            let children = space
                .split(&a.cell)
                .into_iter()
                .filter_map(|c| assess(space, c, caps, &axes, &a.relevant, t))
                .collect();
            push_sorted(&mut stack, children);
            continue;
        }
        leaf(&a.relevant, sel);
    }
}

/// Calls `f` with every `size`-element sub-list of `items`, in order.
pub(crate) fn for_each_combination(items: &[usize], size: usize, f: &mut impl FnMut(&[usize])) {
    fn go(
        items: &[usize],
        size: usize,
        start: usize,
        acc: &mut Vec<usize>,
        f: &mut impl FnMut(&[usize]),
    ) {
        if acc.len() == size {
            f(acc);
            return;
        }
        for i in start..items.len() {
            acc.push(items[i]);
            go(items, size, i + 1, acc, f);
            acc.pop();
        }
    }
    go(items, size, 0, &mut Vec::with_capacity(size), f);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_in_order() {
        let mut out = Vec::new();
        for_each_combination(&[1, 4, 6, 9], 3, &mut |c| out.push(c.to_vec()));
        assert_eq!(
            out,
            vec![vec![1, 4, 6], vec![1, 4, 9], vec![1, 6, 9], vec![4, 6, 9]]
        );
    }

    #[test]
    fn cells_cover_their_corners() {
        let space = Space::Sphere;
        for root in space.roots() {
            let (c, r) = space.bounds(&root).expect("cube faces are valid");
            // A face's corner is at atan(√2) from its centre.
            assert!((r - 2f64.sqrt().atan()).abs() < 1e-9, "{c:?} {r}");
        }
    }
}
