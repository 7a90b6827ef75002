//! `textDocument/signatureHelp`: inside the parentheses of a joint, a shape
//! (`extrude`, `loft`), a constraint (`cone`, `direction`), `machine`,
//! `robot` or `tolerance`, the form's parameters with their defaults, the
//! one being written active.
//!
//! Worked out from the text before the cursor (as completion is), since the
//! call being typed rarely parses.

use crate::ide::Analysis;
use crate::ide::context::{self, Context};
use crate::ide::describe::parameter;
use crate::model::schema_of;

/// A form's signature: `dowel(count: 2, radius: 4)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Signature {
    /// The whole signature.
    pub label: String,
    /// Each parameter: its part of the label (`count: 2`) and its
    /// documentation in Markdown.
    pub parameters: Vec<(String, String)>,
    /// The parameter being written, by index.
    pub active: Option<u32>,
}

/// The signature of the form whose arguments `offset` of the current text
/// is in.
pub fn signature_help(a: &Analysis, offset: usize) -> Option<Signature> {
    let text = a.current;
    let Context::Args {
        form,
        value_of,
        given,
    } = context::at(text.get(..offset)?)
    else {
        return None;
    };
    let schema = schema_of(&form)?;
    if schema.is_empty() {
        return None;
    }
    let labels: Vec<String> = schema
        .iter()
        .map(|p| format!("{}: {}", p.name, p.default_text))
        .collect();
    let label = format!("{form}({})", labels.join(", "));
    let parameters = schema
        .iter()
        .zip(&labels)
        .map(|(p, l)| (l.clone(), parameter(&form, p)))
        .collect();
    // The key whose value is being written, else the first one not given.
    let active = match &value_of {
        Some(key) => schema.iter().position(|p| p.name == key),
        None => schema
            .iter()
            .position(|p| !given.iter().any(|g| g == p.name)),
    };
    let active = active.and_then(|i| u32::try_from(i).ok());
    Some(Signature {
        label,
        parameters,
        active,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parameter_being_written_is_active() {
        let text = "plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);\ncontact(a, a): dowel(count: 2, radius: );\n";
        let f = crate::ide::Fixture::new(text);
        let a = f.analysis();
        let at = |needle: &str| text.rfind(needle).unwrap() + needle.len();
        let help = signature_help(&a, at("radius: ")).unwrap();
        assert!(help.label.starts_with("dowel(count: "), "{}", help.label);
        assert_eq!(help.active, Some(1));
        let help = signature_help(&a, at("dowel(")).unwrap();
        assert_eq!(help.active, Some(0));
        let help = signature_help(&a, at("extrude(")).unwrap();
        assert!(help.label.starts_with("extrude(outline: "));
        assert!(signature_help(&a, at("contact(")).is_none());
    }
}
