//! `vkao` command line: parses arguments, calls the library, prints. No rendering logic here;
//! the grammar of the command line is `vkao::cli`.

use clap::Parser;
use std::process::ExitCode;

use vkao::app::{self, BenchJob, RenderJob};
use vkao::bench::sweep::Sweep;
use vkao::bench::BenchSettings;
use vkao::cli::{Cli, Command, Resolved};
use vkao::gpu::{list_devices, DeviceOptions};
use vkao::output::tables::{bench_csv, bench_table, timing_table};
use vkao::params::AoOverrides;
use vkao::scene::{load_scene_with_occluders, OccluderArgs};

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
        Command::View(args) => {
            let animation = match &args.animate {
                Some(name) => Some(app::view::ViewAnimation {
                    name: name.clone(),
                    deformation: vkao::scene::Deformation::from_name(name)?,
                    time: args.time,
                }),
                None => None,
            };
            if !args.time.is_finite() {
                return Err(vkao::Error::invalid("--time", "must be finite"));
            }
            if args.frames == Some(0) {
                return Err(vkao::Error::invalid("--frames", "0: must be at least 1"));
            }
            let view = vkao::passes::ViewBuffer::from_name(&args.show).ok_or_else(|| {
                let names: Vec<_> = vkao::passes::ViewBuffer::ALL.iter().map(|v| v.name()).collect();
                vkao::Error::invalid("--show", format!("{:?}: one of {}", args.show, names.join(", ")))
            })?;
            let mut script: Vec<_> =
                args.script.iter().map(|s| app::view::parse_step(s)).collect::<vkao::Result<_>>()?;
            script.sort_by_key(|step| step.after_frames);
            let Resolved { scene, occluders, camera, overrides, params, device } = args.frame.resolve()?;
            let job = app::view::ViewJob {
                scene,
                occluders,
                camera,
                overrides,
                params,
                device,
                animation,
                present_mode: args.present_mode,
                frames: args.frames,
                screenshot: args.screenshot,
                show_panel: !args.no_ui,
                view,
                script,
                out_dir: args.out,
            };
            let report = app::view::view(&job)?;
            for (pass, ms) in &report.pass_medians {
                println!("{:<17} {:>10.3} ms  (median of the last frames)", pass.name(), ms);
            }
            println!(
                "view: {} frames presented on {} ({}); swapchain created {}x, renderer resized {}x",
                report.frames_presented,
                report.device_name,
                report.present_mode,
                report.swapchain_recreations,
                report.renderer_resizes
            );
            if let Some((first, last)) = report.animation_times {
                println!("animation: t = {first:.3} s to {last:.3} s");
            }
            for path in &report.screenshots {
                println!("screenshot: {}", path.display());
            }
            if !report.saved.is_empty() {
                println!("saved {} files", report.saved.len());
            }
            println!(
                "validation: {} errors, {} warnings",
                report.validation_errors, report.validation_warnings
            );
            Ok(())
        }
        Command::Reference(args) => {
            let occluder_args =
                OccluderArgs { ground: args.camera.ground_up(args.ground), ..Default::default() };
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
                surfels: args.ao.surfels.unwrap_or_default(),
                atom_subdivisions: args.ao.atom_subdivisions,
                cache: (!args.no_cache).then(|| args.cache.clone()),
                device: DeviceOptions {
                    validation: DeviceOptions::default().validation || args.validation,
                    device: args.gpu.device,
                    ..DeviceOptions::default()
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
            let occluder_args = args.frame.ao.occluder_args(args.frame.ground_up());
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
                settings: BenchSettings {
                    warmup: args.warmup,
                    frames: args.frames,
                    interleave: args.interleave,
                },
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
