//! `textDocument/semanticTokens/full`: what each name refers to, so that an
//! editor colours plates, modules and imports apart, and marks the names
//! that refer to nothing (`P0201`) before the diagnostic is read.
//!
//! Names come from the model (the last one without syntax errors, mapped
//! onto the current text); unresolved ones from the latest solve's
//! diagnostics, whose spans are the names.

use tower_lsp_server::ls_types::{
    SemanticToken, SemanticTokenModifier, SemanticTokenType, SemanticTokens, SemanticTokensLegend,
};

use crate::diagnostics::{Span, code};
use crate::lsp::analysis::Analysis;
use crate::lsp::resolve::{self, Entity};

/// What a name is, as the legend's token types (their index in [`legend`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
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

/// The custom token type of unresolved names.
pub const UNRESOLVED: &str = "unresolvedReference";

/// The token types and modifiers the server uses, in index order.
pub fn legend() -> SemanticTokensLegend {
    SemanticTokensLegend {
        token_types: vec![
            SemanticTokenType::STRUCT,
            SemanticTokenType::TYPE,
            SemanticTokenType::NAMESPACE,
            SemanticTokenType::new(UNRESOLVED),
        ],
        token_modifiers: vec![SemanticTokenModifier::DECLARATION],
    }
}

/// The tokens of the whole document, in the negotiated encoding.
pub fn semantic_tokens(a: &Analysis) -> SemanticTokens {
    let view = &a.model;
    let s = view.solution();
    let all = resolve::occurrences(&s.file, &s.model);
    // (span in the current text, kind, declaration)
    let mut names: Vec<(Span, Kind, bool)> = Vec::new();
    for o in &all {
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
            let import = all
                .iter()
                .find(|i| matches!(i.entity, Entity::Import(_)) && i.span.start == o.span.start);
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
    let positions = a.positions();
    let mut data = Vec::with_capacity(names.len());
    let (mut line, mut column) = (0, 0);
    let mut end_of_last = 0;
    for (span, kind, decl) in names {
        // Tokens may not overlap; a name is on one line.
        if span.start < end_of_last {
            continue;
        }
        let range = positions.range(span);
        if range.start.line != range.end.line {
            continue;
        }
        let delta_line = range.start.line - line;
        let delta_start = if delta_line == 0 {
            range.start.character - column
        } else {
            range.start.character
        };
        data.push(SemanticToken {
            delta_line,
            delta_start,
            length: range.end.character - range.start.character,
            token_type: kind as u32,
            token_modifiers_bitset: u32::from(decl),
        });
        (line, column) = (range.start.line, range.start.character);
        end_of_last = span.end;
    }
    SemanticTokens {
        result_id: None,
        data,
    }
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
        let a = Analysis::of_text(text);
        let tokens = semantic_tokens(&a).data;
        let got: Vec<(u32, u32, u32, u32, u32)> = tokens
            .iter()
            .map(|t| {
                (
                    t.delta_line,
                    t.delta_start,
                    t.length,
                    t.token_type,
                    t.token_modifiers_bitset,
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                (0, 6, 1, Kind::Plate as u32, 1),
                (1, 7, 1, Kind::Module as u32, 1),
                (0, 5, 1, Kind::Plate as u32, 0),
                (0, 3, 1, Kind::Unresolved as u32, 0),
                (1, 10, 1, Kind::Module as u32, 0),
            ]
        );
    }
}
