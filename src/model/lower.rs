//! Lowering: syntax tree + geometry bytes → [`Model`] and diagnostics.

use std::collections::BTreeMap;
use std::sync::Arc;

use crate::diagnostics::{Diagnostic, Span, code};
use crate::import::{Format, RawPlate};
use crate::model::geometry::{FromBytes, GeometryStage, Imported};
use crate::model::joints::{ContactType, Joint, JointKind};
use crate::model::names::{Symbol, suggest};
use crate::model::params::{self, ArgSpans, require};
use crate::model::plate::{self, GeometryTolerance, Loops, PlateGeometry};
use crate::model::refs::{self, Scope, Target};
use crate::model::sequence::{self, NamedModuleDecl, SequenceDecl};
use crate::model::settings::{self, Constraint, Machine, Robot, Tolerance};
use crate::model::source_map::{ArgOwner, Argument, ContactSpans, Locus, PlateSpans, SourceMap};
use crate::model::units::{LengthUnit, Units, list_names};
use crate::model::{
    ContactAction, ContactDecl, Import, JointDefault, Model, Plate, PlateId, PlateOrigin,
    form_and_schema,
};
use crate::syntax::ast::{self, Args, Call, ContactSpec, JointSpec, PlateExpr, Statement, Value};

/// The bytes of each geometry file, keyed by the path as written in the
/// `import` statement; `Err` holds the reason it could not be read.
pub type GeometryBytes = BTreeMap<String, Result<Vec<u8>, String>>;

/// How many invalid plates of one import are reported one by one; the rest
/// are summed up in a note, so that a broken file does not bury the others.
const PLATE_ERRORS_PER_IMPORT: usize = 10;

/// The geometry files a syntax tree imports: (path as written, its span).
pub fn imports(file: &ast::File) -> Vec<(String, Span)> {
    file.statements
        .iter()
        .filter_map(|s| match s {
            Statement::Import { path, .. } => Some((path.value.clone(), path.span)),
            _ => None,
        })
        .collect()
}

fn contains_number(v: &Value) -> bool {
    match v {
        Value::Number(_) => true,
        Value::Tuple(items, _) | Value::List(items, _) => items.iter().any(contains_number),
        Value::Call(c) => c.args.as_ref().is_some_and(args_contain_number),
        Value::String(_) | Value::Ident(_) => false,
    }
}

fn args_contain_number(a: &Args) -> bool {
    a.positional.iter().any(contains_number) || a.named.iter().any(|n| contains_number(&n.value))
}

fn call_contains_number(c: &Call) -> bool {
    c.args.as_ref().is_some_and(args_contain_number)
}

/// Whether a statement writes a length (for the "units first" rule).
fn writes_number(s: &Statement) -> bool {
    match s {
        Statement::Tolerance { args, .. }
        | Statement::Machine { args, .. }
        | Statement::Robot { args, .. } => args_contain_number(args),
        Statement::Plate {
            value: PlateExpr::Call(c),
            ..
        } => call_contains_number(c),
        Statement::Joints { entries, .. } => entries.iter().any(|e| call_contains_number(&e.joint)),
        Statement::Contact { spec, .. } => match spec {
            ContactSpec::None(_) => false,
            ContactSpec::Joint { joint, insertion } => {
                matches!(joint, JointSpec::Joint(c) if call_contains_number(c))
                    || insertion.as_ref().is_some_and(call_contains_number)
            }
        },
        _ => false,
    }
}

struct Lowering<'a> {
    units: Units,
    diagnostics: Vec<Diagnostic>,
    /// Where the model's entities are written: filled as they are lowered.
    map: SourceMap,
    geometry: &'a mut dyn GeometryStage,
}

/// Lowers a parsed file. The model is always returned, as complete as the
/// errors allow, so that an editor can still navigate it, with the
/// [`SourceMap`] of where its entities are written.
pub fn lower(file: &ast::File, geometry: &GeometryBytes) -> (Model, SourceMap, Vec<Diagnostic>) {
    lower_with(file, &mut FromBytes(geometry))
}

/// [`lower`], with the imports and plate validations asked of `geometry`
/// (which may answer them from a cache).
pub fn lower_with(
    file: &ast::File,
    geometry: &mut dyn GeometryStage,
) -> (Model, SourceMap, Vec<Diagnostic>) {
    let mut lw = Lowering {
        units: Units {
            length: LengthUnit::Mm,
        },
        diagnostics: Vec::new(),
        map: SourceMap::default(),
        geometry,
    };
    let statements = &file.statements;
    lw.units(statements);
    let tolerance = lw.tolerance(statements);
    let geometry_tolerance = GeometryTolerance {
        planarity: tolerance.planarity,
        angle: tolerance.angle,
    };
    let (mut scope, imports, mut plates, named_modules) =
        lw.declarations(file, &geometry_tolerance);
    lw.aliases(statements, &mut scope, &imports, &mut plates);

    // The sequence and its modules.
    let sequence_stmt = lw.sequence_statement(statements);
    let (sequence, module_spans, seq_diags) = sequence::build(
        &scope,
        &imports,
        &plates,
        &lw.map.plates,
        &named_modules,
        sequence_stmt,
    );
    lw.map.modules = module_spans;
    lw.diagnostics.extend(seq_diags);

    // Joints, contacts, machine, robot, output.
    let joint_defaults = lw.joint_defaults(statements);
    let contacts = lw.contacts(statements, &scope, &imports, &plates);
    let machine = lw.machine(statements, &scope, &imports, &plates);
    let robot = lw.robot(statements);
    let output = lw
        .once_any(statements, "output", |s| match s {
            Statement::Output { path, span } => Some((path, (), *span)),
            _ => None,
        })
        .and_then(|(path, _, _)| lw.output(path));
    let _ = settings::DEFAULT_PLANARITY;

    lw.map.names = refs::occurrences(file, scope, &imports, &plates);
    lw.map.args = arguments(&file.statements);
    let model = Model {
        units: lw.units.length,
        tolerance,
        imports,
        plates,
        sequence,
        joint_defaults,
        contacts,
        machine,
        robot,
        output,
    };
    (model, lw.map, lw.diagnostics)
}

impl Lowering<'_> {
    /// `units`: at most once, before any length.
    fn units(&mut self, statements: &[Statement]) {
        let mut units_seen: Option<Span> = None;
        for (i, s) in statements.iter().enumerate() {
            let Statement::Units { unit, span } = s else {
                continue;
            };
            if let Some(first) = units_seen {
                self.diagnostics.push(
                    Diagnostic::error(code::UNITS_MISPLACED, *span, "`units` is given twice")
                        .with_label("second `units`")
                        .with_related(first, "first given here"),
                );
                continue;
            }
            units_seen = Some(*span);
            match LengthUnit::from_name(&unit.name) {
                Some(u) => self.units.length = u,
                None => self.diagnostics.push(
                    Diagnostic::error(
                        code::OUT_OF_RANGE,
                        unit.span,
                        format!("`{}` is not a length unit", unit.name),
                    )
                    .with_label("expected `mm`, `cm` or `m`"),
                ),
            }
            if let Some(before) = statements[..i].iter().find(|s| writes_number(s)) {
                self.diagnostics.push(
                    Diagnostic::error(
                        code::UNITS_MISPLACED,
                        *span,
                        "`units` comes after a statement that already wrote numbers",
                    )
                    .with_label("too late")
                    .with_related(before.span(), "numbers written here")
                    .with_note("move `units` to the top of the file"),
                );
            }
        }
    }

    /// Pass 1: imports and inline plates, in declaration order, and named
    /// modules; the scope of their names (declarations that failed to
    /// parse still claim theirs).
    fn declarations<'f>(
        &mut self,
        file: &'f ast::File,
        geometry_tolerance: &GeometryTolerance,
    ) -> (Scope, Vec<Import>, Vec<Plate>, Vec<NamedModuleDecl<'f>>) {
        let statements = &file.statements;
        let mut scope = Scope::default();
        let mut imports: Vec<Import> = Vec::new();
        let mut plates: Vec<Plate> = Vec::new();
        let mut named_modules: Vec<NamedModuleDecl<'_>> = Vec::new();
        for s in statements {
            match s {
                Statement::Import {
                    path, name, args, ..
                } => {
                    let index = imports.len();
                    // A duplicate name: the file is still read so that its own
                    // errors show, but its plates join no model (nothing can
                    // refer to them, and 400 copies of one file would each be
                    // solved: 58 s and 2.4 GB in issue 14).
                    let declared = self.declare(&mut scope, name, Symbol::Import(index));
                    let broken = self.import(
                        path,
                        name,
                        args.as_ref(),
                        geometry_tolerance,
                        declared.then_some(&mut plates),
                        &mut imports,
                    );
                    scope.broken_imports.push(broken);
                }
                Statement::Plate {
                    name,
                    value: PlateExpr::Call(call),
                    ..
                } => {
                    let id = plates.len();
                    let declared = self.declare(&mut scope, name, Symbol::Plate(id));
                    let geometry = self.inline_plate(&name.name, call, geometry_tolerance);
                    if !declared {
                        // Checked for its own errors, but a plate whose name is
                        // taken is no plate of the model (see imports above).
                        continue;
                    }
                    plates.push(Plate {
                        name: name.name.clone(),
                        origin: PlateOrigin::Inline,
                        geometry,
                    });
                    self.map.plates.push(PlateSpans {
                        decl: name.span,
                        alias: None,
                    });
                }
                Statement::Module {
                    name, auto, items, ..
                } => {
                    let index = named_modules.len();
                    if self.declare(&mut scope, name, Symbol::Module(index)) {
                        named_modules.push(NamedModuleDecl {
                            name: &name.name,
                            name_span: name.span,
                            auto: *auto,
                            items,
                        });
                    }
                }
                _ => {}
            }
        }

        // Declarations that failed to parse still claim their names.
        for ident in &file.unparsed_names {
            scope
                .symbols
                .entry(ident.name.clone())
                .or_insert((Symbol::Unparsed, ident.span));
        }
        (scope, imports, plates, named_modules)
    }

    /// Pass 2: aliases (they may refer to imports declared after them).
    fn aliases(
        &mut self,
        statements: &[Statement],
        scope: &mut Scope,
        imports: &[Import],
        plates: &mut [Plate],
    ) {
        let mut aliased: BTreeMap<PlateId, Span> = BTreeMap::new();
        for s in statements {
            let Statement::Plate {
                name,
                value: PlateExpr::Ref(r),
                ..
            } = s
            else {
                continue;
            };
            match scope.resolve(r, imports, plates, false, false) {
                Ok(Target::Plates(ps)) if ps.len() == 1 => {
                    let p = ps[0];
                    if let Some(first) = aliased.get(&p) {
                        self.diagnostics.push(
                            Diagnostic::error(
                                code::DUPLICATE_NAME,
                                name.span,
                                format!("plate `{}` already has a name", plates[p].name),
                            )
                            .with_label("second name")
                            .with_related(*first, "named here"),
                        );
                        continue;
                    }
                    if !matches!(plates[p].origin, PlateOrigin::Import { .. }) {
                        self.diagnostics.push(
                            Diagnostic::error(
                                code::DUPLICATE_NAME,
                                r.span(),
                                format!("`{}` is already a plate name", plates[p].name),
                            )
                            .with_label("an alias names an imported plate")
                            .with_note("use the existing name instead of a second one"),
                        );
                        continue;
                    }
                    if self.declare(scope, name, Symbol::Plate(p)) {
                        aliased.insert(p, name.span);
                        plates[p].name = name.name.clone();
                        self.map.plates[p].alias = Some(name.span);
                    }
                }
                Ok(_) => {}
                Err(Some(d)) => self.diagnostics.push(d),
                Err(None) => {}
            }
        }
    }

    /// The `sequence` statement (at most one).
    fn sequence_statement<'f>(&mut self, statements: &'f [Statement]) -> Option<SequenceDecl<'f>> {
        let mut sequence_stmt = None;
        for s in statements {
            if let Statement::Sequence { auto, items, span } = s {
                let decl = SequenceDecl {
                    auto: *auto,
                    items: items.as_ref(),
                };
                match sequence_stmt {
                    None => sequence_stmt = Some((decl, *span)),
                    Some((_, first)) => self.diagnostics.push(
                        Diagnostic::error(
                            code::DUPLICATE_STATEMENT,
                            *span,
                            "`sequence` is given twice",
                        )
                        .with_label("second sequence")
                        .with_related(first, "first given here")
                        .with_note("the model has one assembly sequence; merge the two"),
                    ),
                }
            }
        }
        sequence_stmt.map(|(decl, _)| decl)
    }

    /// The `machine` statement (at most one), with its plates to flip.
    fn machine(
        &mut self,
        statements: &[Statement],
        scope: &Scope,
        imports: &[Import],
        plates: &[Plate],
    ) -> Option<Machine> {
        let machine = self.once_any(statements, "machine", |s| match s {
            Statement::Machine { name, args, span } => Some((name, args, *span)),
            _ => None,
        });
        machine.map(|(name, args, span)| {
            let (c, spans) = params::check(
                args,
                settings::MACHINE,
                0,
                "machine",
                &self.units,
                &mut self.diagnostics,
            );
            let mut machine = Machine::from_checked(name.name.clone(), &c);
            self.map.machine = Some(span);
            for name in ["axes", "post", "tool"] {
                if let Some(&s) = spans.get(name) {
                    self.map.machine_args.insert(name, s);
                }
            }
            machine.flip = flip_plates(&c, scope, imports, plates, &mut self.diagnostics);
            machine
        })
    }

    /// The `robot` statement (at most one).
    fn robot(&mut self, statements: &[Statement]) -> Option<Robot> {
        let robot = self.once_any(statements, "robot", |s| match s {
            Statement::Robot { name, args, span } => Some((name, args, *span)),
            _ => None,
        });
        robot.map(|(name, args, span)| {
            let (c, _) = params::check(
                args,
                settings::ROBOT,
                0,
                "robot",
                &self.units,
                &mut self.diagnostics,
            );
            self.map.robot = Some(span);
            self.map.robot_modules = c
                .names("modules")
                .map_or_else(Vec::new, |names| names.iter().map(|(_, s)| *s).collect());
            Robot::from_checked(name.name.clone(), &c)
        })
    }
}

impl Lowering<'_> {
    /// Declares a top-level name; reports a duplicate and returns false.
    fn declare(&mut self, scope: &mut Scope, name: &ast::Ident, symbol: Symbol) -> bool {
        if let Some((other, first)) = scope.symbols.get(&name.name) {
            self.diagnostics.push(
                Diagnostic::error(
                    code::DUPLICATE_NAME,
                    name.span,
                    format!("`{}` is declared twice", name.name),
                )
                .with_label(format!("this {} …", symbol.kind()))
                .with_related(*first, format!("… has the name of this {}", other.kind()))
                .with_note("every plate, module and import needs its own name"),
            );
            return false;
        }
        scope.symbols.insert(name.name.clone(), (symbol, name.span));
        true
    }

    /// The first statement selected by `pick`; later ones are duplicates.
    fn once_any<'s, T, U>(
        &mut self,
        statements: &'s [Statement],
        what: &str,
        pick: impl Fn(&'s Statement) -> Option<(T, U, Span)>,
    ) -> Option<(T, U, Span)> {
        let mut first: Option<(T, U, Span)> = None;
        for s in statements {
            if let Some(found) = pick(s) {
                match &first {
                    None => first = Some(found),
                    Some((_, _, span)) => self.diagnostics.push(
                        Diagnostic::error(
                            code::DUPLICATE_STATEMENT,
                            found.2,
                            format!("`{what}` is given twice"),
                        )
                        .with_label(format!("second `{what}`"))
                        .with_related(*span, "first given here"),
                    ),
                }
            }
        }
        first
    }

    fn tolerance(&mut self, statements: &[Statement]) -> Tolerance {
        let mut tol = Tolerance::default();
        let picked = self.once_any(statements, "tolerance", |s| match s {
            Statement::Tolerance { args, span } => Some((args, (), *span)),
            _ => None,
        });
        let Some((args, _, _)) = picked else {
            return tol;
        };
        let mut diags = Vec::new();
        let (c, _) = params::check(
            args,
            settings::TOLERANCE,
            0,
            "tolerance",
            &self.units,
            &mut diags,
        );
        for d in &mut diags {
            if d.code == code::UNKNOWN_PARAMETER {
                d.code = code::UNKNOWN_TOLERANCE;
            }
        }
        self.diagnostics.extend(diags);
        tol.distance = c.number_or("distance", tol.distance);
        tol.angle = c.number_or("angle", tol.angle);
        // `area` is in the square of the file unit (LANGUAGE.md).
        if let Some(a) = c.number("area") {
            tol.area = a * self.units.length.to_mm().powi(2);
        }
        tol.planarity = c.number_or("planarity", tol.planarity);
        tol
    }

    /// Loads one import, its plates into `plates` (`None` for an import
    /// whose name is taken: its file is checked, its plates dropped);
    /// returns whether it is broken (no plates to refer to).
    fn import(
        &mut self,
        path: &ast::StringLit,
        name: &ast::Ident,
        args: Option<&Args>,
        tol: &GeometryTolerance,
        plates: Option<&mut Vec<Plate>>,
        imports: &mut Vec<Import>,
    ) -> bool {
        let scale = self.import_scale(args);
        let index = imports.len();
        imports.push(Import {
            name: name.name.clone(),
            path: path.value.clone(),
            plates: Vec::new(),
        });
        self.map.imports.push((name.span, path.span));
        let Some(raw) = self.read_import(path, scale, tol) else {
            return true;
        };
        // `None`: the import's name is a duplicate, its plates join no model.
        let Some(plates) = plates else {
            return true;
        };
        let mut invalid = 0usize;
        let mut beams: Vec<String> = Vec::new();
        for (i, r) in raw.iter().enumerate() {
            let plate_name = match &r.id {
                Some(id) => format!("{}.{id}", name.name),
                None => format!("{}.{i}", name.name),
            };
            let checked = match &r.loops {
                Ok(l) => self.geometry.validate(&plate_name, l, tol),
                Err(e) => Err(e.clone()),
            };
            let geometry = match checked {
                Ok(g) => {
                    if let Some((side, larger)) = larger_side(&g) {
                        beams.push(format!("`{plate_name}` (side {side}, {larger:.1}% larger)"));
                    }
                    Some(g)
                }
                Err(e) => {
                    invalid += 1;
                    if invalid <= PLATE_ERRORS_PER_IMPORT {
                        let mut d = Diagnostic::error(e.code, path.span, e.message)
                            .with_label(format!("plate `{plate_name}` comes from here"));
                        for note in e.notes {
                            d = d.with_note(note);
                        }
                        if let Some(line) = r.line {
                            d = d.with_note(format!(
                                "the plate starts at line {line} of `{}`",
                                path.value
                            ));
                        }
                        self.diagnostics.push(d);
                    }
                    None
                }
            };
            let id = plates.len();
            imports[index].plates.push(id);
            plates.push(Plate {
                name: plate_name,
                origin: PlateOrigin::Import {
                    import: index,
                    index: i,
                    id: r.id.clone(),
                    line: r.line,
                },
                geometry,
            });
            self.map.plates.push(PlateSpans {
                decl: path.span,
                alias: None,
            });
        }
        self.import_warnings(path, &beams, invalid);
        false
    }

    /// The length unit of an `import`'s coordinates, as a scale to mm: its
    /// `units:`, or the file's.
    fn import_scale(&mut self, args: Option<&Args>) -> f64 {
        let mut scale = self.units.length.to_mm();
        if let Some(args) = args {
            for a in &args.positional {
                self.diagnostics.push(
                    Diagnostic::error(
                        code::UNKNOWN_PARAMETER,
                        a.span(),
                        "unexpected value without a name",
                    )
                    .with_label("`import` takes `units: mm|cm|m`"),
                );
            }
            for a in &args.named {
                if a.key.name != "units" {
                    let mut d = Diagnostic::error(
                        code::UNKNOWN_PARAMETER,
                        a.key.span,
                        format!("`import` has no parameter `{}`", a.key.name),
                    )
                    .with_label("expected `units`");
                    if suggest(&a.key.name, ["units"]).is_some() {
                        d = d.with_note("did you mean `units`?");
                    }
                    self.diagnostics.push(d);
                    continue;
                }
                match self
                    .units
                    .choice(&a.value, &["mm", "cm", "m"], "length unit")
                {
                    Ok(u) => scale = LengthUnit::from_name(u).map_or(1.0, LengthUnit::to_mm),
                    Err(d) => self.diagnostics.push(d),
                }
            }
        }
        scale
    }

    /// The plates of an imported file, unvalidated; `None` (with the
    /// error) when its format is unknown or it cannot be read.
    fn read_import(
        &mut self,
        path: &ast::StringLit,
        scale: f64,
        tol: &GeometryTolerance,
    ) -> Option<Arc<Vec<RawPlate>>> {
        let Some(format) = Format::from_path(&path.value) else {
            self.diagnostics.push(
                Diagnostic::error(
                    code::UNSUPPORTED_FORMAT,
                    path.span,
                    format!("platesd cannot read `{}`", path.value),
                )
                .with_label("unknown geometry format")
                .with_note("use a `.xml` (polyline pairs), `.obj` or `.json` file"),
            );
            return None;
        };
        match self.geometry.import(&path.value, format, scale, tol) {
            Imported::Plates(raw) => Some(raw),
            Imported::Unreadable(reason) => {
                let (code, reason) = code::split_reason(&reason, code::GEOMETRY_UNREADABLE);
                self.diagnostics.push(
                    Diagnostic::error(
                        code,
                        path.span,
                        format!("cannot read `{}`: {reason}", path.value),
                    )
                    .with_label("imported here")
                    .with_note("the path is relative to the `.plates` file"),
                );
                None
            }
            Imported::NotLoaded => {
                self.diagnostics.push(
                    Diagnostic::error(
                        code::GEOMETRY_UNREADABLE,
                        path.span,
                        format!("`{}` was not loaded", path.value),
                    )
                    .with_label("imported here"),
                );
                None
            }
            Imported::Failed(e) => {
                let at = match (e.line, e.column) {
                    (Some(l), Some(c)) => format!(" (line {l}, column {c})"),
                    (Some(l), None) => format!(" (line {l})"),
                    _ => String::new(),
                };
                self.diagnostics.push(
                    Diagnostic::error(
                        e.code,
                        path.span,
                        format!("`{}`: {}{at}", path.value, e.message),
                    )
                    .with_label("imported here"),
                );
                None
            }
        }
    }

    /// The import's summaries: plates more like beams (P0410), and the
    /// invalid plates beyond those shown (P0108).
    fn import_warnings(&mut self, path: &ast::StringLit, beams: &[String], invalid: usize) {
        if !beams.is_empty() {
            const SHOWN: usize = 5;
            let more = beams.len().saturating_sub(SHOWN);
            let mut listed = beams[..beams.len().min(SHOWN)].join(", ");
            if more > 0 {
                listed.push_str(&format!(" and {more} more"));
            }
            self.diagnostics.push(
                Diagnostic::warning(
                    code::SIDE_LARGER_THAN_FACE,
                    path.span,
                    format!(
                        "{} {} of `{}` {}: {listed}",
                        beams.len(),
                        if beams.len() == 1 { "plate" } else { "plates" },
                        path.value,
                        if beams.len() == 1 {
                            "has a side larger than its top face"
                        } else {
                            "have a side larger than their top face"
                        },
                    ),
                )
                .with_label("imported here")
                .with_note("a plate's top and bottom are its two largest faces (paper, section 3.1); these are more like beams"),
            );
        }
        if invalid > PLATE_ERRORS_PER_IMPORT {
            self.diagnostics.push(
                Diagnostic::error(
                    code::TOO_MANY_ERRORS,
                    path.span,
                    format!(
                        "{} more invalid plates in `{}` are not shown",
                        invalid - PLATE_ERRORS_PER_IMPORT,
                        path.value
                    ),
                )
                .with_label("imported here"),
            );
        }
    }

    fn inline_plate(
        &mut self,
        name: &str,
        call: &Call,
        tol: &GeometryTolerance,
    ) -> Option<PlateGeometry> {
        let form = call.name.name.as_str();
        let (schema, required): (&[params::Param], &[&str]) = match form {
            "extrude" => (EXTRUDE, &["outline", "thickness"]),
            "loft" => (LOFT, &["top", "bottom"]),
            other => {
                let mut d = Diagnostic::error(
                    code::UNKNOWN_NAME,
                    call.name.span,
                    format!("`{other}` is not a way to make a plate"),
                )
                .with_label("expected `extrude(…)` or `loft(…)`, or the name of an imported plate");
                if let Some(s) = suggest(other, ["extrude", "loft"]) {
                    d = d.with_note(format!("did you mean `{s}`?"));
                }
                self.diagnostics.push(d);
                return None;
            }
        };
        let empty = Args::default();
        let args = call.args.as_ref().unwrap_or(&empty);
        let before = self.diagnostics.len();
        let (c, _) = params::check(args, schema, 0, form, &self.units, &mut self.diagnostics);
        if form == "extrude" {
            negative_thickness_hint(args, &mut self.diagnostics[before..]);
        }
        if !require(&c, required, form, call.name.span, &mut self.diagnostics)
            || self.diagnostics.len() > before
        {
            return None;
        }
        let loops: Result<Loops, _> = match form {
            "extrude" => plate::extrude(
                c.points("outline").unwrap_or_default(),
                c.number_or("thickness", 0.0),
                c.loops("holes").unwrap_or_default(),
            ),
            _ => Ok(plate::loft(
                c.points("top").unwrap_or_default().to_vec(),
                c.points("bottom").unwrap_or_default().to_vec(),
            )),
        };
        match loops.and_then(|l| self.geometry.validate(name, &l, tol)) {
            Ok(g) => {
                if let Some((side, larger)) = larger_side(&g) {
                    self.diagnostics.push(
                        Diagnostic::warning(
                            code::SIDE_LARGER_THAN_FACE,
                            call.name.span,
                            format!("side {side} of `{name}` is {larger:.1}% larger than its top face"),
                        )
                        .with_label(format!("plate `{name}` is made here"))
                        .with_note("a plate's top and bottom are its two largest faces (paper, section 3.1): is the outline a side of the intended plate?"),
                    );
                }
                Some(g)
            }
            Err(e) => {
                let mut d = Diagnostic::error(e.code, call.span, e.message)
                    .with_label(format!("plate `{name}` is made here"));
                for note in e.notes {
                    d = d.with_note(note);
                }
                self.diagnostics.push(d);
                None
            }
        }
    }

    /// A joint call checked against its schema, and where its arguments
    /// are written.
    fn joint(&mut self, call: &Call) -> Option<(Joint, ArgSpans)> {
        let Some(kind) = JointKind::from_name(&call.name.name) else {
            let names: Vec<&str> = JointKind::ALL.iter().map(|j| j.as_str()).collect();
            let mut d = Diagnostic::error(
                code::UNKNOWN_JOINT,
                call.name.span,
                format!("there is no joint called `{}`", call.name.name),
            )
            .with_label(format!("expected {}", list_names(&names)));
            if let Some(s) = suggest(&call.name.name, names.iter().copied()) {
                d = d.with_note(format!("did you mean `{s}`?"));
            }
            self.diagnostics.push(d);
            return None;
        };
        let empty = Args::default();
        let args = call.args.as_ref().unwrap_or(&empty);
        let (c, spans) = params::check(
            args,
            kind.schema(),
            0,
            kind.as_str(),
            &self.units,
            &mut self.diagnostics,
        );
        Some((Joint { kind, args: c }, spans))
    }

    fn joint_defaults(&mut self, statements: &[Statement]) -> BTreeMap<ContactType, JointDefault> {
        let mut out: BTreeMap<ContactType, JointDefault> = BTreeMap::new();
        for s in statements {
            let Statement::Joints { entries, .. } = s else {
                continue;
            };
            for e in entries {
                let Some(t) = ContactType::from_name(&e.contact_type.name) else {
                    let names: Vec<&str> = ContactType::ALL.iter().map(|t| t.as_str()).collect();
                    let mut d = Diagnostic::error(
                        code::UNKNOWN_CONTACT_TYPE,
                        e.contact_type.span,
                        format!("`{}` is not a contact type", e.contact_type.name),
                    )
                    .with_label(format!("expected {}", list_names(&names)));
                    if let Some(s) = suggest(&e.contact_type.name, names.iter().copied()) {
                        d = d.with_note(format!("did you mean `{s}`?"));
                    }
                    self.diagnostics.push(d);
                    continue;
                };
                let Some((joint, spans)) = self.joint(&e.joint) else {
                    continue;
                };
                if joint.kind.contact_type() != t {
                    self.diagnostics.push(
                        Diagnostic::error(
                            code::JOINT_TYPE_MISMATCH,
                            e.joint.name.span,
                            format!(
                                "a `{}` joint cannot join plates in `{}` contact",
                                joint.kind.as_str(),
                                t.as_str()
                            ),
                        )
                        .with_label(format!(
                            "`{}` is made for `{}` contacts",
                            joint.kind.as_str(),
                            joint.kind.contact_type().as_str()
                        ))
                        .with_note(format!(
                            "the joint for `{}` is `{}`",
                            t.as_str(),
                            t.default_joint().as_str()
                        )),
                    );
                    continue;
                }
                if let Some(first) = out
                    .contains_key(&t)
                    .then(|| self.map.span(Locus::JointDefault(t)))
                {
                    self.diagnostics.push(
                        Diagnostic::error(
                            code::DUPLICATE_STATEMENT,
                            e.contact_type.span,
                            format!("the default joint of `{}` is given twice", t.as_str()),
                        )
                        .with_label("second default")
                        .with_related(first, "first given here"),
                    );
                    continue;
                }
                out.insert(t, JointDefault { joint });
                self.map.joint_defaults.insert(t, e.span);
                for (name, span) in spans {
                    self.map
                        .joint_args
                        .insert((ArgOwner::Default(t), name), span);
                }
            }
        }
        out
    }

    fn constraint(&mut self, call: &Call) -> Option<Constraint> {
        let form = call.name.name.as_str();
        let empty = Args::default();
        let args = call.args.as_ref().unwrap_or(&empty);
        let before = self.diagnostics.len();
        let (schema, positional, required): (&[params::Param], usize, &[&str]) = match form {
            "cone" => (settings::CONE, 2, &["axis", "angle"]),
            "direction" => (settings::DIRECTION, 1, &["vector"]),
            other => {
                let mut d = Diagnostic::error(
                    code::BAD_CONSTRAINT,
                    call.name.span,
                    format!("`{other}` is not an insertion constraint"),
                )
                .with_label("expected `cone(AXIS, HALF_ANGLE)` or `direction(V)`");
                if let Some(s) = suggest(other, ["cone", "direction"]) {
                    d = d.with_note(format!("did you mean `{s}`?"));
                }
                self.diagnostics.push(d);
                return None;
            }
        };
        let (c, spans) = params::check(
            args,
            schema,
            positional,
            form,
            &self.units,
            &mut self.diagnostics,
        );
        if !require(&c, required, form, call.name.span, &mut self.diagnostics)
            || self.diagnostics.len() > before
        {
            return None;
        }
        let key = if form == "cone" { "axis" } else { "vector" };
        let v = c.vector(key)?;
        // Scaled by its largest component first, so that the norm of
        // `(1e308, 1e308, 1e308)` does not overflow into "no direction".
        let largest = v.amax();
        let scaled = if largest > 0.0 { v / largest } else { v };
        let norm = largest * scaled.norm();
        if norm.is_nan() || norm <= 1e-12 {
            self.diagnostics.push(
                Diagnostic::error(
                    code::BAD_CONSTRAINT,
                    spans.get(key).copied().unwrap_or(call.span),
                    "the zero vector has no direction",
                )
                .with_label("expected a non-zero vector"),
            );
            return None;
        }
        let unit = scaled / scaled.norm();
        Some(match form {
            "cone" => Constraint::Cone {
                axis: unit,
                half_angle: c.number_or("angle", 0.0),
            },
            _ => Constraint::Direction(unit),
        })
    }

    fn contacts(
        &mut self,
        statements: &[Statement],
        scope: &Scope,
        imports: &[Import],
        plates: &[Plate],
    ) -> Vec<ContactDecl> {
        let mut out = Vec::new();
        let mut pairs: BTreeMap<(PlateId, PlateId), Span> = BTreeMap::new();
        for s in statements {
            let Statement::Contact { a, b, spec, span } = s else {
                continue;
            };
            let resolve = |r: &ast::PlateRef, this: &mut Self| match scope
                .resolve(r, imports, plates, false, false)
            {
                Ok(Target::Plates(ps)) if ps.len() == 1 => Some(ps[0]),
                Ok(_) => None,
                Err(Some(d)) => {
                    this.diagnostics.push(d);
                    None
                }
                Err(None) => None,
            };
            let pa = resolve(a, self);
            let pb = resolve(b, self);
            let action = self.contact_action(spec);
            let (Some(pa), Some(pb)) = (pa, pb) else {
                continue;
            };
            if pa == pb {
                self.diagnostics.push(
                    Diagnostic::error(
                        code::DUPLICATE_CONTACT,
                        a.span().to(b.span()),
                        format!(
                            "a contact joins two plates, here `{}` twice",
                            plates[pa].name
                        ),
                    )
                    .with_label("the same plate"),
                );
                continue;
            }
            let key = (pa.min(pb), pa.max(pb));
            if let Some(first) = pairs.get(&key) {
                self.diagnostics.push(
                    Diagnostic::error(
                        code::DUPLICATE_CONTACT,
                        *span,
                        format!(
                            "the contact ({}, {}) is given twice",
                            plates[key.0].name, plates[key.1].name
                        ),
                    )
                    .with_label("second statement")
                    .with_related(*first, "first given here")
                    .with_note("merge them into one `contact` statement"),
                );
                continue;
            }
            pairs.insert(key, *span);
            if let Some((action, args, insertion)) = action {
                let joint_span = contact_joint_span(spec);
                let i = out.len();
                out.push(ContactDecl {
                    a: pa,
                    b: pb,
                    action,
                });
                self.map.contacts.push(ContactSpans {
                    statement: *span,
                    joint: joint_span,
                    insertion,
                });
                for (name, span) in args {
                    self.map
                        .joint_args
                        .insert((ArgOwner::Contact(i), name), span);
                }
            }
        }
        out
    }

    /// A `contact` statement's joint and insertion constraint, the spans of
    /// the joint's arguments and of the insertion, or `None` after an error
    /// in them.
    fn contact_action(
        &mut self,
        spec: &ContactSpec,
    ) -> Option<(ContactAction, ArgSpans, Option<Span>)> {
        match spec {
            ContactSpec::None(_) => Some((ContactAction::Discard, ArgSpans::new(), None)),
            ContactSpec::Joint { joint, insertion } => {
                let j = match joint {
                    JointSpec::Default(_) => Ok(None),
                    JointSpec::Joint(call) => self.joint(call).map(Some).ok_or(()),
                };
                let ins = insertion.as_ref().map(|c| (self.constraint(c), c.span));
                match (j, ins) {
                    (Ok(joint), None) => Some((joint, None)),
                    (Ok(joint), Some((Some(c), sp))) => Some((joint, Some((c, sp)))),
                    _ => None,
                }
                .map(|(joint, insertion)| {
                    let (joint, spans) = joint.unzip();
                    (
                        ContactAction::Keep {
                            joint,
                            insertion: insertion.map(|(c, _)| c),
                        },
                        spans.unwrap_or_default(),
                        insertion.map(|(_, s)| s),
                    )
                })
            }
        }
    }

    fn output(&mut self, path: &ast::StringLit) -> Option<String> {
        let p = path.value.trim();
        if p.is_empty() {
            self.diagnostics.push(
                Diagnostic::error(
                    code::OUT_OF_RANGE,
                    path.span,
                    "the output directory is empty",
                )
                .with_label("expected a directory, e.g. `\"build\"`"),
            );
            return None;
        }
        Some(p.to_string())
    }
}

/// The argument index of `statements`: the named arguments of the forms
/// the editor answers for whose key is a parameter of the form, in source
/// order.
fn arguments(statements: &[Statement]) -> Vec<Argument> {
    let mut out = Vec::new();
    let mut args = |form: &str, a: Option<&Args>| {
        let (Some(a), Some((form, schema))) = (a, form_and_schema(form)) else {
            return;
        };
        for arg in &a.named {
            let Some(param) = schema.iter().find(|p| p.name == arg.key.name) else {
                continue;
            };
            out.push(Argument {
                span: arg.span,
                key: arg.key.span,
                form,
                param: param.name,
                name: match &arg.value {
                    Value::Ident(v) => Some((v.name.clone(), v.span)),
                    _ => None,
                },
            });
        }
    };
    for s in statements {
        match s {
            Statement::Plate {
                value: PlateExpr::Call(c),
                ..
            } => args(&c.name.name, c.args.as_ref()),
            Statement::Tolerance { args: a, .. } => args("tolerance", Some(a)),
            Statement::Machine { args: a, .. } => args("machine", Some(a)),
            Statement::Robot { args: a, .. } => args("robot", Some(a)),
            Statement::Joints { entries, .. } => {
                for e in entries {
                    args(&e.joint.name.name, e.joint.args.as_ref());
                }
            }
            Statement::Contact {
                spec: ContactSpec::Joint { joint, insertion },
                ..
            } => {
                if let JointSpec::Joint(c) = joint {
                    args(&c.name.name, c.args.as_ref());
                }
                if let Some(c) = insertion {
                    args(&c.name.name, c.args.as_ref());
                }
            }
            _ => {}
        }
    }
    out.sort_by_key(|a| (a.span.start, a.span.end));
    out
}

const fn geo(
    name: &'static str,
    kind: crate::model::units::Kind,
    meaning: &'static str,
) -> params::Param {
    params::Param {
        name,
        kind,
        range: params::Range::Any,
        default: None,
        default_text: "required",
        symbol: "",
        meaning,
    }
}

/// `extrude(…)` keys.
pub const EXTRUDE: &[params::Param] = &[
    geo(
        "outline",
        crate::model::units::Kind::Points,
        "the bottom face's outline, a planar loop",
    ),
    params::Param {
        name: "thickness",
        kind: crate::model::units::Kind::Length,
        range: params::Range::Positive,
        default: None,
        default_text: "required",
        symbol: "",
        meaning: "distance from the bottom face to the top face, along the outline's right-hand normal",
    },
    params::Param {
        default_text: "[]",
        ..geo(
            "holes",
            crate::model::units::Kind::Loops,
            "through holes, each a planar loop in the outline's plane",
        )
    },
];

/// `loft(…)` keys.
pub const LOFT: &[params::Param] = &[
    geo(
        "top",
        crate::model::units::Kind::Points,
        "the top face's outline",
    ),
    geo(
        "bottom",
        crate::model::units::Kind::Points,
        "the bottom face's outline; `top[i]` joins `bottom[i]`",
    ),
];

/// The side of `g` larger than its top face, if any, and by how much (%).
/// The top face is measured by its outline, holes included, so that a plate
/// with a large opening is not taken for a beam.
/// Where a `contact` statement's joint is written (its `none` or
/// `default`, or the joint's name).
fn contact_joint_span(spec: &ContactSpec) -> Span {
    match spec {
        ContactSpec::None(s) => *s,
        ContactSpec::Joint {
            joint: JointSpec::Default(s),
            ..
        } => *s,
        ContactSpec::Joint {
            joint: JointSpec::Joint(call),
            ..
        } => call.name.span,
    }
}

fn larger_side(g: &PlateGeometry) -> Option<(usize, f64)> {
    let top = crate::geometry::polygon::newell_normal(&g.top).norm() / 2.0;
    let (side, area) = g.largest_side()?;
    // Within a millionth they are equal (a cube is a plate and a beam).
    (top > 0.0 && area > top * (1.0 + 1e-6)).then(|| (side, (area / top - 1.0) * 100.0))
}

/// The plates of `machine(flip: [...])`: names, or `"IMPORT.INDEX"` /
/// `"IMPORT.ID"` written as strings (a list value has no dotted form).
fn flip_plates(
    c: &params::Checked,
    scope: &Scope,
    imports: &[Import],
    plates: &[Plate],
    diagnostics: &mut Vec<Diagnostic>,
) -> Vec<usize> {
    let mut out = Vec::new();
    for (text, span) in c.plate_list("flip") {
        let ident = |name: &str| crate::syntax::ast::Ident {
            name: name.to_string(),
            span: *span,
        };
        let r = match text.split_once('.') {
            None => crate::syntax::ast::PlateRef::Name(ident(text)),
            Some((import, tail)) => match tail.parse::<u64>() {
                Ok(index) => crate::syntax::ast::PlateRef::Index {
                    import: ident(import),
                    index,
                    index_span: *span,
                    span: *span,
                },
                Err(_) => crate::syntax::ast::PlateRef::Id {
                    import: ident(import),
                    id: tail.to_string(),
                    id_span: *span,
                    span: *span,
                },
            },
        };
        match scope.resolve(&r, imports, plates, false, false) {
            Ok(Target::Plates(ps)) => out.extend(ps),
            Ok(_) => {}
            Err(Some(d)) => diagnostics.push(d),
            Err(None) => {}
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// A negative `thickness` of `extrude` is most often a plate meant to grow
/// to the other side of its outline: say how to get that.
fn negative_thickness_hint(args: &Args, found: &mut [Diagnostic]) {
    let negative = args.named.iter().find_map(|a| match &a.value {
        Value::Number(n) if a.key.name == "thickness" && n.value < 0.0 => Some(n.span),
        _ => None,
    });
    let Some(span) = negative else { return };
    for d in found
        .iter_mut()
        .filter(|d| d.code == code::OUT_OF_RANGE && d.span == span)
    {
        d.notes.push(
            "to make the plate grow to the other side of its outline, reverse the order of the outline's points \
             and give a positive thickness: `extrude` grows along the outline's right-hand normal"
                .into(),
        );
    }
}

mod patch;
pub use patch::{LoweredContact, contact_statement};

#[cfg(test)]
mod tests;
