//! The benchmark loop behind `vkao bench` and `cargo bench`: warm-up frames (lavapipe compiles
//! a pipeline on its first draw), then timed frames; per pass the GPU-time distribution from
//! timestamps, plus host time per frame. Several runs (a sweep's points) can share one loop,
//! a frame of each in turn, so that a machine whose speed drifts slows them alike.

pub mod bandwidth;
pub mod report;
pub mod sweep;

use serde::Serialize;

use crate::error::Result;
use crate::gpu::PassTiming;
use crate::pass_id::PassId;
use crate::renderer::Renderer;
use crate::scene::camera::Camera;
use crate::stats::Summary;

#[derive(Debug, Clone, Copy)]
pub struct BenchSettings {
    pub warmup: u32,
    pub frames: u32,
    /// A sweep's runs share one frame loop, one frame of each in turn ([`run_frames_interleaved`]),
    /// rather than each running all its frames before the next starts.
    pub interleave: bool,
}

/// One pass over the timed frames.
#[derive(Debug, Clone, Serialize)]
pub struct PassReport {
    pub name: PassId,
    pub median_ms: f64,
    pub p5_ms: f64,
    pub p95_ms: f64,
    pub min_ms: f64,
    /// From the last frame (the count does not change between frames of one configuration).
    pub fragment_invocations: Option<u64>,
    /// Samples written (that passed the depth test and were not discarded), last frame.
    pub samples_passed: Option<u64>,
    /// ND-buffer taps of a local pass over the frame (`image_space`, `gtao`, `fetch_probe`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub taps: Option<u64>,
    /// Modelled traffic (see `bandwidth`), and what it means at the median time.
    pub bytes_read: u64,
    pub bytes_written: u64,
    pub gb_per_s: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct FrameLoopReport {
    pub passes: Vec<PassReport>,
    /// Host time to record, submit and wait for a frame.
    pub cpu_frame_ms: Summary,
    /// Sum of the per-pass medians of the frame's passes (probes excluded).
    pub gpu_total_median_ms: f64,
}

/// Renders `warmup + frames` frames and summarises the last `frames`.
/// `on_frame(done, total)` is called after every frame (progress bars).
pub fn run_frames(
    renderer: &mut Renderer,
    camera: &Camera,
    settings: BenchSettings,
    on_frame: impl FnMut(u32, u32),
) -> Result<FrameLoopReport> {
    let mut reports = run_frames_interleaved(&mut [(renderer, camera)], settings, on_frame)?;
    Ok(reports.pop().expect("one report per run"))
}

/// Which run renders the `k`-th frame of an interleaved loop over `runs` runs, and which of its
/// own frames that is: frame 0 of every run in turn, then frame 1 of every run, and so on.
pub fn interleaved_frame(k: u32, runs: u32) -> (usize, u32) {
    ((k % runs) as usize, k / runs)
}

/// Renders `warmup + frames` frames of every run, one frame of each run in turn
/// ([`interleaved_frame`]), and summarises each run's last `frames`. A machine whose speed
/// drifts over the loop (a shared host, a software rasteriser on a busy CPU, a GPU that
/// throttles as it warms) then slows every run alike, and the ratios between runs hold (on
/// lavapipe three back-to-back `vkao bench` runs of one build timed one pass at 278, 294 and
/// 349 ms: a sweep's points run one after another take that drift into their ratios).
/// `on_frame(done, total)` is called after every frame, counting all runs' frames.
pub fn run_frames_interleaved(
    runs: &mut [(&mut Renderer, &Camera)],
    settings: BenchSettings,
    mut on_frame: impl FnMut(u32, u32),
) -> Result<Vec<FrameLoopReport>> {
    let per_run = settings.warmup + settings.frames.max(1);
    let run_count = runs.len() as u32;
    let total = per_run * run_count;
    let mut timed = vec![Vec::new(); runs.len()];
    let mut cpu = vec![Vec::new(); runs.len()];
    for k in 0..total {
        let (run, frame) = interleaved_frame(k, run_count);
        let (renderer, camera) = &mut runs[run];
        let stats = renderer.render(camera)?;
        on_frame(k + 1, total);
        if frame >= settings.warmup {
            cpu[run].push(stats.cpu_ms);
            timed[run].push(stats.passes);
        }
    }
    Ok(timed.iter().zip(&cpu).map(|(timed, cpu)| summarise_frame_loop(timed, cpu)).collect())
}

fn summarise_frame_loop(timed: &[Vec<PassTiming>], cpu: &[f64]) -> FrameLoopReport {
    let passes = summarise_passes(timed);
    // Probes are measurements of the device, not part of the frame.
    let gpu_total_median_ms = passes.iter().filter(|p| !p.name.is_probe()).map(|p| p.median_ms).sum();
    FrameLoopReport {
        passes,
        cpu_frame_ms: Summary::of(cpu).expect("at least one timed frame"),
        gpu_total_median_ms,
    }
}

/// Per-pass statistics over frames, keyed by pass id, in the order passes first appear: a
/// pass that only some frames run (`vertex_update`) must not shift the samples of the others.
pub fn summarise_passes(frames: &[Vec<PassTiming>]) -> Vec<PassReport> {
    /// One pass's times over the frames, and its counts from the last frame that ran it.
    struct Collected {
        name: PassId,
        times_ms: Vec<f64>,
        last: PassTiming,
    }
    let mut per_pass: Vec<Collected> = Vec::new();
    for pass in frames.iter().flatten() {
        match per_pass.iter_mut().find(|c| c.name == pass.name) {
            Some(collected) => {
                collected.times_ms.push(pass.gpu_ms);
                collected.last = pass.clone();
            }
            None => {
                per_pass.push(Collected { name: pass.name, times_ms: vec![pass.gpu_ms], last: pass.clone() })
            }
        }
    }
    per_pass
        .into_iter()
        .map(|collected| {
            let s = Summary::of(&collected.times_ms).expect("a pass has at least one sample");
            PassReport {
                name: collected.name,
                median_ms: s.median,
                p5_ms: s.p5,
                p95_ms: s.p95,
                min_ms: s.min,
                fragment_invocations: collected.last.fragment_invocations,
                samples_passed: collected.last.samples_passed,
                taps: None,
                bytes_read: 0,
                bytes_written: 0,
                gb_per_s: 0.0,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(name: PassId, gpu_ms: f64) -> PassTiming {
        PassTiming { name, gpu_ms, fragment_invocations: None, samples_passed: None }
    }

    #[test]
    fn interleaved_frames_take_the_runs_in_turn() {
        let order: Vec<(usize, u32)> = (0..6).map(|k| interleaved_frame(k, 3)).collect();
        assert_eq!(order, [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)]);
        // One run: its frames in order, as `run_frames` renders them.
        assert_eq!((0..3).map(|k| interleaved_frame(k, 1)).collect::<Vec<_>>(), [(0, 0), (0, 1), (0, 2)]);
    }

    #[test]
    fn statistics_are_keyed_by_pass_not_by_position() {
        // The first frame uploads deformed vertices; the others do not.
        let frames = vec![
            vec![
                timing(PassId::VertexUpdate, 0.5),
                timing(PassId::NdFront, 10.0),
                timing(PassId::Combine, 3.0),
            ],
            vec![timing(PassId::NdFront, 12.0), timing(PassId::Combine, 3.0)],
            vec![timing(PassId::NdFront, 11.0), timing(PassId::Combine, 3.0)],
        ];
        let passes = summarise_passes(&frames);
        let get = |id| passes.iter().find(|p| p.name == id).expect("pass present");
        assert_eq!(passes.len(), 3);
        assert_eq!(get(PassId::NdFront).median_ms, 11.0);
        assert_eq!((get(PassId::Combine).min_ms, get(PassId::Combine).median_ms), (3.0, 3.0));
        assert_eq!(get(PassId::VertexUpdate).median_ms, 0.5);
    }
}
