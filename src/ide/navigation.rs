//! `textDocument/definition`, `textDocument/references` and
//! `textDocument/documentSymbol`: plates, modules and imports, from the
//! model (the last one without syntax errors while the text has one).

use std::path::PathBuf;

use crate::diagnostics::Span;
use crate::driver;
use crate::ide::resolve::{self, Entity, Hit, Occurrence};
use crate::ide::{Analysis, View};
use crate::model::PlateOrigin;
use crate::syntax::ast::{ContactSpec, PlateExpr, Statement};

/// Where something is defined.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// In this document, at a span of its current text.
    Here(Span),
    /// In another file (a geometry file, relative paths resolved against
    /// the document's folder but not normalised), at the start of a
    /// 0-based line.
    File {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u32,
    },
}

/// Where the thing at `offset` of the current text is defined.
pub fn definition(a: &Analysis, offset: usize) -> Option<Target> {
    let view = &a.model;
    let offset = view.to_solved(offset)?;
    let s = view.solution();
    match resolve::hit(&s.file, &s.model, &s.source_map, offset)? {
        Hit::ImportPath { import, .. } => geometry_file(a, view, import, None),
        Hit::Name(o) => {
            if let (Entity::Plate(p), true) = (&o.entity, o.through_import) {
                // `box.3` is defined by the geometry file, at its plate.
                if let PlateOrigin::Import { import, line, .. } = &s.model.plates[*p].origin {
                    return geometry_file(a, view, *import, *line);
                }
            }
            let decl = occurrences(view)
                .iter()
                .find(|d| d.decl && d.entity == o.entity);
            match decl {
                Some(d) => view.to_current(d.span).map(Target::Here),
                // An imported plate without alias, named by its import.
                None => match &o.entity {
                    Entity::Plate(p) => match &s.model.plates[*p].origin {
                        PlateOrigin::Import { import, line, .. } => {
                            geometry_file(a, view, *import, *line)
                        }
                        PlateOrigin::Inline => None,
                    },
                    _ => None,
                },
            }
        }
        _ => None,
    }
}

/// The geometry file of an import, at the start of `line` (1-based) if
/// known, else at its start.
fn geometry_file(a: &Analysis, view: &View, import: usize, line: Option<u32>) -> Option<Target> {
    let relative = &view.solution().model.imports[import].path;
    let path = driver::base_dir(a.path).join(relative);
    let line = line.map_or(0, |l| l.saturating_sub(1));
    Some(Target::File { path, line })
}

fn occurrences<'v>(view: &View<'v>) -> &'v [Occurrence] {
    &view.solution().source_map.names
}

/// Every place (spans of the current text) that names the plate, module or
/// import at `offset` of the current text.
pub fn references(a: &Analysis, offset: usize, include_declaration: bool) -> Option<Vec<Span>> {
    let view = &a.model;
    let offset = view.to_solved(offset)?;
    let s = view.solution();
    let entity = match resolve::hit(&s.file, &s.model, &s.source_map, offset)? {
        Hit::Name(o) => o.entity,
        Hit::ImportPath { import, .. } => Entity::Import(import),
        _ => return None,
    };
    Some(
        occurrences(view)
            .iter()
            .filter(|o| o.entity == entity && (include_declaration || !o.decl))
            .filter_map(|o| view.to_current(o.span))
            .collect(),
    )
}

/// What a symbol of the outline is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SymbolKind {
    /// An import.
    Import,
    /// A plate.
    Plate,
    /// A module.
    Module,
    /// The sequence.
    Sequence,
    /// The joints block, a machine or a robot.
    Setup,
    /// A contact statement.
    Contact,
}

/// One statement of the outline.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Symbol {
    /// Its name.
    pub name: String,
    /// What to show beside it.
    pub detail: Option<String>,
    /// What it is.
    pub kind: SymbolKind,
    /// The statement, in the current text.
    pub span: Span,
    /// What to select when it is chosen: its name, or the statement.
    pub selection: Span,
}

/// The outline of the document: imports, plates, modules, the sequence,
/// the joints block, contacts, machine, robot.
pub fn symbols(a: &Analysis) -> Vec<Symbol> {
    let view = &a.model;
    let s = view.solution();
    let text = view.text();
    let mut out = Vec::new();
    for statement in &s.file.statements {
        let (name, detail, kind, selection) = match statement {
            Statement::Import { path, name, .. } => (
                name.name.clone(),
                Some(path.value.clone()),
                SymbolKind::Import,
                name.span,
            ),
            Statement::Plate { name, value, .. } => (
                name.name.clone(),
                Some(match value {
                    PlateExpr::Call(c) => c.name.name.clone(),
                    PlateExpr::Ref(r) => slice(text, r.span()).to_string(),
                }),
                SymbolKind::Plate,
                name.span,
            ),
            Statement::Module { name, items, .. } => (
                name.name.clone(),
                Some(format!("{} elements", items.items.len())),
                SymbolKind::Module,
                name.span,
            ),
            Statement::Sequence { items, span, .. } => (
                "sequence".into(),
                Some(match items {
                    Some(items) => format!("{} elements", items.items.len()),
                    None => "auto".into(),
                }),
                SymbolKind::Sequence,
                *span,
            ),
            Statement::Joints { entries, span } => (
                "joints".into(),
                Some(format!("{} defaults", entries.len())),
                SymbolKind::Setup,
                *span,
            ),
            Statement::Contact {
                a: pa,
                b: pb,
                spec,
                span,
            } => (
                format!(
                    "contact({}, {})",
                    slice(text, pa.span()),
                    slice(text, pb.span())
                ),
                Some(match spec {
                    ContactSpec::None(_) => "none".into(),
                    ContactSpec::Joint { .. } => "joint".into(),
                }),
                SymbolKind::Contact,
                *span,
            ),
            Statement::Machine { name, .. } => (
                name.name.clone(),
                Some("machine".into()),
                SymbolKind::Setup,
                name.span,
            ),
            Statement::Robot { name, .. } => (
                name.name.clone(),
                Some("robot".into()),
                SymbolKind::Setup,
                name.span,
            ),
            _ => continue,
        };
        let (Some(span), Some(selection)) = (
            view.to_current(statement.span()),
            view.to_current(selection),
        ) else {
            continue;
        };
        out.push(Symbol {
            name,
            detail,
            kind,
            span,
            selection,
        });
    }
    out
}

/// The text of a span (empty if it is not one of `text`'s).
fn slice(text: &str, span: Span) -> &str {
    text.get(span.start..span.end).unwrap_or("")
}

/// A span of the current text that opens a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Link {
    /// Where.
    pub span: Span,
    /// The file (resolved against the document's folder, not normalised).
    pub path: PathBuf,
}

/// Each import's path (inside its quotes) opens its geometry file.
pub fn document_links(a: &Analysis) -> Vec<Link> {
    let view = &a.model;
    let s = view.solution();
    s.model
        .imports
        .iter()
        .zip(&s.source_map.imports)
        .filter_map(|(import, &(_, literal))| {
            // Inside the quotes.
            let inner = Span::new(
                (literal.start + 1).min(literal.end),
                literal.end.saturating_sub(1).max(literal.start),
            );
            Some(Link {
                span: view.to_current(inner)?,
                path: driver::base_dir(a.path).join(&import.path),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_import_path_links_to_its_file() {
        let text = "import \"parts/g.json\" as g;\n";
        let f = crate::ide::Fixture::new(text);
        let links = document_links(&f.analysis());
        assert_eq!(links.len(), 1);
        assert!(
            links[0].path.ends_with("parts/g.json"),
            "{:?}",
            links[0].path
        );
        let start = text.find("parts").unwrap();
        assert_eq!(
            links[0].span,
            Span::new(start, start + "parts/g.json".len())
        );
    }
}
