//! Assembly planning (`sequence auto;`, src/assembly/plan.rs): the assembly
//! stage with the order planned, against the same stage on a written order
//! (the difference is the planner's cost).
//!
//! - the 143-plate IBOIS hexshell (`benches/data/hexshell.xml`), target
//!   well under 100 ms;
//! - a generated two-layer grid of 2 × 27 × 27 = 1,458 plates (each upper
//!   plate face to face on four lower ones, side to side in each layer),
//!   target under 1 s.
//!
//! Run with `cargo bench --bench plan`; figures in docs/benchmarks.md.

mod common;

use platesd::assembly::{Assembly, assemble};
use platesd::model::{FromBytes, GeometryBytes, Model, lower_with};
use platesd::syntax;
use platesd::topology::{Contact, detect};

fn main() {
    divan::main();
}

const HEXSHELL_XML: &[u8] = include_bytes!("data/hexshell.xml");

/// The model and contacts of `text`, whose one import (if any) is
/// `hexshell.xml`.
fn prepared(text: &str) -> (Model, Vec<Contact>) {
    let parsed = syntax::parse(text);
    assert!(parsed.diagnostics.is_empty(), "{:?}", parsed.diagnostics);
    let mut bytes = GeometryBytes::new();
    bytes.insert("hexshell.xml".into(), Ok(HEXSHELL_XML.to_vec()));
    let (model, _, diagnostics) = lower_with(&parsed.file, &mut FromBytes(&bytes));
    assert!(!diagnostics.iter().any(|d| d.is_error()), "{diagnostics:?}");
    let plates: Vec<_> = model.plates.iter().map(|p| p.geometry.as_ref()).collect();
    let contacts = detect(&plates, &model.tolerance);
    (model, contacts)
}

fn check(model: &Model, contacts: &[Contact]) -> Assembly {
    let (assembly, _) = assemble(model, contacts);
    assert_eq!(assembly.steps.len() + 1, model.plates.len());
    assembly
}

/// The grid of `common::model`, its written sequence replaced.
fn grid(k: usize, sequence: &str) -> String {
    let text = common::model(k);
    let start = text.find("sequence [").expect("the grid has a sequence");
    let end = start + text[start..].find(";\n").expect("it ends") + 2;
    // The grid's one written constraint assumes the written order.
    let text = text.replace(
        "contact(p1_0_0, p0_0_0): dowel(count: 2, circle: 20) insertion cone((0, 0, -1), 30deg);\n",
        "",
    );
    format!("{}{sequence}\n{}", &text[..start], &text[end..])
}

#[divan::bench(args = ["auto", "written"])]
fn hexshell(bencher: divan::Bencher, order: &str) {
    let sequence = if order == "auto" {
        "sequence auto;\n"
    } else {
        ""
    };
    let (model, contacts) = prepared(&format!("import \"hexshell.xml\" as shell;\n{sequence}"));
    bencher.bench(|| check(&model, &contacts));
}

#[divan::bench(args = ["auto", "written"], sample_count = 10)]
fn grid_1458(bencher: divan::Bencher, order: &str) {
    // Without a sequence, the written order is the declaration order.
    let sequence = if order == "auto" {
        "sequence auto;"
    } else {
        ""
    };
    let (model, contacts) = prepared(&grid(27, sequence));
    bencher.bench(|| check(&model, &contacts));
}
