//! The joints' parameters, declared once each (LANGUAGE.md, "Contact types
//! and joints"; symbols from the paper's appendices A–D and Fig. 15).
//!
//! `joint_params!`, like `codes!` in `diagnostics.rs`, turns one
//! declaration per joint into both
//!
//! - the schema, a `&'static [Param]` that validation, the documentation,
//!   hover and completion read ([`JointKind::schema`]), and
//! - a typed struct (`TenonParams { count, width, … }`) whose
//!   `from_checked` fills every field from the checked arguments, with the
//!   constant defaults and the derived ones (`end_width = width`) resolved.
//!
//! A joint's `generate` reads its struct, and names a parameter it blames
//! through the struct's `NAME` (`TenonParams::NAME.width`), so a parameter
//! name it misspells is a compile error, not a silent 0. Ranges are the
//! schema's alone: the arguments were checked against them when the model
//! was lowered.
//!
//! Defaults, in the declarations: `[= v]` a constant (in internal units);
//! `[same p]` the resolved value of parameter `p`, declared before it;
//! `[contact]` none, it depends on the contact (the field is an `Option`).
//! `(shared P)` takes the whole entry from the constant `Param` `P`.

use crate::model::JointKind;
use crate::model::params::{COUNT_RANGE, Checked, FRACTION_RANGE, Param, Range, param as p};
use crate::model::units::Kind;

/// A resolved parameter value as a field of a typed struct.
pub trait ParamField: Copy {
    /// The field from the resolved number (the given value, else the
    /// default; `None` only for a default that depends on the contact).
    fn from_number(v: Option<f64>) -> Self;
    /// The field as a number, as [`crate::model::Joint::value`] gives it.
    fn to_number(self) -> Option<f64>;
}

impl ParamField for f64 {
    fn from_number(v: Option<f64>) -> f64 {
        // Only `[contact]` parameters resolve to `None`, and those are
        // declared `Option<f64>`; NaN would show in any output, 0 would not.
        v.unwrap_or(f64::NAN)
    }

    fn to_number(self) -> Option<f64> {
        Some(self)
    }
}

impl ParamField for usize {
    fn from_number(v: Option<f64>) -> usize {
        // A count was checked to be a whole number in 1..=64.
        v.map_or(0, |v| v.round().max(0.0) as usize)
    }

    fn to_number(self) -> Option<f64> {
        Some(self as f64)
    }
}

impl ParamField for Option<f64> {
    fn from_number(v: Option<f64>) -> Option<f64> {
        v
    }

    fn to_number(self) -> Option<f64> {
        self
    }
}

/// Declares the joints' parameters: for each joint its struct and schema
/// (see the module documentation for the forms of a parameter).
macro_rules! joint_params {
    (@param $field:ident, (shared $shared:ident)) => {
        $shared
    };
    (@param $field:ident, ($kind:expr, $range:expr, [$($default:tt)+], $text:literal, $symbol:literal, $meaning:literal)) => {
        p(
            stringify!($field),
            $kind,
            $range,
            joint_params!(@constant $($default)+),
            $text,
            $symbol,
            $meaning,
        )
    };
    (@constant same $other:ident) => { None };
    (@constant contact) => { None };
    (@constant = $v:expr) => { Some($v) };
    // The number of a parameter: given, else its default. `$other` is the
    // local that holds the resolved number of the parameter it follows.
    (@name $field:ident, (shared $shared:ident)) => {
        $shared.name
    };
    (@name $field:ident, ($($spec:tt)*)) => {
        stringify!($field)
    };
    (@number $checked:ident, $name:expr, (shared $shared:ident)) => {
        $checked.number($name).or($shared.default)
    };
    (@number $checked:ident, $name:expr, ($kind:expr, $range:expr, [same $other:ident], $($rest:tt)*)) => {
        $checked.number($name).or($other)
    };
    (@number $checked:ident, $name:expr, ($kind:expr, $range:expr, [contact], $($rest:tt)*)) => {
        $checked.number($name)
    };
    (@number $checked:ident, $name:expr, ($kind:expr, $range:expr, [= $v:expr], $($rest:tt)*)) => {
        $checked.number($name).or(Some($v))
    };
    ($(
        $(#[$meta:meta])*
        $joint:ident => $name:ident, $names:ident, $schema:ident {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ty = $spec:tt ),+ $(,)?
        }
    )+) => {
        $(
            #[doc = concat!("The schema of `", stringify!($name), "`, in declaration order.")]
            pub const $schema: &[Param] = &[$(joint_params!(@param $field, $spec)),+];

            $(#[$meta])*
            #[derive(Clone, Copy, Debug, PartialEq)]
            pub struct $name {
                $( $(#[$fmeta])* pub $field: $ty, )+
            }

            #[doc = concat!("The schema names of [`", stringify!($name), "`]'s fields, so that a joint names the argument it blames (`JointError::at`) or asks about (`JointContext::given`) without a string to misspell.")]
            #[derive(Clone, Copy, Debug)]
            pub struct $names {
                $(
                    #[doc = concat!("`", stringify!($field), "`.")]
                    pub $field: &'static str,
                )+
            }

            impl $name {
                /// The parameters' names as written.
                pub const NAME: $names = $names {
                    $( $field: joint_params!(@name $field, $spec), )+
                };

                /// Every parameter: the argument given in `checked`, else
                /// its default, derived defaults resolved.
                pub fn from_checked(checked: &Checked) -> $name {
                    $(
                        let $field: Option<f64> = joint_params!(
                            @number checked,
                            joint_params!(@name $field, $spec),
                            $spec
                        );
                    )+
                    $name {
                        $( $field: ParamField::from_number($field), )+
                    }
                }

                /// A parameter's value by its schema name; `None` for an
                /// unknown name and for a default that depends on the
                /// contact.
                pub fn value(&self, name: &str) -> Option<f64> {
                    $(
                        if joint_params!(@name $field, $spec) == name {
                            return ParamField::to_number(self.$field);
                        }
                    )+
                    None
                }
            }
        )+

        /// The typed parameters of a joint of any kind.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum JointParams {
            $(
                #[doc = concat!("[`", stringify!($name), "`].")]
                $joint($name),
            )+
        }

        impl JointParams {
            /// The parameters of a joint of `kind` (see each struct's
            /// `from_checked`).
            pub fn from_checked(kind: JointKind, checked: &Checked) -> JointParams {
                match kind {
                    $( JointKind::$joint => JointParams::$joint($name::from_checked(checked)), )+
                }
            }

            /// A parameter's value by its schema name (see each struct's
            /// `value`).
            pub fn value(&self, name: &str) -> Option<f64> {
                match self {
                    $( JointParams::$joint(p) => p.value(name), )+
                }
            }
        }

        /// The schema of a joint of `kind`.
        pub(crate) fn schema(kind: JointKind) -> &'static [Param] {
            match kind {
                $( JointKind::$joint => $schema, )+
            }
        }
    };
}

/// Every joint's `clearance`.
const CLEARANCE: Param = p(
    "clearance",
    Kind::Length,
    Range::NonNegative,
    Some(0.0),
    "0",
    "",
    "fit gap between the male and the female parts",
);

/// `[0, 90°)`: the dowels' inclination and the half-lap's slope.
const ACUTE: Range = Range::Between {
    min: 0.0,
    min_inclusive: true,
    max: std::f64::consts::FRAC_PI_2,
    max_inclusive: false,
};

joint_params! {
    /// Dowels through two face-to-face plates (appendix A, "Initial
    /// parameters").
    Dowel => DowelParams, DowelNames, DOWEL {
        /// `n_d`.
        count: usize = (Kind::Count, COUNT_RANGE, [= 1.0], "1", "n_d", "number of dowels"),
        /// `r`, mm.
        radius: f64 = (Kind::Length, Range::Positive, [= 6.0], "6mm", "r", "radius of a dowel"),
        /// `D`, mm.
        circle: f64 = (
            Kind::Length,
            Range::NonNegative,
            [= 0.0],
            "0",
            "D",
            "diameter of the circle the dowels stand on (0: one central dowel)"
        ),
        /// `α`, radians.
        angle: f64 = (
            Kind::Angle,
            ACUTE,
            [= 0.0],
            "0deg",
            "α",
            "inclination of the dowels from the plate normal"
        ),
        /// `s_1`, of the top plate, mm.
        top_offset: f64 = (
            Kind::Length,
            Range::NonNegative,
            [= 0.0],
            "0",
            "s_1",
            "depth by which the hole stops short of the top face"
        ),
        /// `s_2`, of the bottom plate, mm.
        bottom_offset: f64 = (
            Kind::Length,
            Range::NonNegative,
            [= 0.0],
            "0",
            "s_2",
            "depth by which the hole stops short of the bottom face"
        ),
        /// `n_p`.
        sides: usize = (
            Kind::Count,
            Range::Between {
                min: 3.0,
                min_inclusive: true,
                max: 64.0,
                max_inclusive: true,
            },
            [= 16.0],
            "16",
            "n_p",
            "sides of the polygon that discretises a dowel"
        ),
        /// Fit gap, mm.
        clearance: f64 = (shared CLEARANCE),
    }

    /// Through-tenons of a side-to-face contact (appendix B, "Initial
    /// parameters").
    Tenon => TenonParams, TenonNames, TENON {
        /// `n`.
        count: usize = (Kind::Count, COUNT_RANGE, [= 1.0], "1", "n", "number of tenons"),
        /// `W_s`, mm.
        width: f64 = (
            Kind::Length,
            Range::Positive,
            [= 50.0],
            "50mm",
            "W_s",
            "width of a tenon at its root"
        ),
        /// `W_e`, mm.
        end_width: f64 = (
            Kind::Length,
            Range::Positive,
            [same width],
            "= width",
            "W_e",
            "width of a tenon at its end"
        ),
        /// `S`, mm.
        spacing: f64 = (
            Kind::Length,
            Range::NonNegative,
            [= 50.0],
            "50mm",
            "S",
            "gap between two tenons"
        ),
        /// `l`, mm; `None`: through the mortise plate.
        length: Option<f64> = (
            Kind::Length,
            Range::Positive,
            [contact],
            "through",
            "l",
            "length of a tenon (through: the mortise plate's thickness along the insertion)"
        ),
        /// Offset along the contact zone, mm.
        shift: f64 = (
            Kind::Length,
            Range::Any,
            [= 0.0],
            "0",
            "",
            "offset of the tenon pattern along the contact zone"
        ),
        /// Fit gap, mm.
        clearance: f64 = (shared CLEARANCE),
    }

    /// Sunrise dovetails of an edgewise contact (appendix C, "Initial
    /// parameters").
    Dovetail => DovetailParams, DovetailNames, DOVETAIL {
        /// `n`.
        count: usize = (Kind::Count, COUNT_RANGE, [= 2.0], "2", "n", "number of fingers"),
        /// `w`, mm.
        width: f64 = (Kind::Length, Range::Positive, [= 40.0], "40mm", "w", "width of a finger"),
        /// `s`, mm.
        spacing: f64 = (
            Kind::Length,
            Range::NonNegative,
            [= 20.0],
            "20mm",
            "s",
            "gap between two fingers"
        ),
        /// `α`, radians.
        spread: f64 = (
            Kind::Angle,
            Range::Between {
                min: 0.0,
                min_inclusive: false,
                max: std::f64::consts::FRAC_PI_2,
                max_inclusive: false,
            },
            [= 20f64.to_radians()],
            "20deg",
            "α",
            "spread angle of the sunrise fingers"
        ),
        /// Fit gap, mm.
        clearance: f64 = (shared CLEARANCE),
    }

    /// Fingers of a side-to-side contact (appendix D, "Initial
    /// parameters").
    Finger => FingerParams, FingerNames, FINGER {
        /// `n_1`.
        count: usize = (
            Kind::Count,
            COUNT_RANGE,
            [= 2.0],
            "2",
            "n_1",
            "number of fingers of the first plate"
        ),
        /// `n_2`.
        count_other: usize = (
            Kind::Count,
            COUNT_RANGE,
            [same count],
            "= count",
            "n_2",
            "number of fingers of the second plate"
        ),
        /// `w_1`, mm.
        width: f64 = (
            Kind::Length,
            Range::Positive,
            [= 50.0],
            "50mm",
            "w_1",
            "width of a finger of the first plate"
        ),
        /// `w_2`, mm.
        width_other: f64 = (
            Kind::Length,
            Range::Positive,
            [same width],
            "= width",
            "w_2",
            "width of a finger of the second plate"
        ),
        /// `s`, mm.
        spacing: f64 = (
            Kind::Length,
            Range::NonNegative,
            [= 0.0],
            "0",
            "s",
            "gap between two fingers"
        ),
        /// Fit gap, mm.
        clearance: f64 = (shared CLEARANCE),
    }

    /// The half-lap of intersecting plates (Fig. 15).
    Halflap => HalflapParams, HalflapNames, HALFLAP {
        /// Fraction of the crossing cut into the first plate.
        depth: f64 = (
            Kind::Fraction,
            FRACTION_RANGE,
            [= 0.5],
            "0.5",
            "",
            "fraction of the crossing cut into the first plate"
        ),
        /// Guiding slope, radians.
        slope: f64 = (Kind::Angle, ACUTE, [= 0.0], "0deg", "", "guiding slope angle of the cut"),
        /// Fit gap, mm.
        clearance: f64 = (shared CLEARANCE),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::ParamValue;

    fn checked(args: &[(&'static str, f64)]) -> Checked {
        let mut c = Checked::default();
        for &(name, v) in args {
            c.values.insert(name, ParamValue::Number(v));
            c.given.insert(name);
        }
        c
    }

    #[test]
    fn given_values_and_constant_defaults_fill_the_struct() {
        let t = TenonParams::from_checked(&checked(&[("count", 3.0), ("spacing", 12.5)]));
        assert_eq!(
            t,
            TenonParams {
                count: 3,
                width: 50.0,
                end_width: 50.0,
                spacing: 12.5,
                length: None,
                shift: 0.0,
                clearance: 0.0,
            }
        );
        let d = DovetailParams::from_checked(&Checked::default());
        assert_eq!((d.count, d.width, d.spacing), (2, 40.0, 20.0));
        assert_eq!(d.spread, 20f64.to_radians());
        let w = DowelParams::from_checked(&checked(&[("clearance", 0.2)]));
        assert_eq!((w.count, w.radius, w.sides, w.clearance), (1, 6.0, 16, 0.2));
    }

    #[test]
    fn derived_defaults_follow_their_parameter_unless_given() {
        let t = TenonParams::from_checked(&checked(&[("width", 80.0), ("length", 30.0)]));
        assert_eq!((t.end_width, t.length), (80.0, Some(30.0)));
        let f = FingerParams::from_checked(&checked(&[("count", 4.0), ("width", 30.0)]));
        assert_eq!((f.count_other, f.width_other), (4, 30.0));
        let f = FingerParams::from_checked(&checked(&[("width", 30.0), ("width_other", 45.0)]));
        assert_eq!(
            (f.count, f.count_other, f.width, f.width_other),
            (2, 2, 30.0, 45.0)
        );
    }

    #[test]
    fn values_by_name_are_the_fields() {
        let f = JointParams::from_checked(JointKind::Finger, &checked(&[("count", 3.0)]));
        assert_eq!(f.value("count_other"), Some(3.0));
        assert_eq!(f.value("width_other"), Some(50.0));
        assert_eq!(f.value("widht"), None);
        let t = JointParams::from_checked(JointKind::Tenon, &Checked::default());
        assert_eq!(t.value("length"), None);
        assert_eq!(t.value("end_width"), Some(50.0));
    }

    #[test]
    fn names_are_the_schema_names() {
        let n = FingerParams::NAME;
        let names = [
            n.count,
            n.count_other,
            n.width,
            n.width_other,
            n.spacing,
            n.clearance,
        ];
        assert!(names.iter().eq(FINGER.iter().map(|p| &p.name)));
        assert_eq!(DowelParams::NAME.clearance, CLEARANCE.name);
        assert_eq!(TenonParams::NAME.end_width, "end_width");
    }

    #[test]
    fn the_schema_lists_the_declared_defaults() {
        let names: Vec<&str> = TENON.iter().map(|p| p.name).collect();
        assert_eq!(
            names,
            [
                "count",
                "width",
                "end_width",
                "spacing",
                "length",
                "shift",
                "clearance"
            ]
        );
        let end = &TENON[2];
        assert_eq!((end.default, end.default_text), (None, "= width"));
        assert_eq!(FINGER[0].default, Some(2.0));
        for kind in JointKind::ALL {
            assert_eq!(schema(kind).last().map(|p| p.name), Some("clearance"));
        }
    }
}
