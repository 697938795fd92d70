//! The command line's grammar (clap): one struct per command and option group, and how the
//! options map to the library's inputs (`AoOverrides`, `OccluderArgs`, `CameraArgs`). The
//! binary (`src/main.rs`) parses with these and dispatches to `app`.

use clap::{Args, Parser, Subcommand};
use glam::Vec3;
use std::path::PathBuf;

use crate::app::{self, CameraArgs};
use crate::gpu::DeviceOptions;
use crate::params::{
    parse_on_off, AoOverrides, AoParams, AoTerms, CombineMode, DistantAccumulation, DistantMode,
    DistantResolution, GtaoThickness, LocalMethod, OccluderLayers, PatternMode, SampleSpheres,
};
use crate::scene::{load_scene_with_occluders, OccluderArgs, Occluders, SurfelObjects};

#[derive(Parser)]
#[command(
    name = "vkao",
    version,
    about = "Hybrid real-time ambient occlusion in explicit Vulkan (Shanmugam & Arikan 2007)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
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
    /// An interactive window on the same renderer: fly around, switch buffers and parameters,
    /// watch the per-pass GPU times.
    View(ViewArgs),
    /// List Vulkan devices; the one vkao would use is marked with '*'.
    Devices(GpuArgs),
}

#[derive(Args)]
pub struct GpuArgs {
    /// Device to use: an index or a name substring (see `vkao devices`).
    #[arg(long)]
    pub device: Option<String>,
}

#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Deform the model: twist, bend or wave (spheres follow their bound vertices).
    #[arg(long)]
    pub animate: Option<String>,
    /// Animation time of the (first) frame, seconds.
    #[arg(long, default_value_t = 1.0)]
    pub time: f32,
    /// Render a sequence of N frames (final_NNNN.png, ao_NNNN.png), 1/fps apart.
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Frames per second of the sequence.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f32,
    /// Also write the distant spheres as spheres.obj (an 80-triangle icosphere each), to inspect the sphere set.
    #[arg(long)]
    pub spheres_obj: bool,
}

#[derive(Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Deform the model, played in real time (Space pauses): twist, bend or wave.
    #[arg(long)]
    pub animate: Option<String>,
    /// Animation time of the first frame, seconds.
    #[arg(long, default_value_t = 1.0)]
    pub time: f32,
    /// Exit after N presented frames (scripted runs and tests).
    #[arg(long)]
    pub frames: Option<u64>,
    /// Write the presented image as PNG here: the last frame (with --frames), and on F12.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Hide the on-screen panel (H toggles it).
    #[arg(long)]
    pub no_ui: bool,
    /// Buffer shown first: final, ao, ao_local, ao_local_raw, ao_distant, normals, depth, back_depth.
    #[arg(long, default_value = "final")]
    pub show: String,
    /// Swapchain present mode; a mode the window does not offer falls back to fifo (with a note).
    #[arg(long, value_enum, default_value = "fifo")]
    pub present_mode: app::view::PresentMode,
    /// Scripted input after FRAME presented frames: FRAME:key=NAME, FRAME:resize=WxH,
    /// FRAME:minimize, FRAME:restore (repeatable; in order).
    #[arg(long = "at", value_name = "FRAME:ACTION")]
    pub script: Vec<String>,
    /// Output folder of the save key (P): the files of `vkao render`.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Untimed frames first (lavapipe JIT-compiles each pipeline on its first draw).
    #[arg(long, default_value_t = 10)]
    pub warmup: u32,
    /// Timed frames.
    #[arg(long, default_value_t = 50)]
    pub frames: u32,
    /// Also write the results as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also write one CSV row per pass and run.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Sweep one parameter, one run per value: size=512x384,1024x768 | max_samples=8,16,36 |
    /// spheres=4,8,16 | distant=scatter,gather | pattern=fixed,rotated | denoise=off,on |
    /// sample_spheres=area,disc. Repeat for several sweeps.
    /// (Parsed with the other arguments, before anything runs: a bad value is one error line.)
    #[arg(long)]
    pub sweep: Vec<String>,
    /// Folder for one SVG plot per sweep (sweep_KEY.svg: per-pass time against the parameter).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Render the sweeps' runs a frame of each in turn rather than one run after another, so
    /// that a machine whose speed drifts slows every run alike and their ratios hold (holds
    /// every run's render targets at once).
    #[arg(long)]
    pub interleave: bool,
}

#[derive(Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub ao: AoOptions,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Image size WxH of every case.
    #[arg(long, value_parser = parse_size, default_value = "320x240")]
    pub size: (u32, u32),
    /// Reference rays per pixel (cosine-weighted, stratified).
    #[arg(long, default_value_t = 512)]
    pub rays: u32,
    /// Leave out pixels within N pixels of a silhouette (of either image).
    #[arg(long, default_value_t = 2)]
    pub erode: u32,
    /// Run only these cases (comma-separated names, see the table).
    #[arg(long, value_delimiter = ',')]
    pub only: Option<Vec<String>>,
    /// Folder of the development models (default: ../shared/models when it exists).
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Only the cases that ship with the code.
    #[arg(long, conflicts_with = "models")]
    pub no_models: bool,
    /// Where ray-traced references are cached (keyed by everything they depend on).
    #[arg(long, default_value = "target/vkao-eval-cache")]
    pub cache: PathBuf,
    /// Trace every reference anew and cache nothing.
    #[arg(long)]
    pub no_cache: bool,
    /// Also write the results as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Run the suite once per local method and print them side by side (e.g. paper,gtao).
    #[arg(long, value_delimiter = ',', conflicts_with = "local")]
    pub methods: Option<Vec<LocalMethod>>,
    /// Enable Vulkan validation (with synchronization validation).
    #[arg(long)]
    pub validation: bool,
}

#[derive(Args)]
pub struct ReferenceArgs {
    /// As for `render`.
    #[arg(long, default_value = "default")]
    pub scene: String,
    #[command(flatten)]
    pub camera: CameraOptions,
    /// Put the scene on a ground plane, as `render --ground` does (along `--up`).
    #[arg(long)]
    pub ground: bool,
    /// Hemisphere rays per pixel (cosine-weighted, stratified).
    #[arg(long, default_value_t = 256)]
    pub rays: u32,
    /// Cap ray length (world units); default: uncapped.
    #[arg(long)]
    pub r_far: Option<f32>,
    /// Seed of the per-pixel ray streams.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Normal the hemisphere is built around.
    #[arg(long, default_value = "interpolated")]
    pub normals: crate::reference::NormalMode,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct CompareArgs {
    /// First image (single-channel EXR, e.g. out/ao_local.exr).
    pub a: PathBuf,
    /// Second image, usually the reference (e.g. ref/ao.exr).
    pub b: PathBuf,
    /// Mask PNG of A (255 = surface); pixels outside it are ignored.
    #[arg(long)]
    pub mask: Option<PathBuf>,
    /// Mask PNG of B, intersected with --mask.
    #[arg(long)]
    pub mask_b: Option<PathBuf>,
    /// Drop pixels within N pixels of a mask edge (silhouettes).
    #[arg(long, default_value_t = 0)]
    pub erode: u32,
    /// Write a signed false-colour error image (red: A > B, blue: A < B).
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Print the metrics as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What defines a frame: scene, camera, AO parameters, device.
#[derive(Args)]
pub struct FrameArgs {
    /// `default` (embedded scene), another built-in (`sphere`, `sphere-on-plane`), or a path to an .obj or .pdb file.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Put the scene on a ground plane touching its lowest point (along `--up`, default +y).
    #[arg(long)]
    pub ground: bool,
    #[command(flatten)]
    pub camera: CameraOptions,
    #[command(flatten)]
    pub ao: AoOptions,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Enable Vulkan validation (with synchronization validation). On by default in debug builds.
    #[arg(long, conflicts_with = "no_validation")]
    pub validation: bool,
    /// Disable validation in debug builds.
    #[arg(long)]
    pub no_validation: bool,
}

#[derive(Args)]
pub struct CameraOptions {
    /// Camera position, world units: x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point looked at: x,y,z (default: the scene's centre)
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up direction: x,y,z (default 0,1,0); also the way the automatic framing looks down and
    /// the way `--ground` faces (0,0,1 for a z-up CAD part)
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<Vec3>,
    /// Vertical field of view in degrees (default 45).
    #[arg(long)]
    pub fov_y: Option<f32>,
    /// Image size WxH (default 1024x768).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Camera from a JSON file: {width, height, view[16], proj[16]}; a frame.json works.
    #[arg(long)]
    pub camera_json: Option<PathBuf>,
}

/// AO parameters; unset ones take scene-derived defaults (recorded in frame.json).
#[derive(Args)]
pub struct AoOptions {
    /// Far fall-off distance of the image-space pass, world units (default: 4% of the scene diagonal).
    #[arg(long)]
    pub r_far: Option<f32>,
    /// Most samples per pixel in the image-space pass (1..=256; default 36, as in the paper).
    #[arg(long)]
    pub max_samples: Option<u32>,
    /// Seed of the jittered sampling pattern, and of the gtao term's per-pixel rotations and jitter (default 1).
    #[arg(long)]
    pub pattern_seed: Option<u64>,
    /// Push-back of each sample sphere along -n, in sphere radii (default 0: on the surface; 1: the paper's tangent placement).
    #[arg(long)]
    pub pushback: Option<f32>,
    /// Scale of each sample sphere's radius (default 1: matches the area the sample stands for).
    #[arg(long)]
    pub sphere_scale: Option<f32>,
    /// ND layers the image-space pass takes occluders from.
    #[arg(long, value_enum)]
    pub layers: Option<OccluderLayers>,
    /// How each pixel uses the sampling pattern: fixed (the paper: one pattern for every pixel),
    /// rotated (per-pixel noise) or interleaved (4×4 ordered rotations).
    #[arg(long, value_enum)]
    pub pattern: Option<PatternMode>,
    /// Sample spheres sized by area alone (area) or bounded to a disc's occlusion (disc).
    #[arg(long, value_enum)]
    pub sample_spheres: Option<SampleSpheres>,
    /// Method of the local term: paper (the image-space pass, §4) or gtao (horizon-based).
    #[arg(long, value_enum)]
    pub local: Option<LocalMethod>,
    /// GTAO: surfaces are as thick as the ND-buffer's two layers say (layers), infinitely (none),
    /// or as the layers say only where narrow on screen, a pole or a slat (narrow) (default:
    /// layers beside a distant term on occluders, narrow for the local term alone).
    #[arg(long, value_enum)]
    pub gtao_thickness: Option<GtaoThickness>,
    /// GTAO: search between a tap within r_far and the next beyond it for where the surface
    /// crosses r_far (walls seen edge-on): on or off (default on).
    #[arg(long, value_parser = parse_on_off)]
    pub gtao_crossing: Option<bool>,
    /// GTAO: taps also see the next solid behind the first along their ray (an atom hidden
    /// behind another), from two more ND layers by depth peeling (nd_peel pass): on or off
    /// (default on).
    #[arg(long, value_parser = parse_on_off)]
    pub gtao_peel: Option<bool>,
    /// GTAO: where a pixel's r_far disc is too small for the denoise to filter at its full
    /// width (under 24 px), the pixel takes more slices, up to this many times the tap budget's
    /// (1..=8; default 4; 1: every pixel takes the budget's; no effect with --denoise off).
    #[arg(long)]
    pub gtao_slice_boost: Option<u32>,
    /// Far samples of the local term read the ND-buffer pyramid (nd_mips pass): on or off.
    #[arg(long, value_parser = parse_on_off)]
    pub nd_mips: Option<bool>,
    /// Edge-aware denoising of the local term: on or off.
    #[arg(long, value_parser = parse_on_off)]
    pub denoise: Option<bool>,
    /// Distant pass: billboards (the paper's scatter), the gather baseline, or off.
    #[arg(long, value_enum)]
    pub distant: Option<DistantMode>,
    /// A distant sphere is ignored where it occludes less than this: d_far = r/sqrt(epsilon) (default 1/255).
    #[arg(long)]
    pub epsilon: Option<f32>,
    /// Distant spheres per mesh object, fitted by Lloyd clustering (default 8; fewer for tiny meshes).
    #[arg(long)]
    pub spheres: Option<usize>,
    /// Distant spheres from a file of `x y z r` lines instead.
    #[arg(long)]
    pub spheres_file: Option<PathBuf>,
    /// Which mesh objects get surfels of their surface among the distant occluders, one per
    /// r_far cell (default all; flat: objects without volume only; off: spheres only).
    #[arg(long, value_enum)]
    pub surfels: Option<SurfelObjects>,
    /// Subdivisions of the icosahedron each atom of a molecule is drawn with (0..=3; default 2:
    /// 320 triangles, facets within 1% of the radius; each step 4× the triangles and memory).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=crate::scene::MAX_ATOM_SUBDIVISIONS as i64))]
    pub atom_subdivisions: Option<u32>,
    /// How the local and distant terms are merged into ao.exr (default max; the paper adds).
    #[arg(long, value_enum)]
    pub combine: Option<CombineMode>,
    /// How the distant pass merges occluders: bitmask (default: their union), multiply (independent
    /// occluders) or add (the paper).
    #[arg(long, value_enum)]
    pub distant_accumulation: Option<DistantAccumulation>,
    /// Leave distant spheres whose surface is nearer than this to the image-space pass (world units;
    /// default 0, none, under the union of occluders; r_far for add and multiply; 0 keeps all).
    #[arg(long)]
    pub distant_near: Option<f32>,
    /// Width of the near split's hand-over below --distant-near (world units; default: a
    /// fraction of it; 0: the hard split).
    #[arg(long)]
    pub distant_near_band: Option<f32>,
    /// Each distant sphere's occlusion falls to zero at d_far (paper §8): on or off.
    #[arg(long, value_parser = parse_on_off)]
    pub falloff: Option<bool>,
    /// Distant pass resolution: full, half or quarter (one receiver per 2×2 / 4×4 block,
    /// then an edge-aware upsample; default quarter for meshes, full for molecules and
    /// `--combine union`).
    #[arg(long, value_enum)]
    pub distant_resolution: Option<DistantResolution>,
    /// Frame rendered around the picture on every side, as a fraction of the image height, so
    /// occluders just outside it still occlude (0..=1; 0: none).
    #[arg(long)]
    pub guard_band: Option<f32>,
    /// A distant sphere's weight rises from 0 at its surface to 1 this many radii off it, so
    /// spheres fitted inside a solid leave no hard circles on its faces (0..=8; default 2 for
    /// fitted or file spheres, 0 for atoms; 0: full weight up to the surface).
    #[arg(long)]
    pub sphere_skin: Option<f32>,
    /// AO terms to compute, comma-separated: local, distant (default both); the combine always runs.
    #[arg(long, value_delimiter = ',')]
    pub passes: Option<Vec<AoTerm>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AoTerm {
    /// The image-space pass.
    Local,
    /// The distant-occluder pass.
    Distant,
}

impl AoOptions {
    /// The options as given; `AoParams::resolve` fills in the rest (in the library).
    pub fn overrides(&self) -> AoOverrides {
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
            gtao_crossing: self.gtao_crossing,
            gtao_peel: self.gtao_peel,
            gtao_slice_boost: self.gtao_slice_boost,
            epsilon: self.epsilon,
            distant: self.distant,
            combine: self.combine,
            distant_accumulation: self.distant_accumulation,
            distant_near: self.distant_near,
            distant_near_band: self.distant_near_band,
            falloff: self.falloff,
            distant_resolution: self.distant_resolution,
            guard_band: self.guard_band,
            sphere_skin: self.sphere_skin,
            terms: self.passes.as_ref().map(|terms| AoTerms {
                local: terms.contains(&AoTerm::Local),
                distant: terms.contains(&AoTerm::Distant),
            }),
        }
    }

    /// `ground`: the up direction of the ground plane (`--ground` with `--up`), if any.
    pub fn occluder_args(&self, ground: Option<Vec3>) -> OccluderArgs {
        OccluderArgs {
            ground,
            spheres_per_object: self.spheres,
            spheres_file: self.spheres_file.clone(),
            // Surfels are as far apart as the local term reaches.
            surfel_spacing: self.r_far,
            surfels: self.surfels.unwrap_or_default(),
            atom_subdivisions: self.atom_subdivisions,
        }
    }
}

pub fn parse_vec3(text: &str) -> Result<Vec3, String> {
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

pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(|| format!("expected WxH, got {text:?}"))?;
    let parse = |s: &str| s.trim().parse::<u32>().map_err(|_| format!("{s:?} is not a positive integer"));
    Ok((parse(w)?, parse(h)?))
}

/// A frame's inputs, resolved from the command line.
pub struct Resolved {
    pub scene: crate::scene::Scene,
    pub occluders: Occluders,
    pub camera: crate::scene::camera::Camera,
    pub overrides: AoOverrides,
    pub params: AoParams,
    pub device: DeviceOptions,
}

impl CameraOptions {
    /// The ground plane's up direction when `ground` is asked for: `--up`, default +y.
    pub fn ground_up(&self, ground: bool) -> Option<Vec3> {
        ground.then(|| self.up.unwrap_or(Vec3::Y))
    }

    pub fn to_camera_args(&self) -> CameraArgs {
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
    /// The ground plane's up direction: `--up` (default +y) under `--ground`, else none.
    pub fn ground_up(&self) -> Option<Vec3> {
        self.camera.ground_up(self.ground)
    }

    pub fn resolve(self) -> crate::Result<Resolved> {
        let (scene, occluders) =
            load_scene_with_occluders(&self.scene, &self.ao.occluder_args(self.ground_up()))?;
        let camera = app::resolve_camera(&self.camera.to_camera_args(), &scene)?;
        let overrides = self.ao.overrides();
        let params = AoParams::resolve(&overrides, &scene, &occluders)?;
        let validation = (DeviceOptions::default().validation || self.validation) && !self.no_validation;
        Ok(Resolved {
            scene,
            occluders,
            camera,
            overrides,
            params,
            device: DeviceOptions { validation, device: self.gpu.device, ..DeviceOptions::default() },
        })
    }
}
