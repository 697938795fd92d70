//! `vkao bench`: the frame loop over a configuration, or over every point of its sweeps.

use std::sync::Arc;

use super::check_validation;
use crate::bench::bandwidth::FrameShape;
use crate::bench::report::{BenchConfigJson, BenchJson, BenchRunJson, ProbesJson};
use crate::bench::sweep::{Sweep, SweepChange};
use crate::bench::{run_frames, run_frames_interleaved, BenchSettings, FrameLoopReport};
use crate::error::Result;
use crate::gpu::probe::copy_gb_per_s;
use crate::gpu::{Device, DeviceOptions};
use crate::params::{AoOverrides, AoParams};
use crate::pass_id::PassId;
use crate::passes::geometry::Vertex;
use crate::passes::NdLayer;
use crate::renderer::Renderer;
use crate::scene::camera::Camera;
use crate::scene::{load_scene_with_occluders, OccluderArgs, Occluders, Scene};

pub struct BenchJob {
    pub scene: Scene,
    pub occluders: Occluders,
    pub camera: Camera,
    /// The command line's AO parameters; each run resolves them (with its sweep point's on top).
    pub overrides: AoOverrides,
    pub device: DeviceOptions,
    pub settings: BenchSettings,
    pub show_progress: bool,
    /// How the scene was loaded, so a `spheres` sweep can refit the sphere sets.
    pub scene_spec: String,
    pub occluder_args: OccluderArgs,
    /// One sweep per entry: the parameter and its values; each value is one run.
    pub sweeps: Vec<Sweep>,
}

const COPY_PROBE_BYTES: u64 = 256 << 20;

/// One benchmark run, fully resolved before any device exists.
struct RunPlan {
    camera: Camera,
    params: AoParams,
    /// Refitted sphere sets (a `spheres` sweep), else the job's.
    occluders: Option<Occluders>,
    sweep: Option<String>,
}

/// Every run of `job`: the configuration as given, or one per sweep point. Fails on any bad
/// point before the device is created, so nothing is measured or written.
fn plan_runs(job: &BenchJob) -> Result<Vec<RunPlan>> {
    let base = || -> Result<RunPlan> {
        Ok(RunPlan {
            camera: job.camera.clone(),
            params: AoParams::resolve(&job.overrides, &job.scene, &job.occluders)?,
            occluders: None,
            sweep: None,
        })
    };
    if job.sweeps.is_empty() {
        return Ok(vec![base()?]);
    }
    let mut plans = Vec::new();
    for sweep in &job.sweeps {
        for point in &sweep.points {
            let mut plan = RunPlan { sweep: Some(sweep.label(point)), ..base()? };
            match &point.change {
                SweepChange::Size { width, height } => {
                    plan.camera = plan.camera.with_size(*width, *height)?
                }
                SweepChange::Params(overrides) => {
                    plan.params =
                        AoParams::resolve(&job.overrides.with(overrides), &job.scene, &job.occluders)?;
                }
                SweepChange::SpheresPerObject(k) => {
                    let args = OccluderArgs { spheres_per_object: Some(*k), ..job.occluder_args.clone() };
                    plan.occluders = Some(load_scene_with_occluders(&job.scene_spec, &args)?.1);
                }
            }
            plans.push(plan);
        }
    }
    Ok(plans)
}

/// Runs the frame loop of `vkao bench`: the configuration as given, or one run per value of
/// each sweep (one after another, or with `settings.interleave` a frame of each in turn); the
/// copy probe once per device.
pub fn bench(job: &BenchJob) -> Result<BenchJson> {
    let plans = plan_runs(job)?;
    let device = Device::new(&job.device)?;
    let copy_gb_per_s = copy_gb_per_s(&device, COPY_PROBE_BYTES, 5)?;
    let mut runs = Vec::new();
    if job.settings.interleave {
        // Every run's renderer (and render targets) at once, for the shared loop.
        let mut prepared =
            plans.iter().map(|plan| PreparedRun::new(&device, job, plan)).collect::<Result<Vec<_>>>()?;
        let label = format!("{} runs interleaved", prepared.len());
        let reports = with_progress(job, label, prepared.len() as u32, |on_frame| {
            let mut loop_runs: Vec<_> =
                prepared.iter_mut().map(|run| (&mut run.renderer, &run.plan.camera)).collect();
            run_frames_interleaved(&mut loop_runs, job.settings, on_frame)
        })?;
        for (run, report) in prepared.into_iter().zip(reports) {
            runs.push(run.finish(job, report)?);
        }
    } else {
        for plan in &plans {
            let mut run = PreparedRun::new(&device, job, plan)?;
            let label = plan.sweep.clone().unwrap_or_else(|| job.scene.source.clone());
            let report = with_progress(job, label, 1, |on_frame| {
                run_frames(&mut run.renderer, &plan.camera, job.settings, on_frame)
            })?;
            runs.push(run.finish(job, report)?);
        }
    }
    check_validation(&device)?;
    Ok(BenchJson { device: device.info.clone(), probes: ProbesJson { copy_gb_per_s }, runs })
}

/// Runs `frame_loop` under a progress bar of `runs` runs' frames (hidden unless the job shows
/// progress), labelled `label`.
fn with_progress<T>(
    job: &BenchJob,
    label: String,
    runs: u32,
    frame_loop: impl FnOnce(&mut dyn FnMut(u32, u32)) -> Result<T>,
) -> Result<T> {
    let total = (job.settings.warmup + job.settings.frames) * runs;
    let progress = if job.show_progress {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    progress.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames, eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    progress.set_message(label);
    let result = frame_loop(&mut |done, _| progress.set_position(done as u64));
    progress.finish_and_clear();
    result
}

/// One run's renderer, set up for its plan and ready for the frame loop.
struct PreparedRun<'a> {
    plan: &'a RunPlan,
    occluders: &'a Occluders,
    renderer: Renderer,
}

impl<'a> PreparedRun<'a> {
    fn new(device: &Arc<Device>, job: &'a BenchJob, plan: &'a RunPlan) -> Result<Self> {
        let occluders = plan.occluders.as_ref().unwrap_or(&job.occluders);
        let camera = &plan.camera;
        let mut renderer = Renderer::new(device, &job.scene, camera.width, camera.height, &plan.params)?;
        renderer.set_fetch_probe(true);
        renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches)?;
        Ok(PreparedRun { plan, occluders, renderer })
    }

    /// The run's JSON from its frame loop's report: the modelled traffic of each pass, the
    /// coverage and the render targets' memory.
    fn finish(self, job: &BenchJob, mut report: FrameLoopReport) -> Result<BenchRunJson> {
        let PreparedRun { plan, occluders, renderer } = self;
        let (scene, camera, params) = (&job.scene, &plan.camera, &plan.params);
        let front = renderer.read_nd_layer(NdLayer::Front)?;
        let coverage = front.coverage();
        let shape = FrameShape {
            camera,
            params,
            front_depth: &front.depth,
            vertex_bytes: scene.vertex_count() as u64 * std::mem::size_of::<Vertex>() as u64,
            index_bytes: scene.triangle_count() as u64 * 12,
            spheres: occluders.count as u64,
        };
        for pass in &mut report.passes {
            let traffic = shape.traffic(pass.name, pass.fragment_invocations);
            pass.taps = shape.taps(pass.name);
            pass.bytes_read = traffic.bytes_read;
            pass.bytes_written = traffic.bytes_written;
            pass.gb_per_s = if pass.median_ms > 0.0 {
                (traffic.bytes_read + traffic.bytes_written) as f64 / (pass.median_ms * 1e-3) / 1e9
            } else {
                0.0
            };
        }
        Ok(BenchRunJson {
            config: BenchConfigJson {
                scene: scene.source.clone(),
                width: camera.width,
                height: camera.height,
                max_samples: params.max_samples,
                r_far: params.r_far,
                spheres: occluders.count,
                distant: params.distant,
                triangles: scene.triangle_count(),
                coverage,
                warmup: job.settings.warmup,
                frames: job.settings.frames,
                interleaved: job.settings.interleave,
                sweep: plan.sweep.clone(),
            },
            fetch_probe_ms: report.passes.iter().find(|p| p.name == PassId::FetchProbe).map(|p| p.median_ms),
            passes: report.passes,
            cpu_frame_ms: report.cpu_frame_ms,
            gpu_total_median_ms: report.gpu_total_median_ms,
            memory_bytes: renderer.target_memory_bytes(),
        })
    }
}
