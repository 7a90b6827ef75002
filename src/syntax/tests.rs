//! tests
#[test]
fn scratch() {
    let inputs = [
        "units mm",
        "units mm\nplate a = extrude(thickness: 3);",
        "plat a = x;",
        "123;",
        "plate plate = x;",
        "module m = [a, module, b];",
        "sequence [a b];",
        "sequence [a, 5];",
        "tolerance(distance 0.1mm);",
        "machine router(post: linuxcnc axes: 5);",
        "contact(a, b): insertion cone();",
        "contact(a, b): dowel plate;",
        "contact(a b): none;",
        "plate a = 5;",
        "plate a = box.;",
        "plate a = box.1a;",
        "joints { edgewise dovetail; }",
        "joints { edgewise: dovetail }",
        "joints { edgewise: dovetail;",
        "import \"x\" as plate;",
        "import \"x\" m;",
        "robot r(stack: (1, 2,), approach: 12in, speed: 1e);",
        "output \"a\\nb\";",
        "output \"abc",
        "machine m(post: plate);",
        "cone((0,0,-1), 30deg);",
        "tolerance(a: 1, 2);",
        "joints { } ;",
        "tolerance(a: 1) @",
        "plate x = extrude(outline: [(0,0,0), (1,0,0)], thickness: 20,);",
        "contact(a, b): none insertion cone();",
        "contact(a, b):;",
        "tolerance(plate);",
        "units 5;",
    ];
    for i in inputs {
        let p = super::parse(i);
        println!("{i:?}\n  stmts={}", p.file.statements.len());
        for d in p.diagnostics {
            println!("  {} [{}..{}] {:?} {:?} label={:?} notes={:?}", d.code, d.span.start, d.span.end, &i[d.span.start..d.span.end], d.message, d.label, d.notes);
        }
    }
}
