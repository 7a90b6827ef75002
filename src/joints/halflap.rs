//! The half-lap joint of two intersecting plates (paper section 5.1,
//! Fig. 15): each plate gets a slot as wide as the other plate is thick,
//! so that the two slide into each other along their crossing line, as in
//! an egg-crate (waffle). The paper builds it with solid Booleans; here it
//! is exact contour geometry: each slot is a notch in its plate's outline.
//!
//! Construction, with `L` the crossing line (the contact's `line`, the
//! intersection of the two mid-planes, oriented `a.normal × b.normal`):
//!
//! 1. The insertion must run along `L` (within `tolerance.angle`), the only
//!    direction along which two slotted plates slide; otherwise P0607.
//! 2. The *crossing segment* `[t_lo, t_hi]` is the part of `L` inside both
//!    plates' mid-plane sections (the one through the contact's centre).
//! 3. Each plate's slot opens towards the side it leads with as it travels
//!    relative to the other (`ctx.travel(p)`, `±L`): the moving plate is cut
//!    from the end it leads with, the fixed plate from the other end.
//! 4. The *split plane* `Π` is perpendicular to `L` through
//!    `t_s = t_first + depth·(t_other − t_first)`, `t_first` the end of the
//!    segment where the slot of the first plate (`ctx.first`, the first
//!    of `contact(A, B)` as written) opens: the first plate takes
//!    `depth` of the crossing, the other plate the rest, and both slot
//!    floors lie in `Π`. A plate whose share is empty (`depth` 0 or 1) is
//!    not cut.
//! 5. The slot in plate `P` (the other plate `Q`) runs through `P`'s whole
//!    thickness between `Q`'s two face planes, each moved out by
//!    `clearance/2`, from `Π` to `P`'s outline: on each face of `P`, its
//!    two walls are the lines `Q_face ∩ P_face` (parallel to `L`), their
//!    floor points `Q_face ∩ P_face ∩ Π`, their entry points where the walls
//!    leave `P`'s outline. Both walls must leave through the same side, on
//!    the top and on the bottom (else P0605: the slot would leave across a
//!    corner), and the floor must lie inside `P` (else `Q` cuts `P` in two,
//!    P0605).
//! 6. Guiding slope (Fig. 15), when `slope > 0`: the mouth is chamfered in
//!    `P`'s plane. Over the length `h_c = min(t_Q, ℓ/2)` from the entry,
//!    with `t_Q` the thickness of `Q` and `ℓ` the shortest of the slot's
//!    four walls (entry to floor, along `L`), each wall opens outwards by
//!    `slope`, so that the mouth is `2·h_c·tan(slope)` wider across `L`. A
//!    wall's chamfer starts at the plane perpendicular to `L` lying `h_c`
//!    inside the nearer of its top and bottom entries; its face is the
//!    plane through that hinge line and the direction at `slope` from `L`
//!    in `P`'s plane, so that its top and bottom traces are parallel and the
//!    face is planar. The new entries lie on the same side of `P`; a mouth
//!    that runs past the side's ends is P0601.
//!
//! Results: each slot as a solid subtracted from its plate and as an
//! outline edit (`entry, [hinge,] floor, floor, [hinge,] entry`, top and
//! bottom points in pairs, in the loop's running order). Nothing is added.
//! Messages name the plates by their role in the step (moving, fixed).

use crate::diagnostics::code;
use crate::geometry::intersect::point_ring_distance;
use crate::geometry::polygon::contains;
use crate::geometry::{Frame, Plane, Point2, Point3, Vector3, vector_text};
use crate::model::joint_params::{HalflapNames, HalflapParams};
use crate::model::{JointKind, PlateGeometry, PlateId};
use crate::topology::ContactGeometry;

use super::construct::{offset, three_planes};
use super::{ContourEdit, JointContext, JointError, JointGeometry, Solid};

/// The parameters' names, for the diagnostics that blame one.
const NAME: HalflapNames = HalflapParams::NAME;

/// How far (mm) a slot's floor must lie inside its plate's outline.
const INSIDE: f64 = 1e-6;

/// Tolerance on edge parameters (fraction of an edge) for a wall leaving
/// the outline through a vertex.
const AT_VERTEX: f64 = 1e-9;

/// Builds the half-lap joint of an `intersecting` contact.
pub fn generate(ctx: &JointContext) -> Result<JointGeometry, JointError> {
    let contact = ctx.contact;
    let ContactGeometry::Intersecting { line } = contact.geometry else {
        return Err(JointError::new(
            code::DEGENERATE_JOINT,
            format!(
                "a half-lap joins crossing plates, and these meet `{}`",
                contact.kind.as_str()
            ),
        )
        .note(format!(
            "use the joint of `{}` contacts, `{}`",
            contact.kind.as_str(),
            contact.kind.default_joint().as_str()
        )));
    };
    let line = line.try_normalize(1e-12).ok_or_else(|| {
        JointError::new(
            code::DEGENERATE_JOINT,
            "the plates cross but their crossing line is undefined (parallel plates)",
        )
    })?;

    // The slots slide along the crossing line: no other insertion is possible.
    let along = ctx.insertion.dot(&line);
    let off = along.abs().clamp(0.0, 1.0).acos();
    if off > ctx.tolerance.angle {
        return Err(JointError::new(
            code::INSERTION_NOT_FOLLOWED,
            format!(
                "the step inserts along {}, {:.1}° off the crossing line {}; a half-lap slides only along the crossing line",
                vector_text(&ctx.insertion),
                off.to_degrees(),
                vector_text(&line)
            ),
        )
        .note(
            "leave the step's insertion to its default (the crossing line), or constrain it to the crossing line's direction",
        ));
    }

    // Fig. 15's parameters (their ranges are the schema's).
    let HalflapParams {
        depth,
        slope,
        clearance,
    } = HalflapParams::from_checked(&ctx.joint.args);

    let (origin, lo, hi) = crossing_segment(ctx, &line)?;
    // Each plate's slot opens towards the side it leads with.
    let opens_high = |p: PlateId| ctx.travel(p).dot(&line) > 0.0;
    let end = |p: PlateId| if opens_high(p) { hi } else { lo };
    let first = ctx.first;
    let second = ctx.other(first);
    // Fig. 15: the first plate is cut `depth` of the crossing deep from its
    // open end, the other plate the rest; both floors lie in the split plane.
    let split_t = end(first) + depth * (end(second) - end(first));
    let split = Plane {
        origin: origin + line * split_t,
        normal: line,
    };
    let length = hi - lo;

    let mut geometry = JointGeometry::new(JointKind::Halflap);
    for (p, share) in [(first, depth), (second, 1.0 - depth)] {
        if share * length <= INSIDE {
            continue;
        }
        // A slot shallower than the distance tolerance is below the model's
        // resolution (plates that close count as touching): no tool cuts
        // it and no mesh holds it, so `depth: 0.999999` is refused here
        // rather than failing in meshing (issue 14).
        let tol = ctx.tolerance.distance;
        if share * length < tol {
            return Err(JointError::new(
                code::DEGENERATE_JOINT,
                format!(
                    "`depth` {depth} leaves {} a slot {:.2e} mm deep, under the distance tolerance of {tol} mm",
                    label(ctx, p),
                    share * length
                ),
            )
            .at(NAME.depth)
            .note(format!(
                "write `depth: 0` or `depth: 1` to leave one plate uncut, or a depth that gives each plate a slot of {tol} mm or more of the {length:.1} mm crossing"
            )));
        }
        let open = if opens_high(p) { line } else { -line };
        let s = slot(
            ctx,
            p,
            &Cut {
                split,
                open,
                clearance,
                slope,
                depth,
                share_length: share * length,
            },
        )?;
        geometry.subtract.push((p, s.solid));
        geometry.edits.push((
            p,
            ContourEdit::Outline {
                side: s.side,
                points: s.points,
            },
        ));
    }
    Ok(geometry)
}

/// A plate of the contact named for messages, by its role in the step
/// (unambiguous whichever order the contact was written in).
fn label(ctx: &JointContext, p: PlateId) -> &'static str {
    if p == ctx.moving {
        "the moving plate"
    } else {
        "the fixed plate"
    }
}

fn cross2(a: &nalgebra::Vector2<f64>, b: &nalgebra::Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The mid-plane of a plate.
fn mid_plane(g: &PlateGeometry) -> Plane {
    Plane {
        origin: Point3::from((g.top_plane.origin.coords + g.bottom_plane.origin.coords) / 2.0),
        normal: g.normal,
    }
}

/// The crossing segment (step 2): a point `origin` of the crossing line
/// and the parameters `(t_lo, t_hi)` along `line` from it of the part of
/// the line inside both plates' mid-plane sections (the piece nearest the
/// contact's centre when there are several).
fn crossing_segment(ctx: &JointContext, line: &Vector3) -> Result<(Point3, f64, f64), JointError> {
    let degenerate = || {
        JointError::new(
            code::DEGENERATE_JOINT,
            "the crossing line of the two plates lies outside one of them",
        )
    };
    let through = Plane {
        origin: ctx.contact.center,
        normal: *line,
    };
    let origin =
        three_planes(&mid_plane(ctx.a), &mid_plane(ctx.b), &through).ok_or_else(degenerate)?;
    let ia = line_intervals(ctx.a, &origin, line).ok_or_else(degenerate)?;
    let ib = line_intervals(ctx.b, &origin, line).ok_or_else(degenerate)?;
    let mut best: Option<(f64, f64, f64)> = None;
    for &(a0, a1) in &ia {
        for &(b0, b1) in &ib {
            let (lo, hi) = (a0.max(b0), a1.min(b1));
            if hi - lo <= INSIDE {
                continue;
            }
            // Distance of the contact's centre (t = 0) from the interval.
            let miss = if lo <= 0.0 && 0.0 <= hi {
                0.0
            } else {
                lo.abs().min(hi.abs())
            };
            if best.is_none_or(|(m, _, _)| miss < m) {
                best = Some((miss, lo, hi));
            }
        }
    }
    let (_, lo, hi) = best.ok_or_else(degenerate)?;
    Ok((origin, lo, hi))
}

/// The intervals of the line `origin + t·line` (in the plate's mid-plane)
/// inside the plate's mid-plane section, holes excluded.
fn line_intervals(g: &PlateGeometry, origin: &Point3, line: &Vector3) -> Option<Vec<(f64, f64)>> {
    let frame = Frame::from_z(*origin, g.normal)?;
    let d = nalgebra::Vector2::new(line.dot(&frame.x), line.dot(&frame.y)).try_normalize(1e-12)?;
    let mid = |top: &[Point3], bottom: &[Point3]| -> Vec<Point2> {
        top.iter()
            .zip(bottom)
            .map(|(t, b)| frame.to_plane(&Point3::from((t.coords + b.coords) / 2.0)))
            .collect()
    };
    let rings = std::iter::once(mid(&g.top, &g.bottom))
        .chain(g.holes.iter().map(|h| mid(&h.top, &h.bottom)));
    let mut ts = Vec::new();
    for ring in rings {
        let n = ring.len();
        for i in 0..n {
            let (p, q) = (ring[i].coords, ring[(i + 1) % n].coords);
            let (dp, dq) = (cross2(&d, &p), cross2(&d, &q));
            if (dp > 0.0) != (dq > 0.0) {
                let x = p + (q - p) * (dp / (dp - dq));
                ts.push(x.dot(&d));
            }
        }
    }
    ts.sort_by(f64::total_cmp);
    Some(ts.chunks_exact(2).map(|c| (c[0], c[1])).collect())
}

/// What one slot is cut to.
struct Cut {
    /// The split plane `Π` (normal along the crossing line).
    split: Plane,
    /// The unit direction along the crossing line towards the slot's mouth.
    open: Vector3,
    clearance: f64,
    slope: f64,
    /// The joint's `depth`, for messages.
    depth: f64,
    /// The slot's share of the crossing segment, mm, for messages.
    share_length: f64,
}

/// One plate's slot.
struct Slot {
    side: usize,
    points: Vec<(Point3, Point3)>,
    solid: Solid,
}

/// A face of a plate projected into the plate's frame.
struct Face<'a> {
    plane: Plane,
    outline: &'a [Point3],
    outline2: Vec<Point2>,
    holes2: Vec<Vec<Point2>>,
}

/// Where a ray leaves a face's outline.
enum Exit {
    /// Through these sides (two when through a vertex).
    Sides(Vec<usize>),
    /// It runs into a hole first.
    Hole,
    /// It never leaves (cannot happen from inside a closed outline).
    None,
}

/// Intersection of the ray `o + r·u` with segment `a b`: `(r, s)`, `s` the
/// parameter along the segment; `None` when parallel.
fn ray_segment(
    o: &Point2,
    u: &nalgebra::Vector2<f64>,
    a: &Point2,
    b: &Point2,
) -> Option<(f64, f64)> {
    let e = b - a;
    let den = cross2(u, &e);
    if den.abs() <= 1e-12 * e.norm() {
        return None;
    }
    let w = a - o;
    Some((cross2(&w, &e) / den, cross2(&w, u) / den))
}

fn exit(face: &Face, o: &Point2, u: &nalgebra::Vector2<f64>) -> Exit {
    let hits = |ring: &[Point2]| -> Vec<(f64, usize)> {
        let n = ring.len();
        (0..n)
            .filter_map(|i| {
                let (r, s) = ray_segment(o, u, &ring[i], &ring[(i + 1) % n])?;
                (r > 0.0 && (-AT_VERTEX..=1.0 + AT_VERTEX).contains(&s)).then_some((r, i))
            })
            .collect()
    };
    let outer = hits(&face.outline2);
    let Some(r) = outer.iter().map(|h| h.0).min_by(f64::total_cmp) else {
        return Exit::None;
    };
    if face
        .holes2
        .iter()
        .flat_map(|h| hits(h))
        .any(|(rh, _)| rh < r)
    {
        return Exit::Hole;
    }
    let reach = 1e-9 * r.max(1.0);
    Exit::Sides(
        outer
            .iter()
            .filter(|h| h.0 <= r + reach)
            .map(|h| h.1)
            .collect(),
    )
}

/// Whether segments `p q` and `a b` cross at a point inside both.
fn segments_cross(p: &Point2, q: &Point2, a: &Point2, b: &Point2) -> bool {
    let d = q - p;
    let Some((r, s)) = ray_segment(p, &d, a, b) else {
        return false;
    };
    let eps = 1e-9;
    r > eps && r < 1.0 - eps && s > eps && s < 1.0 - eps
}

/// The slot of plate `p` (step 5 and 6).
/// What every step of cutting one plate's slot reads: the plate `g` (named
/// `name`), the other plate `h`, `g`'s frame and its two faces projected
/// into it.
struct SlotSite<'a> {
    name: &'static str,
    other: &'static str,
    g: &'a PlateGeometry,
    h: &'a PlateGeometry,
    frame: Frame,
    faces: [Face<'a>; 2],
    /// The number of sides of `g`.
    n: usize,
    cut: &'a Cut,
}

fn slot_site<'a>(
    ctx: &JointContext<'a>,
    p: PlateId,
    cut: &'a Cut,
) -> Result<SlotSite<'a>, JointError> {
    let name = label(ctx, p);
    let other = label(ctx, ctx.other(p));
    let g = ctx.geometry(p);
    let h = ctx.geometry(ctx.other(p));
    let frame = Frame::from_z(g.top_plane.origin, g.normal)
        .ok_or_else(|| degenerate(format!("{name} has no normal")))?;
    let project = |l: &[Point3]| l.iter().map(|x| frame.to_plane(x)).collect::<Vec<_>>();
    let faces = [
        Face {
            plane: g.top_plane,
            outline: &g.top,
            outline2: project(&g.top),
            holes2: g.holes.iter().map(|x| project(&x.top)).collect(),
        },
        Face {
            plane: g.bottom_plane,
            outline: &g.bottom,
            outline2: project(&g.bottom),
            holes2: g.holes.iter().map(|x| project(&x.bottom)).collect(),
        },
    ];
    let n = g.top.len();
    Ok(SlotSite {
        name,
        other,
        g,
        h,
        frame,
        faces,
        n,
        cut,
    })
}

impl SlotSite<'_> {
    /// Where a ray from `o` along `dir` in `face` meets side `side`, and its
    /// parameter along the side.
    fn on_side(
        &self,
        face: &Face,
        o: &Point3,
        dir: &Vector3,
        side: usize,
    ) -> Option<(Point3, f64)> {
        let (frame, n) = (&self.frame, self.n);
        let d2 = nalgebra::Vector2::new(dir.dot(&frame.x), dir.dot(&frame.y));
        let (a2, b2) = (face.outline2[side], face.outline2[(side + 1) % n]);
        let (_, s) = ray_segment(&frame.to_plane(o), &d2, &a2, &b2)?;
        let (a, b) = (face.outline[side], face.outline[(side + 1) % n]);
        Some((a + (b - a) * s, s))
    }
}

fn degenerate(m: String) -> JointError {
    JointError::new(code::DEGENERATE_JOINT, m)
}

fn slot(ctx: &JointContext, p: PlateId, cut: &Cut) -> Result<Slot, JointError> {
    let site = slot_site(ctx, p, cut)?;
    let (name, h, frame, faces) = (site.name, site.h, &site.frame, &site.faces);
    let u = nalgebra::Vector2::new(cut.open.dot(&frame.x), cut.open.dot(&frame.y))
        .try_normalize(1e-12)
        .ok_or_else(|| degenerate(format!("the crossing line is not in the plane of {name}")))?;
    // The slot's walls: the other plate's faces, widened by clearance/2.
    let walls = [
        offset(&h.top_plane, cut.clearance / 2.0),
        offset(&h.bottom_plane, cut.clearance / 2.0),
    ];

    let (floors, sides, exits) = floors(&site, &walls, &u)?;
    let (side, wall_side, corner) = exit_side(&site, sides, exits)?;
    let entries = entries(&site, &floors, wall_side)?;
    let (runs, mouth_s) = runs(&site, &walls, &floors, &entries, side)?;

    // In the loop's running order: the wall met first along the side (across
    // a corner, the wall on the first of the two sides).
    let (k1, k2) = match corner {
        Some(_) if wall_side[0] == side => (0, 1),
        Some(_) => (1, 0),
        None if mouth_s[0][0] <= mouth_s[0][1] => (0, 1),
        None => (1, 0),
    };
    let polygon = |f: usize| -> Vec<Point3> {
        let mut pts = runs[f][k1].clone();
        pts.extend(runs[f][k2].iter().rev());
        pts
    };
    // The outline's new points; the slot's solid also holds the corner
    // vertex the slot takes out (the outline then runs from the second
    // entry back to that vertex and out again, a fold the contours drop).
    let (edit_top, edit_bottom) = (polygon(0), polygon(1));
    let (top, bottom) = match corner {
        Some(c) => {
            let mut t = edit_top.clone();
            t.push(faces[0].outline[c]);
            let mut b = edit_bottom.clone();
            b.push(faces[1].outline[c]);
            (t, b)
        }
        None => (edit_top.clone(), edit_bottom.clone()),
    };

    check_outline(&site, (&top, &bottom), side, corner)?;

    let pieces: Vec<Vec<u32>> = if top.len() == 6 {
        // A funnel is not convex: its mouth and its straight part as two faces.
        vec![vec![0, 1, 4, 5], vec![1, 2, 3, 4]]
    } else {
        vec![(0..top.len() as u32).collect()]
    };
    let solid = prism(&top, &bottom, &pieces);
    let points = edit_top.into_iter().zip(edit_bottom).collect();
    Ok(Slot {
        side,
        points,
        solid,
    })
}

/// The floors of the slot per face and wall (the other plate's faces,
/// widened by clearance/2, meet the split plane), with the sides both
/// walls leave through and each wall's exits; refused where the slot would
/// cut the plate in two or fall into a hole.
#[expect(
    clippy::type_complexity,
    reason = "the floors and exits of two walls on two faces, read once by `slot`"
)]
fn floors(
    site: &SlotSite,
    walls: &[Plane; 2],
    u: &nalgebra::Vector2<f64>,
) -> Result<([[Point3; 2]; 2], Option<Vec<usize>>, Vec<Vec<usize>>), JointError> {
    let (name, other, frame, faces, cut) =
        (site.name, site.other, &site.frame, &site.faces, site.cut);
    let mut floors = [[Point3::origin(); 2]; 2];
    let mut sides: Option<Vec<usize>> = None;
    let mut exits: Vec<Vec<usize>> = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        for (k, wall) in walls.iter().enumerate() {
            let floor = three_planes(&face.plane, wall, &cut.split).ok_or_else(|| {
                degenerate(format!(
                    "the faces of {other} do not cross the faces of {name} along a line"
                ))
            })?;
            floors[f][k] = floor;
            let f2 = frame.to_plane(&floor);
            let margin = point_ring_distance(&f2, &face.outline2);
            if !contains(&face.outline2, &f2) || margin <= INSIDE {
                let outside = if contains(&face.outline2, &f2) {
                    0.0
                } else {
                    margin
                };
                return Err(degenerate(format!(
                    "{other} cuts {name} in two: the slot in {name}, {:.1} mm of the crossing at depth {}, runs from its edge to the split plane, whose floor lies {:.3} mm outside its outline",
                    cut.share_length, cut.depth, outside
                ))
                .at(NAME.depth)
                .note(format!(
                    "give `depth` a value that leaves material in {name} beyond the slot, or make {name} extend past {other}"
                )));
            }
            if face.holes2.iter().any(|hole| contains(hole, &f2)) {
                return Err(degenerate(format!(
                    "the floor of the slot in {name} falls into one of its holes"
                ))
                .note("change `depth`, or move the hole away from the crossing"));
            }
            match exit(face, &f2, u) {
                Exit::Sides(s) => {
                    sides = Some(match sides {
                        None => s.clone(),
                        Some(prev) => prev.into_iter().filter(|x| s.contains(x)).collect(),
                    });
                    exits.push(s);
                }
                Exit::Hole => {
                    return Err(degenerate(format!(
                        "the slot in {name} runs into one of its holes on its way to the edge"
                    ))
                    .note("move the hole away from the crossing, or change `depth`"));
                }
                Exit::None => {
                    return Err(degenerate(format!(
                        "a wall of the slot in {name} never leaves its outline"
                    )));
                }
            }
        }
    }
    Ok((floors, sides, exits))
}

/// The side each wall leaves through: one side for both (the usual slot),
/// or, across a corner, two consecutive sides, each wall through its own on
/// the top and on the bottom (the slot then takes the corner vertex between
/// them out of the outline). Returns the first side, each wall's side and
/// the corner vertex.
fn exit_side(
    site: &SlotSite,
    sides: Option<Vec<usize>>,
    exits: Vec<Vec<usize>>,
) -> Result<(usize, [usize; 2], Option<usize>), JointError> {
    let (name, other, n, cut) = (site.name, site.other, site.n, site.cut);
    let per_wall = |k: usize| -> Option<usize> {
        let (t, b) = (exits.get(k)?, exits.get(2 + k)?);
        t.iter().copied().find(|x| b.contains(x))
    };
    let (side, wall_side, corner) = match sides.as_deref() {
        Some([s, ..]) => (*s, [*s, *s], None),
        _ => match (per_wall(0), per_wall(1)) {
            (Some(s0), Some(s1)) if s1 == (s0 + 1) % n => (s0, [s0, s1], Some(s1)),
            (Some(s0), Some(s1)) if s0 == (s1 + 1) % n => (s1, [s0, s1], Some(s0)),
            _ => {
                let mut all: Vec<usize> = exits.into_iter().flatten().collect();
                all.sort_unstable();
                all.dedup();
                let list = all
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(" and ");
                return Err(degenerate(format!(
                    "the slot would leave {name} across a corner: its walls leave the outline through sides {list}"
                ))
                .note(format!(
                    "move the crossing so that {other} meets one straight side of {name}, or two sides meeting at one corner, or add a vertex to make that side straight across the slot"
                )));
            }
        },
    };
    if corner.is_some() && cut.slope > 0.0 {
        return Err(degenerate(format!(
            "the slot in {name} leaves it across a corner, where a guiding slope has no side to open along"
        ))
        .at(NAME.slope)
        .note("write `slope: 0deg` for this contact, or move the crossing away from the corner"));
    }

    Ok((side, wall_side, corner))
}

/// The entry points on the side, per face and wall, and their parameter
/// along the side.
fn entries(
    site: &SlotSite,
    floors: &[[Point3; 2]; 2],
    wall_side: [usize; 2],
) -> Result<[[(Point3, f64); 2]; 2], JointError> {
    let (name, faces, cut) = (site.name, &site.faces, site.cut);
    let mut entries = [[(Point3::origin(), 0.0); 2]; 2];
    for (f, face) in faces.iter().enumerate() {
        for k in 0..2 {
            let (e, s) = site
                .on_side(face, &floors[f][k], &cut.open, wall_side[k])
                .ok_or_else(|| {
                    degenerate(format!(
                        "the slot in {name} runs along side {}",
                        wall_side[k]
                    ))
                })?;
            entries[f][k] = (e, s.clamp(0.0, 1.0));
        }
    }
    Ok(entries)
}

/// Per face and wall, the points of the slot's wall from the mouth inwards
/// (entry, [hinge,] floor), and each mouth's parameter along the side.
#[expect(
    clippy::type_complexity,
    reason = "the runs of two walls on two faces, read once by `slot`"
)]
fn runs(
    site: &SlotSite,
    walls: &[Plane; 2],
    floors: &[[Point3; 2]; 2],
    entries: &[[(Point3, f64); 2]; 2],
    side: usize,
) -> Result<([[Vec<Point3>; 2]; 2], [[f64; 2]; 2]), JointError> {
    let (name, other, g, h, faces, n, cut) = (
        site.name,
        site.other,
        site.g,
        site.h,
        &site.faces,
        site.n,
        site.cut,
    );
    // Wall lengths, entry to floor along the crossing line.
    let wall_length = |f: usize, k: usize| (entries[f][k].0 - floors[f][k]).dot(&cut.open);
    let shortest = (0..2)
        .flat_map(|f| (0..2).map(move |k| (f, k)))
        .map(|(f, k)| wall_length(f, k))
        .fold(f64::INFINITY, f64::min);

    // Per face and wall: the points from the mouth inwards (entry, [hinge,] floor).
    let mut runs: [[Vec<Point3>; 2]; 2] = Default::default();
    let mut mouth_s = [[0.0; 2]; 2];
    if cut.slope > 0.0 {
        // Guiding slope (Fig. 15): the chamfer runs over h_c = min(t_Q, ℓ/2)
        // from the mouth, each wall turned outwards by `slope` in P's plane.
        let hc = h.thickness.min(shortest / 2.0);
        for (k, wall) in walls.iter().enumerate() {
            let inner = wall_length(0, k).min(wall_length(1, k)) - hc;
            let hinge = Plane {
                origin: cut.split.origin + cut.open * inner,
                normal: cut.split.normal,
            };
            let n_w = wall.normal;
            let outward = (n_w - g.normal * n_w.dot(&g.normal) - cut.open * n_w.dot(&cut.open))
                .try_normalize(1e-12)
                .ok_or_else(|| degenerate(format!("{other} lies in the plane of {name}")))?;
            let dir = cut.open * cut.slope.cos() + outward * cut.slope.sin();
            for (f, face) in faces.iter().enumerate() {
                let c = three_planes(&face.plane, wall, &hinge).ok_or_else(|| {
                    degenerate(format!(
                        "the guiding slope of the slot in {name} is undefined"
                    ))
                })?;
                let (e, s) = site.on_side(face, &c, &dir, side).ok_or_else(|| {
                    degenerate(format!(
                        "the guiding slope of the slot in {name} runs along side {side}"
                    ))
                })?;
                if !(-AT_VERTEX..=1.0 + AT_VERTEX).contains(&s) {
                    let len = (face.outline[(side + 1) % n] - face.outline[side]).norm();
                    let past = if s < 0.0 { -s * len } else { (s - 1.0) * len };
                    return Err(JointError::new(
                        code::JOINT_TOO_LARGE,
                        format!(
                            "the guiding slope of {:.1}° over {:.1} mm opens each wall of the slot in {name} by {:.1} mm (its mouth {:.1} mm wider); the mouth runs past the end of side {side} ({:.1} mm long) by {:.1} mm",
                            cut.slope.to_degrees(),
                            hc,
                            hc * cut.slope.tan(),
                            2.0 * hc * cut.slope.tan(),
                            len,
                            past
                        ),
                    )
                    .at(NAME.slope)
                    .note(format!(
                        "reduce `slope`, or move {other} away from the end of the side"
                    )));
                }
                runs[f][k] = vec![e, c, floors[f][k]];
                mouth_s[f][k] = s.clamp(0.0, 1.0);
            }
        }
    } else {
        for f in 0..2 {
            for k in 0..2 {
                runs[f][k] = vec![entries[f][k].0, floors[f][k]];
                mouth_s[f][k] = entries[f][k].1;
            }
        }
    }

    Ok((runs, mouth_s))
}

/// The slot must not cut through another part of the outline or a hole.
fn check_outline(
    site: &SlotSite,
    (top, bottom): (&[Point3], &[Point3]),
    side: usize,
    corner: Option<usize>,
) -> Result<(), JointError> {
    let (name, other, frame, faces, n) = (site.name, site.other, &site.frame, &site.faces, site.n);
    let beside = |i: usize| i == side || Some(i) == corner;
    // The slot must not cut through another part of the outline or a hole.
    for (f, face) in faces.iter().enumerate() {
        let poly2: Vec<Point2> = [top, bottom][f].iter().map(|x| frame.to_plane(x)).collect();
        let m = poly2.len();
        let others: Vec<(Point2, Point2)> = (0..n)
            .filter(|&i| !beside(i))
            .map(|i| (face.outline2[i], face.outline2[(i + 1) % n]))
            .chain(
                face.holes2
                    .iter()
                    .flat_map(|h| (0..h.len()).map(move |i| (h[i], h[(i + 1) % h.len()]))),
            )
            .collect();
        // The polygon's edges from its last entry on (along the sides the
        // slot leaves through) are the outline's own.
        let open = if corner.is_some() { m - 2 } else { m - 1 };
        let crosses = (0..open).any(|i| {
            others
                .iter()
                .any(|(a, b)| segments_cross(&poly2[i], &poly2[i + 1], a, b))
        });
        let swallowed = (0..n)
            .filter(|&i| i != side && i != (side + 1) % n)
            .map(|i| face.outline2[i])
            .chain(face.holes2.iter().flatten().copied())
            .any(|v| contains(&poly2, &v) && point_ring_distance(&v, &poly2) > INSIDE);
        if crosses || swallowed {
            return Err(degenerate(format!(
                "the slot in {name} would cut through its outline or one of its holes beside side {side}"
            ))
            .note(format!(
                "move {other} away from the edges and holes of {name}, or reduce `slope`"
            )));
        }
    }

    Ok(())
}

/// The closed prism between matched loops `top` and `bottom`, its top and
/// bottom faces split into the convex `pieces` (indices into the loops),
/// turned outwards.
fn prism(top: &[Point3], bottom: &[Point3], pieces: &[Vec<u32>]) -> Solid {
    let n = top.len() as u32;
    let mut vertices = top.to_vec();
    vertices.extend_from_slice(bottom);
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for piece in pieces {
        faces.push(piece.clone());
        faces.push(piece.iter().rev().map(|i| n + i).collect());
    }
    for i in 0..n {
        let j = (i + 1) % n;
        faces.push(vec![j, i, n + i, n + j]);
    }
    let mut solid = Solid { vertices, faces };
    if solid.volume() < 0.0 {
        solid.flip();
    }
    solid
}

#[cfg(test)]
mod tests {

    use super::*;
    use crate::assembly::constraint::Constraint;
    use crate::assembly::contact_domains::default_domain;
    use crate::joints::testkit::{
        Built, build, contact, cuboid, joint, plate, slab, sweep_penetration, table,
    };
    use crate::model::ContactType;
    use crate::model::plate::extrude;

    /// The thickness of every test plate, mm.
    const T: f64 = 20.0;

    /// Plate A: 400 × 200 mm in the xz plane, normal +y, y in [0, 20].
    fn a_plate() -> PlateGeometry {
        cuboid([0.0, 0.0, 0.0], [400.0, T, 200.0])
    }

    /// Plate B: in the yz plane, x in [190, 210], crossing A's middle, z in [z0, z1].
    fn b_plate(z0: f64, z1: f64) -> PlateGeometry {
        cuboid([190.0, -100.0, z0], [210.0, 120.0, z1])
    }

    /// Plate B standing through A's middle, turned by `deg` about z from A.
    fn turned(deg: f64) -> PlateGeometry {
        let th = deg.to_radians();
        let u = Vector3::new(th.cos(), th.sin(), 0.0);
        let n = u.cross(&Vector3::z());
        let base = Point3::new(200.0, 10.0, 0.0) - n * (T / 2.0);
        let c = |a: f64, z: f64| {
            let p = base + u * a + Vector3::z() * z;
            [p.x, p.y, p.z]
        };
        slab(
            &[
                c(-150.0, 0.0),
                c(150.0, 0.0),
                c(150.0, 200.0),
                c(-150.0, 200.0),
            ],
            T,
        )
    }

    /// Plate B perpendicular to A, leaning by `deg` from the vertical in A's
    /// plane (a parallelogram, its bottom and top edges at z = 0 and 200).
    fn leaning(deg: f64) -> PlateGeometry {
        let th = deg.to_radians();
        let w = Vector3::new(th.sin(), 0.0, th.cos());
        let n = Vector3::y().cross(&w);
        let base = Point3::new(200.0, 0.0, 0.0) - n * (T / 2.0);
        let len = 200.0 / th.cos();
        let c = |a: f64, b: f64| {
            let p = base + Vector3::y() * a + w * b;
            [p.x, p.y, p.z]
        };
        slab(
            &[c(-100.0, 0.0), c(120.0, 0.0), c(120.0, len), c(-100.0, len)],
            T,
        )
    }

    /// The default insertion of the contact (`assembly::contact_domains`) when
    /// plate `moving` (0 or 1) moves.
    fn default_direction(a: &PlateGeometry, b: &PlateGeometry, moving: usize) -> Vector3 {
        let c = contact(a, b);
        match default_domain(&c, moving, &[Some(a), Some(b)]).as_slice() {
            [Constraint::Direction(v)] => *v,
            other => panic!("expected a single direction, found {other:?}"),
        }
    }

    fn halflap(args: &[(&'static str, f64)]) -> crate::model::Joint {
        joint(JointKind::Halflap, args)
    }

    fn removed(b: &Built, i: usize) -> f64 {
        b.before[i].volume() - b.meshes[i].volume()
    }

    fn subtracted(b: &Built, i: usize) -> f64 {
        b.geometry
            .subtract
            .iter()
            .filter(|(p, _)| *p == i)
            .map(|(_, s)| s.volume())
            .sum()
    }

    /// Both meshes closed with positive volume, every ruled side face of
    /// both contours planar.
    fn assert_closed(b: &Built) {
        for m in &b.meshes {
            assert!(m.is_closed(), "a mesh is not closed");
            assert!(m.volume() > 0.0);
        }
        for c in &b.contours {
            let n = c.top.len();
            for i in 0..n {
                let j = (i + 1) % n;
                let q = [c.top[i], c.top[j], c.bottom[j], c.bottom[i]];
                let normal = crate::geometry::polygon::newell_normal(&q);
                if let Some(normal) = normal.try_normalize(1e-9) {
                    for x in &q {
                        let off = (x - q[0]).dot(&normal).abs();
                        assert!(off < 1e-9, "side {i} is not planar by {off}");
                    }
                }
            }
        }
    }

    /// The deepest penetration as plate `moving` travels `travel` mm along
    /// `d` into place, in steps of 10 mm.
    fn sweep(b: &Built, moving: usize, d: &Vector3, travel: f64) -> f64 {
        let steps = (travel / 10.0).ceil() as usize;
        sweep_penetration(&b.meshes[moving], &b.meshes[1 - moving], d, travel, steps)
    }

    /// The inserted points of plate `i`'s outline edit: (side, top points).
    fn edit(b: &Built, i: usize) -> Option<(usize, Vec<Point3>)> {
        b.geometry.edits.iter().find_map(|(p, e)| match e {
            ContourEdit::Outline { side, points } if *p == i => {
                Some((*side, points.iter().map(|(t, _)| *t).collect()))
            }
            _ => None,
        })
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    fn assert_near(p: &Point3, q: [f64; 3]) {
        assert!(
            (p - Point3::new(q[0], q[1], q[2])).norm() < 1e-9,
            "{p:?} is not {q:?}"
        );
    }

    /// Checks both sweeps: along `d` into place without penetration, and
    /// the opposite way with a collision.
    fn assert_slides(b: &Built, moving: usize, d: &Vector3) {
        // From well outside (the crossing is at most 231 mm long).
        let along = sweep(b, moving, d, 260.0);
        assert!(along < 1e-6, "penetration {along} along {d:?}");
        let wrong = sweep(b, moving, &-d, 20.0);
        assert!(wrong > 1.0, "no collision along {:?}: {wrong}", -d);
    }

    #[test]
    fn orthogonal_cross_with_the_default_insertion() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        let d = default_direction(&a, &b, 1);
        assert!((d + Vector3::z()).norm() < 1e-12, "{d:?}");
        let built = build(&a, &b, &halflap(&[]), 1, d).unwrap();
        assert_eq!(built.contact.kind, ContactType::Intersecting);
        assert_closed(&built);
        // B comes down: A is slotted from its top edge (side 1) down to the
        // middle, B from its bottom edge (side 0) up to the middle.
        let (side, top) = edit(&built, 0).unwrap();
        assert_eq!(side, 1);
        assert_eq!(top.len(), 4);
        for (p, q) in top.iter().zip([
            [190.0, T, 200.0],
            [190.0, T, 100.0],
            [210.0, T, 100.0],
            [210.0, T, 200.0],
        ]) {
            assert_near(p, q);
        }
        let (side, top) = edit(&built, 1).unwrap();
        assert_eq!(side, 0);
        for (p, q) in top.iter().zip([
            [210.0, 0.0, 0.0],
            [210.0, 0.0, 100.0],
            [210.0, T, 100.0],
            [210.0, T, 0.0],
        ]) {
            assert_near(p, q);
        }
        // Each slot is half the crossing block; together exactly the block.
        let block = T * T * 200.0;
        for i in 0..2 {
            assert!(close(removed(&built, i), block / 2.0, 1e-6));
            assert!(close(subtracted(&built, i), removed(&built, i), 1e-6));
        }
        assert!(close(removed(&built, 0) + removed(&built, 1), block, 1e-6));
        assert!(built.geometry.add.is_empty());
        assert_slides(&built, 1, &d);
    }

    #[test]
    fn the_opposite_insertion_and_the_other_moving_plate_turn_the_slots() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        // B comes up from below: A is slotted from its bottom edge (side 3).
        let up = Vector3::z();
        let built = build(&a, &b, &halflap(&[]), 1, up).unwrap();
        assert_closed(&built);
        let (side, top) = edit(&built, 0).unwrap();
        assert_eq!(side, 3);
        assert!(top.iter().all(|p| p.z <= 100.0 + 1e-9));
        let (side, top) = edit(&built, 1).unwrap();
        assert_eq!(side, 2);
        assert!(top.iter().all(|p| p.z >= 100.0 - 1e-9));
        assert_slides(&built, 1, &up);
        // A moving by default comes down: it leads with its bottom edge.
        let d = default_direction(&a, &b, 0);
        assert!((d + Vector3::z()).norm() < 1e-12);
        let built = build(&a, &b, &halflap(&[]), 0, d).unwrap();
        assert_closed(&built);
        assert_eq!(edit(&built, 0).unwrap().0, 3);
        assert_eq!(edit(&built, 1).unwrap().0, 2);
        assert_slides(&built, 0, &d);
    }

    #[test]
    fn depth_is_the_first_plates_share_from_its_open_end() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        let built = build(&a, &b, &halflap(&[("depth", 0.3)]), 1, -Vector3::z()).unwrap();
        assert_closed(&built);
        // A (the first plate) opens at z = 200 and takes 30% of 200 mm.
        let (_, top) = edit(&built, 0).unwrap();
        assert!(close(top[1].z, 140.0, 1e-9) && close(top[2].z, 140.0, 1e-9));
        let (_, top) = edit(&built, 1).unwrap();
        assert!(close(top[1].z, 140.0, 1e-9));
        assert!(close(removed(&built, 0), T * T * 60.0, 1e-6));
        assert!(close(removed(&built, 1), T * T * 140.0, 1e-6));
        assert_slides(&built, 1, &-Vector3::z());
    }

    #[test]
    fn non_orthogonal_crossing() {
        let (a, b) = (a_plate(), turned(60.0));
        let d = default_direction(&a, &b, 1);
        let built = build(&a, &b, &halflap(&[]), 1, d).unwrap();
        assert_closed(&built);
        // The slot in A is as wide across the line as B's thickness seen
        // at 60°: the section of the crossing block is t_A·t_B / sin 60°.
        let s = 60f64.to_radians().sin();
        let (_, top) = edit(&built, 0).unwrap();
        assert!(close((top[2] - top[1]).norm(), T / s, 1e-9));
        let block = T * T / s * 200.0;
        for i in 0..2 {
            assert!(close(removed(&built, i), block / 2.0, 1e-6), "{i}");
            assert!(close(subtracted(&built, i), removed(&built, i), 1e-6));
        }
        assert_slides(&built, 1, &d);
    }

    #[test]
    fn a_guiding_slope_on_a_non_orthogonal_crossing() {
        let (a, b) = (a_plate(), turned(60.0));
        let d = default_direction(&a, &b, 1);
        let slope = 15f64.to_radians();
        let built = build(&a, &b, &halflap(&[("slope", slope)]), 1, d).unwrap();
        assert_closed(&built);
        // The mouth of A's slot opens by 2·h_c·tan(slope) across the line,
        // h_c = t_B = 20 mm.
        let (_, top) = edit(&built, 0).unwrap();
        assert_eq!(top.len(), 6);
        let s = 60f64.to_radians().sin();
        assert!(close(
            top[5].x - top[0].x,
            T / s + 2.0 * 20.0 * slope.tan(),
            1e-9
        ));
        for i in 0..2 {
            assert!(close(subtracted(&built, i), removed(&built, i), 1e-6));
            assert!(removed(&built, i) > T * T / s * 100.0 + 1.0);
        }
        assert_slides(&built, 1, &d);
    }

    #[test]
    fn a_leaning_crossing_follows_its_tilted_line() {
        let (a, b) = (a_plate(), leaning(30.0));
        let line = built_line(&a, &b);
        assert!(close(line.z.abs(), 30f64.to_radians().cos(), 1e-9));
        let d = default_direction(&a, &b, 1);
        assert!(close(d.dot(&line).abs(), 1.0, 1e-12));
        let built = build(&a, &b, &halflap(&[]), 1, d).unwrap();
        assert_closed(&built);
        // A's slot walls run along the tilted line, its floor across it.
        let (side, top) = edit(&built, 0).unwrap();
        assert_eq!(side, 1);
        for w in [top[1] - top[0], top[3] - top[2]] {
            assert!(w.normalize().cross(&line).norm() < 1e-9);
        }
        assert!((top[2] - top[1]).dot(&line).abs() < 1e-9);
        let block = T * T * 200.0 / 30f64.to_radians().cos();
        for i in 0..2 {
            assert!(close(removed(&built, i), block / 2.0, 1e-6), "{i}");
        }
        assert_slides(&built, 1, &d);
        // With a guiding slope, the chamfers of the oblique mouth are planar
        // and still let B slide in.
        let j = halflap(&[("slope", 10f64.to_radians())]);
        let sloped = build(&a, &b, &j, 1, d).unwrap();
        assert_closed(&sloped);
        assert_eq!(edit(&sloped, 0).unwrap().1.len(), 6);
        for i in 0..2 {
            assert!(close(subtracted(&sloped, i), removed(&sloped, i), 1e-6));
            assert!(removed(&sloped, i) > removed(&built, i) + 1.0);
        }
        assert_slides(&sloped, 1, &d);
        // The vertical is not the crossing line here.
        let e = build(&a, &b, &halflap(&[]), 1, -Vector3::z())
            .err()
            .unwrap();
        assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
    }

    fn built_line(a: &PlateGeometry, b: &PlateGeometry) -> Vector3 {
        contact(a, b).line().unwrap()
    }

    #[test]
    fn a_guiding_slope_chamfers_the_mouths() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        let slope = 15f64.to_radians();
        let built = build(&a, &b, &halflap(&[("slope", slope)]), 1, -Vector3::z()).unwrap();
        assert_closed(&built);
        // h_c = min(t_B, 100 / 2) = 20 mm.
        let hc = 20.0;
        let (side, top) = edit(&built, 0).unwrap();
        assert_eq!(side, 1);
        assert_eq!(top.len(), 6);
        assert!(close(top[0].z, 200.0, 1e-9) && close(top[5].z, 200.0, 1e-9));
        assert!(close(top[5].x - top[0].x, T + 2.0 * hc * slope.tan(), 1e-9));
        assert!(close(top[1].z, 180.0, 1e-9) && close(top[1].x, 190.0, 1e-9));
        // Each plate loses its half block and two chamfer wedges of
        // ½·h_c²·tan(slope) across its thickness.
        let wedges = T * hc * hc * slope.tan();
        for i in 0..2 {
            assert!(close(removed(&built, i), T * T * 100.0 + wedges, 1e-6));
            assert!(close(subtracted(&built, i), removed(&built, i), 1e-6));
        }
        assert_slides(&built, 1, &-Vector3::z());
    }

    #[test]
    fn clearance_widens_both_slots() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        let c = 1.0;
        let built = build(&a, &b, &halflap(&[("clearance", c)]), 1, -Vector3::z()).unwrap();
        assert_closed(&built);
        for i in 0..2 {
            assert!(close(removed(&built, i), (T + c) * T * 100.0, 1e-6));
        }
        // Beyond the crossing block, the clearance removes c·t·ℓ per slot.
        let block = T * T * 200.0;
        let extra = removed(&built, 0) + removed(&built, 1) - block;
        assert!(close(extra, c * T * 200.0, 1e-6));
        assert_slides(&built, 1, &-Vector3::z());
    }

    #[test]
    fn depth_zero_or_one_leaves_one_plate_uncut() {
        // B from z = 50 up past A's top: the crossing is z in [50, 200].
        let (a, b) = (a_plate(), b_plate(50.0, 300.0));
        let block = T * T * 150.0;
        let built = build(&a, &b, &halflap(&[("depth", 0.0)]), 1, -Vector3::z()).unwrap();
        assert!(edit(&built, 0).is_none());
        assert!(close(removed(&built, 0), 0.0, 1e-6));
        assert!(close(removed(&built, 1), block, 1e-6));
        assert_closed(&built);
        assert_slides(&built, 1, &-Vector3::z());
        let built = build(&a, &b, &halflap(&[("depth", 1.0)]), 1, -Vector3::z()).unwrap();
        assert!(edit(&built, 1).is_none());
        assert!(close(removed(&built, 0), block, 1e-6));
        assert!(close(removed(&built, 1), 0.0, 1e-6));
        assert_closed(&built);
        assert_slides(&built, 1, &-Vector3::z());
    }

    #[test]
    fn a_depth_that_leaves_a_sliver_is_refused() {
        let (a, b) = (a_plate(), b_plate(50.0, 300.0));
        for depth in [0.999999, 0.000001] {
            let e = build(&a, &b, &halflap(&[("depth", depth)]), 1, -Vector3::z())
                .err()
                .unwrap();
            assert_eq!(e.code, code::DEGENERATE_JOINT, "{e:?}");
            assert_eq!(e.parameter, Some("depth"));
            assert!(
                e.message.contains("under the distance tolerance"),
                "{}",
                e.message
            );
        }
    }

    #[test]
    fn a_slot_through_the_whole_plate_is_refused() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        for depth in [0.0, 1.0] {
            let e = build(&a, &b, &halflap(&[("depth", depth)]), 1, -Vector3::z())
                .err()
                .unwrap();
            assert_eq!(e.code, code::DEGENERATE_JOINT, "{e:?}");
            assert_eq!(e.parameter, Some("depth"));
            assert!(e.message.contains("in two"), "{}", e.message);
        }
    }

    #[test]
    fn a_slot_leaving_across_one_corner_takes_the_corner_out() {
        // A with its top right corner cut off from (370, 200) to (400, 170):
        // B's faces x = 360 and x = 380 leave A through the top side and
        // through the cut, which meet at (370, 200).
        let outline = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 200.0],
            [370.0, 0.0, 200.0],
            [400.0, 0.0, 170.0],
            [400.0, 0.0, 0.0],
        ];
        let a = slab(&outline, T);
        assert!(a.normal.y > 0.0);
        let b = cuboid([360.0, -100.0, 0.0], [380.0, 120.0, 200.0]);
        let built = build(&a, &b, &halflap(&[]), 1, -Vector3::z()).unwrap();
        // The corner vertex is gone from A's outline, and A's solid is
        // closed and lost what B's slot in it holds.
        let c = &built.contours[0];
        assert!(
            !c.top
                .iter()
                .chain(&c.bottom)
                .any(|p| (p.x - 370.0).abs() < 1e-6 && (p.z - 200.0).abs() < 1e-6),
            "{:?}",
            c.top
        );
        let (m, before) = (&built.meshes[0], &built.before[0]);
        assert!(m.is_closed());
        let slot = built
            .geometry
            .subtract
            .iter()
            .find(|(p, _)| *p == 0)
            .map(|(_, s)| s.volume())
            .unwrap();
        assert!(slot > 0.0);
        assert!(
            (before.volume() - m.volume() - slot).abs() < 1e-6 * before.volume(),
            "{} - {} != {slot}",
            before.volume(),
            m.volume()
        );
        // A guiding slope has no side to open along there.
        let e = build(
            &a,
            &b,
            &halflap(&[("slope", 10f64.to_radians())]),
            1,
            -Vector3::z(),
        )
        .err()
        .unwrap();
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert_eq!(e.parameter, Some("slope"));
    }

    #[test]
    fn a_slot_leaving_through_two_sides_apart_is_refused() {
        // The corner cut in two from (370, 200) over (385, 190) to
        // (400, 170): B's faces x = 360 and x = 390 leave A through the top
        // side and the second cut, which do not meet.
        let outline = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 200.0],
            [370.0, 0.0, 200.0],
            [385.0, 0.0, 190.0],
            [400.0, 0.0, 170.0],
            [400.0, 0.0, 0.0],
        ];
        let a = slab(&outline, T);
        let b = cuboid([360.0, -100.0, 0.0], [390.0, 120.0, 200.0]);
        let e = build(&a, &b, &halflap(&[]), 1, -Vector3::z())
            .err()
            .unwrap();
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert!(e.message.contains("corner"), "{}", e.message);
        assert!(!e.notes.is_empty());
        // Further left, the same plates join.
        let b = cuboid([300.0, -100.0, 0.0], [320.0, 120.0, 200.0]);
        assert!(build(&a, &b, &halflap(&[]), 1, -Vector3::z()).is_ok());
    }

    #[test]
    fn a_slot_running_into_a_hole_is_refused() {
        let outline = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.0, 0.0, 200.0),
            Point3::new(400.0, 0.0, 200.0),
            Point3::new(400.0, 0.0, 0.0),
        ];
        let hole = vec![
            Point3::new(180.0, 0.0, 140.0),
            Point3::new(220.0, 0.0, 140.0),
            Point3::new(220.0, 0.0, 160.0),
            Point3::new(180.0, 0.0, 160.0),
        ];
        let a = plate(extrude(&outline, T, &[hole]).unwrap());
        let b = b_plate(0.0, 200.0);
        let e = build(&a, &b, &halflap(&[]), 1, -Vector3::z())
            .err()
            .unwrap();
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert!(e.message.contains("hole"), "{}", e.message);
    }

    #[test]
    fn a_slot_cutting_through_another_part_of_the_outline_is_refused() {
        // A slit up from A's bottom edge between the slot's walls and the
        // crossing line: the slot's floor would cross it.
        let outline = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 200.0],
            [400.0, 0.0, 200.0],
            [400.0, 0.0, 0.0],
            [196.0, 0.0, 0.0],
            [196.0, 0.0, 150.0],
            [192.0, 0.0, 150.0],
            [192.0, 0.0, 0.0],
        ];
        let a = slab(&outline, T);
        let b = b_plate(0.0, 200.0);
        let e = build(&a, &b, &halflap(&[]), 1, -Vector3::z())
            .err()
            .unwrap();
        assert_eq!(e.code, code::DEGENERATE_JOINT);
        assert!(
            e.message.contains("cut through its outline"),
            "{}",
            e.message
        );
        // A slit that stops below the floor leaves the slot alone.
        let mut short = outline;
        short[5][2] = 80.0;
        short[6][2] = 80.0;
        let a = slab(&short, T);
        let built = build(&a, &b, &halflap(&[]), 1, -Vector3::z()).unwrap();
        assert_closed(&built);
    }

    #[test]
    fn depth_goes_to_the_first_plate_as_written() {
        // `contact(B, A): halflap(depth: 0.3)`: B takes 30% from its open end.
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        let c = contact(&a, &b);
        let j = halflap(&[("depth", 0.3)]);
        let tolerance = crate::model::settings::Tolerance::default();
        let ctx = JointContext {
            index: 0,
            contact: &c,
            joint: &j,
            a: &a,
            b: &b,
            moving: 1,
            insertion: -Vector3::z(),
            first: 1,
            tolerance: &tolerance,
        };
        let g = generate(&ctx).unwrap();
        // B opens at its bottom (z = 0): its floor at z = 60, A's too.
        for (p, e) in &g.edits {
            let ContourEdit::Outline { points, .. } = e else {
                panic!("{e:?}")
            };
            assert!(close(points[1].0.z, 60.0, 1e-9), "plate {p}");
        }
        let volumes: Vec<f64> = g.subtract.iter().map(|(_, s)| s.volume()).collect();
        assert_eq!(g.subtract[0].0, 1);
        assert!(close(volumes[0], T * T * 60.0, 1e-6));
        assert!(close(volumes[1], T * T * 140.0, 1e-6));
    }

    #[test]
    fn a_mouth_wider_than_its_side_is_too_large() {
        // B 10 mm from A's end: a 60° slope over 20 mm opens 34.6 mm.
        let a = a_plate();
        let b = cuboid([10.0, -100.0, 0.0], [30.0, 120.0, 200.0]);
        let slope = 60f64.to_radians();
        let e = build(&a, &b, &halflap(&[("slope", slope)]), 1, -Vector3::z())
            .err()
            .unwrap();
        assert_eq!(e.code, code::JOINT_TOO_LARGE);
        assert_eq!(e.parameter, Some("slope"));
        assert!(e.message.contains("34.6 mm"), "{}", e.message);
        assert!(e.message.contains("by 24.6 mm"), "{}", e.message);
        // A gentler slope fits.
        let built = build(&a, &b, &halflap(&[("slope", 0.4)]), 1, -Vector3::z()).unwrap();
        assert_closed(&built);
    }

    #[test]
    fn an_insertion_off_the_crossing_line_is_refused() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        let tilted = Vector3::new(10f64.to_radians().sin(), 0.0, -10f64.to_radians().cos());
        for v in [tilted, Vector3::x()] {
            let e = build(&a, &b, &halflap(&[]), 1, v).err().unwrap();
            assert_eq!(e.code, code::INSERTION_NOT_FOLLOWED);
            assert!(e.message.contains("off the crossing line"), "{}", e.message);
        }
        // Vectors read as the hovers and inlay hints write them.
        let e = build(&a, &b, &halflap(&[]), 1, Vector3::x()).err().unwrap();
        assert!(
            e.message
                .starts_with("the step inserts along (1.00, 0.00, 0.00), 90.0° off"),
            "{}",
            e.message
        );
        // Within the angle tolerance (0.5°) the insertion counts as along it.
        let nearly = Vector3::new(0.2f64.to_radians().sin(), 0.0, -1.0);
        assert!(build(&a, &b, &halflap(&[]), 1, nearly).is_ok());
    }

    #[test]
    fn plates_that_do_not_cross_are_refused() {
        let a = cuboid([0.0, 0.0, 0.0], [100.0, 50.0, 10.0]);
        let b = cuboid([0.0, 0.0, 10.0], [100.0, 50.0, 20.0]);
        let e = build(&a, &b, &halflap(&[]), 1, -Vector3::z())
            .err()
            .unwrap();
        assert_eq!(e.code, code::DEGENERATE_JOINT);
    }

    #[test]
    fn snapshot_of_a_cross_with_a_guiding_slope() {
        let (a, b) = (a_plate(), b_plate(0.0, 200.0));
        let j = halflap(&[("slope", 15f64.to_radians()), ("depth", 0.4)]);
        let built = build(&a, &b, &j, 1, -Vector3::z()).unwrap();
        insta::assert_snapshot!(table(&built.contours, &["plate a", "plate b"]));
    }
}
