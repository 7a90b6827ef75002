//! `textDocument/signatureHelp`: inside the parentheses of a joint, a shape
//! (`extrude`, `loft`), a constraint (`cone`, `direction`), `machine`,
//! `robot` or `tolerance`, the form's parameters with their defaults, the
//! one being written active.
//!
//! Worked out from the text before the cursor (as completion is), since the
//! call being typed rarely parses.

use tower_lsp_server::ls_types::{
    Documentation, MarkupContent, MarkupKind, ParameterInformation, ParameterLabel, Position,
    SignatureHelp, SignatureInformation,
};

use crate::lsp::analysis::Analysis;
use crate::lsp::context::{self, Context};
use crate::lsp::describe::parameter;
use crate::lsp::resolve::schema_of;

/// The signature of the form whose arguments the cursor is in.
pub fn signature_help(a: &Analysis, position: Position) -> Option<SignatureHelp> {
    let text = &a.current.text;
    let offset = a.positions().offset(position);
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
        .map(|(p, l)| ParameterInformation {
            label: ParameterLabel::Simple(l.clone()),
            documentation: Some(Documentation::MarkupContent(MarkupContent {
                kind: MarkupKind::Markdown,
                value: parameter(&form, p),
            })),
        })
        .collect();
    // The key whose value is being written, else the first one not given.
    let active = match &value_of {
        Some(key) => schema.iter().position(|p| p.name == key),
        None => schema
            .iter()
            .position(|p| !given.iter().any(|g| g == p.name)),
    };
    let active = active.and_then(|i| u32::try_from(i).ok());
    Some(SignatureHelp {
        signatures: vec![SignatureInformation {
            label,
            documentation: None,
            parameters: Some(parameters),
            active_parameter: active,
        }],
        active_signature: Some(0),
        active_parameter: active,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parameter_being_written_is_active() {
        let text = "plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);\ncontact(a, a): dowel(count: 2, radius: );\n";
        let a = Analysis::of_text(text);
        let at = |needle: &str| {
            let i = text.rfind(needle).unwrap() + needle.len();
            a.positions().position(i)
        };
        let help = signature_help(&a, at("radius: ")).unwrap();
        let sig = &help.signatures[0];
        assert!(sig.label.starts_with("dowel(count: "), "{}", sig.label);
        assert_eq!(help.active_parameter, Some(1));
        let help = signature_help(&a, at("dowel(")).unwrap();
        assert_eq!(help.active_parameter, Some(0));
        let help = signature_help(&a, at("extrude(")).unwrap();
        assert!(help.signatures[0].label.starts_with("extrude(outline: "));
        assert!(signature_help(&a, at("contact(")).is_none());
    }
}
