//! The stage on small plates, and the notch figure of docs/fabrication.md.

use std::fmt::Write as _;
use std::sync::Arc;

use super::*;
use crate::joints::testkit::slab;

fn machine(axes: u32, tool: f64, notch: &'static str) -> Machine {
    Machine {
        axes,
        tool,
        notch,
        ..Machine::default()
    }
}

fn l_plate() -> Arc<PlateContours> {
    Arc::new(PlateContours::of(&slab(
        &[
            [0., 0., 0.],
            [80., 0., 0.],
            [80., 30., 0.],
            [30., 30., 0.],
            [30., 60., 0.],
            [0., 60., 0.],
        ],
        12.0,
    )))
}

#[test]
fn an_l_plate_is_cut_in_passes_with_one_notch() {
    let planned = plan_contours(&[l_plate()], &machine(3, 8.0, "dogbone"), 1e-3);
    let plan = planned[0].plan.as_ref().expect("planned");
    assert_eq!(plan.stock, [80.0, 60.0, 12.0]);
    assert_eq!(plan.cuts.len(), 1);
    assert_eq!(plan.cuts[0].kind, CutKind::Contour);
    // 12 mm + 1 mm overcut in passes of at most 10 mm: 2.
    assert_eq!((plan.passes, plan.notches), (2, 1));
    assert!(plan.notched.is_some());
    // Every move after the first starts from where the last one ended;
    // the time is at least the feed length at the feed rate.
    let cut_len: f64 = plan.cuts[0]
        .moves
        .windows(2)
        .filter(|w| matches!(w[1], Move::Feed(_)))
        .map(|w| (w[1].pose().tip - w[0].pose().tip).norm())
        .sum();
    assert!(plan.time_s >= cut_len / 6000.0 * 60.0 - 1e-9);
}

#[test]
fn a_tool_wider_than_a_gap_is_refused() {
    // A 10 mm slot.
    let u = Arc::new(PlateContours::of(&slab(
        &[
            [0., 0., 0.],
            [60., 0., 0.],
            [60., 50., 0.],
            [35., 50., 0.],
            [35., 20., 0.],
            [25., 20., 0.],
            [25., 50., 0.],
            [0., 50., 0.],
        ],
        10.0,
    )));
    let refused = plan_contours(std::slice::from_ref(&u), &machine(3, 12.0, "dogbone"), 1e-3);
    assert!(refused[0].plan.is_none());
    assert_eq!(refused[0].findings[0].code, code::NARROWER_THAN_TOOL);
    assert!(
        refused[0].findings[0].message.contains("10.0 mm"),
        "{:?}",
        refused[0].findings
    );
    let ok = plan_contours(&[u], &machine(3, 8.0, "tbone"), 1e-3);
    assert_eq!(ok[0].plan.as_ref().unwrap().notches, 2);
}

#[test]
fn a_bed_smaller_than_the_stock_is_refused() {
    let m = Machine {
        bed: Some((70.0, 70.0)),
        ..machine(3, 8.0, "dogbone")
    };
    let p = plan_contours(&[l_plate()], &m, 1e-3);
    assert_eq!(p[0].findings[0].code, code::LARGER_THAN_BED);
    let m = Machine {
        bed: Some((60.0, 80.0)),
        ..m
    };
    assert!(
        plan_contours(&[l_plate()], &m, 1e-3)[0].plan.is_some(),
        "turned on the bed"
    );
}

#[test]
fn planning_the_same_plate_twice_gives_the_same_plan() {
    let c = l_plate();
    let a = plan_contours(std::slice::from_ref(&c), &machine(5, 8.0, "tbone"), 1e-3);
    let b = plan_contours(&[c], &machine(5, 8.0, "tbone"), 1e-3);
    assert_eq!(a[0], b[0]);
}

/// The figure of docs/fabrication.md (Fig. 17 of the paper): an inside
/// corner and a mortise, each milled plainly, with dog-bones and with
/// T-bones, drawn from the stage's own notch geometry. `PLATESD_BLESS=1`
/// rewrites it.
#[test]
fn the_notch_figure_of_the_docs_is_current() {
    let r = 6.0;
    let corner = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(90.0, 0.0, 0.0),
        Point3::new(90.0, 40.0, 0.0),
        Point3::new(40.0, 40.0, 0.0),
        Point3::new(40.0, 90.0, 0.0),
        Point3::new(0.0, 90.0, 0.0),
    ];
    let mut svg = String::from(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"-20 -30 420 150\" font-family=\"sans-serif\" font-size=\"8\">\n",
    );
    for (k, (notch, title)) in [
        (Notch::None, "notch: none"),
        (Notch::Dogbone, "notch: dogbone"),
        (Notch::Tbone, "notch: tbone"),
    ]
    .into_iter()
    .enumerate()
    {
        let dx = k as f64 * 135.0;
        let map = |p: &Point3| format!("{:.2},{:.2}", p.x + dx, 100.0 - p.y);
        // The part, notched.
        let mut outline = Vec::new();
        for i in 0..corner.len() {
            let (prev, at, next) = (
                corner[(i + corner.len() - 1) % corner.len()],
                corner[i],
                corner[(i + 1) % corner.len()],
            );
            match (i == 3)
                .then(|| toolpath::notch_centre(&prev, &at, &next, r, notch))
                .flatten()
            {
                Some(c) => outline.extend(toolpath::notch_outline(&prev, &at, &next, &c, r, 16)),
                None => outline.push(at),
            }
        }
        let pts: Vec<String> = outline.iter().map(map).collect();
        let _ = writeln!(
            svg,
            "<polygon points=\"{}\" fill=\"#e8d2a6\" stroke=\"#7a5a2a\" stroke-width=\"0.8\"/>",
            pts.join(" ")
        );
        // The tool centre's path and the tool at the corner.
        let flat: Vec<Point3> = corner.to_vec();
        let (stations, _) = toolpath::loop_3axis(&flat, r, 1.0, notch, 1e-3);
        let path: Vec<String> = stations.iter().map(|s| map(&s.low)).collect();
        let _ = writeln!(
            svg,
            "<polygon points=\"{}\" fill=\"none\" stroke=\"#1f5fa8\" stroke-width=\"0.6\" stroke-dasharray=\"2 1.5\"/>",
            path.join(" ")
        );
        for s in stations
            .iter()
            .filter(|s| (s.low - corner[3]).norm() <= r * 1.5)
        {
            let _ = writeln!(
                svg,
                "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{r}\" fill=\"#1f5fa8\" fill-opacity=\"0.15\" stroke=\"#1f5fa8\" stroke-width=\"0.4\"/>",
                s.low.x + dx,
                100.0 - s.low.y
            );
        }
        let _ = writeln!(svg, "<text x=\"{:.0}\" y=\"-15\">{title}</text>", dx + 20.0);
    }
    svg.push_str("<text x=\"0\" y=\"118\">part (brown), tool centre path (dashed), tool ⌀ 12 mm at the inside corner (blue)</text>\n</svg>\n");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/fabrication-notches.svg");
    if std::env::var_os("PLATESD_BLESS").is_some() {
        std::fs::write(path, &svg).unwrap();
    }
    let on_disk = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        on_disk == svg,
        "docs/fabrication-notches.svg is stale: run with PLATESD_BLESS=1"
    );
}
