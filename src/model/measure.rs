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

/// The message of a pattern of pieces longer than its place, in the one
/// wording every joint uses (`2 tenons of 50 mm with 50 mm spacing need
/// 150 mm; the contact zone is 108.7 mm long: too large by 38%`): `pieces`
/// describes the pattern and `count` chooses the verb. The excess is a
/// whole percentage, or finer when under 1% so that it never reads `0%`.
pub(crate) fn too_large(pieces: &str, count: usize, need: f64, place: &str, length: f64) -> String {
    let verb = if count == 1 { "needs" } else { "need" };
    let head = format!("{pieces} {verb} {}; the {place}", mm(need));
    let excess = (need / length - 1.0) * 100.0;
    if length.is_nan() || length <= 0.0 || !excess.is_finite() {
        return format!("{head} has no length: nothing fits");
    }
    let by = if excess >= 1.0 {
        format!("{excess:.0}")
    } else {
        number(excess)
    };
    format!("{head} is {} long: too large by {by}%", mm(length))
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

    #[test]
    fn a_pattern_too_large_reads_the_same_for_every_joint() {
        assert_eq!(
            too_large(
                "2 tenons of 50 mm with 50 mm spacing",
                2,
                150.0,
                "contact zone",
                108.7
            ),
            "2 tenons of 50 mm with 50 mm spacing need 150 mm; the contact zone is 108.7 mm long: too large by 38%"
        );
        assert_eq!(
            too_large("1 finger of 40 mm", 1, 40.0, "edge", 39.9),
            "1 finger of 40 mm needs 40 mm; the edge is 39.9 mm long: too large by 0.251%"
        );
        assert_eq!(
            too_large("1 tenon of 20 mm", 1, 20.0, "contact zone", 0.0),
            "1 tenon of 20 mm needs 20 mm; the contact zone has no length: nothing fits"
        );
    }
}
