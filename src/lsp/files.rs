//! The files a solve reads: the editor's open buffers first, then the disk.
//!
//! An open document is what the user sees and means, even unsaved; reading
//! the disk instead would solve against a version they are not looking at.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::driver;
use crate::lsp::convert::SourceText;
use crate::lsp::solver::Files;

/// A snapshot of the open buffers, taken when a solve starts, over the disk.
#[derive(Clone, Debug, Default)]
pub struct Overlay {
    /// Open documents by normalised absolute path.
    pub buffers: HashMap<PathBuf, Arc<SourceText>>,
}

impl Files for Overlay {
    fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
        match self.buffers.get(path) {
            Some(open) => Ok(open.text.as_bytes().to_vec()),
            None => driver::read_geometry_file(path),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_open_buffer_wins_over_the_disk() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("g.json");
        std::fs::write(&path, "on disk").unwrap();
        let mut overlay = Overlay::default();
        assert_eq!(overlay.read(&path).unwrap(), b"on disk");
        overlay.buffers.insert(
            path.clone(),
            Arc::new(SourceText::new("in the editor".into())),
        );
        assert_eq!(overlay.read(&path).unwrap(), b"in the editor");
        assert!(overlay.read(&dir.path().join("missing.json")).is_err());
    }
}
