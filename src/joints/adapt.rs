//! Defaults that fit (issue 9, item 2). The defaults of LANGUAGE.md are
//! absolute sizes (two pairs of 50 mm fingers, a 50 mm tenon, a central
//! dowel of 6 mm): on a short edge, a small overlap or a plate that holds
//! two contacts at the same place they do not fit. A joint the designer did
//! not parametrise must never make the model fail, so where its default
//! does not fit, the joint adapts, in this order:
//!
//! 1. fewer pieces (fingers, tails) at the default width;
//! 2. one piece, narrower (0.8, 0.6, 0.4, 0.3 then 0.2 of the default
//!    width; a dowel's radius down to 0.4);
//! 3. dowels staggered: two dowels on a circle about the zone's centre,
//!    so that two contacts of one plate never share a hole.
//!
//! Each candidate is a joint the designer could write (its arguments are
//! the schema's), so the report's line can be pasted as a `contact`
//! statement. A joint with any argument written other than `clearance` is
//! the designer's: it never adapts, and keeps its errors.

use crate::model::params::ParamValue;
use crate::model::{Joint, JointKind};

/// The codes of a default that adapts: too long for its zone or edge
/// (P0601, P0602) or reaching beyond the overlap (P0603). The others (a
/// degenerate joint, a bad insertion) would not fit smaller either.
pub const ADAPTS: [&str; 3] = ["P0601", "P0602", "P0603"];

/// The depths tried for a default half-lap that does not fit, nearest the
/// default's 0.5 first: where the split plane of the crossing would leave
/// one plate's slot floor outside its outline (P0605, the plate cut in
/// two), a share nearer its open end leaves it material beyond the slot.
const DEPTHS: [f64; 6] = [0.4, 0.6, 0.3, 0.7, 0.2, 0.8];

/// Whether a default `kind` that failed with `code` adapts: the codes of
/// [`ADAPTS`], and for the half-lap a degenerate slot (P0605), which
/// another depth may avoid.
pub fn adapts(kind: JointKind, code: &str) -> bool {
    ADAPTS.contains(&code) || (kind == JointKind::Halflap && code == "P0605")
}

/// Whether `joint` is built after the designer's joints, fitting around
/// them: the defaults that shrink. A default half-lap, whose only freedom
/// is its depth and whose slot's place is the crossing's, is built with the
/// designer's joints, as before it adapted.
pub fn built_late(joint: &Joint) -> bool {
    joint.kind != JointKind::Halflap && !candidates(joint).is_empty()
}

/// The fractions of the default width (or radius) tried, widest first.
const NARROWER: [f64; 5] = [0.8, 0.6, 0.4, 0.3, 0.2];

/// The dowel circles tried when a central dowel shares a hole with another
/// contact's: diameters in multiples of the dowel's radius, so that the two
/// staggered holes clear a central one of the same radius by at least one
/// radius (a diameter of 6r puts their centres 3r from the centre).
const STAGGER: [f64; 3] = [6.0, 8.0, 4.5];

/// Whether `joint` is the designer's: some argument other than `clearance`
/// is written.
pub fn parametrised(joint: &Joint) -> bool {
    joint.args.given.iter().any(|p| *p != "clearance")
}

/// One parameter an adapted joint changed: (name, default, adapted).
pub type Change = (&'static str, f64, f64);

/// The alternatives to a default joint that did not fit, in the order they
/// are tried (the default itself excluded), each with what it changed.
/// Empty for a joint the designer parametrised; for the half-lap, whose
/// sizes are the plates', other depths.
pub fn candidates(joint: &Joint) -> Vec<(Joint, Vec<Change>)> {
    if parametrised(joint) {
        return Vec::new();
    }
    let (pieces, size): (Option<&'static str>, Option<&'static str>) = match joint.kind {
        JointKind::Finger | JointKind::Dovetail => (Some("count"), Some("width")),
        JointKind::Tenon => (Some("count"), Some("width")),
        JointKind::Dowel => (None, Some("radius")),
        JointKind::Halflap => {
            let d0 = joint.value("depth").unwrap_or(0.5);
            return DEPTHS
                .iter()
                .filter(|&&d| d != d0)
                .map(|&d| {
                    let mut j = joint.clone();
                    j.args.values.insert("depth", ParamValue::Number(d));
                    (j, vec![("depth", d0, d)])
                })
                .collect();
        }
    };
    let with = |changes: &[Change]| {
        let mut j = joint.clone();
        for &(name, _, v) in changes {
            // Not in `given`: the report tells written from adapted.
            j.args.values.insert(name, ParamValue::Number(v));
        }
        (j, changes.to_vec())
    };
    let mut out = Vec::new();
    let n0 = pieces.and_then(|p| joint.value(p)).unwrap_or(1.0).round();
    if let Some(p) = pieces {
        for n in (1..n0 as usize).rev() {
            out.push(with(&[(p, n0, n as f64)]));
        }
    }
    if let Some(s) = size
        && let Some(w0) = joint.value(s)
    {
        // A dowel no thinner than 0.4 of the default (4.8 mm across).
        let fractions = if joint.kind == JointKind::Dowel {
            &NARROWER[..3]
        } else {
            &NARROWER[..]
        };
        for &f in fractions {
            let mut changes = Vec::new();
            if let Some(p) = pieces
                && n0 > 1.0
            {
                changes.push((p, n0, 1.0));
            }
            changes.push((s, w0, w0 * f));
            out.push(with(&changes));
        }
    }
    if joint.kind == JointKind::Dowel
        && let Some(r) = joint.value("radius")
    {
        for k in STAGGER {
            out.push(with(&[("count", 1.0, 2.0), ("circle", 0.0, k * r)]));
        }
        // Staggered and narrower, for the small overlaps.
        for f in [0.6, 0.4] {
            out.push(with(&[
                ("count", 1.0, 2.0),
                ("radius", r, r * f),
                ("circle", 0.0, STAGGER[0] * r * f),
            ]));
        }
    }
    out
}

/// Whether `name` is a length parameter of the joint `kind`.
fn is_length(kind: JointKind, name: &str) -> bool {
    kind.schema()
        .iter()
        .find(|p| p.name == name)
        .is_some_and(|p| p.kind == crate::model::units::Kind::Length)
}

/// What an adapted joint changed, for people: "count 2 → 1, width 50 mm →
/// 40 mm".
pub fn describe(kind: JointKind, changes: &[Change]) -> String {
    changes
        .iter()
        .map(|&(name, from, to)| {
            if is_length(kind, name) {
                format!("{name} {} → {}", mm(from), mm(to))
            } else {
                format!("{name} {from} → {to}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The adapted joint as the designer would write it: `finger(count: 1,
/// width: 40mm)`.
pub fn written(kind: JointKind, changes: &[Change]) -> String {
    let args: Vec<String> = changes
        .iter()
        .map(|&(name, _, to)| {
            if is_length(kind, name) {
                format!("{name}: {}mm", num(to))
            } else {
                format!("{name}: {}", num(to))
            }
        })
        .collect();
    format!("{}({})", kind.as_str(), args.join(", "))
}

fn num(v: f64) -> String {
    let r = (v * 1000.0).round() / 1000.0;
    format!("{r}")
}

fn mm(v: f64) -> String {
    format!("{} mm", num(v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Checked;

    fn bare(kind: JointKind) -> Joint {
        Joint {
            kind,
            args: Checked::default(),
        }
    }

    #[test]
    fn fingers_first_lose_pieces_then_narrow() {
        let c = candidates(&bare(JointKind::Finger));
        let text: Vec<String> = c
            .iter()
            .map(|(j, ch)| format!("{} = {}", describe(j.kind, ch), written(j.kind, ch)))
            .collect();
        insta::assert_snapshot!(text.join("\n"));
        // Every candidate is read back as the joint it says it is.
        for (j, ch) in &c {
            for (name, _, to) in ch {
                assert_eq!(j.value(name), Some(*to));
                assert!(!j.args.given.contains(name));
            }
        }
    }

    #[test]
    fn dowels_narrow_then_stagger() {
        let c = candidates(&bare(JointKind::Dowel));
        let text: Vec<String> = c.iter().map(|(j, ch)| describe(j.kind, ch)).collect();
        insta::assert_snapshot!(text.join("\n"));
    }

    #[test]
    fn a_parametrised_joint_does_not_adapt_and_the_halflap_changes_its_depth() {
        let mut j = bare(JointKind::Tenon);
        j.args.given.insert("width");
        assert!(candidates(&j).is_empty());
        let h = candidates(&bare(JointKind::Halflap));
        let text: Vec<String> = h.iter().map(|(j, ch)| written(j.kind, ch)).collect();
        assert_eq!(
            text,
            [0.4, 0.6, 0.3, 0.7, 0.2, 0.8].map(|d| format!("halflap(depth: {d})"))
        );
        assert!(adapts(JointKind::Halflap, "P0605"));
        assert!(!adapts(JointKind::Tenon, "P0605"));
        assert!(!built_late(&bare(JointKind::Halflap)));
        let mut h = bare(JointKind::Halflap);
        h.args.given.insert("depth");
        assert!(candidates(&h).is_empty());
        // A clearance alone leaves the sizes to the defaults.
        let mut j = bare(JointKind::Tenon);
        j.args.given.insert("clearance");
        assert_eq!(candidates(&j).len(), NARROWER.len());
    }
}
