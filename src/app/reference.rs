//! `vkao reference`: the CPU ray-traced ground truth for the same scene and camera.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::frame_json::FrameJson;
use crate::reference::{render_reference, ReferenceGeometry, ReferenceImage, ReferenceSettings};
use crate::scene::camera::Camera;
use crate::scene::{Occluders, Scene, ATOMS_OBJECT};

/// What `vkao reference` reports.
pub struct ReferenceReport {
    pub covered: usize,
    pub seconds: f64,
    pub written: Vec<PathBuf>,
}

/// Ray-traces the reference and writes `ao.exr`, `ao.png`, `depth.exr`, `mask.png` and a
/// frame.json with the same camera (so `--camera-json` reproduces the view on the GPU).
/// A molecule is traced as its exact atom spheres, anything else as its triangles.
pub fn reference(
    scene: &Scene,
    occluders: &Occluders,
    camera: &Camera,
    settings: &ReferenceSettings,
    out_dir: &Path,
) -> Result<ReferenceReport> {
    use crate::reference::write_reference_outputs;
    let image = trace(scene, occluders, camera, settings)?;
    std::fs::create_dir_all(out_dir).map_err(|source| Error::Io { path: out_dir.to_path_buf(), source })?;
    let mut written = write_reference_outputs(&image, out_dir)?;
    let device = crate::gpu::DeviceInfo::cpu_reference();
    let mut frame = FrameJson::new(camera, scene, &device, Vec::new());
    frame.coverage = image.mask.iter().filter(|m| **m).count() as f64 / image.mask.len() as f64;
    let mut params = serde_json::Map::new();
    params.insert("rays".into(), settings.rays.into());
    params.insert(
        "r_far".into(),
        settings.r_far.map(serde_json::Value::from).unwrap_or(serde_json::Value::Null),
    );
    params.insert("seed".into(), settings.seed.into());
    params.insert("normals".into(), settings.normals.as_str().into());
    params.insert("ray_offset".into(), image.ray_offset.into());
    params.insert("seconds".into(), image.seconds.into());
    frame.params = params;
    let frame_path = out_dir.join("frame.json");
    frame.write(&frame_path)?;
    written.push(frame_path);
    Ok(ReferenceReport {
        covered: image.mask.iter().filter(|m| **m).count(),
        seconds: image.seconds,
        written,
    })
}

/// The reference image of `scene` as `vkao reference` traces it: a molecule as its exact atom
/// spheres (with any other object, a `--ground`, as triangles), anything else as triangles.
pub fn trace(
    scene: &Scene,
    occluders: &Occluders,
    camera: &Camera,
    settings: &ReferenceSettings,
) -> Result<ReferenceImage> {
    let others = Scene {
        source: scene.source.clone(),
        objects: scene.objects.iter().filter(|o| o.name != ATOMS_OBJECT).cloned().collect(),
    };
    let geometry = match (occluders.source == "atoms", others.objects.is_empty()) {
        (true, true) => ReferenceGeometry::Spheres(&occluders.spheres),
        (true, false) => ReferenceGeometry::Mixed { scene: &others, spheres: &occluders.spheres },
        (false, _) => ReferenceGeometry::Mesh(scene),
    };
    render_reference(&geometry, camera, settings)
}
