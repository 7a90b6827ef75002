//! One timber plate's geometry (paper, section 3.1): a closed polyhedron with
//! planar faces whose two largest faces, top and bottom, are parallel, each
//! top vertex joined to exactly one bottom vertex; through holes allowed.
//!
//! A plate arrives as two matched [`Loops`] (from an import, `extrude` or
//! `loft`) and becomes a [`PlateGeometry`] only through
//! [`PlateGeometry::new`], which checks every rule of section 3.1 and
//! computes the attributes the later stages read (section 2.1: "computed
//! during the instantiation of the object and stored").

use std::fmt;

use crate::diagnostics::{Code, code};
use crate::geometry::polygon::newell_normal;
use crate::geometry::{Frame, Plane, Point3, Vector3};

mod check;
mod solid;
#[cfg(test)]
mod tests;

/// The two loops of a plate before validation. Outer loops without the
/// closing repeated point; `top[i]` is joined to `bottom[i]` by a side edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Loops {
    /// The outline of the top face.
    pub top: Vec<Point3>,
    /// The outline of the bottom face.
    pub bottom: Vec<Point3>,
    /// Through holes.
    pub holes: Vec<HoleLoops>,
}

/// The two loops of a through hole, `top[i]` joined to `bottom[i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct HoleLoops {
    /// The hole's loop on the top face.
    pub top: Vec<Point3>,
    /// The hole's loop on the bottom face.
    pub bottom: Vec<Point3>,
}

/// Why a plate is invalid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlateError {
    /// One of `P0403`..`P0408` (see [`crate::diagnostics::code`]).
    pub code: Code,
    /// Names the plate, the rule and the measured value, e.g. "the top face
    /// of `vault.12` is not planar: its vertex 3 lies 2.4 mm off the face's
    /// plane (tolerance 0.1 mm)".
    pub message: String,
    /// Ways out (P0403: the `tolerance(planarity: …)` line that accepts
    /// the plate).
    pub notes: Vec<String>,
}

impl PlateError {
    pub(crate) fn new(code: Code, message: impl Into<String>) -> Self {
        PlateError {
            code,
            message: message.into(),
            notes: Vec::new(),
        }
    }
}

impl fmt::Display for PlateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.code, self.message)
    }
}

impl std::error::Error for PlateError {}

/// The tolerances a plate's geometry is checked against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeometryTolerance {
    /// Largest distance, in mm, of a face's vertex from the face's plane.
    pub planarity: f64,
    /// Largest angle, in radians, between the top and bottom faces.
    pub angle: f64,
}

impl GeometryTolerance {
    /// Default planarity: 0.3 mm, the default of `tolerance(planarity: …)`,
    /// tied to what fabrication makes of a face, not to the float precision.
    /// A side is milled as the ruled surface between its top and bottom
    /// edges (the tool axis joins `top[i]` to `bottom[i]`, FABRICATION.md),
    /// so a twisted side is cut as it is: a twist is no error of the cut,
    /// only of the plate's description as planar faces. 0.3 mm is three
    /// times the fabrication stage's own accuracy (the simulated cut matches
    /// the solid within 0.1 mm) and of the order of what timber itself
    /// moves: tangential shrinkage of about 0.25% per percent of moisture
    /// content is 0.1 mm across a 40 mm plate per percent. Real shells are
    /// drawn with sides twisted by 0.11–0.25 mm (the 1,516-plate VDA shell
    /// of the IBOIS collection, issue 9), which a 0.1 mm default rejected
    /// whole. Beyond it, P0403's note gives the `tolerance(planarity: …)`
    /// line that accepts the plate.
    ///
    /// Measured on the IBOIS datasets (test `import::tests::dataset_planarity`):
    /// every face of 13 of the 14 files is planar to 3.3e-5 mm, but plate 36
    /// of `vidychapel_one_layer` has a bottom face 2.18 mm out of its fitted
    /// plane and a side 0.88 mm out (its bottom vertex 4 lies in the top's
    /// plane, 4 mm from where it belongs). That is a real defect: it is
    /// reported by default, and `tolerance(planarity: 2.5mm, angle: 1.5deg)`
    /// accepts it knowingly.
    pub const DEFAULT_PLANARITY: f64 = crate::model::settings::DEFAULT_PLANARITY;
    /// Default angle between top and bottom: 0.5°, the default of
    /// `tolerance(angle: …)` (the same plate's warped bottom tilts 1.28°; all
    /// other dataset plates under 1e-5°).
    pub const DEFAULT_ANGLE: f64 = 0.5 * std::f64::consts::PI / 180.0;
}

impl Default for GeometryTolerance {
    fn default() -> Self {
        GeometryTolerance {
            planarity: Self::DEFAULT_PLANARITY,
            angle: Self::DEFAULT_ANGLE,
        }
    }
}

/// A validated plate (paper, section 2.1: attributes computed once, at
/// instantiation).
#[derive(Clone, Debug, PartialEq)]
pub struct PlateGeometry {
    /// The top face's outline, counter-clockwise about [`normal`](Self::normal).
    pub top: Vec<Point3>,
    /// The bottom face's outline, counter-clockwise about `normal`
    /// (seen from above, like the top); `top[i]` is joined to `bottom[i]`.
    pub bottom: Vec<Point3>,
    /// Through holes, each clockwise about `normal`, `top[i]` joined to
    /// `bottom[i]`.
    pub holes: Vec<HoleLoops>,
    /// The top face's plane: `normal` is [`normal`](Self::normal) (outward),
    /// `origin` is the top face's area centroid.
    pub top_plane: Plane,
    /// The bottom face's plane: `normal` is `-normal` (outward), `origin` is
    /// the bottom face's area centroid.
    pub bottom_plane: Plane,
    /// Unit normal from bottom to top: the mean of the two faces' own
    /// normals, so that the two planes above are exactly parallel.
    pub normal: Vector3,
    /// Distance between the two planes, mm.
    pub thickness: f64,
    /// Area of the top face net of holes, mm².
    pub area: f64,
    /// Volume of the solid, mm³.
    pub volume: f64,
    /// The true centroid of the solid's volume (centre of mass of a plate of
    /// uniform density), not the mean of its vertices.
    pub centroid: Point3,
    /// Origin at the bottom face's area centroid, `z` = `normal`, `x` along
    /// the first bottom edge (`bottom[0]` to `bottom[1]`).
    pub frame: Frame,
}

impl PlateGeometry {
    /// Checks `loops` against the plate rules of section 3.1 and computes the
    /// plate's attributes. `name` is only used in messages.
    ///
    /// The rules, in the order they are checked (the first broken one is
    /// reported, with the indices of the loops as given):
    /// finite coordinates, at least three distinct non-collinear vertices
    /// per loop (P0407); equal vertex counts (P0405); planar top and bottom
    /// (P0403); parallel top and bottom (P0404); top and bottom running the
    /// same way (P0405); positive thickness and side edges (P0407); planar
    /// sides (P0403); holes in the faces' planes (P0408); simple outlines
    /// (P0407); holes strictly inside, not touching each other (P0408).
    ///
    /// That top and bottom are the two largest faces is *not* required:
    /// the loops name them, and real models have beams thicker than wide.
    /// Only the OBJ reader, which must find them, uses that rule.
    pub fn new(
        name: &str,
        loops: Loops,
        tol: &GeometryTolerance,
    ) -> Result<PlateGeometry, PlateError> {
        let faces = check::validate(name, &loops, tol)?;
        Ok(solid::build(loops, faces))
    }

    /// The side face with the largest area, as (side index, area in mm²);
    /// side `i` joins `top[i]`, `top[i+1]`, `bottom[i+1]`, `bottom[i]`.
    /// A plate's top and bottom are its two largest faces (section 3.1):
    /// the lowering warns when a side is larger than the top, since the
    /// element is then more likely a beam or a wrongly oriented loop.
    pub fn largest_side(&self) -> Option<(usize, f64)> {
        let n = self.top.len();
        (0..n)
            .map(|i| {
                let j = (i + 1) % n;
                let quad = [self.top[i], self.top[j], self.bottom[j], self.bottom[i]];
                (
                    i,
                    crate::geometry::polygon::newell_normal(&quad).norm() / 2.0,
                )
            })
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
    }
}

/// `extrude(outline, thickness, holes)`: the bottom is `outline`, the top is
/// `outline` moved by `thickness` along the outline's right-hand normal
/// (counter-clockwise seen from its tip); holes are moved likewise.
///
/// Fails (P0407) if the outline has fewer than three vertices or no area, or
/// if the thickness is not positive. Messages say "the extrusion" since the
/// plate's name is the caller's.
pub fn extrude(
    outline: &[Point3],
    thickness: f64,
    holes: &[Vec<Point3>],
) -> Result<Loops, PlateError> {
    let degenerate = |m: String| PlateError::new(code::DEGENERATE_PLATE, m);
    if outline.len() < 3 {
        return Err(degenerate(format!(
            "the outline of the extrusion has {} vertices; it needs at least 3",
            outline.len()
        )));
    }
    if !(thickness.is_finite() && thickness > 0.0) {
        return Err(degenerate(format!(
            "the thickness of the extrusion must be positive, not {}",
            crate::model::measure::mm(thickness)
        )));
    }
    let normal = newell_normal(outline)
        .try_normalize(0.0)
        .filter(|n| n.iter().all(|c| c.is_finite()))
        .ok_or_else(|| {
            degenerate("the outline of the extrusion encloses no area (its vertices are collinear or coincide)".into())
        })?;
    let offset = normal * thickness;
    let lift = |l: &[Point3]| l.iter().map(|p| p + offset).collect::<Vec<_>>();
    Ok(Loops {
        top: lift(outline),
        bottom: outline.to_vec(),
        holes: holes
            .iter()
            .map(|h| HoleLoops {
                top: lift(h),
                bottom: h.clone(),
            })
            .collect(),
    })
}

/// `loft(top, bottom)`: a plate between two matched loops, without holes;
/// `top[i]` is joined to `bottom[i]`. Nothing is checked here: that is
/// [`PlateGeometry::new`]'s job.
pub fn loft(top: Vec<Point3>, bottom: Vec<Point3>) -> Loops {
    Loops {
        top,
        bottom,
        holes: Vec::new(),
    }
}
