//! `vkao render`: one frame (or an animated sequence) headless, and the output folder.

use glam::Vec3;
use std::path::PathBuf;

use super::check_validation;
use crate::error::{Error, Result};
use crate::gpu::{Device, DeviceOptions, PassTiming};
use crate::output::frame_json::{params_json, FrameJson};
use crate::output::images::{write_exr, write_png16, write_png8_grey, write_png8_rgb};
use crate::output::write_atomically;
use crate::params::AoParams;
use crate::renderer::{FrameImages, FrameStats, NdLayerImage, Renderer, TargetSet};
use crate::scene::camera::Camera;
use crate::scene::{Occluders, Scene};

/// `--animate NAME --time T --frames N --fps F`.
#[derive(Debug, Clone)]
pub struct AnimationJob {
    pub name: String,
    pub deformation: crate::scene::Deformation,
    pub time: f32,
    pub frames: u32,
    pub fps: f32,
}

impl AnimationJob {
    pub fn validate(&self) -> Result<()> {
        if self.frames == 0 || self.frames > 10_000 {
            return Err(Error::invalid("--frames", format!("{}: must be 1..=10000", self.frames)));
        }
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 1000.0) {
            return Err(Error::invalid("--fps", format!("{}: must be in (0, 1000]", self.fps)));
        }
        if !self.time.is_finite() {
            return Err(Error::invalid("--time", "must be finite"));
        }
        Ok(())
    }
}

pub struct RenderJob {
    pub animation: Option<AnimationJob>,
    pub scene: Scene,
    pub occluders: Occluders,
    pub camera: Camera,
    pub params: AoParams,
    pub out_dir: PathBuf,
    /// Also write the distant spheres of the (last) frame as `spheres.obj`.
    pub spheres_obj: bool,
    pub device: DeviceOptions,
}

/// What `vkao render` reports after writing its files.
#[derive(Debug, Clone)]
pub struct RenderReport {
    pub device_name: String,
    pub passes: Vec<PassTiming>,
    pub frame: FrameJson,
    pub written: Vec<PathBuf>,
    pub validation_errors: u32,
    pub validation_warnings: u32,
}

/// Renders one frame headless and writes the output folder (DESIGN §3).
pub fn render(job: &RenderJob) -> Result<RenderReport> {
    let device = Device::new(&job.device)?;
    let mut renderer = Renderer::new(&device, &job.scene, job.camera.width, job.camera.height, &job.params)?;
    renderer.set_occluders(&job.occluders.spheres, &job.occluders.facing, &job.occluders.patches)?;
    let out = |name: &str| job.out_dir.join(name);
    let (w, h) = (job.camera.width, job.camera.height);
    let mut written = Vec::new();

    // Deforming models: every frame deforms the vertices and moves the spheres, and a sequence
    // writes numbered previews as it goes (each after its frame has rendered).
    let mut animator = job
        .animation
        .as_ref()
        .map(|a| crate::animate::Animator::new(&job.scene, job.occluders.motions.clone(), a.deformation));
    let frames = job.animation.as_ref().map_or(1, |a| a.frames);
    let (mut deform_ms, mut spheres_ms) = (Vec::new(), Vec::new());
    let mut stats = None;
    for index in 0..frames {
        if let (Some(animator), Some(animation)) = (animator.as_mut(), job.animation.as_ref()) {
            let frame = animator.frame(animation.time + index as f32 / animation.fps)?;
            deform_ms.push(frame.deform_ms);
            spheres_ms.push(frame.spheres_ms);
            renderer.update_vertices(frame.vertices)?;
            renderer.set_occluders(frame.spheres, &job.occluders.facing, &job.occluders.patches)?;
        }
        stats = Some(renderer.render(&job.camera)?);
        if frames > 1 {
            std::fs::create_dir_all(&job.out_dir)
                .map_err(|source| Error::Io { path: job.out_dir.clone(), source })?;
            let previews =
                renderer.read_back(TargetSet { final_color: true, ao_combined: true, ..TargetSet::NONE })?;
            let path = out(&format!("final_{index:04}.png"));
            write_png8_rgb(&path, w, h, rgb(&previews.final_color.expect("requested")))?;
            written.push(path);
            let path = out(&format!("ao_{index:04}.png"));
            write_png16(&path, &previews.ao_combined.expect("requested"), 0.0, 1.0)?;
            written.push(path);
        }
    }
    let stats = stats.expect("at least one frame");
    let animation = job.animation.as_ref().map(|animation| {
        let median = |v: &[f64]| crate::stats::Summary::of(v).map_or(0.0, |s| s.median);
        serde_json::json!({
            "deformation": animation.name, "time": animation.time, "frames": animation.frames,
            "fps": animation.fps, "last_time": animation.time + (animation.frames - 1) as f32 / animation.fps,
            "deform_cpu_median_ms": median(&deform_ms), "sphere_update_cpu_median_ms": median(&spheres_ms),
        })
    });
    let output = FrameOutput {
        scene: &job.scene,
        occluders: &job.occluders,
        camera: &job.camera,
        animation,
        out_dir: &job.out_dir,
        spheres_obj: job.spheres_obj,
    };
    let (frame, files) = write_frame_outputs(&renderer, &device, &stats, &output)?;
    written.extend(files);

    drop(renderer);
    let (validation_errors, validation_warnings) =
        device.validation().map(|v| (v.errors(), v.warnings())).unwrap_or((0, 0));
    Ok(RenderReport {
        device_name: device.info.name.clone(),
        passes: stats.passes,
        frame,
        written,
        validation_errors,
        validation_warnings,
    })
}

/// What a frame's output folder records beside the renderer's own state.
pub struct FrameOutput<'a> {
    pub scene: &'a Scene,
    pub occluders: &'a Occluders,
    /// The camera the frame was rendered with (frame.json's, so `--camera-json` reproduces it).
    pub camera: &'a Camera,
    /// frame.json's `params.animation`, for a deformed frame.
    pub animation: Option<serde_json::Value>,
    pub out_dir: &'a std::path::Path,
    /// Also write the distant spheres as `spheres.obj`.
    pub spheres_obj: bool,
}

/// Writes the output folder (DESIGN §3) of the frame the renderer last rendered: reads its
/// targets back, refuses a frame the validation layers objected to, then writes every file
/// (each atomically). Shared by `vkao render` and the viewer's save key.
pub fn write_frame_outputs(
    renderer: &Renderer,
    device: &Device,
    stats: &FrameStats,
    output: &FrameOutput<'_>,
) -> Result<(FrameJson, Vec<PathBuf>)> {
    let FrameImages {
        nd_front: Some(front),
        nd_back: Some(back),
        ao_local: Some(ao_local),
        ao_local_raw: Some(ao_local_raw),
        ao_distant: Some(ao_distant),
        ao_combined: Some(ao_combined),
        albedo: Some(albedo),
        final_color: Some(final_color),
        ..
    } = renderer.read_back(TargetSet::OUTPUTS)?
    else {
        unreachable!("every target was requested");
    };
    // A frame the validation layers objected to is not written out (nothing is published).
    check_validation(device)?;

    let (w, h) = (output.camera.width, output.camera.height);
    let mut frame = FrameJson::new(output.camera, output.scene, &device.info, stats.passes.clone());
    frame.coverage = front.coverage();
    frame.params = params_json(renderer.params());
    // The band in pixels on each side of the picture (the fraction is `guard_band`).
    frame.params.insert("guard_band_pixels".into(), renderer.targets().border().into());
    if let Some(animation) = &output.animation {
        frame.params.insert("animation".into(), animation.clone());
    }
    frame.scene.spheres = output.occluders.count;
    frame.occluders = Some(output.occluders.clone());
    frame.target_memory_bytes = renderer.target_memory_bytes();

    let out_dir = output.out_dir;
    std::fs::create_dir_all(out_dir).map_err(|source| Error::Io { path: out_dir.to_path_buf(), source })?;
    let out = |name: &str| out_dir.join(name);
    let mut written = Vec::new();
    let mut record = |path: PathBuf| {
        written.push(path.clone());
        path
    };

    let mask: Vec<u8> = front.depth.pixels.iter().map(|d| if *d > 0.0 { 255 } else { 0 }).collect();
    write_png8_grey(&record(out("mask.png")), w, h, mask)?;
    for (layer, name) in [(&front, "nd_front"), (&back, "nd_back")] {
        write_exr(&record(out(&format!("{name}_depth.exr"))), &layer.depth)?;
        write_png8_rgb(&record(out(&format!("{name}_normal.png"))), w, h, normal_preview(layer))?;
    }
    write_exr(&record(out("ao_local.exr")), &ao_local)?;
    write_png16(&record(out("ao_local.png")), &ao_local, 0.0, 1.0)?;
    write_exr(&record(out("ao_local_raw.exr")), &ao_local_raw)?;
    write_exr(&record(out("ao_distant.exr")), &ao_distant)?;
    write_png16(&record(out("ao_distant.png")), &ao_distant, 0.0, 1.0)?;
    write_exr(&record(out("ao.exr")), &ao_combined)?;
    write_png16(&record(out("ao.png")), &ao_combined, 0.0, 1.0)?;
    write_png8_rgb(&record(out("final.png")), w, h, rgb(&final_color))?;
    write_png8_rgb(&record(out("albedo.png")), w, h, rgb(&albedo))?;
    if output.spheres_obj {
        let path = record(out("spheres.obj"));
        let spheres = renderer.spheres().to_vec();
        write_atomically(&path, |tmp| Ok(crate::scene::write_spheres_obj(&spheres, tmp)?))?;
    }
    frame.write(&record(out("frame.json")))?;
    Ok((frame, written))
}

/// View-space normals as RGB = n * 0.5 + 0.5; background black.
fn normal_preview(layer: &NdLayerImage) -> Vec<u8> {
    layer
        .normals
        .iter()
        .zip(&layer.depth.pixels)
        .flat_map(|(n, d)| {
            if *d > 0.0 {
                let c = (*n * 0.5 + Vec3::splat(0.5)) * 255.0;
                [c.x.round() as u8, c.y.round() as u8, c.z.round() as u8]
            } else {
                [0, 0, 0]
            }
        })
        .collect()
}

/// RGBA8 rows without their alpha.
fn rgb(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}
