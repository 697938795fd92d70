//! Live per-pass GPU times: the median of each pass over the last frames, from the same
//! timestamp queries `vkao render` and `vkao bench` report.

use std::collections::{BTreeMap, VecDeque};

use crate::gpu::PassTiming;
use crate::pass_id::PassId;

/// Frames the panel's medians are taken over.
pub const TIMING_WINDOW: usize = 30;

#[derive(Debug, Default)]
pub struct RollingTimings {
    passes: BTreeMap<PassId, VecDeque<f64>>,
    frame_ms: VecDeque<f64>,
}

fn push(window: &mut VecDeque<f64>, value: f64) {
    if window.len() == TIMING_WINDOW {
        window.pop_front();
    }
    window.push_back(value);
}

fn median(window: &VecDeque<f64>) -> f64 {
    let mut sorted: Vec<f64> = window.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => sorted[n / 2],
        _ => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

impl RollingTimings {
    /// One frame: its passes' GPU times and its wall-clock time (host, whole frame).
    /// A pass that stops running (a control turned it off) is forgotten, so the panel lists
    /// the frame as it is now.
    pub fn push_frame(&mut self, passes: &[PassTiming], frame_ms: f64) {
        self.passes.retain(|id, _| passes.iter().any(|p| p.name == *id));
        for pass in passes {
            push(self.passes.entry(pass.name).or_default(), pass.gpu_ms);
        }
        push(&mut self.frame_ms, frame_ms);
    }

    /// (pass, median ms) in frame order.
    pub fn pass_medians(&self) -> Vec<(PassId, f64)> {
        self.passes.iter().map(|(id, window)| (*id, median(window))).collect()
    }

    pub fn frame_median_ms(&self) -> f64 {
        median(&self.frame_ms)
    }

    /// Frames the medians are over now (fewer than the window at the start).
    pub fn frames(&self) -> usize {
        self.frame_ms.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(pass: PassId, gpu_ms: f64) -> PassTiming {
        PassTiming { name: pass, gpu_ms, fragment_invocations: None, samples_passed: None }
    }

    #[test]
    fn medians_over_the_window_in_frame_order() {
        let mut timings = RollingTimings::default();
        for i in 0..(TIMING_WINDOW + 10) {
            let slow = if i % 10 == 0 { 100.0 } else { 1.0 };
            timings.push_frame(&[timing(PassId::Combine, 2.0), timing(PassId::NdFront, slow)], slow + 2.0);
        }
        assert_eq!(timings.frames(), TIMING_WINDOW);
        assert_eq!(timings.pass_medians(), vec![(PassId::NdFront, 1.0), (PassId::Combine, 2.0)]);
        assert_eq!(timings.frame_median_ms(), 3.0);
        timings.push_frame(&[timing(PassId::Combine, 4.0)], 4.0);
        assert_eq!(timings.pass_medians().len(), 1, "a pass that no longer runs is dropped");
    }

    #[test]
    fn median_of_an_even_window_is_the_mean_of_the_middle_two() {
        let window: VecDeque<f64> = [4.0, 1.0, 3.0, 2.0].into_iter().collect();
        assert_eq!(median(&window), 2.5);
    }
}
