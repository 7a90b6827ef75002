//! Semantic tokens: what each name refers to, so that an editor colours
//! plates, modules and imports apart, and marks the names that refer to
//! nothing (`P0201`) before the diagnostic is read.
//!
//! Names come from the model (the last one without syntax errors, mapped
//! onto the current text); unresolved ones from the latest solve's
//! diagnostics, whose spans are the names.

use crate::diagnostics::{Span, code};
use crate::ide::Analysis;
use crate::ide::resolve::Entity;

/// What a name is. The order is the legend's (`lsp/convert.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// A plate: `struct` (plates are the model's objects; the outline
    /// shows them as structs too).
    Plate = 0,
    /// A named module: `type` (a group of plates inserted as one).
    Module = 1,
    /// An import: `namespace` (its plates are `IMPORT.N`).
    Import = 2,
    /// A name that refers to nothing: rust-analyzer's
    /// `unresolvedReference`, which the VS Code extension declares.
    Unresolved = 3,
}

/// One name of the current text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token {
    /// Where.
    pub span: Span,
    /// What it is.
    pub kind: Kind,
    /// Whether it is the declaration.
    pub decl: bool,
}

/// The names of the whole document, by start, one for each start (the
/// protocol's encoding drops those that overlap a previous one).
pub fn semantic_tokens(a: &Analysis) -> Vec<Token> {
    let view = &a.model;
    let s = view.solution();
    let all = &s.source_map.names;
    // (span in the current text, kind, declaration)
    let mut names: Vec<(Span, Kind, bool)> = Vec::new();
    for (k, o) in all.iter().enumerate() {
        let Some(span) = view.rebase.to_new(o.span) else {
            continue;
        };
        let kind = match o.entity {
            Entity::Plate(_) => Kind::Plate,
            Entity::Module(_) => Kind::Module,
            Entity::Import(_) => Kind::Import,
        };
        if o.through_import {
            // `box.3`: `box` is the import's token; the rest is the plate.
            // Sorted by (start, end): it is just before, with the same start.
            let import = all[..k]
                .iter()
                .rev()
                .take_while(|i| i.span.start == o.span.start)
                .filter(|i| matches!(i.entity, Entity::Import(_)))
                .last();
            if let Some(import) = import.and_then(|i| view.rebase.to_new(i.span)) {
                let tail = Span::new((import.end + 1).min(span.end), span.end);
                if !tail.is_empty() {
                    names.push((tail, kind, false));
                }
            }
            continue;
        }
        names.push((span, kind, o.decl));
    }
    let latest = &a.latest;
    for d in &latest.solution().diagnostics {
        if d.code == code::UNKNOWN_NAME
            && let Some(span) = latest.rebase.to_new(d.span)
        {
            names.push((span, Kind::Unresolved, false));
        }
    }
    names.sort_by_key(|(span, kind, _)| (span.start, *kind));
    names.dedup_by_key(|(span, _, _)| span.start);
    names
        .into_iter()
        .map(|(span, kind, decl)| Token { span, kind, decl })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plates_modules_and_unresolved_names_get_their_types() {
        let text = "plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
module m = [a, b];
sequence [m];
";
        let f = crate::ide::Fixture::new(text);
        let got: Vec<(&str, Kind, bool)> = semantic_tokens(&f.analysis())
            .iter()
            .map(|t| (&text[t.span.start..t.span.end], t.kind, t.decl))
            .collect();
        assert_eq!(
            got,
            [
                ("a", Kind::Plate, true),
                ("m", Kind::Module, true),
                ("a", Kind::Plate, false),
                ("b", Kind::Unresolved, false),
                ("m", Kind::Module, false),
            ]
        );
    }
}
