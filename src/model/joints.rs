//! Contact types, joint kinds and their parameter schemas (LANGUAGE.md,
//! "Contact types and joints"; symbols from the paper's appendices A–D and Fig. 15).

use crate::model::params::{COUNT_RANGE, Checked, FRACTION_RANGE, Param, Range, param as p};
use crate::model::units::Kind;

/// The paper's five relative positions of two plates (Fig. 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ContactType {
    /// A face of one plate lies on a face of the other.
    FaceToFace,
    /// A side of one plate lies on a face of the other, inside it.
    SideToFace,
    /// `side_to_face` with the contact zone on the face plate's edge.
    Edgewise,
    /// A side of one plate lies on a side of the other.
    SideToSide,
    /// The plates' volumes cross.
    Intersecting,
}

impl ContactType {
    /// All five, in the order of the language reference.
    pub const ALL: [ContactType; 5] = [
        ContactType::FaceToFace,
        ContactType::SideToFace,
        ContactType::Edgewise,
        ContactType::SideToSide,
        ContactType::Intersecting,
    ];

    /// The keyword.
    pub fn as_str(self) -> &'static str {
        match self {
            ContactType::FaceToFace => "face_to_face",
            ContactType::SideToFace => "side_to_face",
            ContactType::Edgewise => "edgewise",
            ContactType::SideToSide => "side_to_side",
            ContactType::Intersecting => "intersecting",
        }
    }

    /// Parses the keyword.
    pub fn from_name(name: &str) -> Option<ContactType> {
        Self::ALL.into_iter().find(|t| t.as_str() == name)
    }

    /// The joint made for this contact type.
    pub fn default_joint(self) -> JointKind {
        match self {
            ContactType::FaceToFace => JointKind::Dowel,
            ContactType::SideToFace => JointKind::Tenon,
            ContactType::Edgewise => JointKind::Dovetail,
            ContactType::SideToSide => JointKind::Finger,
            ContactType::Intersecting => JointKind::Halflap,
        }
    }
}

/// The five parametric joints (paper section 5.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum JointKind {
    /// Dowels through two face-to-face plates (appendix A).
    Dowel,
    /// Through-tenons of a side-to-face contact (appendix B).
    Tenon,
    /// Sunrise dovetails of an edgewise contact (appendix C).
    Dovetail,
    /// Fingers of a side-to-side contact (appendix D).
    Finger,
    /// Half-lap of intersecting plates (Fig. 15).
    Halflap,
}

impl JointKind {
    /// All five.
    pub const ALL: [JointKind; 5] = [
        JointKind::Dowel,
        JointKind::Tenon,
        JointKind::Dovetail,
        JointKind::Finger,
        JointKind::Halflap,
    ];

    /// The name as written.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Dowel => "dowel",
            JointKind::Tenon => "tenon",
            JointKind::Dovetail => "dovetail",
            JointKind::Finger => "finger",
            JointKind::Halflap => "halflap",
        }
    }

    /// Parses the name.
    pub fn from_name(name: &str) -> Option<JointKind> {
        Self::ALL.into_iter().find(|j| j.as_str() == name)
    }

    /// The contact type the joint is made for.
    pub fn contact_type(self) -> ContactType {
        match self {
            JointKind::Dowel => ContactType::FaceToFace,
            JointKind::Tenon => ContactType::SideToFace,
            JointKind::Dovetail => ContactType::Edgewise,
            JointKind::Finger => ContactType::SideToSide,
            JointKind::Halflap => ContactType::Intersecting,
        }
    }

    /// The parameter schema, `clearance` included.
    pub fn schema(self) -> &'static [Param] {
        match self {
            JointKind::Dowel => DOWEL,
            JointKind::Tenon => TENON,
            JointKind::Dovetail => DOVETAIL,
            JointKind::Finger => FINGER,
            JointKind::Halflap => HALFLAP,
        }
    }
}

const CLEARANCE: Param = p(
    "clearance",
    Kind::Length,
    Range::NonNegative,
    Some(0.0),
    "0",
    "",
    "fit gap between the male and the female parts",
);

const DOWEL: &[Param] = &[
    p(
        "count",
        Kind::Count,
        COUNT_RANGE,
        Some(1.0),
        "1",
        "n_d",
        "number of dowels",
    ),
    p(
        "radius",
        Kind::Length,
        Range::Positive,
        Some(6.0),
        "6mm",
        "r",
        "radius of a dowel",
    ),
    p(
        "circle",
        Kind::Length,
        Range::NonNegative,
        Some(0.0),
        "0",
        "D",
        "diameter of the circle the dowels stand on (0: one central dowel)",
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
        Some(0.0),
        "0deg",
        "α",
        "inclination of the dowels from the plate normal",
    ),
    p(
        "top_offset",
        Kind::Length,
        Range::NonNegative,
        Some(0.0),
        "0",
        "s_1",
        "depth by which the hole stops short of the top face",
    ),
    p(
        "bottom_offset",
        Kind::Length,
        Range::NonNegative,
        Some(0.0),
        "0",
        "s_2",
        "depth by which the hole stops short of the bottom face",
    ),
    p(
        "sides",
        Kind::Count,
        Range::Between {
            min: 3.0,
            min_inclusive: true,
            max: 64.0,
            max_inclusive: true,
        },
        Some(16.0),
        "16",
        "n_p",
        "sides of the polygon that discretises a dowel",
    ),
    CLEARANCE,
];

const TENON: &[Param] = &[
    p(
        "count",
        Kind::Count,
        COUNT_RANGE,
        Some(1.0),
        "1",
        "n",
        "number of tenons",
    ),
    p(
        "width",
        Kind::Length,
        Range::Positive,
        Some(50.0),
        "50mm",
        "W_s",
        "width of a tenon at its root",
    ),
    p(
        "end_width",
        Kind::Length,
        Range::Positive,
        None,
        "= width",
        "W_e",
        "width of a tenon at its end",
    ),
    p(
        "spacing",
        Kind::Length,
        Range::NonNegative,
        Some(50.0),
        "50mm",
        "S",
        "gap between two tenons",
    ),
    p(
        "length",
        Kind::Length,
        Range::Positive,
        None,
        "through",
        "l",
        "length of a tenon (through: the mortise plate's thickness along the insertion)",
    ),
    p(
        "shift",
        Kind::Length,
        Range::Any,
        Some(0.0),
        "0",
        "",
        "offset of the tenon pattern along the contact zone",
    ),
    CLEARANCE,
];

const DOVETAIL: &[Param] = &[
    p(
        "count",
        Kind::Count,
        COUNT_RANGE,
        Some(2.0),
        "2",
        "n",
        "number of fingers",
    ),
    p(
        "width",
        Kind::Length,
        Range::Positive,
        Some(40.0),
        "40mm",
        "w",
        "width of a finger",
    ),
    p(
        "spacing",
        Kind::Length,
        Range::NonNegative,
        Some(20.0),
        "20mm",
        "s",
        "gap between two fingers",
    ),
    p(
        "spread",
        Kind::Angle,
        Range::Between {
            min: 0.0,
            min_inclusive: false,
            max: std::f64::consts::FRAC_PI_2,
            max_inclusive: false,
        },
        Some(20f64.to_radians()),
        "20deg",
        "α",
        "spread angle of the sunrise fingers",
    ),
    CLEARANCE,
];

const FINGER: &[Param] = &[
    p(
        "count",
        Kind::Count,
        COUNT_RANGE,
        Some(2.0),
        "2",
        "n_1",
        "number of fingers of the first plate",
    ),
    p(
        "count_other",
        Kind::Count,
        COUNT_RANGE,
        None,
        "= count",
        "n_2",
        "number of fingers of the second plate",
    ),
    p(
        "width",
        Kind::Length,
        Range::Positive,
        Some(50.0),
        "50mm",
        "w_1",
        "width of a finger of the first plate",
    ),
    p(
        "width_other",
        Kind::Length,
        Range::Positive,
        None,
        "= width",
        "w_2",
        "width of a finger of the second plate",
    ),
    p(
        "spacing",
        Kind::Length,
        Range::NonNegative,
        Some(0.0),
        "0",
        "s",
        "gap between two fingers",
    ),
    CLEARANCE,
];

const HALFLAP: &[Param] = &[
    p(
        "depth",
        Kind::Fraction,
        FRACTION_RANGE,
        Some(0.5),
        "0.5",
        "",
        "fraction of the crossing cut into the first plate",
    ),
    p(
        "slope",
        Kind::Angle,
        Range::Between {
            min: 0.0,
            min_inclusive: true,
            max: std::f64::consts::FRAC_PI_2,
            max_inclusive: false,
        },
        Some(0.0),
        "0deg",
        "",
        "guiding slope angle of the cut",
    ),
    CLEARANCE,
];

/// A joint with its checked parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Which joint.
    pub kind: JointKind,
    /// The arguments that were written (defaults are not filled in here, so
    /// that a reader can tell "given" from "default"; see [`Joint::value`]).
    pub args: Checked,
}

impl Joint {
    /// A parameter's value: the one given, else its default; `None` for a
    /// default that depends on the contact (`length`) or another parameter
    /// that is itself resolved here (`end_width`, `count_other`, `width_other`).
    pub fn value(&self, name: &str) -> Option<f64> {
        if let Some(v) = self.args.number(name) {
            return Some(v);
        }
        let param = self.kind.schema().iter().find(|p| p.name == name)?;
        match (self.kind, name) {
            (JointKind::Tenon, "end_width") => self.value("width"),
            (JointKind::Finger, "count_other") => self.value("count"),
            (JointKind::Finger, "width_other") => self.value("width"),
            _ => param.default,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for t in ContactType::ALL {
            assert_eq!(ContactType::from_name(t.as_str()), Some(t));
            assert_eq!(t.default_joint().contact_type(), t);
        }
        for j in JointKind::ALL {
            assert_eq!(JointKind::from_name(j.as_str()), Some(j));
            assert!(j.schema().iter().any(|p| p.name == "clearance"));
        }
    }

    #[test]
    fn derived_defaults_follow_their_parameter() {
        let mut args = Checked::default();
        args.values.insert(
            "width",
            (
                crate::model::params::ParamValue::Number(80.0),
                Default::default(),
            ),
        );
        let j = Joint {
            kind: JointKind::Tenon,
            args,
        };
        assert_eq!(j.value("end_width"), Some(80.0));
        assert_eq!(j.value("spacing"), Some(50.0));
        assert_eq!(j.value("length"), None);
    }
}
