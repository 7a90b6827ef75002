//! Where the cursor is, syntactically, for completion and signature help:
//! the syntax's lexer (`syntax::lexical`, the one the parser's recovery
//! uses) over the text before the cursor, and a pass that tracks the open
//! brackets.
//!
//! Completion is asked in the middle of typing, where the text rarely
//! parses; the syntax tree (which leaves out statements with errors) knows
//! nothing of the statement being written. This pass only needs the tokens.

use crate::syntax::lexical::{Lexer, TokenKind};

/// What may be written at the cursor.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Context {
    /// The start of a statement: a keyword.
    Statement,
    /// Inside `form(…)` (a joint, `machine NAME(…)`, `tolerance(…)`, …).
    Args {
        /// The form: a joint name, `machine`, `robot`, `tolerance`,
        /// `extrude`, `loft`, `cone`, `direction`, `import`.
        form: String,
        /// The key whose value is being written, if after `key:`.
        value_of: Option<String>,
        /// The keys already written.
        given: Vec<String>,
    },
    /// Inside `contact(…)`: plates.
    ContactPlates,
    /// Inside a module's or the sequence's list: plates and modules.
    Items,
    /// A `joints { … }` entry's contact type.
    JointsType,
    /// A `joints { … }` entry's joint, after `TYPE:`.
    JointsJoint,
    /// After `contact(A, B):`.
    ContactJoint,
    /// After a contact's joint: `insertion`.
    AfterJoint,
    /// After `insertion`: a constraint form.
    Constraint,
    /// After `units`.
    Units,
    /// After `plate NAME =`.
    PlateValue,
    /// After `IMPORT.`: that import's plates.
    ImportMember {
        /// The import's name.
        import: String,
    },
    /// Nothing to offer (inside a string, a comment, a number).
    Nothing,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Number,
    Str,
    Punct(char),
}

/// The tokens of `text`, from the syntax's lexer (the grammar's token
/// shapes); `None` if it ends inside a string, a comment or a number
/// (nothing to complete there). A string ends at a line break, as the
/// grammar has it.
fn tokens(text: &str) -> Option<Vec<Tok>> {
    let mut lexer = Lexer::new(text, 0);
    let mut out = Vec::new();
    for t in lexer.by_ref() {
        let word = &text[t.span.start..t.span.end];
        out.push(match t.kind {
            TokenKind::Word => Tok::Ident(word.to_string()),
            TokenKind::Number if t.span.end == text.len() => return None,
            TokenKind::Number => Tok::Number,
            TokenKind::String { closed } if !closed && t.span.end == text.len() => return None,
            TokenKind::String { .. } => Tok::Str,
            TokenKind::Punct(b) => Tok::Punct(char::from(b)),
            TokenKind::Other => Tok::Punct(word.chars().next().unwrap_or(' ')),
            TokenKind::UnterminatedComment => return None,
        });
    }
    if lexer.ended_in_line_comment() {
        return None;
    }
    Some(out)
}

#[derive(Debug)]
enum Owner {
    Form(String),
    Contact,
    Items,
    Joints,
    Other,
}

#[derive(Debug)]
struct Frame {
    owner: Owner,
    /// After `key:` (or, in `joints`, after `TYPE:`), before the next `,`.
    value: bool,
    keys: Vec<String>,
}

/// The context at the end of `before` (the text up to the cursor).
pub fn at(before: &str) -> Context {
    // The word being typed is not part of the context.
    let trimmed =
        before.trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if trimmed.len() < before.len()
        && before[trimmed.len()..].starts_with(|c: char| c.is_ascii_digit() || c == '-')
        && !trimmed.ends_with('.')
    {
        return Context::Nothing;
    }
    let Some(tokens) = tokens(trimmed) else {
        return Context::Nothing;
    };
    let mut statement: Option<String> = None;
    let mut stack: Vec<Frame> = Vec::new();
    let mut contact_colon = false;
    let mut after_eq = false;
    let mut prev: Option<&Tok> = None;
    for tok in &tokens {
        match tok {
            Tok::Ident(s) if stack.is_empty() && statement.is_none() => {
                statement = Some(s.clone());
            }
            Tok::Punct('(') => {
                let owner = match prev {
                    Some(Tok::Ident(n)) if stack.is_empty() => match statement.as_deref() {
                        Some("contact") if n == "contact" => Owner::Contact,
                        Some(s @ ("machine" | "robot" | "import")) => Owner::Form(s.to_string()),
                        _ => Owner::Form(n.clone()),
                    },
                    Some(Tok::Ident(n)) => Owner::Form(n.clone()),
                    _ => Owner::Other,
                };
                stack.push(Frame {
                    owner,
                    value: false,
                    keys: Vec::new(),
                });
            }
            Tok::Punct('[') => {
                let in_list = matches!(statement.as_deref(), Some("module" | "sequence"))
                    && stack.last().is_none_or(|f| matches!(f.owner, Owner::Items));
                stack.push(Frame {
                    owner: if in_list { Owner::Items } else { Owner::Other },
                    value: false,
                    keys: Vec::new(),
                });
            }
            Tok::Punct('{') => {
                let joints = statement.as_deref() == Some("joints") && stack.is_empty();
                stack.push(Frame {
                    owner: if joints { Owner::Joints } else { Owner::Other },
                    value: false,
                    keys: Vec::new(),
                });
            }
            Tok::Punct(')' | ']' | '}') => {
                let closed = stack.pop();
                if stack.is_empty() && matches!(closed.map(|f| f.owner), Some(Owner::Joints)) {
                    // The joints block ends with its `}`, without `;`.
                    statement = None;
                    contact_colon = false;
                    after_eq = false;
                }
            }
            Tok::Punct(',') => {
                if let Some(f) = stack.last_mut() {
                    f.value = false;
                }
            }
            Tok::Punct(':') => match stack.last_mut() {
                Some(f) => {
                    f.value = true;
                    if let Some(Tok::Ident(k)) = prev {
                        f.keys.push(k.clone());
                    }
                }
                None => contact_colon = statement.as_deref() == Some("contact"),
            },
            Tok::Punct(';') => match stack.last_mut() {
                None => {
                    statement = None;
                    contact_colon = false;
                    after_eq = false;
                }
                Some(f) => f.value = false,
            },
            Tok::Punct('=') if stack.is_empty() => after_eq = true,
            _ => {}
        }
        prev = Some(tok);
    }
    if let [.., Tok::Ident(import), Tok::Punct('.')] = tokens.as_slice()
        && trimmed.ends_with('.')
    {
        return Context::ImportMember {
            import: import.clone(),
        };
    }
    if let Some(f) = stack.last() {
        return match &f.owner {
            Owner::Form(form) => Context::Args {
                form: form.clone(),
                value_of: if f.value {
                    f.keys.last().cloned()
                } else {
                    None
                },
                given: f.keys.clone(),
            },
            Owner::Contact => Context::ContactPlates,
            Owner::Items => Context::Items,
            Owner::Joints if f.value => Context::JointsJoint,
            Owner::Joints => Context::JointsType,
            Owner::Other => Context::Nothing,
        };
    }
    match (statement.as_deref(), prev) {
        (None, _) => Context::Statement,
        (Some("units"), Some(Tok::Ident(_))) => Context::Units,
        (Some("contact"), Some(Tok::Punct(':'))) if contact_colon => Context::ContactJoint,
        (Some("contact"), Some(Tok::Ident(k))) if contact_colon && k == "insertion" => {
            Context::Constraint
        }
        (Some("contact"), Some(Tok::Ident(k))) if contact_colon && k != "none" => {
            Context::AfterJoint
        }
        (Some("contact"), Some(Tok::Punct(')'))) if contact_colon => Context::AfterJoint,
        (Some("plate"), Some(Tok::Punct('='))) if after_eq => Context::PlateValue,
        _ => Context::Nothing,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(form: &str, given: &[&str]) -> Context {
        Context::Args {
            form: form.into(),
            value_of: None,
            given: given.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn statements_and_lists() {
        assert_eq!(at(""), Context::Statement);
        assert_eq!(at("units mm;\npla"), Context::Statement);
        assert_eq!(at("sequence [a, "), Context::Items);
        assert_eq!(at("module m = [a, [b, c"), Context::Items);
        assert_eq!(at("contact(a, "), Context::ContactPlates);
        assert_eq!(at("units "), Context::Units);
        assert_eq!(at("plate p = "), Context::PlateValue);
        assert_eq!(
            at("sequence [box."),
            Context::ImportMember {
                import: "box".into()
            }
        );
    }

    #[test]
    fn joints_and_their_parameters() {
        assert_eq!(at("joints {\n  edge"), Context::JointsType);
        assert_eq!(at("joints { edgewise: "), Context::JointsJoint);
        assert_eq!(at("joints { edgewise: dovetail; "), Context::JointsType);
        assert_eq!(
            at("joints { edgewise: dovetail(count: 2, "),
            args("dovetail", &["count"])
        );
        assert_eq!(at("contact(a, b): dowel("), args("dowel", &[]));
        assert_eq!(at("contact(a, b): "), Context::ContactJoint);
        assert_eq!(at("contact(a, b): tenon(count: 1) "), Context::AfterJoint);
        assert_eq!(at("contact(a, b): default insertion "), Context::Constraint);
        assert_eq!(
            at("machine router(post: linuxcnc, to"),
            args("machine", &["post"])
        );
        assert_eq!(
            at("machine router(post: "),
            Context::Args {
                form: "machine".into(),
                value_of: Some("post".into()),
                given: vec!["post".into()]
            }
        );
        assert_eq!(at("joints { a: b; }\n"), Context::Statement);
    }

    #[test]
    fn nothing_inside_strings_comments_and_numbers() {
        assert_eq!(at("import \"bo"), Context::Nothing);
        assert_eq!(at("// seq"), Context::Nothing);
        assert_eq!(at("/* a "), Context::Nothing);
        assert_eq!(at("contact(a, b): dowel(count: 1"), Context::Nothing);
        assert_eq!(at("/* done */ "), Context::Statement);
        assert_eq!(at("import \"a;b\" as x; "), Context::Statement);
    }

    #[test]
    fn the_grammar_s_tokens_decide() {
        // A string ends at a line break, as the grammar has it: what
        // follows is code again.
        assert_eq!(at("import \"a\n as x; plate p = "), Context::PlateValue);
        // An escaped quote does not close a string; a closed one with
        // brackets inside opens none.
        assert_eq!(at("import \"a\\\"(b"), Context::Nothing);
        // `import "…" as NAME(`: the import's arguments (`units`), not
        // a form called NAME.
        assert_eq!(at("import \"(\" as x("), args("import", &[]));
        // A `//` comment ends at a line break, `\r` included; a block
        // comment spans lines.
        assert_eq!(at("units mm; // x\rsequence ["), Context::Items);
        assert_eq!(at("sequence [a, /* b,\n c */ "), Context::Items);
        assert_eq!(at("sequence [a, /* b,\n c "), Context::Nothing);
        // A number with its exponent and unit is one token; the cursor
        // right after one (`1.`) has nothing to offer.
        assert_eq!(
            at("contact(a, b): dowel(radius: 1.5e-3m, "),
            args("dowel", &["radius"])
        );
        assert_eq!(at("contact(a, b): dowel(count: 1."), Context::Nothing);
        // A byte-order mark is trivia.
        assert_eq!(at("\u{feff}plate p = "), Context::PlateValue);
    }

    #[test]
    fn forms_inside_forms_keep_their_own_keys() {
        assert_eq!(
            at("plate p = loft(top: [(0,0,0), (1,0,0)], bottom: [(0, 0, -1)], "),
            args("loft", &["top", "bottom"])
        );
        assert_eq!(
            at("contact(a, b): dowel(count: 1) insertion cone("),
            args("cone", &[])
        );
        assert_eq!(at("robot r(reach: 2, "), args("robot", &["reach"]));
        assert_eq!(at("tolerance("), args("tolerance", &[]));
        assert_eq!(
            at("contact(a, b): tenon(count: 1) insertion direction((0, 0, -1)) "),
            Context::AfterJoint
        );
        assert_eq!(at("contact(a, b): none "), Context::Nothing);
    }
}
