//! Device probe: the bandwidth of one large buffer-to-buffer copy, timed with timestamps. It is
//! the roofline that the bandwidth model's per-pass GB/s are compared with.

use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::{Buffer, CommandContext, Device, GpuTimer};
use crate::error::Result;
use crate::pass_id::PassId;

/// GB/s (10⁹ bytes per second, read + written) of copying `bytes` between two device-local
/// buffers; the median of `repeats` copies after one untimed warm-up copy.
pub fn copy_gb_per_s(device: &Arc<Device>, bytes: u64, repeats: u32) -> Result<f64> {
    let usage = vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST;
    let src = Buffer::new(device, "copy probe source", bytes, usage, MemoryLocation::GpuOnly)?;
    let dst = Buffer::new(device, "copy probe destination", bytes, usage, MemoryLocation::GpuOnly)?;
    let commands = CommandContext::new(device, "copy probe")?;
    let mut timer = GpuTimer::new(device, 1)?;
    let mut samples = Vec::new();
    for run in 0..=repeats {
        let cmd = commands.begin()?;
        timer.reset(cmd);
        timer.begin_pass(cmd, PassId::CopyProbe)?;
        // SAFETY: both buffers hold `bytes`; the copy is waited on before the next one.
        unsafe {
            device.raw.cmd_copy_buffer(cmd, src.raw, dst.raw, &[vk::BufferCopy::default().size(bytes)])
        };
        timer.end_pass(cmd);
        commands.submit_and_wait()?;
        let ms = timer.read()?[0].gpu_ms;
        if run > 0 && ms > 0.0 {
            samples.push(2.0 * bytes as f64 / (ms * 1e-3) / 1e9);
        }
    }
    Ok(crate::stats::Summary::of(&samples).map_or(0.0, |s| s.median))
}
