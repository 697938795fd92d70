//! `vkao` command line: parses arguments, calls the library, prints. No rendering logic here.

use clap::{Args, Parser, Subcommand};
use glam::Vec3;
use std::path::PathBuf;
use std::process::ExitCode;

use vkao::app::{self, BenchJob, CameraArgs, RenderJob};
use vkao::bench::sweep::Sweep;
use vkao::bench::BenchSettings;
use vkao::gpu::{list_devices, DeviceOptions};
use vkao::output::tables::{bench_csv, bench_table, timing_table};
use vkao::params::{
    AoOverrides, AoParams, AoTerms, CombineMode, DistantAccumulation, DistantMode, GtaoThickness,
    LocalMethod, OccluderLayers, PatternMode, SampleSpheres,
};
use vkao::scene::{load_scene_with_occluders, OccluderArgs, Occluders};

#[derive(Parser)]
#[command(
    name = "vkao",
    version,
    about = "Hybrid real-time ambient occlusion in explicit Vulkan (Shanmugam & Arikan 2007)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render one frame headless and write the output folder.
    Render(RenderArgs),
    /// Time the passes over many frames: median, p5, p95, min per pass.
    Bench(BenchArgs),
    /// The evaluation suite: GPU AO against ray-traced references on many scenes, one table.
    Eval(EvalArgs),
    /// CPU ray-traced ground-truth AO of the same scene and camera.
    Reference(ReferenceArgs),
    /// Compare two AO images: MAE, RMSE, PSNR, SSIM over their masks.
    Compare(CompareArgs),
    /// List Vulkan devices; the one vkao would use is marked with '*'.
    Devices(GpuArgs),
}

#[derive(Args)]
struct GpuArgs {
    /// Device to use: an index or a name substring (see `vkao devices`).
    #[arg(long)]
    device: Option<String>,
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Deform the model: twist, bend or wave (spheres follow their bound vertices).
    #[arg(long)]
    animate: Option<String>,
    /// Animation time of the (first) frame, seconds.
    #[arg(long, default_value_t = 1.0)]
    time: f32,
    /// Render a sequence of N frames (final_NNNN.png, ao_NNNN.png), 1/fps apart.
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Frames per second of the sequence.
    #[arg(long, default_value_t = 24.0)]
    fps: f32,
    /// Also write the distant spheres as spheres.obj (an 80-triangle icosphere each), to inspect the sphere set.
    #[arg(long)]
    spheres_obj: bool,
}

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// Untimed frames first (lavapipe JIT-compiles each pipeline on its first draw).
    #[arg(long, default_value_t = 10)]
    warmup: u32,
    /// Timed frames.
    #[arg(long, default_value_t = 50)]
    frames: u32,
    /// Also write the results as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Also write one CSV row per pass and run.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Sweep one parameter, one run per value: size=512x384,1024x768 | max_samples=8,16,36 |
    /// spheres=4,8,16 | distant=scatter,gather | pattern=fixed,rotated | denoise=off,on |
    /// sample_spheres=area,disc. Repeat for several sweeps.
    /// (Parsed with the other arguments, before anything runs: a bad value is one error line.)
    #[arg(long)]
    sweep: Vec<String>,
    /// Folder for one SVG plot per sweep (sweep_KEY.svg: per-pass time against the parameter).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Args)]
struct EvalArgs {
    #[command(flatten)]
    ao: AoOptions,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Image size WxH of every case.
    #[arg(long, value_parser = parse_size, default_value = "320x240")]
    size: (u32, u32),
    /// Reference rays per pixel (cosine-weighted, stratified).
    #[arg(long, default_value_t = 512)]
    rays: u32,
    /// Leave out pixels within N pixels of a silhouette (of either image).
    #[arg(long, default_value_t = 2)]
    erode: u32,
    /// Run only these cases (comma-separated names, see the table).
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// Folder of the development models (default: ../shared/models when it exists).
    #[arg(long)]
    models: Option<PathBuf>,
    /// Only the cases that ship with the code.
    #[arg(long, conflicts_with = "models")]
    no_models: bool,
    /// Where ray-traced references are cached (keyed by everything they depend on).
    #[arg(long, default_value = "target/vkao-eval-cache")]
    cache: PathBuf,
    /// Trace every reference anew and cache nothing.
    #[arg(long)]
    no_cache: bool,
    /// Also write the results as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Run the suite once per local method and print them side by side (e.g. paper,gtao).
    #[arg(long, value_delimiter = ',', conflicts_with = "local")]
    methods: Option<Vec<LocalMethod>>,
    /// Enable Vulkan validation (with synchronization validation).
    #[arg(long)]
    validation: bool,
}

#[derive(Args)]
struct ReferenceArgs {
    /// As for `render`.
    #[arg(long, default_value = "default")]
    scene: String,
    #[command(flatten)]
    camera: CameraOptions,
    /// Put the scene on a ground plane, as `render --ground` does.
    #[arg(long)]
    ground: bool,
    /// Hemisphere rays per pixel (cosine-weighted, stratified).
    #[arg(long, default_value_t = 256)]
    rays: u32,
    /// Cap ray length (world units); default: uncapped.
    #[arg(long)]
    r_far: Option<f32>,
    /// Seed of the per-pixel ray streams.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Normal the hemisphere is built around.
    #[arg(long, default_value = "interpolated")]
    normals: vkao::reference::NormalMode,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args)]
struct CompareArgs {
    /// First image (single-channel EXR, e.g. out/ao_local.exr).
    a: PathBuf,
    /// Second image, usually the reference (e.g. ref/ao.exr).
    b: PathBuf,
    /// Mask PNG of A (255 = surface); pixels outside it are ignored.
    #[arg(long)]
    mask: Option<PathBuf>,
    /// Mask PNG of B, intersected with --mask.
    #[arg(long)]
    mask_b: Option<PathBuf>,
    /// Drop pixels within N pixels of a mask edge (silhouettes).
    #[arg(long, default_value_t = 0)]
    erode: u32,
    /// Write a signed false-colour error image (red: A > B, blue: A < B).
    #[arg(long)]
    diff: Option<PathBuf>,
    /// Print the metrics as JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// What defines a frame: scene, camera, AO parameters, device.
#[derive(Args)]
struct FrameArgs {
    /// `default` (embedded scene), another built-in (`sphere`, `sphere-on-plane`), or a path to an .obj or .pdb file.
    #[arg(long, default_value = "default")]
    scene: String,
    /// Put the scene on a ground plane touching its lowest point.
    #[arg(long)]
    ground: bool,
    #[command(flatten)]
    camera: CameraOptions,
    #[command(flatten)]
    ao: AoOptions,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Enable Vulkan validation (with synchronization validation). On by default in debug builds.
    #[arg(long, conflicts_with = "no_validation")]
    validation: bool,
    /// Disable validation in debug builds.
    #[arg(long)]
    no_validation: bool,
}

#[derive(Args)]
struct CameraOptions {
    /// Camera position, world units: x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    eye: Option<Vec3>,
    /// Point looked at: x,y,z (default: the scene's centre)
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    target: Option<Vec3>,
    /// Up direction: x,y,z (default 0,1,0)
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    up: Option<Vec3>,
    /// Vertical field of view in degrees (default 45).
    #[arg(long)]
    fov_y: Option<f32>,
    /// Image size WxH (default 1024x768).
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Camera from a JSON file: {width, height, view[16], proj[16]}; a frame.json works.
    #[arg(long)]
    camera_json: Option<PathBuf>,
}

/// AO parameters; unset ones take scene-derived defaults (recorded in frame.json).
#[derive(Args)]
struct AoOptions {
    /// Far fall-off distance of the image-space pass, world units (default: 4% of the scene diagonal).
    #[arg(long)]
    r_far: Option<f32>,
    /// Most samples per pixel in the image-space pass (1..=256; default 36, as in the paper).
    #[arg(long)]
    max_samples: Option<u32>,
    /// Seed of the jittered sampling pattern (default 1).
    #[arg(long)]
    pattern_seed: Option<u64>,
    /// Push-back of each sample sphere along -n, in sphere radii (default 0: on the surface; 1: the paper's tangent placement).
    #[arg(long)]
    pushback: Option<f32>,
    /// Scale of each sample sphere's radius (default 1: matches the area the sample stands for).
    #[arg(long)]
    sphere_scale: Option<f32>,
    /// ND layers the image-space pass takes occluders from.
    #[arg(long, value_enum)]
    layers: Option<OccluderLayers>,
    /// How each pixel uses the sampling pattern: fixed (the paper: one pattern for every pixel),
    /// rotated (per-pixel noise) or interleaved (4×4 ordered rotations).
    #[arg(long, value_enum)]
    pattern: Option<PatternMode>,
    /// Sample spheres sized by area alone (area) or bounded to a disc's occlusion (disc).
    #[arg(long, value_enum)]
    sample_spheres: Option<SampleSpheres>,
    /// Method of the local term: paper (the image-space pass, §4) or gtao (horizon-based).
    #[arg(long, value_enum)]
    local: Option<LocalMethod>,
    /// GTAO: surfaces are as thick as the ND-buffer's two layers say (layers) or infinitely (none).
    #[arg(long, value_enum)]
    gtao_thickness: Option<GtaoThickness>,
    /// Far samples of the local term read the ND-buffer pyramid (nd_mips pass): on or off.
    #[arg(long, value_parser = parse_on_off)]
    nd_mips: Option<bool>,
    /// Edge-aware denoising of the local term: on or off.
    #[arg(long, value_parser = parse_on_off)]
    denoise: Option<bool>,
    /// Distant pass: billboards (the paper's scatter), the gather baseline, or off.
    #[arg(long, value_enum)]
    distant: Option<DistantMode>,
    /// A distant sphere is ignored where it occludes less than this: d_far = r/sqrt(epsilon) (default 1/255).
    #[arg(long)]
    epsilon: Option<f32>,
    /// Distant spheres per mesh object, fitted by Lloyd clustering (default 8; fewer for tiny meshes).
    #[arg(long)]
    spheres: Option<usize>,
    /// Distant spheres from a file of `x y z r` lines instead.
    #[arg(long)]
    spheres_file: Option<PathBuf>,
    /// How the local and distant terms are merged into ao.exr (default max; the paper adds).
    #[arg(long, value_enum)]
    combine: Option<CombineMode>,
    /// How the distant pass sums spheres: multiply (default: independent occluders) or add (the paper).
    #[arg(long, value_enum)]
    distant_accumulation: Option<DistantAccumulation>,
    /// Leave distant spheres whose surface is nearer than this to the image-space pass (world units; default r_far; 0 keeps all).
    #[arg(long)]
    distant_near: Option<f32>,
    /// Width of the near split's hand-over below --distant-near (world units; default: a
    /// fraction of it; 0: the hard split).
    #[arg(long)]
    distant_near_band: Option<f32>,
    /// Each distant sphere's occlusion falls to zero at d_far (paper §8): on or off.
    #[arg(long, value_parser = parse_on_off)]
    falloff: Option<bool>,
    /// AO terms to compute, comma-separated: local, distant (default both); the combine always runs.
    #[arg(long, value_delimiter = ',')]
    passes: Option<Vec<AoTerm>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum AoTerm {
    /// The image-space pass.
    Local,
    /// The distant-occluder pass.
    Distant,
}

impl AoOptions {
    /// The options as given; `AoParams::resolve` fills in the rest (in the library).
    fn overrides(&self) -> AoOverrides {
        AoOverrides {
            r_far: self.r_far,
            max_samples: self.max_samples,
            pattern_seed: self.pattern_seed,
            pushback: self.pushback,
            sphere_scale: self.sphere_scale,
            layers: self.layers,
            pattern: self.pattern,
            sample_spheres: self.sample_spheres,
            denoise: self.denoise,
            nd_mips: self.nd_mips,
            local_method: self.local,
            gtao_thickness: self.gtao_thickness,
            epsilon: self.epsilon,
            distant: self.distant,
            combine: self.combine,
            distant_accumulation: self.distant_accumulation,
            distant_near: self.distant_near,
            distant_near_band: self.distant_near_band,
            falloff: self.falloff,
            terms: self.passes.as_ref().map(|terms| AoTerms {
                local: terms.contains(&AoTerm::Local),
                distant: terms.contains(&AoTerm::Distant),
            }),
        }
    }

    fn occluder_args(&self, ground: bool) -> OccluderArgs {
        OccluderArgs { ground, spheres_per_object: self.spheres, spheres_file: self.spheres_file.clone() }
    }
}

fn parse_vec3(text: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected x,y,z, got {text:?}"));
    }
    let mut v = [0.0f32; 3];
    for (slot, part) in v.iter_mut().zip(parts) {
        *slot = part.trim().parse().map_err(|_| format!("{part:?} is not a number"))?;
        if !slot.is_finite() {
            return Err(format!("{part:?} is not finite"));
        }
    }
    Ok(Vec3::from(v))
}

fn parse_on_off(text: &str) -> Result<bool, String> {
    match text {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("expected on or off, got {text:?}")),
    }
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(|| format!("expected WxH, got {text:?}"))?;
    let parse = |s: &str| s.trim().parse::<u32>().map_err(|_| format!("{s:?} is not a positive integer"));
    Ok((parse(w)?, parse(h)?))
}

/// A frame's inputs, resolved from the command line.
struct Resolved {
    scene: vkao::scene::Scene,
    occluders: Occluders,
    camera: vkao::scene::camera::Camera,
    overrides: AoOverrides,
    params: AoParams,
    device: DeviceOptions,
}

impl CameraOptions {
    fn to_camera_args(&self) -> CameraArgs {
        CameraArgs {
            eye: self.eye,
            target: self.target,
            up: self.up,
            fov_y_deg: self.fov_y,
            size: self.size,
            camera_json: self.camera_json.clone(),
        }
    }
}

impl FrameArgs {
    fn resolve(self) -> vkao::Result<Resolved> {
        let (scene, occluders) = load_scene_with_occluders(&self.scene, &self.ao.occluder_args(self.ground))?;
        let camera = app::resolve_camera(&self.camera.to_camera_args(), &scene)?;
        let overrides = self.ao.overrides();
        let params = AoParams::resolve(&overrides, &scene)?;
        let validation = (DeviceOptions::default().validation || self.validation) && !self.no_validation;
        Ok(Resolved {
            scene,
            occluders,
            camera,
            overrides,
            params,
            device: DeviceOptions { validation, device: self.gpu.device },
        })
    }
}

fn run(cli: Cli) -> vkao::Result<()> {
    match cli.command {
        Command::Devices(args) => {
            for d in list_devices(args.device.as_deref())? {
                let mark = if d.chosen { '*' } else { ' ' };
                println!("{mark} {}: {} ({}, Vulkan {})", d.index, d.name, d.device_type, d.api_version);
            }
            Ok(())
        }
        Command::Render(args) => {
            let animation = match &args.animate {
                Some(name) => Some(app::AnimationJob {
                    name: name.clone(),
                    deformation: vkao::scene::Deformation::from_name(name)?,
                    time: args.time,
                    frames: args.frames,
                    fps: args.fps,
                }),
                None if args.frames != 1 => {
                    return Err(vkao::Error::invalid("--frames", "a sequence needs --animate"));
                }
                None => None,
            };
            if let Some(animation) = &animation {
                animation.validate()?;
            }
            let Resolved { scene, occluders, camera, params, device, .. } = args.frame.resolve()?;
            let job = RenderJob {
                animation,
                scene,
                occluders,
                camera,
                params,
                out_dir: args.out,
                spheres_obj: args.spheres_obj,
                device,
            };
            let report = app::render(&job)?;
            print!("{}", timing_table(&report.device_name, &report.passes));
            println!(
                "scene: {} ({} triangles), {}x{}, coverage {:.1}%",
                report.frame.scene.source,
                report.frame.scene.triangles,
                report.frame.width,
                report.frame.height,
                report.frame.coverage * 100.0
            );
            println!("wrote {} files to {}", report.written.len(), job.out_dir.display());
            Ok(())
        }
        Command::Reference(args) => {
            let occluder_args = OccluderArgs { ground: args.ground, ..Default::default() };
            let (scene, occluders) = load_scene_with_occluders(&args.scene, &occluder_args)?;
            let camera = app::resolve_camera(&args.camera.to_camera_args(), &scene)?;
            let settings = vkao::reference::ReferenceSettings {
                rays: args.rays,
                r_far: args.r_far,
                seed: args.seed,
                normals: args.normals,
                progress: true,
            };
            let report = app::reference(&scene, &occluders, &camera, &settings, &args.out)?;
            println!(
                "reference: {} rays per pixel, {} covered pixels, {:.2} s; wrote {} files to {}",
                settings.rays,
                report.covered,
                report.seconds,
                report.written.len(),
                args.out.display()
            );
            Ok(())
        }
        Command::Eval(args) => {
            let models =
                if args.no_models { None } else { app::eval::suite::models_dir(args.models.as_deref()) };
            let mut cases = app::eval::suite::available_cases(models.as_deref());
            if let Some(only) = &args.only {
                let known: Vec<&str> = cases.iter().map(|(c, _)| c.name).collect();
                if let Some(unknown) = only.iter().find(|n| !known.contains(&n.as_str())) {
                    return Err(vkao::Error::invalid(
                        "--only",
                        format!("no case {unknown:?} here (cases: {})", known.join(", ")),
                    ));
                }
                cases.retain(|(c, _)| only.iter().any(|n| n == c.name));
            }
            if args.rays == 0 || args.rays > vkao::reference::MAX_RAYS {
                return Err(vkao::Error::invalid(
                    "--rays",
                    format!("must be 1..={}", vkao::reference::MAX_RAYS),
                ));
            }
            let job = app::eval::EvalJob {
                cases,
                width: args.size.0,
                height: args.size.1,
                rays: args.rays,
                erode: args.erode,
                overrides: args.ao.overrides(),
                spheres_per_object: args.ao.spheres,
                cache: (!args.no_cache).then(|| args.cache.clone()),
                device: DeviceOptions {
                    validation: DeviceOptions::default().validation || args.validation,
                    device: args.gpu.device,
                },
                show_progress: true,
            };
            let Some(methods) = &args.methods else {
                let report = app::eval::eval(&job)?;
                print!("{}", report.table());
                if let Some(path) = &args.json {
                    vkao::output::write_json(path, &report)?;
                }
                return Ok(());
            };
            let mut runs = Vec::new();
            for method in methods {
                let overrides = AoOverrides { local_method: Some(*method), ..job.overrides.clone() };
                let report = app::eval::eval(&app::eval::EvalJob { overrides, ..job.clone() })?;
                let label = serde_json::to_value(method).ok().and_then(|v| v.as_str().map(String::from));
                runs.push((label.unwrap_or_default(), report));
            }
            print!("{}", app::eval::report::comparison_table(&runs));
            if let Some(path) = &args.json {
                let keyed: serde_json::Map<String, serde_json::Value> = runs
                    .iter()
                    .map(|(label, report)| {
                        (label.clone(), serde_json::to_value(report).expect("report serialises"))
                    })
                    .collect();
                vkao::output::write_json(path, &keyed)?;
            }
            Ok(())
        }
        Command::Compare(args) => {
            let metrics = vkao::reference::compare_files(
                &args.a,
                &args.b,
                args.mask.as_deref(),
                args.mask_b.as_deref(),
                args.erode,
                args.diff.as_deref(),
            )?;
            if args.json {
                println!("{}", serde_json::to_string_pretty(&metrics).expect("metrics serialise"));
            } else {
                println!(
                    "pixels {}  MAE {:.5}  RMSE {:.5}  PSNR {:.2} dB  SSIM {:.4}  max |d| {:.4}  mean signed {:+.5}",
                    metrics.pixels, metrics.mae, metrics.rmse, metrics.psnr, metrics.ssim, metrics.max_abs, metrics.mean_signed
                );
            }
            Ok(())
        }
        Command::Bench(args) => {
            // Sweeps first: a bad value must fail before a scene is loaded or a device created.
            let sweeps = args
                .sweep
                .iter()
                .map(|text| text.parse::<Sweep>().map_err(|message| vkao::Error::invalid("--sweep", message)))
                .collect::<vkao::Result<Vec<Sweep>>>()?;
            if args.frames == 0 {
                return Err(vkao::Error::invalid("--frames", "must be at least 1"));
            }
            let scene_spec = args.frame.scene.clone();
            let occluder_args = args.frame.ao.occluder_args(args.frame.ground);
            let Resolved { scene, occluders, camera, overrides, device, .. } = args.frame.resolve()?;
            let job = BenchJob {
                scene_spec,
                occluder_args,
                sweeps: sweeps.clone(),
                scene,
                occluders,
                camera,
                overrides,
                device,
                settings: BenchSettings { warmup: args.warmup, frames: args.frames },
                show_progress: true,
            };
            let report = app::bench(&job)?;
            print!("{}", bench_table(&report));
            if let Some(dir) = &args.plot {
                std::fs::create_dir_all(dir)
                    .map_err(|source| vkao::Error::Io { path: dir.clone(), source })?;
                for sweep in &sweeps {
                    let key = sweep.key.name();
                    if let Some(svg) = vkao::output::plot::sweep_svg(&report, key) {
                        vkao::output::write_text(&dir.join(format!("sweep_{key}.svg")), &svg)?;
                    }
                }
            }
            if let Some(path) = &args.csv {
                vkao::output::write_text(path, &bench_csv(&report))?;
            }
            if let Some(path) = &args.json {
                vkao::output::write_json(path, &report)?;
            }
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    restore_default_sigpipe();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("vkao: error: {error}");
            ExitCode::FAILURE
        }
    }
}

/// Rust ignores SIGPIPE, so `vkao bench | head` would panic on the first print after `head`
/// exits; a command-line tool should end quietly instead, as the shell expects.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is always valid.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
