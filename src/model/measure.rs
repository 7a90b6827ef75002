//! How measured values are written in messages: a precision a reader can
//! compare with a tolerance, never a float's 17 digits.

/// A length in millimetres: three decimals at most, trailing zeros dropped
/// (`2.4 mm`, `0.125 mm`); tiny values in scientific notation (`3.2e-7 mm`)
/// so that a measurement never reads as a misleading `0`.
pub(crate) fn mm(x: f64) -> String {
    format!("{} mm", number(x))
}

/// An area in square millimetres, rounded to the unit above 100 mm².
pub(crate) fn mm2(x: f64) -> String {
    if x.abs() >= 100.0 {
        format!("{x:.0} mm²")
    } else {
        format!("{} mm²", number(x))
    }
}

/// An angle given in radians, written in degrees (`2.31°`).
pub(crate) fn deg(radians: f64) -> String {
    format!("{}°", number(radians.to_degrees()))
}

/// A plain number with the precision rules of [`mm`].
pub(crate) fn number(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x != 0.0 && x.abs() < 1e-3 {
        let s = format!("{x:.1e}");
        return s.replace(".0e", "e");
    }
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(mm(2.4), "2.4 mm");
        assert_eq!(mm(0.125), "0.125 mm");
        assert_eq!(mm(20.0), "20 mm");
        assert_eq!(mm(0.0), "0 mm");
        assert_eq!(mm(3.21e-7), "3.2e-7 mm");
        assert_eq!(mm(-0.0001), "-1e-4 mm");
        assert_eq!(mm(-0.0000001), "-1e-7 mm");
        assert_eq!(number(-0.0004), "-4e-4");
        assert_eq!(mm2(2400.4), "2400 mm²");
        assert_eq!(deg(std::f64::consts::FRAC_PI_2), "90°");
    }
}
