//! The semantic model (paper section 2.1): a [`Model`] holds every plate with
//! its computed attributes, the assembly [`Sequence`] of modules, the
//! tolerances, the joint choices and the machine and robot settings.
//!
//! [`lower`] builds it from a syntax tree and the bytes of the geometry files
//! the tree imports: names resolved, units converted to millimetres and
//! radians, every value checked. It does no I/O; the driver reads the files
//! that [`imports`] lists and hands their bytes in. [`lower_with`] asks a
//! [`GeometryStage`] for the imports and plate validations instead, so that
//! the incremental engine can answer them from its caches.

pub mod geometry;
pub mod joint_params;
pub mod joints;
mod lower;
pub(crate) mod measure;
pub mod names;
pub mod params;
pub mod plate;
pub(crate) mod refs;
pub mod sequence;
pub mod settings;
pub mod source_map;
pub mod units;

use std::collections::BTreeMap;

pub use geometry::{FromBytes, GeometryStage, Imported};
pub use joints::{ContactType, Joint, JointKind};
pub use lower::{
    EXTRUDE, GeometryBytes, LOFT, LoweredContact, contact_statement, imports, lower, lower_with,
};
pub use plate::PlateGeometry;
pub use sequence::{Element, ElementKind, Module, Sequence};
pub use settings::{Constraint, Machine, Robot, Tolerance};
pub use source_map::{ArgOwner, Locus, SourceMap};
pub use units::LengthUnit;

/// Index of a plate in [`Model::plates`].
pub type PlateId = usize;

/// Where a plate's geometry comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum PlateOrigin {
    /// `plate NAME = extrude(…)` / `loft(…)`.
    Inline,
    /// A plate of an import: its index in the file and its id, if named.
    Import {
        /// Index into [`Model::imports`].
        import: usize,
        /// 0-based index in the file.
        index: usize,
        /// The id the file gives it (OBJ object, JSON `name`).
        id: Option<String>,
        /// 1-based line in the geometry file, where known.
        line: Option<u32>,
    },
}

/// One plate of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct Plate {
    /// How the file refers to it (INTERFACE.md, model.json `name`).
    pub name: String,
    /// Where its geometry comes from.
    pub origin: PlateOrigin,
    /// The validated geometry; `None` when it broke a rule (an error says which).
    pub geometry: Option<PlateGeometry>,
}

/// One `import` statement.
#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    /// The name plates are referred to by.
    pub name: String,
    /// The path as written, relative to the `.plates` file.
    pub path: String,
    /// The plates it brought in, in file order (indices into [`Model::plates`]).
    pub plates: Vec<PlateId>,
}

/// A `TYPE: JOINT;` entry of the `joints` block.
#[derive(Clone, Debug, PartialEq)]
pub struct JointDefault {
    /// The joint.
    pub joint: Joint,
}

/// What a `contact(A, B): …;` statement asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactAction {
    /// `none`: no joint, no insertion constraint.
    Discard,
    /// A joint (`None`: the type's default) and optionally a constraint.
    Keep {
        /// The joint, or `None` for `default`.
        joint: Option<Joint>,
        /// The replacement insertion constraint.
        insertion: Option<Constraint>,
    },
}

/// One `contact` statement, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactDecl {
    /// The first plate as written.
    pub a: PlateId,
    /// The second plate as written.
    pub b: PlateId,
    /// What to do.
    pub action: ContactAction,
}

/// The lowered model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The unit of bare lengths in the file (everything inside is mm).
    pub units: LengthUnit,
    /// Contact detection and validation tolerances.
    pub tolerance: Tolerance,
    /// The imports, in statement order.
    pub imports: Vec<Import>,
    /// Every plate, in declaration/file order.
    pub plates: Vec<Plate>,
    /// The assembly sequence: modules and their elements.
    pub sequence: Sequence,
    /// Default joint per contact type, from `joints { … }`.
    pub joint_defaults: BTreeMap<ContactType, JointDefault>,
    /// The `contact` statements.
    pub contacts: Vec<ContactDecl>,
    /// The CNC machine, if declared.
    pub machine: Option<Machine>,
    /// The robot, if declared.
    pub robot: Option<Robot>,
    /// The output directory as written, relative to the source.
    pub output: Option<String>,
}

/// The parameter schema of a form (`dowel`, `machine`, `cone`, `extrude`,
/// …): the one table from a form's name to its parameters, for lowering's
/// checks and the language server's hovers, completions and signatures.
pub fn schema_of(form: &str) -> Option<&'static [params::Param]> {
    if let Some(kind) = JointKind::from_name(form) {
        return Some(kind.schema());
    }
    Some(match form {
        "machine" => settings::MACHINE,
        "robot" => settings::ROBOT,
        "tolerance" => settings::TOLERANCE,
        "extrude" => EXTRUDE,
        "loft" => LOFT,
        "cone" => settings::CONE,
        "direction" => settings::DIRECTION,
        _ => return None,
    })
}

/// [`schema_of`], with the form's name as the one table spells it.
pub fn form_and_schema(form: &str) -> Option<(&'static str, &'static [params::Param])> {
    if let Some(kind) = JointKind::from_name(form) {
        return Some((kind.as_str(), kind.schema()));
    }
    let name = [
        "machine",
        "robot",
        "tolerance",
        "extrude",
        "loft",
        "cone",
        "direction",
    ]
    .into_iter()
    .find(|f| *f == form)?;
    Some((name, schema_of(name)?))
}

impl Model {
    /// The plate called `name`, if any.
    pub fn plate_by_name(&self, name: &str) -> Option<PlateId> {
        self.plates.iter().position(|p| p.name == name)
    }

    /// Whether every plate has a valid geometry.
    pub fn geometry_complete(&self) -> bool {
        self.plates.iter().all(|p| p.geometry.is_some())
    }
}
