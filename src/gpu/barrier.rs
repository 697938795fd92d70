//! Image layout transitions with synchronization2, spelled as "from this use to that use".
//!
//! Each `Use` names the pipeline stage and access that touch the image and the layout it needs,
//! so a barrier reads like the sentence "after the ND pass wrote it, the AO pass samples it".

use ash::vk;

use super::{Device, Image};

#[derive(Clone, Copy, Debug)]
pub struct Use {
    pub stage: vk::PipelineStageFlags2,
    pub access: vk::AccessFlags2,
    pub layout: vk::ImageLayout,
}

impl Use {
    /// Contents are discarded (first use of a target in a frame). Waits for all earlier work
    /// and makes its writes available, so the previous frame's (or pass's) reads and writes of
    /// the image are ordered before the layout transition, without tracking who used it last.
    pub const DISCARD: Use = Use {
        stage: vk::PipelineStageFlags2::ALL_COMMANDS,
        access: vk::AccessFlags2::MEMORY_WRITE,
        layout: vk::ImageLayout::UNDEFINED,
    };
    pub const COLOR_ATTACHMENT: Use = Use {
        stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw()
                | vk::AccessFlags2::COLOR_ATTACHMENT_READ.as_raw(),
        ),
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    };
    pub const DEPTH_ATTACHMENT: Use = Use {
        stage: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
                | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
        ),
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
                | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw(),
        ),
        layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
    };
    /// Read-only depth test (the distant pass's billboards against the front layer's depth).
    pub const DEPTH_TEST_READ: Use = Use {
        stage: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
                | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
        ),
        access: vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ,
        layout: vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL,
    };
    pub const FRAGMENT_SAMPLED: Use = Use {
        stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
        access: vk::AccessFlags2::SHADER_SAMPLED_READ,
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    };
    pub const TRANSFER_SRC: Use = Use {
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_READ,
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
    };
    /// Source and destination of `vkCmdBlitImage` (the viewer's copy to the swapchain).
    pub const BLIT_SRC: Use = Use {
        stage: vk::PipelineStageFlags2::BLIT,
        access: vk::AccessFlags2::TRANSFER_READ,
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
    };
    pub const BLIT_DST: Use = Use {
        stage: vk::PipelineStageFlags2::BLIT,
        access: vk::AccessFlags2::TRANSFER_WRITE,
        layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
    };
    /// A swapchain image just acquired: the submission waits on the acquire semaphore at the
    /// blit stage, so a barrier from this stage chains after the presentation engine's read.
    pub const ACQUIRED: Use = Use {
        stage: vk::PipelineStageFlags2::BLIT,
        access: vk::AccessFlags2::NONE,
        layout: vk::ImageLayout::UNDEFINED,
    };
    /// Handed to the presentation engine (the present waits on a semaphore, not a stage).
    pub const PRESENT: Use = Use {
        stage: vk::PipelineStageFlags2::NONE,
        access: vk::AccessFlags2::NONE,
        layout: vk::ImageLayout::PRESENT_SRC_KHR,
    };
    pub const TRANSFER_DST: Use = Use {
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_WRITE,
        layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
    };
}

/// Accesses that only read: meaningless in a barrier's source scope (only writes need to be
/// made available), so they are dropped there.
const READ_ACCESSES: vk::AccessFlags2 = vk::AccessFlags2::from_raw(
    vk::AccessFlags2::SHADER_SAMPLED_READ.as_raw()
        | vk::AccessFlags2::COLOR_ATTACHMENT_READ.as_raw()
        | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
        | vk::AccessFlags2::TRANSFER_READ.as_raw()
        | vk::AccessFlags2::MEMORY_READ.as_raw(),
);

pub fn image_barrier(image: &Image, from: Use, to: Use) -> vk::ImageMemoryBarrier2<'static> {
    raw_image_barrier(image.raw, image.full_range(), from, to)
}

/// The same for one mip level (the ND-buffer pyramid is built level by level, each read while
/// the next is written).
pub fn image_level_barrier(
    image: &Image,
    level: u32,
    from: Use,
    to: Use,
) -> vk::ImageMemoryBarrier2<'static> {
    raw_image_barrier(image.raw, image.level_range(level), from, to)
}

/// The same for an image this crate does not own (a swapchain's).
pub fn raw_image_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    from: Use,
    to: Use,
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(from.stage)
        .src_access_mask(from.access & !READ_ACCESSES)
        .dst_stage_mask(to.stage)
        .dst_access_mask(to.access)
        .old_layout(from.layout)
        .new_layout(to.layout)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range)
}

/// Records one `vkCmdPipelineBarrier2` for all `barriers` (one call, so the driver can batch).
pub fn transition(device: &Device, cmd: vk::CommandBuffer, barriers: &[vk::ImageMemoryBarrier2<'_>]) {
    if barriers.is_empty() {
        return;
    }
    let dependency = vk::DependencyInfo::default().image_memory_barriers(barriers);
    // SAFETY: cmd is recording; the barriers reference live images.
    unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dependency) };
}
