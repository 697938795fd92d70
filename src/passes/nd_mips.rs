//! ND-buffer pyramid pass (paper §8): mip levels 1..=4 of the ND-buffer, each made of one of
//! the four texels below it (on a rotated grid, preferring covered texels), so far samples of
//! the local term can read a texel whose footprint matches the area they stand for. One
//! full-screen draw per level, each reading the level below. See `glsl/nd_mips.frag`.

use ash::vk;
use std::sync::Arc;

use super::fullscreen::{draw_fullscreen, fullscreen_pipeline, FullscreenViews};
use crate::error::Result;
use crate::gpu::barrier::{image_level_barrier, transition, Use};
use crate::gpu::descriptors::{DescriptorBindings, DescriptorSetLayout, Sampler};
use crate::gpu::pipeline::GraphicsPipeline;
use crate::gpu::{shaders, Device};
use crate::passes::targets::{FrameTargets, ND_FORMAT};
use crate::shader_interface::BINDING_ND_MIPS_SOURCE;

pub struct NdMipsPass {
    device: Arc<Device>,
    pipeline: GraphicsPipeline,
    /// One set per level: its source is the level below (level 0, the ND-buffer, for level 1).
    levels: Vec<DescriptorBindings>,
    _sampler: Sampler,
}

impl NdMipsPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
    ) -> Result<Self> {
        let sampler = Sampler::nearest_clamp(device, "nd_mips nearest sampler")?;
        let nd = &targets.nd_layers;
        let levels = (0..nd.levels() - 1)
            .map(|below| {
                let source = [(BINDING_ND_MIPS_SOURCE, nd.level_view(below))];
                DescriptorBindings::sampled_images(device, &format!("nd_mip{}", below + 1), &source, &sampler)
            })
            .collect::<Result<Vec<_>>>()?;
        let pipeline = fullscreen_pipeline(
            device,
            "nd_mips",
            &shaders::ND_MIPS_FRAG,
            &[frame_layout.raw, levels[0].layout.raw],
            0,
            &[ND_FORMAT],
        )?;
        Ok(NdMipsPass { device: device.clone(), pipeline, levels, _sampler: sampler })
    }

    /// Builds every level from the ND-buffer of this frame, level by level. Each level goes
    /// to the attachment layout alone while the one below is sampled, and is left sampled; one
    /// barrier call between two levels hands the one just written over to sampling and the
    /// next one to the attachment.
    pub fn record(&self, cmd: vk::CommandBuffer, targets: &FrameTargets, frame_set: vk::DescriptorSet) {
        let nd = &targets.nd_layers;
        let to_attachment = |level| image_level_barrier(nd, level, Use::DISCARD, Use::COLOR_ATTACHMENT);
        let to_sampled = |level| image_level_barrier(nd, level, Use::COLOR_ATTACHMENT, Use::FRAGMENT_SAMPLED);
        let last = self.levels.len() as u32;
        for (level, bindings) in (1u32..).zip(&self.levels) {
            if level == 1 {
                transition(&self.device, cmd, &[to_attachment(1)]);
            }
            let extent = nd.level_extent(level);
            let area = vk::Rect2D { offset: vk::Offset2D::default(), extent };
            let attachments =
                FullscreenViews { views: &[nd.level_view(level)], extent, clear: None, area, coverage: None };
            draw_fullscreen(&self.device, cmd, &self.pipeline, &[frame_set, bindings.set], &[], attachments);
            if level < last {
                transition(&self.device, cmd, &[to_sampled(level), to_attachment(level + 1)]);
            } else {
                transition(&self.device, cmd, &[to_sampled(level)]);
            }
        }
    }
}
