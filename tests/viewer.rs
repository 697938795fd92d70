//! `vkao view` under a real X server (Xvfb, started and stopped by each test) on the Vulkan
//! device present (lavapipe in CI): the presented image equals `vkao render`'s, controls switch
//! what they name, resizing and minimising raise no validation messages, animation plays.
//! Every run has validation (with synchronization validation) on and fails on any report.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const VKAO: &str = env!("CARGO_BIN_EXE_vkao");
const SIZE: &str = "192x144";

/// An Xvfb server on a display number no other server uses; stopped on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM, so the server removes its socket and lock file (SIGKILL would leave both).
        // SAFETY: kill(2) on the pid of a child this value owns and has not yet waited for.
        let terminated = unsafe { libc::kill(self.child.id() as libc::pid_t, libc::SIGTERM) } == 0;
        if !terminated {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

/// Starts Xvfb, or says why not: `None` skips the test unless `VKAO_REQUIRE_GPU=1` (CI), where
/// a missing Xvfb is a broken install and fails.
fn xvfb() -> Option<Xvfb> {
    if !common::gpu_available() {
        return None;
    }
    let fail_or_skip = |why: String| {
        if std::env::var("VKAO_REQUIRE_GPU").as_deref() == Ok("1") {
            panic!("VKAO_REQUIRE_GPU=1 but {why}");
        }
        eprintln!("skipped: {why}");
        None
    };
    // Tests of this process start their servers one at a time, each on the next number of
    // the process's own range, so two tests never race for one display.
    static NEXT: std::sync::Mutex<u32> = std::sync::Mutex::new(0);
    let mut next = NEXT.lock().unwrap_or_else(|p| p.into_inner());
    let start = 100 + (std::process::id() % 400) * 16;
    while *next < 64 {
        let number = start + *next;
        *next += 1;
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{number}"));
        if socket.exists() || Path::new(&format!("/tmp/.X{number}-lock")).exists() {
            continue;
        }
        let spawned = Command::new("Xvfb")
            .args([format!(":{number}").as_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn();
        let mut child = match spawned {
            Ok(child) => child,
            Err(e) => {
                return fail_or_skip(format!("Xvfb cannot be started ({e}); Debian: apt-get install xvfb"))
            }
        };
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            // Ours only while it runs: another program may have taken the number meanwhile.
            if let Ok(Some(_)) = child.try_wait() {
                break;
            }
            if socket.exists() {
                return Some(Xvfb { child, display: format!(":{number}") });
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = child.kill();
        let _ = child.wait();
    }
    fail_or_skip("no display number could be given to Xvfb".into())
}

fn view(x: &Xvfb, args: &[&str]) -> Output {
    Command::new(VKAO)
        .arg("view")
        .args(["--size", SIZE, "--validation"])
        .args(args)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("vkao runs")
}

fn vkao(args: &[&str]) -> Output {
    Command::new(VKAO).args(args).output().expect("vkao runs")
}

/// Succeeded, and no validation message of any kind on stderr.
fn assert_clean(output: &Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{what} failed: {stderr}\n{stdout}");
    assert!(!stderr.contains("validation"), "{what}: validation messages: {stderr}");
    assert!(stdout.contains("validation: 0 errors, 0 warnings"), "{what}: {stdout}");
    stdout
}

/// RGB8 pixels of a PNG (16-bit greys reduced to 8 bits).
fn rgb(path: &Path) -> (u32, u32, Vec<f32>) {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb32f();
    (image.width(), image.height(), image.into_raw())
}

fn mae(a: &Path, b: &Path) -> f32 {
    let (wa, ha, pa) = rgb(a);
    let (wb, hb, pb) = rgb(b);
    assert_eq!((wa, ha), (wb, hb), "{} and {} differ in size", a.display(), b.display());
    pa.iter().zip(&pb).map(|(x, y)| (x - y).abs()).sum::<f32>() / pa.len() as f32
}

fn frames_line(stdout: &str) -> &str {
    stdout.lines().find(|l| l.starts_with("view: ")).unwrap_or_else(|| panic!("no summary line: {stdout}"))
}

#[test]
fn thirty_presented_frames_equal_the_rendered_frame() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("view.png");
    let output = view(&x, &["--frames", "30", "--no-ui", "--screenshot", shot.to_str().unwrap()]);
    let stdout = assert_clean(&output, "view");
    assert!(frames_line(&stdout).starts_with("view: 30 frames presented"), "{stdout}");

    let out = dir.path().join("render");
    let rendered = vkao(&["render", "--size", SIZE, "--out", out.to_str().unwrap()]);
    assert!(rendered.status.success(), "{}", String::from_utf8_lossy(&rendered.stderr));
    let error = mae(&shot, &out.join("final.png"));
    assert!(error < 0.01, "presented image vs final.png: MAE {error}");

    // The panel is drawn over the picture (so the check above is not vacuous: it can differ).
    let with_panel = dir.path().join("panel.png");
    assert_clean(
        &view(&x, &["--frames", "2", "--screenshot", with_panel.to_str().unwrap()]),
        "view with panel",
    );
    assert!(mae(&with_panel, &out.join("final.png")) > 0.01, "the panel shows");
}

#[test]
fn keys_switch_the_buffer_and_the_parameters_and_save_reloads() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("ao.png");
    let saved = dir.path().join("saved");
    // Frame 0 shows final; key 2 → ao; g: scatter → gather; w flies one frame forward; p
    // saves the frame shown.
    let output = view(
        &x,
        &[
            "--frames",
            "4",
            "--no-ui",
            "--at",
            "1:key=2",
            "--at",
            "2:key=g",
            "--at",
            "2:key=w",
            "--at",
            "3:key=p",
            "--out",
            saved.to_str().unwrap(),
            "--screenshot",
            shot.to_str().unwrap(),
        ],
    );
    let stdout = assert_clean(&output, "view");
    assert!(stdout.contains("saved 15 files"), "{stdout}");
    let frame: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(saved.join("frame.json")).unwrap()).unwrap();
    assert_eq!(frame["params"]["distant"], "gather", "{}", frame["params"]);
    let default_eye = {
        let out = dir.path().join("default");
        let rendered = vkao(&["render", "--size", SIZE, "--out", out.to_str().unwrap()]);
        assert!(rendered.status.success(), "{}", String::from_utf8_lossy(&rendered.stderr));
        let text = std::fs::read_to_string(out.join("frame.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()["camera"]["eye"].clone()
    };
    assert_ne!(frame["camera"]["eye"], default_eye, "the fly key moved the camera");

    // The screenshot is the ao buffer of the saved frame.
    let error = mae(&shot, &saved.join("ao.png"));
    assert!(error < 0.01, "ao view vs the saved ao.png: MAE {error}");
    assert!(mae(&shot, &saved.join("final.png")) > 0.02, "the view switched away from final");

    // The saved frame.json loads back as a camera.
    let again = dir.path().join("again");
    let rendered = vkao(&[
        "render",
        "--camera-json",
        saved.join("frame.json").to_str().unwrap(),
        "--distant",
        "gather",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(rendered.status.success(), "{}", String::from_utf8_lossy(&rendered.stderr));
    let error = mae(&again.join("final.png"), &saved.join("final.png"));
    assert!(error < 0.005, "re-rendered from the saved camera: MAE {error}");
}

#[test]
fn resizing_and_minimising_recreate_the_swapchain_cleanly() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("resized.png");
    let output = view(
        &x,
        &[
            "--frames",
            "10",
            "--at",
            "2:resize=256x160",
            "--at",
            "5:minimize",
            "--at",
            "6:restore",
            "--screenshot",
            shot.to_str().unwrap(),
        ],
    );
    let stdout = assert_clean(&output, "view");
    let summary = frames_line(&stdout);
    assert!(summary.starts_with("view: 10 frames presented"), "{summary}");
    let created: u32 = summary
        .split("swapchain created ")
        .nth(1)
        .and_then(|s| s.split('x').next())
        .unwrap()
        .parse()
        .unwrap();
    let rebuilt: u32 =
        summary.split("renderer resized ").nth(1).and_then(|s| s.split('x').next()).unwrap().parse().unwrap();
    assert!(created >= 2, "the resize recreated the swapchain: {summary}");
    assert!(rebuilt >= 1, "the renderer followed the window: {summary}");
    let (w, h, _) = rgb(&shot);
    assert_eq!((w, h), (256, 160), "the last frame has the window's new size");
}

#[test]
fn animation_plays_and_pauses() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let still = dir.path().join("render");
    let rendered = vkao(&[
        "render",
        "--size",
        SIZE,
        "--animate",
        "twist",
        "--time",
        "1",
        "--out",
        still.to_str().unwrap(),
    ]);
    assert!(rendered.status.success(), "{}", String::from_utf8_lossy(&rendered.stderr));

    let playing = dir.path().join("playing.png");
    let output = view(
        &x,
        &["--frames", "4", "--no-ui", "--animate", "twist", "--screenshot", playing.to_str().unwrap()],
    );
    let stdout = assert_clean(&output, "view --animate");
    let times = stdout.lines().find_map(|l| l.strip_prefix("animation: t = ")).expect("animation line");
    let (first, last) = times.split_once(" s to ").unwrap();
    let (first, last): (f32, f32) = (first.parse().unwrap(), last.trim_end_matches(" s").parse().unwrap());
    assert_eq!(first, 1.0, "starts at --time");
    assert!(last > first, "time advanced over the frames: {times}");
    assert!(mae(&playing, &still.join("final.png")) > 1e-3, "the model moved");

    // Space before the first frame: paused at --time, the frame equals render's at that time.
    let paused = dir.path().join("paused.png");
    let output = view(
        &x,
        &[
            "--frames",
            "3",
            "--no-ui",
            "--animate",
            "twist",
            "--at",
            "0:key=space",
            "--screenshot",
            paused.to_str().unwrap(),
        ],
    );
    assert_clean(&output, "view --animate, paused");
    let error = mae(&paused, &still.join("final.png"));
    assert!(error < 0.01, "paused frame vs render at the same time: MAE {error}");
}

#[test]
fn without_a_window_system_one_error_line() {
    if !common::gpu_available() {
        return;
    }
    for display in [None, Some(":4000")] {
        let mut command = Command::new(VKAO);
        command.args(["view", "--frames", "1"]).env_remove("WAYLAND_DISPLAY").env_remove("DISPLAY");
        if let Some(display) = display {
            command.env("DISPLAY", display); // no server there
        }
        let output = command.output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{display:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{display:?}: one line: {stderr}");
        assert!(stderr.starts_with("vkao: error: ") && !stderr.contains("panicked"), "{stderr}");
    }
}
