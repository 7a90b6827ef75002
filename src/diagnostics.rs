//! Diagnostics: what every stage reports, and the registry of stable codes.
//!
//! A [`Diagnostic`] carries byte spans into the `.plates` source it was
//! reported against; conversion to lines and columns (for the terminal) or to
//! editor positions (for the language server) happens in the drivers.

use std::fmt;

use crate::model::source_map::Locus;

/// A half-open range of **byte offsets** into one source text.
///
/// Byte offsets are deliberately not line/column pairs: those depend on the
/// encoding the consumer counts in (Unicode scalar values for the terminal,
/// UTF-16 or UTF-8 code units for an editor) and are computed once, at the edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Span {
    /// First byte of the range.
    pub start: usize,
    /// One past the last byte of the range.
    pub end: usize,
}

impl Span {
    /// A span from `start` to `end` (byte offsets, `start <= end`).
    pub fn new(start: usize, end: usize) -> Self {
        Span {
            start,
            end: end.max(start),
        }
    }

    /// The smallest span covering both `self` and `other`.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }

    /// Length in bytes.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Whether the span covers no byte.
    pub fn is_empty(&self) -> bool {
        self.start == self.end
    }
}

/// How bad a problem is. Only errors make `check`/`build` fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    /// The model cannot be built.
    Error,
    /// The model builds, but something is probably not what was meant.
    Warning,
}

impl Severity {
    /// The lowercase word used in both output formats.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// A secondary location that explains the primary one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Related {
    /// Where, in the same source.
    pub span: Span,
    /// The entity there, when a stage named it instead of a span: `span`
    /// is then its place in the current source map.
    pub at: Option<Locus>,
    /// What is there.
    pub message: String,
}

/// One problem found in a model, located in its source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The stable code (`P` + four digits).
    pub code: Code,
    /// The headline: what is wrong.
    pub message: String,
    /// The offending token(s).
    pub span: Span,
    /// The entity the problem is about, when a stage after lowering named
    /// it (stages read no spans): `span` is then where the current source
    /// map writes it ([`SourceMap::locate`]).
    ///
    /// [`SourceMap::locate`]: crate::model::source_map::SourceMap::locate
    pub at: Option<Locus>,
    /// Text printed under the caret; may be empty.
    pub label: String,
    /// Other places that explain the problem.
    pub related: Vec<Related>,
    /// Hints and the way out ("help: …", "note: …" are not prefixed here).
    pub notes: Vec<String>,
}

impl Diagnostic {
    /// An error of `code` at `span`.
    pub fn error(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            span,
            at: None,
            label: String::new(),
            related: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// An error of `code` about `at`, located at the end of the solve.
    pub fn error_at(code: Code, at: Locus, message: impl Into<String>) -> Self {
        Diagnostic {
            at: Some(at),
            ..Diagnostic::error(code, Span::default(), message)
        }
    }

    /// A warning of `code` about `at`, located at the end of the solve.
    pub fn warning_at(code: Code, at: Locus, message: impl Into<String>) -> Self {
        Diagnostic {
            at: Some(at),
            ..Diagnostic::warning(code, Span::default(), message)
        }
    }

    /// A warning of `code` at `span`.
    pub fn warning(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }

    /// Sets the text under the caret.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    /// Adds a related location.
    pub fn with_related(mut self, span: Span, message: impl Into<String>) -> Self {
        self.related.push(Related {
            span,
            at: None,
            message: message.into(),
        });
        self
    }

    /// Adds a related entity, located at the end of the solve.
    pub fn with_related_at(mut self, at: Locus, message: impl Into<String>) -> Self {
        self.related.push(Related {
            span: Span::default(),
            at: Some(at),
            message: message.into(),
        });
        self
    }

    /// Adds a note (a hint, the measured value, the way out).
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Sorts diagnostics errors first, then by position and code, so that
/// output is deterministic and an error comes before the warnings that
/// follow from it (a plate missing from the sequence, P0206, because its
/// name there was misspelled, P0201).
pub fn sort(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by(|a, b| {
        (a.severity, a.span.start, a.span.end, a.code, &a.message).cmp(&(
            b.severity,
            b.span.start,
            b.span.end,
            b.code,
            &b.message,
        ))
    });
}

/// A stable diagnostic code. The registry below is the single source of
/// truth; `docs/diagnostics.md` is checked against it by a test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Code(pub &'static str);

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}

/// Declares the code constants and the registry in one place.
macro_rules! codes {
    ($($name:ident = $code:literal, $summary:literal, $fix:literal;)*) => {
        $(
            #[doc = $summary]
            pub const $name: Code = Code($code);
        )*
        /// Every code: (code, what it means, how to fix it).
        pub const REGISTRY: &[(Code, &str, &str)] = &[$(($name, $summary, $fix)),*];
    };
}

/// The codes, by stage: P01xx syntax, P02xx names and values, P03xx
/// assembly, P04xx geometry, P05xx contacts, P06xx joints, P07xx
/// fabrication, P08xx robot, P09xx limits, P10xx output files; P00xx the
/// files given on the command line.
pub mod code {
    use super::Code;

    codes! {
        SOURCE_UNREADABLE = "P0001", "a `.plates` file given on the command line cannot be read (exit code 2)", "check the path and the file's permissions";
        SYNTAX = "P0101", "the text does not follow the grammar at this point", "write what the message says is expected here; every statement ends with `;`";
        UNTERMINATED_STRING = "P0102", "a string is not closed before the end of the line or file", "close the string with `\"`";
        UNTERMINATED_COMMENT = "P0103", "a block comment `/* …` is never closed", "close the comment with `*/` (block comments do not nest)";
        BAD_NUMBER = "P0104", "a number is malformed or out of the range of a 64-bit float", "write digits with an optional fraction and exponent, e.g. `12`, `-0.5`, `2.5e-2`";
        BAD_UNIT = "P0105", "a number carries an unknown unit suffix", "use `mm`, `cm`, `m`, `deg` or `rad`, written right after the number";
        KEYWORD_AS_NAME = "P0106", "a reserved keyword is used as a name", "pick another name; keywords such as `plate` or `module` are reserved";
        BAD_ESCAPE = "P0107", "a string contains an escape other than `\\\"` or `\\\\`", "write the character itself, or escape only `\"` and `\\`";
        TOO_MANY_ERRORS = "P0108", "the error limit was reached and later problems are not reported", "fix the errors shown first, then check again";
        NOT_UTF8 = "P0109", "a `.plates` source is not UTF-8 text", "save the file as UTF-8; the message gives the line and column of the first bad byte";
        UNKNOWN_NAME = "P0201", "a name does not refer to any plate, module or import", "declare it, fix its spelling (see the suggestion), or import the file that defines it";
        DUPLICATE_NAME = "P0202", "a name is declared twice", "rename one of the two declarations";
        PLATE_TWICE_IN_SEQUENCE = "P0203", "a plate appears more than once in the sequence and its modules", "keep one occurrence: a plate is inserted exactly once";
        MODULE_USED_TWICE = "P0204", "a named module is used more than once", "use each named module exactly once, or declare a second module";
        MODULE_UNUSED = "P0205", "a named module is never used in the sequence", "add the module to the sequence (or to another module), or delete it";
        PLATE_NOT_IN_SEQUENCE = "P0206", "a plate is missing from the explicit sequence", "add it to the sequence or a module; until then it has no assembly step";
        UNITS_MISPLACED = "P0207", "`units` is given twice, or after a length was written", "write a single `units` statement at the top of the file";
        UNKNOWN_TOLERANCE = "P0208", "`tolerance` has an unknown key", "use `distance`, `angle`, `area` or `planarity`";
        UNKNOWN_JOINT = "P0209", "a joint name is not one of the five joints", "use `dowel`, `tenon`, `dovetail`, `finger` or `halflap`";
        UNKNOWN_PARAMETER = "P0210", "an argument name is not a parameter of this form", "use one of the parameters the message lists";
        WRONG_KIND = "P0211", "a value has the wrong kind or unit (a length where an angle is expected, …)", "write a value of the kind the message names, e.g. `30deg` for an angle";
        OUT_OF_RANGE = "P0212", "a value is outside its allowed range or set", "use a value inside the range the message gives";
        MISSING_ARGUMENT = "P0213", "a required argument is missing", "add the argument the message names";
        DUPLICATE_ARGUMENT = "P0214", "an argument is given twice", "keep one of the two";
        JOINT_TYPE_MISMATCH = "P0215", "a joint does not fit this contact type", "use the joint made for that contact type (see the language reference)";
        UNKNOWN_CONTACT_TYPE = "P0216", "a name is not one of the five contact types", "use `face_to_face`, `side_to_face`, `edgewise`, `side_to_side` or `intersecting`";
        DUPLICATE_STATEMENT = "P0217", "a statement that may appear once appears again", "merge the two statements into one";
        DUPLICATE_CONTACT = "P0218", "the same pair of plates is given two `contact` statements, or a plate is paired with itself", "keep one statement per pair of distinct plates";
        NO_SUCH_PLATE_IN_IMPORT = "P0219", "an import has no plate with this index or id", "use an index below the import's plate count or one of its ids";
        EMPTY_LIST = "P0220", "a module or sequence is empty", "put at least one plate or module in it";
        UNSUPPORTED_FORMAT = "P0221", "a geometry file has an extension platesd does not read", "use a `.xml`, `.obj` or `.json` file";
        BAD_CONSTRAINT = "P0222", "an insertion constraint is malformed (zero axis, bad angle, unknown form)", "write `cone(AXIS, HALF_ANGLE)` or `direction(V)` with a non-zero vector";
        MODULE_CYCLE = "P0223", "a module contains itself, directly or through other modules", "break the cycle: a module cannot be part of itself";
        JOINT_ENTRY_UNUSED = "P0224", "a `joints` entry names a contact type that no contact of the model has (a warning)", "delete the entry, or give the joint to a contact type the model has (the note lists them)";
        INFEASIBLE_STEP = "P0301", "no insertion vector satisfies every contact of an assembly step", "follow the note: discard the contact it names, relax its insertion constraint, or change the sequence";
        NEEDS_SUPPORT = "P0302", "the moving element of a step touches nothing already placed (a warning)", "plan a temporary support, or reorder the sequence so that it lands on a placed plate";
        FRAGILE_STEP = "P0303", "a step is feasible by a margin under 1° (a warning)", "widen the insertion constraints of its contacts or change the sequence; a small error will jam it";
        INSERTION_BLOCKED = "P0304", "a placed plate lies in the path of the moving element", "insert the element before the plate in the way, or constrain its insertion to another direction";
        PLAN_DISCARDED = "P0305", "`auto` found an assembly order only by discarding contacts (a warning)", "accept the quick fix that writes them as `contact(A, B): none;`, or write the order and constraints yourself";
        NO_ASSEMBLY_ORDER = "P0306", "`auto` found no assembly order: some plates cannot be placed", "follow the related notes: discard or constrain the contacts named, or write the order yourself";
        NO_CONTACT = "P0307", "the model has no contact between plates, or no plate at all (a warning)", "check the plates' coordinates and the file's `units`: contacts are faces that overlap within `tolerance(distance: …)`";
        GEOMETRY_UNREADABLE = "P0401", "a geometry file is missing or cannot be read", "check the path: it is relative to the `.plates` file";
        GEOMETRY_MALFORMED = "P0402", "a geometry file is not valid in its format (truncated, bad number, wrong structure)", "fix or re-export the file; the message gives the place in it";
        FACE_NOT_PLANAR = "P0403", "a face of a plate is not planar within the tolerance (default 0.3 mm)", "flatten the face, or raise `tolerance(planarity: …)` if the deviation is acceptable: the note gives the exact line that accepts the plate";
        FACES_NOT_PARALLEL = "P0404", "a plate has no two parallel largest faces (top and bottom)", "make the top and bottom faces parallel and larger than every side";
        VERTEX_CORRESPONDENCE = "P0405", "a top vertex is not joined to exactly one bottom vertex (or loops differ in length)", "give top and bottom the same number of vertices, `top[i]` above `bottom[i]`";
        NOT_CLOSED = "P0406", "a plate is not a closed, consistently oriented polyhedron", "close the solid: every edge must be shared by exactly two faces";
        DEGENERATE_PLATE = "P0407", "a plate is degenerate (zero thickness, zero area, repeated or collinear vertices, self-intersecting outline)", "fix the outline so that it is a simple polygon with a positive thickness";
        BAD_HOLE = "P0408", "a hole is not a simple loop inside the plate's outline", "put the hole strictly inside the outline, in the outline's plane";
        SIDE_LARGER_THAN_FACE = "P0410", "a side of a plate is larger than its top face, so top and bottom are not its two largest faces (a warning)", "check the loops: a beam thicker than wide is not a plate, and a loop given as a side makes a wrong plate";
        EMPTY_GEOMETRY = "P0409", "a geometry file contains no plate", "check that the file is the one meant, and that it holds polyline pairs, objects or plates";
        NOT_A_REGULAR_FILE = "P0411", "a source or geometry path is a device, FIFO or socket, not a regular file", "give the path of a file: a device never ends and a FIFO blocks, so platesd reads neither";
        NOT_IN_CONTACT = "P0501", "a `contact` statement names two plates that are not in contact", "check the plate names; the note gives the distance between the plates";
        PLATES_OVERLAP = "P0502", "the solids of two plates overlap: neither a contact over a face nor a crossing from side to side", "check the outline's orientation (`extrude` grows along its right-hand normal), or delete a plate given twice";
        JOINT_TOO_LARGE = "P0601", "a joint is larger than its contact zone", "make the joint smaller (fewer or narrower pieces, less spacing); the message says by how much it is too large";
        FINGERS_DO_NOT_FIT = "P0602", "the fingers of a finger joint do not fit the shared edge", "use fewer or narrower fingers, or less spacing; the message gives the length they need and the edge's";
        DOWEL_OUTSIDE_OVERLAP = "P0603", "a dowel hole lies outside the overlap of the two plates", "reduce `circle` or `radius`, or the `angle` that moves the holes outwards";
        TENON_TOO_LONG = "P0604", "a tenon is longer than the mortise plate is thick along the insertion", "shorten `length`, or leave it out for a through-tenon";
        DEGENERATE_JOINT = "P0605", "the joint's parameters make a degenerate or impossible solid (no width left after the clearance, a tenon wider at its end, …)", "change the parameter the message names";
        JOINTS_OVERLAP = "P0606", "two joints ask for the same stretch of a plate's side (for a default joint: in no size of its adaptation)", "make the joints narrower or shift one of them, or discard one of the contacts";
        INSERTION_NOT_FOLLOWED = "P0607", "a joint cannot be shaped to follow its step's insertion vector", "use the contact type's default insertion, or constrain the step to a direction the joint can slide along";
        MESH_FAILED = "P0608", "a plate's solid could not be built from its contours", "check the joints of the plate named; the message says which cut failed";
        ROBOT_NO_STACK = "P0801", "a `robot` statement has no `stack`: the robot stage needs the point where plates are picked", "add `stack: (x, y, z)` within reach of the robot's base";
        ROBOT_UNKNOWN_MODULE = "P0802", "a name in the robot's `modules` is not a module of the sequence", "use the name of a `module` statement, or leave `modules` out to assemble the whole sequence";
        ROBOT_SHORT_APPROACH = "P0803", "the robot's `approach` is not longer than the depth over which a plate's joints engage along its insertion vector", "lengthen `approach` beyond the depth the message gives";
        ROBOT_OUT_OF_REACH = "P0804", "a frame of a plate's trajectory is out of the arm's reach", "move `base`, `stack` or `safe` as the message says; it gives the distance and the reach";
        ROBOT_JOINT_LIMIT = "P0805", "every solution of a frame puts a joint beyond its limit", "move `base` or `stack`; the message names the joint and its angle";
        ROBOT_SINGULAR = "P0806", "a frame puts the wrist at a singularity (joint 5 within 1° of zero)", "move `base` or `stack` a few centimetres so that the forearm is not aligned with the tool";
        ROBOT_FLIP = "P0807", "a linear move of a trajectory would change the arm's configuration", "move `base` or `stack`, or shorten `approach`";
        ROBOT_NEAR_LIMIT = "P0808", "a frame is reachable but a joint is within 5° of its limit (a warning)", "move `base` or `stack` to give the joint more room";
        LIMIT_EXCEEDED = "P0901", "a size limit was exceeded (file size, plate count, vertex count)", "split the model, or simplify the geometry; the limits are listed in the language reference";
        // Fabrication (FABRICATION.md).
        NARROWER_THAN_TOOL = "P0701", "a slot, mortise, finger gap, notch or dowel hole is narrower than the machine's tool", "use a smaller `tool` in the `machine` statement, or widen the joint (the message gives the width and the tool diameter)";
        SIDE_LEANS_3_AXIS = "P0702", "a side of a plate leans from vertical and a 3-axis machine cannot cut it", "set `axes: 5` in the `machine` statement, or make the side square to the plate";
        TILT_BEYOND_MAX = "P0703", "a 5-axis cut needs the tool tilted beyond the machine's `max_tilt`", "raise `max_tilt` if the head allows it, or change the joint's angle";
        LARGER_THAN_BED = "P0704", "a plate is larger than the machine's `bed`", "use a machine with a larger bed, or split the plate";
        OPENS_ON_TABLE_FACE = "P0705", "a blind cut opens only on the face that lies on the table", "lay the plate the other face down: add it to `flip: [...]` in the `machine` statement";
        POST_AXES_CONFLICT = "P0706", "the `post` dialect cannot drive the machine's number of axes (`grbl` is 3-axis only)", "use `post: linuxcnc` or `post: fanuc` for 5 axes, or `axes: 3`";
        CORNERS_LEFT_ROUND = "P0707", "`notch: none` leaves a corner round where the mating part is sharp: it will not fit (a warning)", "use `notch: dogbone` or `notch: tbone`, or round the mating part's corner";
        FOREIGN_FILES = "P1001", "the output directory holds files platesd did not write, with the names of the build's artefacts", "give the build an output directory of its own (`--output`, or `output \"…\";`), or move those files away";
        OUTPUT_SHARED = "P1002", "two sources of one run build into the same output directory", "give each source its own `output`, or build them one at a time";
        OVERWRITES_INPUT = "P1003", "an artefact would overwrite the source or a geometry file the build reads", "give the build another output directory; the default `<stem>.out` never holds inputs";
        WRITE_FAILED = "P1004", "writing the artefacts failed partway; the message lists what was and was not written", "fix the cause (permissions, a full disk) and build again: the manifest marks the set incomplete until then";
    }

    /// A reason for the user that may start with its own code
    /// (`P0411: it is a FIFO, …`), as the file readers give it through the
    /// string-typed [`Files`](crate::engine::Files) boundary: that code and
    /// the rest, or `default` and the whole reason.
    pub fn split_reason(reason: &str, default: Code) -> (Code, &str) {
        for (code, _, _) in REGISTRY {
            if let Some(rest) = reason
                .strip_prefix(code.0)
                .and_then(|r| r.strip_prefix(": "))
            {
                return (*code, rest);
            }
        }
        (default, reason)
    }
}
