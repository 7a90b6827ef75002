//! Assembly steps from the sequence tree (paper section 4.2): modules are
//! assembled deepest first, modules at the same depth from left to right;
//! inside a module of k elements, element i is inserted into the group
//! formed by elements 0..i−1, which makes k−1 steps.

use crate::diagnostics::Span;
use crate::model::{ElementKind, PlateId, Sequence};

/// One assembly step: a moving element inserted into a fixed group.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Step {
    /// 1-based position in the assembly order (as the paper numbers steps).
    pub index: usize,
    /// The module the step belongs to (index into `Sequence::modules`).
    pub module: usize,
    /// The moving element's position in its module (1..k).
    pub element: usize,
    /// The plates of the moving element (a plate, or a whole module).
    pub moving: Vec<PlateId>,
    /// The plates of the group it is inserted into.
    pub fixed: Vec<PlateId>,
    /// Where the moving element is written.
    pub span: Span,
}

/// Modules in assembly order: deepest first, then left to right (a
/// pre-order walk gives "left to right" at every depth).
pub fn module_order(sequence: &Sequence) -> Vec<usize> {
    let Some(root) = sequence.root else {
        return Vec::new();
    };
    // (depth, pre-order rank, module); iterative so that no input can
    // exhaust the stack, and each module is visited once even if the tree
    // were malformed.
    let mut found: Vec<(usize, usize, usize)> = Vec::new();
    let mut seen = vec![false; sequence.modules.len()];
    let mut stack = vec![(root, 0usize)];
    while let Some((m, depth)) = stack.pop() {
        if std::mem::replace(&mut seen[m], true) {
            continue;
        }
        found.push((depth, found.len(), m));
        for e in sequence.modules[m].elements.iter().rev() {
            if let ElementKind::Module(c) = e.kind {
                stack.push((c, depth + 1));
            }
        }
    }
    found.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    found.into_iter().map(|(_, _, m)| m).collect()
}

/// Every step, in assembly order.
pub fn steps(sequence: &Sequence) -> Vec<Step> {
    let mut out = Vec::new();
    for m in module_order(sequence) {
        let module = &sequence.modules[m];
        let mut fixed: Vec<PlateId> = Vec::new();
        for (i, e) in module.elements.iter().enumerate() {
            let plates = match e.kind {
                ElementKind::Plate(p) => vec![p],
                ElementKind::Module(c) => sequence.plates_of(c),
            };
            if i > 0 {
                out.push(Step {
                    index: out.len() + 1,
                    module: m,
                    element: i,
                    moving: plates.clone(),
                    fixed: fixed.clone(),
                    span: e.span,
                });
            }
            fixed.extend(plates);
        }
    }
    out
}

/// How a module is named in outputs: its name, `sequence` for the model,
/// or its path from the model for a bracket (`sequence[1][0]`).
pub fn module_label(sequence: &Sequence, module: usize) -> String {
    if let Some(name) = &sequence.modules[module].name {
        return name.clone();
    }
    let mut path = Vec::new();
    let mut m = module;
    let mut guard = 0;
    while let Some(parent) = sequence.modules[m].parent {
        guard += 1;
        if guard > sequence.modules.len() {
            break;
        }
        let at = sequence.modules[parent]
            .elements
            .iter()
            .position(|e| e.kind == ElementKind::Module(m))
            .unwrap_or(0);
        path.push(at);
        if let Some(name) = &sequence.modules[parent].name {
            return format!("{name}{}", brackets(&path));
        }
        m = parent;
    }
    format!("sequence{}", brackets(&path))
}

fn brackets(path: &[usize]) -> String {
    path.iter().rev().map(|i| format!("[{i}]")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Element, Module};

    /// A sequence tree from a bracket string of plate numbers.
    fn tree(text: &str) -> Sequence {
        fn parse(
            chars: &[u8],
            at: &mut usize,
            modules: &mut Vec<Module>,
            parent: Option<usize>,
        ) -> usize {
            let index = modules.len();
            modules.push(Module {
                name: None,
                elements: Vec::new(),
                span: Span::default(),
                parent,
            });
            *at += 1; // '['
            loop {
                match chars[*at] {
                    b']' => {
                        *at += 1;
                        return index;
                    }
                    b',' | b' ' => *at += 1,
                    b'[' => {
                        let child = parse(chars, at, modules, Some(index));
                        modules[index].elements.push(Element {
                            kind: ElementKind::Module(child),
                            span: Span::default(),
                        });
                    }
                    _ => {
                        let start = *at;
                        while chars[*at].is_ascii_digit() {
                            *at += 1;
                        }
                        let n: usize = std::str::from_utf8(&chars[start..*at])
                            .unwrap()
                            .parse()
                            .unwrap();
                        modules[index].elements.push(Element {
                            kind: ElementKind::Plate(n),
                            span: Span::new(n, n + 1),
                        });
                    }
                }
            }
        }
        let mut modules = Vec::new();
        let root = parse(text.as_bytes(), &mut 0, &mut modules, None);
        Sequence {
            modules,
            root: Some(root),
            explicit: true,
        }
    }

    #[test]
    fn the_papers_fig_11_sequence_gives_nine_steps_in_its_order() {
        let s = tree("[[0,[1,2,3],4],[[5,[6,7]],[8,9]]]");
        let steps = steps(&s);
        let got: Vec<(Vec<usize>, Vec<usize>)> = steps
            .iter()
            .map(|s| (s.moving.clone(), s.fixed.clone()))
            .collect();
        assert_eq!(
            got,
            vec![
                (vec![7], vec![6]), // [6,7]
                (vec![2], vec![1]), // [1,2,3]
                (vec![3], vec![1, 2]),
                (vec![6, 7], vec![5]),    // [5,[6,7]]
                (vec![9], vec![8]),       // [8,9]
                (vec![1, 2, 3], vec![0]), // [0,[1,2,3],4]
                (vec![4], vec![0, 1, 2, 3]),
                (vec![8, 9], vec![5, 6, 7]), // [[5,[6,7]],[8,9]]
                (vec![5, 6, 7, 8, 9], vec![0, 1, 2, 3, 4]), // the model
            ]
        );
        assert_eq!(
            steps.iter().map(|s| s.index).collect::<Vec<_>>(),
            (1..=9).collect::<Vec<_>>()
        );
        let labels: Vec<String> = module_order(&s)
            .into_iter()
            .map(|m| module_label(&s, m))
            .collect();
        assert_eq!(
            labels,
            [
                "sequence[1][0][1]",
                "sequence[0][1]",
                "sequence[1][0]",
                "sequence[1][1]",
                "sequence[0]",
                "sequence[1]",
                "sequence"
            ]
        );
    }

    #[test]
    fn a_module_of_k_elements_has_k_minus_one_steps() {
        assert_eq!(steps(&tree("[0]")).len(), 0);
        assert_eq!(steps(&tree("[0,1,2,3,4]")).len(), 4);
        assert_eq!(steps(&tree("[[0,1],[2,3]]")).len(), 3);
    }
}
