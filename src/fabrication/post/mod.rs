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
    let s = format!("{v:.3}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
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
    let mut line = |s: &str| {
        out.push_str(s);
        out.push('\n');
    };
    for l in (d.start)(number) {
        line(&l);
    }
    let [l, w, t] = plan.stock;
    line(&format!("(plate {})", comment_text(plate)));
    line(&format!("(source {})", comment_text(source)));
    line(&format!("(stock {} x {} x {} mm)", num(l), num(w), num(t)));
    line(&format!(
        "(set-up: {} face on the table at z 0, x along its longest edge)",
        if plan.setup.flipped { "top" } else { "bottom" }
    ));
    line(&format!(
        "(tool T1 flat end mill d {} mm, {} flutes; {} axes)",
        num(machine.tool),
        machine.flutes,
        machine.axes
    ));
    if machine.axes == 5 {
        line(&format!(
            "(5 axes: X Y Z tool tip, B tilt from vertical, C azimuth, degrees; {})",
            d.five_axis_mode
        ));
    }
    line(&format!(
        "(machining time {} s at feed {}, plunge {}, rapids {} mm/min)",
        num(plan.time_s.round()),
        num(machine.feed),
        num(machine.plunge),
        num(RAPID_MM_PER_MIN)
    ));
    line("G21 G90 G94 G17");
    for l in (d.tool)(machine.axes) {
        line(&l);
    }
    line(&format!("S{} M3", num(machine.spindle)));
    let safe = plan.stock[2] + machine.safe_height;
    line(&format!("G0 Z{}", num(safe)));
    let five = machine.axes == 5;
    let mut c_prev = 0.0f64;
    let mut feed_now: Option<f64> = None;
    for cut in &plan.cuts {
        line(&format!(
            "({} {})",
            cut.kind.as_str(),
            comment_text(&cut.name)
        ));
        for m in &cut.moves {
            let p = m.pose();
            let mut words = String::new();
            let _ = write!(
                words,
                "X{} Y{} Z{}",
                num(p.tip.x),
                num(p.tip.y),
                num(p.tip.z)
            );
            if five {
                let (b, c) = head_angles(&p.axis, c_prev);
                c_prev = c;
                let _ = write!(words, " B{} C{}", num(b), num(c));
            }
            match m {
                Move::Rapid(_) => {
                    feed_now = None;
                    line(&format!("G0 {words}"));
                }
                Move::Plunge(_) | Move::Feed(_) => {
                    let f = if matches!(m, Move::Plunge(_)) {
                        machine.plunge
                    } else {
                        machine.feed
                    };
                    if feed_now == Some(f) {
                        line(&format!("G1 {words}"));
                    } else {
                        feed_now = Some(f);
                        line(&format!("G1 {words} F{}", num(f)));
                    }
                }
            }
        }
    }
    line(&format!("G0 Z{}", num(safe)));
    line("M5");
    for l in (d.end)() {
        line(&l);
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
