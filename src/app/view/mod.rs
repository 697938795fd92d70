//! `vkao view`: an interactive window on the same renderer and passes as `vkao render`.
//!
//! Each frame: the renderer renders the frame exactly as `render` does (one submission,
//! waited on), then the presenter runs the display pass (the chosen buffer and the panel) and
//! copies it into a swapchain image and presents it. The renderer follows the window's size
//! once a resize has settled; until then the last frame is stretched to the window.
//!
//! Files: `controls` (keys → actions → parameters), `orbit` (the camera), `panel` (its text),
//! `timings` (rolling medians), `script` (`--at`), `presenter` (swapchain and display pass).

mod controls;
mod orbit;
mod panel;
mod presenter;
mod script;
mod timings;

pub use controls::{action_for_key, Action};
pub use script::{parse_step, ScriptAction, ScriptStep};

use ash::vk;
use glam::Vec3;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::{Window, WindowId};

use super::render::{write_frame_outputs, FrameOutput};
use crate::error::{Error, Result};
use crate::gpu::swapchain::{choose_present_mode, present_mode_name};
use crate::gpu::{Device, DeviceOptions};
use crate::output::images::write_png8_rgb;
use crate::params::{AoOverrides, AoParams};
use crate::passes::ViewBuffer;
use crate::renderer::{FrameStats, Renderer};
use crate::scene::camera::Camera;
use crate::scene::{Deformation, Occluders, Scene};
use controls::{changed_overrides, fly_direction};
use orbit::OrbitCamera;
use panel::{build_panel, PanelInputs};
use presenter::{FrameChain, Presenter};
use timings::RollingTimings;

/// The renderer is rebuilt at the window's size once no resize came for this long.
const RESIZE_SETTLE: Duration = Duration::from_millis(150);

/// `--present-mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PresentMode {
    /// Vertical sync, never tears; every surface has it.
    Fifo,
    /// Vertical sync, the newest frame replaces a waiting one.
    Mailbox,
    /// No sync: may tear.
    Immediate,
}

impl PresentMode {
    fn vk(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

/// `--animate NAME --time T` in the viewer: the deformation plays in real time.
#[derive(Clone, Debug)]
pub struct ViewAnimation {
    pub name: String,
    pub deformation: Deformation,
    pub time: f32,
}

pub struct ViewJob {
    pub scene: Scene,
    pub occluders: Occluders,
    pub camera: Camera,
    /// The AO options as given (controls change them and resolve again, like the CLI).
    pub overrides: AoOverrides,
    pub params: AoParams,
    pub device: DeviceOptions,
    pub animation: Option<ViewAnimation>,
    pub present_mode: PresentMode,
    /// Exit after this many presented frames.
    pub frames: Option<u64>,
    /// Where F12 (and, with `frames`, the last frame) writes the presented image as PNG.
    pub screenshot: Option<PathBuf>,
    pub show_panel: bool,
    pub view: ViewBuffer,
    pub script: Vec<ScriptStep>,
    /// The save key's output folder (the same files as `vkao render`).
    pub out_dir: PathBuf,
}

/// What a viewer session did.
#[derive(Debug, Clone, Default)]
pub struct ViewReport {
    pub device_name: String,
    pub present_mode: String,
    /// Set when the asked-for present mode was missing (fifo was used).
    pub present_mode_note: Option<String>,
    pub frames_presented: u64,
    pub swapchain_recreations: u32,
    pub renderer_resizes: u32,
    /// (first, last) animation time of the presented frames.
    pub animation_times: Option<(f32, f32)>,
    pub screenshots: Vec<PathBuf>,
    pub saved: Vec<PathBuf>,
    /// Per pass, the median GPU time over the last frames (as the panel shows them).
    pub pass_medians: Vec<(crate::pass_id::PassId, f64)>,
    pub validation_errors: u32,
    pub validation_warnings: u32,
}

/// Opens the window and runs until it is closed, Escape, or `job.frames` frames.
pub fn view(job: &ViewJob) -> Result<ViewReport> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        return Err(Error::Window(
            "no window system: neither DISPLAY nor WAYLAND_DISPLAY is set (vkao render works without one)"
                .into(),
        ));
    }
    let event_loop = EventLoop::new().map_err(|e| {
        // winit's message starts with its source location; the reason is what follows.
        let text = e.to_string();
        let reason = text.rsplit_once(": ").map_or(text.as_str(), |(_, reason)| reason);
        let var = |name| std::env::var(name).unwrap_or_default();
        Error::Window(format!(
            "cannot connect to the window system (DISPLAY={:?}, WAYLAND_DISPLAY={:?}): {reason}",
            var("DISPLAY"),
            var("WAYLAND_DISPLAY")
        ))
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App { job, viewer: None, error: None, report: ViewReport::default() };
    event_loop.run_app(&mut app).map_err(|e| Error::Window(format!("window event loop: {e}")))?;
    if let Some(viewer) = app.viewer.take() {
        viewer.finish(&mut app.report);
    }
    match app.error {
        Some(error) => Err(error),
        None if app.report.validation_errors > 0 => Err(Error::invalid(
            "frame",
            format!("{} Vulkan validation error(s) reported while viewing", app.report.validation_errors),
        )),
        None => Ok(app.report),
    }
}

struct App<'a> {
    job: &'a ViewJob,
    viewer: Option<Viewer<'a>>,
    error: Option<Error>,
    report: ViewReport,
}

impl App<'_> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: Error) {
        self.error.get_or_insert(error);
        event_loop.exit();
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.viewer.is_some() || self.error.is_some() {
            return;
        }
        match Viewer::new(event_loop, self.job, &mut self.report) {
            Ok(viewer) => self.viewer = Some(viewer),
            Err(error) => self.fail(event_loop, error),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(viewer) = self.viewer.as_mut() else { return };
        let result = match event {
            WindowEvent::CloseRequested => Ok(true),
            WindowEvent::Resized(_) => {
                viewer.resized();
                Ok(false)
            }
            WindowEvent::RedrawRequested => viewer.redraw(&mut self.report),
            WindowEvent::KeyboardInput { event, .. } => {
                let name = key_name(&event.logical_key);
                match (event.state, name) {
                    (ElementState::Pressed, Some(name)) if !event.repeat => Ok(viewer.key(&name)),
                    (ElementState::Released, Some(name)) => {
                        viewer.fly_keys.remove(&name.to_lowercase());
                        Ok(false)
                    }
                    _ => Ok(false),
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                viewer.mouse_button(button, state == ElementState::Pressed);
                Ok(false)
            }
            WindowEvent::CursorMoved { position, .. } => {
                viewer.cursor_moved(position);
                Ok(false)
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 50.0,
                };
                viewer.orbit.zoom(steps);
                Ok(false)
            }
            _ => Ok(false),
        };
        match result {
            Ok(true) => event_loop.exit(),
            Ok(false) => {}
            Err(error) => self.fail(event_loop, error),
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(viewer) = &self.viewer {
            viewer.window.request_redraw();
        }
    }
}

/// A key as the controls table names it.
fn key_name(key: &Key) -> Option<String> {
    match key {
        Key::Character(text) => Some(text.to_string()),
        Key::Named(named) => match named {
            NamedKey::Space => Some("space".into()),
            NamedKey::Escape => Some("escape".into()),
            NamedKey::Home => Some("home".into()),
            NamedKey::F12 => Some("f12".into()),
            _ => None,
        },
        _ => None,
    }
}

/// The running viewer. Field order is drop order: the GPU objects, then the device, then the
/// window the device's surface belongs to.
struct Viewer<'a> {
    chain: FrameChain,
    presenter: Presenter,
    animator: Option<crate::animate::Animator>,
    device: std::sync::Arc<Device>,
    window: Window,

    job: &'a ViewJob,
    overrides: AoOverrides,
    params: AoParams,
    orbit: OrbitCamera,
    view: ViewBuffer,
    show_panel: bool,
    timings: RollingTimings,
    /// Animation time and whether it plays; `apply_animation` forces an update (rebuilt renderer).
    animation_time: f32,
    playing: bool,
    apply_animation: bool,
    fly_keys: BTreeSet<String>,
    /// Fly keys pressed by the script: one frame's movement.
    scripted_fly: Vec3,
    buttons: (bool, bool),
    cursor: Option<PhysicalPosition<f64>>,
    last_frame: Instant,
    last_resize: Instant,
    last_action: Option<Action>,
    status: String,
    script_position: usize,
    /// Set by the save and screenshot keys; done after the next present.
    save_requested: bool,
    screenshot_requested: bool,
    quit: bool,
    last: Option<(FrameStats, Camera)>,
}

impl<'a> Viewer<'a> {
    fn new(event_loop: &ActiveEventLoop, job: &'a ViewJob, report: &mut ViewReport) -> Result<Self> {
        let (width, height) = (job.camera.width, job.camera.height);
        let attributes = Window::default_attributes()
            .with_title(format!("vkao view: {}", job.scene.source))
            .with_inner_size(PhysicalSize::new(width, height));
        let window = event_loop
            .create_window(attributes)
            .map_err(|e| Error::Window(format!("cannot open a window: {e}")))?;
        let display =
            window.display_handle().map_err(|e| Error::Window(format!("window display handle: {e}")))?;
        let handle = window.window_handle().map_err(|e| Error::Window(format!("window handle: {e}")))?;
        // SAFETY: the window is a field of the viewer declared after the device, so it
        // outlives the device and the surface made for it.
        let device = unsafe { Device::new_presenting(&job.device, display.as_raw(), handle.as_raw())? };
        let (present_mode, note) = choose_present_mode(&device, job.present_mode.vk())?;
        if let Some(note) = &note {
            eprintln!("vkao: {note}");
        }
        report.device_name = device.info.name.clone();
        report.present_mode = present_mode_name(present_mode).to_string();
        report.present_mode_note = note;
        let chain = build_chain(&device, job, width, height, &job.params)?;
        let presenter = Presenter::new(&device, present_mode)?;
        let animator = job
            .animation
            .as_ref()
            .map(|a| crate::animate::Animator::new(&job.scene, job.occluders.motions.clone(), a.deformation));
        let now = Instant::now();
        Ok(Viewer {
            chain,
            presenter,
            animator,
            device,
            window,
            job,
            overrides: job.overrides.clone(),
            params: job.params.clone(),
            orbit: OrbitCamera::new(&job.camera, job.scene.bounds()),
            view: job.view,
            show_panel: job.show_panel,
            timings: RollingTimings::default(),
            animation_time: job.animation.as_ref().map_or(0.0, |a| a.time),
            playing: job.animation.is_some(),
            apply_animation: job.animation.is_some(),
            fly_keys: BTreeSet::new(),
            scripted_fly: Vec3::ZERO,
            buttons: (false, false),
            cursor: None,
            last_frame: now,
            last_resize: now,
            last_action: None,
            status: String::new(),
            script_position: 0,
            save_requested: false,
            screenshot_requested: false,
            quit: false,
            last: None,
        })
    }

    fn finish(self, report: &mut ViewReport) {
        report.pass_medians = self.timings.pass_medians();
        let device = self.device.clone();
        drop(self);
        if let Some(v) = device.validation() {
            report.validation_errors = v.errors();
            report.validation_warnings = v.warnings();
        }
    }

    fn resized(&mut self) {
        self.presenter.mark_stale();
        self.last_resize = Instant::now();
    }

    fn mouse_button(&mut self, button: MouseButton, pressed: bool) {
        match button {
            MouseButton::Left => self.buttons.0 = pressed,
            MouseButton::Right | MouseButton::Middle => self.buttons.1 = pressed,
            _ => {}
        }
    }

    fn cursor_moved(&mut self, position: PhysicalPosition<f64>) {
        if let Some(last) = self.cursor {
            let (dx, dy) = ((position.x - last.x) as f32, (position.y - last.y) as f32);
            if self.buttons.0 {
                self.orbit.orbit(dx, dy);
            } else if self.buttons.1 {
                self.orbit.pan(dx, dy, self.chain.extent().height);
            }
        }
        self.cursor = Some(position);
    }

    /// A key press (a held one for the fly keys). Returns whether the viewer should close.
    fn key(&mut self, name: &str) -> bool {
        if fly_direction(name).is_some() {
            self.fly_keys.insert(name.to_lowercase());
            return false;
        }
        let Some(action) = action_for_key(name) else { return false };
        self.last_action = Some(action);
        if let Some(overrides) = changed_overrides(action, &self.overrides, &self.params) {
            // Resolved like the command line; a combination it rejects is reported, not applied.
            let resolved = AoParams::resolve(&overrides, &self.job.scene, &self.job.occluders)
                .and_then(|params| self.chain.renderer.set_params(&params).map(|()| params));
            match resolved {
                Ok(params) => {
                    self.overrides = overrides;
                    self.params = params;
                    self.status.clear();
                }
                Err(error) => self.status = format!("not applied: {error}"),
            }
            return false;
        }
        match action {
            Action::Show(view) => self.view = view,
            Action::TogglePlay if self.animator.is_some() => self.playing = !self.playing,
            Action::TogglePlay => self.status = "no animation (start with --animate twist|bend|wave)".into(),
            Action::TogglePanel => self.show_panel = !self.show_panel,
            Action::Save => self.save_requested = true,
            Action::Screenshot => self.screenshot_requested = true,
            Action::ResetCamera => self.orbit.reset(),
            Action::Quit => self.quit = true,
            _ => {}
        }
        self.quit
    }

    /// Runs the script's steps that are due (all in order while the window shows nothing).
    fn run_script(&mut self, frames: u64, idle: bool) {
        while let Some(step) = self.job.script.get(self.script_position) {
            if step.after_frames > frames && !idle {
                break;
            }
            self.script_position += 1;
            match &step.action {
                // A scripted key is a press and a release: a fly key moves for one frame.
                ScriptAction::Key(name) => match fly_direction(name) {
                    Some(direction) => self.scripted_fly += Vec3::from(direction),
                    None => {
                        self.key(name);
                    }
                },
                ScriptAction::Resize(w, h) => {
                    let _ = self.window.request_inner_size(PhysicalSize::new(*w, *h));
                }
                ScriptAction::Minimize => self.window.set_minimized(true),
                ScriptAction::Restore => {
                    self.window.set_minimized(false);
                    self.window.focus_window();
                }
            }
            if idle {
                break;
            }
        }
    }

    /// One frame. Returns whether the viewer is done.
    fn redraw(&mut self, report: &mut ViewReport) -> Result<bool> {
        let size = self.window.inner_size();
        let idle = size.width == 0 || size.height == 0 || self.window.is_minimized() == Some(true);
        self.run_script(report.frames_presented, idle);
        if self.quit {
            return Ok(true);
        }
        if idle {
            // Nothing to show: do not spin.
            std::thread::sleep(Duration::from_millis(50));
            self.last_frame = Instant::now();
            return Ok(false);
        }
        let frame_start = Instant::now();
        let seconds = frame_start.duration_since(self.last_frame).as_secs_f32();
        self.last_frame = frame_start;
        let mut fly = std::mem::take(&mut self.scripted_fly);
        for key in &self.fly_keys {
            fly += Vec3::from(fly_direction(key).unwrap_or_default());
        }
        // Keys held for less than a frame (and scripted presses) still move one frame's worth.
        self.orbit.fly(fly, seconds.clamp(1.0 / 60.0, 0.25));

        let window_extent = vk::Extent2D { width: size.width, height: size.height };
        if self.presenter.refresh(window_extent)? {
            report.swapchain_recreations += 1;
        }
        let Some(extent) = self.presenter.extent() else { return Ok(false) };
        if extent != self.chain.extent() && self.last_resize.elapsed() >= RESIZE_SETTLE {
            // The geometry (deformed or not) and the occluders stay: only what depends on the
            // size is made anew (a 4M-triangle molecule was uploaded and checked again before).
            self.chain.resize(extent)?;
            report.renderer_resizes += 1;
        }

        if let (Some(animator), true) = (self.animator.as_mut(), self.playing || self.apply_animation) {
            if self.playing && self.last.is_some() {
                self.animation_time += seconds;
            }
            let frame = animator.frame(self.animation_time)?;
            self.chain.renderer.update_vertices(frame.vertices)?;
            self.chain.renderer.set_occluders(
                frame.spheres,
                &self.job.occluders.facing,
                &self.job.occluders.patches,
            )?;
            self.apply_animation = false;
        }

        let rendered = self.chain.extent();
        let camera = self.orbit.camera(rendered.width, rendered.height)?;
        let stats = self.chain.renderer.render(&camera)?;
        let panel = self.show_panel.then(|| self.panel(report));
        let last_frame = self.job.frames.is_some_and(|n| report.frames_presented + 1 >= n);
        let screenshot = self.job.screenshot.is_some() && (self.screenshot_requested || last_frame);
        let Some(presented) =
            self.presenter.present(&mut self.chain, self.view, panel.as_ref(), screenshot)?
        else {
            return Ok(false);
        };
        report.frames_presented += 1;
        if self.animator.is_some() {
            let (first, _) = report.animation_times.unwrap_or((self.animation_time, 0.0));
            report.animation_times = Some((first, self.animation_time));
        }
        let mut passes = stats.passes.clone();
        passes.extend(presented.display);
        self.timings.push_frame(&passes, frame_start.elapsed().as_secs_f64() * 1e3);
        self.last = Some((stats, camera));

        if let (Some(pixels), Some(path)) = (presented.screenshot, &self.job.screenshot) {
            write_png8_rgb(path, extent.width, extent.height, pixels)?;
            report.screenshots.push(path.clone());
            self.status = format!("screenshot: {}", path.display());
            self.screenshot_requested = false;
        } else if self.screenshot_requested {
            self.status = "screenshot: no --screenshot FILE given".into();
            self.screenshot_requested = false;
        }
        if self.save_requested {
            self.save_requested = false;
            self.save(report)?;
        }
        Ok(self.quit || last_frame)
    }

    /// The save key: the output folder of `vkao render` for the frame just shown.
    fn save(&mut self, report: &mut ViewReport) -> Result<()> {
        let Some((stats, camera)) = &self.last else { return Ok(()) };
        let animation =
            self.job.animation.as_ref().map(
                |a| serde_json::json!({ "deformation": a.name, "time": self.animation_time, "frames": 1 }),
            );
        let output = FrameOutput {
            scene: &self.job.scene,
            occluders: &self.job.occluders,
            camera,
            animation,
            out_dir: &self.job.out_dir,
            spheres_obj: false,
        };
        let (_, written) = write_frame_outputs(&self.chain.renderer, &self.device, stats, &output)?;
        self.status = format!("saved {} files to {}", written.len(), self.job.out_dir.display());
        report.saved.extend(written);
        Ok(())
    }

    fn panel(&self, report: &ViewReport) -> crate::passes::Panel {
        let extent = self.chain.extent();
        let source = self.job.scene.source.to_string();
        let animation =
            self.job.animation.as_ref().map(|a| (a.name.as_str(), self.animation_time, self.playing));
        let out_dir = self.job.out_dir.display().to_string();
        build_panel(&PanelInputs {
            device_name: &self.device.info.name,
            present_mode: &report.present_mode,
            width: extent.width,
            height: extent.height,
            scene: &source,
            triangles: self.chain.renderer.triangles(),
            spheres: self.chain.renderer.sphere_count(),
            surfels: self.job.occluders.surfels,
            timings: &self.timings,
            params: &self.params,
            view: self.view,
            animation,
            out_dir: &out_dir,
            last_action: self.last_action,
            status: &self.status,
        })
    }
}

/// A renderer at `width`×`height` with the scene's occluders, and its display pass.
fn build_chain(
    device: &std::sync::Arc<Device>,
    job: &ViewJob,
    width: u32,
    height: u32,
    params: &AoParams,
) -> Result<FrameChain> {
    let mut renderer = Renderer::new(device, &job.scene, width, height, params)?;
    renderer.set_occluders(&job.occluders.spheres, &job.occluders.facing, &job.occluders.patches)?;
    FrameChain::new(renderer)
}
