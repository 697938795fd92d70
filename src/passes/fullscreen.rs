//! Shared pipeline and recording of a full-screen pass: one triangle, no vertex buffer, its
//! colour targets.

use ash::vk;
use std::sync::Arc;

use crate::error::Result;
use crate::gpu::barrier::{image_barrier, transition, Use};
use crate::gpu::pipeline::{
    set_viewport_and_scissor, Blend, DepthState, GraphicsPipeline, GraphicsPipelineDesc,
};
use crate::gpu::shaders::{self, Spirv};
use crate::gpu::{Device, Image};
use crate::passes::targets::DEPTH_FORMAT;

pub struct FullscreenTarget<'a> {
    /// The colour attachments, in the fragment shader's output order (all the same size).
    pub images: &'a [&'a Image],
    /// `None`: every pixel is written, so the old contents are not even loaded.
    pub clear: Option<vk::ClearColorValue>,
    /// The pixels shaded: the picture (`FrameTargets::visible`), the whole target, or the
    /// top-left blocks of a reduced-resolution pass. The viewport is the whole target either
    /// way, so `gl_FragCoord` is a pixel of the target; the rest of it is left untouched.
    pub area: vk::Rect2D,
    /// The front layer's depth buffer (`FrameTargets::depth_front`, in `Use::DEPTH_TEST_READ`),
    /// for a pipeline made with [`COVERAGE_TEST`]: only pixels where a surface was drawn are
    /// shaded, the others keep `clear`. The rasteriser's early depth test drops them before
    /// the fragment shader runs, which an early return in the shader does not do on a SIMD
    /// rasteriser (its loops still run once for a group of background pixels).
    pub coverage: Option<&'a Image>,
}

/// The depth test of a full-screen pass that shades only pixels with a surface: the triangle
/// lies at the far plane (depth 1, fullscreen.vert), and the front layer's depth buffer holds
/// 1 where nothing was drawn, less where a surface was.
pub const COVERAGE_TEST: DepthState = DepthState::test(DEPTH_FORMAT, vk::CompareOp::GREATER, false);

/// What a local-term target is cleared to under [`COVERAGE_TEST`]: accessibility 1, fully
/// open, the value the local passes give a pixel without a surface.
pub const FULLY_OPEN: vk::ClearColorValue = vk::ClearColorValue { float32: [1.0; 4] };

/// What a distant-term target is cleared to under [`COVERAGE_TEST`]: occlusion 0, the value the
/// distant passes give a pixel without a surface.
pub const NO_OCCLUSION: vk::ClearColorValue = vk::ClearColorValue { float32: [0.0; 4] };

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
    let attachments = FullscreenViews {
        views: &views,
        extent: images[0].extent,
        clear: target.clear,
        area: target.area,
        coverage: target.coverage.map(|depth| depth.view),
    };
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
    /// As in [`FullscreenTarget`].
    pub coverage: Option<vk::ImageView>,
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
    let FullscreenViews { views, extent, clear, area, coverage } = attachments;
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
    let depth_attachment = coverage.map(|view| {
        vk::RenderingAttachmentInfo::default()
            .image_view(view)
            .image_layout(vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::LOAD)
            .store_op(vk::AttachmentStoreOp::NONE)
    });
    let mut rendering =
        vk::RenderingInfo::default().render_area(area).layer_count(1).color_attachments(&attachments);
    if let Some(depth) = depth_attachment.as_ref() {
        rendering = rendering.depth_attachment(depth);
    }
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
        None,
    )
}

/// [`fullscreen_pipeline`] with the fragment shader's specialisation constants
/// (`GraphicsPipelineDesc::fragment_constants`) and a depth test (such as [`COVERAGE_TEST`]).
#[allow(clippy::too_many_arguments)] // the pipeline description's fields, one each
pub fn fullscreen_pipeline_specialized(
    device: &Arc<Device>,
    name: &str,
    fragment: &'static Spirv,
    set_layouts: &[vk::DescriptorSetLayout],
    push_constant_bytes: u32,
    color_formats: &[vk::Format],
    fragment_constants: &[u32],
    depth: Option<DepthState>,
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
            depth,
            fragment_constants,
        },
    )
}
