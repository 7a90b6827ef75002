//! From one statement chunk to its syntax tree: the pest grammar, then a
//! walk over pest's pairs that builds [`ast`](super::ast) nodes with spans
//! in the whole source.

use pest::Parser;
use pest::iterators::Pair;

use crate::diagnostics::{Diagnostic, Span, code};
use crate::syntax::ast::*;
use crate::syntax::recover::Chunk;
use crate::syntax::{errors, lexical};

/// The grammar, `grammar/plates.pest`.
#[derive(pest_derive::Parser)]
#[grammar = "../grammar/plates.pest"]
pub(crate) struct Grammar;

/// Parses one chunk. Returns the statement if it is free of errors; every
/// error found goes to `diags` (a statement with an error is dropped whole,
/// so that lowering never sees a half-understood statement).
pub(crate) fn statement(
    source: &str,
    chunk: &Chunk,
    diags: &mut Vec<Diagnostic>,
) -> Option<Statement> {
    if let Some(d) = errors::not_a_statement(source, chunk) {
        diags.push(d);
        return None;
    }
    let text = &source[chunk.span.start..chunk.span.end];
    match Grammar::parse(Rule::chunk, text) {
        Ok(mut pairs) => {
            let pair = pairs
                .next()
                .and_then(|chunk| chunk.into_inner().next())
                .expect("grammar: a chunk holds one statement");
            let mut builder = Builder {
                offset: chunk.span.start,
                diags: Vec::new(),
            };
            let statement = builder.statement(pair);
            if builder.diags.is_empty() {
                Some(statement)
            } else {
                diags.append(&mut builder.diags);
                None
            }
        }
        Err(error) => {
            diags.push(errors::from_pest(&error, source, chunk));
            // A statement that is complete but for its `;` is still kept
            // (the error stands): otherwise every later use of the name it
            // declares would be reported as unknown too.
            if text.ends_with(';') || text.ends_with('}') {
                return None;
            }
            let terminated = format!("{text};");
            let pair = Grammar::parse(Rule::chunk, &terminated)
                .ok()?
                .next()
                .and_then(|chunk| chunk.into_inner().next())?;
            let mut builder = Builder {
                offset: chunk.span.start,
                diags: Vec::new(),
            };
            let mut statement = builder.statement(pair);
            // The statement's span must not cover the `;` that was added.
            clamp_end(&mut statement, chunk.span.end);
            builder.diags.is_empty().then_some(statement)
        }
    }
}

/// Ends a statement's span at `end` at the latest.
fn clamp_end(statement: &mut Statement, end: usize) {
    let span = statement.span_mut();
    span.end = span.end.min(end);
}

/// The name a statement declares, read from its first tokens, for a
/// statement that failed to parse: `plate NAME`, `module NAME`,
/// `import "…" as NAME`.
pub(crate) fn declared_name(source: &str, chunk: &Chunk) -> Option<crate::syntax::ast::Ident> {
    let text = &source[chunk.span.start..chunk.span.end];
    let is_ident_start = |c: char| c.is_ascii_alphabetic() || c == '_';
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    let word_at = |from: usize| -> Option<(usize, usize)> {
        let rest = &text[from..];
        let skip = rest.len() - rest.trim_start().len();
        let start = from + skip;
        let first = text[start..].chars().next()?;
        if !is_ident_start(first) {
            return None;
        }
        let len = text[start..]
            .find(|c: char| !is_ident(c))
            .unwrap_or(text.len() - start);
        Some((start, start + len))
    };
    let (k0, k1) = word_at(0)?;
    let name = match &text[k0..k1] {
        "plate" | "module" => word_at(k1)?,
        "import" => {
            let as_at = text.find(" as ")?;
            word_at(as_at + 4)?
        }
        _ => return None,
    };
    let word = &text[name.0..name.1];
    if crate::syntax::ast::KEYWORDS.contains(&word) {
        return None;
    }
    Some(crate::syntax::ast::Ident {
        name: word.to_string(),
        span: Span::new(chunk.span.start + name.0, chunk.span.start + name.1),
    })
}

/// Whether a rule is punctuation or a keyword that carries no information
/// once the statement has matched.
fn is_noise(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::semi
            | Rule::entry_semi
            | Rule::comma
            | Rule::colon
            | Rule::equals
            | Rule::dot
            | Rule::lparen
            | Rule::rparen
            | Rule::lbracket
            | Rule::rbracket
            | Rule::lbrace
            | Rule::rbrace
            | Rule::EOI
            | Rule::kw_units
            | Rule::kw_tolerance
            | Rule::kw_import
            | Rule::kw_as
            | Rule::kw_plate
            | Rule::kw_module
            | Rule::kw_sequence
            | Rule::kw_joints
            | Rule::kw_contact
            | Rule::kw_insertion
            | Rule::kw_machine
            | Rule::kw_robot
            | Rule::kw_output
    )
}

/// The children of a pair that carry information.
fn parts(pair: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> {
    pair.into_inner().filter(|p| !is_noise(p.as_rule()))
}

/// Builds nodes and collects the lexical errors found on the way.
struct Builder {
    /// Where the chunk starts in the source.
    offset: usize,
    diags: Vec<Diagnostic>,
}

impl Builder {
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        Span::new(self.offset + s.start(), self.offset + s.end())
    }

    fn ident(&self, pair: &Pair<'_, Rule>) -> Ident {
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(pair),
        }
    }

    fn statement(&mut self, pair: Pair<'_, Rule>) -> Statement {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut parts = parts(pair);
        let mut next = |what: &str| parts.next().unwrap_or_else(|| panic!("grammar: {what}"));
        match rule {
            Rule::units_stmt => Statement::Units {
                unit: self.ident(&next("`units` names a unit")),
                span,
            },
            Rule::tolerance_stmt => Statement::Tolerance {
                args: self.args(next("`tolerance` has arguments")),
                span,
            },
            Rule::import_stmt => {
                let path = self.string(next("`import` has a path"));
                let name = self.ident(&next("`import` has a name"));
                let args = parts.next().map(|a| self.args(a));
                Statement::Import {
                    path,
                    name,
                    args,
                    span,
                }
            }
            Rule::plate_stmt => {
                let name = self.ident(&next("`plate` has a name"));
                let value = next("`plate` has a value");
                let value = match value.as_rule() {
                    Rule::shape => PlateExpr::Call(self.call(value)),
                    _ => PlateExpr::Ref(self.plate_ref(value)),
                };
                Statement::Plate { name, value, span }
            }
            Rule::module_stmt => {
                let name = self.ident(&next("`module` has a name"));
                let mut list = next("`module` has a list");
                let mut auto = None;
                if list.as_rule() == Rule::kw_auto {
                    auto = Some(self.span(&list));
                    list = next("`module … = auto` has a list");
                }
                let items = self.item_list(list);
                Statement::Module {
                    name,
                    auto,
                    items,
                    span,
                }
            }
            Rule::sequence_stmt => {
                let first = next("`sequence` has `auto` or a list");
                let (auto, items) = if first.as_rule() == Rule::kw_auto {
                    (
                        Some(self.span(&first)),
                        parts.next().map(|l| self.item_list(l)),
                    )
                } else {
                    (None, Some(self.item_list(first)))
                };
                Statement::Sequence { auto, items, span }
            }
            Rule::joints_stmt => Statement::Joints {
                entries: parts.map(|e| self.joint_entry(e)).collect(),
                span,
            },
            Rule::contact_stmt => {
                let a = self.plate_ref(next("`contact` has a first plate"));
                let b = self.plate_ref(next("`contact` has a second plate"));
                let spec = self.contact_spec(next("`contact` has a spec"), parts.next());
                Statement::Contact { a, b, spec, span }
            }
            Rule::machine_stmt => Statement::Machine {
                name: self.ident(&next("`machine` has a name")),
                args: self.args(next("`machine` has arguments")),
                span,
            },
            Rule::robot_stmt => Statement::Robot {
                name: self.ident(&next("`robot` has a name")),
                args: self.args(next("`robot` has arguments")),
                span,
            },
            Rule::output_stmt => Statement::Output {
                path: self.string(next("`output` has a path")),
                span,
            },
            other => panic!("grammar: a statement is one of the statement rules, not {other:?}"),
        }
    }

    fn contact_spec(
        &mut self,
        first: Pair<'_, Rule>,
        insertion: Option<Pair<'_, Rule>>,
    ) -> ContactSpec {
        let joint = match first.as_rule() {
            Rule::kw_none => return ContactSpec::None(self.span(&first)),
            Rule::kw_default => JointSpec::Default(self.span(&first)),
            _ => JointSpec::Joint(self.call(first)),
        };
        ContactSpec::Joint {
            joint,
            insertion: insertion.map(|c| self.call(c)),
        }
    }

    fn joint_entry(&mut self, pair: Pair<'_, Rule>) -> JointDefault {
        let span = self.span(&pair);
        let mut parts = parts(pair);
        let contact_type = self.ident(
            &parts
                .next()
                .expect("grammar: a joint entry starts with a contact type"),
        );
        let joint = self.call(parts.next().expect("grammar: a joint entry has a joint"));
        JointDefault {
            contact_type,
            joint,
            span,
        }
    }

    /// `shape`, `joint`, `constraint` and value `call` pairs: a name, then
    /// arguments (optional for joints and constraints).
    fn call(&mut self, pair: Pair<'_, Rule>) -> Call {
        let mut parts = parts(pair);
        let name = self.ident(&parts.next().expect("grammar: a call starts with its name"));
        let args = parts.next().map(|a| self.args(a));
        // Not the pair's span: after a missing optional `(…)`, pest's span
        // includes the trivia it skipped looking for it.
        let span = name.span.to(args.as_ref().map_or(name.span, |a| a.span));
        Call { name, args, span }
    }

    fn args(&mut self, pair: Pair<'_, Rule>) -> Args {
        let mut args = Args {
            span: self.span(&pair),
            ..Args::default()
        };
        for arg in parts(pair) {
            let arg = arg
                .into_inner()
                .next()
                .expect("grammar: an argument is named or a value");
            if arg.as_rule() == Rule::named_arg {
                let span = self.span(&arg);
                let mut kv = parts(arg);
                let key = self.ident(&kv.next().expect("grammar: a named argument has a key"));
                let value = self.value(kv.next().expect("grammar: a named argument has a value"));
                args.named.push(NamedArg { key, value, span });
            } else {
                let value = self.value(arg);
                if let Some(first_named) = args.named.first() {
                    self.diags.push(
                        Diagnostic::error(
                            code::SYNTAX,
                            value.span(),
                            "positional argument after a named one",
                        )
                        .with_label("move this value before the named arguments")
                        .with_related(first_named.span, "the first named argument")
                        .with_note("write positional values first, e.g. `cone((0, 0, -1), 30deg)`"),
                    );
                }
                args.positional.push(value);
            }
        }
        args
    }

    fn value(&mut self, pair: Pair<'_, Rule>) -> Value {
        let pair = pair
            .into_inner()
            .next()
            .expect("grammar: a value has one form");
        let span = self.span(&pair);
        match pair.as_rule() {
            Rule::number => Value::Number(self.number(&pair)),
            Rule::string => Value::String(self.string(pair)),
            Rule::tuple => Value::Tuple(parts(pair).map(|v| self.value(v)).collect(), span),
            Rule::list => Value::List(parts(pair).map(|v| self.value(v)).collect(), span),
            Rule::call => Value::Call(self.call(pair)),
            _ => Value::Ident(self.ident(&pair)),
        }
    }

    fn number(&mut self, pair: &Pair<'_, Rule>) -> Number {
        let span = self.span(pair);
        let (value, unit) = lexical::number(pair.as_str(), span).unwrap_or_else(|d| {
            self.diags.push(*d);
            (0.0, None)
        });
        Number { value, unit, span }
    }

    fn string(&mut self, pair: Pair<'_, Rule>) -> StringLit {
        let span = self.span(&pair);
        StringLit {
            value: lexical::string(pair.as_str(), span, &mut self.diags),
            span,
        }
    }

    fn item_list(&mut self, pair: Pair<'_, Rule>) -> ItemList {
        let span = self.span(&pair);
        let items = parts(pair)
            .map(|item| match item.as_rule() {
                Rule::item_list => Item::List(self.item_list(item)),
                _ => Item::Ref(self.plate_ref(item)),
            })
            .collect();
        ItemList { items, span }
    }

    /// `plate_ref` and `item_ref` pairs.
    fn plate_ref(&mut self, pair: Pair<'_, Rule>) -> PlateRef {
        let mut parts = parts(pair);
        let name = self.ident(
            &parts
                .next()
                .expect("grammar: a plate reference starts with a name"),
        );
        let Some(tail) = parts.next() else {
            return PlateRef::Name(name);
        };
        let tail_span = self.span(&tail);
        let span = name.span.to(tail_span);
        match tail.as_rule() {
            Rule::ref_index => {
                let index = tail.as_str().parse::<u64>().unwrap_or_else(|_| {
                    self.diags.push(
                        Diagnostic::error(
                            code::BAD_NUMBER,
                            tail_span,
                            format!("the plate index `{}` is too large", tail.as_str()),
                        )
                        .with_label("does not fit in 64 bits")
                        .with_note("plate indices count the plates of the import from 0"),
                    );
                    0
                });
                PlateRef::Index {
                    import: name,
                    index,
                    index_span: tail_span,
                    span,
                }
            }
            Rule::ref_all => PlateRef::All { import: name, span },
            Rule::ref_string => {
                let lit = self.string(tail);
                PlateRef::Id {
                    import: name,
                    id: lit.value,
                    id_span: tail_span,
                    span,
                }
            }
            _ => PlateRef::Id {
                import: name,
                id: tail.as_str().to_string(),
                id_span: tail_span,
                span,
            },
        }
    }
}
