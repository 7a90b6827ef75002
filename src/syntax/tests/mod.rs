//! Tests of [`parse`](super::parse): every form of LANGUAGE.md (`forms`), the
//! errors (`errors`), and two helpers shared with the property tests: a
//! printer that renders a tree as canonical source, and a checker that every
//! node's span covers exactly its text.

mod errors;
mod forms;

use crate::diagnostics::{Diagnostic, Span};
use crate::syntax::ast::*;
use crate::syntax::{lexical, parse};

/// The LANGUAGE.md examples, verbatim.
pub(super) const BOX_EXAMPLE: &str = include_str!("../testdata/box.plates");
pub(super) const MINIMAL_EXAMPLE: &str = include_str!("../testdata/minimal.plates");

/// Parses `src`, asserting that it has no diagnostic and that every span is
/// exact; returns the statements rendered one per line.
pub(super) fn ok(src: &str) -> Vec<String> {
    let parsed = parse(src);
    assert_eq!(parsed.diagnostics, Vec::<Diagnostic>::new(), "in {src:?}");
    check_spans(src, &parsed.file);
    parsed.file.statements.iter().map(statement).collect()
}

/// The text of `span` in `src`.
pub(super) fn text(src: &str, span: Span) -> &str {
    &src[span.start..span.end]
}

/// The span of the `nth` occurrence (0-based) of `needle` in `src`.
pub(super) fn find(src: &str, needle: &str, nth: usize) -> Span {
    let start = src
        .match_indices(needle)
        .nth(nth)
        .map(|(i, _)| i)
        .unwrap_or_else(|| panic!("{needle:?} occurs fewer than {} times", nth + 1));
    Span::new(start, start + needle.len())
}

// ---- printer ---------------------------------------------------------------

pub(super) fn statement(s: &Statement) -> String {
    match s {
        Statement::Units { unit, .. } => format!("units {};", unit.name),
        Statement::Tolerance { args: a, .. } => format!("tolerance{};", args(a)),
        Statement::Import {
            path,
            name,
            args: a,
            ..
        } => {
            format!(
                "import {:?} as {}{};",
                path.value,
                name.name,
                a.as_ref().map(args).unwrap_or_default()
            )
        }
        Statement::Plate { name, value, .. } => {
            let value = match value {
                PlateExpr::Call(c) => call(c),
                PlateExpr::Ref(r) => plate_ref(r),
            };
            format!("plate {} = {value};", name.name)
        }
        Statement::Module {
            name,
            auto,
            items: i,
            ..
        } => format!(
            "module {} = {}{};",
            name.name,
            if auto.is_some() { "auto " } else { "" },
            items(i)
        ),
        Statement::Sequence { auto, items: i, .. } => match (auto, i) {
            (Some(_), Some(i)) => format!("sequence auto {};", items(i)),
            (Some(_), None) => "sequence auto;".to_string(),
            (None, Some(i)) => format!("sequence {};", items(i)),
            (None, None) => unreachable!("the grammar gives `sequence` `auto` or a list"),
        },
        Statement::Joints { entries, .. } => {
            let entries: Vec<String> = entries
                .iter()
                .map(|e| format!(" {}: {};", e.contact_type.name, call(&e.joint)))
                .collect();
            format!("joints {{{} }}", entries.concat())
        }
        Statement::Contact { a, b, spec, .. } => {
            let spec = match spec {
                ContactSpec::None(_) => "none".to_string(),
                ContactSpec::Joint { joint, insertion } => {
                    let joint = match joint {
                        JointSpec::Default(_) => "default".to_string(),
                        JointSpec::Joint(c) => call(c),
                    };
                    match insertion {
                        Some(c) => format!("{joint} insertion {}", call(c)),
                        None => joint,
                    }
                }
            };
            format!("contact({}, {}): {spec};", plate_ref(a), plate_ref(b))
        }
        Statement::Machine { name, args: a, .. } => format!("machine {}{};", name.name, args(a)),
        Statement::Robot { name, args: a, .. } => format!("robot {}{};", name.name, args(a)),
        Statement::Output { path, .. } => format!("output {:?};", path.value),
    }
}

fn call(c: &Call) -> String {
    format!(
        "{}{}",
        c.name.name,
        c.args.as_ref().map(args).unwrap_or_default()
    )
}

fn args(a: &Args) -> String {
    let mut parts: Vec<String> = a.positional.iter().map(value).collect();
    parts.extend(
        a.named
            .iter()
            .map(|n| format!("{}: {}", n.key.name, value(&n.value))),
    );
    format!("({})", parts.join(", "))
}

fn value(v: &Value) -> String {
    match v {
        Value::Number(n) => format!(
            "{}{}",
            n.value,
            n.unit.map(UnitSuffix::as_str).unwrap_or_default()
        ),
        Value::String(s) => format!("{:?}", s.value),
        Value::Ident(i) => i.name.clone(),
        Value::Tuple(vs, _) => format!("({})", vs.iter().map(value).collect::<Vec<_>>().join(", ")),
        Value::List(vs, _) => format!("[{}]", vs.iter().map(value).collect::<Vec<_>>().join(", ")),
        Value::Call(c) => call(c),
    }
}

fn plate_ref(r: &PlateRef) -> String {
    match r {
        PlateRef::Name(n) => n.name.clone(),
        PlateRef::Index { import, index, .. } => format!("{}.{index}", import.name),
        PlateRef::Id { import, id, .. } => format!("{}.{id:?}", import.name),
        PlateRef::All { import, .. } => format!("{}.*", import.name),
    }
}

fn items(l: &ItemList) -> String {
    let items: Vec<String> = l
        .items
        .iter()
        .map(|i| match i {
            Item::Ref(r) => plate_ref(r),
            Item::List(l) => items(l),
        })
        .collect();
    format!("[{}]", items.join(", "))
}

// ---- span checker ----------------------------------------------------------

/// Asserts that every node's span covers exactly the text of that node.
pub(super) fn check_spans(src: &str, file: &File) {
    let c = Checker { src };
    for s in &file.statements {
        c.statement(s);
    }
}

struct Checker<'a> {
    src: &'a str,
}

impl Checker<'_> {
    fn text(&self, span: Span) -> &str {
        assert!(
            span.start <= span.end && span.end <= self.src.len(),
            "span {span:?} out of the source"
        );
        text(self.src, span)
    }

    fn within(&self, outer: Span, inner: Span) {
        assert!(
            outer.start <= inner.start && inner.end <= outer.end,
            "{inner:?} is not inside {outer:?}"
        );
    }

    fn ident(&self, i: &Ident) {
        assert_eq!(self.text(i.span), i.name);
    }

    fn string(&self, s: &StringLit) {
        let t = self.text(s.span);
        assert!(
            t.len() >= 2 && t.starts_with('"') && t.ends_with('"'),
            "string span {t:?}"
        );
        assert_eq!(lexical::string(t, s.span, &mut Vec::new()), s.value);
    }

    fn statement(&self, s: &Statement) {
        let span = s.span();
        let t = self.text(span);
        let keyword = statement(s)
            .split([' ', '('])
            .next()
            .map(str::to_string)
            .unwrap_or_default();
        assert!(
            t.starts_with(&keyword),
            "{t:?} does not start with {keyword:?}"
        );
        let end = if matches!(s, Statement::Joints { .. }) {
            '}'
        } else {
            ';'
        };
        // A statement whose only error is a missing `;` is kept (and reported).
        let missing_semicolon = end == ';' && !self.src[span.end..].trim_start().starts_with(';');
        assert!(
            t.ends_with(end) || missing_semicolon,
            "{t:?} does not end with {end:?}"
        );
        match s {
            Statement::Units { unit, .. } => self.ident(unit),
            Statement::Tolerance { args, .. } => self.args(span, args),
            Statement::Import {
                path, name, args, ..
            } => {
                self.string(path);
                self.ident(name);
                if let Some(a) = args {
                    self.args(span, a);
                }
            }
            Statement::Plate { name, value, .. } => {
                self.ident(name);
                match value {
                    PlateExpr::Call(c) => self.call(span, c),
                    PlateExpr::Ref(r) => self.plate_ref(span, r),
                }
            }
            Statement::Module {
                name, auto, items, ..
            } => {
                self.ident(name);
                if let Some(auto) = auto {
                    self.within(span, *auto);
                }
                self.items(span, items);
            }
            Statement::Sequence { auto, items, .. } => {
                if let Some(auto) = auto {
                    self.within(span, *auto);
                }
                if let Some(items) = items {
                    self.items(span, items);
                }
            }
            Statement::Joints { entries, .. } => {
                for e in entries {
                    self.within(span, e.span);
                    assert_eq!(e.span.start, e.contact_type.span.start);
                    assert!(self.text(e.span).ends_with(';'));
                    self.ident(&e.contact_type);
                    self.call(e.span, &e.joint);
                }
            }
            Statement::Contact { a, b, spec, .. } => {
                self.plate_ref(span, a);
                self.plate_ref(span, b);
                match spec {
                    ContactSpec::None(s) => assert_eq!(self.text(*s), "none"),
                    ContactSpec::Joint { joint, insertion } => {
                        match joint {
                            JointSpec::Default(s) => assert_eq!(self.text(*s), "default"),
                            JointSpec::Joint(c) => self.call(span, c),
                        }
                        if let Some(c) = insertion {
                            self.call(span, c);
                        }
                    }
                }
            }
            Statement::Machine { name, args, .. } | Statement::Robot { name, args, .. } => {
                self.ident(name);
                self.args(span, args);
            }
            Statement::Output { path, .. } => self.string(path),
        }
    }

    fn call(&self, outer: Span, c: &Call) {
        self.within(outer, c.span);
        self.ident(&c.name);
        assert_eq!(c.span.start, c.name.span.start);
        match &c.args {
            Some(a) => {
                assert_eq!(c.span.end, a.span.end);
                self.args(c.span, a);
            }
            None => assert_eq!(c.span, c.name.span),
        }
    }

    fn args(&self, outer: Span, a: &Args) {
        self.within(outer, a.span);
        let t = self.text(a.span);
        assert!(t.starts_with('(') && t.ends_with(')'), "args span {t:?}");
        for v in &a.positional {
            self.value(a.span, v);
        }
        for n in &a.named {
            self.within(a.span, n.span);
            self.ident(&n.key);
            assert_eq!(n.span.start, n.key.span.start);
            assert_eq!(n.span.end, n.value.span().end);
            self.value(n.span, &n.value);
        }
    }

    fn value(&self, outer: Span, v: &Value) {
        self.within(outer, v.span());
        match v {
            Value::Number(n) => {
                let parsed = lexical::number(self.text(n.span), n.span).ok();
                assert_eq!(parsed, Some((n.value, n.unit)));
            }
            Value::String(s) => self.string(s),
            Value::Ident(i) => self.ident(i),
            Value::Tuple(vs, s) | Value::List(vs, s) => {
                let t = self.text(*s);
                let (open, close) = if matches!(v, Value::Tuple(..)) {
                    ('(', ')')
                } else {
                    ('[', ']')
                };
                assert!(t.starts_with(open) && t.ends_with(close), "{t:?}");
                for v in vs {
                    self.value(*s, v);
                }
            }
            Value::Call(c) => self.call(outer, c),
        }
    }

    fn items(&self, outer: Span, l: &ItemList) {
        self.within(outer, l.span);
        let t = self.text(l.span);
        assert!(t.starts_with('[') && t.ends_with(']'), "{t:?}");
        for i in &l.items {
            match i {
                Item::Ref(r) => self.plate_ref(l.span, r),
                Item::List(inner) => self.items(l.span, inner),
            }
        }
    }

    fn plate_ref(&self, outer: Span, r: &PlateRef) {
        self.within(outer, r.span());
        match r {
            PlateRef::Name(n) => self.ident(n),
            PlateRef::Index {
                import,
                index,
                index_span,
                span,
            } => {
                self.ident(import);
                assert_eq!((span.start, span.end), (import.span.start, index_span.end));
                assert_eq!(self.text(*index_span).parse::<u64>().ok(), Some(*index));
            }
            PlateRef::Id {
                import,
                id,
                id_span,
                span,
            } => {
                self.ident(import);
                assert_eq!((span.start, span.end), (import.span.start, id_span.end));
                let t = self.text(*id_span);
                if t.starts_with('"') {
                    assert_eq!(&lexical::string(t, *id_span, &mut Vec::new()), id);
                } else {
                    assert_eq!(t, id);
                }
            }
            PlateRef::All { import, span } => {
                self.ident(import);
                assert_eq!(span.start, import.span.start);
                assert!(self.text(*span).ends_with('*'));
            }
        }
    }
}
