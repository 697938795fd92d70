//! Errors raised while loading, generating or checking scene geometry.
//!
//! Every message names the file, scene or object at fault, so a user who points the
//! renderer at a bad file learns which one and why without a debugger.
//!
//! `Display` and `Error` are written by hand rather than derived with `thiserror`:
//! the `Empty` variant's field is called `source` (the scene's name, part of the public
//! interface), and `thiserror` would treat any field of that name as the underlying
//! error, which a `String` cannot be.

use std::fmt;
use std::path::PathBuf;

/// Why a scene could not be loaded or is unfit to render.
#[derive(Debug)]
pub enum SceneError {
    /// The file is missing, unreadable or not a regular file.
    Io { path: PathBuf, source: std::io::Error },
    /// The file is not well-formed OBJ (reported by the parser, or detected afterwards).
    Obj { path: PathBuf, message: String },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange { object: String, index: u32, vertex_count: usize },
    /// A vertex position or normal contains NaN or infinity.
    NonFinite { object: String, vertex: usize },
    /// The index list is not a whole number of triangles.
    PartialTriangle { object: String, index_count: usize },
    /// Per-vertex normals do not match the positions one for one.
    NormalCountMismatch { object: String, normals: usize, positions: usize },
    /// There is nothing to draw: no objects, or no triangles. `source` names the scene,
    /// file or object.
    Empty { source: String },
    /// The scene exceeds a sanity limit on its size.
    TooLarge { triangles: usize, limit: usize },
    /// A PDB ATOM/HETATM record that cannot be read. `source` names the file, `line` is 1-based.
    Pdb { source: String, line: usize, message: String },
    /// A PDB file (or its first model) without any ATOM or HETATM record.
    NoAtoms { source: String },
    /// A line of a sphere file that is not `x y z r` with finite values and `r > 0` (1-based).
    SpheresFile { path: PathBuf, line: usize, message: String },
    /// A sphere file without any sphere in it.
    NoSpheres { path: PathBuf },
    /// No sphere set can be fitted to this object (no enclosed volume, `k` = 0, ...).
    SphereSet { object: String, message: String },
    /// A sphere binding applied to vertices or spheres other than those it was built for.
    BindingMismatch { what: &'static str, expected: usize, actual: usize },
    /// A deformation name other than those of `Deformation::NAMES`.
    UnknownDeformation { name: String },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, source } => {
                write!(f, "{}: cannot read file: {source}", path.display())
            }
            Self::Obj { path, message } => {
                write!(f, "{}: not a valid obj file: {message}", path.display())
            }
            Self::IndexOutOfRange { object, index, vertex_count } => {
                write!(f, "object '{object}' refers to vertex {index} but has only {vertex_count} vertices")
            }
            Self::NonFinite { object, vertex } => {
                write!(f, "vertex {vertex} of object '{object}' has a non-finite coordinate")
            }
            Self::PartialTriangle { object, index_count } => write!(
                f,
                "object '{object}' has {index_count} indices, which is not a whole number of triangles"
            ),
            Self::NormalCountMismatch { object, normals, positions } => {
                write!(f, "object '{object}' has {normals} normals for {positions} vertices")
            }
            Self::Empty { source } => write!(f, "{source}: contains no triangles to render"),
            Self::TooLarge { triangles, limit } => {
                write!(f, "scene has {triangles} triangles, more than the limit of {limit}")
            }
            Self::Pdb { source, line, message } => {
                write!(f, "{source}:{line}: malformed pdb atom record: {message}")
            }
            Self::NoAtoms { source } => write!(f, "{source}: contains no ATOM or HETATM records"),
            Self::SpheresFile { path, line, message } => {
                write!(f, "{}:{line}: not a valid sphere line: {message}", path.display())
            }
            Self::NoSpheres { path } => write!(f, "{}: contains no spheres", path.display()),
            Self::SphereSet { object, message } => {
                write!(f, "cannot fit a sphere set to object '{object}': {message}")
            }
            Self::BindingMismatch { what, expected, actual } => {
                write!(f, "sphere binding was built for {expected} {what} but was given {actual}")
            }
            Self::UnknownDeformation { name } => {
                write!(f, "unknown deformation '{name}' (expected twist, bend or wave)")
            }
        }
    }
}

impl std::error::Error for SceneError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_one_lowercase_line_naming_the_culprit() {
        let errors = [
            SceneError::Io {
                path: "missing.obj".into(),
                source: std::io::Error::from(std::io::ErrorKind::NotFound),
            },
            SceneError::Obj { path: "bad.obj".into(), message: "face parse error".into() },
            SceneError::IndexOutOfRange { object: "body".into(), index: 99, vertex_count: 3 },
            SceneError::NonFinite { object: "bunny.obj/body".into(), vertex: 12 },
            SceneError::PartialTriangle { object: "body".into(), index_count: 4 },
            SceneError::NormalCountMismatch { object: "body".into(), normals: 2, positions: 3 },
            SceneError::Empty { source: "empty.obj".into() },
            SceneError::TooLarge { triangles: 10, limit: 5 },
            SceneError::Pdb {
                source: "a.pdb".into(),
                line: 7,
                message: "x coordinate 'abc' is not a number".into(),
            },
            SceneError::NoAtoms { source: "empty.pdb".into() },
            SceneError::SpheresFile {
                path: "s.txt".into(),
                line: 3,
                message: "radius must be positive".into(),
            },
            SceneError::NoSpheres { path: "s.txt".into() },
            SceneError::SphereSet { object: "flat".into(), message: "it encloses no volume".into() },
            SceneError::BindingMismatch { what: "vertices", expected: 3, actual: 2 },
            SceneError::UnknownDeformation { name: "spin".into() },
        ];
        for error in &errors {
            let message = error.to_string();
            assert!(!message.contains('\n'), "{message}");
            assert!(!message.ends_with('.'), "{message}");
            let first = message.chars().next().unwrap_or('X');
            assert!(!first.is_uppercase(), "{message}");
        }
        assert_eq!(errors[3].to_string(), "vertex 12 of object 'bunny.obj/body' has a non-finite coordinate");
        assert!(errors[0].to_string().starts_with("missing.obj: "));
        assert!(std::error::Error::source(&errors[0]).is_some());
    }
}
