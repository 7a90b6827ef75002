//! What an edit changed of the joints' inputs: the new lowered model
//! against the last one, for the joints stage to place again only the
//! joints whose inputs changed ([`crate::joints::rebuild`]).
//!
//! Asked only when the topology and the assembly were taken again (so the
//! plates' geometries and names, the tolerances, the contacts and the
//! steps are the last solve's). What is left of the joints' inputs is each
//! contact's joint: its `contact` statement's, over its type's `joints`
//! default. Spans are no input (the joints hold none). Whatever this
//! cannot compare one to one (a statement added, removed or moved to
//! another pair) makes it answer `None`, and the stage builds every joint.

use std::collections::HashSet;

use crate::model::params::Checked;
use crate::model::{ContactAction, ContactDecl, Joint, JointDefault, Model};
use crate::topology::Contact;

/// The contacts (indices into `contacts`) whose joint may differ between
/// `before` and `after`, or `None` when the two models differ in more than
/// the joints.
pub(super) fn changed_joints(
    before: &Model,
    after: &Model,
    contacts: &[Contact],
) -> Option<Vec<usize>> {
    if before.plates.len() != after.plates.len()
        || before.tolerance != after.tolerance
        || before.contacts.len() != after.contacts.len()
    {
        return None;
    }
    // Contact types whose default changed.
    let mut kinds = Vec::new();
    let types = before
        .joint_defaults
        .keys()
        .chain(after.joint_defaults.keys());
    for kind in types {
        let same = match (
            before.joint_defaults.get(kind),
            after.joint_defaults.get(kind),
        ) {
            (Some(JointDefault { joint: a, .. }), Some(JointDefault { joint: b, .. })) => {
                same_joint(a, b)
            }
            (None, None) => true,
            _ => false,
        };
        if !same && !kinds.contains(kind) {
            kinds.push(*kind);
        }
    }
    // `contact` statements whose joint changed, by their pair.
    let mut pairs = HashSet::new();
    for (a, b) in before.contacts.iter().zip(&after.contacts) {
        if (a.a, a.b) != (b.a, b.b) {
            return None;
        }
        if !same_decl(a, b)? {
            pairs.insert((b.a.min(b.b), b.a.max(b.b)));
        }
    }
    if kinds.is_empty() && pairs.is_empty() {
        return Some(Vec::new());
    }
    Some(
        contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| {
                kinds.contains(&c.kind) || pairs.contains(&(c.a.min(c.b), c.a.max(c.b)))
            })
            .map(|(i, _)| i)
            .collect(),
    )
}

/// Whether two statements of the same pair give the same joint: `None`
/// when they differ in what the joint is not (discarded or kept, the
/// insertion constraint), which the assembly reads.
fn same_decl(a: &ContactDecl, b: &ContactDecl) -> Option<bool> {
    match (&a.action, &b.action) {
        (ContactAction::Discard, ContactAction::Discard) => Some(true),
        (
            ContactAction::Keep {
                joint: ja,
                insertion: ia,
            },
            ContactAction::Keep {
                joint: jb,
                insertion: ib,
            },
        ) => {
            if ia != ib {
                return None;
            }
            Some(match (ja, jb) {
                (None, None) => true,
                (Some(x), Some(y)) => same_joint(x, y),
                _ => false,
            })
        }
        _ => None,
    }
}

/// Whether two joints have the same kind and arguments.
fn same_joint(a: &Joint, b: &Joint) -> bool {
    let Joint {
        kind: ka,
        args: Checked {
            values: va,
            given: ga,
        },
    } = a;
    let Joint {
        kind: kb,
        args: Checked {
            values: vb,
            given: gb,
        },
    } = b;
    ka == kb
        && ga == gb
        && va.len() == vb.len()
        && va
            .iter()
            .zip(vb)
            .all(|((na, xa), (nb, xb))| na == nb && same_value(xa, xb))
}

/// Two argument values equal, spans of plate names aside, floats by their
/// bits (`-0.0` and `0.0` are different inputs, as in the joints' keys).
fn same_value(a: &crate::model::params::ParamValue, b: &crate::model::params::ParamValue) -> bool {
    use crate::model::params::ParamValue as V;
    let f = |x: f64, y: f64| x.to_bits() == y.to_bits();
    let p = |x: &crate::geometry::Point3, y: &crate::geometry::Point3| {
        f(x.x, y.x) && f(x.y, y.y) && f(x.z, y.z)
    };
    let ps = |x: &[crate::geometry::Point3], y: &[crate::geometry::Point3]| {
        x.len() == y.len() && x.iter().zip(y).all(|(u, v)| p(u, v))
    };
    match (a, b) {
        (V::Number(x), V::Number(y)) => f(*x, *y),
        (V::Point(x), V::Point(y)) => p(x, y),
        (V::Vector(x), V::Vector(y)) => f(x.x, y.x) && f(x.y, y.y) && f(x.z, y.z),
        (V::Choice(x), V::Choice(y)) => x == y,
        (V::Points(x), V::Points(y)) => ps(x, y),
        (V::Loops(x), V::Loops(y)) => x.len() == y.len() && x.iter().zip(y).all(|(u, v)| ps(u, v)),
        (V::Size(l, w), V::Size(m, v)) => f(*l, *m) && f(*w, *v),
        (V::PlateList(x), V::PlateList(y)) | (V::Names(x), V::Names(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|((u, _), (v, _))| u == v)
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::{self, Timings};

    /// Two plates side by side, with a `joints` default and a `contact`
    /// statement; the model and its contacts.
    fn solved(text: &str) -> (Model, Vec<Contact>) {
        let mut t = Timings::default();
        let parsed = solve::parse(text, &mut t);
        let s = solve::solve(parsed, &crate::model::GeometryBytes::new(), &mut t);
        assert!(!s.has_errors(), "{:?}", s.diagnostics);
        (
            std::sync::Arc::unwrap_or_clone(s.model),
            s.contacts
                .map(std::sync::Arc::unwrap_or_clone)
                .unwrap_or_default(),
        )
    }

    const TEXT: &str = "units mm;\n\
        plate p = extrude(outline: [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)], thickness: 10);\n\
        plate q = extrude(outline: [(100, 0, 0), (200, 0, 0), (200, 100, 0), (100, 100, 0)], thickness: 10);\n\
        plate r = extrude(outline: [(0, 100, 0), (100, 100, 0), (100, 200, 0), (0, 200, 0)], thickness: 10);\n\
        sequence [p, q, r];\n\
        joints { side_to_side: finger(count: 1, width: 30); }\n\
        contact(p, q): finger(count: 1, width: 20);\n";

    #[test]
    fn each_kind_of_edit_names_exactly_the_contacts_whose_joint_changed() {
        let (before, contacts) = solved(TEXT);
        assert_eq!(contacts.len(), 2, "{contacts:?}");
        let pq = contacts
            .iter()
            .position(|c| (c.a.min(c.b), c.a.max(c.b)) == (0, 1))
            .expect("p and q touch");
        // (the edited text, the contacts named; `None`: cannot tell)
        let comment = TEXT.replace("contact(p, q)", "// moved\ncontact(p, q)");
        let width = TEXT.replace("width: 20", "width: 25");
        let default = TEXT.replace("width: 30", "width: 35");
        let zero = TEXT.replace("width: 20", "width: 20.0");
        let removed = TEXT.replace("contact(p, q): finger(count: 1, width: 20);\n", "");
        let cases: [(&str, Option<Vec<usize>>); 5] = [
            // Spans moved, nothing changed.
            (&comment, Some(vec![])),
            (&width, Some(vec![pq])),
            // Every side-to-side contact (the one with its own joint too:
            // over-including is safe).
            (&default, Some(vec![0, 1])),
            // The same value written otherwise.
            (&zero, Some(vec![])),
            (&removed, None),
        ];
        for (text, expected) in cases {
            let (after, _) = solved(text);
            assert_eq!(
                changed_joints(&before, &after, &contacts),
                expected,
                "{text}"
            );
        }
    }
}
