//! Shared pipeline and recording of a full-screen pass: one triangle, no vertex buffer, its
//! colour targets.

use ash::vk;
use std::sync::Arc;

use crate::error::Result;
use crate::gpu::barrier::{image_barrier, transition, Use};
use crate::gpu::pipeline::{set_viewport_and_scissor, Blend, GraphicsPipeline, GraphicsPipelineDesc};
use crate::gpu::shaders::{self, Spirv};
use crate::gpu::{Device, Image};

pub struct FullscreenTarget<'a> {
    /// The colour attachments, in the fragment shader's output order (all the same size).
    pub images: &'a [&'a Image],
    /// `None`: every pixel is written, so the old contents are not even loaded.
    pub clear: Option<vk::ClearColorValue>,
    /// The pixels shaded: the picture (`FrameTargets::visible`), the whole target, or the
    /// top-left blocks of a reduced-resolution pass. The viewport is the whole target either
    /// way, so `gl_FragCoord` is a pixel of the target; the rest of it is left untouched.
    pub area: vk::Rect2D,
}

/// Records: targets → colour attachments, one full-screen triangle over `target.area`,
/// targets → sampled.
pub fn record_fullscreen(
    device: &Device,
    cmd: vk::CommandBuffer,
    pipeline: &GraphicsPipeline,
    sets: &[vk::DescriptorSet],
    push_constants: &[u8],
    target: FullscreenTarget<'_>,
) {
    let images = target.images;
    let to_attachment: Vec<_> =
        images.iter().map(|i| image_barrier(i, Use::DISCARD, Use::COLOR_ATTACHMENT)).collect();
    transition(device, cmd, &to_attachment);
    let views: Vec<_> = images.iter().map(|image| image.view).collect();
    let attachments =
        FullscreenViews { views: &views, extent: images[0].extent, clear: target.clear, area: target.area };
    draw_fullscreen(device, cmd, pipeline, sets, push_constants, attachments);
    let to_sampled: Vec<_> =
        images.iter().map(|i| image_barrier(i, Use::COLOR_ATTACHMENT, Use::FRAGMENT_SAMPLED)).collect();
    transition(device, cmd, &to_sampled);
}

/// Colour attachments given as views, for targets that are not a whole image (one mip level).
pub struct FullscreenViews<'a> {
    /// In the fragment shader's output order, all of size `extent`, in the attachment layout.
    pub views: &'a [vk::ImageView],
    pub extent: vk::Extent2D,
    /// As in [`FullscreenTarget`].
    pub clear: Option<vk::ClearColorValue>,
    pub area: vk::Rect2D,
}

/// The draw of [`record_fullscreen`], without its barriers.
pub fn draw_fullscreen(
    device: &Device,
    cmd: vk::CommandBuffer,
    pipeline: &GraphicsPipeline,
    sets: &[vk::DescriptorSet],
    push_constants: &[u8],
    attachments: FullscreenViews<'_>,
) {
    let FullscreenViews { views, extent, clear, area } = attachments;
    let (load_op, clear) = match clear {
        Some(color) => (vk::AttachmentLoadOp::CLEAR, vk::ClearValue { color }),
        None => (vk::AttachmentLoadOp::DONT_CARE, vk::ClearValue::default()),
    };
    let attachments: Vec<_> = views
        .iter()
        .map(|&view| {
            vk::RenderingAttachmentInfo::default()
                .image_view(view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(load_op)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(clear)
        })
        .collect();
    let rendering =
        vk::RenderingInfo::default().render_area(area).layer_count(1).color_attachments(&attachments);
    // SAFETY: cmd is recording; pipeline, sets and image outlive the submission.
    unsafe {
        device.raw.cmd_begin_rendering(cmd, &rendering);
        device.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
        set_viewport_and_scissor(device, cmd, extent, area);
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
}

/// The pipeline of a full-screen pass: the shared full-screen-triangle vertex shader, no vertex
/// input, no culling, no depth, colour written as is to `color_formats`.
pub fn fullscreen_pipeline(
    device: &Arc<Device>,
    name: &str,
    fragment: &'static Spirv,
    set_layouts: &[vk::DescriptorSetLayout],
    push_constant_bytes: u32,
    color_formats: &[vk::Format],
) -> Result<GraphicsPipeline> {
    fullscreen_pipeline_specialized(
        device,
        name,
        fragment,
        set_layouts,
        push_constant_bytes,
        color_formats,
        &[],
    )
}

/// [`fullscreen_pipeline`] with the fragment shader's specialisation constants
/// (`GraphicsPipelineDesc::fragment_constants`).
pub fn fullscreen_pipeline_specialized(
    device: &Arc<Device>,
    name: &str,
    fragment: &'static Spirv,
    set_layouts: &[vk::DescriptorSetLayout],
    push_constant_bytes: u32,
    color_formats: &[vk::Format],
    fragment_constants: &[u32],
) -> Result<GraphicsPipeline> {
    GraphicsPipeline::new(
        device,
        &GraphicsPipelineDesc {
            name,
            vertex: &shaders::FULLSCREEN_VERT,
            fragment,
            set_layouts,
            push_constant_bytes,
            vertex_bindings: &[],
            vertex_attributes: &[],
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            cull_mode: vk::CullModeFlags::NONE,
            color_formats,
            blend: Blend::Replace,
            write_masks: &[],
            depth: None,
            fragment_constants,
        },
    )
}
