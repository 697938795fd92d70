//! `vkao` command line: parses arguments, calls the library, prints. No rendering logic here.

use clap::{Args, Parser, Subcommand};
use glam::Vec3;
use std::path::PathBuf;
use std::process::ExitCode;

use vkao::app::{self, CameraArgs, RenderJob};
use vkao::gpu::{list_devices, DeviceOptions};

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
    /// `default` (embedded scene), another built-in (`sphere`, `sphere-on-plane`) or a path to an .obj file.
    #[arg(long, default_value = "default")]
    scene: String,
    #[command(flatten)]
    camera: CameraOptions,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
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

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(|| format!("expected WxH, got {text:?}"))?;
    let parse = |s: &str| s.trim().parse::<u32>().map_err(|_| format!("{s:?} is not a positive integer"));
    Ok((parse(w)?, parse(h)?))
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
            let scene = app::load_scene(&args.scene)?;
            let camera_args = CameraArgs {
                eye: args.camera.eye,
                target: args.camera.target,
                up: args.camera.up,
                fov_y_deg: args.camera.fov_y,
                size: args.camera.size,
                camera_json: args.camera.camera_json,
            };
            let camera = app::resolve_camera(&camera_args, &scene)?;
            let validation = (DeviceOptions::default().validation || args.validation) && !args.no_validation;
            let job = RenderJob {
                scene,
                camera,
                out_dir: args.out,
                device: DeviceOptions { validation, device: args.gpu.device },
            };
            let report = app::render(&job)?;
            print!("{}", app::timing_table(&report.device_name, &report.passes));
            println!(
                "scene: {} ({} triangles), {}x{}, coverage {:.1}%",
                report.frame.scene.source,
                report.frame.scene.triangles,
                report.frame.width,
                report.frame.height,
                report.frame.coverage * 100.0
            );
            println!("wrote {} files to {}", report.written.len(), job.out_dir.display());
            if report.validation_errors > 0 {
                return Err(vkao::Error::invalid(
                    "frame",
                    format!("{} Vulkan validation error(s) reported (see above)", report.validation_errors),
                ));
            }
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("vkao: error: {error}");
            ExitCode::FAILURE
        }
    }
}
