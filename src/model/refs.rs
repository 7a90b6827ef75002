//! Resolution of plate references (`NAME`, `IMPORT.INDEX`, `IMPORT.ID`,
//! `IMPORT.*`) against the file's one namespace.

use std::collections::{BTreeMap, HashMap};

use crate::diagnostics::{Diagnostic, Span, code};
use crate::model::names::{Symbol, suggest};
use crate::model::{Import, Model, Plate, PlateId, PlateOrigin};
use crate::syntax::ast::{self, Ident, PlateExpr, PlateRef, Statement};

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
    /// The scope lowering resolved `file`'s references in, rebuilt from
    /// the tree and the model it gave: the same names, declared in the same
    /// order (imports, inline plates and modules in statement order, a
    /// duplicate losing to the first; names whose declaration did not
    /// parse; aliases), so that [`Scope::resolve`] answers as it did in
    /// lowering. For the language server, which resolves the tree's names
    /// again to find what is under the cursor. No import counts as broken
    /// here: a reference into one still names the import.
    pub(crate) fn of_model(file: &ast::File, model: &Model) -> Scope {
        let mut scope = Scope::default();
        let mut declare = |name: &Ident, symbol: Symbol| {
            let free = !scope.symbols.contains_key(&name.name);
            if free {
                scope.symbols.insert(name.name.clone(), (symbol, name.span));
            }
            free
        };
        let inline: HashMap<Span, PlateId> = model
            .plates
            .iter()
            .enumerate()
            .filter(|(_, p)| matches!(p.origin, PlateOrigin::Inline))
            .map(|(i, p)| (p.span, i))
            .collect();
        let (mut imports, mut modules) = (0, 0);
        for s in &file.statements {
            match s {
                Statement::Import { name, .. } => {
                    if model
                        .imports
                        .get(imports)
                        .is_some_and(|i| i.name_span == name.span)
                    {
                        let _ = declare(name, Symbol::Import(imports));
                    }
                    imports += 1;
                }
                Statement::Plate {
                    name,
                    value: PlateExpr::Call(_),
                    ..
                } => {
                    if let Some(&p) = inline.get(&name.span) {
                        let _ = declare(name, Symbol::Plate(p));
                    }
                }
                // A named module's index counts the declared ones only.
                Statement::Module { name, .. } if declare(name, Symbol::Module(modules)) => {
                    modules += 1;
                }
                _ => {}
            }
        }
        for ident in &file.unparsed_names {
            let _ = declare(ident, Symbol::Unparsed);
        }
        for (p, plate) in model.plates.iter().enumerate() {
            if let Some(span) = plate.alias_span {
                scope
                    .symbols
                    .entry(plate.name.clone())
                    .or_insert((Symbol::Plate(p), span));
            }
        }
        scope.broken_imports = vec![false; model.imports.len()];
        scope
    }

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
