//! Copies an image back to host memory (for output files and tests).

use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::barrier::{image_barrier, transition, Use};
use super::{Buffer, CommandContext, Device, Image};
use crate::error::Result;

/// Reads `image`, currently in state `current`, as tightly packed rows (row 0 first); the image
/// is returned to `current` afterwards so the renderer's view of it stays true.
pub fn read_image(device: &Arc<Device>, image: &Image, current: Use) -> Result<Vec<u8>> {
    let bytes = image.extent.width as u64 * image.extent.height as u64 * image.texel_bytes() as u64;
    let staging =
        Buffer::new(device, "readback", bytes, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)?;
    let commands = CommandContext::new(device, "readback")?;
    commands.run_once(|cmd| {
        transition(device, cmd, &[image_barrier(image, current, Use::TRANSFER_SRC)]);
        let region = vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).layer_count(1))
            .image_extent(vk::Extent3D { width: image.extent.width, height: image.extent.height, depth: 1 });
        // SAFETY: the buffer holds the whole image; the image is in TRANSFER_SRC_OPTIMAL.
        unsafe {
            device.raw.cmd_copy_image_to_buffer(
                cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                staging.raw,
                &[region],
            );
        }
        // The copy's writes must be made visible to host reads, and the image handed back.
        let to_host = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
        let back = [image_barrier(image, Use::TRANSFER_SRC, current)];
        let dependency = vk::DependencyInfo::default().memory_barriers(&to_host).image_memory_barriers(&back);
        unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dependency) };
    })?;
    Ok(staging.mapped().to_vec())
}
