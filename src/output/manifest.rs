//! The manifest of a build: `platesd-manifest.json`, the list of the
//! artefacts a build wrote into its output directory. It is what makes a
//! directory platesd's own, what a later build may prune (and nothing
//! else), and, written last, what tells a reader that the set is complete.
//! Pure: [`publish`](super::publish) reads and writes it.

use serde_json::{Value, json};

/// The manifest's file name, in the output directory.
pub const FILE: &str = "platesd-manifest.json";

/// What a manifest says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Manifest {
    /// The source's file name.
    pub source: String,
    /// `false` while a build is under way (or was interrupted): the files
    /// may then be a mix of two builds, and `files` lists both.
    pub complete: bool,
    /// The artefacts, as paths relative to the directory, sorted.
    pub files: Vec<String>,
}

impl Manifest {
    /// The JSON text: sorted, no timestamp, so that the same build gives
    /// the same bytes.
    pub fn to_json(&self) -> String {
        let mut files = self.files.clone();
        files.sort();
        files.dedup();
        let value = json!({
            "format": "platesd-manifest",
            "version": 1,
            "source": self.source,
            "complete": self.complete,
            "files": files,
        });
        // A `Value` of strings and booleans always serialises.
        serde_json::to_string_pretty(&value).unwrap_or_default() + "\n"
    }

    /// Parses a manifest; `None` if the text is not one (then the directory
    /// is not known to be platesd's).
    pub fn parse(text: &str) -> Option<Manifest> {
        let v: Value = serde_json::from_str(text).ok()?;
        if v["format"] != "platesd-manifest" || v["version"] != 1 {
            return None;
        }
        let files = v["files"]
            .as_array()?
            .iter()
            .map(|f| f.as_str().map(str::to_string))
            .collect::<Option<Vec<_>>>()?;
        Some(Manifest {
            source: v["source"].as_str().unwrap_or_default().to_string(),
            complete: v["complete"].as_bool().unwrap_or(false),
            files,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_sorted() {
        let m = Manifest {
            source: "m.plates".into(),
            complete: true,
            files: vec!["model.json".into(), "mesh/a.stl".into()],
        };
        let text = m.to_json();
        assert!(text.find("mesh/a.stl") < text.find("model.json"), "{text}");
        let back = Manifest::parse(&text).unwrap();
        assert_eq!(back.files, vec!["mesh/a.stl", "model.json"]);
        assert!(back.complete);
        assert_eq!(Manifest::parse("{\"format\": \"other\"}"), None);
        assert_eq!(Manifest::parse("not json"), None);
    }
}
