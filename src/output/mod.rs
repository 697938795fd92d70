//! Files that `vkao render` writes (DESIGN contract): EXR floats, PNG previews, frame.json.
//!
//! Every file is written to a temporary name in the same folder and renamed into place, so a
//! failure part-way never leaves a truncated file where a good one was.

pub mod frame_json;
pub mod images;
pub mod plot;
pub mod tables;

use std::path::Path;

use crate::error::{Error, Result};

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomically(path, |tmp| {
        std::fs::write(tmp, text).map_err(|source| Error::Io { path: path.to_path_buf(), source })
    })
}

/// Writes `value` as pretty JSON (with a final newline) to `path` atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value).expect("vkao's JSON types serialise");
    write_text(path, &(text + "\n"))
}

/// Writes `path` atomically through `write`, which receives the temporary path.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let file_name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let temporary = path.with_file_name(format!(".{file_name}.partial"));
    if let Err(e) = write(&temporary) {
        let _ = std::fs::remove_file(&temporary);
        return Err(e);
    }
    std::fs::rename(&temporary, path).map_err(|source| Error::Io { path: path.to_path_buf(), source })
}
