//! Wavefront OBJ loading on top of `tobj`.
//!
//! `tobj` parses; this module turns its output into validated [`Scene`]s and its failure
//! modes into typed [`SceneError`]s. Bad files must produce an error, never a panic:
//! the path comes from the command line.

use std::fs::File;
use std::io::BufReader;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

use glam::Vec3;

use super::{Mesh, Scene, SceneError};

/// Above this the file is almost certainly a mistake (or hostile); refusing it early
/// gives a clear message instead of an out-of-memory failure during upload.
pub const MAX_OBJ_TRIANGLES: usize = 100_000_000;

/// Albedo for objects whose material is missing or has no diffuse colour: a mid-light
/// grey that shows occlusion clearly without clipping.
pub const DEFAULT_ALBEDO: Vec3 = Vec3::splat(0.8);

/// Faces meeting at more than this angle keep separate normals where the file gives none.
/// The evaluation suite's faceted meshes (CAD parts, the shelving pod, the teddy's hulls, the
/// table) measured the same at 30°, 45° and 60° (their sharp edges are near 90°, their
/// tessellated curves well under 30°), and better than smoothing across every edge (180°):
/// combined MAE tuning 0.0265 -> 0.0262, held out 0.0258 -> 0.0249 (the table 0.026 -> 0.016).
pub const CREASE_DEGREES: f32 = 45.0;

const LOAD_OPTIONS: tobj::LoadOptions =
    tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };

/// Loads an OBJ file, one [`Mesh`] per object or group.
///
/// Objects without triangles are dropped. Missing or unreadable material libraries are
/// ignored (default albedo), since a lost `.mtl` should not stop an AO renderer that
/// only needs diffuse colour. File normals are used when every vertex has one; any that
/// are missing, zero or non-finite are replaced by smooth computed normals.
pub fn load_obj(path: &Path) -> Result<Scene, SceneError> {
    let bytes = read_regular_file(path)?;
    check_face_indices(&bytes).map_err(|message| obj_error(path, message))?;
    let mut reader = BufReader::new(std::io::Cursor::new(bytes));
    let parse = || {
        tobj::load_obj_buf(&mut reader, &LOAD_OPTIONS, |mtl_path| {
            let mtl_path = path.parent().unwrap_or(Path::new("")).join(mtl_path);
            tobj::load_mtl(mtl_path)
        })
    };
    // Face indices were checked above because tobj's arithmetic on hostile relative indices
    // can overflow (a panic that prints before it could be caught). This stays as a last guard:
    // any other panic inside the parser becomes an error, not an abort.
    let (models, materials) = panic::catch_unwind(AssertUnwindSafe(parse))
        .map_err(|_| obj_error(path, "the parser failed on malformed input"))?
        .map_err(|error| obj_error(path, describe_tobj_error(error)))?;
    let materials = materials.unwrap_or_default();

    let triangles: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
    if triangles > MAX_OBJ_TRIANGLES {
        return Err(SceneError::TooLarge { triangles, limit: MAX_OBJ_TRIANGLES });
    }

    let objects: Vec<Mesh> = models
        .into_iter()
        .filter(|model| model.mesh.indices.len() >= 3)
        .map(|model| convert_model(model, &materials))
        .collect();
    let scene = Scene { source: path.display().to_string(), objects };
    scene.validate()?;
    Ok(scene)
}

/// Reads the whole file, refusing anything that is not a regular file *before* opening it
/// (opening a FIFO would block forever).
fn read_regular_file(path: &Path) -> Result<Vec<u8>, SceneError> {
    let io_error = |source| SceneError::Io { path: path.to_path_buf(), source };
    let metadata = std::fs::metadata(path).map_err(io_error)?;
    if !metadata.is_file() {
        return Err(io_error(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file")));
    }
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    File::open(path).and_then(|mut f| std::io::Read::read_to_end(&mut f, &mut bytes)).map_err(io_error)?;
    Ok(bytes)
}

/// Every face index must name an element defined before it: 1..=count, or -count..=-1
/// relative to the end. Checked here so the message can name the line.
fn check_face_indices(bytes: &[u8]) -> Result<(), String> {
    let mut counts = [0i64; 3]; // v, vt, vn defined so far
    for (line_number, line) in bytes.split(|b| *b == b'\n').enumerate() {
        let Ok(line) = std::str::from_utf8(line) else { continue };
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => counts[0] += 1,
            Some("vt") => counts[1] += 1,
            Some("vn") => counts[2] += 1,
            Some("f") => {
                for vertex in words {
                    for (slot, index) in vertex.split('/').enumerate().take(3) {
                        if index.is_empty() {
                            continue;
                        }
                        let Ok(index) = index.parse::<i64>() else {
                            return Err(format!(
                                "line {}: face index {index:?} is not an integer",
                                line_number + 1
                            ));
                        };
                        let count = counts[slot];
                        if index == 0 || index > count || index < -count {
                            let kind = ["vertex", "texture coordinate", "normal"][slot];
                            return Err(format!(
                                "line {}: face refers to {kind} {index}, but only {count} are defined before it",
                                line_number + 1
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

fn obj_error(path: &Path, message: impl Into<String>) -> SceneError {
    SceneError::Obj { path: path.to_path_buf(), message: message.into() }
}

fn describe_tobj_error(error: tobj::LoadError) -> String {
    match error {
        // Lines that are not UTF-8 text: typically a binary file given by mistake.
        tobj::LoadError::ReadError => "cannot read it as text (is it a binary file?)".into(),
        other => other.to_string(),
    }
}

fn convert_model(model: tobj::Model, materials: &[tobj::Material]) -> Mesh {
    let mesh = model.mesh;
    let positions = triples(&mesh.positions);
    let albedo = mesh
        .material_id
        .and_then(|id| materials.get(id))
        .and_then(|material| material.diffuse)
        .map(Vec3::from_array)
        .filter(|colour| colour.is_finite())
        .map_or(DEFAULT_ALBEDO, |colour| colour.clamp(Vec3::ZERO, Vec3::ONE));
    let file_normals = triples(&mesh.normals);
    let mut converted =
        Mesh { name: model.name, positions, normals: Vec::new(), indices: mesh.indices, albedo };
    if file_normals.len() == converted.positions.len() {
        // Keep the author's normals (they may encode intended creases) wherever usable.
        converted.compute_smooth_normals();
        for (computed, from_file) in converted.normals.iter_mut().zip(file_normals) {
            if let Some(unit) = from_file.try_normalize() {
                *computed = unit;
            }
        }
    } else {
        // Faceted files (CAD, boxes) rarely carry normals: smooth within the crease angle only.
        converted.compute_creased_normals(CREASE_DEGREES);
    }
    converted
}

fn triples(flat: &[f32]) -> Vec<Vec3> {
    flat.chunks_exact(3).map(Vec3::from_slice).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A file in the system temp directory, removed when dropped.
    struct TempFile(PathBuf);

    impl TempFile {
        fn new(name: &str, contents: &[u8]) -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let unique = format!(
                "vkao-scene-{}-{}-{name}",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            );
            let path = std::env::temp_dir().join(unique);
            std::fs::write(&path, contents).expect("write temp file");
            Self(path)
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    fn load_text(text: &str) -> Result<Scene, SceneError> {
        let file = TempFile::new("test.obj", text.as_bytes());
        load_obj(&file.0)
    }

    #[test]
    fn triangle_and_quad_become_three_triangles() {
        let scene = load_text(
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n\
             f 1 2 3 4\nf 2 5 3\n",
        )
        .expect("valid file");
        assert_eq!(scene.triangle_count(), 3);
        assert_eq!(scene.objects.len(), 1);
        assert_eq!(scene.objects[0].albedo, DEFAULT_ALBEDO);
        assert!(scene.validate().is_ok());
    }

    #[test]
    fn objects_stay_separate() {
        let scene = load_text(
            "o first\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\
             o second\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n",
        )
        .expect("valid file");
        let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["first", "second"]);
        assert!(scene.objects.iter().all(|o| o.triangle_count() == 1));
        assert_eq!(scene.objects[1].positions[0], Vec3::new(0.0, 0.0, 1.0));
    }

    #[test]
    fn missing_file_is_io_error() {
        let path = std::env::temp_dir().join("vkao-definitely-missing-file.obj");
        let error = load_obj(&path).err();
        assert!(matches!(error, Some(SceneError::Io { .. })), "{error:?}");
        let message = error.map(|e| e.to_string()).unwrap_or_default();
        assert!(message.contains("vkao-definitely-missing-file.obj"), "{message}");
    }

    #[test]
    fn directory_is_io_error() {
        let error = load_obj(&std::env::temp_dir()).err();
        assert!(matches!(error, Some(SceneError::Io { .. })), "{error:?}");
    }

    #[test]
    fn garbage_bytes_are_an_error_not_a_panic() {
        let binary: Vec<u8> = (0..4096u32).map(|i| (i * 7919 % 251) as u8).collect();
        let file = TempFile::new("binary.obj", &binary);
        let error = load_obj(&file.0).err();
        assert!(matches!(error, Some(SceneError::Obj { .. } | SceneError::Empty { .. })), "{error:?}");

        let prose = load_text("This is not an OBJ file.\nJust some text.\n").err();
        assert!(matches!(prose, Some(SceneError::Empty { .. })), "{prose:?}");

        for bad in [
            "v 1 2\n",
            "v 0 0 0\nf 1 x 2\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/99999999999999999 2/1 3/1\n",
            // Relative indices reaching before the file start overflow inside tobj.
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-5 2/-5 3/-5\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//-9 2//-9 3//-9\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -9 -8 -7\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
        ] {
            let result = load_text(bad);
            assert!(result.is_err(), "accepted {bad:?}");
        }
        // tobj reads texcoord index 0 as "no texcoord"; harmless, but must not panic.
        let _ = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/0 2/0 3/0\n");
    }

    #[test]
    fn out_of_range_face_index_is_typed_error() {
        let error = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n").err();
        assert!(
            matches!(error, Some(SceneError::Obj { .. } | SceneError::IndexOutOfRange { .. })),
            "{error:?}"
        );
    }

    #[test]
    fn nan_coordinate_is_non_finite() {
        let error = load_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").err();
        assert!(matches!(error, Some(SceneError::NonFinite { vertex: 0, .. })), "{error:?}");
        let error = load_text("v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n").err();
        assert!(matches!(error, Some(SceneError::NonFinite { vertex: 1, .. })));
    }

    #[test]
    fn vertices_only_is_empty() {
        let error = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n").err();
        assert!(matches!(error, Some(SceneError::Empty { .. })), "{error:?}");
        let error = load_text("").err();
        assert!(matches!(error, Some(SceneError::Empty { .. })), "{error:?}");
    }

    #[test]
    fn generated_normals_follow_right_hand_rule() {
        // Counter-clockwise seen from +z.
        let scene = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").expect("valid");
        for n in &scene.objects[0].normals {
            assert!((*n - Vec3::Z).length() < 1e-6, "{n}");
        }
        // Clockwise seen from +z faces -z.
        let scene = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 3 2\n").expect("valid");
        assert!(scene.objects[0].normals.iter().all(|n| n.z < -0.999));
    }

    #[test]
    fn file_normals_are_normalised_and_zero_ones_replaced() {
        let scene = load_text(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n\
             vn 0 0 5\nvn 0 0 0\nvn 1 0 0\n\
             f 1//1 2//2 3//3\n",
        )
        .expect("valid");
        let normals = &scene.objects[0].normals;
        assert_eq!(normals[0], Vec3::Z);
        assert!((normals[1] - Vec3::Z).length() < 1e-6, "computed fallback");
        assert_eq!(normals[2], Vec3::X, "file normal kept");
    }

    #[test]
    fn materials_give_albedo_and_missing_library_is_ignored() {
        let mtl = TempFile::new("colours.mtl", b"newmtl red\nKd 0.9 0.1 0.1\n");
        let mtl_name = mtl.0.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let scene =
            load_text(&format!("mtllib {mtl_name}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n"))
                .expect("valid");
        assert_eq!(scene.objects[0].albedo, Vec3::new(0.9, 0.1, 0.1));

        let scene = load_text("mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n")
            .expect("missing mtl is not fatal");
        assert_eq!(scene.objects[0].albedo, DEFAULT_ALBEDO);
    }

    #[test]
    fn bundled_bunny_loads() {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/bunny_lowres.obj"));
        let scene = load_obj(path).expect("bundled bunny");
        assert_eq!(scene.triangle_count(), 3_674);
        assert_eq!(scene.vertex_count(), 1_839);
        assert!(scene.validate().is_ok());
        assert!(scene.bounds().diagonal() > 0.0);
    }
}
