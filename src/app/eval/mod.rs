//! `vkao eval`: the evaluation suite, the instrument every default is chosen with. For each
//! case it renders the frame on the GPU and ray-traces the reference for the same camera:
//! capped at r_far for the local term (what the image-space pass estimates) and uncapped for
//! the combined AO. It reports MAE, RMSE, SSIM and bias per case and term, and a summary per
//! set (tuning, held out). References are cached on disk, keyed by everything they depend on.

pub mod report;
pub mod suite;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use super::camera::{resolve_camera, CameraArgs};
use super::check_validation;
use super::reference::trace;
use crate::error::{Error, Result};
use crate::float_image::FloatImage;
use crate::gpu::{Device, DeviceOptions};
use crate::output::images::{read_exr, write_exr};
use crate::params::{AoOverrides, AoParams, AoTerms, DistantMode};
use crate::reference::{compare, ReferenceSettings};
use crate::renderer::{Renderer, TargetSet};
use crate::scene::camera::Camera;
use crate::scene::{is_molecule, load_scene_with_occluders, OccluderArgs, Occluders, Scene};
use report::{CaseResult, EvalReport, EvalSettingsJson};
use suite::{CaseScene, CaseView, EvalCase};

#[derive(Clone)]
pub struct EvalJob {
    /// Cases to run, with the resolved path of model files.
    pub cases: Vec<(EvalCase, Option<PathBuf>)>,
    pub width: u32,
    pub height: u32,
    /// Reference rays per pixel.
    pub rays: u32,
    /// Pixels within this many of a silhouette are not compared (both masks eroded).
    pub erode: u32,
    /// AO parameters for every case (a case's own r_far applies unless `--r-far` is given).
    pub overrides: AoOverrides,
    /// Distant spheres per mesh object (`--spheres`); `None`: each object's default.
    pub spheres_per_object: Option<usize>,
    /// `--surfels`: which objects get surfels.
    pub surfels: crate::scene::SurfelObjects,
    /// `--atom-subdivisions`: each atom's icosphere (default [`crate::scene::ATOM_SUBDIVISIONS`]).
    pub atom_subdivisions: Option<u32>,
    /// Where references are cached; `None`: not cached.
    pub cache: Option<PathBuf>,
    pub device: DeviceOptions,
    pub show_progress: bool,
}

/// One reference image with its mask, as cached: background pixels hold −1.
struct CachedReference {
    accessibility: FloatImage,
    mask: Vec<bool>,
}

fn fnv1a(text: &str) -> u64 {
    fnv1a_bytes(0xcbf2_9ce4_8422_2325, text.bytes())
}

fn fnv1a_bytes(seed: u64, bytes: impl Iterator<Item = u8>) -> u64 {
    bytes.fold(seed, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// The scene as traced: every object's positions, normals and indices (the normals are
/// generated where a file has none, so the file alone does not determine them).
fn scene_digest(scene: &Scene) -> u64 {
    scene.objects.iter().fold(0xcbf2_9ce4_8422_2325, |hash, mesh| {
        let floats = mesh.positions.iter().chain(&mesh.normals).flat_map(|v| v.to_array());
        let hash = fnv1a_bytes(hash, floats.flat_map(|f| f.to_bits().to_le_bytes()));
        fnv1a_bytes(hash, mesh.indices.iter().flat_map(|i| i.to_le_bytes()))
    })
}

/// Everything a reference depends on, hashed: scene (its geometry and normals, and the file's
/// size and modification time), matrices, size, rays, cap.
fn reference_key(
    case: &EvalCase,
    file: Option<&Path>,
    scene: &Scene,
    camera: &Camera,
    rays: u32,
    r_far: Option<f32>,
) -> String {
    let file_stamp = file.and_then(|f| std::fs::metadata(f).ok()).map(|m| {
        let modified = m.modified().ok().and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok());
        format!("{}:{}", m.len(), modified.map_or(0, |d| d.as_nanos()))
    });
    let bits = |m: &glam::Mat4| {
        m.to_cols_array().iter().map(|v| v.to_bits().to_string()).collect::<Vec<_>>().join(",")
    };
    let key = format!(
        "v2|{:?}|{}|{file_stamp:?}|{:016x}|{}x{}|{}|{}|{rays}|{:?}",
        case.scene,
        case.ground,
        scene_digest(scene),
        camera.width,
        camera.height,
        bits(&camera.view),
        bits(&camera.proj),
        r_far.map(f32::to_bits)
    );
    format!("{}-{:016x}", case.name, fnv1a(&key))
}

fn reference_image(
    job: &EvalJob,
    case: &EvalCase,
    file: Option<&Path>,
    scene: &Scene,
    occluders: &Occluders,
    camera: &Camera,
    r_far: Option<f32>,
) -> Result<CachedReference> {
    let cached = job.cache.as_ref().map(|dir| {
        let key = reference_key(case, file, scene, camera, job.rays, r_far);
        dir.join(format!("{key}.exr"))
    });
    if let Some(path) = cached.as_ref().filter(|p| p.is_file()) {
        if let Ok(image) = read_exr(path) {
            if (image.width, image.height) == (camera.width, camera.height) {
                let mask = image.pixels.iter().map(|v| *v >= 0.0).collect();
                return Ok(CachedReference { accessibility: image, mask });
            }
        }
    }
    let settings =
        ReferenceSettings { rays: job.rays, r_far, progress: false, ..ReferenceSettings::default() };
    let image = trace(scene, occluders, camera, &settings)?;
    if let Some(path) = &cached {
        std::fs::create_dir_all(path.parent().expect("cache file has a folder"))
            .map_err(|source| Error::Io { path: path.clone(), source })?;
        let stored: Vec<f32> = image
            .accessibility
            .pixels
            .iter()
            .zip(&image.mask)
            .map(|(a, hit)| if *hit { *a } else { -1.0 })
            .collect();
        write_exr(path, &FloatImage::new(camera.width, camera.height, stored))?;
    }
    Ok(CachedReference { accessibility: image.accessibility, mask: image.mask })
}

fn case_camera(case: &EvalCase, scene: &Scene, width: u32, height: u32) -> Result<Camera> {
    let args = match case.view {
        CaseView::Framed => CameraArgs { size: Some((width, height)), ..Default::default() },
        CaseView::LookAt { eye, target, up } => CameraArgs {
            eye: Some(eye),
            target: Some(target),
            up: Some(up),
            size: Some((width, height)),
            ..Default::default()
        },
    };
    resolve_camera(&args, scene)
}

fn run_case(device: &Arc<Device>, job: &EvalJob, case: &EvalCase, file: Option<&Path>) -> Result<CaseResult> {
    let start = Instant::now();
    let spec = match (&case.scene, file) {
        (CaseScene::Builtin(name), _) => name.to_string(),
        (CaseScene::Model(_), Some(path)) => path.display().to_string(),
        (CaseScene::Model(file), None) => {
            return Err(Error::invalid("eval", format!("model {} not found", file.display())))
        }
    };
    let (scene, occluders) = load_scene_with_occluders(
        &spec,
        &OccluderArgs {
            ground: case.ground_up(),
            spheres_per_object: job.spheres_per_object.filter(|_| !is_molecule(&spec)),
            spheres_file: None,
            surfel_spacing: case.r_far.or(job.overrides.r_far),
            surfels: job.surfels,
            atom_subdivisions: job.atom_subdivisions.filter(|_| is_molecule(&spec)),
        },
    )?;
    let camera = case_camera(case, &scene, job.width, job.height)?;
    let overrides = AoOverrides { r_far: case.r_far, ..Default::default() }.with(&job.overrides);
    let params = AoParams::resolve(&overrides, &scene, &occluders)?;
    let frame = render_frame(device, &scene, &occluders, &camera, &params)?;
    // The local term is measured as a frame of it alone computes it (`--passes local`): beside
    // the distant term it may be resolved differently (GTAO's thickness, see
    // `AoParams::resolve`), and then it is an ingredient of the combined AO, measured there.
    let local_only =
        AoOverrides { terms: Some(AoTerms { local: params.local, distant: false }), ..overrides.clone() };
    let local_params = AoParams::resolve(&local_only, &scene, &occluders)?;
    let same_local_term = local_params == AoParams { distant: DistantMode::Off, ..params.clone() };
    let ao_local = if same_local_term {
        frame.ao_local.expect("requested")
    } else {
        render_frame(device, &scene, &occluders, &camera, &local_params)?.ao_local.expect("requested")
    };
    let (front, ao_combined) = (frame.nd_front.expect("requested"), frame.ao_combined.expect("requested"));
    let gpu_mask: Vec<bool> = front.depth.pixels.iter().map(|d| *d > 0.0).collect();
    let nearest = front.depth.pixels.iter().copied().filter(|d| *d > 0.0).fold(f32::INFINITY, f32::min);
    let disc_radius_px =
        if nearest.is_finite() { params.r_far * camera.pixel_focal() / nearest } else { 0.0 };

    let capped = reference_image(job, case, file, &scene, &occluders, &camera, Some(params.r_far))?;
    let uncapped = reference_image(job, case, file, &scene, &occluders, &camera, None)?;
    let both = |reference: &CachedReference| -> Vec<bool> {
        gpu_mask.iter().zip(&reference.mask).map(|(a, b)| *a && *b).collect()
    };
    let local = compare(&ao_local, &capped.accessibility, Some(&both(&capped)), job.erode)?;
    let combined = compare(&ao_combined, &uncapped.accessibility, Some(&both(&uncapped)), job.erode)?;
    Ok(CaseResult {
        name: case.name.to_string(),
        source: spec,
        held_out: case.held_out,
        triangles: scene.triangle_count(),
        spheres: occluders.count,
        r_far: params.r_far,
        max_disc_radius_px: disc_radius_px,
        local,
        combined,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// One frame of `scene` with `params`, read back: ND layers, local and combined AO.
fn render_frame(
    device: &Arc<Device>,
    scene: &Scene,
    occluders: &Occluders,
    camera: &Camera,
    params: &AoParams,
) -> Result<crate::renderer::FrameImages> {
    let mut renderer = Renderer::new(device, scene, camera.width, camera.height, params)?;
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches)?;
    renderer.render(camera)?;
    renderer.read_back(TargetSet { nd_layers: true, ao_local: true, ao_combined: true, ..TargetSet::NONE })
}

/// Runs every case of `job` on one device.
pub fn eval(job: &EvalJob) -> Result<EvalReport> {
    let device = Device::new(&job.device)?;
    let mut cases = Vec::new();
    for (case, file) in &job.cases {
        if job.show_progress {
            eprintln!("eval: {} ...", case.name);
        }
        cases.push(run_case(&device, job, case, file.as_deref())?);
    }
    check_validation(&device)?;
    Ok(EvalReport::new(
        device.info.clone(),
        EvalSettingsJson {
            width: job.width,
            height: job.height,
            rays: job.rays,
            erode: job.erode,
            overrides: job.overrides.clone(),
        },
        cases,
    ))
}
