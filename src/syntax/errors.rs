//! User-facing wording of syntax errors. pest reports the grammar rules it
//! tried at the furthest point it reached; this module says what they mean
//! ("expected `;` after the statement"), never their names, and points at the
//! offending token, or just after the previous token when something is
//! missing there.

use pest::error::{Error, ErrorVariant, InputLocation};

use crate::diagnostics::{Diagnostic, Span, code};
use crate::syntax::ast::KEYWORDS;
use crate::syntax::lexical::{Lexer, Token, TokenKind};
use crate::syntax::parser::Rule;
use crate::syntax::recover::{Chunk, STATEMENT_KEYWORDS};

/// Longest token text quoted in a message; longer ones are cut with `…`.
const MAX_QUOTED_CHARS: usize = 32;

/// An error for a chunk whose first token cannot start a statement, or
/// `None` if it can (then the grammar decides).
pub(crate) fn not_a_statement(source: &str, chunk: &Chunk) -> Option<Diagnostic> {
    let first = Lexer::new(source, chunk.span.start).next()?;
    let text = &source[first.span.start..first.span.end];
    if first.kind == TokenKind::Word && STATEMENT_KEYWORDS.contains(&text) {
        return None;
    }
    let expected = quoted_list(&STATEMENT_KEYWORDS);
    let d = match first.kind {
        TokenKind::Word if KEYWORDS.contains(&text) => Diagnostic::error(
            code::SYNTAX,
            first.span,
            format!("`{text}` cannot start a statement: expected one of {expected}"),
        )
        .with_label("not a statement keyword"),
        TokenKind::Word => {
            let d = Diagnostic::error(
                code::SYNTAX,
                first.span,
                format!(
                    "unknown statement {}: expected one of {expected}",
                    describe(source, Some(first))
                ),
            )
            .with_label("not a statement keyword");
            match closest(text, &STATEMENT_KEYWORDS) {
                Some(keyword) => d.with_note(format!("did you mean `{keyword}`?")),
                None => d,
            }
        }
        _ => {
            let d = Diagnostic::error(
                code::SYNTAX,
                first.span,
                format!(
                    "expected a statement, found {}",
                    describe(source, Some(first))
                ),
            )
            .with_label("expected a statement keyword")
            .with_note(format!("a statement starts with one of {expected}"));
            if chunk.follows_joints && first.kind == TokenKind::Punct(b';') {
                d.with_note("the `joints { … }` block ends with its `}`: remove this `;`")
            } else {
                d
            }
        }
    };
    Some(d)
}

/// The tokens around the point where the grammar failed.
struct Around<'a> {
    /// The token at the failure point (possibly past the chunk), if any.
    found: Option<Token>,
    found_text: &'a str,
    /// The last token of the chunk before the failure point, if any.
    previous: Option<Token>,
    previous_text: &'a str,
}

impl Around<'_> {
    fn previous_is_word(&self) -> bool {
        self.previous.is_some_and(|t| t.kind == TokenKind::Word)
    }

    fn previous_is_keyword(&self) -> bool {
        self.previous_is_word() && KEYWORDS.contains(&self.previous_text)
    }
}

/// The diagnostic for a pest error in `chunk`.
pub(crate) fn from_pest(error: &Error<Rule>, source: &str, chunk: &Chunk) -> Diagnostic {
    let pos = chunk.span.start
        + match error.location {
            InputLocation::Pos(p) => p,
            InputLocation::Span((p, _)) => p,
        };
    let positives: &[Rule] = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => positives,
        // pest's own stack and call guards; the nesting limit of the
        // pre-scan should keep them from firing.
        ErrorVariant::CustomError { .. } => {
            return Diagnostic::error(
                code::LIMIT_EXCEEDED,
                Span::new(pos, pos),
                "this statement is too complex to parse",
            )
            .with_note("split it into smaller statements (named modules, shorter lists)");
        }
    };
    let found = Lexer::new(source, pos).next();
    let previous = Lexer::new(source, chunk.span.start)
        .take_while(|t| t.span.end <= pos)
        .last();
    let text = |t: Option<Token>| t.map_or("", |t| &source[t.span.start..t.span.end]);
    let around = Around {
        found,
        found_text: text(found),
        previous,
        previous_text: text(previous),
    };
    if let Some(d) =
        keyword_as_name(positives, &around).or_else(|| keyword_as_value(positives, &around))
    {
        return d;
    }

    let (expected, label, notes) = expectation(positives, &around);
    // Something is missing, rather than wrong, when the next token is on a
    // later line or past the statement: point just after the previous token.
    let missing = match (previous, found) {
        (Some(_), None) => true,
        (Some(prev), Some(tok)) => {
            tok.span.start >= chunk.span.end
                || source[prev.span.end..tok.span.start].contains(['\n', '\r'])
        }
        _ => false,
    };
    let span = match (missing, previous, found) {
        (true, Some(prev), _) => Span::new(prev.span.end, prev.span.end),
        (_, _, Some(tok)) => tok.span,
        _ => Span::new(pos, pos),
    };
    let found_desc = describe(source, found);
    let mut d = Diagnostic::error(
        code::SYNTAX,
        span,
        format!("expected {expected}, found {found_desc}"),
    )
    .with_label(label);
    d.notes = notes;
    d
}

/// What was expected, for the message and for the label, and any hints.
fn expectation(positives: &[Rule], around: &Around<'_>) -> (String, String, Vec<String>) {
    let mut notes = Vec::new();
    let label = format!("expected {}", expected_list(positives, true));
    let expected = match positives {
        [Rule::semi] => {
            if around.previous_text == "none" && around.found_text == "insertion" {
                notes.push(
                    "`none` discards the contact, so it takes no insertion constraint; \
                     `default insertion …` keeps the default joint"
                        .to_string(),
                );
            }
            "`;` after the statement".to_string()
        }
        [Rule::entry_semi] => "`;` after the joint".to_string(),
        [Rule::string] => {
            let label = "expected a path in quotes".to_string();
            return ("a path in quotes (`\"box.xml\"`)".to_string(), label, notes);
        }
        // `width 3` in an argument list: a name that wants its `:`.
        _ if around.previous_is_word()
            && positives.contains(&Rule::colon)
            && (positives.contains(&Rule::rparen) || around.previous_is_keyword()) =>
        {
            let expected = format!("`:` after the argument name `{}`", around.previous_text);
            return (expected, "expected `:`".to_string(), notes);
        }
        _ => expected_list(positives, false),
    };
    (expected, label, notes)
}

/// P0106 for `f(plate)`: a keyword parses as an argument name (keys may be
/// keywords, as in `units: m`), after which the grammar wants a `:`.
fn keyword_as_value(positives: &[Rule], around: &Around<'_>) -> Option<Diagnostic> {
    let (prev, found) = (around.previous?, around.found?);
    let applies = positives.contains(&Rule::colon)
        && around.previous_is_keyword()
        && !matches!(around.previous_text, "none" | "default")
        && matches!(found.kind, TokenKind::Punct(b')' | b','));
    applies.then(|| {
        Diagnostic::error(
            code::KEYWORD_AS_NAME,
            prev.span,
            format!(
                "`{}` is a keyword and cannot be used as a value",
                around.previous_text
            ),
        )
        .with_label("reserved keyword")
        .with_note(format!("the keywords are {}", quoted_list(KEYWORDS)))
    })
}

/// The phrases for the rules pest expected, deduplicated, in a stable order:
/// names and values first, then keywords, then punctuation. `short` leaves
/// out the examples in parentheses (for the label under the caret).
fn expected_list(positives: &[Rule], short: bool) -> String {
    let mut phrases: Vec<&str> = Vec::new();
    for &rule in positives {
        let p = phrase(rule);
        let p = if short {
            p.split(" (").next().unwrap_or(p)
        } else {
            p
        };
        if !phrases.contains(&p) {
            phrases.push(p);
        }
    }
    // After a value in a list, `(` (a call) and `.` (a plate reference) are
    // possible but never what was meant: the list goes on or ends.
    if phrases.len() > 1 {
        let in_list = phrases.contains(&"`,`");
        phrases.retain(|p| *p != "`.`" && !(in_list && *p == "`(`"));
    }
    let rank = |p: &str| match p {
        "`;`" | "`}`" => 3,
        _ if p.starts_with('`') && p[1..].starts_with(|c: char| c.is_ascii_alphabetic()) => 1,
        _ if p.starts_with('`') => 2,
        _ => 0,
    };
    phrases.sort_by_key(|p| rank(p));
    join(&phrases)
}

/// P0106 when a keyword stands where only a name can.
fn keyword_as_name(positives: &[Rule], around: &Around<'_>) -> Option<Diagnostic> {
    let found_text = around.found_text;
    let tok = around
        .found
        .filter(|t| t.kind == TokenKind::Word && KEYWORDS.contains(&found_text))?;
    if positives.iter().any(|&r| is_keyword_rule(r)) {
        // A keyword was also possible here: the one found is more likely
        // misplaced than meant as a name.
        return None;
    }
    let role = positives.iter().find_map(|&r| name_role(r))?;
    Some(
        Diagnostic::error(
            code::KEYWORD_AS_NAME,
            tok.span,
            format!("`{found_text}` is a keyword and {role}"),
        )
        .with_label("reserved keyword")
        .with_note(format!(
            "pick another name; the keywords are {}",
            quoted_list(KEYWORDS)
        )),
    )
}

fn is_keyword_rule(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::kw_units
            | Rule::kw_tolerance
            | Rule::kw_import
            | Rule::kw_as
            | Rule::kw_plate
            | Rule::kw_module
            | Rule::kw_sequence
            | Rule::kw_joints
            | Rule::kw_contact
            | Rule::kw_none
            | Rule::kw_default
            | Rule::kw_insertion
            | Rule::kw_machine
            | Rule::kw_robot
            | Rule::kw_output
    )
}

/// The end of "`plate` is a keyword and …" for rules that expect a name.
fn name_role(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::plate_name | Rule::ref_name => "cannot name a plate",
        Rule::module_name => "cannot name a module",
        Rule::item_name => "cannot name a plate or a module",
        Rule::import_name => "cannot name an import",
        Rule::machine_name => "cannot name a machine",
        Rule::robot_name => "cannot name a robot",
        Rule::unit_name => "cannot name a unit",
        Rule::contact_type => "cannot name a contact type",
        Rule::joint_name | Rule::joint => "cannot name a joint",
        Rule::constraint_name | Rule::constraint => "cannot name an insertion constraint",
        Rule::shape_name | Rule::shape => "cannot name a shape",
        Rule::function_name | Rule::call => "cannot name a function",
        Rule::value | Rule::value_ident | Rule::arg => "cannot be used as a value",
        _ => return None,
    })
}

/// What a rule stands for, in words. Phrases that start with a backtick are
/// literal tokens.
fn phrase(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => "the end of the statement",
        // Silent rules: pest never reports them, but the match stays exhaustive.
        Rule::WHITESPACE | Rule::COMMENT => "whitespace",
        Rule::ident_char | Rule::word => "a name",
        Rule::keyword => "a keyword",
        Rule::contact_spec => "a joint, `default` or `none`",
        Rule::item => "a plate name, a module name",
        Rule::ref_tail => "a plate index, an id or `*`",
        Rule::statement
        | Rule::chunk
        | Rule::units_stmt
        | Rule::tolerance_stmt
        | Rule::import_stmt
        | Rule::plate_stmt
        | Rule::module_stmt
        | Rule::sequence_stmt
        | Rule::joints_stmt
        | Rule::contact_stmt
        | Rule::machine_stmt
        | Rule::robot_stmt
        | Rule::output_stmt => "a statement",
        Rule::shape | Rule::shape_name => "a shape (`extrude(…)` or `loft(…)`)",
        Rule::joint_entry | Rule::contact_type => {
            "a contact type (`face_to_face`, `side_to_face`, `edgewise`, `side_to_side` or `intersecting`)"
        }
        Rule::joint | Rule::joint_name => {
            "a joint (`dowel`, `tenon`, `dovetail`, `finger` or `halflap`)"
        }
        Rule::constraint | Rule::constraint_name => {
            "an insertion constraint (`cone(…)` or `direction(…)`)"
        }
        Rule::item_list => "a list `[…]`",
        Rule::item_ref | Rule::item_name => "a plate name, a module name",
        Rule::plate_ref | Rule::ref_name => "a plate reference (`lid`, `box.0`)",
        Rule::ref_index | Rule::ref_id | Rule::ref_string | Rule::ref_all => {
            "a plate index, an id or `*` after `.` (`box.0`, `box.lid`, `box.\"lid 2\"`, `box.*`)"
        }
        Rule::args => "an argument list `(…)`",
        Rule::arg | Rule::named_arg => "an argument",
        Rule::key => "an argument name",
        Rule::value | Rule::value_ident => "a value",
        Rule::tuple => "a point `(x, y, z)`",
        Rule::list => "a list `[…]`",
        Rule::call | Rule::function_name => "a function name",
        Rule::number => "a number",
        Rule::string => "a string",
        Rule::unit_name => "a unit (`mm`, `cm` or `m`)",
        Rule::import_name => "a name for the import",
        Rule::plate_name => "a plate name",
        Rule::module_name => "a module name",
        Rule::machine_name => "a machine name",
        Rule::robot_name => "a robot name",
        Rule::kw_units => "`units`",
        Rule::kw_tolerance => "`tolerance`",
        Rule::kw_import => "`import`",
        Rule::kw_as => "`as`",
        Rule::kw_plate => "`plate`",
        Rule::kw_module => "`module`",
        Rule::kw_sequence => "`sequence`",
        Rule::kw_joints => "`joints`",
        Rule::kw_contact => "`contact`",
        Rule::kw_none => "`none`",
        Rule::kw_default => "`default`",
        Rule::kw_insertion => "`insertion`",
        Rule::kw_machine => "`machine`",
        Rule::kw_robot => "`robot`",
        Rule::kw_output => "`output`",
        Rule::kw_auto => "`auto`",
        Rule::semi | Rule::entry_semi => "`;`",
        Rule::comma => "`,`",
        Rule::colon => "`:`",
        Rule::equals => "`=`",
        Rule::dot => "`.`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::lbracket => "`[`",
        Rule::rbracket => "`]`",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
    }
}

/// "a, b or c"
fn join(phrases: &[&str]) -> String {
    match phrases {
        [] => "something else".to_string(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// "`a`, `b`, `c`"
fn quoted_list(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| format!("`{w}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The closest word of `candidates` to a misspelt `word`, if close enough to
/// be a likely typo.
fn closest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let lower = word.to_ascii_lowercase();
    let limit = if lower.len() >= 5 { 2 } else { 1 };
    candidates
        .iter()
        .map(|c| (strsim::osa_distance(&lower, c), *c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// How a token is named in a message.
fn describe(source: &str, token: Option<Token>) -> String {
    let Some(token) = token else {
        return "the end of the file".to_string();
    };
    let text = &source[token.span.start..token.span.end];
    let quoted = || {
        let mut shown: String = text
            .chars()
            .take(MAX_QUOTED_CHARS)
            .flat_map(char::escape_debug)
            .collect();
        if text.chars().count() > MAX_QUOTED_CHARS {
            shown.push('…');
        }
        format!("`{shown}`")
    };
    match token.kind {
        TokenKind::Word if KEYWORDS.contains(&text) => format!("keyword `{text}`"),
        TokenKind::String { .. } => "a string".to_string(),
        TokenKind::UnterminatedComment => "an unterminated comment".to_string(),
        _ => quoted(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_keywords_only() {
        assert_eq!(closest("plat", &STATEMENT_KEYWORDS), Some("plate"));
        assert_eq!(closest("improt", &STATEMENT_KEYWORDS), Some("import"));
        assert_eq!(closest("Module", &STATEMENT_KEYWORDS), Some("module"));
        assert_eq!(closest("banana", &STATEMENT_KEYWORDS), None);
    }

    #[test]
    fn joins_phrases() {
        assert_eq!(join(&["a"]), "a");
        assert_eq!(join(&["a", "b", "c"]), "a, b or c");
    }
}
