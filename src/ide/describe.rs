//! How the model's quantities read in hovers, inlay hints and completion
//! details: vectors, angles, areas, steps, joints and parameters.

use std::fmt::Write;

use crate::assembly::SolvedStep;
use crate::geometry::vector_text;
use crate::model::params::{self, Param, ParamValue, Range};
use crate::model::units::Kind;
use crate::model::{Constraint, Joint, JointKind};

/// An angle in degrees, radians given: `90°`, `42.5°`.
pub fn degrees(radians: f64) -> String {
    format!(
        "{}°",
        params::trim((radians.to_degrees() * 10.0).round() / 10.0)
    )
}

/// An area in mm², rounded.
pub fn area(mm2: f64) -> String {
    format!("{} mm²", params::trim(mm2.round()))
}

/// What a step does, in a few words.
pub fn step_summary(s: &SolvedStep) -> String {
    match &s.insertion {
        Some(i) => format!(
            "step {} of `{}`: inserted along {}, margin {}",
            s.step.index,
            s.module,
            vector_text(&i.vector),
            degrees(i.margin)
        ),
        None if s.contacts.is_empty() => format!(
            "step {} of `{}`: touches nothing placed (needs a support)",
            s.step.index, s.module
        ),
        None => format!(
            "step {} of `{}`: infeasible, no insertion vector",
            s.step.index, s.module
        ),
    }
}

/// A joint with the parameters written for it: `dowel(count: 2)`.
pub fn joint_values(j: &Joint) -> String {
    let given: Vec<String> = j
        .kind
        .schema()
        .iter()
        .filter_map(|p| match j.args.values.get(p.name) {
            Some(ParamValue::Number(v)) => Some(format!("{}: {}", p.name, number(*v, p.kind))),
            Some(ParamValue::Choice(c)) => Some(format!("{}: {c}", p.name)),
            _ => None,
        })
        .collect();
    if given.is_empty() {
        format!("`{}`", j.kind.as_str())
    } else {
        format!("`{}({})`", j.kind.as_str(), given.join(", "))
    }
}

/// A value in internal units, shown in the unit users read.
fn number(v: f64, kind: Kind) -> String {
    match kind {
        Kind::Length => format!("{}mm", params::trim(v)),
        Kind::Angle => format!("{}deg", params::trim(v.to_degrees())),
        _ => params::trim(v),
    }
}

/// An insertion constraint as it reads in the language.
pub fn constraint_text(c: &Constraint) -> String {
    match c {
        Constraint::Cone { axis, half_angle } => {
            format!("`cone({}, {})`", vector_text(axis), degrees(*half_angle))
        }
        Constraint::Direction(v) => format!("`direction({})`", vector_text(v)),
    }
}

/// How a value kind is described in hovers and completion details.
pub fn kind_text(kind: Kind) -> String {
    match kind {
        Kind::Length => "length (in the file's `units` unless a unit is written)".into(),
        Kind::Angle => "angle (degrees unless a unit is written)".into(),
        Kind::Count => "whole number".into(),
        Kind::Number => "number".into(),
        Kind::Fraction => "fraction between 0 and 1".into(),
        Kind::Point => "point `(x, y, z)`".into(),
        Kind::Vector => "vector `(x, y, z)`".into(),
        Kind::Choice(names) => format!(
            "one of {}",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Kind::Points => "list of points `[(x, y, z), …]`".into(),
        Kind::Loops => "list of loops `[[(x, y, z), …], …]`".into(),
        Kind::Size => "size `(length, width)`".into(),
        Kind::PlateList => "list of plates".into(),
        Kind::Names => "list of names `[a, b]`".into(),
    }
}

/// The documentation of one parameter, from its schema.
pub fn parameter(form: &str, p: &Param) -> String {
    let mut out = format!("**`{}`**", p.name);
    if !p.symbol.is_empty() {
        let _ = write!(out, " ({})", p.symbol);
    }
    let _ = write!(out, " of `{form}`: {}\n\n{}", p.meaning, kind_text(p.kind));
    if p.range != Range::Any {
        let _ = write!(out, ", {}", params::range_text(p.range, p.kind));
    }
    let _ = write!(out, " · default: {}", p.default_text);
    out
}

fn appendix(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Dowel => "appendix A",
        JointKind::Tenon => "appendix B",
        JointKind::Dovetail => "appendix C",
        JointKind::Finger => "appendix D",
        JointKind::Halflap => "Fig. 15",
    }
}

/// The documentation of a joint: its appendix and its parameters.
pub fn joint(kind: JointKind) -> String {
    let mut out = format!(
        "**joint `{}`** ({}), for `{}` contacts\n\n",
        kind.as_str(),
        appendix(kind),
        kind.contact_type().as_str()
    );
    for p in kind.schema() {
        let _ = write!(out, "- `{}`", p.name);
        if !p.symbol.is_empty() {
            let _ = write!(out, " ({})", p.symbol);
        }
        let _ = writeln!(out, ": {} (default {})", p.meaning, p.default_text);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_read_well() {
        assert_eq!(degrees(std::f64::consts::FRAC_PI_2), "90°");
        assert_eq!(degrees(0.5f64.to_radians()), "0.5°");
    }

    #[test]
    fn a_parameter_shows_its_schema() {
        let count = &JointKind::Dowel.schema()[0];
        let text = parameter("dowel", count);
        assert!(text.contains("(n_d)"), "{text}");
        assert!(text.contains("number of dowels"), "{text}");
        assert!(text.contains("1..=64"), "{text}");
        assert!(text.contains("default: 1"), "{text}");
    }
}
