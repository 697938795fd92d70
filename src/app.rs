//! The commands behind the CLI, as library functions (tests drive them directly).

use glam::Vec3;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::gpu::{Device, DeviceOptions, PassTiming};
use crate::output::frame_json::FrameJson;
use crate::output::images::write_png16;
use crate::output::images::{write_exr, write_png8_grey, write_png8_rgb};
use crate::output::write_atomically;
use crate::params::AoParams;
use crate::passes::NdLayer;
use crate::renderer::{NdLayerImage, Renderer};
use crate::scene::camera::Camera;
use crate::scene::{builtin_scene, builtin_scene_names, load_obj, Scene, Sphere};

/// Loads `--scene`: a built-in name (`default`, ...) or a path to an `.obj` file.
pub fn load_scene(spec: &str) -> Result<Scene> {
    if let Some(scene) = builtin_scene(spec) {
        return Ok(scene);
    }
    let path = Path::new(spec);
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("obj") => Ok(load_obj(path)?),
        _ => Err(Error::invalid(
            "--scene",
            format!(
                "{spec:?} is neither a built-in scene ({}) nor an .obj or .pdb file",
                builtin_scene_names().join(", ")
            ),
        )),
    }
}

/// Where the distant pass's spheres come from.
#[derive(Debug, Clone, Default)]
pub struct OccluderArgs {
    /// Put the scene on a ground plane (`--ground`).
    pub ground: bool,
    /// Spheres per mesh object (Lloyd clustering); default: derived from each object.
    pub spheres_per_object: Option<usize>,
    /// A file of `x y z r` lines instead.
    pub spheres_file: Option<PathBuf>,
}

/// The distant occluders of a scene and how they were obtained (recorded in frame.json).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Occluders {
    #[serde(skip)]
    pub spheres: Vec<Sphere>,
    pub count: usize,
    /// "atoms", "lloyd" or "file".
    pub source: String,
    pub build_seconds: f64,
    /// Per mesh object: name, spheres, volume coverage of the sphere set (lloyd only).
    pub objects: Vec<OccluderObject>,
    pub radius_min: f32,
    pub radius_max: f32,
    /// How the spheres follow a deforming model (`--animate`).
    #[serde(skip)]
    pub motions: Vec<crate::animate::SphereMotion>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OccluderObject {
    pub name: String,
    pub spheres: usize,
    pub volume_coverage: f32,
    /// Why the object has no spheres, when it has none (e.g. a flat ground plane has no volume).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
}

impl Occluders {
    fn from_spheres(
        spheres: Vec<Sphere>,
        source: &str,
        build_seconds: f64,
        objects: Vec<OccluderObject>,
    ) -> Self {
        let radius_min = spheres.iter().map(|s| s.radius).fold(f32::INFINITY, f32::min);
        let radius_max = spheres.iter().map(|s| s.radius).fold(0.0, f32::max);
        Occluders {
            count: spheres.len(),
            spheres,
            source: source.into(),
            build_seconds,
            objects,
            radius_min: if radius_min.is_finite() { radius_min } else { 0.0 },
            radius_max,
            motions: Vec::new(),
        }
    }
}

/// Adds a ground plane under `scene` (touching its lowest point), three times as wide as the
/// scene, so that any model can be shown standing on the ground (contact occlusion).
pub fn add_ground(scene: &mut Scene) {
    let bounds = scene.bounds();
    let extent = (bounds.max - bounds.min).max_element().max(1e-3);
    let centre = glam::Vec3::new(bounds.center().x, bounds.min.y, bounds.center().z);
    scene.objects.push(crate::scene::ground_plane(
        "ground",
        centre,
        1.5 * extent,
        32,
        glam::Vec3::splat(0.8),
    ));
}

/// Name of the object that draws a molecule's atoms.
const ATOMS_OBJECT: &str = "atoms";

/// Lloyd fitting grows with spheres × voxels; beyond this a fit takes minutes.
pub const MAX_SPHERES_PER_OBJECT: usize = 2048;

/// Loads `--scene` with its distant occluders: a PDB molecule is rendered as one icosphere per
/// atom and occludes with its exact atom spheres; a mesh gets a sphere set per object (or the
/// spheres of `--spheres-file`).
pub fn load_scene_with_occluders(spec: &str, args: &OccluderArgs) -> Result<(Scene, Occluders)> {
    let is_pdb =
        Path::new(spec).extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("pdb"));
    if is_pdb {
        if args.spheres_per_object.is_some() {
            return Err(Error::invalid("--spheres", "applies to meshes; a molecule's atoms are its spheres"));
        }
        let molecule = crate::scene::load_pdb(Path::new(spec))?;
        let mesh =
            crate::scene::spheres_mesh(ATOMS_OBJECT, &molecule.spheres, glam::Vec3::new(0.85, 0.8, 0.7));
        let mut scene = Scene { source: molecule.source.clone(), objects: vec![mesh] };
        if args.ground {
            add_ground(&mut scene);
        }
        let occluders = match &args.spheres_file {
            Some(path) => {
                Occluders::from_spheres(crate::scene::load_spheres_file(path)?, "file", 0.0, Vec::new())
            }
            None => {
                let mut occluders =
                    Occluders::from_spheres(molecule.spheres.clone(), "atoms", 0.0, Vec::new());
                occluders.motions =
                    vec![crate::animate::SphereMotion::Field { object: 0, rest: molecule.spheres }];
                occluders
            }
        };
        return Ok((scene, occluders));
    }
    let mut scene = load_scene(spec)?;
    if args.ground {
        add_ground(&mut scene);
    }
    if let Some(path) = &args.spheres_file {
        return Ok((
            scene,
            Occluders::from_spheres(crate::scene::load_spheres_file(path)?, "file", 0.0, Vec::new()),
        ));
    }
    if args.spheres_per_object == Some(0)
        || args.spheres_per_object.is_some_and(|k| k > MAX_SPHERES_PER_OBJECT)
    {
        return Err(Error::invalid(
            "--spheres",
            format!("must be 1..={MAX_SPHERES_PER_OBJECT} spheres per object"),
        ));
    }
    let start = std::time::Instant::now();
    let options = crate::scene::SphereSetOptions::default();
    let mut spheres = Vec::new();
    let mut objects = Vec::new();
    let mut motions = Vec::new();
    for (object, mesh) in scene.objects.iter().enumerate() {
        let k = args.spheres_per_object.unwrap_or_else(|| crate::scene::default_sphere_count(mesh));
        match crate::scene::build_sphere_set(mesh, k, &options) {
            Ok(set) => {
                objects.push(OccluderObject {
                    name: mesh.name.clone(),
                    spheres: set.spheres.len(),
                    volume_coverage: set.quality.volume_coverage,
                    skipped: None,
                });
                spheres.extend_from_slice(&set.spheres);
                motions.push(crate::animate::SphereMotion::Bound {
                    object,
                    rest: set.spheres,
                    binding: set.binding,
                });
            }
            // Objects without volume (a ground plane) cannot be approximated by spheres; the
            // image-space pass still sees them as occluders.
            Err(e) => objects.push(OccluderObject {
                name: mesh.name.clone(),
                spheres: 0,
                volume_coverage: 0.0,
                skipped: Some(e.to_string()),
            }),
        }
    }
    let mut occluders = Occluders::from_spheres(spheres, "lloyd", start.elapsed().as_secs_f64(), objects);
    occluders.motions = motions;
    Ok((scene, occluders))
}

/// Camera options as given on the command line; anything missing is derived from the scene.
#[derive(Debug, Clone, Default)]
pub struct CameraArgs {
    pub eye: Option<Vec3>,
    pub target: Option<Vec3>,
    pub up: Option<Vec3>,
    pub fov_y_deg: Option<f32>,
    pub size: Option<(u32, u32)>,
    pub camera_json: Option<PathBuf>,
}

pub const DEFAULT_SIZE: (u32, u32) = (1024, 768);
pub const DEFAULT_FOV_Y_DEG: f32 = 45.0;

pub fn resolve_camera(args: &CameraArgs, scene: &Scene) -> Result<Camera> {
    let bounds = scene.bounds();
    let extent = bounds.max - bounds.min;
    if !extent.is_finite() || extent.max_element() <= 0.0 || bounds.diagonal() >= f32::MAX / 4.0 {
        return Err(Error::invalid(
            "--scene",
            format!(
                "{}: the scene has zero or non-finite extent ({:?} to {:?})",
                scene.source, bounds.min, bounds.max
            ),
        ));
    }
    if let Some(path) = &args.camera_json {
        if args.eye.is_some() || args.target.is_some() || args.up.is_some() || args.fov_y_deg.is_some() {
            return Err(Error::invalid(
                "--camera-json",
                "cannot be combined with --eye/--target/--up/--fov-y",
            ));
        }
        let camera = Camera::from_json_file(path)?;
        if let Some(size) = args.size {
            if size != (camera.width, camera.height) {
                return Err(Error::invalid("--size", "differs from the size in --camera-json"));
            }
        }
        return Ok(camera);
    }
    let (width, height) = args.size.unwrap_or(DEFAULT_SIZE);
    let fov = args.fov_y_deg.unwrap_or(DEFAULT_FOV_Y_DEG);
    let bounds = scene.bounds();
    if args.eye.is_none() && args.target.is_none() && args.up.is_none() {
        return Camera::framing(&bounds, width, height, fov);
    }
    let target = args.target.unwrap_or_else(|| bounds.center());
    let eye = match args.eye {
        Some(eye) => eye,
        None => Camera::framing(&bounds, width, height, fov)?.eye,
    };
    let (near, far) = Camera::planes_for(&bounds, eye);
    Camera::look_at(eye, target, args.up.unwrap_or(Vec3::Y), fov, near, far, width, height)
}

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
    renderer.set_spheres(&job.occluders.spheres)?;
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
            renderer.set_spheres(frame.spheres)?;
        }
        stats = Some(renderer.render(&job.camera)?);
        if frames > 1 {
            std::fs::create_dir_all(&job.out_dir)
                .map_err(|source| Error::Io { path: job.out_dir.clone(), source })?;
            let final_rgb: Vec<u8> =
                renderer.read_final()?.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
            let path = out(&format!("final_{index:04}.png"));
            write_png8_rgb(&path, w, h, final_rgb)?;
            written.push(path);
            let path = out(&format!("ao_{index:04}.png"));
            write_png16(&path, &renderer.read_ao_combined()?, 0.0, 1.0)?;
            written.push(path);
        }
    }
    let stats = stats.expect("at least one frame");
    let ao_local = renderer.read_ao_local()?;
    let ao_distant = renderer.read_ao_distant()?;
    let ao_combined = renderer.read_ao_combined()?;
    let final_color = renderer.read_final()?;
    let [front, back] = renderer.read_nd_layers()?;
    let albedo = renderer.read_albedo()?;
    // A frame the validation layers objected to is not written out (nothing is published).
    check_validation(&device)?;

    let mut frame = FrameJson::new(&job.camera, &job.scene, &device.info, stats.passes.clone());
    frame.coverage = front.coverage();
    frame.params = params_json(&job.params);
    if let Some(animation) = &job.animation {
        let median = |v: &[f64]| crate::bench::stats::Summary::of(v).map_or(0.0, |s| s.median);
        frame.params.insert(
            "animation".into(),
            serde_json::json!({
                "deformation": animation.name, "time": animation.time, "frames": animation.frames,
                "fps": animation.fps, "last_time": animation.time + (animation.frames - 1) as f32 / animation.fps,
                "deform_cpu_median_ms": median(&deform_ms), "sphere_update_cpu_median_ms": median(&spheres_ms),
            }),
        );
    }
    frame.scene.spheres = job.occluders.count;
    frame.occluders = Some(job.occluders.clone());
    frame.target_memory_bytes = renderer.target_memory_bytes();

    std::fs::create_dir_all(&job.out_dir)
        .map_err(|source| Error::Io { path: job.out_dir.clone(), source })?;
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
    write_exr(&record(out("ao_distant.exr")), &ao_distant)?;
    write_png16(&record(out("ao_distant.png")), &ao_distant, 0.0, 1.0)?;
    write_exr(&record(out("ao.exr")), &ao_combined)?;
    write_png16(&record(out("ao.png")), &ao_combined, 0.0, 1.0)?;
    let final_rgb: Vec<u8> = final_color.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    write_png8_rgb(&record(out("final.png")), w, h, final_rgb)?;
    let albedo_rgb: Vec<u8> = albedo.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    write_png8_rgb(&record(out("albedo.png")), w, h, albedo_rgb)?;
    if job.spheres_obj {
        let path = record(out("spheres.obj"));
        let spheres = renderer.spheres().to_vec();
        write_atomically(&path, |tmp| Ok(crate::scene::write_spheres_obj(&spheres, tmp)?))?;
    }
    frame.write(&record(out("frame.json")))?;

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

/// Fails when the validation layers (if on) reported any error so far.
fn check_validation(device: &Device) -> Result<()> {
    match device.validation() {
        Some(v) if v.errors() > 0 => Err(Error::invalid(
            "frame",
            format!(
                "{} Vulkan validation error(s) reported (first: {})",
                v.errors(),
                v.first_error().unwrap_or_default()
            ),
        )),
        _ => Ok(()),
    }
}

/// The `params` object of frame.json: every AO parameter as used, in world units.
pub fn params_json(params: &AoParams) -> serde_json::Map<String, serde_json::Value> {
    let mut map = match serde_json::to_value(params) {
        Ok(serde_json::Value::Object(map)) => map,
        _ => unreachable!("AoParams serialises to an object"),
    };
    map.insert("pattern_size".into(), crate::passes::sampling_pattern::PATTERN_SIZE.into());
    map.insert("d_far_over_r".into(), (1.0 / params.epsilon.sqrt()).into());
    map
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

/// The per-pass timing table printed by `vkao render`.
pub fn timing_table(device_name: &str, passes: &[PassTiming]) -> String {
    let mut table = format!("device: {device_name}\n{:<12} {:>10} {:>14}\n", "pass", "gpu ms", "fragments");
    for pass in passes {
        let fragments = pass.fragment_invocations.map(|n| n.to_string()).unwrap_or_else(|| "n/a".into());
        table += &format!("{:<12} {:>10.3} {:>14}\n", pass.name, pass.gpu_ms, fragments);
    }
    let total: f64 = passes.iter().map(|p| p.gpu_ms).sum();
    table += &format!("{:<12} {:>10.3}\n", "total", total);
    table
}

pub struct BenchJob {
    pub scene: Scene,
    pub occluders: Occluders,
    pub camera: Camera,
    pub params: AoParams,
    pub device: DeviceOptions,
    pub settings: crate::bench::BenchSettings,
    pub show_progress: bool,
    /// How the scene was loaded, so a `spheres` sweep can refit the sphere sets.
    pub scene_spec: String,
    pub occluder_args: OccluderArgs,
    /// One sweep per entry: the parameter and its values; each value is one run.
    pub sweeps: Vec<Sweep>,
}

/// `--sweep KEY=V1,V2,...`: `size` (WxH), `max_samples`, `spheres` (per object) or `distant`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub key: String,
    pub values: Vec<String>,
}

impl std::str::FromStr for Sweep {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Self, String> {
        let (key, values) =
            text.split_once('=').ok_or_else(|| format!("expected KEY=V1,V2,..., got {text:?}"))?;
        let values: Vec<String> =
            values.split(',').map(|v| v.trim().to_string()).filter(|v| !v.is_empty()).collect();
        if !["size", "max_samples", "spheres", "distant"].contains(&key) {
            return Err(format!("unknown sweep {key:?} (size, max_samples, spheres, distant)"));
        }
        if values.is_empty() {
            return Err(format!("sweep {key:?} has no values"));
        }
        Ok(Sweep { key: key.to_string(), values })
    }
}

/// `config` of one bench run (contract: extend, never rename).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchConfigJson {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub max_samples: u32,
    pub r_far: f32,
    pub spheres: usize,
    pub distant: crate::passes::DistantMode,
    pub triangles: usize,
    pub coverage: f64,
    pub warmup: u32,
    pub frames: u32,
    /// The sweep this run belongs to, as `key=value` (absent for a single run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<String>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRunJson {
    pub config: BenchConfigJson,
    pub passes: Vec<crate::bench::PassReport>,
    /// Median of the image-space pass's fetch-only probe at this run's size and sample count.
    pub fetch_probe_ms: Option<f64>,
    pub cpu_frame_ms: crate::bench::stats::Summary,
    pub gpu_total_median_ms: f64,
    /// Device memory of all render targets, bytes.
    pub memory_bytes: u64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ProbesJson {
    /// Device-local buffer copy, 256 MiB, read + written bytes per second.
    pub copy_gb_per_s: f64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchJson {
    pub device: crate::gpu::DeviceInfo,
    pub probes: ProbesJson,
    pub runs: Vec<BenchRunJson>,
}

const COPY_PROBE_BYTES: u64 = 256 << 20;

/// Runs the frame loop of `vkao bench`: the configuration as given, or one run per value of
/// each sweep; the copy probe once per device.
pub fn bench(job: &BenchJob) -> Result<BenchJson> {
    let device = Device::new(&job.device)?;
    let copy_gb_per_s = crate::gpu::probe::copy_gb_per_s(&device, COPY_PROBE_BYTES, 5)?;
    let mut runs = Vec::new();
    if job.sweeps.is_empty() {
        runs.push(bench_run(&device, job, &job.scene, &job.occluders, &job.camera, &job.params, None)?);
    }
    for sweep in &job.sweeps {
        for value in &sweep.values {
            let (mut camera, mut params) = (job.camera.clone(), job.params.clone());
            let mut occluders = None;
            let bad = |message: String| Error::invalid("--sweep", message);
            match sweep.key.as_str() {
                "size" => {
                    let (w, h) = value
                        .split_once(['x', 'X'])
                        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
                        .ok_or_else(|| bad(format!("size {value:?} is not WxH")))?;
                    camera = camera.with_size(w, h)?;
                }
                "max_samples" => {
                    params.max_samples = value.parse().map_err(|_| bad(format!("max_samples {value:?}")))?;
                }
                "distant" => {
                    params.distant =
                        <crate::passes::DistantMode as clap::ValueEnum>::from_str(value, true)
                            .map_err(|_| bad(format!("distant {value:?}: scatter, gather or off")))?;
                }
                "spheres" => {
                    let k: usize = value.parse().map_err(|_| bad(format!("spheres {value:?}")))?;
                    let args = OccluderArgs { spheres_per_object: Some(k), ..job.occluder_args.clone() };
                    occluders = Some(load_scene_with_occluders(&job.scene_spec, &args)?.1);
                }
                _ => return Err(bad(format!("unknown sweep {}", sweep.key))),
            }
            params.validate()?;
            let occluders = occluders.as_ref().unwrap_or(&job.occluders);
            let label = format!("{}={value}", sweep.key);
            runs.push(bench_run(&device, job, &job.scene, occluders, &camera, &params, Some(label))?);
        }
    }
    check_validation(&device)?;
    Ok(BenchJson { device: device.info.clone(), probes: ProbesJson { copy_gb_per_s }, runs })
}

fn bench_run(
    device: &std::sync::Arc<Device>,
    job: &BenchJob,
    scene: &Scene,
    occluders: &Occluders,
    camera: &Camera,
    params: &AoParams,
    sweep: Option<String>,
) -> Result<BenchRunJson> {
    let mut renderer = Renderer::new(device, scene, camera.width, camera.height, params)?;
    renderer.set_fetch_probe(true);
    renderer.set_spheres(&occluders.spheres)?;
    let total = job.settings.warmup + job.settings.frames;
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
    progress.set_message(sweep.clone().unwrap_or_else(|| scene.source.clone()));
    let mut report = crate::bench::run_frames(&mut renderer, camera, job.settings, |done, _| {
        progress.set_position(done as u64)
    })?;
    progress.finish_and_clear();
    let front = renderer.read_nd_layer(NdLayer::Front)?;
    let coverage = front.coverage();
    let shape = crate::bench::bandwidth::FrameShape {
        camera,
        params,
        front_depth: &front.depth,
        vertex_bytes: scene.vertex_count() as u64
            * std::mem::size_of::<crate::renderer::geometry::Vertex>() as u64,
        index_bytes: scene.triangle_count() as u64 * 12,
        spheres: occluders.count as u64,
    };
    for pass in &mut report.passes {
        let traffic = shape.traffic(&pass.name, pass.fragment_invocations);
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
            sweep,
        },
        fetch_probe_ms: report.passes.iter().find(|p| p.name == "fetch_probe").map(|p| p.median_ms),
        passes: report.passes,
        cpu_frame_ms: report.cpu_frame_ms,
        gpu_total_median_ms: report.gpu_total_median_ms,
        memory_bytes: renderer.target_memory_bytes(),
    })
}

/// One CSV row per pass per run (`vkao bench --csv`).
pub fn bench_csv(report: &BenchJson) -> String {
    let mut out = String::from(
        "device,scene,sweep,width,height,max_samples,spheres,distant,coverage,pass,median_ms,p5_ms,p95_ms,min_ms,fragment_invocations,bytes_read,bytes_written,gb_per_s\n",
    );
    for run in &report.runs {
        let c = &run.config;
        for p in &run.passes {
            out += &format!(
                "{:?},{:?},{:?},{},{},{},{},{:?},{:.4},{},{:.4},{:.4},{:.4},{:.4},{},{},{},{:.3}\n",
                report.device.name,
                c.scene,
                c.sweep.clone().unwrap_or_default(),
                c.width,
                c.height,
                c.max_samples,
                c.spheres,
                c.distant,
                c.coverage,
                p.name,
                p.median_ms,
                p.p5_ms,
                p.p95_ms,
                p.min_ms,
                p.fragment_invocations.map(|n| n.to_string()).unwrap_or_default(),
                p.bytes_read,
                p.bytes_written,
                p.gb_per_s
            );
        }
    }
    out
}

/// The table `vkao bench` prints.
pub fn bench_table(report: &BenchJson) -> String {
    let mut out = format!(
        "device: {} ({}); buffer copy {:.1} GB/s\n",
        report.device.name, report.device.driver, report.probes.copy_gb_per_s
    );
    for run in &report.runs {
        let c = &run.config;
        out += &format!(
            "{} {}x{}, {} triangles, coverage {:.1}%, max_samples {}, {} spheres ({:?}), {} frames after {} warm-up\n",
            c.scene,
            c.width,
            c.height,
            c.triangles,
            c.coverage * 100.0,
            c.max_samples,
            c.spheres,
            c.distant,
            c.frames,
            c.warmup
        );
        if let Some(sweep) = &c.sweep {
            out += &format!("sweep {sweep}\n");
        }
        out += &format!(
            "{:<13} {:>10} {:>10} {:>10} {:>10} {:>14} {:>10} {:>9}\n",
            "pass", "median ms", "p5 ms", "p95 ms", "min ms", "fragments", "MB moved", "GB/s"
        );
        for p in &run.passes {
            let fragments = p.fragment_invocations.map(|n| n.to_string()).unwrap_or_else(|| "n/a".into());
            out += &format!(
                "{:<13} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {:>14} {:>10.1} {:>9.2}\n",
                p.name,
                p.median_ms,
                p.p5_ms,
                p.p95_ms,
                p.min_ms,
                fragments,
                (p.bytes_read + p.bytes_written) as f64 / 1e6,
                p.gb_per_s
            );
        }
        let image_space = run.passes.iter().find(|p| p.name == "image_space");
        if let (Some(probe), Some(pass)) = (run.fetch_probe_ms, image_space) {
            out += &format!("image_space / fetch_probe = {:.2}\n", pass.median_ms / probe);
        }
        out += &format!(
            "{:<12} {:>10.3}   (cpu frame median {:.3} ms; targets {} bytes = {:.1} B/px)\n",
            "total",
            run.gpu_total_median_ms,
            run.cpu_frame_ms.median,
            run.memory_bytes,
            run.memory_bytes as f64 / (c.width as f64 * c.height as f64)
        );
    }
    out
}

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
    settings: &crate::reference::ReferenceSettings,
    out_dir: &Path,
) -> Result<ReferenceReport> {
    use crate::reference::{render_reference, write_reference_outputs, ReferenceGeometry};
    // A molecule is traced as its exact atoms, with any other objects (a --ground) as triangles.
    let others = Scene {
        source: scene.source.clone(),
        objects: scene.objects.iter().filter(|o| o.name != ATOMS_OBJECT).cloned().collect(),
    };
    let geometry = match (occluders.source == "atoms", others.objects.is_empty()) {
        (true, true) => ReferenceGeometry::Spheres(&occluders.spheres),
        (true, false) => ReferenceGeometry::Mixed { scene: &others, spheres: &occluders.spheres },
        (false, _) => ReferenceGeometry::Mesh(scene),
    };
    let image = render_reference(&geometry, camera, settings)?;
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
