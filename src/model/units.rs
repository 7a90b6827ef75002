//! Units and value kinds: every number written in a file becomes millimetres,
//! radians, a count or a plain number here, or a diagnostic at that token.

use crate::diagnostics::{Diagnostic, code};
use crate::geometry::{Point3, Vector3};
use crate::syntax::ast::{Number, UnitSuffix, Value};

/// The unit of bare lengths in a file (`units mm;`, the default) or an import.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LengthUnit {
    /// Millimetres: the unit used inside platesd.
    #[default]
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

impl LengthUnit {
    /// Parses `mm`, `cm` or `m`.
    pub fn from_name(name: &str) -> Option<LengthUnit> {
        match name {
            "mm" => Some(LengthUnit::Mm),
            "cm" => Some(LengthUnit::Cm),
            "m" => Some(LengthUnit::M),
            _ => None,
        }
    }

    /// Millimetres per unit.
    pub fn to_mm(self) -> f64 {
        match self {
            LengthUnit::Mm => 1.0,
            LengthUnit::Cm => 10.0,
            LengthUnit::M => 1000.0,
        }
    }

    /// The unit as written.
    pub fn as_str(self) -> &'static str {
        match self {
            LengthUnit::Mm => "mm",
            LengthUnit::Cm => "cm",
            LengthUnit::M => "m",
        }
    }
}

/// What kind of value a parameter expects; used for messages and hover.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A length (`20`, `2cm`): converted to millimetres.
    Length,
    /// An angle (`30`, `30deg`, `0.5rad`): converted to radians.
    Angle,
    /// A whole number without unit.
    Count,
    /// A plain number without unit.
    Number,
    /// A fraction strictly between 0 and 1, without unit.
    Fraction,
    /// A point `(x, y, z)` of lengths.
    Point,
    /// A vector `(x, y, z)` of plain numbers.
    Vector,
    /// One of a fixed set of names.
    Choice(&'static [&'static str]),
    /// A list of points `[(x, y, z), …]`: a loop.
    Points,
    /// A list of loops `[[(x, y, z), …], …]`.
    Loops,
    /// Two lengths `(length, width)`: a size in a plane (a machine's bed).
    Size,
    /// A list of plate references `[lid, "box.3"]`: names, or `IMPORT.INDEX`
    /// and `IMPORT.ID` references written as strings.
    PlateList,
    /// A list of names `[a, b]` (the robot's `modules`).
    Names,
}

impl Kind {
    /// How the kind is named in messages: "expected a length".
    pub fn describe(self) -> String {
        match self {
            Kind::Length => "a length (e.g. `20`, `20mm`, `2cm`)".into(),
            Kind::Angle => "an angle (e.g. `30`, `30deg`, `0.5rad`)".into(),
            Kind::Count => "a whole number".into(),
            Kind::Number => "a number".into(),
            Kind::Fraction => "a fraction between 0 and 1".into(),
            Kind::Point => "a point `(x, y, z)`".into(),
            Kind::Vector => "a vector `(x, y, z)`".into(),
            Kind::Choice(names) => format!("one of {}", list_names(names)),
            Kind::Points => "a list of points `[(x, y, z), …]`".into(),
            Kind::Loops => "a list of loops `[[(x, y, z), …], …]`".into(),
            Kind::Size => "two lengths `(length, width)`".into(),
            Kind::PlateList => "a list of plates `[lid, \"box.3\"]`".into(),
            Kind::Names => "a list of names `[a, b]`".into(),
        }
    }
}

/// "`a`, `b` or `c`"
pub fn list_names(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.len() {
        0 => String::new(),
        1 => quoted[0].clone(),
        n => format!("{} or {}", quoted[..n - 1].join(", "), quoted[n - 1]),
    }
}

/// Converts values in the context of a file's length unit.
#[derive(Clone, Copy, Debug)]
pub struct Units {
    /// The unit of bare lengths.
    pub length: LengthUnit,
}

fn wrong_kind(value: &Value, kind: Kind, what: &str) -> Diagnostic {
    Diagnostic::error(
        code::WRONG_KIND,
        value.span(),
        format!("expected {} for {what}", kind.describe()),
    )
    .with_label(format!("found {}", describe_value(value)))
}

/// How a written value is named in messages.
pub fn describe_value(value: &Value) -> String {
    match value {
        Value::Number(n) => match n.unit {
            Some(u) if u.is_length() => format!("the length `{}{}`", n.value, u.as_str()),
            Some(u) => format!("the angle `{}{}`", n.value, u.as_str()),
            None => format!("the number `{}`", n.value),
        },
        Value::String(_) => "a string".into(),
        Value::Ident(i) => format!("the name `{}`", i.name),
        Value::Tuple(items, _) => format!("a tuple of {} values", items.len()),
        Value::List(items, _) => format!("a list of {} values", items.len()),
        Value::Call(c) => format!("a call of `{}`", c.name.name),
    }
}

impl Units {
    /// A length in millimetres. Bare numbers are in the file's unit.
    pub fn length(&self, value: &Value, what: &str) -> Result<f64, Diagnostic> {
        let mm = match value {
            Value::Number(Number { value: v, unit, .. }) => match unit {
                None => v * self.length.to_mm(),
                Some(UnitSuffix::Mm) => *v,
                Some(UnitSuffix::Cm) => v * 10.0,
                Some(UnitSuffix::M) => v * 1000.0,
                Some(UnitSuffix::Deg | UnitSuffix::Rad) => {
                    return Err(wrong_kind(value, Kind::Length, what));
                }
            },
            _ => return Err(wrong_kind(value, Kind::Length, what)),
        };
        if !mm.is_finite() {
            // `1e306m`: a finite number whose millimetres are not.
            return Err(Diagnostic::error(
                code::OUT_OF_RANGE,
                value.span(),
                format!("{} is too large for {what}", describe_value(value)),
            )
            .with_label("in millimetres, beyond the largest 64-bit float (about 1.8e308)")
            .with_note(
                "write the length in a unit platesd can hold; real plates are under a kilometre",
            ));
        }
        Ok(mm)
    }

    /// An angle in radians. Bare numbers are degrees.
    pub fn angle(&self, value: &Value, what: &str) -> Result<f64, Diagnostic> {
        match value {
            Value::Number(Number { value: v, unit, .. }) => match unit {
                None | Some(UnitSuffix::Deg) => Ok(v.to_radians()),
                Some(UnitSuffix::Rad) => Ok(*v),
                Some(_) => Err(wrong_kind(value, Kind::Angle, what)),
            },
            _ => Err(wrong_kind(value, Kind::Angle, what)),
        }
    }

    /// A plain number: no unit allowed.
    pub fn number(&self, value: &Value, what: &str) -> Result<f64, Diagnostic> {
        match value {
            Value::Number(Number {
                value: v,
                unit: None,
                ..
            }) => Ok(*v),
            _ => Err(wrong_kind(value, Kind::Number, what)),
        }
    }

    /// A whole number without unit.
    pub fn count(&self, value: &Value, what: &str) -> Result<i64, Diagnostic> {
        match value {
            Value::Number(Number {
                value: v,
                unit: None,
                ..
            }) if v.fract() == 0.0 && v.abs() < 1e15 => Ok(*v as i64),
            // A whole number all the same (`18446744073709551617`); the
            // bound keeps it exact in the f64 it was read as.
            Value::Number(Number {
                value: v,
                unit: None,
                ..
            }) if v.fract() == 0.0 => Err(Diagnostic::error(
                code::OUT_OF_RANGE,
                value.span(),
                format!("this whole number is too large for {what}"),
            )
            .with_label("counts stop below 10^15")
            .with_note("use a count in the range the parameter's documentation gives")),
            _ => Err(wrong_kind(value, Kind::Count, what)),
        }
    }

    /// A point of three lengths, in millimetres.
    pub fn point(&self, value: &Value, what: &str) -> Result<Point3, Diagnostic> {
        let Value::Tuple(items, span) = value else {
            return Err(wrong_kind(value, Kind::Point, what));
        };
        if items.len() != 3 {
            return Err(Diagnostic::error(
                code::WRONG_KIND,
                *span,
                format!(
                    "a point has three coordinates, this one has {}",
                    items.len()
                ),
            )
            .with_label(format!("expected `(x, y, z)` for {what}")));
        }
        let mut c = [0.0; 3];
        for (slot, item) in c.iter_mut().zip(items) {
            *slot = self.length(item, "a coordinate")?;
        }
        Ok(Point3::new(c[0], c[1], c[2]))
    }

    /// A vector of three plain numbers (a direction: lengths are accepted
    /// and converted, since a uniform scale does not change a direction).
    pub fn vector(&self, value: &Value, what: &str) -> Result<Vector3, Diagnostic> {
        let Value::Tuple(items, span) = value else {
            return Err(wrong_kind(value, Kind::Vector, what));
        };
        if items.len() != 3 {
            return Err(Diagnostic::error(
                code::WRONG_KIND,
                *span,
                format!(
                    "a vector has three components, this one has {}",
                    items.len()
                ),
            )
            .with_label(format!("expected `(x, y, z)` for {what}")));
        }
        let mut c = [0.0; 3];
        for (slot, item) in c.iter_mut().zip(items) {
            *slot = match item {
                Value::Number(Number { unit: None, .. }) => self.number(item, "a component")?,
                _ => self.length(item, "a component")?,
            };
        }
        Ok(Vector3::new(c[0], c[1], c[2]))
    }

    /// A list of points.
    pub fn points(&self, value: &Value, what: &str) -> Result<Vec<Point3>, Diagnostic> {
        let Value::List(items, _) = value else {
            return Err(wrong_kind(value, Kind::Points, what));
        };
        items.iter().map(|p| self.point(p, what)).collect()
    }

    /// A list of lists of points.
    pub fn loops(&self, value: &Value, what: &str) -> Result<Vec<Vec<Point3>>, Diagnostic> {
        let Value::List(items, _) = value else {
            return Err(wrong_kind(value, Kind::Loops, what));
        };
        items.iter().map(|l| self.points(l, what)).collect()
    }

    /// Two lengths `(length, width)`.
    pub fn size(&self, value: &Value, what: &str) -> Result<(f64, f64), Diagnostic> {
        let Value::Tuple(items, span) = value else {
            return Err(wrong_kind(value, Kind::Size, what));
        };
        if items.len() != 2 {
            return Err(Diagnostic::error(
                code::WRONG_KIND,
                *span,
                format!("a size has two lengths, this one has {}", items.len()),
            )
            .with_label(format!("expected `(length, width)` for {what}")));
        }
        Ok((
            self.length(&items[0], "a length")?,
            self.length(&items[1], "a width")?,
        ))
    }

    /// A list of plate references as written (resolved by the lowering).
    pub fn plate_list(
        &self,
        value: &Value,
        what: &str,
    ) -> Result<Vec<(String, crate::diagnostics::Span)>, Diagnostic> {
        let Value::List(items, _) = value else {
            return Err(wrong_kind(value, Kind::PlateList, what));
        };
        items
            .iter()
            .map(|item| match item {
                Value::Ident(i) => Ok((i.name.clone(), i.span)),
                Value::String(s) => Ok((s.value.clone(), s.span)),
                _ => Err(wrong_kind(item, Kind::PlateList, what)),
            })
            .collect()
    }

    /// One name of `choices`.
    pub fn choice(
        &self,
        value: &Value,
        choices: &'static [&'static str],
        what: &str,
    ) -> Result<&'static str, Diagnostic> {
        let name = match value {
            Value::Ident(i) => i.name.as_str(),
            Value::String(s) => s.value.as_str(),
            _ => return Err(wrong_kind(value, Kind::Choice(choices), what)),
        };
        if let Some(found) = choices.iter().find(|c| **c == name) {
            return Ok(found);
        }
        let mut d = Diagnostic::error(
            code::OUT_OF_RANGE,
            value.span(),
            format!("`{name}` is not a valid {what}"),
        )
        .with_label(format!("expected {}", list_names(choices)));
        if let Some(s) = crate::model::names::suggest(name, choices.iter().copied()) {
            d = d.with_note(format!("did you mean `{s}`?"));
        }
        Err(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::Span;

    fn num(value: f64, unit: Option<UnitSuffix>) -> Value {
        Value::Number(Number {
            value,
            unit,
            span: Span::new(0, 1),
        })
    }

    #[test]
    fn lengths_convert_to_millimetres() {
        let u = Units {
            length: LengthUnit::M,
        };
        assert_eq!(u.length(&num(2.0, None), "x").unwrap(), 2000.0);
        assert_eq!(
            u.length(&num(2.0, Some(UnitSuffix::Cm)), "x").unwrap(),
            20.0
        );
        assert_eq!(u.length(&num(2.0, Some(UnitSuffix::Mm)), "x").unwrap(), 2.0);
        let e = u
            .length(&num(30.0, Some(UnitSuffix::Deg)), "width")
            .unwrap_err();
        assert_eq!(e.code, code::WRONG_KIND);
    }

    #[test]
    fn angles_convert_to_radians() {
        let u = Units {
            length: LengthUnit::Mm,
        };
        let a = u.angle(&num(180.0, None), "x").unwrap();
        assert!((a - std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(u.angle(&num(0.5, Some(UnitSuffix::Rad)), "x").unwrap(), 0.5);
        assert!(u.angle(&num(30.0, Some(UnitSuffix::Mm)), "x").is_err());
    }

    #[test]
    fn counts_are_whole_and_unitless() {
        let u = Units {
            length: LengthUnit::Mm,
        };
        assert_eq!(u.count(&num(3.0, None), "x").unwrap(), 3);
        assert!(u.count(&num(2.5, None), "x").is_err());
        assert!(u.count(&num(3.0, Some(UnitSuffix::Mm)), "x").is_err());
    }

    #[test]
    fn list_names_reads_naturally() {
        assert_eq!(list_names(&["a"]), "`a`");
        assert_eq!(list_names(&["a", "b", "c"]), "`a`, `b` or `c`");
    }
}
