//! Moving the spans of a syntax tree.

use super::Mover;
use crate::syntax::ast::{
    self, Args, Call, ContactSpec, Item, ItemList, JointSpec, NamedArg, PlateExpr, PlateRef,
    Statement, Value,
};

impl Mover<'_> {
    pub fn file(&mut self, f: &mut ast::File) {
        let ast::File {
            statements,
            unparsed_names,
        } = f;
        statements.iter_mut().for_each(|s| self.statement(s));
        unparsed_names.iter_mut().for_each(|i| self.ident(i));
    }

    fn statement(&mut self, s: &mut Statement) {
        match s {
            Statement::Units { unit, span } => {
                self.ident(unit);
                self.span(span);
            }
            Statement::Tolerance { args, span } => {
                self.args(args);
                self.span(span);
            }
            Statement::Import {
                path,
                name,
                args,
                span,
            } => {
                self.string(path);
                self.ident(name);
                if let Some(a) = args {
                    self.args(a);
                }
                self.span(span);
            }
            Statement::Plate { name, value, span } => {
                self.ident(name);
                match value {
                    PlateExpr::Call(c) => self.call(c),
                    PlateExpr::Ref(r) => self.plate_ref(r),
                }
                self.span(span);
            }
            Statement::Module {
                name,
                auto,
                items,
                span,
            } => {
                self.ident(name);
                if let Some(auto) = auto {
                    self.span(auto);
                }
                self.items(items);
                self.span(span);
            }
            Statement::Sequence { auto, items, span } => {
                if let Some(auto) = auto {
                    self.span(auto);
                }
                if let Some(items) = items {
                    self.items(items);
                }
                self.span(span);
            }
            Statement::Joints { entries, span } => {
                for ast::JointDefault {
                    contact_type,
                    joint,
                    span,
                } in entries
                {
                    self.ident(contact_type);
                    self.call(joint);
                    self.span(span);
                }
                self.span(span);
            }
            Statement::Contact { a, b, spec, span } => {
                self.plate_ref(a);
                self.plate_ref(b);
                match spec {
                    ContactSpec::None(s) => self.span(s),
                    ContactSpec::Joint { joint, insertion } => {
                        match joint {
                            JointSpec::Default(s) => self.span(s),
                            JointSpec::Joint(c) => self.call(c),
                        }
                        if let Some(c) = insertion {
                            self.call(c);
                        }
                    }
                }
                self.span(span);
            }
            Statement::Machine { name, args, span } | Statement::Robot { name, args, span } => {
                self.ident(name);
                self.args(args);
                self.span(span);
            }
            Statement::Output { path, span } => {
                self.string(path);
                self.span(span);
            }
        }
    }

    fn ident(&mut self, i: &mut ast::Ident) {
        let ast::Ident { name: _, span } = i;
        self.span(span);
    }

    fn string(&mut self, s: &mut ast::StringLit) {
        let ast::StringLit { value: _, span } = s;
        self.span(span);
    }

    fn value(&mut self, v: &mut Value) {
        match v {
            Value::Number(ast::Number {
                value: _,
                unit: _,
                span,
            }) => self.span(span),
            Value::String(s) => self.string(s),
            Value::Ident(i) => self.ident(i),
            Value::Tuple(items, span) | Value::List(items, span) => {
                items.iter_mut().for_each(|v| self.value(v));
                self.span(span);
            }
            Value::Call(c) => self.call(c),
        }
    }

    fn args(&mut self, a: &mut Args) {
        let Args {
            positional,
            named,
            span,
        } = a;
        positional.iter_mut().for_each(|v| self.value(v));
        for NamedArg { key, value, span } in named {
            self.ident(key);
            self.value(value);
            self.span(span);
        }
        self.span(span);
    }

    fn call(&mut self, c: &mut Call) {
        let Call { name, args, span } = c;
        self.ident(name);
        if let Some(a) = args {
            self.args(a);
        }
        self.span(span);
    }

    fn plate_ref(&mut self, r: &mut PlateRef) {
        match r {
            PlateRef::Name(i) => self.ident(i),
            PlateRef::Index {
                import,
                index: _,
                index_span,
                span,
            } => {
                self.ident(import);
                self.span(index_span);
                self.span(span);
            }
            PlateRef::Id {
                import,
                id: _,
                id_span,
                span,
            } => {
                self.ident(import);
                self.span(id_span);
                self.span(span);
            }
            PlateRef::All { import, span } => {
                self.ident(import);
                self.span(span);
            }
        }
    }

    fn items(&mut self, l: &mut ItemList) {
        let ItemList { items, span } = l;
        for item in items {
            match item {
                Item::Ref(r) => self.plate_ref(r),
                Item::List(l) => self.items(l),
            }
        }
        self.span(span);
    }
}
