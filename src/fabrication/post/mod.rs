//! G-code from a plate's plan (FABRICATION.md, "Dialects"): the body is
//! common — millimetres, absolute, feed per minute, at most 3 decimals,
//! rapids only at the safe height, a comment naming every cut — and each
//! dialect's module writes its frame, tool call and end.

mod fanuc;
mod grbl;
mod linuxcnc;

use std::fmt::Write as _;

use super::{Move, PlatePlan, RAPID_MM_PER_MIN};
use crate::model::Machine;

/// What a dialect writes around the common body.
struct Dialect {
    /// Lines before the header comments (`%`, `O0001`).
    start: fn(number: usize) -> Vec<String>,
    /// The tool call and tool-length mode, after the units.
    tool: fn(axes: u32) -> Vec<String>,
    /// The lines after `M5` (`M30`, `%`).
    end: fn() -> Vec<String>,
    /// How the header names the 5-axis mode.
    five_axis_mode: &'static str,
}

fn dialect(post: &str) -> Dialect {
    match post {
        "fanuc" => fanuc::DIALECT,
        "grbl" => grbl::DIALECT,
        _ => linuxcnc::DIALECT,
    }
}

/// A number with at most 3 decimals, trailing zeros dropped, `-0` as `0`.
pub fn num(v: f64) -> String {
    let mut s = String::new();
    push_num(&mut s, v);
    s
}

/// [`num`], written onto `out` without an allocation (the programs' bulk).
pub fn push_num(out: &mut String, v: f64) {
    let m = (v * 1000.0).round();
    if !m.is_finite() || m.abs() > 9.0e15 {
        let _ = write!(out, "{v:.3}");
        return;
    }
    let m = m as i64;
    if m < 0 {
        out.push('-');
    }
    let a = m.unsigned_abs();
    let _ = write!(out, "{}", a / 1000);
    let frac = a % 1000;
    if frac != 0 {
        let digits = [frac / 100, frac / 10 % 10, frac % 10];
        let last = if digits[2] != 0 {
            3
        } else if digits[1] != 0 {
            2
        } else {
            1
        };
        out.push('.');
        for d in &digits[..last] {
            out.push(char::from(b'0' + *d as u8));
        }
    }
}

/// Text safe inside a G-code comment: printable ASCII, no parentheses.
pub fn comment_text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '(' => '[',
            ')' => ']',
            c if c.is_ascii_graphic() || c == ' ' => c,
            _ => '?',
        })
        .collect()
}

/// The program of one plate: `number` is its place among the build's
/// programs (Fanuc's `O` number), `plate` and `source` are named in the
/// header.
pub fn program(
    plan: &PlatePlan,
    machine: &Machine,
    plate: &str,
    source: &str,
    number: usize,
) -> String {
    let d = dialect(machine.post);
    let mut out = String::new();
    let line = |out: &mut String, s: &str| {
        out.push_str(s);
        out.push('\n');
    };
    for l in (d.start)(number) {
        line(&mut out, &l);
    }
    let [l, w, t] = plan.stock;
    line(&mut out, &format!("(plate {})", comment_text(plate)));
    line(&mut out, &format!("(source {})", comment_text(source)));
    line(
        &mut out,
        &format!("(stock {} x {} x {} mm)", num(l), num(w), num(t)),
    );
    line(
        &mut out,
        &format!(
            "(set-up: {} face on the table at z 0, x along its longest edge)",
            if plan.setup.flipped { "top" } else { "bottom" }
        ),
    );
    line(
        &mut out,
        &format!(
            "(tool T1 flat end mill d {} mm, {} flutes; {} axes)",
            num(machine.tool),
            machine.flutes,
            machine.axes
        ),
    );
    if machine.axes == 5 {
        line(
            &mut out,
            &format!(
                "(5 axes: X Y Z tool tip, B tilt from vertical, C azimuth, degrees; {})",
                d.five_axis_mode
            ),
        );
    }
    line(
        &mut out,
        &format!(
            "(machining time {} s at feed {}, plunge {}, rapids {} mm/min)",
            num(plan.time_s.round()),
            num(machine.feed),
            num(machine.plunge),
            num(RAPID_MM_PER_MIN)
        ),
    );
    line(&mut out, "G21 G90 G94 G17");
    for l in (d.tool)(machine.axes) {
        line(&mut out, &l);
    }
    line(&mut out, &format!("S{} M3", num(machine.spindle)));
    let safe = plan.stock[2] + machine.safe_height;
    line(&mut out, &format!("G0 Z{}", num(safe)));
    let five = machine.axes == 5;
    let mut c_prev = 0.0f64;
    let mut feed_now: Option<f64> = None;
    for cut in &plan.cuts {
        line(
            &mut out,
            &format!("({} {})", cut.kind.as_str(), comment_text(&cut.name)),
        );
        for m in &cut.moves {
            let p = m.pose();
            let f = match m {
                Move::Rapid(_) => None,
                Move::Plunge(_) => Some(machine.plunge),
                Move::Feed(_) => Some(machine.feed),
            };
            out.push_str(if f.is_some() { "G1 X" } else { "G0 X" });
            push_num(&mut out, p.tip.x);
            out.push_str(" Y");
            push_num(&mut out, p.tip.y);
            out.push_str(" Z");
            push_num(&mut out, p.tip.z);
            if five {
                let (b, c) = head_angles(&p.axis, c_prev);
                c_prev = c;
                out.push_str(" B");
                push_num(&mut out, b);
                out.push_str(" C");
                push_num(&mut out, c);
            }
            match f {
                None => feed_now = None,
                Some(f) if feed_now != Some(f) => {
                    feed_now = Some(f);
                    out.push_str(" F");
                    push_num(&mut out, f);
                }
                Some(_) => {}
            }
            out.push('\n');
        }
    }
    line(&mut out, &format!("G0 Z{}", num(safe)));
    line(&mut out, "M5");
    for l in (d.end)() {
        line(&mut out, &l);
    }
    out
}

/// The head's angles (B tilt, C azimuth, degrees) for a tool axis: of the
/// two solutions (B, C) and (−B, C + 180°), the one whose C is nearer to
/// `c_prev` (the head does not swing round for a small change of tilt); C
/// stays where it is for a vertical tool.
pub fn head_angles(axis: &crate::geometry::Vector3, c_prev: f64) -> (f64, f64) {
    let b = axis.z.clamp(-1.0, 1.0).acos().to_degrees();
    if b < 1e-6 {
        return (0.0, c_prev);
    }
    let c = axis.y.atan2(axis.x).to_degrees();
    let nearest = |c: f64| {
        let mut d = (c - c_prev) % 360.0;
        if d > 180.0 {
            d -= 360.0;
        } else if d <= -180.0 {
            d += 360.0;
        }
        c_prev + d
    };
    let (c1, c2) = (nearest(c), nearest(c + 180.0));
    if (c1 - c_prev).abs() <= (c2 - c_prev).abs() {
        (b, c1)
    } else {
        (-b, c2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_at_most_three_decimals_and_no_negative_zero() {
        for (v, s) in [
            (0.0, "0"),
            (-0.0004, "0"),
            (1.5, "1.5"),
            (-2.25, "-2.25"),
            (12.0, "12"),
            (0.1234, "0.123"),
            (-0.0006, "-0.001"),
        ] {
            assert_eq!(num(v), s, "{v}");
        }
    }
}
