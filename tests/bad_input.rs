//! Bad input through the library API: every case must come back as the typed error, never a panic.
//!
//! Scenes go through `vkao::scene::load_scene` (what `--scene` calls) and cameras through
//! `vkao::app::resolve_camera` (what `--eye`/`--target`/`--size`/`--camera-json` call). Files are
//! written into a fresh `tempfile::tempdir()` per test. Only `geometry_upload_*` needs a Vulkan device.
//!
//! "Scene too large for device memory" (`Error::SceneTooLarge`, raised by
//! `SceneGeometry::upload`) is not driven end to end: reaching it needs a scene whose
//! `bytes_needed` exceeds half the device's largest device-local heap (gigabytes on lavapipe,
//! which reports system RAM), and `upload` validates every vertex before the size check, so even
//! lazily zeroed allocations would be touched and take many seconds. Likewise the OBJ loader's
//! `SceneError::TooLarge` needs more than `MAX_OBJ_TRIANGLES` (1e8) parsed faces. Instead the
//! tests pin down the `bytes_needed` arithmetic that the check relies on, and that `upload`
//! rejects invalid scenes with a typed error before allocating anything.

use glam::Vec3;
use std::path::{Path, PathBuf};

use vkao::app::{resolve_camera, CameraArgs};
use vkao::passes::geometry::SceneGeometry;
use vkao::scene::load_scene;
use vkao::scene::obj::MAX_OBJ_TRIANGLES;
use vkao::scene::{builtin_scene, Mesh, Scene, SceneError};
use vkao::Error;

/// Writes `contents` to `dir/name` and returns the path.
fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, contents).expect("write test file");
    path
}

/// `load_scene` on a path (as `--scene` would receive it).
fn load(path: &Path) -> vkao::Result<Scene> {
    load_scene(path.to_str().expect("utf-8 temp path"))
}

fn load_text(text: &str) -> vkao::Result<Scene> {
    let dir = tempfile::tempdir().expect("tempdir");
    load(&write(dir.path(), "scene.obj", text))
}

fn sphere() -> Scene {
    builtin_scene("sphere").expect("built-in sphere")
}

fn triangle_mesh(name: &str) -> Mesh {
    let mut mesh = Mesh {
        name: name.into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: Vec::new(),
        indices: vec![0, 1, 2],
        albedo: Vec3::splat(0.5),
    };
    mesh.compute_smooth_normals();
    mesh
}

// ---------------------------------------------------------------- scenes

#[test]
fn missing_obj_is_io_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("does-not-exist.obj");
    let error = load(&path).err();
    match &error {
        Some(Error::Scene(SceneError::Io { path: reported, source })) => {
            assert_eq!(reported, &path);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("expected Scene(Io), got {other:?}"),
    }
    let message = error.map(|e| e.to_string()).unwrap_or_default();
    assert!(message.contains("does-not-exist.obj"), "{message}");
    assert!(!message.contains('\n'), "{message}");
}

#[test]
fn uppercase_extension_is_still_an_obj_path() {
    let dir = tempfile::tempdir().unwrap();
    let error = load(&dir.path().join("MISSING.OBJ")).err();
    assert!(matches!(error, Some(Error::Scene(SceneError::Io { .. }))), "{error:?}");
}

#[test]
fn directory_as_obj_is_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let subdir = dir.path().join("folder.obj");
    std::fs::create_dir(&subdir).unwrap();
    let error = load(&subdir).err();
    assert!(matches!(error, Some(Error::Scene(SceneError::Io { .. }))), "{error:?}");
}

#[cfg(unix)]
#[test]
fn device_file_behind_obj_symlink_is_io_error() {
    // /dev/zero would never end; it must be refused as "not a regular file" before reading.
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("zero.obj");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let error = load(&link).err();
    assert!(matches!(error, Some(Error::Scene(SceneError::Io { .. }))), "{error:?}");
}

#[test]
fn garbage_binary_bytes_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    // Deterministic pseudo-random bytes, including invalid UTF-8 sequences and NULs.
    let mut state = 0x2545_f491_u32;
    let bytes: Vec<u8> = (0..8192)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state >> 24) as u8
        })
        .collect();
    let error = load(&write(dir.path(), "garbage.obj", &bytes)).err();
    assert!(
        matches!(error, Some(Error::Scene(SceneError::Obj { .. } | SceneError::Empty { .. }))),
        "{error:?}"
    );

    // Invalid UTF-8 right after a valid vertex line.
    let mut mixed = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n".to_vec();
    mixed.extend_from_slice(&[0xff, 0xfe, 0x00, 0x80, b'\n']);
    mixed.extend_from_slice(b"f 1 2 3\n");
    let error = load(&write(dir.path(), "mixed.obj", &mixed)).err();
    assert!(matches!(error, Some(Error::Scene(SceneError::Obj { .. }))), "{error:?}");
}

#[test]
fn out_of_range_face_index_is_an_error() {
    for text in [
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -9 -8 -7\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967297\n",
    ] {
        let error = load_text(text).err();
        assert!(
            matches!(error, Some(Error::Scene(SceneError::Obj { .. } | SceneError::IndexOutOfRange { .. }))),
            "{text:?}: {error:?}"
        );
    }
    // The message names the line and what it refers to (the parser alone would not).
    for (text, expected) in [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n", "line 4: face refers to vertex 99, but only 3 are defined"),
        (
            "v 0 0 0\nv 1 0 0\n\nv 0 1 0\nf -9 -8 -7\n",
            "line 5: face refers to vertex -9, but only 3 are defined",
        ),
    ] {
        let message = load_text(text).expect_err("rejected").to_string();
        assert!(message.contains(expected), "{text:?}: {message}");
    }
}

#[test]
fn hostile_relative_indices_are_an_error_not_a_panic() {
    // These overflow inside tobj (a panic in debug builds); load_obj must turn that into an error.
    for text in [
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-5 2/-5 3/-5\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//-9 2//-9 3//-9\n",
    ] {
        let error = load_text(text).err();
        assert!(matches!(error, Some(Error::Scene(SceneError::Obj { .. }))), "{text:?}: {error:?}");
    }
}

#[test]
fn malformed_vertex_and_face_lines_are_errors() {
    // tobj rejects a vertex with two coordinates and a face with a non-numeric index.
    for text in [
        "v 1 2\n",
        "v 1 2\nv 0 0 0\nv 1 0 0\nf 1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 2\n",
        "v a b c\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    ] {
        let error = load_text(text).err();
        assert!(
            matches!(error, Some(Error::Scene(SceneError::Obj { .. } | SceneError::Empty { .. }))),
            "{text:?}: {error:?}"
        );
    }
}

#[test]
fn nan_and_inf_coordinates_are_non_finite() {
    let cases = [
        ("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 0),
        ("v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n", 1),
        ("v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", 2),
        ("v 0 0 0\nv 1 0 0\nv 0 1 NaN\nf 1 2 3\n", 2),
    ];
    for (text, bad_vertex) in cases {
        let error = load_text(text).err();
        match &error {
            Some(Error::Scene(SceneError::NonFinite { vertex, object })) => {
                assert_eq!(*vertex, bad_vertex, "{text:?}");
                assert!(object.contains("scene.obj"), "object names the file: {object}");
            }
            other => panic!("{text:?}: expected Scene(NonFinite), got {other:?}"),
        }
    }
}

#[test]
fn zero_triangles_is_empty() {
    for text in [
        "",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\n",
        "# only a comment\n",
        "This is not an OBJ file.\nJust some text.\n",
        // Points and lines are ignored, so nothing is left to draw.
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\np 3\n",
    ] {
        let error = load_text(text).err();
        assert!(matches!(error, Some(Error::Scene(SceneError::Empty { .. }))), "{text:?}: {error:?}");
    }
}

#[test]
fn unknown_scene_extension_or_name_is_invalid_parameter() {
    let dir = tempfile::tempdir().unwrap();
    // The file exists, but .stl is not a supported format.
    let stl = write(dir.path(), "x.stl", "solid x\nendsolid x\n");
    for spec in [stl.to_str().unwrap(), "x.stl", "no-such-builtin", "obj", ""] {
        let error = load_scene(spec).err();
        assert!(
            matches!(error, Some(Error::InvalidParameter { name: "--scene", .. })),
            "{spec:?}: {error:?}"
        );
    }
}

#[test]
fn good_obj_and_builtins_still_load() {
    // Guards the tests above against passing because everything fails.
    let scene = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").expect("one triangle");
    assert_eq!(scene.triangle_count(), 1);
    for name in vkao::scene::builtin_scene_names() {
        assert!(load_scene(name).is_ok(), "{name}");
    }
}

// ---------------------------------------------------------------- cameras

fn camera_json(dir: &Path, name: &str, json: &serde_json::Value) -> CameraArgs {
    let path = write(dir, name, json.to_string());
    CameraArgs { camera_json: Some(path), ..CameraArgs::default() }
}

/// A well-formed `--camera-json` body: the sphere framed at 64x48.
fn good_camera_json() -> serde_json::Value {
    let args = CameraArgs { size: Some((64, 48)), ..CameraArgs::default() };
    let camera = resolve_camera(&args, &sphere()).expect("default framing");
    serde_json::json!({
        "width": camera.width,
        "height": camera.height,
        "view": camera.view.to_cols_array(),
        "proj": camera.proj.to_cols_array(),
    })
}

#[test]
fn camera_json_good_file_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let camera = resolve_camera(&camera_json(dir.path(), "ok.json", &good_camera_json()), &sphere())
        .expect("well-formed camera json");
    assert_eq!((camera.width, camera.height), (64, 48));
}

#[test]
fn camera_json_missing_file_is_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nope.json");
    let args = CameraArgs { camera_json: Some(path.clone()), ..CameraArgs::default() };
    match resolve_camera(&args, &sphere()) {
        Err(Error::Io { path: reported, source }) => {
            assert_eq!(reported, path);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("expected Io, got {other:?}"),
    }
}

#[test]
fn camera_json_directory_is_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let args = CameraArgs { camera_json: Some(dir.path().to_path_buf()), ..CameraArgs::default() };
    let error = resolve_camera(&args, &sphere()).err();
    assert!(matches!(error, Some(Error::Io { .. })), "{error:?}");
}

#[test]
fn camera_json_not_json_is_camera_error() {
    let dir = tempfile::tempdir().unwrap();
    for (name, body) in [
        ("text.json", &b"this is not json"[..]),
        ("empty.json", b""),
        ("binary.json", &[0xff, 0xfe, 0x00, 0x01]),
        ("truncated.json", br#"{"width": 64, "height": 48, "view": [1, 0"#),
    ] {
        let path = write(dir.path(), name, body);
        let args = CameraArgs { camera_json: Some(path.clone()), ..CameraArgs::default() };
        match resolve_camera(&args, &sphere()) {
            Err(Error::Camera { path: reported, message }) => {
                assert_eq!(reported, path);
                assert!(!message.is_empty());
            }
            // Non-UTF-8 bytes fail in read_to_string, which reports InvalidData as Io.
            Err(Error::Io { source, .. }) if name == "binary.json" => {
                assert_eq!(source.kind(), std::io::ErrorKind::InvalidData);
            }
            other => panic!("{name}: expected Camera error, got {other:?}"),
        }
    }
}

#[test]
fn camera_json_wrong_shape_is_camera_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut short_view = good_camera_json();
    short_view["view"] = serde_json::json!([1.0, 0.0, 0.0]);
    let mut no_proj = good_camera_json();
    no_proj.as_object_mut().unwrap().remove("proj");
    let mut negative_width = good_camera_json();
    negative_width["width"] = serde_json::json!(-64);
    for (i, json) in
        [serde_json::json!({}), serde_json::json!([]), short_view, no_proj, negative_width].iter().enumerate()
    {
        let error = resolve_camera(&camera_json(dir.path(), &format!("{i}.json"), json), &sphere()).err();
        assert!(matches!(error, Some(Error::Camera { .. })), "case {i}: {error:?}");
    }
}

#[test]
fn camera_json_singular_matrix_is_camera_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut zero_view = good_camera_json();
    zero_view["view"] = serde_json::json!([0.0f32; 16].to_vec());
    let mut zero_proj = good_camera_json();
    zero_proj["proj"] = serde_json::json!([0.0f32; 16].to_vec());
    for (name, json) in [("view.json", zero_view), ("proj.json", zero_proj)] {
        match resolve_camera(&camera_json(dir.path(), name, &json), &sphere()) {
            Err(Error::Camera { message, .. }) => assert!(message.contains("singular"), "{message}"),
            other => panic!("{name}: expected Camera error, got {other:?}"),
        }
    }
    // Invertible, but not a perspective projection with depth 0..1.
    let mut identity_proj = good_camera_json();
    identity_proj["proj"] = serde_json::json!(glam::Mat4::IDENTITY.to_cols_array());
    let error = resolve_camera(&camera_json(dir.path(), "identity.json", &identity_proj), &sphere()).err();
    assert!(matches!(error, Some(Error::Camera { .. })), "{error:?}");
    // A projection whose near and far planes read as a perspective's, but whose w is not −z
    // (the good one with w = −z + 0.5), and an orthographic one: both refused by their w.
    let mut shifted_w = good_camera_json();
    let mut proj =
        glam::Mat4::from_cols_array(&serde_json::from_value::<[f32; 16]>(shifted_w["proj"].clone()).unwrap());
    proj.w_axis.w = 0.5;
    shifted_w["proj"] = serde_json::json!(proj.to_cols_array());
    match resolve_camera(&camera_json(dir.path(), "shifted.json", &shifted_w), &sphere()) {
        Err(Error::Camera { message, .. }) => assert!(message.contains("w = -z"), "{message}"),
        other => panic!("w = -z + 0.5: expected Camera error, got {other:?}"),
    }
    let mut orthographic = good_camera_json();
    let (near, far) = (0.1f32, 10.0f32);
    let ortho = glam::Mat4::from_cols(
        glam::Vec4::X,
        -glam::Vec4::Y,
        glam::Vec4::new(0.0, 0.0, -1.0 / (far - near), 0.0),
        glam::Vec4::new(0.0, 0.0, -near / (far - near), 1.0),
    );
    orthographic["proj"] = serde_json::json!(ortho.to_cols_array());
    match resolve_camera(&camera_json(dir.path(), "ortho.json", &orthographic), &sphere()) {
        Err(Error::Camera { message, .. }) => assert!(message.contains("w = -z"), "{message}"),
        other => panic!("orthographic: expected Camera error, got {other:?}"),
    }
}

#[test]
fn camera_json_bad_size_is_camera_error() {
    let dir = tempfile::tempdir().unwrap();
    for (i, (w, h)) in [(0u32, 48u32), (64, 0), (0, 0), (100_000, 10)].into_iter().enumerate() {
        let mut json = good_camera_json();
        json["width"] = w.into();
        json["height"] = h.into();
        match resolve_camera(&camera_json(dir.path(), &format!("{i}.json"), &json), &sphere()) {
            Err(Error::Camera { message, .. }) => assert!(message.contains("size"), "{message}"),
            other => panic!("{w}x{h}: expected Camera error, got {other:?}"),
        }
    }
}

#[test]
fn camera_json_conflicting_options_are_invalid_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let base = camera_json(dir.path(), "ok.json", &good_camera_json());
    let with_eye = CameraArgs { eye: Some(Vec3::Z), ..base.clone() };
    let error = resolve_camera(&with_eye, &sphere()).err();
    assert!(matches!(error, Some(Error::InvalidParameter { name: "--camera-json", .. })), "{error:?}");
    let other_size = CameraArgs { size: Some((65, 48)), ..base.clone() };
    let error = resolve_camera(&other_size, &sphere()).err();
    assert!(matches!(error, Some(Error::InvalidParameter { name: "--size", .. })), "{error:?}");
    let same_size = CameraArgs { size: Some((64, 48)), ..base };
    assert!(resolve_camera(&same_size, &sphere()).is_ok());
}

fn explicit(eye: Vec3, target: Vec3) -> CameraArgs {
    CameraArgs { eye: Some(eye), target: Some(target), size: Some((64, 48)), ..CameraArgs::default() }
}

#[test]
fn eye_equal_to_target_is_invalid_parameter() {
    for point in [Vec3::ONE, Vec3::ZERO, Vec3::splat(1e6)] {
        let error = resolve_camera(&explicit(point, point), &sphere()).err();
        assert!(
            matches!(error, Some(Error::InvalidParameter { name: "--eye/--target", .. })),
            "{point}: {error:?}"
        );
    }
    // Only --eye, placed at the scene centre (the implied target).
    let args = CameraArgs { eye: Some(Vec3::ZERO), size: Some((64, 48)), ..CameraArgs::default() };
    let error = resolve_camera(&args, &sphere()).err();
    assert!(matches!(error, Some(Error::InvalidParameter { name: "--eye/--target", .. })), "{error:?}");
}

#[test]
fn bad_up_is_invalid_parameter() {
    for up in [Vec3::ZERO, Vec3::Z, Vec3::NEG_Z * 3.0] {
        let args = CameraArgs { up: Some(up), ..explicit(Vec3::Z * 4.0, Vec3::ZERO) };
        let error = resolve_camera(&args, &sphere()).err();
        assert!(matches!(error, Some(Error::InvalidParameter { name: "--up", .. })), "{up}: {error:?}");
    }
}

#[test]
fn bad_fov_is_invalid_parameter() {
    for fov in [0.0, -10.0, 0.05, 179.5, 360.0, f32::NAN, f32::INFINITY] {
        let args = CameraArgs { fov_y_deg: Some(fov), ..explicit(Vec3::Z * 4.0, Vec3::ZERO) };
        let error = resolve_camera(&args, &sphere()).err();
        assert!(matches!(error, Some(Error::InvalidParameter { name: "--fov-y", .. })), "{fov}: {error:?}");
        // Auto-framed (no --eye/--target): still an InvalidParameter, never a panic.
        let framed = CameraArgs { fov_y_deg: Some(fov), size: Some((64, 48)), ..CameraArgs::default() };
        let error = resolve_camera(&framed, &sphere()).err();
        assert!(matches!(error, Some(Error::InvalidParameter { .. })), "{fov} framed: {error:?}");
    }
}

#[test]
fn bad_fov_when_auto_framing_names_fov() {
    let framed = CameraArgs { fov_y_deg: Some(0.0), size: Some((64, 48)), ..CameraArgs::default() };
    let error = resolve_camera(&framed, &sphere()).err();
    assert!(matches!(error, Some(Error::InvalidParameter { name: "--fov-y", .. })), "{error:?}");
}

#[test]
fn zero_up_is_rejected_when_auto_framing() {
    let args = CameraArgs { up: Some(Vec3::ZERO), size: Some((64, 48)), ..CameraArgs::default() };
    let error = resolve_camera(&args, &sphere()).err();
    assert!(matches!(error, Some(Error::InvalidParameter { name: "--up", .. })), "{error:?}");
}

#[test]
fn bad_size_is_invalid_parameter() {
    for size in [(0, 0), (0, 5), (5, 0), (100_000, 10), (10, 100_000), (16_385, 16), (u32::MAX, u32::MAX)] {
        // Both the auto-framed and the explicit path check the size.
        for args in [
            CameraArgs { size: Some(size), ..CameraArgs::default() },
            CameraArgs { size: Some(size), ..explicit(Vec3::Z * 4.0, Vec3::ZERO) },
        ] {
            let error = resolve_camera(&args, &sphere()).err();
            assert!(
                matches!(error, Some(Error::InvalidParameter { name: "--size", .. })),
                "{size:?}: {error:?}"
            );
        }
    }
}

#[test]
fn non_finite_eye_or_target_is_invalid_parameter() {
    // The CLI's parser refuses these already; the library must too.
    let nan = Vec3::new(f32::NAN, 0.0, 0.0);
    let error = resolve_camera(&explicit(nan, Vec3::ZERO), &sphere()).err();
    assert!(matches!(error, Some(Error::InvalidParameter { name: "--eye", .. })), "{error:?}");
    let error = resolve_camera(&explicit(Vec3::Z, Vec3::splat(f32::INFINITY)), &sphere()).err();
    assert!(matches!(error, Some(Error::InvalidParameter { name: "--target", .. })), "{error:?}");
}

// ---------------------------------------------------------------- geometry size

#[test]
fn bytes_needed_counts_vertices_and_indices() {
    // 24 bytes per vertex (position + normal, f32x3 each) and 12 per triangle (three u32).
    let one = Scene { source: "one".into(), objects: vec![triangle_mesh("t")] };
    assert_eq!(SceneGeometry::bytes_needed(&one), 3 * 24 + 12);

    let mut quad = triangle_mesh("quad");
    quad.positions.push(Vec3::new(1.0, 1.0, 0.0));
    quad.indices.extend_from_slice(&[1, 3, 2]);
    quad.compute_smooth_normals();
    let two = Scene { source: "two".into(), objects: vec![triangle_mesh("t"), quad] };
    assert_eq!(SceneGeometry::bytes_needed(&two), 7 * 24 + 3 * 12);

    let bunny =
        load_scene(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/bunny_lowres.obj")).expect("bundled bunny");
    assert_eq!(SceneGeometry::bytes_needed(&bunny), 1_839 * 24 + 3_674 * 12);

    let empty = Scene { source: "empty".into(), objects: Vec::new() };
    assert_eq!(SceneGeometry::bytes_needed(&empty), 0);
}

#[test]
fn size_limit_errors_are_one_line_and_name_the_numbers() {
    let message = Error::SceneTooLarge { needed: 12_000_000_000, available: 4_000_000_000 }.to_string();
    assert!(message.contains("12000000000") && message.contains("4000000000"), "{message}");
    assert!(!message.contains('\n'));
    let message =
        Error::Scene(SceneError::TooLarge { triangles: MAX_OBJ_TRIANGLES + 1, limit: MAX_OBJ_TRIANGLES })
            .to_string();
    assert!(message.contains(&MAX_OBJ_TRIANGLES.to_string()), "{message}");
}

#[test]
fn geometry_upload_rejects_invalid_scenes_before_allocating() {
    let device = vkao::gpu::Device::new(&vkao::gpu::DeviceOptions { validation: true, ..Default::default() })
        .expect("a Vulkan 1.3 device with validation layers");

    let mut nan = triangle_mesh("nan");
    nan.positions[1].y = f32::NAN;
    let mut partial = triangle_mesh("partial");
    partial.indices.push(0);
    let mut out_of_range = triangle_mesh("range");
    out_of_range.indices[2] = 7;
    let cases = [
        Scene { source: "none".into(), objects: Vec::new() },
        Scene { source: "nan".into(), objects: vec![nan] },
        Scene { source: "partial".into(), objects: vec![partial] },
        Scene { source: "range".into(), objects: vec![out_of_range] },
    ];
    for scene in &cases {
        let error = SceneGeometry::upload(&device, scene).err();
        assert!(matches!(error, Some(Error::Scene(_))), "{}: {error:?}", scene.source);
    }

    // A valid scene fits with room to spare, so the size check passes and the upload works.
    let ok = Scene { source: "ok".into(), objects: vec![triangle_mesh("t")] };
    assert!(SceneGeometry::bytes_needed(&ok) < device.info.device_local_bytes / 2);
    let geometry = SceneGeometry::upload(&device, &ok).expect("upload one triangle");
    assert_eq!(geometry.triangles, 1);
    drop(geometry);

    let counters = device.validation().expect("validation is on");
    assert_eq!((counters.errors(), counters.warnings()), (0, 0), "{:?}", counters.first_error());
}
