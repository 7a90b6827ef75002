//! Real structures end to end (issue 9): each IBOIS dataset, imported with
//! `sequence auto;` and nothing else, is planned into n − 1 feasible steps
//! and built: a joint on every contact a step closes, a closed solid per
//! plate, every insertion's path free of the plates placed before it, and
//! `platesd build` exits 0.

mod common;

use std::path::Path;

use common::{Project, datasets};
use platesd::diagnostics::Diagnostic;
use platesd::engine::{DiskFiles, Engine};
use platesd::model::PlateGeometry;
use platesd::solve::Timings;
use platesd::topology::sweep::{Pieces, first_obstruction_cached};

/// What planning and building one dataset gave.
#[derive(Debug, PartialEq)]
struct Built {
    plates: usize,
    steps: usize,
    /// Contacts `auto` gave up (P0305), of which those whose plates a
    /// crossing plate already joins.
    discarded: usize,
    linked: usize,
    /// Steps that close no kept contact (P0302).
    unjoined_steps: usize,
    /// Joints built, one per contact a step closes.
    joints: usize,
    /// Errors, by code and count.
    errors: Vec<(String, usize)>,
}

/// The dataset's tolerances: the vidychapel's faces are planar to 2.5 mm
/// only, and its contacts meet within 1.5° (see tests/joints.rs).
fn tolerance(file: &str) -> &'static str {
    if file.contains("vidychapel") {
        "tolerance(planarity: 2.5mm, angle: 1.5deg);\n"
    } else {
        ""
    }
}

fn source(file: &str) -> String {
    let path = datasets().join(file);
    format!(
        "{}import \"{}\" as m;\nsequence auto;\n",
        tolerance(file),
        path.display()
    )
}

fn errors(diagnostics: &[Diagnostic]) -> Vec<(String, usize)> {
    let mut by_code: std::collections::BTreeMap<String, usize> = Default::default();
    for d in diagnostics.iter().filter(|d| d.is_error()) {
        *by_code.entry(d.code.0.to_string()).or_default() += 1;
    }
    by_code.into_iter().collect()
}

fn build(file: &str) -> Built {
    let text = source(file);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/real_structures.plates");
    let mut engine = Engine::new();
    let snapshot = engine.solve(&path, &text, &DiskFiles, &mut Timings::default());
    let s = &snapshot.solution;
    let assembly_errors: Vec<String> = s
        .diagnostics
        .iter()
        .filter(|d| d.is_error() && d.code.0.starts_with("P03"))
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect();
    assert!(assembly_errors.is_empty(), "{file}: {assembly_errors:#?}");
    let model = &s.model;
    let contacts = s.contacts.as_ref().expect("contacts");
    let assembly = s
        .assembly
        .as_ref()
        .unwrap_or_else(|| panic!("{file}: no assembly: {:#?}", s.diagnostics));
    assert_eq!(assembly.plans.len(), 1, "{file}: one planned module");
    let plan = &assembly.plans[0];
    assert!(plan.stuck.is_empty(), "{file}: stuck {:?}", plan.stuck);
    let geometry = |p: usize| -> &PlateGeometry { model.plates[p].geometry.as_ref().unwrap() };
    // Every step with a kept contact has an insertion vector, and its path
    // is free of every plate placed before it (checked here afresh, with
    // pieces of its own).
    let mut pieces = Pieces::default();
    let mut unjoined_steps = 0;
    for step in &assembly.steps {
        let Some(ins) = &step.insertion else {
            assert!(
                step.contacts.is_empty(),
                "{file}: step {} has no insertion",
                step.step.index
            );
            unjoined_steps += 1;
            continue;
        };
        let moving: Vec<(usize, &PlateGeometry)> = assembly
            .moving(step)
            .iter()
            .map(|&p| (p, geometry(p)))
            .collect();
        let fixed: Vec<(usize, &PlateGeometry)> = assembly
            .fixed(step)
            .iter()
            .map(|&p| (p, geometry(p)))
            .collect();
        let hit =
            first_obstruction_cached(&moving, &fixed, ins.vector, &model.tolerance, &mut pieces);
        assert_eq!(
            hit.map(|i| model.plates[fixed[i].0].name.clone()),
            None,
            "{file}: step {} passes through a placed plate",
            step.step.index
        );
    }
    let errors = errors(&s.diagnostics);
    let mut joints = 0;
    if errors.is_empty() {
        // A joint on every contact a step closes; none on a discarded one.
        let built = s.joints.as_ref().expect("joints");
        for (c, contact) in contacts.iter().enumerate() {
            let closed = assembly.contact_step[c].is_some() && !assembly.discarded[c];
            assert_eq!(
                built.joints[c].is_some(),
                closed,
                "{file}: contact ({}, {})",
                model.plates[contact.a].name,
                model.plates[contact.b].name
            );
            joints += usize::from(closed);
        }
        // A closed, outward solid per plate.
        let meshes = s.meshes.as_ref().expect("meshes");
        for (p, plate) in model.plates.iter().enumerate() {
            let m = meshes.meshes[p]
                .as_ref()
                .unwrap_or_else(|| panic!("{file}: {} has no solid", plate.name));
            assert!(m.is_closed(), "{file}: the solid of {} is open", plate.name);
            assert!(m.volume() > 0.0, "{file}: {} is inside out", plate.name);
        }
    }
    Built {
        plates: model.plates.len(),
        steps: assembly.steps.len(),
        discarded: plan.discarded.len(),
        linked: plan.linked.len(),
        unjoined_steps,
        joints,
        errors,
    }
}

macro_rules! dataset {
    ($name:ident, $file:literal, plates: $n:expr, discarded: $d:expr, linked: $l:expr,
     unjoined: $u:expr, joints: $j:expr $(, errors: $e:expr)?) => {
        #[test]
        fn $name() {
            let got = build($file);
            #[allow(unused_mut, unused_assignments)]
            let mut errors: Vec<(String, usize)> = Vec::new();
            $(errors = $e.iter().map(|&(c, n): &(&str, usize)| (c.to_string(), n)).collect();)?
            assert_eq!(
                got,
                Built {
                    plates: $n,
                    steps: $n - 1,
                    discarded: $d,
                    linked: $l,
                    unjoined_steps: $u,
                    joints: $j,
                    errors,
                },
                "{}",
                $file
            );
            if got.errors.is_empty() {
                // `platesd build` of the same text exits 0.
                let project = Project::new(&[("s.plates", &source($file))]);
                project.platesd(&["build", "-q", "s.plates"]).success();
            }
        }
    };
}

// Half-lap slots that leave a plate across one of its corners take the
// corner out.
dataset!(cross_corners, "type_plates_name_cross_corners.xml", plates: 20, discarded: 0,
    linked: 0, unjoined: 8, joints: 11);
// Reciprocal crossings: a plate carries two crossings 33 mm apart, one in
// its upper half, one in its lower; by the default sense both slots open
// from its top side and cut into each other (P0606, 14 of them). The senses
// are chosen together (see joints::crossings; report.md lists the built
// half-laps whose sense was turned as adapted): every slot fits. A plate
// then travels the same way relative to every plate it crosses in its
// step, and no order keeps 4 of the 38 crossings; turning two of those as
// well (the slots fit as well) leaves 2 given up.
dataset!(
    cross_square_reciprocal_two_sides,
    "type_plates_name_cross_square_reciprocal_two_sides.xml",
    plates: 24, discarded: 2, linked: 0, unjoined: 0, joints: 36
);
// Key plates cross two main plates along lines 10–15° apart: no order
// keeps both crossings, and `auto` gives 60 up; the 101 seams the keys
// cross are joined by the keys, and `auto` gives their fingers up (both
// P0305), where the fingers would be cut by the keys' slots (P0606).
dataset!(cross_vda_hexshell, "type_plates_name_cross_vda_hexshell.xml", plates: 143,
    discarded: 161, linked: 101, unjoined: 0, joints: 142);
dataset!(hexbox_and_corner, "type_plates_name_hexbox_and_corner.xml", plates: 11,
    discarded: 0, linked: 0, unjoined: 1, joints: 21);
dataset!(
    joint_linking_vidychapel_one_layer,
    "type_plates_name_joint_linking_vidychapel_one_layer.xml",
    plates: 42, discarded: 20, linked: 0, unjoined: 0, joints: 47
);
dataset!(
    side_to_side_edge_inplane_hexshell,
    "type_plates_name_side_to_side_edge_inplane_hexshell.xml",
    plates: 23, discarded: 0, linked: 0, unjoined: 0, joints: 50
);
dataset!(
    side_to_side_edge_inplane_hilti_9_quads,
    "type_plates_name_side_to_side_edge_inplane_hilti_9_quads.xml",
    plates: 9, discarded: 0, linked: 0, unjoined: 1, joints: 12
);
dataset!(
    side_to_side_edge_outofplane_box,
    "type_plates_name_side_to_side_edge_outofplane_box.xml",
    plates: 6, discarded: 0, linked: 0, unjoined: 0, joints: 12
);
// The closed icosahedron: a plate closing on two placed mitred corners can
// only come in along its own normal, outside both corners' default domains,
// so `auto` gives contacts up, and where no kept contact leaves a free
// path, a plate comes in along its normal with all its contacts given up
// (10 steps close no kept contact).
dataset!(
    side_to_side_edge_outofplane_icosahedron,
    "type_plates_name_side_to_side_edge_outofplane_icosahedron.xml",
    plates: 20, discarded: 21, linked: 0, unjoined: 10, joints: 9
);
dataset!(
    side_to_side_edge_outofplane_tetra,
    "type_plates_name_side_to_side_edge_outofplane_tetra.xml",
    plates: 4, discarded: 0, linked: 0, unjoined: 0, joints: 6
);
dataset!(
    top_to_side_and_side_to_side_outofplane_annen_box,
    "type_plates_name_top_to_side_and_side_to_side_outofplane_annen_box.xml",
    plates: 4, discarded: 0, linked: 0, unjoined: 0, joints: 5
);
dataset!(top_to_side_box, "type_plates_name_top_to_side_box.xml", plates: 6, discarded: 0, linked: 0, unjoined: 0, joints: 12);
dataset!(top_to_side_pairs, "type_plates_name_top_to_side_pairs.xml", plates: 18,
    discarded: 0, linked: 0, unjoined: 8, joints: 9);
dataset!(top_to_top_pairs, "type_plates_name_top_to_top_pairs.xml", plates: 24,
    discarded: 0, linked: 0, unjoined: 11, joints: 12);

/// The text of two 20 mm plates whose side faces are `deg` apart and touch
/// along one line: `fold` turns the second plate about the line where the
/// two bottoms meet (the sides touch along the bottom edge), else about a
/// vertical line at one end of the side (the plates stay in one plane).
fn sides_apart(deg: f64, fold: bool) -> String {
    let (s, c) = deg.to_radians().sin_cos();
    let a =
        "plate a = extrude(outline: [(0,0,0), (200,0,0), (200,200,0), (0,200,0)], thickness: 20);";
    let b = if fold {
        let (x, z) = (200.0 + 200.0 * c, -200.0 * s);
        format!(
            "plate b = extrude(outline: [(200,0,0), ({x:.6},0,{z:.6}), ({x:.6},200,{z:.6}), (200,200,0)], thickness: 20);"
        )
    } else {
        // The side of b from (200, 0) runs at `deg` from a's side.
        let (x1, y1) = (200.0 + 200.0 * s, 200.0 * c);
        format!(
            "plate b = extrude(outline: [(200,0,0), (400,0,0), ({:.6},{y1:.6},0), ({x1:.6},{y1:.6},0)], thickness: 20);",
            x1 + 200.0
        )
    };
    format!("{a}\n{b}\nsequence [a, b];\n")
}

fn contacts_of(text: &str) -> usize {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/real_structures_sides.plates");
    let snapshot = Engine::new().solve(&source, text, &DiskFiles, &mut Timings::default());
    let s = &snapshot.solution;
    assert!(!s.has_errors(), "{:#?}", s.diagnostics);
    s.contacts.as_ref().expect("contacts").len()
}

/// Issue 9, real tolerances: two side faces 3.4° apart that touch along a
/// line (the VDA shell's slivers) are no contact, under the default
/// tolerances and under a planarity widened to 2.5 mm; parallel, the same
/// sides are one.
#[test]
fn side_faces_apart_by_more_than_the_angle_tolerance_touching_along_a_line_are_no_contact() {
    for fold in [true, false] {
        assert_eq!(contacts_of(&sides_apart(3.4, fold)), 0, "fold {fold}");
        let widened = format!("tolerance(planarity: 2.5mm);\n{}", sides_apart(3.4, fold));
        assert_eq!(contacts_of(&widened), 0, "fold {fold}, planarity 2.5 mm");
        assert_eq!(
            contacts_of(&sides_apart(0.0, fold)),
            1,
            "fold {fold}, parallel"
        );
    }
}

/// The most contacts any order of the closed icosahedron can keep, as the
/// assembly stage judges a step (docs/insertion.md, "The icosahedron"): a
/// step keeps a contact only if its plate closes it alone (two kept mitred
/// corners of one triangle admit no common direction) and its path along
/// that contact's insertion vector is free of every placed plate. An
/// exhaustive search over the placed sets (2^20, dynamic programming)
/// then bounds the kept contacts of every order; `auto` keeps 9.
#[test]
fn the_icosahedron_keeps_at_most_as_many_contacts_as_auto_finds() {
    use platesd::assembly::contact_domains::{default_domain, reconcile_equalities};
    use platesd::assembly::solve;
    let file = "type_plates_name_side_to_side_edge_outofplane_icosahedron.xml";
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/icosahedron.plates");
    let s = Engine::new()
        .solve(&path, &source(file), &DiskFiles, &mut Timings::default())
        .solution;
    let model = &s.model;
    let contacts = s.contacts.as_ref().expect("contacts");
    let n = model.plates.len();
    assert_eq!((n, contacts.len()), (20, 30));
    let plates: Vec<Option<&PlateGeometry>> =
        model.plates.iter().map(|p| p.geometry.as_ref()).collect();
    let geometry = |p: usize| plates[p].expect("a plate geometry");
    let angle = model.tolerance.angle;
    let mut neighbours = vec![Vec::new(); n];
    for (i, c) in contacts.iter().enumerate() {
        neighbours[c.a].push((i, c.b));
        neighbours[c.b].push((i, c.a));
    }
    // No plate closes two of its corners in one step.
    for (m, list) in neighbours.iter().enumerate() {
        for (k, &(c1, _)) in list.iter().enumerate() {
            for &(c2, _) in &list[k + 1..] {
                let mut both = default_domain(&contacts[c1], m, &plates);
                both.extend(default_domain(&contacts[c2], m, &plates));
                assert!(solve(&reconcile_equalities(&both, angle)).is_none());
            }
        }
    }
    // Per plate `m` and neighbour `f`: the plates in the way of `m` along
    // the insertion of their contact alone, as a bit set.
    let mut pieces = Pieces::default();
    let mut keeps: Vec<Vec<(usize, u32)>> = vec![Vec::new(); n];
    for m in 0..n {
        for &(c, f) in &neighbours[m] {
            let Some(ins) = solve(&reconcile_equalities(
                &default_domain(&contacts[c], m, &plates),
                angle,
            )) else {
                continue;
            };
            let mut blockers = 0u32;
            for x in (0..n).filter(|&x| x != m && x != f) {
                let hit = first_obstruction_cached(
                    &[(m, geometry(m))],
                    &[(x, geometry(x))],
                    ins.vector,
                    &model.tolerance,
                    &mut pieces,
                );
                if hit.is_some() {
                    blockers |= 1 << x;
                }
            }
            keeps[m].push((f, blockers));
        }
    }
    // best[S]: the most contacts kept placing the set S, in any order.
    let mut best = vec![u8::MAX; 1 << n];
    best[0] = 0;
    for set in 0..(1u32 << n) {
        let here = best[set as usize];
        if here == u8::MAX {
            continue;
        }
        for m in (0..n).filter(|&m| set & (1 << m) == 0) {
            let kept = keeps[m]
                .iter()
                .any(|&(f, blockers)| set & (1 << f) != 0 && set & blockers == 0);
            let next = &mut best[(set | 1 << m) as usize];
            let value = here + u8::from(kept);
            if *next == u8::MAX || value > *next {
                *next = value;
            }
        }
    }
    let most = best[(1 << n) - 1] as usize;
    let planned = build(file);
    assert_eq!(
        (most, contacts.len() - planned.discarded),
        (9, 9),
        "the most any order keeps, and what `auto` keeps"
    );
}
