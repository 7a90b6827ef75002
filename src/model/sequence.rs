//! The assembly sequence as a tree of modules (paper section 3.2): each
//! bracket pair and each named module is a [`Module`]; the outermost list is
//! the model. Building it checks the sequence rules of LANGUAGE.md: a plate
//! appears at most once, a named module is used exactly once, a module never
//! contains itself, and plates missing from an explicit sequence are reported.

use std::collections::BTreeMap;

use crate::diagnostics::{Diagnostic, Span, code};
use crate::model::refs::{Scope, Target};
use crate::model::source_map::{ModuleSpans, PlateSpans};
use crate::model::{Import, Plate, PlateId};
use crate::syntax::ast::{Item, ItemList};

/// What an element of a module is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementKind {
    /// A single plate.
    Plate(PlateId),
    /// A whole module (index into [`Sequence::modules`]).
    Module(usize),
}

/// One element of a module (where it is written is the source map's,
/// [`ModuleSpans::elements`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Element {
    /// Plate or module.
    pub kind: ElementKind,
}

/// A module: a group of elements assembled in order (k elements, k−1 steps).
#[derive(Clone, Debug, PartialEq)]
pub struct Module {
    /// The name of a named module; `None` for a bracket or the model.
    pub name: Option<String>,
    /// The elements in order.
    pub elements: Vec<Element>,
    /// The module this one is an element of; `None` for the model and for
    /// named modules that are never used.
    pub parent: Option<usize>,
    /// Whether `auto` is written: platesd orders the elements (the
    /// assembly planner, `crate::assembly::plan`); else the order is the
    /// one written.
    pub auto: bool,
}

/// The whole assembly.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sequence {
    /// Every module; named modules first, in declaration order.
    pub modules: Vec<Module>,
    /// The model: the outermost module.
    pub root: Option<usize>,
    /// Whether a `sequence` statement was written.
    pub explicit: bool,
}

impl Sequence {
    /// The plates of `module`, depth first, in order.
    pub fn plates_of(&self, module: usize) -> Vec<PlateId> {
        // The budget bounds the recursion even if a cycle slipped through
        // (cycles are cut when building).
        self.plates_of_bounded(module, self.modules.len())
    }

    fn plates_of_bounded(&self, module: usize, budget: usize) -> Vec<PlateId> {
        if budget == 0 {
            return Vec::new();
        }
        let mut out = Vec::new();
        for e in &self.modules[module].elements {
            match e.kind {
                ElementKind::Plate(p) => out.push(p),
                ElementKind::Module(c) => out.extend(self.plates_of_bounded(c, budget - 1)),
            }
        }
        out
    }
}

/// A `module NAME = [...]` statement, as the builder needs it.
pub(crate) struct NamedModuleDecl<'a> {
    pub name: &'a str,
    pub name_span: Span,
    pub auto: Option<Span>,
    pub items: &'a ItemList,
}

/// The `sequence` statement, as the builder needs it.
#[derive(Clone, Copy)]
pub(crate) struct SequenceDecl<'a> {
    /// Where `auto` is written, if it is.
    pub auto: Option<Span>,
    /// The list; `None` for `sequence auto;` (every plate).
    pub items: Option<&'a ItemList>,
}

struct Builder<'a> {
    scope: &'a Scope,
    imports: &'a [Import],
    plates: &'a [Plate],
    modules: Vec<Module>,
    /// Where each of `modules` is written.
    spans: Vec<ModuleSpans>,
    /// For each named module, the spans that use it.
    uses: Vec<Vec<Span>>,
    diagnostics: Vec<Diagnostic>,
}

impl Builder<'_> {
    fn list(&mut self, list: &ItemList, name: Option<String>) -> usize {
        let index = self.modules.len();
        self.modules.push(Module {
            name,
            elements: Vec::new(),
            parent: None,
            auto: false,
        });
        self.spans.push(ModuleSpans {
            span: list.span,
            ..ModuleSpans::default()
        });
        self.fill(index, list);
        index
    }

    fn fill(&mut self, index: usize, list: &ItemList) {
        if list.items.is_empty() {
            self.diagnostics.push(
                Diagnostic::error(code::EMPTY_LIST, list.span, "this module is empty")
                    .with_label("expected at least one plate or module"),
            );
        }
        let mut elements = Vec::new();
        let mut spans = Vec::new();
        for item in &list.items {
            match item {
                Item::List(inner) => {
                    let child = self.list(inner, None);
                    self.modules[child].parent = Some(index);
                    elements.push(Element {
                        kind: ElementKind::Module(child),
                    });
                    spans.push(inner.span);
                }
                Item::Ref(r) => {
                    match self.scope.resolve(r, self.imports, self.plates, true, true) {
                        Ok(Target::Plates(ps)) => {
                            spans.extend(ps.iter().map(|_| r.span()));
                            elements.extend(ps.into_iter().map(|p| Element {
                                kind: ElementKind::Plate(p),
                            }));
                        }
                        Ok(Target::Module(m)) => {
                            self.uses[m].push(r.span());
                            elements.push(Element {
                                kind: ElementKind::Module(m),
                            });
                            spans.push(r.span());
                        }
                        Err(Some(d)) => self.diagnostics.push(d),
                        Err(None) => {}
                    }
                }
            }
        }
        self.modules[index].elements = elements;
        self.spans[index].elements = spans;
    }
}

/// Builds the sequence and where its modules are written. `named` are the
/// named modules in declaration order (their indices in the scope's
/// symbols); `sequence` the `sequence` statement's list, if any; `written`
/// where each plate is written.
pub(crate) fn build(
    scope: &Scope,
    imports: &[Import],
    plates: &[Plate],
    written: &[PlateSpans],
    named: &[NamedModuleDecl<'_>],
    statement: Option<SequenceDecl<'_>>,
) -> (Sequence, Vec<ModuleSpans>, Vec<Diagnostic>) {
    let sequence = statement.and_then(|s| s.items);
    let mut b = Builder {
        scope,
        imports,
        plates,
        modules: Vec::new(),
        spans: Vec::new(),
        uses: vec![Vec::new(); named.len()],
        diagnostics: Vec::new(),
    };
    // Named modules take the first slots so that `Target::Module(i)` is
    // directly an index into `modules`.
    for decl in named {
        b.modules.push(Module {
            name: Some(decl.name.to_string()),
            elements: Vec::new(),
            parent: None,
            auto: decl.auto.is_some(),
        });
        b.spans.push(ModuleSpans {
            span: decl.items.span,
            elements: Vec::new(),
            auto: decl.auto,
        });
    }
    for (i, decl) in named.iter().enumerate() {
        b.fill(i, decl.items);
    }
    let root = match sequence {
        Some(list) => b.list(list, None),
        // No list: every plate, in declaration/file order (`sequence auto;`
        // then orders them).
        None => {
            let index = b.modules.len();
            b.modules.push(Module {
                name: None,
                elements: (0..plates.len())
                    .map(|p| Element {
                        kind: ElementKind::Plate(p),
                    })
                    .collect(),
                parent: None,
                auto: false,
            });
            b.spans.push(ModuleSpans {
                span: Span::default(),
                elements: written.iter().map(|w| w.alias.unwrap_or(w.decl)).collect(),
                auto: None,
            });
            index
        }
    };
    let auto = statement.and_then(|s| s.auto);
    b.modules[root].auto = auto.is_some();
    b.spans[root].auto = auto;
    let mut diagnostics = std::mem::take(&mut b.diagnostics);
    let mut modules = b.modules;
    let mut spans = b.spans;

    module_uses(named, &b.uses, statement.is_some(), &mut diagnostics);
    parents_and_cycles(&mut modules, &mut spans, root, named, &mut diagnostics);
    plates_once(
        &modules,
        &spans,
        root,
        plates,
        written,
        sequence,
        &mut diagnostics,
    );

    (
        Sequence {
            modules,
            root: Some(root),
            explicit: statement.is_some(),
        },
        spans,
        diagnostics,
    )
}

/// Each named module used exactly once: a warning for one never used, an
/// error for every use after the first.
fn module_uses(
    named: &[NamedModuleDecl<'_>],
    uses: &[Vec<Span>],
    explicit: bool,
    diagnostics: &mut Vec<Diagnostic>,
) {
    for (i, decl) in named.iter().enumerate() {
        let uses = &uses[i];
        if uses.is_empty() {
            let mut d = Diagnostic::warning(
                code::MODULE_UNUSED,
                decl.name_span,
                format!("module `{}` is never used", decl.name),
            )
            .with_label("declared here");
            d = if explicit {
                d.with_note("add it to the `sequence` or to another module")
            } else {
                d.with_note("there is no `sequence`: every plate is one step, in declaration order")
            };
            diagnostics.push(d);
        }
        for extra in uses.iter().skip(1) {
            diagnostics.push(
                Diagnostic::error(
                    code::MODULE_USED_TWICE,
                    *extra,
                    format!("module `{}` is used more than once", decl.name),
                )
                .with_label("used again here")
                .with_related(uses[0], "first used here")
                .with_note("a named module is one pre-assembled group: use it exactly once"),
            );
        }
    }
}

/// Each module's parent, and the named modules that contain themselves (an
/// error; their cycles are cut so that later walks terminate).
fn parents_and_cycles(
    modules: &mut [Module],
    spans: &mut [ModuleSpans],
    root: usize,
    named: &[NamedModuleDecl<'_>],
    diagnostics: &mut Vec<Diagnostic>,
) {
    for m in 0..modules.len() {
        for e in modules[m].elements.clone() {
            if let ElementKind::Module(c) = e.kind
                && modules[c].parent.is_none()
                && c != root
            {
                modules[c].parent = Some(m);
            }
        }
    }
    let cyclic = find_cycles(modules, named.len());
    for &m in &cyclic {
        diagnostics.push(
            Diagnostic::error(
                code::MODULE_CYCLE,
                named[m].name_span,
                format!("module `{}` contains itself", named[m].name),
            )
            .with_label("through its elements"),
        );
    }
    if !cyclic.is_empty() {
        for (m, written) in modules.iter_mut().zip(spans.iter_mut()) {
            let keep: Vec<bool> = m
                .elements
                .iter()
                .map(|e| !matches!(e.kind, ElementKind::Module(c) if cyclic.contains(&c)))
                .collect();
            let mut k = keep.iter();
            m.elements.retain(|_| k.next().copied().unwrap_or(true));
            let mut k = keep.iter();
            written
                .elements
                .retain(|_| k.next().copied().unwrap_or(true));
        }
    }
}

/// Every plate at most once in the sequence and its modules (an error for
/// each repeat), and, for a written sequence, a warning for each plate it
/// leaves out.
fn plates_once(
    modules: &[Module],
    spans: &[ModuleSpans],
    root: usize,
    plates: &[Plate],
    written: &[PlateSpans],
    sequence: Option<&ItemList>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let mut seen: BTreeMap<PlateId, Span> = BTreeMap::new();
    let mut stack = vec![root];
    let mut visited = vec![false; modules.len()];
    let mut order = Vec::new();
    while let Some(m) = stack.pop() {
        if std::mem::replace(&mut visited[m], true) {
            continue;
        }
        order.push(m);
        for e in modules[m].elements.iter().rev() {
            if let ElementKind::Module(c) = e.kind {
                stack.push(c);
            }
        }
    }
    let mut occurrences: Vec<(Span, PlateId)> = Vec::new();
    for &m in &order {
        for (e, span) in modules[m].elements.iter().zip(&spans[m].elements) {
            if let ElementKind::Plate(p) = e.kind {
                occurrences.push((*span, p));
            }
        }
    }
    occurrences.sort_by_key(|(s, _)| *s);
    for (span, p) in occurrences {
        if let Some(first) = seen.get(&p) {
            diagnostics.push(
                Diagnostic::error(
                    code::PLATE_TWICE_IN_SEQUENCE,
                    span,
                    format!("plate `{}` is inserted twice", plates[p].name),
                )
                .with_label("again here")
                .with_related(*first, "first inserted here")
                .with_note("a plate appears at most once in the sequence and its modules"),
            );
        } else {
            seen.insert(p, span);
        }
    }
    if let Some(list) = sequence {
        let missing: Vec<(&Plate, &PlateSpans)> = plates
            .iter()
            .zip(written)
            .enumerate()
            .filter(|(p, _)| !seen.contains_key(p))
            .map(|(_, pw)| pw)
            .collect();
        for (plate, w) in missing {
            diagnostics.push(
                Diagnostic::warning(
                    code::PLATE_NOT_IN_SEQUENCE,
                    w.alias.unwrap_or(w.decl),
                    format!("plate `{}` is not in the sequence", plate.name),
                )
                .with_label("declared here")
                .with_related(list.span, "the sequence")
                .with_note("it has no assembly step; add it to the sequence or to a module"),
            );
        }
    }
}

/// Named modules that reach themselves through their elements.
fn find_cycles(modules: &[Module], named: usize) -> Vec<usize> {
    let mut cyclic = Vec::new();
    for start in 0..named {
        let mut stack: Vec<usize> = Vec::new();
        let mut seen = vec![false; modules.len()];
        for e in &modules[start].elements {
            if let ElementKind::Module(c) = e.kind {
                stack.push(c);
            }
        }
        while let Some(m) = stack.pop() {
            if m == start {
                cyclic.push(start);
                break;
            }
            if std::mem::replace(&mut seen[m], true) {
                continue;
            }
            for e in &modules[m].elements {
                if let ElementKind::Module(c) = e.kind {
                    stack.push(c);
                }
            }
        }
    }
    cyclic
}
