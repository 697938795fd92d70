//! Graphics pipelines for dynamic rendering (no render-pass objects), from embedded SPIR-V.

use ash::vk;
use std::sync::Arc;

use super::shaders::Spirv;
use super::Device;
use crate::error::{Result, VkResultExt};

/// How colour output meets what is already in the attachment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    Replace,
    /// `dst += src`: the distant pass accumulates sphere occlusion this way (paper §5).
    Additive,
    /// `dst |= src` (integer attachments, the device's `logicOp` feature): the distant pass
    /// merges visibility bitmasks this way (the union of occluders, paper §8.2).
    LogicOr,
}

pub struct GraphicsPipelineDesc<'a> {
    pub name: &'a str,
    pub vertex: &'a Spirv,
    pub fragment: &'a Spirv,
    pub set_layouts: &'a [vk::DescriptorSetLayout],
    /// Bytes of push constants visible to both stages (0 for none).
    pub push_constant_bytes: u32,
    pub vertex_bindings: &'a [vk::VertexInputBindingDescription],
    pub vertex_attributes: &'a [vk::VertexInputAttributeDescription],
    pub topology: vk::PrimitiveTopology,
    pub cull_mode: vk::CullModeFlags,
    pub color_formats: &'a [vk::Format],
    pub blend: Blend,
    /// Per colour attachment; empty means all channels of every attachment.
    pub write_masks: &'a [vk::ColorComponentFlags],
    pub depth: Option<DepthState>,
    /// The fragment shader's specialisation constants: entry i sets `constant_id = i` (32 bits
    /// each; a GLSL `bool` reads 0 as false). A branch on one is compiled out of the pipeline,
    /// where a push constant's costs its code in every fragment on a software rasteriser.
    pub fragment_constants: &'a [u32],
}

/// Depth attachment format and test of a pipeline.
#[derive(Clone, Copy, Debug)]
pub struct DepthState {
    pub format: vk::Format,
    pub compare: vk::CompareOp,
    pub write: bool,
    /// The compare op is dynamic state, set per draw (`cmd_set_depth_compare_op`, core in
    /// Vulkan 1.3); `compare` is then only a placeholder.
    pub compare_per_draw: bool,
    /// Fragment depth is clamped to the viewport's depth range instead of primitives being
    /// clipped at the near and far planes (the `depthClamp` feature: `DeviceInfo::depth_clamp`).
    pub clamp: bool,
}

impl DepthState {
    /// A fixed test, no clamping.
    pub const fn test(format: vk::Format, compare: vk::CompareOp, write: bool) -> Self {
        DepthState { format, compare, write, compare_per_draw: false, clamp: false }
    }
}

pub struct GraphicsPipeline {
    device: Arc<Device>,
    pub raw: vk::Pipeline,
    pub layout: vk::PipelineLayout,
}

struct ShaderModule<'d> {
    device: &'d Device,
    raw: vk::ShaderModule,
}

impl<'d> ShaderModule<'d> {
    fn new(device: &'d Device, spirv: &Spirv) -> Result<Self> {
        let info = vk::ShaderModuleCreateInfo::default().code(spirv.words());
        // SAFETY: the words are SPIR-V produced by shaderc at build time.
        let raw = unsafe { device.raw.create_shader_module(&info, None) }.vk("vkCreateShaderModule")?;
        device.set_name(raw, spirv.name);
        Ok(ShaderModule { device, raw })
    }
}

impl Drop for ShaderModule<'_> {
    fn drop(&mut self) {
        // SAFETY: modules are only needed until the pipeline is created.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}

impl GraphicsPipeline {
    pub fn new(device: &Arc<Device>, desc: &GraphicsPipelineDesc<'_>) -> Result<Self> {
        let push_ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(desc.push_constant_bytes)];
        let layout_info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(desc.set_layouts)
            .push_constant_ranges(if desc.push_constant_bytes > 0 { &push_ranges } else { &[] });
        // SAFETY: created on a live device; destroyed in Drop (also when pipeline creation fails).
        let layout =
            unsafe { device.raw.create_pipeline_layout(&layout_info, None) }.vk("vkCreatePipelineLayout")?;
        let mut pipeline = GraphicsPipeline { device: device.clone(), raw: vk::Pipeline::null(), layout };
        device.set_name(layout, &format!("{} layout", desc.name));

        let vertex = ShaderModule::new(device, desc.vertex)?;
        let fragment = ShaderModule::new(device, desc.fragment)?;
        let constant_entries: Vec<vk::SpecializationMapEntry> = (0..desc.fragment_constants.len() as u32)
            .map(|i| vk::SpecializationMapEntry { constant_id: i, offset: 4 * i, size: 4 })
            .collect();
        let constant_bytes: &[u8] = bytemuck::cast_slice(desc.fragment_constants);
        let specialization =
            vk::SpecializationInfo::default().map_entries(&constant_entries).data(constant_bytes);
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex.raw)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment.raw)
                .name(c"main")
                .specialization_info(&specialization),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(desc.vertex_bindings)
            .vertex_attribute_descriptions(desc.vertex_attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        // The projection flips y (Vulkan clip space is y-down), so a triangle that is
        // counter-clockwise in a y-up world seen from outside stays counter-clockwise on screen.
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .depth_clamp_enable(desc.depth.is_some_and(|d| d.clamp))
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull_mode)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth.is_some())
            .depth_write_enable(desc.depth.is_some_and(|d| d.write))
            .depth_compare_op(desc.depth.map_or(vk::CompareOp::ALWAYS, |d| d.compare));
        let attachment_blend = match desc.blend {
            Blend::Replace | Blend::LogicOr => vk::PipelineColorBlendAttachmentState::default()
                .color_write_mask(vk::ColorComponentFlags::RGBA),
            Blend::Additive => vk::PipelineColorBlendAttachmentState::default()
                .blend_enable(true)
                .src_color_blend_factor(vk::BlendFactor::ONE)
                .dst_color_blend_factor(vk::BlendFactor::ONE)
                .color_blend_op(vk::BlendOp::ADD)
                .src_alpha_blend_factor(vk::BlendFactor::ONE)
                .dst_alpha_blend_factor(vk::BlendFactor::ONE)
                .alpha_blend_op(vk::BlendOp::ADD)
                .color_write_mask(vk::ColorComponentFlags::RGBA),
        };
        let blends: Vec<_> = (0..desc.color_formats.len())
            .map(|i| {
                let mask = desc.write_masks.get(i).copied().unwrap_or(vk::ColorComponentFlags::RGBA);
                attachment_blend.color_write_mask(mask)
            })
            .collect();
        let color_blend = vk::PipelineColorBlendStateCreateInfo::default()
            .logic_op_enable(desc.blend == Blend::LogicOr)
            .logic_op(vk::LogicOp::OR)
            .attachments(&blends);
        let mut dynamic_states = vec![vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        if desc.depth.is_some_and(|d| d.compare_per_draw) {
            dynamic_states.push(vk::DynamicState::DEPTH_COMPARE_OP);
        }
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(desc.color_formats)
            .depth_attachment_format(desc.depth.map_or(vk::Format::UNDEFINED, |d| d.format));

        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&color_blend)
            .dynamic_state(&dynamic)
            .layout(layout)
            .push_next(&mut rendering);
        // SAFETY: every pointer in `info` refers to locals alive for the call.
        let created =
            unsafe { device.raw.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
        pipeline.raw = created.map_err(|(_, result)| result).vk("vkCreateGraphicsPipelines")?[0];
        device.set_name(pipeline.raw, desc.name);
        Ok(pipeline)
    }
}

impl Drop for GraphicsPipeline {
    fn drop(&mut self) {
        // SAFETY: owners wait for the GPU before dropping; destroying a null pipeline is a no-op.
        unsafe {
            self.device.raw.destroy_pipeline(self.raw, None);
            self.device.raw.destroy_pipeline_layout(self.layout, None);
        }
    }
}

/// Sets a full-target viewport and scissor (both are dynamic state in every pipeline).
pub fn set_full_viewport(device: &Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    set_viewport_and_scissor(device, cmd, extent, vk::Rect2D { offset: vk::Offset2D::default(), extent });
}

/// A viewport over the whole `extent` with `scissor` limiting the pixels drawn.
pub fn set_viewport_and_scissor(
    device: &Device,
    cmd: vk::CommandBuffer,
    extent: vk::Extent2D,
    scissor: vk::Rect2D,
) {
    set_scaled_viewport(device, cmd, extent, 1, scissor);
}

/// The blocks of a pass at 1/`factor` of the full resolution that cover `region` of the full
/// frame (one per `factor`×`factor` block, partial blocks at its edges included).
pub fn reduced_region(region: vk::Rect2D, factor: u32) -> vk::Rect2D {
    let factor = factor.max(1) as i32;
    let (x0, y0) = (region.offset.x.div_euclid(factor), region.offset.y.div_euclid(factor));
    let x1 = (region.offset.x + region.extent.width as i32 + factor - 1).div_euclid(factor);
    let y1 = (region.offset.y + region.extent.height as i32 + factor - 1).div_euclid(factor);
    vk::Rect2D {
        offset: vk::Offset2D { x: x0, y: y0 },
        extent: vk::Extent2D { width: (x1 - x0) as u32, height: (y1 - y0) as u32 },
    }
}

/// The viewport of a pass at 1/`factor` of `full`'s resolution, in the top-left corner of its
/// target: the full frame's clip space maps onto `full / factor` pixels (fractional where the
/// size does not divide), and the scissor covers the blocks of `region` (the picture). For an
/// even factor it is shifted by −1/(2·factor) pixel, so that reduced pixel i's centre is
/// exactly the centre of full-resolution pixel i·factor + factor/2, the receiver it stands for
/// (`glsl/include/distant_receiver.glsl`): what the rasteriser covers is what is evaluated.
pub fn set_scaled_viewport(
    device: &Device,
    cmd: vk::CommandBuffer,
    full: vk::Extent2D,
    factor: u32,
    region: vk::Rect2D,
) {
    let factor = factor.max(1);
    let shift = if factor > 1 { -0.5 / factor as f32 } else { 0.0 };
    let viewport = vk::Viewport {
        x: shift,
        y: shift,
        width: full.width as f32 / factor as f32,
        height: full.height as f32 / factor as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    let scissor = reduced_region(region, factor);
    // SAFETY: cmd is recording.
    unsafe {
        device.raw.cmd_set_viewport(cmd, 0, &[viewport]);
        device.raw.cmd_set_scissor(cmd, 0, &[scissor]);
    }
}
