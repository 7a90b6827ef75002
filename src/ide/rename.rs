//! `textDocument/prepareRename` and `textDocument/rename`: a plate, module
//! or import, at every place the document names it (the places
//! `textDocument/references` finds), from the model.
//!
//! A refusal is a message for the user, not an empty answer: the editor
//! shows why (a keyword, a name already taken, an imported plate that has
//! no name of its own).

use crate::diagnostics::Span;
use crate::ide::resolve::{self, Entity, Hit, import_by_name, is_identifier, module_names};
use crate::ide::{Analysis, Edit, View};
use crate::syntax::ast;

/// What a rename at a position would change: the name under the cursor
/// (in the current text) and every span naming the same thing.
struct Target {
    entity: Entity,
    name: String,
    at: Span,
    spans: Vec<Span>,
}

/// The span (of the current text) of the name a rename at `offset` would
/// change.
pub fn prepare(a: &Analysis, offset: usize) -> Result<Span, String> {
    let view = &a.model;
    let target = target(view, offset)?;
    view.to_current(target.at).ok_or_else(changed)
}

/// The edits of the current text that rename what is at `offset` to
/// `new_name`: none if it already has that name.
pub fn rename(a: &Analysis, offset: usize, new_name: &str) -> Result<Vec<Edit>, String> {
    let view = &a.model;
    let target = target(view, offset)?;
    if new_name == target.name {
        return Ok(Vec::new());
    }
    check_name(view, new_name, &target.entity)?;
    let mut edits = Vec::new();
    for span in &target.spans {
        let span = view.to_current(*span).ok_or_else(changed)?;
        edits.push(Edit::new(span, new_name));
    }
    Ok(edits)
}

fn changed() -> String {
    "the text changed here since the last solve; try again once it is solved".into()
}

fn target(view: &View, offset: usize) -> Result<Target, String> {
    let offset = view.to_solved(offset).ok_or_else(changed)?;
    let s = view.solution();
    let Some(Hit::Name(hit)) = resolve::hit(&s.file, &s.model, &s.source_map, offset) else {
        return Err("only the name of a plate, a module or an import can be renamed".into());
    };
    let text = view.text();
    let written = |span: Span| text.get(span.start..span.end).unwrap_or("").to_string();
    let all = &s.source_map.names;
    // A plate written through its import (`box.3`) has the import's name
    // for it, which is no identifier of the source to rename.
    let imported = |name: &str| {
        format!(
            "`{name}` is named by its import; give it a name of its own with `plate NAME = {name};`"
        )
    };
    if hit.through_import {
        return Err(imported(&written(hit.span)));
    }
    let spans: Vec<Span> = all
        .iter()
        .filter(|o| o.entity == hit.entity && !o.through_import)
        .map(|o| o.span)
        .collect();
    let name = written(hit.span);
    if !all.iter().any(|o| o.entity == hit.entity && o.decl) {
        return Err(imported(&name));
    }
    Ok(Target {
        entity: hit.entity,
        name,
        at: hit.span,
        spans,
    })
}

/// Refuses a new name that is no identifier or that names something else.
fn check_name(view: &View, new_name: &str, entity: &Entity) -> Result<(), String> {
    if ast::KEYWORDS.contains(&new_name) {
        return Err(format!("`{new_name}` is a keyword of the language"));
    }
    if !is_identifier(new_name) {
        return Err(format!(
            "`{new_name}` is not a name: a name starts with a letter or `_`, then letters, digits, `_` or `-`"
        ));
    }
    let s = view.solution();
    let taken = if s.model.plate_by_name(new_name).is_some() {
        Some("a plate")
    } else if module_names(&s.file).iter().any(|m| m.name == new_name) {
        Some("a module")
    } else if import_by_name(&s.model, new_name).is_some() {
        Some("an import")
    } else {
        None
    };
    match taken {
        // Plates and modules share the sequence's names, imports their
        // own namespace (`box.3`); any clash would change what a name
        // refers to, or make a declaration a duplicate (P0202).
        Some(what) => Err(format!(
            "`{new_name}` already names {what}; renaming {} to it would merge the two",
            match entity {
                Entity::Plate(_) => "a plate",
                Entity::Module(_) => "a module",
                Entity::Import(_) => "an import",
            }
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ide::{Fixture, apply};

    const SRC: &str =
        "plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
plate b = extrude(outline: [(0,0,10), (100,0,10), (100,100,10), (0,100,10)], thickness: 10);
module m = [a, b];
sequence [m];
contact(a, b): dowel(count: 2);
";

    fn at(text: &str, needle: &str) -> usize {
        text.rfind(needle).unwrap()
    }

    fn renamed(text: &str, edits: &[Edit]) -> String {
        apply(text, edits)
    }

    #[test]
    fn a_plate_and_a_module_are_renamed_everywhere() {
        let f = Fixture::new(SRC);
        let a = f.analysis();
        let edit = rename(&a, at(SRC, "a, b]"), "floor").unwrap();
        let out = renamed(SRC, &edit);
        assert!(out.contains("plate floor = "), "{out}");
        assert!(out.contains("module m = [floor, b];"), "{out}");
        assert!(out.contains("contact(floor, b)"), "{out}");
        let edit = rename(&a, at(SRC, "m];"), "pair").unwrap();
        let out = renamed(SRC, &edit);
        assert!(
            out.contains("module pair = [a, b];\nsequence [pair];"),
            "{out}"
        );
        let name = prepare(&a, at(SRC, "m];")).unwrap();
        assert_eq!((name.start, name.end), (at(SRC, "m];"), at(SRC, "];")));
        assert_eq!(rename(&a, at(SRC, "m];"), "m").unwrap(), []);
    }

    #[test]
    fn bad_and_taken_names_are_refused() {
        let f = Fixture::new(SRC);
        let a = f.analysis();
        let at_a = at(SRC, "a, b]");
        assert!(rename(&a, at_a, "plate").unwrap_err().contains("keyword"));
        assert!(rename(&a, at_a, "1a").unwrap_err().contains("not a name"));
        assert!(rename(&a, at_a, "a b").unwrap_err().contains("not a name"));
        assert!(
            rename(&a, at_a, "b")
                .unwrap_err()
                .contains("already names a plate")
        );
        assert!(
            rename(&a, at_a, "m")
                .unwrap_err()
                .contains("already names a module")
        );
        assert!(
            prepare(&a, at(SRC, "dowel"))
                .unwrap_err()
                .contains("only the name")
        );
    }
}
