//! Per-pass GPU timing: a timestamp pair and (when the device supports them) a
//! pipeline-statistics query counting fragment-shader invocations and a precise occlusion
//! query counting the samples written, around each named pass.
//!
//! The two counts differ by what the depth test and the shaders' discards reject: lavapipe
//! counts a fragment's invocation before its early depth test, so for the distant pass's
//! billboards the invocations are what was rasterised, the samples what reached the
//! accumulator.
//!
//! Timestamps are written at `ALL_COMMANDS`, so a pass's interval starts after the previous
//! pass has drained and ends when its own work is complete: the intervals measure each pass on its
//! own rather than overlapping work. Results are read only after the frame's fence has signalled,
//! masked to `timestampValidBits` and converted with `timestampPeriod`.

use ash::vk;
use std::sync::Arc;

use super::Device;
use crate::error::{Error, Result, VkResultExt};
use crate::pass_id::PassId;

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct PassTiming {
    /// Serialised as the pass's contract name (`"nd_front"`, ...).
    pub name: PassId,
    pub gpu_ms: f64,
    /// `None` when the device has no pipeline-statistics queries.
    pub fragment_invocations: Option<u64>,
    /// Samples that passed every per-fragment test and were not discarded (an occlusion
    /// query); `None` when the device has no precise occlusion queries.
    #[serde(default)]
    pub samples_passed: Option<u64>,
}

pub struct GpuTimer {
    device: Arc<Device>,
    timestamps: vk::QueryPool,
    statistics: Option<vk::QueryPool>,
    samples: Option<vk::QueryPool>,
    capacity: u32,
    passes: Vec<PassId>,
    open: bool,
}

impl GpuTimer {
    /// Room for `capacity` passes per frame.
    pub fn new(device: &Arc<Device>, capacity: u32) -> Result<Self> {
        let ts_info =
            vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(capacity * 2);
        // SAFETY: pools are created on a live device and destroyed in Drop.
        let timestamps = unsafe { device.raw.create_query_pool(&ts_info, None) }.vk("vkCreateQueryPool")?;
        let mut timer = GpuTimer {
            device: device.clone(),
            timestamps,
            statistics: None,
            samples: None,
            capacity,
            passes: Vec::new(),
            open: false,
        };
        device.set_name(timestamps, "pass timestamps");
        if device.info.pipeline_statistics {
            let stats_info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::PIPELINE_STATISTICS)
                .pipeline_statistics(vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS)
                .query_count(capacity);
            // SAFETY: as for the timestamp pool.
            let pool = unsafe { device.raw.create_query_pool(&stats_info, None) }.vk("vkCreateQueryPool")?;
            device.set_name(pool, "pass fragment invocations");
            timer.statistics = Some(pool);
        }
        if device.info.occlusion_query_precise {
            let samples_info =
                vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::OCCLUSION).query_count(capacity);
            // SAFETY: as for the timestamp pool.
            let pool =
                unsafe { device.raw.create_query_pool(&samples_info, None) }.vk("vkCreateQueryPool")?;
            device.set_name(pool, "pass samples passed");
            timer.samples = Some(pool);
        }
        Ok(timer)
    }

    /// Starts a frame: resets all queries (recorded into `cmd`, before any pass).
    pub fn reset(&mut self, cmd: vk::CommandBuffer) {
        // SAFETY: cmd is recording and outside any render pass instance.
        unsafe {
            self.device.raw.cmd_reset_query_pool(cmd, self.timestamps, 0, self.capacity * 2);
            for pool in [self.statistics, self.samples].into_iter().flatten() {
                self.device.raw.cmd_reset_query_pool(cmd, pool, 0, self.capacity);
            }
        }
        self.passes.clear();
        self.open = false;
    }

    /// Opens the scope of pass `name`: debug label, start timestamp, statistics query.
    /// Must be called outside a render pass instance (the pass begins its own rendering).
    pub fn begin_pass(&mut self, cmd: vk::CommandBuffer, pass: PassId) -> Result<()> {
        if let (true, Some(open)) = (self.open, self.passes.last()) {
            panic!("pass scopes do not nest: end '{open}' first");
        }
        if self.passes.len() as u32 >= self.capacity {
            return Err(Error::invalid(
                "pass count",
                format!("more than {} timed passes in one frame", self.capacity),
            ));
        }
        let index = self.passes.len() as u32;
        if self.passes.contains(&pass) {
            return Err(Error::invalid("pass", format!("'{pass}' timed twice in one frame")));
        }
        self.passes.push(pass);
        self.open = true;
        self.device.begin_label(cmd, pass.name());
        // SAFETY: cmd is recording; the queries were reset this frame.
        unsafe {
            self.device.raw.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.timestamps,
                index * 2,
            );
            if let Some(pool) = self.statistics {
                self.device.raw.cmd_begin_query(cmd, pool, index, vk::QueryControlFlags::empty());
            }
            if let Some(pool) = self.samples {
                self.device.raw.cmd_begin_query(cmd, pool, index, vk::QueryControlFlags::PRECISE);
            }
        }
        Ok(())
    }

    pub fn end_pass(&mut self, cmd: vk::CommandBuffer) {
        assert!(self.open, "end_pass without begin_pass");
        let index = self.passes.len() as u32 - 1;
        // SAFETY: closes the queries opened in begin_pass on the same command buffer.
        unsafe {
            for pool in [self.statistics, self.samples].into_iter().flatten() {
                self.device.raw.cmd_end_query(cmd, pool, index);
            }
            self.device.raw.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.timestamps,
                index * 2 + 1,
            );
        }
        self.device.end_label(cmd);
        self.open = false;
    }

    /// One count per pass from `pool` (`None` each where the device has no such queries).
    /// `call` names the query in an error (`vkGetQueryPoolResults (...)`).
    fn read_counts(
        &self,
        pool: Option<vk::QueryPool>,
        count: usize,
        call: &'static str,
    ) -> Result<Vec<Option<u64>>> {
        let Some(pool) = pool else { return Ok(vec![None; count]) };
        let mut counts = vec![0u64; count];
        // SAFETY: queries 0..count were begun and ended in the waited-on submission.
        unsafe {
            self.device
                .raw
                .get_query_pool_results(pool, 0, &mut counts, vk::QueryResultFlags::TYPE_64)
                .vk(call)?;
        }
        Ok(counts.into_iter().map(Some).collect())
    }

    /// Results of the last frame, in pass order. Call only after the frame's fence signalled.
    pub fn read(&self) -> Result<Vec<PassTiming>> {
        let count = self.passes.len();
        if count == 0 {
            return Ok(Vec::new());
        }
        let mut ticks = vec![0u64; count * 2];
        // SAFETY: queries 0..2*count were written in the waited-on submission.
        unsafe {
            self.device
                .raw
                .get_query_pool_results(self.timestamps, 0, &mut ticks, vk::QueryResultFlags::TYPE_64)
                .vk("vkGetQueryPoolResults (timestamps)")?;
        }
        let invocations =
            self.read_counts(self.statistics, count, "vkGetQueryPoolResults (pipeline statistics)")?;
        let samples = self.read_counts(self.samples, count, "vkGetQueryPoolResults (occlusion)")?;
        let period = self.device.info.timestamp_period_ns as f64;
        let valid_bits = self.device.info.timestamp_valid_bits;
        Ok(self
            .passes
            .iter()
            .enumerate()
            .map(|(i, pass)| PassTiming {
                name: *pass,
                gpu_ms: ticks_to_ms(ticks[2 * i], ticks[2 * i + 1], valid_bits, period),
                fragment_invocations: invocations[i],
                samples_passed: samples[i],
            })
            .collect())
    }
}

/// Elapsed milliseconds between two raw timestamps, honouring the counter's valid bits
/// (the counter may wrap within its width).
pub fn ticks_to_ms(start: u64, end: u64, valid_bits: u32, period_ns: f64) -> f64 {
    let mask = if valid_bits >= 64 { u64::MAX } else { (1u64 << valid_bits) - 1 };
    let elapsed = (end & mask).wrapping_sub(start & mask) & mask;
    elapsed as f64 * period_ns * 1e-6
}

impl Drop for GpuTimer {
    fn drop(&mut self) {
        // SAFETY: the owning renderer waits for the device before dropping the timer.
        unsafe {
            self.device.raw.destroy_query_pool(self.timestamps, None);
            for pool in [self.statistics, self.samples].into_iter().flatten() {
                self.device.raw.destroy_query_pool(pool, None);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ticks_to_ms;

    #[test]
    fn masks_invalid_bits_and_handles_wrap() {
        assert!((ticks_to_ms(1_000, 3_000_000, 64, 1.0) - 2.999).abs() < 1e-12);
        // Garbage above the valid bits is ignored.
        assert!(
            (ticks_to_ms(0xFF00_0000_0000_0000 | 10, 0xAB00_0000_0000_0000 | 1_000_010, 36, 1.0) - 1.0).abs()
                < 1e-12
        );
        // A 32-bit counter that wrapped between the two reads.
        let ms = ticks_to_ms(0xFFFF_FF00, 0x0000_0100, 32, 2.0);
        assert!((ms - 512.0 * 2.0 * 1e-6).abs() < 1e-12);
    }
}
