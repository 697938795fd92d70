//! `cargo bench`: the fixed per-pass suite. Renders each scene for 10 warm-up and 50 timed
//! frames (2 and 5 above a million triangles) at 1024×768 with the default parameters and prints the `vkao bench` table; the JSON
//! of all runs goes to `target/vkao-bench.json`. Scenes: the embedded default scene, the
//! bundled low-resolution bunny, and the full Stanford bunny and the 52K-atom `rho.pdb` when a
//! checkout of the development models sits beside the project (`../shared/models/`).

use std::path::Path;

use vkao::app::{self, BenchJob, CameraArgs};
use vkao::bench::report::BenchJson;
use vkao::bench::BenchSettings;
use vkao::gpu::DeviceOptions;
use vkao::output::tables::bench_table;
use vkao::params::AoOverrides;
use vkao::scene::{load_scene_with_occluders, OccluderArgs};

fn main() -> anyhow::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scenes = vec!["default".to_string(), root.join("assets/bunny_lowres.obj").display().to_string()];
    for name in ["bunny.obj", "rho.pdb"] {
        let path = root.join("../shared/models").join(name);
        if path.exists() {
            scenes.push(path.display().to_string());
        }
    }
    let mut all: Option<BenchJson> = None;
    for spec in scenes {
        let occluder_args = OccluderArgs::default();
        let (scene, occluders) = load_scene_with_occluders(&spec, &occluder_args)?;
        let triangles = scene.triangle_count();
        let camera =
            app::resolve_camera(&CameraArgs { size: Some((1024, 768)), ..Default::default() }, &scene)?;
        let job = BenchJob {
            scene_spec: spec.clone(),
            occluder_args,
            sweeps: Vec::new(),
            overrides: AoOverrides::default(),
            scene,
            occluders,
            camera,
            device: DeviceOptions { validation: false, ..DeviceOptions::default() },
            // Million-triangle scenes take seconds per frame on a software rasteriser.
            settings: if triangles > 1_000_000 {
                BenchSettings { warmup: 2, frames: 5, interleave: false }
            } else {
                BenchSettings { warmup: 10, frames: 50, interleave: false }
            },
            show_progress: false,
        };
        let report = app::bench(&job)?;
        print!("{}", bench_table(&report));
        match &mut all {
            Some(all) => all.runs.extend(report.runs),
            None => all = Some(report),
        }
    }
    let path = root.join("target/vkao-bench.json");
    std::fs::write(&path, serde_json::to_string_pretty(&all)? + "\n")?;
    println!("wrote {}", path.display());
    Ok(())
}
