//! Assembly steps from the sequence tree (paper section 4.2): modules are
//! assembled deepest first, modules at the same depth from left to right;
//! inside a module of k elements, element i is inserted into the group
//! formed by elements 0..i−1, which makes k−1 steps.
//!
//! A module's plates are listed once, in the order they are placed
//! ([`Steps::placed`]); a step names its moving element and its fixed group
//! as ranges of that list. The fixed group of step i is the module's
//! plates placed before it, so storing it whole in every step would take
//! memory growing with the square of the plates (10,000 plates, 400 MB).

use std::ops::Range;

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
    /// The plates of the moving element (a plate, or a whole module): a
    /// range of [`Steps::placed`].
    pub moving: Range<usize>,
    /// The plates of the group it is inserted into: the range of
    /// [`Steps::placed`] just before `moving`.
    pub fixed: Range<usize>,
    /// The moving element's index in its module as the file writes it:
    /// `element`, unless an `auto` plan reordered the module. A stage names
    /// the step's place with it (`Locus::Element(module, written)`).
    pub written: usize,
}

/// The steps of a sequence, with the plates they name.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Steps {
    /// Each module's plates in the order they are placed, module after
    /// module in assembly order.
    pub placed: Vec<PlateId>,
    /// Every step, in assembly order.
    pub steps: Vec<Step>,
}

impl Steps {
    /// The plates of a step's moving element.
    pub fn moving(&self, step: &Step) -> &[PlateId] {
        &self.placed[step.moving.clone()]
    }

    /// The plates of a step's fixed group.
    pub fn fixed(&self, step: &Step) -> &[PlateId] {
        &self.placed[step.fixed.clone()]
    }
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
pub fn steps(sequence: &Sequence) -> Steps {
    let mut out = Steps::default();
    for m in module_order(sequence) {
        let module = &sequence.modules[m];
        let start = out.placed.len();
        for (i, e) in module.elements.iter().enumerate() {
            let at = out.placed.len();
            match e.kind {
                ElementKind::Plate(p) => out.placed.push(p),
                ElementKind::Module(c) => out.placed.extend(sequence.plates_of(c)),
            }
            if i > 0 {
                out.steps.push(Step {
                    index: out.steps.len() + 1,
                    module: m,
                    element: i,
                    moving: at..out.placed.len(),
                    fixed: start..at,
                    written: i,
                });
            }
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
                parent,
                auto: false,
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
            .steps
            .iter()
            .map(|s| (steps.moving(s).to_vec(), steps.fixed(s).to_vec()))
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
            steps.steps.iter().map(|s| s.index).collect::<Vec<_>>(),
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
        assert_eq!(steps(&tree("[0]")).steps.len(), 0);
        assert_eq!(steps(&tree("[0,1,2,3,4]")).steps.len(), 4);
        assert_eq!(steps(&tree("[[0,1],[2,3]]")).steps.len(), 3);
    }

    #[test]
    fn the_plates_of_a_flat_sequence_are_listed_once() {
        // Storage linear in the plates: a flat sequence of n plates lists n
        // plates, however many steps share them (a copy of each fixed group
        // would list n(n−1)/2 more).
        let n = 300;
        let list: Vec<String> = (0..n).map(|i| i.to_string()).collect();
        let s = steps(&tree(&format!("[{}]", list.join(","))));
        assert_eq!(s.steps.len(), n - 1);
        assert_eq!(s.placed.len(), n);
        assert_eq!(s.fixed(&s.steps[n - 2]).len(), n - 1);
    }
}
