//! Reusing the previous syntax tree when an edit touches only the comments
//! and whitespace between two statements.
//!
//! Why: parsing a 1,000-plate source takes about 12 ms (pest, statement by
//! statement), more than a keystroke may cost in an editor. The parser cuts
//! a source into statements at their `;` (or a `joints` block's `}`) and
//! parses each alone; trivia between two complete statements is never part
//! of either. So when the previous text parsed without a single diagnostic
//! and the edit lies inside such a gap, with the gap still pure trivia
//! after it, the new tree is the old one with every span after the gap
//! moved by the edit's length change. Anything else is parsed anew.

use super::spans::Shift;
use crate::syntax::{self, ast};

/// The edit from `old` to `new` as a [`Shift`], if it lies in the trivia
/// between two statements of `old_file` (the tree of `old`, which parsed
/// without diagnostics) and leaves that gap pure trivia.
pub(super) fn trivia_edit(old: &str, old_file: &ast::File, new: &str) -> Option<Shift> {
    if new.len() > syntax::MAX_SOURCE_BYTES || !old_file.unparsed_names.is_empty() {
        return None;
    }
    let (a, b) = (old.as_bytes(), new.as_bytes());
    let prefix = a.iter().zip(b).take_while(|(x, y)| x == y).count();
    let room = a.len().min(b.len()) - prefix;
    let suffix = a
        .iter()
        .rev()
        .zip(b.iter().rev())
        .take(room)
        .take_while(|(x, y)| x == y)
        .count();
    let (p, q) = (prefix, a.len() - suffix);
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
