//! Reusing the previous syntax tree when an edit touches only the comments
//! and whitespace between two statements, or only one statement.
//!
//! Why: parsing a 1,000-plate source takes about 12 ms (pest, statement by
//! statement), more than a keystroke may cost in an editor. The parser cuts
//! a source into statements at their `;` (or a `joints` block's `}`) and
//! parses each alone; trivia between two complete statements is never part
//! of either. So when the previous text parsed without a single diagnostic
//! and the edit lies inside such a gap, with the gap still pure trivia
//! after it, the new tree is the old one with every span after the gap
//! moved by the edit's length change.
//!
//! An edit inside one statement (and the trivia around it) re-parses that
//! statement alone, from where the statement before it ended to where the
//! one after it starts, and splices it into the old tree, the statements
//! after it moved as above: the cut of the rest of the file is unchanged, as
//! the pre-scan starts that range outside any string or comment. Only when
//! the range still holds exactly one statement, parsed without a
//! diagnostic, with nothing but trivia after it; never for a `joints` block
//! (or the statement after one). Anything else is parsed anew.

use super::spans::{Mover, Shift};
use crate::syntax::{self, ast};

/// The edit from `old` to `new` as a [`Shift`], if it lies in the trivia
/// between two statements of `old_file` (the tree of `old`, which parsed
/// without diagnostics) and leaves that gap pure trivia.
pub(super) fn trivia_edit(old: &str, old_file: &ast::File, new: &str) -> Option<Shift> {
    let (p, q) = changed(old, old_file, new)?;
    let (a, b) = (old.as_bytes(), new.as_bytes());
    let statements = &old_file.statements;
    // The gap is between the last statement ending at or before `p` and
    // the next one.
    let k = statements.partition_point(|s| s.span().end <= p);
    let gap_start = k.checked_sub(1).map_or(0, |i| statements[i].span().end);
    let gap_end = statements.get(k).map_or(a.len(), |s| s.span().start);
    if q > gap_end || gap_start > p {
        return None;
    }
    let delta = isize::try_from(b.len()).ok()? - isize::try_from(a.len()).ok()?;
    let new_gap_end = gap_end.checked_add_signed(delta)?;
    let is_trivia = |text: &str, lo: usize, hi: usize, at_end: bool| {
        text.get(lo..hi).is_some_and(|g| trivia(g, at_end))
    };
    let at_end = k == statements.len();
    (is_trivia(old, gap_start, gap_end, at_end) && is_trivia(new, gap_start, new_gap_end, at_end))
        .then_some(Shift { p, q, delta })
}

/// The new tree for `new` and how what follows the edit moved, if the edit
/// from `old` (whose tree `old_file` parsed without diagnostics) lies within
/// one statement and the trivia around it, and that statement alone parses
/// again as the module doc says.
pub(super) fn statement_edit(
    old: &str,
    old_file: &ast::File,
    new: &str,
) -> Option<(ast::File, Shift)> {
    let (p, q) = changed(old, old_file, new)?;
    let statements = &old_file.statements;
    let k = statements.partition_point(|s| s.span().end <= p);
    let edited = statements.get(k)?;
    let is_joints = |s: &ast::Statement| matches!(s, ast::Statement::Joints { .. });
    if is_joints(edited) || k.checked_sub(1).is_some_and(|i| is_joints(&statements[i])) {
        return None;
    }
    let lo = k.checked_sub(1).map_or(0, |i| statements[i].span().end);
    let hi = statements.get(k + 1).map_or(old.len(), |s| s.span().start);
    if p < lo || q > hi {
        return None;
    }
    let delta = isize::try_from(new.len()).ok()? - isize::try_from(old.len()).ok()?;
    let new_hi = hi.checked_add_signed(delta)?;
    let statement = syntax::statement_at(new, lo, new_hi)?;
    let at_end = k + 1 == statements.len();
    if is_joints(&statement)
        || !new
            .get(statement.span().end..new_hi)
            .is_some_and(|t| trivia(t, at_end))
    {
        return None;
    }
    let shift = Shift { p, q, delta };
    let mut after = ast::File {
        statements: statements[k + 1..].to_vec(),
        unparsed_names: Vec::new(),
    };
    let mut mover = Mover::new(&shift);
    mover.file(&mut after);
    if !mover.ok {
        return None;
    }
    let mut file = ast::File {
        statements: Vec::with_capacity(statements.len()),
        unparsed_names: Vec::new(),
    };
    file.statements.extend_from_slice(&statements[..k]);
    file.statements.push(statement);
    file.statements.append(&mut after.statements);
    Some((file, shift))
}

/// The first and last changed byte of `old` (`p..q`), the common prefix and
/// suffix taken off; `None` when the new text is too large or `old_file`
/// declares names it could not parse.
fn changed(old: &str, old_file: &ast::File, new: &str) -> Option<(usize, usize)> {
    if new.len() > syntax::MAX_SOURCE_BYTES || !old_file.unparsed_names.is_empty() {
        return None;
    }
    let (prefix, suffix) = syntax::common_ends(old.as_bytes(), new.as_bytes());
    Some((prefix, old.len() - suffix))
}

/// Whether `gap` is whitespace and complete comments only, as the grammar's
/// `WHITESPACE` and `COMMENT` rules define them (less the byte-order mark,
/// which nobody types). A line comment must end with its line break unless
/// the gap ends the file: otherwise it would run into the next statement.
fn trivia(gap: &str, at_end: bool) -> bool {
    let mut rest = gap;
    loop {
        rest = rest.trim_start_matches([' ', '\t', '\r', '\n']);
        if rest.is_empty() {
            return true;
        }
        if let Some(body) = rest.strip_prefix("//") {
            match body.find('\n') {
                Some(i) => rest = &body[i + 1..],
                None => return at_end,
            }
        } else if let Some(body) = rest.strip_prefix("/*") {
            match body.find("*/") {
                Some(i) => rest = &body[i + 2..],
                None => return false,
            }
        } else {
            return false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "units mm; // u\n\nplate a = extrude(outline: [(0,0,0), (1,0,0), (1,1,0)], thickness: 1);\n";

    fn edit(old: &str, new: &str) -> Option<Shift> {
        let parsed = syntax::parse(old);
        assert!(parsed.diagnostics.is_empty());
        trivia_edit(old, &parsed.file, new)
    }

    #[test]
    fn edits_of_comments_and_blank_lines_between_statements_are_shifts() {
        let typed = SRC.replace("// u", "// up");
        assert_eq!(
            edit(SRC, &typed),
            Some(Shift {
                p: 14,
                q: 14,
                delta: 1
            })
        );
        assert!(edit(SRC, &SRC.replace("\n\n", "\n /* c */\n\n")).is_some());
        assert!(edit(SRC, &format!("{SRC}// end, no line break")).is_some());
        assert!(edit(SRC, &SRC.replace("// u\n", "")).is_some());
    }

    #[test]
    fn anything_else_is_parsed_again() {
        // Inside a statement.
        assert!(edit(SRC, &SRC.replace("(1,0,0)", "(1, 0,0)")).is_none());
        // A comment that swallows the next statement.
        assert!(edit(SRC, &SRC.replace("// u\n\n", "// u")).is_none());
        // An unterminated or new block comment.
        assert!(edit(SRC, &SRC.replace("// u", "/* u")).is_none());
        // Text between statements.
        assert!(edit(SRC, &SRC.replace("// u", "x")).is_none());
        // Touching a statement's last byte.
        assert!(edit(SRC, &SRC.replace("mm;", "mm;;")).is_none());
    }

    /// `new`'s tree by splicing, checked equal to a fresh parse of `new`.
    fn spliced(old: &str, new: &str) -> Option<ast::File> {
        let parsed = syntax::parse(old);
        assert!(parsed.diagnostics.is_empty());
        let (file, _) = statement_edit(old, &parsed.file, new)?;
        assert_eq!(file, syntax::parse(new).file, "{new}");
        Some(file)
    }

    const THREE: &str = "units mm;\nplate a = extrude(outline: [(0,0,0), (1,0,0), (1,1,0)], thickness: 1); // a\nplate b = extrude(outline: [(0,0,1), (1,0,1), (1,1,1)], thickness: 1);\n";

    #[test]
    fn an_edit_inside_one_statement_reparses_it_alone() {
        assert!(
            spliced(
                THREE,
                &THREE.replace("thickness: 1); // a", "thickness: 22); // a")
            )
            .is_some()
        );
        assert!(spliced(THREE, &THREE.replace("(1,0,0)", "(1, 0,0)")).is_some());
        assert!(spliced(THREE, &THREE.replace("units mm", "units m")).is_some());
        // The last statement, and its trailing trivia.
        assert!(
            spliced(
                THREE,
                &THREE.replace(
                    "(1,1,1)], thickness: 1);\n",
                    "(1,1,1)], thickness: 3); // end"
                )
            )
            .is_some()
        );
        // The edit and the comment after the statement.
        assert!(spliced(THREE, &THREE.replace("1); // a", "2); /* a */")).is_some());
    }

    #[test]
    fn an_edit_that_changes_the_cut_is_parsed_again() {
        // A statement split in two, or merged with the next one.
        assert!(spliced(THREE, &THREE.replace("units mm;", "units mm; units m;")).is_none());
        assert!(spliced(THREE, &THREE.replace("units mm;", "units mm")).is_none());
        // A syntax error.
        assert!(
            spliced(
                THREE,
                &THREE.replace("thickness: 1); // a", "thickness: ); // a")
            )
            .is_none()
        );
        // A line comment that would swallow the next statement.
        assert!(spliced(THREE, &THREE.replace("1); // a\n", "1); // a")).is_none());
        // An unterminated string or comment.
        assert!(spliced(THREE, &THREE.replace("units mm;", "units mm; /*")).is_none());
        // Across two statements.
        assert!(
            spliced(
                THREE,
                &THREE.replace("1); // a\nplate b", "1); // a\nplate c")
            )
            .is_some()
        );
        assert!(
            spliced(
                THREE,
                &THREE.replace(
                    "(1,1,0)], thickness: 1); // a\nplate b",
                    "(1,1,0)], thickness: 2); // a\nplate c"
                )
            )
            .is_none()
        );
        // A `joints` block.
        let joints = format!("{THREE}joints {{ edgewise: finger(count: 10); }}\n");
        assert!(spliced(&joints, &joints.replace("10", "12")).is_none());
    }

    #[test]
    fn every_splice_of_a_one_byte_edit_is_the_fresh_parse() {
        let old = format!("{THREE}joints {{ edgewise: finger(count: 10); }}\nunits m;\n");
        let parsed = syntax::parse(&old);
        assert!(parsed.diagnostics.is_empty());
        let mut spliced = 0;
        for i in 0..=old.len() {
            let mut edits: Vec<String> = ["x", " ", ";", "/", "\"", "*", "\n", "1", "}"]
                .iter()
                .map(|c| format!("{}{c}{}", &old[..i], &old[i..]))
                .collect();
            if i < old.len() {
                edits.push(format!("{}{}", &old[..i], &old[i + 1..]));
            }
            for new in edits {
                if let Some((file, _)) = statement_edit(&old, &parsed.file, &new) {
                    let fresh = syntax::parse(&new);
                    assert!(fresh.diagnostics.is_empty(), "{new}");
                    assert_eq!(file, fresh.file, "{new}");
                    spliced += 1;
                }
            }
        }
        assert!(spliced > 100, "{spliced}");
    }

    #[test]
    fn trivia_follows_the_grammar() {
        assert!(trivia(" \t\r\n// a\n/* b\n */ ", false));
        assert!(trivia("", false));
        assert!(!trivia("// open", false));
        assert!(trivia("// open", true));
        assert!(!trivia("/* open", true));
        assert!(!trivia("/", true));
        assert!(!trivia("\u{FEFF}", true));
    }
}
