//! Resolution of plate references (`NAME`, `IMPORT.INDEX`, `IMPORT.ID`,
//! `IMPORT.*`) against the file's one namespace.

use std::collections::BTreeMap;

use crate::diagnostics::{Diagnostic, Span, code};
use crate::model::names::{Symbol, suggest};
use crate::model::source_map::{Entity, Occurrence};
use crate::model::{Import, Plate, PlateId, PlateOrigin};
use crate::syntax::ast::{self, Ident, Item, ItemList, PlateExpr, PlateRef, Statement};

/// The names in scope, built before any reference is resolved so that
/// declarations may come after their uses.
#[derive(Debug, Default)]
pub(crate) struct Scope {
    /// Every top-level name and what it is.
    pub symbols: BTreeMap<String, (Symbol, Span)>,
    /// Imports whose file could not be loaded: references into them are
    /// not reported again.
    pub broken_imports: Vec<bool>,
}

/// What a reference resolved to.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Target {
    /// One plate, or several for `IMPORT.*`.
    Plates(Vec<PlateId>),
    /// A named module (index among the named modules).
    Module(usize),
}

/// `Err(None)`: the reference cannot be resolved, but the cause has already
/// been reported (a broken import); `Err(Some(d))`: report `d`.
pub(crate) type Resolution = Result<Target, Option<Diagnostic>>;

impl Scope {
    /// What `name` is declared as, if anything.
    pub(crate) fn symbol(&self, name: &str) -> Option<Symbol> {
        self.symbols.get(name).map(|(s, _)| *s)
    }

    fn unknown(&self, ident: &Ident, wanted: &str, accept: impl Fn(Symbol) -> bool) -> Diagnostic {
        let candidates = self
            .symbols
            .iter()
            .filter(|(_, (s, _))| accept(*s))
            .map(|(n, _)| n.as_str());
        let mut d = Diagnostic::error(
            code::UNKNOWN_NAME,
            ident.span,
            format!("no {wanted} is called `{}`", ident.name),
        )
        .with_label("not found");
        if let Some(s) = suggest(&ident.name, candidates) {
            d = d.with_note(format!("did you mean `{s}`?"));
        }
        d
    }

    fn import<'a>(
        &self,
        ident: &Ident,
        imports: &'a [Import],
    ) -> Result<(usize, &'a Import), Option<Diagnostic>> {
        match self.symbols.get(&ident.name) {
            Some((Symbol::Unparsed, _)) => Err(None),
            Some((Symbol::Import(i), _)) => {
                if self.broken_imports.get(*i).copied().unwrap_or(false) {
                    Err(None)
                } else {
                    Ok((*i, &imports[*i]))
                }
            }
            Some((other, decl)) => Err(Some(
                Diagnostic::error(
                    code::UNKNOWN_NAME,
                    ident.span,
                    format!("`{}` is a {}, not an import", ident.name, other.kind()),
                )
                .with_label("expected the name of an import")
                .with_related(*decl, "declared here"),
            )),
            None => {
                Err(Some(self.unknown(ident, "import", |s| {
                    matches!(s, Symbol::Import(_))
                })))
            }
        }
    }

    /// Resolves `r`. Modules are accepted only where `allow_module` (in a
    /// list), `IMPORT.*` only where `allow_many`.
    pub(crate) fn resolve(
        &self,
        r: &PlateRef,
        imports: &[Import],
        plates: &[Plate],
        allow_module: bool,
        allow_many: bool,
    ) -> Resolution {
        match r {
            PlateRef::Name(ident) => match self.symbols.get(&ident.name) {
                Some((Symbol::Unparsed, _)) => Err(None),
                Some((Symbol::Plate(p), _)) => Ok(Target::Plates(vec![*p])),
                Some((Symbol::Module(m), _)) if allow_module => Ok(Target::Module(*m)),
                Some((Symbol::Module(_), decl)) => Err(Some(
                    Diagnostic::error(
                        code::UNKNOWN_NAME,
                        ident.span,
                        format!("`{}` is a module, not a plate", ident.name),
                    )
                    .with_label("expected a plate")
                    .with_related(*decl, "module declared here"),
                )),
                Some((Symbol::Import(i), decl)) => {
                    let count = imports[*i].plates.len();
                    Err(Some(
                        Diagnostic::error(
                            code::UNKNOWN_NAME,
                            ident.span,
                            format!("`{}` is an import, not a plate", ident.name),
                        )
                        .with_label("expected a plate")
                        .with_related(*decl, "import declared here")
                        .with_note(format!(
                            "write `{0}.0` … `{0}.{1}` for one of its {2} plates{3}",
                            ident.name,
                            count.saturating_sub(1),
                            count,
                            if allow_many {
                                format!(", or `{}.*` for all of them", ident.name)
                            } else {
                                String::new()
                            }
                        )),
                    ))
                }
                None => {
                    let wanted = if allow_module {
                        "plate or module"
                    } else {
                        "plate"
                    };
                    Err(Some(self.unknown(ident, wanted, |s| {
                        matches!(s, Symbol::Plate(_))
                            || (allow_module && matches!(s, Symbol::Module(_)))
                    })))
                }
            },
            PlateRef::Index {
                import,
                index,
                index_span,
                ..
            } => {
                let (_, imp) = self.import(import, imports)?;
                match usize::try_from(*index).ok().and_then(|i| imp.plates.get(i)) {
                    Some(p) => Ok(Target::Plates(vec![*p])),
                    None => Err(Some(
                        Diagnostic::error(
                            code::NO_SUCH_PLATE_IN_IMPORT,
                            *index_span,
                            format!("`{}` has no plate {index}", import.name),
                        )
                        .with_label(match imp.plates.len() {
                            0 => "the import has no plates".to_string(),
                            n => format!(
                                "it has {n} plates: `{0}.0` … `{0}.{1}`",
                                import.name,
                                n - 1
                            ),
                        }),
                    )),
                }
            }
            PlateRef::Id {
                import,
                id,
                id_span,
                ..
            } => {
                let (_, imp) = self.import(import, imports)?;
                let found = imp.plates.iter().copied().find(|p| {
                    matches!(&plates[*p].origin, PlateOrigin::Import { id: Some(x), .. } if x == id)
                });
                match found {
                    Some(p) => Ok(Target::Plates(vec![p])),
                    None => {
                        let ids: Vec<&str> = imp
                            .plates
                            .iter()
                            .filter_map(|p| match &plates[*p].origin {
                                PlateOrigin::Import { id: Some(x), .. } => Some(x.as_str()),
                                _ => None,
                            })
                            .collect();
                        let mut d = Diagnostic::error(
                            code::NO_SUCH_PLATE_IN_IMPORT,
                            *id_span,
                            format!("`{}` has no plate with id `{id}`", import.name),
                        )
                        .with_label(if ids.is_empty() {
                            "the file does not name its plates: use an index".to_string()
                        } else {
                            "not found".to_string()
                        });
                        if let Some(s) = suggest(id, ids.iter().copied()) {
                            d = d.with_note(format!("did you mean `{}.{s}`?", import.name));
                        }
                        Err(Some(d))
                    }
                }
            }
            PlateRef::All { import, span } => {
                let (_, imp) = self.import(import, imports)?;
                if allow_many {
                    Ok(Target::Plates(imp.plates.clone()))
                } else {
                    Err(Some(
                        Diagnostic::error(
                            code::UNKNOWN_NAME,
                            *span,
                            format!("`{}.*` stands for several plates", import.name),
                        )
                        .with_label("expected one plate"),
                    ))
                }
            }
        }
    }
}

/// Every name in `file`, resolved in `scope` as lowering resolved it, in
/// source order (by start, then end): the source map's identifier index.
/// A reference into a broken import still names the import (the scope's
/// imports are all taken as loaded: it is not used again).
pub(crate) fn occurrences(
    file: &ast::File,
    mut scope: Scope,
    imports: &[Import],
    plates: &[Plate],
) -> Vec<Occurrence> {
    scope.broken_imports.fill(false);
    let scope = &scope;
    let mut out = Vec::new();
    let mut push = |entity, span, decl, through_import| {
        out.push(Occurrence {
            entity,
            span,
            decl,
            through_import,
        })
    };
    let cx = (scope, imports, plates);
    for s in &file.statements {
        match s {
            Statement::Import { name, .. } => {
                if let Some(Symbol::Import(i)) = scope.symbol(&name.name) {
                    push(Entity::Import(i), name.span, true, false);
                }
            }
            Statement::Plate { name, value, .. } => {
                if let Some(Symbol::Plate(p)) = scope.symbol(&name.name) {
                    push(Entity::Plate(p), name.span, true, false);
                }
                if let PlateExpr::Ref(r) = value {
                    reference(cx, r, &mut push);
                }
            }
            Statement::Module { name, items, .. } => {
                push(Entity::Module(name.name.clone()), name.span, true, false);
                list(cx, items, &mut push);
            }
            Statement::Sequence {
                items: Some(items), ..
            } => list(cx, items, &mut push),
            Statement::Contact { a, b, .. } => {
                reference(cx, a, &mut push);
                reference(cx, b, &mut push);
            }
            _ => {}
        }
    }
    out.sort_by_key(|o| (o.span.start, o.span.end));
    out
}

type Cx<'a> = (&'a Scope, &'a [Import], &'a [Plate]);

fn list(cx: Cx<'_>, items: &ItemList, push: &mut impl FnMut(Entity, Span, bool, bool)) {
    for item in &items.items {
        match item {
            Item::Ref(r) => reference(cx, r, push),
            Item::List(inner) => list(cx, inner, push),
        }
    }
}

/// A reference, resolved as lowering resolved it: a plate, a module, or
/// (`IMPORT.N`, `IMPORT.ID`, `IMPORT.*`) the import and the one plate it
/// names, if it names one.
fn reference(
    (scope, imports, plates): Cx<'_>,
    r: &PlateRef,
    push: &mut impl FnMut(Entity, Span, bool, bool),
) {
    let resolved = scope.resolve(r, imports, plates, true, true);
    match r {
        PlateRef::Name(n) => match resolved {
            Ok(Target::Plates(ps)) if ps.len() == 1 => {
                push(Entity::Plate(ps[0]), n.span, false, false)
            }
            Ok(Target::Module(_)) => push(Entity::Module(n.name.clone()), n.span, false, false),
            _ => {}
        },
        PlateRef::Index { import, span, .. }
        | PlateRef::Id { import, span, .. }
        | PlateRef::All { import, span } => {
            let Some(Symbol::Import(i)) = scope.symbol(&import.name) else {
                return;
            };
            push(Entity::Import(i), import.span, false, false);
            if let (Ok(Target::Plates(ps)), false) = (resolved, matches!(r, PlateRef::All { .. }))
                && let [p] = ps[..]
            {
                push(Entity::Plate(p), *span, false, true);
            }
        }
    }
}
