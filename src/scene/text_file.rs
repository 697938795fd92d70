//! Reading a small text input file (PDB, sphere list) into memory with typed errors.
//!
//! Shared by the line-oriented loaders so that each reports a missing file, a directory or
//! a FIFO the same way as the OBJ loader does: `SceneError::Io` naming the path.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use super::SceneError;

/// The whole file as text. Bytes that are not UTF-8 become U+FFFD instead of failing the
/// load: a stray Latin-1 byte in a comment or REMARK line should not reject a file whose
/// data lines are fine (the line parsers reject such bytes where they matter).
pub(crate) fn read_text_file(path: &Path) -> Result<String, SceneError> {
    let io_error = |source| SceneError::Io { path: path.to_path_buf(), source };
    let mut file = File::open(path).map_err(io_error)?;
    let metadata = file.metadata().map_err(io_error)?;
    if !metadata.is_file() {
        return Err(io_error(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file")));
    }
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).map_err(io_error)?;
    Ok(match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(error) => String::from_utf8_lossy(error.as_bytes()).into_owned(),
    })
}
