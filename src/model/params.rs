//! Argument lists checked against a parameter schema: unknown names, repeated
//! names, wrong kinds and out-of-range values are diagnostics at the argument.
//!
//! The same schemas feed the documentation and the language server's hover,
//! so a parameter's meaning, unit and default are written once.

use std::collections::BTreeMap;

use crate::diagnostics::{Diagnostic, Span, code};
use crate::geometry::{Point3, Vector3};
use crate::model::names::suggest;
use crate::model::units::{Kind, Units, list_names};
use crate::syntax::ast::{Args, Value};

/// The allowed values of a numeric parameter, in internal units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Any finite value.
    Any,
    /// Strictly positive.
    Positive,
    /// Zero or more.
    NonNegative,
    /// Between `min` and `max`, each bound inclusive or not.
    Between {
        /// Lower bound.
        min: f64,
        /// Whether `min` itself is allowed.
        min_inclusive: bool,
        /// Upper bound.
        max: f64,
        /// Whether `max` itself is allowed.
        max_inclusive: bool,
    },
}

/// A count: 1..=64. The cap keeps a typo (`count: 400`) from generating
/// thousands of solids; no timber joint in the paper needs more than a dozen.
pub const COUNT_RANGE: Range = Range::Between {
    min: 1.0,
    min_inclusive: true,
    max: 64.0,
    max_inclusive: true,
};

/// A fraction in (0, 1).
pub const FRACTION_RANGE: Range = Range::Between {
    min: 0.0,
    min_inclusive: false,
    max: 1.0,
    max_inclusive: false,
};

/// One parameter of a form.
#[derive(Clone, Copy, Debug)]
pub struct Param {
    /// The key as written.
    pub name: &'static str,
    /// The expected kind.
    pub kind: Kind,
    /// The allowed values.
    pub range: Range,
    /// The default in internal units, when it is a constant.
    pub default: Option<f64>,
    /// The default as documented (`50mm`, `= width`, `through`).
    pub default_text: &'static str,
    /// The paper's symbol (appendices A–D), or "" when it has none.
    pub symbol: &'static str,
    /// What it means, one sentence.
    pub meaning: &'static str,
}

/// A parameter (a `const` constructor, for the schema tables).
pub const fn param(
    name: &'static str,
    kind: Kind,
    range: Range,
    default: Option<f64>,
    default_text: &'static str,
    symbol: &'static str,
    meaning: &'static str,
) -> Param {
    Param {
        name,
        kind,
        range,
        default,
        default_text,
        symbol,
        meaning,
    }
}

/// A checked value in internal units (mm, radians).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A length, angle, count, fraction or plain number.
    Number(f64),
    /// A point.
    Point(Point3),
    /// A vector.
    Vector(Vector3),
    /// One of the names of a [`Kind::Choice`].
    Choice(&'static str),
    /// A loop of points.
    Points(Vec<Point3>),
    /// Several loops.
    Loops(Vec<Vec<Point3>>),
    /// `(length, width)`, mm.
    Size(f64, f64),
    /// Plate references as written, with their spans.
    PlateList(Vec<(String, Span)>),
    /// Names, each with its span.
    Names(Vec<(String, Span)>),
}

/// The arguments that passed their checks, by parameter name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Checked {
    /// The value of each valid argument (where it is written is the
    /// source map's: [`ArgSpans`] from [`check`]).
    pub values: BTreeMap<&'static str, ParamValue>,
    /// Every parameter that was written, valid or not.
    pub given: std::collections::BTreeSet<&'static str>,
}

impl Checked {
    /// A number, if given and valid.
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.values.get(name) {
            Some(ParamValue::Number(v)) => Some(*v),
            _ => None,
        }
    }

    /// A number, or the schema's constant default.
    pub fn number_or(&self, name: &str, default: f64) -> f64 {
        self.number(name).unwrap_or(default)
    }

    /// A point, if given and valid.
    pub fn point(&self, name: &str) -> Option<Point3> {
        match self.values.get(name) {
            Some(ParamValue::Point(p)) => Some(*p),
            _ => None,
        }
    }

    /// A vector, if given and valid.
    pub fn vector(&self, name: &str) -> Option<Vector3> {
        match self.values.get(name) {
            Some(ParamValue::Vector(v)) => Some(*v),
            _ => None,
        }
    }

    /// A loop, if given and valid.
    pub fn points(&self, name: &str) -> Option<&[Point3]> {
        match self.values.get(name) {
            Some(ParamValue::Points(p)) => Some(p),
            _ => None,
        }
    }

    /// Loops, if given and valid.
    pub fn loops(&self, name: &str) -> Option<&[Vec<Point3>]> {
        match self.values.get(name) {
            Some(ParamValue::Loops(l)) => Some(l),
            _ => None,
        }
    }

    /// A size's two lengths.
    pub fn size(&self, name: &str) -> Option<(f64, f64)> {
        match self.values.get(name) {
            Some(ParamValue::Size(l, w)) => Some((*l, *w)),
            _ => None,
        }
    }

    /// A list of names, if given and valid.
    pub fn names(&self, name: &str) -> Option<&[(String, Span)]> {
        match self.values.get(name) {
            Some(ParamValue::Names(n)) => Some(n),
            _ => None,
        }
    }

    /// A list of plate references as written.
    pub fn plate_list(&self, name: &str) -> &[(String, Span)] {
        match self.values.get(name) {
            Some(ParamValue::PlateList(l)) => l,
            _ => &[],
        }
    }

    /// A choice, if given and valid.
    pub fn choice(&self, name: &str) -> Option<&'static str> {
        match self.values.get(name) {
            Some(ParamValue::Choice(c)) => Some(c),
            _ => None,
        }
    }
}

/// The allowed values of a parameter in words: "1..=64", "in [0°, 90°)",
/// "greater than 0".
pub fn range_text(range: Range, kind: Kind) -> String {
    let show = |v: f64| match kind {
        Kind::Angle => format!("{}°", trim(v.to_degrees())),
        Kind::Length => format!("{} mm", trim(v)),
        _ => trim(v),
    };
    match range {
        Range::Any => "any value".into(),
        Range::Positive => "greater than 0".into(),
        Range::NonNegative => "0 or more".into(),
        Range::Between {
            min,
            min_inclusive,
            max,
            max_inclusive,
        } => {
            let lo = if min_inclusive { "[" } else { "(" };
            let hi = if max_inclusive { "]" } else { ")" };
            if kind == Kind::Count {
                format!("{}..={}", trim(min), trim(max))
            } else {
                format!("in {lo}{}, {}{hi}", show(min), show(max))
            }
        }
    }
}

/// A number without trailing zeros: `2`, `0.5`, `12.25`.
pub fn trim(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn in_range(v: f64, range: Range) -> bool {
    if !v.is_finite() {
        return false;
    }
    match range {
        Range::Any => true,
        Range::Positive => v > 0.0,
        Range::NonNegative => v >= 0.0,
        Range::Between {
            min,
            min_inclusive,
            max,
            max_inclusive,
        } => {
            let lo = if min_inclusive { v >= min } else { v > min };
            let hi = if max_inclusive { v <= max } else { v < max };
            lo && hi
        }
    }
}

fn check_value(
    param: &Param,
    value: &Value,
    units: &Units,
    form: &str,
) -> Result<ParamValue, Diagnostic> {
    let what = format!("`{}` of `{form}`", param.name);
    let number = match param.kind {
        Kind::Length => units.length(value, &what)?,
        Kind::Angle => units.angle(value, &what)?,
        Kind::Count => units.count(value, &what)? as f64,
        Kind::Number | Kind::Fraction => units.number(value, &what)?,
        Kind::Point => return units.point(value, &what).map(ParamValue::Point),
        Kind::Vector => return units.vector(value, &what).map(ParamValue::Vector),
        Kind::Points => return units.points(value, &what).map(ParamValue::Points),
        Kind::Loops => return units.loops(value, &what).map(ParamValue::Loops),
        Kind::Size => {
            let (l, w) = units.size(value, &what)?;
            if !(l > 0.0 && w > 0.0) {
                return Err(Diagnostic::error(
                    code::OUT_OF_RANGE,
                    value.span(),
                    format!("{what} is out of range"),
                )
                .with_label("both lengths must be greater than 0"));
            }
            return Ok(ParamValue::Size(l, w));
        }
        Kind::PlateList => return units.plate_list(value, &what).map(ParamValue::PlateList),
        Kind::Names => return names(value, &what).map(ParamValue::Names),
        Kind::Choice(choices) => {
            return units
                .choice(value, choices, &format!("value for {what}"))
                .map(ParamValue::Choice);
        }
    };
    if !in_range(number, param.range) {
        return Err(Diagnostic::error(
            code::OUT_OF_RANGE,
            value.span(),
            format!("{what} is out of range"),
        )
        .with_label(format!("must be {}", range_text(param.range, param.kind))));
    }
    Ok(ParamValue::Number(number))
}

/// A list of bare names, `[a, b]`.
fn names(value: &Value, what: &str) -> Result<Vec<(String, Span)>, Diagnostic> {
    let wrong = |span: Span| {
        Diagnostic::error(
            code::WRONG_KIND,
            span,
            format!("{what} must be a list of names"),
        )
        .with_label(format!("expected {}", Kind::Names.describe()))
    };
    let Value::List(items, span) = value else {
        return Err(wrong(value.span()));
    };
    if items.is_empty() {
        return Err(wrong(*span).with_note("leave the key out to mean every plate"));
    }
    items
        .iter()
        .map(|item| match item {
            Value::Ident(i) => Ok((i.name.clone(), i.span)),
            other => Err(wrong(other.span())),
        })
        .collect()
}

/// Where each valid argument of a [`Checked`] is written (its value).
pub type ArgSpans = BTreeMap<&'static str, Span>;

/// Checks `args` against `schema`. The first `positional` parameters of the
/// schema may also be given without a key, in order. Every problem is pushed
/// to `diagnostics`; the values that passed are returned, and where each is
/// written.
pub fn check(
    args: &Args,
    schema: &[Param],
    positional: usize,
    form: &str,
    units: &Units,
    diagnostics: &mut Vec<Diagnostic>,
) -> (Checked, ArgSpans) {
    let mut checked = Checked::default();
    let mut spans = ArgSpans::new();
    let mut seen: BTreeMap<&str, Span> = BTreeMap::new();
    for (i, value) in args.positional.iter().enumerate() {
        let Some(param) = schema.get(i).filter(|_| i < positional) else {
            let expected = if positional == 0 {
                format!(
                    "`{form}` takes only named arguments: {}",
                    list_names(&schema.iter().map(|p| p.name).collect::<Vec<_>>())
                )
            } else {
                format!("`{form}` takes at most {positional} values without a name")
            };
            diagnostics.push(
                Diagnostic::error(
                    code::UNKNOWN_PARAMETER,
                    value.span(),
                    "unexpected value without a name",
                )
                .with_label(expected),
            );
            continue;
        };
        seen.insert(param.name, value.span());
        checked.given.insert(param.name);
        match check_value(param, value, units, form) {
            Ok(v) => {
                checked.values.insert(param.name, v);
                spans.insert(param.name, value.span());
            }
            Err(d) => diagnostics.push(d),
        }
    }
    for arg in &args.named {
        let Some(param) = schema.iter().find(|p| p.name == arg.key.name) else {
            let names: Vec<&str> = schema.iter().map(|p| p.name).collect();
            let mut d = Diagnostic::error(
                code::UNKNOWN_PARAMETER,
                arg.key.span,
                format!("`{form}` has no parameter `{}`", arg.key.name),
            )
            .with_label(format!("expected {}", list_names(&names)));
            if let Some(s) = suggest(&arg.key.name, names.iter().copied()) {
                d = d.with_note(format!("did you mean `{s}`?"));
            }
            diagnostics.push(d);
            continue;
        };
        if let Some(first) = seen.get(param.name) {
            diagnostics.push(
                Diagnostic::error(
                    code::DUPLICATE_ARGUMENT,
                    arg.key.span,
                    format!("`{}` is given twice", param.name),
                )
                .with_label("second value")
                .with_related(*first, "first given here"),
            );
            continue;
        }
        seen.insert(param.name, arg.span);
        checked.given.insert(param.name);
        match check_value(param, &arg.value, units, form) {
            Ok(v) => {
                checked.values.insert(param.name, v);
                spans.insert(param.name, arg.value.span());
            }
            Err(d) => diagnostics.push(d),
        }
    }
    (checked, spans)
}

/// Reports each of `required` that was not written at all (one that was
/// written but invalid already has its own diagnostic).
pub fn require(
    checked: &Checked,
    required: &[&'static str],
    form: &str,
    span: Span,
    diagnostics: &mut Vec<Diagnostic>,
) -> bool {
    let missing: Vec<&str> = required
        .iter()
        .copied()
        .filter(|r| !checked.given.contains(r))
        .collect();
    if missing.is_empty() {
        return true;
    }
    diagnostics.push(
        Diagnostic::error(
            code::MISSING_ARGUMENT,
            span,
            format!("`{form}` needs {}", list_names(&missing)),
        )
        .with_label(format!("missing {}", list_names(&missing))),
    );
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trim_drops_trailing_zeros() {
        assert_eq!(trim(2.0), "2");
        assert_eq!(trim(0.5), "0.5");
        assert_eq!(trim(-0.0), "0");
    }

    #[test]
    fn ranges() {
        assert!(in_range(1.0, COUNT_RANGE));
        assert!(in_range(64.0, COUNT_RANGE));
        assert!(!in_range(65.0, COUNT_RANGE));
        assert!(!in_range(0.0, FRACTION_RANGE));
        assert!(in_range(0.5, FRACTION_RANGE));
        assert!(!in_range(f64::NAN, Range::Any));
        assert!(!in_range(0.0, Range::Positive));
        assert_eq!(range_text(COUNT_RANGE, Kind::Count), "1..=64");
    }
}
