//! The typed syntax tree of a `.plates` file. Every node carries its byte span.
//!
//! The tree is purely syntactic: names are not resolved, units not converted,
//! argument lists not checked against their forms. That is the lowering's job
//! (`crate::model`), so that one bad value never hides the statements after it.

use crate::diagnostics::Span;

/// A whole source file: its statements in order. Statements that failed to
/// parse are absent (their errors are in the parser's diagnostics).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct File {
    /// The statements that parsed, in source order.
    pub statements: Vec<Statement>,
    /// Names declared by statements that failed to parse (`plate NAME …`
    /// with a syntax error): they exist, so that uses of them are not
    /// reported a second time as unknown names.
    pub unparsed_names: Vec<Ident>,
}

/// An identifier with its location.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Ident {
    /// The name as written.
    pub name: String,
    /// Where it is written.
    pub span: Span,
}

/// A string literal, escapes already resolved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StringLit {
    /// The value, without quotes, escapes resolved.
    pub value: String,
    /// The span of the literal including its quotes.
    pub span: Span,
}

/// A unit suffix written right after a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnitSuffix {
    /// `mm`
    Mm,
    /// `cm`
    Cm,
    /// `m`
    M,
    /// `deg`
    Deg,
    /// `rad`
    Rad,
}

impl UnitSuffix {
    /// The suffix as written.
    pub fn as_str(self) -> &'static str {
        match self {
            UnitSuffix::Mm => "mm",
            UnitSuffix::Cm => "cm",
            UnitSuffix::M => "m",
            UnitSuffix::Deg => "deg",
            UnitSuffix::Rad => "rad",
        }
    }

    /// Whether the suffix is a length unit.
    pub fn is_length(self) -> bool {
        matches!(self, UnitSuffix::Mm | UnitSuffix::Cm | UnitSuffix::M)
    }
}

/// A number literal, possibly with a unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Number {
    /// The numeric value as written (no unit conversion yet).
    pub value: f64,
    /// The unit suffix, if any.
    pub unit: Option<UnitSuffix>,
    /// The literal's span, unit included.
    pub span: Span,
}

/// A value in an argument list, a point, or a list.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `12`, `0.1mm`, `30deg`
    Number(Number),
    /// `"…"`
    String(StringLit),
    /// A bare identifier: `linuxcnc`, `dogbone`, `m`.
    Ident(Ident),
    /// `(x, y, z)`: a point or vector. The parser accepts any arity; lowering
    /// requires three numbers.
    Tuple(Vec<Value>, Span),
    /// `[a, b, c]`
    List(Vec<Value>, Span),
    /// `name(args…)`, e.g. a constraint `cone((0,0,-1), 30deg)`.
    Call(Call),
}

impl Value {
    /// The span of the whole value.
    pub fn span(&self) -> Span {
        match self {
            Value::Number(n) => n.span,
            Value::String(s) => s.span,
            Value::Ident(i) => i.span,
            Value::Tuple(_, s) | Value::List(_, s) => *s,
            Value::Call(c) => c.span,
        }
    }
}

/// `key: value` in an argument list.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedArg {
    /// The key.
    pub key: Ident,
    /// The value.
    pub value: Value,
    /// From the key to the end of the value.
    pub span: Span,
}

/// An argument list `(v, v, key: v, key: v)`: positional values first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Args {
    /// Values without a key, in order.
    pub positional: Vec<Value>,
    /// `key: value` pairs, in order.
    pub named: Vec<NamedArg>,
    /// The span of the parentheses and everything inside.
    pub span: Span,
}

/// `name(args)`, or a bare `name` where a call is expected (`dowel`); `args`
/// is `None` when no parentheses were written.
#[derive(Clone, Debug, PartialEq)]
pub struct Call {
    /// The callee: `extrude`, `dowel`, `cone`, …
    pub name: Ident,
    /// The arguments, if parentheses were written.
    pub args: Option<Args>,
    /// From the name to the closing parenthesis.
    pub span: Span,
}

/// A reference to one plate (or, for `Name`, possibly a module).
#[derive(Clone, Debug, PartialEq)]
pub enum PlateRef {
    /// `NAME`: an inline plate, an alias, or (in a list) a named module.
    Name(Ident),
    /// `IMPORT.INDEX`, 0-based in file order.
    Index {
        /// The import's name.
        import: Ident,
        /// The index as written.
        index: u64,
        /// The span of the index digits.
        index_span: Span,
        /// The span of the whole reference.
        span: Span,
    },
    /// `IMPORT.ID` or `IMPORT."ID"`, where the file names its plates.
    Id {
        /// The import's name.
        import: Ident,
        /// The id as written (string escapes resolved).
        id: String,
        /// The span of the id.
        id_span: Span,
        /// The span of the whole reference.
        span: Span,
    },
    /// `IMPORT.*`: every plate of the import, in file order.
    All {
        /// The import's name.
        import: Ident,
        /// The span of the whole reference.
        span: Span,
    },
}

impl PlateRef {
    /// The span of the whole reference.
    pub fn span(&self) -> Span {
        match self {
            PlateRef::Name(i) => i.span,
            PlateRef::Index { span, .. }
            | PlateRef::Id { span, .. }
            | PlateRef::All { span, .. } => *span,
        }
    }
}

/// An element of a module or sequence list.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// A plate reference or a named module.
    Ref(PlateRef),
    /// A nested, anonymous module `[…]`.
    List(ItemList),
}

impl Item {
    /// The span of the item.
    pub fn span(&self) -> Span {
        match self {
            Item::Ref(r) => r.span(),
            Item::List(l) => l.span,
        }
    }
}

/// `[item, …]`
#[derive(Clone, Debug, PartialEq)]
pub struct ItemList {
    /// The elements, in order.
    pub items: Vec<Item>,
    /// The span of the brackets and everything inside.
    pub span: Span,
}

/// The right-hand side of `plate NAME = …;`.
#[derive(Clone, Debug, PartialEq)]
pub enum PlateExpr {
    /// `extrude(…)` or `loft(…)` (or any other call, rejected when lowering).
    Call(Call),
    /// An alias of an imported plate: `box.5`.
    Ref(PlateRef),
}

/// The joint part of a `contact` statement or a `joints` entry.
#[derive(Clone, Debug, PartialEq)]
pub enum JointSpec {
    /// `default`: the contact type's default joint.
    Default(Span),
    /// `dowel(…)`, `tenon`, …
    Joint(Call),
}

/// What a `contact(A, B): …;` statement says.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactSpec {
    /// `none`: discard the contact.
    None(Span),
    /// A joint, and optionally `insertion CONSTRAINT`.
    Joint {
        /// The joint or `default`.
        joint: JointSpec,
        /// The insertion constraint, if written (a call: `cone(…)`, `direction(…)`).
        insertion: Option<Call>,
    },
}

/// One `TYPE: JOINT;` entry of a `joints { … }` block.
#[derive(Clone, Debug, PartialEq)]
pub struct JointDefault {
    /// The contact type keyword as written.
    pub contact_type: Ident,
    /// The joint.
    pub joint: Call,
    /// The whole entry, `;` included.
    pub span: Span,
}

/// A top-level statement.
#[derive(Clone, Debug, PartialEq)]
pub enum Statement {
    /// `units mm;`
    Units {
        /// The unit name as written (`mm`, `cm`, `m`, or anything else, rejected when lowering).
        unit: Ident,
        /// The statement.
        span: Span,
    },
    /// `tolerance(…);`
    Tolerance {
        /// The arguments.
        args: Args,
        /// The statement.
        span: Span,
    },
    /// `import "path" as NAME;` or `import "path" as NAME(units: m);`
    Import {
        /// The path, relative to the `.plates` file.
        path: StringLit,
        /// The name the plates are referred to by.
        name: Ident,
        /// Optional arguments (`units`).
        args: Option<Args>,
        /// The statement.
        span: Span,
    },
    /// `plate NAME = …;`
    Plate {
        /// The plate's name.
        name: Ident,
        /// Its geometry or the plate it renames.
        value: PlateExpr,
        /// The statement.
        span: Span,
    },
    /// `module NAME = [ … ];` or `module NAME = auto [ … ];`
    Module {
        /// The module's name.
        name: Ident,
        /// The `auto` word: platesd orders the elements.
        auto: Option<Span>,
        /// Its elements.
        items: ItemList,
        /// The statement.
        span: Span,
    },
    /// `sequence [ … ];`, `sequence auto [ … ];` or `sequence auto;`
    Sequence {
        /// The `auto` word: platesd orders the elements.
        auto: Option<Span>,
        /// The whole assembly; `None` for `sequence auto;` (every plate).
        items: Option<ItemList>,
        /// The statement.
        span: Span,
    },
    /// `joints { TYPE: JOINT; … }`
    Joints {
        /// The entries, in order.
        entries: Vec<JointDefault>,
        /// The block.
        span: Span,
    },
    /// `contact(A, B): …;`
    Contact {
        /// The first plate.
        a: PlateRef,
        /// The second plate.
        b: PlateRef,
        /// What to do with the contact.
        spec: ContactSpec,
        /// The statement.
        span: Span,
    },
    /// `machine NAME(…);`
    Machine {
        /// The machine's name.
        name: Ident,
        /// Its settings.
        args: Args,
        /// The statement.
        span: Span,
    },
    /// `robot NAME(…);`
    Robot {
        /// The robot's name.
        name: Ident,
        /// Its settings.
        args: Args,
        /// The statement.
        span: Span,
    },
    /// `output "dir";`
    Output {
        /// The directory, relative to the `.plates` file.
        path: StringLit,
        /// The statement.
        span: Span,
    },
}

impl Statement {
    /// The span of the whole statement.
    pub fn span(&self) -> Span {
        match self {
            Statement::Units { span, .. }
            | Statement::Tolerance { span, .. }
            | Statement::Import { span, .. }
            | Statement::Plate { span, .. }
            | Statement::Module { span, .. }
            | Statement::Sequence { span, .. }
            | Statement::Joints { span, .. }
            | Statement::Contact { span, .. }
            | Statement::Machine { span, .. }
            | Statement::Robot { span, .. }
            | Statement::Output { span, .. } => *span,
        }
    }

    /// The span of the whole statement, to adjust it.
    pub fn span_mut(&mut self) -> &mut Span {
        match self {
            Statement::Units { span, .. }
            | Statement::Tolerance { span, .. }
            | Statement::Import { span, .. }
            | Statement::Plate { span, .. }
            | Statement::Module { span, .. }
            | Statement::Sequence { span, .. }
            | Statement::Joints { span, .. }
            | Statement::Contact { span, .. }
            | Statement::Machine { span, .. }
            | Statement::Robot { span, .. }
            | Statement::Output { span, .. } => span,
        }
    }
}

/// The reserved keywords (LANGUAGE.md, lexical rules).
pub const KEYWORDS: &[&str] = &[
    "units",
    "tolerance",
    "import",
    "as",
    "plate",
    "module",
    "sequence",
    "joints",
    "contact",
    "none",
    "default",
    "insertion",
    "machine",
    "robot",
    "output",
];
