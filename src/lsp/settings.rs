//! The server's settings: when artefacts are written.
//!
//! They come from `initializationOptions` (`{"artefacts": …}`) and from
//! `workspace/didChangeConfiguration` (`{"settings": {"platesd": {"artefacts": …}}}`),
//! as editors/README.md describes.

use serde_json::Value;

/// When the server writes a document's artefacts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Artefacts {
    /// When the document is saved (the default): a file on disk and its
    /// artefacts then agree.
    #[default]
    OnSave,
    /// After every solve without errors.
    OnType,
    /// Only on `platesd.build`.
    Never,
}

impl Artefacts {
    /// Parses the setting's value; `None` for anything else.
    pub fn from_name(name: &str) -> Option<Artefacts> {
        match name {
            "onSave" => Some(Artefacts::OnSave),
            "onType" => Some(Artefacts::OnType),
            "never" => Some(Artefacts::Never),
            _ => None,
        }
    }
}

/// The artefacts mode in `initializationOptions`: `Ok(None)` when absent,
/// `Err` with a message for a value that is not one of the three.
pub fn from_initialization(options: Option<&Value>) -> Result<Option<Artefacts>, String> {
    parse(options.and_then(|o| o.get("artefacts")))
}

/// The artefacts mode in a `didChangeConfiguration` payload. Clients send
/// either the whole configuration (`{"platesd": {…}}`) or, like the
/// protocol's example, `{"settings": {"platesd": {…}}}` already unwrapped to
/// its `settings`; both are read.
pub fn from_configuration(settings: &Value) -> Result<Option<Artefacts>, String> {
    let section = settings
        .get("settings")
        .and_then(|s| s.get("platesd"))
        .or_else(|| settings.get("platesd"));
    parse(section.and_then(|s| s.get("artefacts")))
}

fn parse(value: Option<&Value>) -> Result<Option<Artefacts>, String> {
    match value {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) => Artefacts::from_name(s).map(Some).ok_or_else(|| {
            format!("unknown `artefacts` setting `{s}`: expected `onSave`, `onType` or `never`")
        }),
        Some(other) => Err(format!(
            "the `artefacts` setting must be a string (`onSave`, `onType` or `never`), not {other}"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn both_payload_shapes_are_read() {
        assert_eq!(
            from_initialization(Some(&json!({"artefacts": "never"}))),
            Ok(Some(Artefacts::Never))
        );
        assert_eq!(from_initialization(None), Ok(None));
        assert_eq!(
            from_configuration(&json!({"settings": {"platesd": {"artefacts": "onType"}}})),
            Ok(Some(Artefacts::OnType))
        );
        assert_eq!(
            from_configuration(&json!({"platesd": {"artefacts": "onSave"}})),
            Ok(Some(Artefacts::OnSave))
        );
        assert!(from_configuration(&json!({"platesd": {"artefacts": "sometimes"}})).is_err());
    }
}
