//! `textDocument/definition`, `textDocument/references` and
//! `textDocument/documentSymbol`: plates, modules and imports, from the
//! model (the last one without syntax errors while the text has one).

use tower_lsp_server::ls_types::{
    DocumentLink, DocumentSymbol, Location, Position, Range, SymbolKind,
};

use crate::diagnostics::Span;
use crate::driver;
use crate::lsp::analysis::{Analysis, View};
use crate::lsp::convert::{normalize, path_to_uri};
use crate::lsp::resolve::{self, Entity, Hit, Occurrence};
use crate::model::PlateOrigin;
use crate::syntax::ast::{ContactSpec, PlateExpr, Statement};

/// Where the thing at `position` is defined.
pub fn definition(a: &Analysis, position: Position) -> Option<Location> {
    let view = &a.model;
    let offset = a.offset_in(view, position)?;
    let s = view.solution();
    match resolve::hit(&s.file, &s.model, offset)? {
        Hit::ImportPath { import, .. } => geometry_file(a, view, import, None),
        Hit::Name(o) => {
            if let (Entity::Plate(p), true) = (&o.entity, o.through_import) {
                // `box.3` is defined by the geometry file, at its plate.
                if let PlateOrigin::Import { import, line, .. } = &s.model.plates[*p].origin {
                    return geometry_file(a, view, *import, *line);
                }
            }
            let decl = occurrences(view)
                .into_iter()
                .find(|d| d.decl && d.entity == o.entity);
            match decl {
                Some(d) => a.location(view, d.span),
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
fn geometry_file(a: &Analysis, view: &View, import: usize, line: Option<u32>) -> Option<Location> {
    let relative = &view.solution().model.imports[import].path;
    let path = normalize(&driver::base_dir(&a.path).join(relative));
    let uri = path_to_uri(&path)?;
    let line = line.map_or(0, |l| l.saturating_sub(1));
    Some(Location::new(
        uri,
        Range::new(Position::new(line, 0), Position::new(line, 0)),
    ))
}

fn occurrences(view: &View) -> Vec<Occurrence> {
    let s = view.solution();
    resolve::occurrences(&s.file, &s.model)
}

/// Every place that names the plate, module or import at `position`.
pub fn references(
    a: &Analysis,
    position: Position,
    include_declaration: bool,
) -> Option<Vec<Location>> {
    let view = &a.model;
    let offset = a.offset_in(view, position)?;
    let s = view.solution();
    let entity = match resolve::hit(&s.file, &s.model, offset)? {
        Hit::Name(o) => o.entity,
        Hit::ImportPath { import, .. } => Entity::Import(import),
        _ => return None,
    };
    Some(
        occurrences(view)
            .into_iter()
            .filter(|o| o.entity == entity && (include_declaration || !o.decl))
            .filter_map(|o| a.location(view, o.span))
            .collect(),
    )
}

/// The outline of the document: imports, plates, modules, the sequence,
/// the joints block, contacts, machine, robot.
pub fn symbols(a: &Analysis) -> Vec<DocumentSymbol> {
    let view = &a.model;
    let s = view.solution();
    let text = view.text();
    let mut out = Vec::new();
    for statement in &s.file.statements {
        let (name, detail, kind, selection) = match statement {
            Statement::Import { path, name, .. } => (
                name.name.clone(),
                Some(path.value.clone()),
                SymbolKind::NAMESPACE,
                name.span,
            ),
            Statement::Plate { name, value, .. } => (
                name.name.clone(),
                Some(match value {
                    PlateExpr::Call(c) => c.name.name.clone(),
                    PlateExpr::Ref(r) => slice(text, r.span()).to_string(),
                }),
                SymbolKind::STRUCT,
                name.span,
            ),
            Statement::Module { name, items, .. } => (
                name.name.clone(),
                Some(format!("{} elements", items.items.len())),
                SymbolKind::MODULE,
                name.span,
            ),
            Statement::Sequence { items, span, .. } => (
                "sequence".into(),
                Some(match items {
                    Some(items) => format!("{} elements", items.items.len()),
                    None => "auto".into(),
                }),
                SymbolKind::ARRAY,
                *span,
            ),
            Statement::Joints { entries, span } => (
                "joints".into(),
                Some(format!("{} defaults", entries.len())),
                SymbolKind::OBJECT,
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
                SymbolKind::EVENT,
                *span,
            ),
            Statement::Machine { name, .. } => (
                name.name.clone(),
                Some("machine".into()),
                SymbolKind::OBJECT,
                name.span,
            ),
            Statement::Robot { name, .. } => (
                name.name.clone(),
                Some("robot".into()),
                SymbolKind::OBJECT,
                name.span,
            ),
            _ => continue,
        };
        let (Some(range), Some(selection_range)) = (
            a.range_of(view, statement.span()),
            a.range_of(view, selection),
        ) else {
            continue;
        };
        #[expect(deprecated, reason = "`deprecated` is a required field of the type")]
        out.push(DocumentSymbol {
            name,
            detail,
            kind,
            tags: None,
            deprecated: None,
            range,
            selection_range,
            children: None,
        });
    }
    out
}

/// The text of a span (empty if it is not one of `text`'s).
fn slice(text: &str, span: Span) -> &str {
    text.get(span.start..span.end).unwrap_or("")
}

/// `textDocument/documentLink`: each import's path opens its geometry file.
pub fn document_links(a: &Analysis) -> Vec<DocumentLink> {
    let view = &a.model;
    let s = view.solution();
    s.model
        .imports
        .iter()
        .filter_map(|import| {
            // Inside the quotes.
            let literal = import.path_span;
            let inner = Span::new(
                (literal.start + 1).min(literal.end),
                literal.end.saturating_sub(1).max(literal.start),
            );
            let path = normalize(&driver::base_dir(&a.path).join(&import.path));
            Some(DocumentLink {
                range: a.range_of(view, inner)?,
                target: Some(path_to_uri(&path)?),
                tooltip: Some(format!("open {}", path.display())),
                data: None,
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
        let a = Analysis::of_text(text);
        let links = document_links(&a);
        assert_eq!(links.len(), 1);
        let target = links[0].target.as_ref().unwrap().as_str();
        assert!(
            target.starts_with("file://") && target.ends_with("/parts/g.json"),
            "{target}"
        );
        let start = text.find("parts").unwrap();
        assert_eq!(
            a.positions().span(links[0].range),
            Span::new(start, start + "parts/g.json".len())
        );
    }
}
