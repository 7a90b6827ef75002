//! What the language's fixed words mean, for hovers: keywords, contact
//! types, the values of choice parameters, and the machine and robot a
//! model declares. The wording follows docs/language.md.

use std::fmt::Write;

use crate::diagnostics::Span;
use crate::ide::describe::joint_values;
use crate::model::params::{self, Param};
use crate::model::units::Kind;
use crate::model::{ContactType, Model};
use crate::syntax::ast;
use crate::syntax::lexical::{Lexer, Token, TokenKind};
use crate::topology::Contact;

/// The form and meaning of a keyword (LANGUAGE.md, "Statements").
pub fn keyword(word: &str) -> Option<String> {
    let (form, meaning) = match word {
        "units" => (
            "units mm;",
            "the unit of bare lengths (`mm`, `cm` or `m`); at most once, before any statement that writes a number",
        ),
        "tolerance" => (
            "tolerance(distance: 0.1mm, angle: 0.5deg, area: 1, planarity: 0.1mm);",
            "how close two faces must be to count as in contact, and how flat a face must be",
        ),
        "import" | "as" => (
            "import \"path\" as NAME;",
            "plates from a geometry file (`.xml`, `.obj`, `.json`), path relative to this file; referred to as `NAME.0`, `NAME.ID`, `NAME.\"ID\"` or `NAME.*`",
        ),
        "plate" => (
            "plate NAME = extrude(…) | loft(…) | REF;",
            "a plate drawn in the file, or a new name for an imported plate",
        ),
        "module" => (
            "module NAME = [item, …];",
            "a named module: its elements are assembled in order, then it is inserted as a whole (used exactly once)",
        ),
        "sequence" => (
            "sequence [item, …];",
            "the assembly order, at most once: the first element is placed, each later one is inserted along one vector; without it every plate is one step",
        ),
        "joints" => (
            "joints { TYPE: JOINT; … }",
            "the default joint of each contact type",
        ),
        "contact" => (
            "contact(A, B): JOINT | default | none [insertion CONSTRAINT];",
            "the joint and insertion constraint of the contact between `A` and `B` (order free)",
        ),
        "none" => (
            "contact(A, B): none;",
            "the contact is discarded: no joint, no insertion constraint",
        ),
        "default" => (
            "contact(A, B): default insertion CONSTRAINT;",
            "the contact keeps the default joint of its type (from `joints { }`, else the type's own)",
        ),
        "insertion" => (
            "… insertion cone(AXIS, HALF_ANGLE) | direction(V);",
            "replaces the contact's insertion domain: the directions its moving plate may be inserted along",
        ),
        "machine" => (
            "machine NAME(key: value, …);",
            "the CNC machine and tool the toolpaths are made for, at most once",
        ),
        "robot" => (
            "robot NAME(key: value, …);",
            "the robot the assembly program is made for, at most once",
        ),
        "output" => (
            "output \"dir\";",
            "the artefact directory, relative to this file (default `<stem>.out`)",
        ),
        _ => return None,
    };
    debug_assert!(ast::KEYWORDS.contains(&word));
    Some(format!("**keyword `{word}`**\n\n`{form}`\n\n{meaning}"))
}

/// A contact type: what it is, its joint, and the model's contacts of it.
pub fn contact_type(model: &Model, contacts: Option<&[Contact]>, kind: ContactType) -> String {
    let what = match kind {
        ContactType::FaceToFace => "a face of one plate lies on a face of the other",
        ContactType::SideToFace => "a side of one plate lies on a face of the other, inside it",
        ContactType::Edgewise => "a side of one plate lies on a face of the other, at its edge",
        ContactType::SideToSide => "a side of one plate lies on a side of the other",
        ContactType::Intersecting => "the plates' volumes cross",
    };
    let mut out = format!("**contact type `{}`**: {what}\n\n", kind.as_str());
    match model.joint_defaults.get(&kind) {
        Some(j) => {
            let _ = write!(
                out,
                "joint: {} (from `joints {{ … }}`)",
                joint_values(&j.joint)
            );
        }
        None => {
            let _ = write!(
                out,
                "joint: `{}` (its default)",
                kind.default_joint().as_str()
            );
        }
    }
    if let Some(contacts) = contacts {
        let n = contacts.iter().filter(|c| c.kind == kind).count();
        let _ = write!(out, "\n\n{n} of this model's contacts");
    }
    out
}

/// A value of a choice parameter, among the others.
pub fn choice(form: &str, p: &Param, value: &str) -> String {
    let Kind::Choice(all) = p.kind else {
        return format!("`{value}`");
    };
    let mut out = format!(
        "**`{value}`**: a value of `{}` of `{form}` ({})\n\n",
        p.name, p.meaning
    );
    if !all.contains(&value) {
        let _ = write!(out, "not one of its values: ");
    } else {
        out.push_str("its values: ");
    }
    let _ = write!(
        out,
        "{} · default: {}",
        crate::model::units::list_names(all),
        p.default_text
    );
    out
}

/// The machine or robot the model declares, with every setting (defaults
/// filled in).
pub fn setup(model: &Model, form: &str) -> String {
    match form {
        "machine" => match &model.machine {
            Some(m) => format!(
                "**machine `{}`**\n\npost `{}` · {} axes · tool ⌀{} mm, {} flutes · spindle {} rpm · feed {} mm/min, plunge {} mm/min · stepdown {} mm · safe height {} mm · notch `{}`",
                m.name,
                m.post,
                m.axes,
                params::trim(m.tool),
                m.flutes,
                params::trim(m.spindle),
                params::trim(m.feed),
                params::trim(m.plunge),
                params::trim(m.stepdown),
                params::trim(m.safe_height),
                m.notch
            ),
            None => "**machine**: not valid (see the errors)".into(),
        },
        _ => match &model.robot {
            Some(r) => {
                let point = |p: &crate::geometry::Point3| {
                    format!(
                        "({}, {}, {})",
                        params::trim(p.x),
                        params::trim(p.y),
                        params::trim(p.z)
                    )
                };
                let mut out = format!(
                    "**robot `{}`**\n\nmodel `{}` · base {} mm",
                    r.name,
                    r.model,
                    point(&r.base)
                );
                if let Some(stack) = &r.stack {
                    let _ = write!(out, " · stack {} mm", point(stack));
                }
                let _ = write!(
                    out,
                    " · approach {} mm · retreat {} mm · speed {} mm/s",
                    params::trim(r.approach),
                    params::trim(r.retreat),
                    params::trim(r.speed)
                );
                out
            }
            None => "**robot**: not valid (see the errors)".into(),
        },
    }
}

/// The keyword at `offset` of `text`, if the word there is one, from the
/// syntax's lexer over `statement` (the span of the statement around it):
/// a keyword in a comment or a string is no keyword.
pub fn keyword_at(text: &str, statement: Span, offset: usize) -> Option<(&str, Span)> {
    let end = statement.end.min(text.len());
    if !text.is_char_boundary(statement.start) || !text.is_char_boundary(end) {
        return None;
    }
    let mut previous: Option<Token> = None;
    for t in Lexer::new(&text[..end], statement.start) {
        if t.span.start > offset {
            break;
        }
        if t.kind == TokenKind::Word && offset <= t.span.end {
            // `box.plate` is an id, not the keyword.
            let after_dot = previous
                .is_some_and(|p| p.kind == TokenKind::Punct(b'.') && p.span.end == t.span.start);
            let word = &text[t.span.start..t.span.end];
            return (ast::KEYWORDS.contains(&word) && !after_dot).then_some((word, t.span));
        }
        previous = Some(t);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_keyword_has_a_meaning() {
        for k in ast::KEYWORDS {
            assert!(keyword(k).is_some(), "{k}");
        }
        assert_eq!(keyword("plat"), None);
    }

    #[test]
    fn the_keyword_under_the_cursor() {
        let text = "plate a = box.plate;";
        let all = Span::new(0, text.len());
        assert_eq!(keyword_at(text, all, 2).map(|(w, _)| w), Some("plate"));
        assert_eq!(keyword_at(text, all, 5), Some(("plate", Span::new(0, 5))));
        assert_eq!(keyword_at(text, all, 7), None);
        assert_eq!(keyword_at(text, all, 16), None);
    }

    #[test]
    fn a_keyword_in_a_comment_or_a_string_is_none() {
        let text = "import \"plate.json\" /* as */ as g;";
        let all = Span::new(0, text.len());
        let at = |needle: &str| text.find(needle).unwrap() + 1;
        assert_eq!(keyword_at(text, all, at("plate")), None);
        assert_eq!(keyword_at(text, all, at("as */")), None);
        assert_eq!(
            keyword_at(text, all, at("as g")).map(|(w, _)| w),
            Some("as")
        );
        assert_eq!(keyword_at(text, all, 1).map(|(w, _)| w), Some("import"));
    }
}
