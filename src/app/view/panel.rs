//! The viewer's on-screen panel: what is shown, the live per-pass GPU times, and every
//! control with its current value (the line of the control used last is highlighted).

use super::controls::Action;
use super::timings::RollingTimings;
use crate::params::AoParams;
use crate::passes::{Panel, ViewBuffer};

/// What the panel reports besides the parameters.
pub struct PanelInputs<'a> {
    pub device_name: &'a str,
    pub present_mode: &'a str,
    pub width: u32,
    pub height: u32,
    pub scene: &'a str,
    pub triangles: usize,
    pub spheres: u32,
    pub surfels: usize,
    pub timings: &'a RollingTimings,
    pub params: &'a AoParams,
    pub view: ViewBuffer,
    /// (deformation, time in seconds, playing).
    pub animation: Option<(&'a str, f32, bool)>,
    pub out_dir: &'a str,
    /// The last control used (its line is highlighted) and what it said.
    pub last_action: Option<Action>,
    pub status: &'a str,
}

/// The name a mode has on the command line.
fn value_name<T: clap::ValueEnum>(value: T) -> String {
    value.to_possible_value().map(|p| p.get_name().to_string()).unwrap_or_default()
}

fn on_off(on: bool) -> &'static str {
    if on {
        "on"
    } else {
        "off"
    }
}

/// Which control a line belongs to, to highlight the one used last.
#[derive(PartialEq)]
enum Control {
    None,
    View,
    Local,
    Distant,
    Accumulation,
    Combine,
    Resolution,
    Denoise,
    Peel,
    SliceBoost,
    RFar,
    Samples,
    Epsilon,
    Play,
}

fn control_of(action: Action) -> Control {
    match action {
        Action::Show(_) => Control::View,
        Action::CycleLocal => Control::Local,
        Action::CycleDistant => Control::Distant,
        Action::CycleAccumulation => Control::Accumulation,
        Action::CycleCombine => Control::Combine,
        Action::CycleDistantResolution => Control::Resolution,
        Action::ToggleDenoise => Control::Denoise,
        Action::TogglePeel => Control::Peel,
        Action::CycleSliceBoost => Control::SliceBoost,
        Action::ScaleRFar(_) => Control::RFar,
        Action::MoreSamples(_) => Control::Samples,
        Action::ScaleEpsilon(_) => Control::Epsilon,
        Action::TogglePlay => Control::Play,
        _ => Control::None,
    }
}

pub fn build_panel(inputs: &PanelInputs<'_>) -> Panel {
    let p = inputs.params;
    let mut lines: Vec<(Control, String)> = vec![
        (
            Control::None,
            format!(
                "vkao view  {}x{}  {}  ({})",
                inputs.width, inputs.height, inputs.device_name, inputs.present_mode
            ),
        ),
        (
            Control::None,
            format!(
                "scene {}: {} triangles, {} distant occluders ({} surfels)",
                inputs.scene, inputs.triangles, inputs.spheres, inputs.surfels
            ),
        ),
        (
            Control::None,
            format!(
                "frame {:.1} ms (median of {} frames)",
                inputs.timings.frame_median_ms(),
                inputs.timings.frames()
            ),
        ),
        (Control::None, "GPU pass            median ms".into()),
    ];
    let medians = inputs.timings.pass_medians();
    for (pass, ms) in &medians {
        lines.push((Control::None, format!("  {:<17} {:>9.3}", pass.name(), ms)));
    }
    let total: f64 = medians.iter().filter(|(pass, _)| !pass.is_probe()).map(|(_, ms)| ms).sum();
    lines.push((Control::None, format!("  {:<17} {:>9.3}", "total", total)));
    let animation = match inputs.animation {
        Some((name, time, playing)) => {
            format!("{name} t={time:.2} s {}", if playing { "(playing)" } else { "(paused)" })
        }
        None => "none (--animate)".into(),
    };
    lines.extend([
        (Control::View, format!("[1-8] view           {}", inputs.view.name())),
        (Control::Local, format!("[L] local            {}", value_name(p.local_method))),
        (Control::Distant, format!("[G] distant          {}", value_name(p.distant))),
        (Control::Accumulation, format!("[B] accumulation     {}", value_name(p.distant_accumulation))),
        (Control::Combine, format!("[C] combine          {}", value_name(p.combine))),
        (Control::Resolution, format!("[V] distant res.     {}", value_name(p.distant_resolution))),
        (Control::Denoise, format!("[N] denoise          {}", on_off(p.denoise))),
        (Control::Peel, format!("[K] gtao peel        {}", on_off(p.gtao_peel))),
        (Control::SliceBoost, format!("[O] gtao slice boost {}", p.gtao_slice_boost)),
        (Control::RFar, format!("[R/F] r_far          {:.4}", p.r_far)),
        (Control::Samples, format!("[=/-] max_samples    {}", p.max_samples)),
        (Control::Epsilon, format!("[]/[] epsilon        {:.5}", p.epsilon)),
        (Control::Play, format!("[Space] animation    {animation}")),
        (Control::None, format!("[P] save to {}  [F12] screenshot  [H] panel  [Esc] quit", inputs.out_dir)),
        (Control::None, "mouse: left orbit, right pan, wheel zoom; WASD QE fly; [Home] reset".into()),
    ]);
    if !inputs.status.is_empty() {
        lines.push((Control::None, inputs.status.to_string()));
    }
    let used = inputs.last_action.map(control_of);
    let highlight = used.and_then(|c| {
        if c == Control::None {
            None
        } else {
            lines.iter().position(|(control, _)| *control == c)
        }
    });
    // Larger glyphs on large windows: 8 px characters up to 900 rows, then 16 px, ...
    let scale = (inputs.height / 900 + 1).min(4);
    Panel { lines: lines.into_iter().map(|(_, text)| text).collect(), highlight, scale }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::PassTiming;
    use crate::pass_id::PassId;
    use crate::scene::{load_scene_with_occluders, OccluderArgs};

    #[test]
    fn panel_lists_passes_values_and_highlights_the_last_control() {
        let (scene, occluders) =
            load_scene_with_occluders("sphere-on-plane", &OccluderArgs::default()).unwrap();
        let params = AoParams::resolve(&Default::default(), &scene, &occluders).unwrap();
        let mut timings = RollingTimings::default();
        let passes = [
            PassTiming {
                name: PassId::NdFront,
                gpu_ms: 1.5,
                fragment_invocations: None,
                samples_passed: None,
            },
            PassTiming {
                name: PassId::Combine,
                gpu_ms: 0.5,
                fragment_invocations: None,
                samples_passed: None,
            },
        ];
        timings.push_frame(&passes, 10.0);
        let inputs = PanelInputs {
            device_name: "test device",
            present_mode: "fifo",
            width: 640,
            height: 480,
            scene: "sphere-on-plane",
            triangles: 100,
            spheres: 3,
            surfels: 2,
            timings: &timings,
            params: &params,
            view: ViewBuffer::AoDistant,
            animation: None,
            out_dir: "out",
            last_action: Some(Action::ToggleDenoise),
            status: "saved",
        };
        let panel = build_panel(&inputs);
        let text = panel.lines.join("\n");
        assert!(text.contains("nd_front              1.500"), "{text}");
        assert!(text.contains("total                 2.000"), "{text}");
        assert!(text.contains("ao_distant"));
        assert!(text.contains(&format!("{:.4}", params.r_far)));
        assert!(panel.lines[panel.highlight.unwrap()].starts_with("[N] denoise"));
        assert_eq!(panel.lines.last().unwrap(), "saved");
        assert!(panel.lines.iter().all(|l| l.is_ascii()), "the font is ASCII");
        assert_eq!(panel.scale, 1);
    }
}
