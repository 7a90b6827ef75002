//! Unit tests of the lowering: a source is parsed, lowered with no
//! geometry files, and the [`Model`] and diagnostics are read directly (the
//! CLI tests see them only through their printed form).

use super::*;
use crate::diagnostics::Severity;
use crate::model::ElementKind;
use crate::syntax::parse;

/// Lowers `source`, which must be free of syntax errors.
fn lowered(source: &str) -> (Model, Vec<Diagnostic>) {
    let (model, _, diagnostics) = lowered_map(source);
    (model, diagnostics)
}

/// [`lowered`], with the source map.
fn lowered_map(source: &str) -> (Model, SourceMap, Vec<Diagnostic>) {
    let parsed = parse(source);
    assert!(parsed.diagnostics.is_empty(), "{:?}", parsed.diagnostics);
    lower(&parsed.file, &GeometryBytes::new())
}

/// The first diagnostic of `code`; fails the test if there is none.
fn first(diagnostics: &[Diagnostic], code: crate::diagnostics::Code) -> &Diagnostic {
    diagnostics
        .iter()
        .find(|d| d.code == code)
        .unwrap_or_else(|| panic!("no {code} in {diagnostics:?}"))
}

/// The text a span covers.
fn text(source: &str, span: Span) -> &str {
    &source[span.start..span.end]
}

/// A 100 × 50 rectangle at height `z`, extruded by `t` (both in the file's units).
fn slab(name: &str, z: f64, t: &str) -> String {
    format!(
        "plate {name} = extrude(outline: [(0, 0, {z}), (100, 0, {z}), (100, 50, {z}), (0, 50, {z})], thickness: {t});\n"
    )
}

#[test]
fn bare_lengths_are_in_the_files_unit_and_suffixed_ones_in_their_own() {
    let source = format!(
        "units cm;\n{}{}",
        slab("a", 0.0, "2"),
        slab("b", 2.0, "24mm")
    );
    let (model, map, diagnostics) = lowered_map(&source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    assert_eq!(model.units, LengthUnit::Cm);
    let a = model.plates[0].geometry.as_ref().expect("a is valid");
    let b = model.plates[1].geometry.as_ref().expect("b is valid");
    // 2 (cm) is 20 mm; 24mm stays 24 mm; the outline's 100 (cm) is 1 m.
    assert!((a.thickness - 20.0).abs() < 1e-9, "{}", a.thickness);
    assert!((b.thickness - 24.0).abs() < 1e-9, "{}", b.thickness);
    assert!((a.area - 1000.0 * 500.0).abs() < 1e-6, "{}", a.area);
    assert_eq!(model.plates[0].origin, PlateOrigin::Inline);
    assert_eq!(text(&source, map.plates[1].decl), "b");
}

#[test]
fn a_second_units_is_an_error_at_it_with_the_first_as_related() {
    let source = "units cm;\nunits m;\n";
    let (model, diagnostics) = lowered(source);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    let d = &diagnostics[0];
    assert_eq!(d.code, code::UNITS_MISPLACED);
    assert_eq!(d.severity, Severity::Error);
    assert_eq!(text(source, d.span), "units m;");
    assert_eq!(d.related.len(), 1);
    assert_eq!(text(source, d.related[0].span), "units cm;");
    // The first one holds.
    assert_eq!(model.units, LengthUnit::Cm);
}

#[test]
fn units_after_a_length_is_an_error_pointing_at_the_length() {
    let source = format!("{}units cm;\n", slab("a", 0.0, "20"));
    let (_, diagnostics) = lowered(&source);
    let d = first(&diagnostics, code::UNITS_MISPLACED);
    assert_eq!(text(&source, d.span), "units cm;");
    assert_eq!(d.related.len(), 1);
    assert!(
        text(&source, d.related[0].span).starts_with("plate a = extrude("),
        "{:?}",
        d.related
    );
}

#[test]
fn without_a_sequence_the_plates_are_assembled_in_declaration_order() {
    let source = format!(
        "{}{}{}",
        slab("c", 0.0, "20"),
        slab("a", 20.0, "20"),
        slab("b", 40.0, "20")
    );
    let (model, diagnostics) = lowered(&source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    assert!(!model.sequence.explicit);
    let root = &model.sequence.modules[model.sequence.root.expect("a root")];
    let order: Vec<ElementKind> = root.elements.iter().map(|e| e.kind).collect();
    assert_eq!(
        order,
        vec![
            ElementKind::Plate(0),
            ElementKind::Plate(1),
            ElementKind::Plate(2)
        ]
    );
}

#[test]
fn brackets_and_named_modules_become_modules_with_their_parents() {
    let source = format!(
        "{}{}{}{}module pair = [b, c];\nsequence [a, pair, [d]];\n",
        slab("a", 0.0, "20"),
        slab("b", 20.0, "20"),
        slab("c", 40.0, "20"),
        slab("d", 60.0, "20")
    );
    let (model, map, diagnostics) = lowered_map(&source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let sequence = &model.sequence;
    assert!(sequence.explicit);
    // Named modules first: `pair` is module 0.
    let pair = &sequence.modules[0];
    assert_eq!(pair.name.as_deref(), Some("pair"));
    let root_id = sequence.root.expect("a root");
    assert_eq!(pair.parent, Some(root_id));
    let root = &sequence.modules[root_id];
    assert_eq!(root.elements.len(), 3);
    assert_eq!(root.elements[0].kind, ElementKind::Plate(0));
    assert_eq!(root.elements[1].kind, ElementKind::Module(0));
    let ElementKind::Module(bracket) = root.elements[2].kind else {
        panic!("the bracket is a module: {:?}", root.elements[2]);
    };
    assert_eq!(sequence.modules[bracket].name, None);
    assert_eq!(sequence.modules[bracket].parent, Some(root_id));
    assert_eq!(text(&source, map.modules[root_id].elements[1]), "pair");
}

#[test]
fn a_misspelt_plate_is_unknown_with_a_suggestion() {
    let source = format!(
        "{}{}sequence [lid, bsae];\n",
        slab("lid", 0.0, "20"),
        slab("base", 20.0, "20")
    );
    let (_, diagnostics) = lowered(&source);
    let unknown: Vec<&Diagnostic> = diagnostics
        .iter()
        .filter(|d| d.code == code::UNKNOWN_NAME)
        .collect();
    assert_eq!(unknown.len(), 1, "{diagnostics:?}");
    assert_eq!(text(&source, unknown[0].span), "bsae");
    let said = format!(
        "{} {} {:?}",
        unknown[0].message, unknown[0].label, unknown[0].notes
    );
    assert!(said.contains("base"), "no suggestion in: {said}");
}

#[test]
fn a_plate_declared_twice_is_a_duplicate_pointing_at_the_first() {
    let source = format!("{}{}", slab("a", 0.0, "20"), slab("a", 20.0, "20"));
    let (model, diagnostics) = lowered(&source);
    let d = first(&diagnostics, code::DUPLICATE_NAME);
    assert_eq!(d.span.start, source.rfind("a =").expect("second a"));
    assert_eq!(d.related.first().map(|r| r.span.start), source.find("a ="));
    // The model is still returned, as complete as the errors allow.
    assert!(!model.plates.is_empty());
}

#[test]
fn contacts_keep_the_order_written_and_their_actions() {
    let source = format!(
        "{}{}{}contact(b, a): none;\ncontact(a, c): finger(count: 2);\ncontact(c, b): default;\n",
        slab("a", 0.0, "20"),
        slab("b", 20.0, "20"),
        slab("c", 40.0, "20")
    );
    let (model, map, diagnostics) = lowered_map(&source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let pairs: Vec<(PlateId, PlateId)> = model.contacts.iter().map(|c| (c.a, c.b)).collect();
    assert_eq!(pairs, vec![(1, 0), (0, 2), (2, 1)]);
    assert_eq!(model.contacts[0].action, ContactAction::Discard);
    match &model.contacts[1].action {
        ContactAction::Keep {
            joint: Some(j),
            insertion: None,
        } => {
            assert_eq!(j.kind, JointKind::Finger);
            assert_eq!(j.value("count"), Some(2.0));
        }
        other => panic!("a finger was written: {other:?}"),
    }
    assert_eq!(
        model.contacts[2].action,
        ContactAction::Keep {
            joint: None,
            insertion: None
        }
    );
    assert_eq!(text(&source, map.contacts[1].joint), "finger");
}

#[test]
fn a_contact_of_a_plate_with_itself_is_refused() {
    let source = format!("{}contact(a, a): none;\n", slab("a", 0.0, "20"));
    let (model, diagnostics) = lowered(&source);
    assert!(
        diagnostics
            .iter()
            .any(|d| d.code == code::DUPLICATE_CONTACT),
        "{diagnostics:?}"
    );
    assert!(model.contacts.is_empty(), "{:?}", model.contacts);
}

#[test]
fn joint_defaults_are_per_contact_type_in_the_files_units() {
    let source = "units cm;\njoints {\n    side_to_face: tenon(count: 3, width: 4);\n    side_to_side: finger(width: 30mm);\n}\n";
    let (model, diagnostics) = lowered(source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let tenon = &model.joint_defaults[&ContactType::SideToFace].joint;
    assert_eq!(tenon.kind, JointKind::Tenon);
    assert_eq!(tenon.value("count"), Some(3.0));
    // A length is stored in mm; a count is a bare number.
    assert_eq!(tenon.value("width"), Some(40.0));
    // Derived default: a tenon's end width is its width.
    assert_eq!(tenon.value("end_width"), Some(40.0));
    let finger = &model.joint_defaults[&ContactType::SideToSide].joint;
    assert_eq!(finger.value("width"), Some(30.0));
    assert!(!model.joint_defaults.contains_key(&ContactType::FaceToFace));
}

#[test]
fn a_misspelt_joint_parameter_is_unknown_at_its_name() {
    let source = "joints {\n    side_to_side: finger(widht: 30);\n}\n";
    let (_, diagnostics) = lowered(source);
    let d = first(&diagnostics, code::UNKNOWN_PARAMETER);
    assert_eq!(text(source, d.span), "widht");
    let said = format!("{} {} {:?}", d.message, d.label, d.notes);
    assert!(said.contains("width"), "no suggestion in: {said}");
}

#[test]
fn a_tolerance_is_stored_in_mm_and_radians() {
    let source = "units cm;\ntolerance(distance: 0.05, angle: 1deg);\n";
    let (model, diagnostics) = lowered(source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    assert!(
        (model.tolerance.distance - 0.5).abs() < 1e-12,
        "{}",
        model.tolerance.distance
    );
    assert!((model.tolerance.angle - 1f64.to_radians()).abs() < 1e-12);
    // The others keep their defaults.
    assert_eq!(model.tolerance.area, Tolerance::default().area);
}

#[test]
fn an_import_of_a_missing_file_is_an_error_at_its_path_and_brings_no_plate() {
    let source = "import \"nowhere.xml\" as m;\n";
    let parsed = parse(source);
    assert!(parsed.diagnostics.is_empty());
    let mut bytes = GeometryBytes::new();
    bytes.insert(
        "nowhere.xml".into(),
        Err("No such file or directory".into()),
    );
    let (model, _, diagnostics) = lower(&parsed.file, &bytes);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    assert_eq!(text(source, diagnostics[0].span), "\"nowhere.xml\"");
    assert_eq!(model.imports.len(), 1);
    assert_eq!(model.imports[0].name, "m");
    assert!(model.imports[0].plates.is_empty());
    assert!(model.plates.is_empty());
}
