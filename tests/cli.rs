//! The `vkao` binary end to end: the output contract of `vkao render`, the `--camera-json`
//! round trip, one-line errors for bad input, and that a failed run leaves earlier output alone.
//!
//! Every render passes `--validation` and a small `--size`, so the suite stays fast on a
//! software rasteriser (lavapipe) with two cores.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use vkao::output::images::read_exr;

const VKAO: &str = env!("CARGO_BIN_EXE_vkao");
const MANIFEST_DIR: &str = env!("CARGO_MANIFEST_DIR");
const SIZE: &str = "160x120";

/// Files `vkao render` must write (it may write more, e.g. albedo.png).
const REQUIRED_FILES: &[&str] = &[
    "frame.json",
    "mask.png",
    "nd_front_depth.exr",
    "nd_back_depth.exr",
    "nd_front_normal.png",
    "nd_back_normal.png",
    "ao_local.exr",
    "ao_local.png",
    "ao_distant.exr",
    "ao_distant.png",
    "ao.exr",
    "ao.png",
    "final.png",
];

/// Runs the binary from the crate root (so `assets/...` paths resolve as in a checkout).
fn vkao(args: &[&str]) -> Output {
    Command::new(VKAO)
        .args(args)
        .current_dir(MANIFEST_DIR)
        // Backtraces would turn one error line into many; the contract is tested without them.
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("run the vkao binary")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn describe(output: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}--- stderr\n{}",
        output.status,
        text(&output.stdout),
        text(&output.stderr)
    )
}

fn path_str(path: &Path) -> &str {
    path.to_str().expect("utf-8 temp path")
}

/// `vkao render --validation --size 160x120 --out OUT EXTRA...`
fn render(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["render", "--validation", "--size", SIZE, "--out", path_str(out)];
    args.extend_from_slice(extra);
    vkao(&args)
}

/// Renders and asserts success without validation errors.
fn render_ok(out: &Path, extra: &[&str]) -> Output {
    let output = render(out, extra);
    assert!(output.status.success(), "render {extra:?} failed:\n{}", describe(&output));
    let stderr = text(&output.stderr);
    assert!(!stderr.contains("validation error"), "{}", describe(&output));
    output
}

fn frame_json(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("frame.json")).expect("read frame.json");
    serde_json::from_str(&text).expect("frame.json is JSON")
}

/// Every entry of `dir` (names, with the bytes of files), for before/after comparisons.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read output dir")
        .map(|entry| {
            let entry = entry.expect("dir entry");
            let bytes = std::fs::read(entry.path()).expect("read output file");
            (entry.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect()
}

fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, contents).expect("write test input");
    path
}

const NAN_OBJ: &str = "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

fn garbage_bytes() -> Vec<u8> {
    let mut state = 0x9e37_79b9_u32;
    (0..4096)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state >> 24) as u8
        })
        .collect()
}

/// The CLI's error contract: non-zero exit, nothing on stdout, and stderr exactly one
/// non-empty line `vkao: error: ...` with no panic.
fn assert_one_line_error(output: &Output, what: &str) {
    let stderr = text(&output.stderr);
    let report = describe(output);
    assert!(!output.status.success(), "{what}: expected failure\n{report}");
    assert_eq!(output.status.code(), Some(1), "{what}: library errors exit with 1\n{report}");
    assert!(!stderr.contains("panicked"), "{what}: panic\n{report}");
    assert!(output.stdout.is_empty(), "{what}: stdout not empty\n{report}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{what}: stderr must be one line\n{report}");
    assert!(lines[0].starts_with("vkao: error: "), "{what}\n{report}");
    assert!(lines[0].len() > "vkao: error: ".len(), "{what}: empty message\n{report}");
}

// ---------------------------------------------------------------- 1, 2: output contract

#[test]
fn render_sphere_writes_the_output_contract() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = render_ok(&out, &["--scene", "sphere"]);

    let written = snapshot(&out);
    for name in REQUIRED_FILES {
        let bytes = written.get(*name).unwrap_or_else(|| panic!("{name} missing; have {:?}", written.keys()));
        assert!(!bytes.is_empty(), "{name} is empty");
    }
    assert!(
        written.keys().all(|name| !name.starts_with('.') && !name.ends_with(".partial")),
        "temporary files left behind: {:?}",
        written.keys()
    );

    let stdout = text(&output.stdout);
    for word in ["nd_front", "nd_back", "gtao", "device"] {
        assert!(stdout.contains(word), "stdout lacks {word:?}:\n{stdout}");
    }

    // 2: frame.json.
    let frame = frame_json(&out);
    assert_eq!(frame["width"], 160);
    assert_eq!(frame["height"], 120);
    for matrix in ["view", "proj"] {
        let values = frame[matrix].as_array().unwrap_or_else(|| panic!("{matrix} is not an array"));
        assert_eq!(values.len(), 16, "{matrix}");
        assert!(values.iter().all(|v| v.as_f64().is_some_and(f64::is_finite)), "{matrix}: {values:?}");
    }
    assert_eq!(frame["depth"], "zero_to_one");
    let passes = frame["passes"].as_array().expect("passes is an array");
    let names: Vec<&str> = passes.iter().map(|p| p["name"].as_str().unwrap_or("")).collect();
    assert_eq!(names, common::DEFAULT_FRAME_PASSES);
    for pass in passes {
        let gpu_ms = pass["gpu_ms"].as_f64().unwrap_or(0.0);
        assert!(gpu_ms > 0.0, "pass {}: gpu_ms {gpu_ms}", pass["name"]);
    }
    assert!(!frame["device"]["name"].as_str().unwrap_or("").is_empty(), "{}", frame["device"]);
    assert!(frame["scene"]["triangles"].as_u64().unwrap_or(0) > 0, "{}", frame["scene"]);
    let coverage = frame["coverage"].as_f64().unwrap_or(0.0);
    assert!(coverage > 0.0 && coverage < 1.0, "coverage {coverage}");

    // The params block is the parameters actually used: it reads back as the library's own
    // resolution of the same (empty) options, and its derived values are the documented ones.
    let params: vkao::params::AoParams = serde_json::from_value(frame["params"].clone()).expect("params");
    let (sphere, occluders) = vkao::scene::load_scene_with_occluders("sphere", &Default::default()).unwrap();
    let expected = vkao::params::AoParams::resolve(&Default::default(), &sphere, &occluders).unwrap();
    assert_eq!(params, expected);
    let d_far_over_r = frame["params"]["d_far_over_r"].as_f64().unwrap();
    assert!((d_far_over_r - 15.968_719).abs() < 1e-4, "d_far/r = 1/sqrt(1/255), got {d_far_over_r}");
    assert_eq!(frame["params"]["pattern_size"], 256);
    assert_eq!(
        frame["params"]["denoise_width"],
        serde_json::json!({ "max_taps_per_side": 3, "disc_px_per_tap": 8.0 })
    );
    assert_eq!(frame["params"]["gtao_slice_boost"], 4);
    assert_eq!(
        frame["params"]["gtao_slices"],
        serde_json::json!({ "budget": 3, "most": 12, "full_filter_disc_px": 24.0, "taps_per_side": 6 })
    );

    // The depth EXRs decode and have the frame's size.
    for name in ["nd_front_depth.exr", "nd_back_depth.exr"] {
        let image = read_exr(&out.join(name)).expect(name);
        assert_eq!((image.width, image.height), (160, 120), "{name}");
        assert!(image.pixels.iter().any(|d| *d > 0.0), "{name} is all background");
    }
}

// ---------------------------------------------------------------- 3: camera round trip

/// The same render twice writes the same bytes in every output file but frame.json (which
/// holds the pass timings): a user can compare runs by checksum. The EXR writer used to store
/// its compressed blocks in the order parallel compression finished them.
#[test]
fn the_same_render_twice_writes_the_same_bytes() {
    let (first, second) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    // Large enough for many compressed blocks per EXR file.
    for out in [&first, &second] {
        let output = vkao(&["render", "--validation", "--size", "640x480", "--out", path_str(out.path())]);
        assert!(output.status.success(), "{}", describe(&output));
    }
    let (mut a, mut b) = (snapshot(first.path()), snapshot(second.path()));
    for files in [&mut a, &mut b] {
        assert!(files.remove("frame.json").is_some());
    }
    assert!(a.contains_key("ao.exr") && a.contains_key("final.png"), "{:?}", a.keys());
    for (name, bytes) in &a {
        assert!(b.get(name) == Some(bytes), "{name} differs between two identical renders");
    }
    assert_eq!(a.len(), b.len());
}

#[test]
fn camera_json_round_trip_reproduces_the_frame() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first");
    let second = dir.path().join("second");
    render_ok(&first, &["--scene", "sphere", "--eye", "0,0.5,4", "--target", "0,0,0"]);
    let camera_json = first.join("frame.json");
    render_ok(&second, &["--scene", "sphere", "--camera-json", path_str(&camera_json)]);

    let (a, b) = (frame_json(&first), frame_json(&second));
    assert_eq!(a["view"], b["view"], "view differs");
    assert_eq!(a["proj"], b["proj"], "proj differs");
    assert_eq!((&b["width"], &b["height"]), (&a["width"], &a["height"]));

    let depth_a = read_exr(&first.join("nd_front_depth.exr")).expect("first depth");
    let depth_b = read_exr(&second.join("nd_front_depth.exr")).expect("second depth");
    assert_eq!((depth_a.width, depth_a.height), (depth_b.width, depth_b.height));
    assert!(depth_a.pixels.iter().any(|d| *d > 0.0), "the sphere is in view");
    let differing =
        depth_a.pixels.iter().zip(&depth_b.pixels).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
    assert_eq!(differing, 0, "{differing} depth pixels differ between the two renders");
}

// ---------------------------------------------------------------- 4: one-line errors

#[test]
fn bad_input_is_one_error_line() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let garbage = write(dir.path(), "garbage.obj", garbage_bytes());
    let nan = write(dir.path(), "nan.obj", NAN_OBJ);
    let out_of_range = write(dir.path(), "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n");
    let empty = write(dir.path(), "empty.obj", "");
    let not_json = write(dir.path(), "camera.json", "not json at all");
    let missing_obj = dir.path().join("missing.obj");
    let missing_json = dir.path().join("missing.json");
    let out = dir.path().join("out");
    let out_str = path_str(&out);

    let cases: Vec<(&str, Vec<&str>)> = vec![
        ("missing scene file", vec!["--scene", path_str(&missing_obj)]),
        ("directory as scene", vec!["--scene", path_str(dir.path())]),
        ("garbage obj", vec!["--scene", path_str(&garbage)]),
        ("nan obj", vec!["--scene", path_str(&nan)]),
        ("out-of-range face", vec!["--scene", path_str(&out_of_range)]),
        ("empty obj", vec!["--scene", path_str(&empty)]),
        ("unknown extension", vec!["--scene", "x.stl"]),
        ("size 0x5", vec!["--scene", "sphere", "--size", "0x5"]),
        ("r_far zero", vec!["--scene", "sphere", "--r-far", "0"]),
        ("r_far negative", vec!["--scene", "sphere", "--r-far=-1"]),
        ("max_samples zero", vec!["--scene", "sphere", "--max-samples", "0"]),
        ("max_samples above the pattern", vec!["--scene", "sphere", "--max-samples", "257"]),
        ("epsilon zero", vec!["--scene", "sphere", "--epsilon", "0"]),
        ("guard band above 1", vec!["--scene", "sphere", "--guard-band", "2"]),
        ("guard band nan", vec!["--scene", "sphere", "--guard-band", "nan"]),
        (
            "guard band past the device's size",
            vec!["--scene", "sphere", "--size", "16000x16000", "--guard-band", "1"],
        ),
        ("zero spheres", vec!["--scene", "sphere", "--spheres", "0"]),
        ("too many spheres", vec!["--scene", "sphere", "--spheres", "5000"]),
        ("size 100000x10", vec!["--scene", "sphere", "--size", "100000x10"]),
        ("eye == target", vec!["--scene", "sphere", "--eye", "1,1,1", "--target", "1,1,1"]),
        ("fov 0", vec!["--scene", "sphere", "--fov-y", "0"]),
        ("missing camera json", vec!["--scene", "sphere", "--camera-json", path_str(&missing_json)]),
        ("camera json not json", vec!["--scene", "sphere", "--camera-json", path_str(&not_json)]),
        ("unknown device", vec!["--scene", "sphere", "--device", "no-such-gpu"]),
    ];
    for (what, extra) in &cases {
        // clap refuses a repeated --size, so the default goes in only where the case has none.
        let mut args = vec!["render", "--validation", "--out", out_str];
        if !extra.contains(&"--size") {
            args.extend_from_slice(&["--size", SIZE]);
        }
        args.extend_from_slice(extra);
        assert_one_line_error(&vkao(&args), what);
    }
    assert!(!out.exists(), "a failed render created its output folder");

    // `vkao devices` with an unknown device is the same kind of error.
    assert_one_line_error(&vkao(&["devices", "--device", "no-such-gpu"]), "devices --device");
}

#[test]
fn malformed_arguments_are_usage_errors() {
    // clap's own errors: usage text on stderr and exit code 2; only the exit code is checked.
    for args in [
        &["render", "--validation", "--size", "abc"][..],
        &["render", "--validation", "--size", "-1x5"],
        &["render", "--validation", "--size", "160x120", "--eye", "1,2"],
        &["render", "--validation", "--size", "160x120", "--eye", "nan,0,0"],
        &["render", "--validation", "--no-validation"],
        &["render", "--no-such-flag"],
        &["no-such-command"],
    ] {
        let output = vkao(args);
        assert_eq!(output.status.code(), Some(2), "{args:?}\n{}", describe(&output));
        assert!(!text(&output.stderr).contains("panicked"), "{args:?}\n{}", describe(&output));
    }
}

#[test]
fn hostile_obj_indices_are_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let hostile = write(dir.path(), "hostile.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-5 2/-5 3/-5\n");
    let output = render(&dir.path().join("out"), &["--scene", path_str(&hostile)]);
    assert_one_line_error(&output, "hostile relative indices");
}

// ---------------------------------------------------------------- 5: nothing corrupted

#[test]
fn failed_render_leaves_existing_output_untouched() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    render_ok(&out, &["--scene", "sphere"]);
    let before = snapshot(&out);
    assert!(REQUIRED_FILES.iter().all(|name| before.contains_key(*name)), "{:?}", before.keys());

    let nan = write(dir.path(), "nan.obj", NAN_OBJ);
    let failing: [(&str, Vec<&str>); 3] = [
        ("nan obj", vec!["render", "--validation", "--size", SIZE, "--scene", path_str(&nan)]),
        ("size 0x5", vec!["render", "--validation", "--scene", "sphere", "--size", "0x5"]),
        ("unknown device", vec!["render", "--validation", "--size", SIZE, "--device", "no-such-gpu"]),
    ];
    for (what, mut args) in failing {
        args.extend_from_slice(&["--out", path_str(&out)]);
        let output = vkao(&args);
        assert_one_line_error(&output, what);
        let after = snapshot(&out);
        assert_eq!(
            after.keys().collect::<Vec<_>>(),
            before.keys().collect::<Vec<_>>(),
            "{what}: the set of files changed"
        );
        for (name, bytes) in &before {
            assert!(after[name] == *bytes, "{what}: {name} changed");
        }
    }
}

// ---------------------------------------------------------------- 6: bundled bunny

#[test]
fn spheres_obj_shows_the_distant_sphere_set() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    render_ok(&out, &["--scene", "sphere-on-plane", "--spheres-obj"]);
    let obj = std::fs::read_to_string(out.join("spheres.obj")).unwrap();
    let spheres = frame_json(&out)["occluders"]["count"].as_u64().unwrap() as usize;
    assert!(spheres > 0);
    // One 42-vertex icosphere per sphere.
    assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), 42 * spheres);
}

/// `--spheres-file` with `--animate`: every animated frame has the file's distant occlusion.
#[test]
fn file_spheres_occlude_in_animated_frames() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let spheres = write(dir.path(), "spheres.txt", "0 0.6 0 0.5\n");
    let out = dir.path().join("out");
    let args = ["--scene", "sphere-on-plane", "--spheres-file", path_str(&spheres), "--animate", "twist"];
    render_ok(&out, &[&args[..], &["--frames", "2", "--passes", "distant"]].concat());
    let distant = read_exr(&out.join("ao_distant.exr")).unwrap();
    let darkest = distant.pixels.iter().copied().fold(1.0f32, f32::min);
    assert!(darkest < 0.98, "no distant occlusion in the animated frame (darkest {darkest})");
    assert_eq!(frame_json(&out)["scene"]["spheres"], 1);
}

#[test]
fn distant_near_follows_the_chosen_r_far() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // The product keeps the near split at r_far; the union (default) has none.
    render_ok(&out, &["--scene", "sphere-on-plane", "--r-far", "0.25", "--distant-accumulation", "multiply"]);
    let params = &frame_json(&out)["params"];
    assert_eq!(params["r_far"].as_f64(), Some(0.25));
    assert_eq!(params["distant_near"].as_f64(), Some(0.25));
    render_ok(&out, &["--scene", "sphere-on-plane", "--r-far", "0.25"]);
    let params = &frame_json(&out)["params"];
    assert_eq!(params["distant_near"].as_f64(), Some(0.0));
    assert_eq!(params["distant_resolution"], "quarter", "stand-in occluders: quarter resolution");
}

#[test]
fn a_guard_band_is_recorded_and_the_outputs_stay_the_picture() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    render_ok(&out, &["--scene", "sphere-on-plane", "--guard-band", "0.3"]);
    let frame = frame_json(&out);
    assert_eq!(frame["params"]["guard_band"].as_f64().map(|f| (f * 1e6).round()), Some(0.3e6));
    // 30% of 120 px is 36, rounded up to a multiple of 8.
    assert_eq!(frame["params"]["guard_band_pixels"], 40);
    assert_eq!((frame["width"].as_u64(), frame["height"].as_u64()), (Some(160), Some(120)));
    for name in ["ao.png", "ao_local.png", "final.png", "mask.png"] {
        let size = image::image_dimensions(out.join(name)).unwrap();
        assert_eq!(size, (160, 120), "{name} is the picture, not the frame with its band");
    }
}

#[test]
fn passes_selects_the_ao_terms() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("distant_only");
    render_ok(&out, &["--scene", "sphere-on-plane", "--passes", "distant"]);
    let names: Vec<String> = frame_json(&out)["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "nd_front",
            "nd_back",
            "distant",
            "distant_resolve",
            "distant_upsample",
            "distant_denoise",
            "combine"
        ]
    );
    assert!(read_exr(&out.join("ao_local.exr")).unwrap().pixels.iter().all(|a| *a == 1.0));
    let out = dir.path().join("local_only");
    render_ok(&out, &["--scene", "sphere-on-plane", "--passes", "local"]);
    assert!(read_exr(&out.join("ao_distant.exr")).unwrap().pixels.iter().all(|a| *a == 1.0));
    assert!(read_exr(&out.join("ao_local.exr")).unwrap().pixels.iter().any(|a| *a < 0.9));
}

#[test]
fn render_bundled_bunny() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bunny");
    // Relative to the crate root, as a user in a checkout would type it (vkao() runs there).
    let output = render_ok(&out, &["--scene", "assets/bunny_lowres.obj"]);
    let frame = frame_json(&out);
    let coverage = frame["coverage"].as_f64().unwrap_or(0.0);
    assert!(coverage > 0.0, "coverage {coverage}\n{}", describe(&output));
    assert_eq!(frame["scene"]["triangles"], 3_674);
    assert_eq!(frame["scene"]["source"], "assets/bunny_lowres.obj");
}

// ---------------------------------------------------------------- 7: devices

#[test]
fn devices_marks_exactly_one() {
    if !common::gpu_available() {
        return;
    }
    let output = vkao(&["devices"]);
    assert!(output.status.success(), "{}", describe(&output));
    let stdout = text(&output.stdout);
    let chosen = stdout.lines().filter(|line| line.starts_with('*')).count();
    assert_eq!(chosen, 1, "{stdout}");

    // Selecting the listed index works too and marks the same single device.
    let index = stdout
        .lines()
        .find(|line| line.starts_with('*'))
        .and_then(|line| line[1..].trim().split(':').next())
        .map(str::to_owned)
        .expect("device index");
    let output = vkao(&["devices", "--device", &index]);
    assert!(output.status.success(), "{}", describe(&output));
    assert_eq!(text(&output.stdout).lines().filter(|line| line.starts_with('*')).count(), 1);
}

// ---------------------------------------------------------------- bench

/// A bench that takes seconds: a small scene and frame, one warm-up and three timed frames,
/// under the validation layers.
const SMALL_BENCH: &[&str] = &[
    "bench",
    "--validation",
    "--scene",
    "sphere-on-plane",
    "--size",
    "64x48",
    "--warmup",
    "1",
    "--frames",
    "3",
];

#[test]
fn bench_smoke_run_writes_the_json_and_csv_contract() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    let csv = dir.path().join("bench.csv");
    let output = vkao(
        &[
            SMALL_BENCH,
            &[
                "--sweep",
                "max_samples=4,8",
                "--json",
                json.to_str().unwrap(),
                "--csv",
                csv.to_str().unwrap(),
                "--plot",
                dir.path().to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert!(output.status.success(), "{}", describe(&output));
    assert!(!text(&output.stderr).contains("validation error"), "{}", describe(&output));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(!report["device"]["name"].as_str().unwrap_or("").is_empty());
    assert!(report["probes"]["copy_gb_per_s"].as_f64().unwrap() > 0.0);
    let runs = report["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "one run per sweep value");
    for (run, samples) in runs.iter().zip([4, 8]) {
        let config = &run["config"];
        assert_eq!(config["max_samples"], samples);
        assert_eq!(config["interleaved"], false, "one run after another unless asked");
        for key in ["scene", "width", "height", "spheres", "distant", "triangles", "coverage"] {
            assert!(!config[key].is_null(), "config.{key} missing");
        }
        assert!(run["fetch_probe_ms"].as_f64().unwrap() > 0.0);
        assert!(run["memory_bytes"].as_u64().unwrap() > 64 * 48);
        let names: Vec<&str> =
            run["passes"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
        // A benchmark also times the fetch probe, after the ND layers, before the local pass.
        let mut expected = common::DEFAULT_FRAME_PASSES.to_vec();
        expected.insert(3, "fetch_probe");
        assert_eq!(names, expected);
        for pass in run["passes"].as_array().unwrap() {
            for key in ["median_ms", "p5_ms", "p95_ms", "min_ms", "gb_per_s"] {
                assert!(pass[key].as_f64().unwrap() >= 0.0, "{key}");
            }
            assert!(pass["p5_ms"].as_f64() <= pass["p95_ms"].as_f64());
            assert!(pass["bytes_read"].as_u64().unwrap() + pass["bytes_written"].as_u64().unwrap() > 0);
        }
    }
    // RFC 4180, read back with a CSV reader: same lowercase names and values as the JSON.
    let mut reader = csv::Reader::from_path(&csv).expect("open csv");
    let header: Vec<String> = reader.headers().expect("csv header").iter().map(String::from).collect();
    assert_eq!(
        header[..10],
        [
            "device",
            "scene",
            "sweep",
            "width",
            "height",
            "max_samples",
            "spheres",
            "distant",
            "coverage",
            "pass"
        ]
    );
    let records: Vec<csv::StringRecord> =
        reader.records().collect::<Result<_, _>>().expect("well-formed csv");
    // The frame's passes and the fetch probe, per run.
    let per_run = common::DEFAULT_FRAME_PASSES.len() + 1;
    assert_eq!(records.len(), 2 * per_run, "one row per pass and run");
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (row, record) in records.iter().enumerate() {
        let (run, pass) = (&runs[row / per_run], &runs[row / per_run]["passes"][row % per_run]);
        assert_eq!(&record[column("device")], report["device"]["name"].as_str().unwrap());
        assert_eq!(&record[column("scene")], run["config"]["scene"].as_str().unwrap());
        assert_eq!(&record[column("sweep")], run["config"]["sweep"].as_str().unwrap());
        assert_eq!(&record[column("distant")], run["config"]["distant"].as_str().unwrap());
        assert_eq!(&record[column("pass")], pass["name"].as_str().unwrap());
        let median: f64 = record[column("median_ms")].parse().unwrap();
        assert!((median - pass["median_ms"].as_f64().unwrap()).abs() < 1e-3);
    }
    let svg = std::fs::read_to_string(dir.path().join("sweep_max_samples.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<polyline").count(), per_run, "one line per pass");
    // A bad sweep is one error line.
    let bad = vkao(&["bench", "--scene", "sphere", "--sweep", "colour=red"]);
    assert_one_line_error(&bad, "unknown sweep key");
}

#[test]
fn interleaved_bench_times_every_run_over_its_own_frames() {
    if !common::gpu_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    let output = vkao(
        &[
            SMALL_BENCH,
            &[
                "--sweep",
                "local=gtao,paper",
                "--sweep",
                "size=48x32",
                "--interleave",
                "--json",
                path_str(&json),
            ],
        ]
        .concat(),
    );
    assert!(output.status.success(), "{}", describe(&output));
    assert!(!text(&output.stderr).contains("validation error"), "{}", describe(&output));
    assert_eq!(text(&output.stdout).matches("(frames interleaved with the other runs')").count(), 3);
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let runs = report["runs"].as_array().unwrap();
    let sweeps: Vec<&str> = runs.iter().map(|run| run["config"]["sweep"].as_str().unwrap()).collect();
    assert_eq!(sweeps, ["local=gtao", "local=paper", "size=48x32"]);
    // Each run keeps its own configuration (its size, its local pass) and timed frames.
    let widths: Vec<u64> = runs.iter().map(|run| run["config"]["width"].as_u64().unwrap()).collect();
    assert_eq!(widths, [64, 64, 48]);
    for (run, local) in runs.iter().zip(["gtao", "image_space", "gtao"]) {
        assert_eq!(run["config"]["interleaved"], true);
        assert_eq!(run["config"]["frames"], 3);
        let names: Vec<&str> =
            run["passes"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
        assert!(names.contains(&local), "{names:?}");
        for pass in run["passes"].as_array().unwrap() {
            assert!(pass["median_ms"].as_f64().unwrap() > 0.0, "{pass}");
        }
    }
}

#[test]
fn bad_sweep_value_fails_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    // The scene does not exist either: the error names the sweep, so sweeps were parsed first,
    // before any scene was loaded or device created.
    let missing_scene = dir.path().join("missing.obj");
    let output = vkao(&[
        "bench",
        "--scene",
        path_str(&missing_scene),
        "--sweep",
        "max_samples=8,16",
        "--sweep",
        "size=abc",
        "--json",
        path_str(&json),
    ]);
    assert_one_line_error(&output, "bad sweep value");
    assert!(
        text(&output.stderr).contains("--sweep") && text(&output.stderr).contains("abc"),
        "{}",
        describe(&output)
    );
    assert!(!json.exists(), "a failed bench wrote its JSON");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");
}
