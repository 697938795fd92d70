//! Copies images back to host memory (output files, tests, screenshots): every requested image
//! in one command buffer with one wait, through a staging buffer that is kept and reused while
//! it is large enough (a frame sequence allocates it once).

use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::barrier::{image_barrier, transition, Use};
use super::{Buffer, CommandContext, Device, Image};
use crate::error::Result;

/// Reads images back. Owns its staging buffer and command buffer.
pub struct Readback {
    device: Arc<Device>,
    staging: Option<Buffer>,
    commands: CommandContext,
}

fn region_bytes(image: &Image, region: vk::Rect2D) -> u64 {
    region.extent.width as u64 * region.extent.height as u64 * image.texel_bytes() as u64
}

impl Readback {
    pub fn new(device: &Arc<Device>) -> Result<Self> {
        Ok(Readback {
            device: device.clone(),
            staging: None,
            commands: CommandContext::new(device, "readback")?,
        })
    }

    /// Reads `region` of each `(image, current use, region)` as tightly packed rows (its top
    /// row first), in one submission; each image is returned to its current use afterwards, so
    /// the renderer's view of it stays true. Must not be called while the GPU still writes the
    /// images (the renderer calls it between frames, after the frame's fence).
    pub fn read(&mut self, images: &[(&Image, Use, vk::Rect2D)]) -> Result<Vec<Vec<u8>>> {
        let level_0: Vec<_> =
            images.iter().map(|&(image, current, region)| (image, current, region, 0)).collect();
        self.read_levels(&level_0)
    }

    /// [`Self::read`] of a mip level each: `(image, current use, region of that level, level)`.
    pub fn read_levels(&mut self, images: &[(&Image, Use, vk::Rect2D, u32)]) -> Result<Vec<Vec<u8>>> {
        let offsets: Vec<u64> = images
            .iter()
            .scan(0u64, |offset, (image, _, region, _)| {
                let start = *offset;
                // Buffer offsets of image copies must be multiples of the texel size; 16 is.
                *offset += region_bytes(image, *region).div_ceil(16) * 16;
                Some(start)
            })
            .collect();
        let total = images
            .last()
            .map_or(0, |(image, _, region, _)| offsets[images.len() - 1] + region_bytes(image, *region));
        if total == 0 {
            return Ok(vec![Vec::new(); images.len()]);
        }
        if self.staging.as_ref().map_or(true, |s| s.size < total) {
            self.staging = Some(Buffer::new(
                &self.device,
                "readback staging",
                total,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?);
        }
        let staging = self.staging.as_ref().expect("allocated above");
        let device = &self.device;
        self.commands.run_once(|cmd| {
            let to_copy: Vec<_> = images
                .iter()
                .map(|(image, current, _, _)| image_barrier(image, *current, Use::TRANSFER_SRC))
                .collect();
            transition(device, cmd, &to_copy);
            for ((image, _, area, level), offset) in images.iter().zip(&offsets) {
                let region = vk::BufferImageCopy::default()
                    .buffer_offset(*offset)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default()
                            .aspect_mask(image.aspect)
                            .mip_level(*level)
                            .layer_count(1),
                    )
                    .image_offset(vk::Offset3D { x: area.offset.x, y: area.offset.y, z: 0 })
                    .image_extent(vk::Extent3D {
                        width: area.extent.width,
                        height: area.extent.height,
                        depth: 1,
                    });
                // SAFETY: the staging buffer holds every image at its offset; each image is in
                // TRANSFER_SRC_OPTIMAL after the barrier above.
                unsafe {
                    device.raw.cmd_copy_image_to_buffer(
                        cmd,
                        image.raw,
                        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                        staging.raw,
                        &[region],
                    );
                }
            }
            // The copies' writes must be made visible to host reads, and the images handed back.
            let to_host = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COPY)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                .dst_access_mask(vk::AccessFlags2::HOST_READ)];
            let back: Vec<_> = images
                .iter()
                .map(|(image, current, _, _)| image_barrier(image, Use::TRANSFER_SRC, *current))
                .collect();
            let dependency =
                vk::DependencyInfo::default().memory_barriers(&to_host).image_memory_barriers(&back);
            // SAFETY: cmd is recording, outside any render pass instance.
            unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dependency) };
        })?;
        let mapped = staging.mapped();
        Ok(images
            .iter()
            .zip(&offsets)
            .map(|((image, _, region, _), offset)| {
                let start = *offset as usize;
                mapped[start..start + region_bytes(image, *region) as usize].to_vec()
            })
            .collect())
    }
}

/// Reads one image (a one-off readback; frames use [`Readback`] to read many at once).
pub fn read_image(device: &Arc<Device>, image: &Image, current: Use) -> Result<Vec<u8>> {
    let mut readback = Readback::new(device)?;
    Ok(readback.read(&[(image, current, image.rect())])?.pop().expect("one image read"))
}

/// Reads one mip level of an image (all of it).
pub fn read_image_level(device: &Arc<Device>, image: &Image, level: u32, current: Use) -> Result<Vec<u8>> {
    let mut readback = Readback::new(device)?;
    let region = vk::Rect2D { offset: vk::Offset2D::default(), extent: image.level_extent(level) };
    Ok(readback.read_levels(&[(image, current, region, level)])?.pop().expect("one level read"))
}
