//! Shared recording of a full-screen pass: one triangle, no vertex buffer, one colour target.

use ash::vk;

use crate::gpu::barrier::{image_barrier, transition, Use};
use crate::gpu::pipeline::{set_full_viewport, GraphicsPipeline};
use crate::gpu::{Device, Image};

pub struct FullscreenTarget<'a> {
    pub image: &'a Image,
    /// `None`: every pixel is written, so the old contents are not even loaded.
    pub clear: Option<vk::ClearColorValue>,
}

/// Records: target → colour attachment, one full-screen triangle, target → sampled.
pub fn record_fullscreen(
    device: &Device,
    cmd: vk::CommandBuffer,
    pipeline: &GraphicsPipeline,
    sets: &[vk::DescriptorSet],
    push_constants: &[u8],
    target: FullscreenTarget<'_>,
) {
    let image = target.image;
    transition(device, cmd, &[image_barrier(image, Use::DISCARD, Use::COLOR_ATTACHMENT)]);
    let (load_op, clear) = match target.clear {
        Some(color) => (vk::AttachmentLoadOp::CLEAR, vk::ClearValue { color }),
        None => (vk::AttachmentLoadOp::DONT_CARE, vk::ClearValue::default()),
    };
    let attachments = [vk::RenderingAttachmentInfo::default()
        .image_view(image.view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(load_op)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(clear)];
    let rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: image.extent })
        .layer_count(1)
        .color_attachments(&attachments);
    // SAFETY: cmd is recording; pipeline, sets and image outlive the submission.
    unsafe {
        device.raw.cmd_begin_rendering(cmd, &rendering);
        device.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
        set_full_viewport(device, cmd, image.extent);
        device.raw.cmd_bind_descriptor_sets(
            cmd,
            vk::PipelineBindPoint::GRAPHICS,
            pipeline.layout,
            0,
            sets,
            &[],
        );
        if !push_constants.is_empty() {
            device.raw.cmd_push_constants(
                cmd,
                pipeline.layout,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                push_constants,
            );
        }
        device.raw.cmd_draw(cmd, 3, 1, 0, 0);
        device.raw.cmd_end_rendering(cmd);
    }
    transition(device, cmd, &[image_barrier(image, Use::COLOR_ATTACHMENT, Use::FRAGMENT_SAMPLED)]);
}
