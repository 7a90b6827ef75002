//! Contact types, joint kinds and their parameter schemas (LANGUAGE.md,
//! "Contact types and joints"; symbols from the paper's appendices A–D and Fig. 15).

use crate::model::joint_params::{self, JointParams};
use crate::model::params::{Checked, Param};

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

    /// The parameter schema, `clearance` included (declared with the
    /// joint's typed parameters in `joint_params.rs`).
    pub fn schema(self) -> &'static [Param] {
        joint_params::schema(self)
    }
}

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
    /// Every parameter, typed: the one given, else its default, derived
    /// defaults resolved.
    pub fn params(&self) -> JointParams {
        JointParams::from_checked(self.kind, &self.args)
    }

    /// A parameter's value by name: the one given, else its default; `None`
    /// for a name not in the schema and for a default that depends on the
    /// contact (`length`).
    pub fn value(&self, name: &str) -> Option<f64> {
        self.params().value(name)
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
        args.values
            .insert("width", crate::model::params::ParamValue::Number(80.0));
        let j = Joint {
            kind: JointKind::Tenon,
            args,
        };
        assert_eq!(j.value("end_width"), Some(80.0));
        assert_eq!(j.value("spacing"), Some(50.0));
        assert_eq!(j.value("length"), None);
    }
}
