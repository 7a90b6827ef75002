//! `model.json` (INTERFACE.md): the solved model, deterministic.

use crate::assembly::{Assembly, SolvedStep};
use crate::fabrication::Fabrication;
use crate::joints::Joints;
use crate::model::Model;
use crate::output::json::{Json, ObjectWriter, xyz};
use crate::topology::Contact;

/// The format tag of `model.json`.
pub const FORMAT: &str = "platesd-model";
/// The version of `model.json`'s layout.
pub const VERSION: i64 = 1;

fn points(ps: &[crate::geometry::Point3]) -> Json {
    Json::Array(ps.iter().map(|p| xyz(p.x, p.y, p.z)).collect())
}

fn vector(v: &crate::geometry::Vector3) -> Json {
    xyz(v.x, v.y, v.z)
}

/// For each contact, its index in `model.json`'s `contacts` (discarded
/// contacts are not written).
pub fn written_contacts(contacts: &[Contact], assembly: Option<&Assembly>) -> Vec<Option<usize>> {
    let mut next = 0;
    (0..contacts.len())
        .map(|i| {
            if assembly.is_some_and(|a| a.discarded[i]) {
                None
            } else {
                next += 1;
                Some(next - 1)
            }
        })
        .collect()
}

/// The document for `model`, whose source file is called `source` (a file
/// name, never an absolute path, so that the output is the same anywhere).
/// `contacts`, `steps` and each contact's `joint` are written once their
/// stages have run; a key of
/// a stage that has not run is absent, never faked. Built only from
/// error-free solutions, where every plate has its geometry.
/// `fabrication` adds each planned plate's `fabrication` entry with its
/// program's path; `robot` each robot-assembled plate's `robot` entry
/// (ROBOT.md): its module, its frame count and that every frame is
/// reachable (trajectories exist only then).
pub fn model_json(
    model: &Model,
    source: &str,
    contacts: Option<&[Contact]>,
    assembly: Option<&Assembly>,
    joints: Option<&Joints>,
    fabrication: Option<(&Fabrication, &[Option<String>])>,
    robot: Option<&crate::robot::Trajectories>,
) -> String {
    // Written as it is built: one plate, contact or step's fields at a
    // time, never a value tree of the whole document (issue 12).
    let mut out = String::new();
    let mut doc = ObjectWriter::document(&mut out);
    doc.field("format", &Json::String(FORMAT.into()));
    doc.field("version", &Json::Int(VERSION));
    doc.field("source", &Json::String(source.into()));
    doc.field("units", &Json::String("mm".into()));
    let plates = (0..model.plates.len()).filter_map(|i| plate_fields(model, i, fabrication, robot));
    doc.objects("plates", plates, write_fields);
    if let Some(contacts) = contacts {
        let index = written_contacts(contacts, assembly);
        let written = (0..contacts.len()).filter(|i| index[*i].is_some());
        doc.objects("contacts", written, |i, w| {
            write_fields(contact_fields(model, contacts, assembly, joints, i), w);
        });
        if let Some(a) = assembly {
            doc.objects("steps", &a.steps, |s, w| {
                write_fields(step_fields(model, a, s, &index), w);
            });
        }
    }
    doc.finish();
    out
}

fn write_fields(fields: Vec<(&'static str, Json)>, w: &mut ObjectWriter<'_>) {
    for (k, v) in &fields {
        w.field(k, v);
    }
}

/// Plate `i`'s fields, when it has its geometry.
fn plate_fields(
    model: &Model,
    i: usize,
    fabrication: Option<(&Fabrication, &[Option<String>])>,
    robot: Option<&crate::robot::Trajectories>,
) -> Option<Vec<(&'static str, Json)>> {
    let p = &model.plates[i];
    let g = p.geometry.as_ref()?;
    let mut fields = vec![
        ("name", Json::String(p.name.clone())),
        ("thickness", Json::Number(g.thickness)),
        ("normal", vector(&g.normal)),
        ("top", points(&g.top)),
        ("bottom", points(&g.bottom)),
        ("holes", Json::Int(g.holes.len() as i64)),
        ("area", Json::Number(g.area)),
    ];
    if let Some(f) = fabrication.and_then(|(f, programs)| plate_fabrication(f, programs, i)) {
        fields.push(("fabrication", f));
    }
    if let Some((program, path)) = robot.and_then(|r| r.plate(i)) {
        fields.push((
            "robot",
            Json::Object(vec![
                ("module", Json::String(program.module.clone())),
                ("frames", Json::Int(path.frames.len() as i64)),
                ("reachable", Json::Bool(true)),
            ]),
        ));
    }
    Some(fields)
}

/// Contact `i`'s fields (a written contact).
fn contact_fields(
    model: &Model,
    contacts: &[Contact],
    assembly: Option<&Assembly>,
    joints: Option<&Joints>,
    i: usize,
) -> Vec<(&'static str, Json)> {
    let c = &contacts[i];
    let mut fields = vec![
        ("a", Json::String(model.plates[c.a].name.clone())),
        ("b", Json::String(model.plates[c.b].name.clone())),
        ("type", Json::String(c.kind.as_str().into())),
        ("zone", points(&c.zone)),
        ("center", xyz(c.center.x, c.center.y, c.center.z)),
        ("normal", vector(&c.normal)),
    ];
    if let Some(a) = assembly
        && let Some(s) = a.contact_step[i]
    {
        let step = &a.steps[s];
        fields.push(("step", Json::Int(step.step.index as i64)));
        if let Some(j) = joints.and_then(|j| j.joints[i].as_ref()) {
            fields.push(("joint", Json::String(j.joint.kind.as_str().into())));
            if let Some(a) = &j.adapted {
                fields.push((
                    "joint_adapted",
                    Json::Object(vec![
                        ("changed", Json::String(a.changed.clone())),
                        ("as_written", Json::String(a.written.clone())),
                        ("because", Json::String(a.because.clone())),
                    ]),
                ));
            }
        }
        if let Some(ins) = &step.insertion {
            fields.push(("insertion", vector(&ins.vector)));
        }
    }
    fields
}

/// A step's fields; `index` maps contacts to their place in `contacts`.
fn step_fields(
    model: &Model,
    a: &Assembly,
    s: &SolvedStep,
    index: &[Option<usize>],
) -> Vec<(&'static str, Json)> {
    let names = |ps: &[usize]| {
        Json::Array(
            ps.iter()
                .map(|p| Json::String(model.plates[*p].name.clone()))
                .collect(),
        )
    };
    vec![
        ("index", Json::Int(s.step.index as i64)),
        ("module", Json::String(s.module.clone())),
        ("moving", names(a.moving(s))),
        ("fixed", fixed_group(a, s, model)),
        (
            "contacts",
            Json::Array(
                s.contacts
                    .iter()
                    .filter_map(|c| index[*c])
                    .map(|c| Json::Int(c as i64))
                    .collect(),
            ),
        ),
        (
            "insertion",
            s.insertion
                .as_ref()
                .map_or(Json::Null, |i| vector(&i.vector)),
        ),
        (
            "margin_deg",
            s.insertion
                .as_ref()
                .map_or(Json::Null, |i| Json::Number(i.margin.to_degrees())),
        ),
    ]
}

/// A fixed group of at most this many plates is written as their names;
/// a larger one as `{"module": M, "first": N}`, the first N plates placed
/// in module M (its first element's plates, then each of its steps'
/// moving plates in order). Names in every step would make model.json
/// grow with the square of the plates (3,000 plates, 39 MB).
pub const FIXED_NAMES_LISTED: usize = 16;

fn fixed_group(a: &Assembly, s: &SolvedStep, model: &Model) -> Json {
    let fixed = a.fixed(s);
    if fixed.len() <= FIXED_NAMES_LISTED {
        return Json::Array(
            fixed
                .iter()
                .map(|p| Json::String(model.plates[*p].name.clone()))
                .collect(),
        );
    }
    Json::Object(vec![
        ("module", Json::String(s.module.clone())),
        ("first", Json::Int(fixed.len() as i64)),
    ])
}

/// A plate's `fabrication` entry (FABRICATION.md): its program, stock,
/// passes, notches, toolpath length and machining time; `None` for a plate
/// without a program.
fn plate_fabrication(f: &Fabrication, programs: &[Option<String>], plate: usize) -> Option<Json> {
    let plan = f.plates.get(plate)?.as_ref()?;
    let program = programs.get(plate)?.as_ref()?;
    Some(Json::Object(vec![
        ("program", Json::String(program.clone())),
        (
            "stock",
            Json::Array(plan.stock.iter().map(|v| Json::Number(*v)).collect()),
        ),
        ("passes", Json::Int(plan.passes as i64)),
        ("notches", Json::Int(plan.notches as i64)),
        ("length_mm", Json::Number(plan.length_mm)),
        ("time_s", Json::Number(plan.time_s)),
    ]))
}
