use super::*;
use crate::assembly::contact_domains::crossing_travel;
use crate::model::PlateGeometry;
use crate::solve::Solution;

/// Plate `p` (20 mm, in the plane x = 0..20, 1000 × 100 mm) is crossed by
/// `q1` near its top (z 70–130) and by `q2`, a long bar rising at 30°,
/// near its bottom (z 0–55), 15 mm apart along `p`: the slots of both
/// overlap in y. Both crossing plates' centroids lie above `p`'s, so by
/// the default sense both of `p`'s slots open from its top side and cut
/// into each other; `q2`'s slot in `p` belongs at the bottom.
const TWO_CROSSINGS: &str = "\
plate p = extrude(outline: [(0,0,0), (0,1000,0), (0,1000,100), (0,0,100)], thickness: 20);
plate q1 = extrude(outline: [(-500,480,70), (30,480,70), (30,480,130), (-500,480,130)], thickness: 20);
plate q2 = extrude(outline: [(-50,495,-40), (1000,495,566.22), (1000,495,626.22), (-50,495,20)], thickness: 20);
";

fn solved(text: &str) -> std::sync::Arc<Solution> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/crossings.plates");
    crate::engine::Engine::new()
        .solve(
            &path,
            text,
            &crate::engine::DiskFiles,
            &mut crate::solve::Timings::default(),
        )
        .solution
}

fn chosen(s: &Solution) -> Crossings {
    let contacts = s.contacts.as_deref().expect("contacts");
    let plates: Vec<Option<&PlateGeometry>> =
        s.model.plates.iter().map(|p| p.geometry.as_ref()).collect();
    choose(&s.model, contacts, &vec![false; contacts.len()], &|c| {
        crossing_travel(c, &plates)
    })
}

fn errors(s: &Solution) -> Vec<String> {
    s.diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect()
}

#[test]
fn two_crossings_close_together_open_from_opposite_sides() {
    let s = solved(&format!("{TWO_CROSSINGS}sequence [q1, p, q2];\n"));
    let contacts = s.contacts.as_deref().expect("contacts");
    let pairs: Vec<(usize, usize, ContactType)> =
        contacts.iter().map(|c| (c.a, c.b, c.kind)).collect();
    assert_eq!(
        pairs,
        [
            (0, 1, ContactType::Intersecting),
            (0, 2, ContactType::Intersecting)
        ]
    );
    let c = chosen(&s);
    // `p`'s crossing with `q2` is turned: `p` travels down relative to
    // `q2`, so that its slot opens from its bottom side.
    assert_eq!(c.turned, [1]);
    let down = c.travel[1].expect("a chosen sense");
    assert!((down + Vector3::z()).norm() < 1e-9, "{down:?}");
    let up = c.travel[0].expect("a chosen sense");
    assert!((up - Vector3::z()).norm() < 1e-9, "{up:?}");
    // And the model builds: both half-laps, the turned one reported.
    assert_eq!(errors(&s), Vec::<String>::new());
    let joints = s.joints.as_deref().expect("joints");
    let adapted: Vec<Option<&str>> = joints
        .joints
        .iter()
        .map(|j| {
            j.as_ref()
                .expect("a joint")
                .adapted
                .as_ref()
                .map(|a| a.written.as_str())
        })
        .collect();
    assert_eq!(
        adapted,
        [None, Some("default insertion direction((0, 0, 1))")],
        "q2 moves up onto p"
    );
    // report.md lists it among the adapted joints.
    let report = crate::output::report::report(
        &s.model,
        "crossings.plates",
        "",
        contacts,
        s.assembly.as_ref().expect("an assembly"),
        Some(joints),
        &s.diagnostics,
    );
    let line = report
        .lines()
        .find(|l| l.contains("sense along the crossing line turned"))
        .unwrap_or_else(|| panic!("no turned joint in:\n{report}"));
    assert!(
        line.starts_with("| 1 | `p` | `q2` |")
            && line.contains("`default insertion direction((0, 0, 1))`"),
        "{line}"
    );
}

#[test]
fn a_written_sense_keeps_its_error() {
    // The designer's half-lap keeps the default sense, and its overlap
    // (`q1` comes last, from above: `q2` moving down would pass through it).
    let s = solved(&format!(
        "{TWO_CROSSINGS}sequence [q2, p, q1];\ncontact(p, q2): halflap(depth: 0.5);\n"
    ));
    assert!(chosen(&s).turned.is_empty());
    let e = errors(&s);
    assert!(
        e.len() == 1 && e[0].starts_with("P0606"),
        "the slots still overlap: {e:?}"
    );
}

#[test]
fn crossings_that_fit_keep_the_default_sense() {
    // `q2` moved along `p`, away from `q1`: both slots open from the top.
    let text = TWO_CROSSINGS.replace(",495,", ",695,");
    let s = solved(&format!("{text}sequence [q1, p, q2];\n"));
    let c = chosen(&s);
    assert!(c.turned.is_empty() && c.travel.iter().all(Option::is_none));
    assert_eq!(errors(&s), Vec::<String>::new());
}

#[test]
fn the_branch_and_bound_finds_two_turns_that_no_single_turn_shows() {
    // Contact 0's default half-lap cannot be built; turned, it clashes
    // with contact 1 in its default sense, but not turned: turning 0 alone
    // gains nothing (the descent stops), turning both fits.
    let clash01 = [[false, false], [true, false]];
    let transposed = [[false, true], [false, false]];
    let p = Problem {
        values: vec![[true, true], [true, true], [true, false]],
        builds: vec![[false, true], [true, true], [true, false]],
        pairs: vec![vec![(1, clash01)], vec![(0, transposed)], vec![]],
    };
    assert_eq!(p.violations(&[false, false, false]), 1);
    assert_eq!(p.violations(&[true, false, false]), 1);
    assert_eq!(p.solve(), Some(vec![true, true, false]));
    // A contact that may not turn stays: nothing better than the default.
    let fixed = Problem {
        values: vec![[true, false], [true, true], [true, false]],
        ..p
    };
    assert_eq!(fixed.solve(), None);
}
