//! Schemas and values of the file-wide settings: `tolerance`, `machine`,
//! `robot`, and the insertion constraints `cone` / `direction`.

use crate::geometry::{Point3, Vector3};
use crate::model::params::{Checked, Param, Range};
use crate::model::units::Kind;

/// A setting: a parameter without an appendix symbol.
const fn p(
    name: &'static str,
    kind: Kind,
    range: Range,
    default: Option<f64>,
    default_text: &'static str,
    meaning: &'static str,
) -> Param {
    crate::model::params::param(name, kind, range, default, default_text, "", meaning)
}

/// `tolerance(…)` keys. `area` is in the square of the file unit and is
/// converted separately; `planarity` is an addition to the contract.
pub const TOLERANCE: &[Param] = &[
    p(
        "distance",
        Kind::Length,
        // At most 10 mm: a gap wider than a plate is thick is no contact,
        // and a huge tolerance makes every pair a candidate and every
        // measure overflow.
        Range::Between {
            min: 0.0,
            min_inclusive: true,
            max: MAX_DISTANCE,
            max_inclusive: true,
        },
        Some(0.1),
        "0.1mm",
        "largest gap between two faces still in contact",
    ),
    p(
        "angle",
        Kind::Angle,
        Range::Between {
            min: 0.0,
            min_inclusive: true,
            max: std::f64::consts::FRAC_PI_2,
            max_inclusive: false,
        },
        Some(0.5f64 * std::f64::consts::PI / 180.0),
        "0.5deg",
        "largest angle between two normals still parallel",
    ),
    p(
        "area",
        Kind::Number,
        Range::NonNegative,
        Some(1.0),
        "1",
        "smallest overlap area of a contact, in the square of the file unit",
    ),
    p(
        "planarity",
        Kind::Length,
        Range::NonNegative,
        Some(DEFAULT_PLANARITY),
        "0.3mm",
        "largest distance of a vertex from its face's plane",
    ),
];

/// The largest `tolerance(distance: …)`, mm.
pub const MAX_DISTANCE: f64 = 10.0;

/// Default planarity tolerance of plate faces, mm: a fabrication tolerance,
/// not a float precision (issue 9; reasoning at
/// [`GeometryTolerance::DEFAULT_PLANARITY`](crate::model::plate::GeometryTolerance::DEFAULT_PLANARITY)).
pub const DEFAULT_PLANARITY: f64 = 0.3;

/// Contact detection and validation tolerances, internal units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Largest plane distance of two faces in contact, mm.
    pub distance: f64,
    /// Largest angle between parallel normals, radians.
    pub angle: f64,
    /// Smallest contact zone area, mm².
    pub area: f64,
    /// Largest off-plane deviation of a face vertex, mm.
    pub planarity: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            distance: 0.1,
            angle: 0.5f64.to_radians(),
            area: 1.0,
            planarity: DEFAULT_PLANARITY,
        }
    }
}

/// G-code dialects.
pub const POSTS: &[&str] = &["linuxcnc", "fanuc", "grbl"];
/// Corner notches of inner corners.
pub const NOTCHES: &[&str] = &["dogbone", "tbone", "none"];
/// Robot models with a kinematic description.
pub const ROBOT_MODELS: &[&str] = &["abb_irb6400", "abb_irb2400", "kuka_kr150_r3100"];

/// `machine NAME(…)` keys.
pub const MACHINE: &[Param] = &[
    p(
        "post",
        Kind::Choice(POSTS),
        Range::Any,
        None,
        "linuxcnc",
        "G-code dialect",
    ),
    p(
        "axes",
        Kind::Count,
        Range::Between {
            min: 3.0,
            min_inclusive: true,
            max: 5.0,
            max_inclusive: true,
        },
        Some(5.0),
        "5",
        "number of axes, 3 or 5",
    ),
    p(
        "tool",
        Kind::Length,
        Range::Positive,
        Some(12.0),
        "12mm",
        "tool diameter",
    ),
    p(
        "flutes",
        Kind::Count,
        Range::Between {
            min: 1.0,
            min_inclusive: true,
            max: 16.0,
            max_inclusive: true,
        },
        Some(2.0),
        "2",
        "number of flutes of the tool",
    ),
    p(
        "spindle",
        Kind::Number,
        Range::Positive,
        Some(18000.0),
        "18000",
        "spindle speed, rpm",
    ),
    p(
        "feed",
        Kind::Number,
        Range::Positive,
        Some(6000.0),
        "6000",
        "feed rate, mm/min",
    ),
    p(
        "plunge",
        Kind::Number,
        Range::Positive,
        Some(2000.0),
        "2000",
        "plunge rate, mm/min",
    ),
    p(
        "stepdown",
        Kind::Length,
        Range::Positive,
        Some(10.0),
        "10mm",
        "depth of one pass",
    ),
    p(
        "safe_height",
        Kind::Length,
        Range::Positive,
        Some(30.0),
        "30mm",
        "height of rapid moves above the plate",
    ),
    p(
        "notch",
        Kind::Choice(NOTCHES),
        Range::Any,
        None,
        "dogbone",
        "corner notch of inner corners",
    ),
    p(
        "overcut",
        Kind::Length,
        Range::NonNegative,
        Some(1.0),
        "1mm",
        "depth of the last pass below the face on the table",
    ),
    p(
        "max_tilt",
        Kind::Angle,
        Range::Between {
            min: 0.0,
            min_inclusive: true,
            max: std::f64::consts::FRAC_PI_2,
            max_inclusive: true,
        },
        Some(std::f64::consts::FRAC_PI_3),
        "60deg",
        "largest tilt of the tool from vertical (5 axes)",
    ),
    p(
        "bed",
        Kind::Size,
        Range::Any,
        None,
        "none",
        "largest plate the machine takes, (length, width)",
    ),
    p(
        "flip",
        Kind::PlateList,
        Range::Any,
        None,
        "[]",
        "plates laid top face down on the table",
    ),
];

/// `robot NAME(…)` keys.
pub const ROBOT: &[Param] = &[
    p(
        "model",
        Kind::Choice(ROBOT_MODELS),
        Range::Any,
        None,
        "abb_irb6400",
        "robot model",
    ),
    p(
        "base",
        Kind::Point,
        Range::Any,
        None,
        "(0, 0, 0)",
        "position of the robot base",
    ),
    p(
        "stack",
        Kind::Point,
        Range::Any,
        None,
        "none",
        "point where plates are picked",
    ),
    p(
        "approach",
        Kind::Length,
        Range::NonNegative,
        Some(100.0),
        "100mm",
        "distance of the approach along the insertion vector",
    ),
    p(
        "retreat",
        Kind::Length,
        Range::NonNegative,
        Some(10.0),
        "10mm",
        "distance of the retreat after release",
    ),
    p(
        "speed",
        Kind::Number,
        Range::Positive,
        Some(250.0),
        "250",
        "travel speed, mm/s",
    ),
    p(
        "safe",
        Kind::Point,
        Range::Any,
        None,
        "flange at zero joints",
        "where the arm waits between plates (ROBOT.md, frames 0 and 4)",
    ),
    p(
        "modules",
        Kind::Names,
        Range::Any,
        None,
        "all",
        "the modules the robot assembles, one program each",
    ),
    p(
        "tool",
        Kind::Point,
        Range::Any,
        None,
        "(0, 0, 0)",
        "TCP offset from the flange, in the flange's axes",
    ),
];

/// `cone(AXIS, HALF_ANGLE)`: positional or `axis:` / `angle:`.
pub const CONE: &[Param] = &[
    p(
        "axis",
        Kind::Vector,
        Range::Any,
        None,
        "required",
        "axis of the cone",
    ),
    p(
        "angle",
        Kind::Angle,
        Range::Between {
            min: 0.0,
            min_inclusive: false,
            max: std::f64::consts::PI,
            max_inclusive: true,
        },
        None,
        "required",
        "half angle of the cone",
    ),
];

/// `direction(V)`: positional or `vector:`.
pub const DIRECTION: &[Param] = &[p(
    "vector",
    Kind::Vector,
    Range::Any,
    None,
    "required",
    "the only allowed direction",
)];

/// The CNC machine (used from the fabrication stage on).
#[derive(Clone, Debug, PartialEq)]
pub struct Machine {
    /// The name given in the file.
    pub name: String,
    /// G-code dialect.
    pub post: &'static str,
    /// 3 or 5.
    pub axes: u32,
    /// Tool diameter, mm.
    pub tool: f64,
    /// Flutes of the tool.
    pub flutes: u32,
    /// Spindle speed, rpm.
    pub spindle: f64,
    /// Feed, mm/min.
    pub feed: f64,
    /// Plunge feed, mm/min.
    pub plunge: f64,
    /// Depth of one pass, mm.
    pub stepdown: f64,
    /// Rapid height, mm.
    pub safe_height: f64,
    /// Corner notch.
    pub notch: &'static str,
    /// Depth of the last pass below the face on the table, mm.
    pub overcut: f64,
    /// Largest tilt of the tool from vertical, radians.
    pub max_tilt: f64,
    /// The bed, (length, width) mm, if limited.
    pub bed: Option<(f64, f64)>,
    /// The plates laid top face down (indices into the model's plates).
    /// Where the statement and its keys are written is the source map's
    /// (`SourceMap::machine`, `machine_args`).
    pub flip: Vec<usize>,
}

impl Default for Machine {
    /// The machine of a file without a `machine` statement (LANGUAGE.md's
    /// defaults).
    fn default() -> Machine {
        Machine::from_checked("default".into(), &Checked::default())
    }
}

impl Machine {
    /// From checked arguments, defaults filled in.
    pub fn from_checked(name: String, c: &Checked) -> Machine {
        Machine {
            name,
            post: c.choice("post").unwrap_or("linuxcnc"),
            axes: c.number_or("axes", 5.0) as u32,
            tool: c.number_or("tool", 12.0),
            flutes: c.number_or("flutes", 2.0) as u32,
            spindle: c.number_or("spindle", 18000.0),
            feed: c.number_or("feed", 6000.0),
            plunge: c.number_or("plunge", 2000.0),
            stepdown: c.number_or("stepdown", 10.0),
            safe_height: c.number_or("safe_height", 30.0),
            notch: c.choice("notch").unwrap_or("dogbone"),
            overcut: c.number_or("overcut", 1.0),
            max_tilt: c.number_or("max_tilt", std::f64::consts::FRAC_PI_3),
            bed: c.size("bed"),
            flip: Vec::new(),
        }
    }
}

/// The assembly robot (used from the robot stage on).
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The name given in the file.
    pub name: String,
    /// Robot model.
    pub model: &'static str,
    /// Base position, mm.
    pub base: Point3,
    /// Pick point, mm, if given.
    pub stack: Option<Point3>,
    /// Approach distance, mm.
    pub approach: f64,
    /// Retreat distance, mm.
    pub retreat: f64,
    /// Speed, mm/s.
    pub speed: f64,
    /// Where the arm waits between plates, mm, if given.
    pub safe: Option<Point3>,
    /// The modules the robot assembles, if given (where each is written:
    /// `SourceMap::robot_modules`).
    pub modules: Option<Vec<String>>,
    /// TCP offset from the flange, mm.
    pub tool: Vector3,
}

impl Robot {
    /// From checked arguments, defaults filled in.
    pub fn from_checked(name: String, c: &Checked) -> Robot {
        Robot {
            name,
            model: c.choice("model").unwrap_or("abb_irb6400"),
            base: c.point("base").unwrap_or_else(Point3::origin),
            stack: c.point("stack"),
            approach: c.number_or("approach", 100.0),
            retreat: c.number_or("retreat", 10.0),
            speed: c.number_or("speed", 250.0),
            safe: c.point("safe"),
            modules: c
                .names("modules")
                .map(|names| names.iter().map(|(n, _)| n.clone()).collect()),
            tool: c.point("tool").map_or_else(Vector3::zeros, |p| p.coords),
        }
    }
}

/// An insertion constraint written in the file (LANGUAGE.md, "Insertion constraints").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    /// Unit vectors within `half_angle` (radians) of the unit `axis`.
    Cone {
        /// Unit axis.
        axis: Vector3,
        /// Half angle, radians, in (0, π].
        half_angle: f64,
    },
    /// Exactly this unit vector.
    Direction(Vector3),
}
