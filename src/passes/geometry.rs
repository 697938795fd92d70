//! The scene's triangles on the GPU: one interleaved vertex buffer, one index buffer, and a
//! draw range per object (objects keep their own albedo).

use ash::vk;
use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::gpu::pipeline::{Blend, DepthState, GraphicsPipeline, GraphicsPipelineDesc};
use crate::gpu::shaders::{self, Spirv};
use crate::gpu::{Buffer, Device};
use crate::passes::targets::DEPTH_FORMAT;
use crate::scene::Scene;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

impl Vertex {
    pub fn new(position: glam::Vec3, normal: glam::Vec3) -> Self {
        Vertex { position: position.to_array(), normal: normal.to_array() }
    }

    pub const BINDINGS: [vk::VertexInputBindingDescription; 1] = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<Vertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    pub const ATTRIBUTES: [vk::VertexInputAttributeDescription; 2] = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(Vertex, position) as u32,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(Vertex, normal) as u32,
        },
    ];
}

#[derive(Clone, Copy, Debug)]
pub struct DrawRange {
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
    pub albedo: [f32; 4],
    /// An open surface, which the camera may see from behind: drawn into the front layer
    /// without back-face culling (a closed one is culled: it is only ever seen from outside).
    pub two_sided: bool,
}

pub struct SceneGeometry {
    pub vertices: Buffer,
    pub vertex_count: usize,
    /// Host-visible copy source for deformed vertices, made on the first update and reused
    /// for every later frame (no per-frame allocation).
    staging: Option<Buffer>,
    /// A frame is waiting in `staging` to be copied into `vertices`.
    upload_pending: bool,
    pub indices: Buffer,
    pub draws: Vec<DrawRange>,
    pub triangles: usize,
}

/// The vertex stage of an ND layer's pipeline: its shader and the `Vertex` attributes it reads
/// (an attribute the shader does not read draws a validation warning).
pub struct LayerVertexStage {
    pub shader: &'static Spirv,
    pub attributes: &'static [vk::VertexInputAttributeDescription],
}

impl LayerVertexStage {
    /// `glsl/nd_buffer.vert`: view-space normal and linear depth (the ND-buffer's layers).
    pub const NORMAL_AND_DEPTH: LayerVertexStage =
        LayerVertexStage { shader: &shaders::ND_BUFFER_VERT, attributes: &Vertex::ATTRIBUTES };
    /// `glsl/nd_peel.vert`: linear depth only (the peeled layers keep no normal), positions only.
    pub const DEPTH_ONLY: LayerVertexStage =
        LayerVertexStage { shader: &shaders::ND_PEEL_VERT, attributes: Vertex::ATTRIBUTES.split_at(1).0 };
}

/// A pipeline drawing the scene's geometry into ND layers (`nd_buffer`, `nd_peel`):
/// `Vertex`'s layout, triangle lists, and the layers' depth test (the nearest fragment kept,
/// its depth written). `attachments`: each colour attachment's format and write mask.
pub fn layer_pipeline(
    device: &Arc<Device>,
    name: &str,
    (vertex, fragment): (&LayerVertexStage, &Spirv),
    set_layouts: &[vk::DescriptorSetLayout],
    push_constant_bytes: u32,
    cull_mode: vk::CullModeFlags,
    attachments: &[(vk::Format, vk::ColorComponentFlags)],
) -> Result<GraphicsPipeline> {
    let (color_formats, write_masks): (Vec<_>, Vec<_>) = attachments.iter().copied().unzip();
    GraphicsPipeline::new(
        device,
        &GraphicsPipelineDesc {
            name,
            vertex: vertex.shader,
            fragment,
            set_layouts,
            push_constant_bytes,
            vertex_bindings: &Vertex::BINDINGS,
            vertex_attributes: vertex.attributes,
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            cull_mode,
            color_formats: &color_formats,
            blend: Blend::Replace,
            write_masks: &write_masks,
            depth: Some(DepthState::test(DEPTH_FORMAT, vk::CompareOp::LESS, true)),
            fragment_constants: &[],
        },
    )
}

/// The depth attachment of an ND layer's pass: cleared to the far plane and stored (later
/// passes test or sample it).
pub fn layer_depth_attachment(view: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } })
}

/// Geometry may use at most this fraction of device-local memory; the rest is for targets.
const GEOMETRY_MEMORY_FRACTION: u64 = 2;

impl SceneGeometry {
    /// Bytes the scene's vertex and index buffers need.
    pub fn bytes_needed(scene: &Scene) -> u64 {
        scene.vertex_count() as u64 * std::mem::size_of::<Vertex>() as u64
            + scene.triangle_count() as u64 * 12
    }

    pub fn upload(device: &Arc<Device>, scene: &Scene) -> Result<Self> {
        scene.validate()?;
        let needed = Self::bytes_needed(scene);
        let available = device.info.device_local_bytes / GEOMETRY_MEMORY_FRACTION;
        if needed > available
            || scene.vertex_count() > i32::MAX as usize
            || scene.triangle_count() * 3 > u32::MAX as usize
        {
            return Err(Error::SceneTooLarge { needed, available });
        }
        let mut vertices = Vec::with_capacity(scene.vertex_count());
        let mut indices = Vec::with_capacity(scene.triangle_count() * 3);
        let mut draws = Vec::with_capacity(scene.objects.len());
        for object in &scene.objects {
            draws.push(DrawRange {
                first_index: indices.len() as u32,
                index_count: object.indices.len() as u32,
                vertex_offset: vertices.len() as i32,
                albedo: object.albedo.extend(1.0).to_array(),
                two_sided: !object.is_closed(),
            });
            vertices.extend(object.positions.iter().zip(&object.normals).map(|(p, n)| Vertex::new(*p, *n)));
            indices.extend_from_slice(&object.indices);
        }
        Ok(SceneGeometry {
            vertex_count: vertices.len(),
            staging: None,
            upload_pending: false,
            vertices: Buffer::with_data(
                device,
                "scene vertices",
                bytemuck::cast_slice(&vertices),
                vk::BufferUsageFlags::VERTEX_BUFFER,
            )?,
            indices: Buffer::with_data(
                device,
                "scene indices",
                bytemuck::cast_slice(&indices),
                vk::BufferUsageFlags::INDEX_BUFFER,
            )?,
            draws,
            triangles: scene.triangle_count(),
        })
    }
}

impl SceneGeometry {
    /// Stages new vertex data (same count and order as uploaded) for the next frame.
    ///
    /// # Safety
    /// No submitted frame may still be executing: the staging buffer it copies from is
    /// overwritten in place (call it between frames, after the fence).
    pub unsafe fn stage_vertices(&mut self, device: &Arc<Device>, vertices: &[Vertex]) -> Result<()> {
        if vertices.len() != self.vertex_count {
            return Err(Error::invalid(
                "vertices",
                format!("{} given, the scene has {}", vertices.len(), self.vertex_count),
            ));
        }
        if self.staging.is_none() {
            self.staging = Some(Buffer::new(
                device,
                "scene vertices (staging for deformation)",
                self.vertices.size,
                vk::BufferUsageFlags::TRANSFER_SRC,
                gpu_allocator::MemoryLocation::CpuToGpu,
            )?);
        }
        // SAFETY: the caller guarantees no frame (and so no staging copy) is in flight.
        unsafe { self.staging.as_mut().expect("created above").write(0, bytemuck::cast_slice(vertices)) };
        self.upload_pending = true;
        Ok(())
    }

    /// Binds the vertex and index buffers and draws every object once, calling `before_draw`
    /// ahead of each (to bind its pipeline or push its constants), inside a rendering begun by
    /// the caller with a pipeline of `Vertex`'s layout bound.
    pub fn record_draws(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        mut before_draw: impl FnMut(&DrawRange),
    ) {
        // SAFETY: cmd is recording inside a rendering; the buffers outlive the submission
        // (owned by the renderer with this geometry).
        unsafe {
            device.raw.cmd_bind_vertex_buffers(cmd, 0, &[self.vertices.raw], &[0]);
            device.raw.cmd_bind_index_buffer(cmd, self.indices.raw, 0, vk::IndexType::UINT32);
            for draw in &self.draws {
                before_draw(draw);
                device.raw.cmd_draw_indexed(
                    cmd,
                    draw.index_count,
                    1,
                    draw.first_index,
                    draw.vertex_offset,
                    0,
                );
            }
        }
    }

    pub fn upload_is_pending(&self) -> bool {
        self.upload_pending
    }

    /// Records the copy of staged vertices, ordered after the previous frame's vertex reads
    /// and before this frame's. Returns false (and records nothing) when nothing is staged.
    pub fn record_upload(&mut self, device: &Device, cmd: vk::CommandBuffer) -> bool {
        let (true, Some(staging)) = (self.upload_pending, &self.staging) else { return false };
        let barrier = |src_stage, src_access, dst_stage, dst_access| {
            vk::BufferMemoryBarrier2::default()
                .src_stage_mask(src_stage)
                .src_access_mask(src_access)
                .dst_stage_mask(dst_stage)
                .dst_access_mask(dst_access)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .buffer(self.vertices.raw)
                .size(vk::WHOLE_SIZE)
        };
        let before = [barrier(
            vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT,
            vk::AccessFlags2::VERTEX_ATTRIBUTE_READ,
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_WRITE,
        )];
        let after = [barrier(
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_WRITE,
            vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT,
            vk::AccessFlags2::VERTEX_ATTRIBUTE_READ,
        )];
        let region = vk::BufferCopy::default().size(self.vertices.size);
        // SAFETY: cmd is recording; both buffers are live and the same size.
        unsafe {
            device
                .raw
                .cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().buffer_memory_barriers(&before));
            device.raw.cmd_copy_buffer(cmd, staging.raw, self.vertices.raw, &[region]);
            device
                .raw
                .cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().buffer_memory_barriers(&after));
        }
        self.upload_pending = false;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_layout_matches_the_attribute_descriptions() {
        assert_eq!(std::mem::size_of::<Vertex>(), 24);
        assert_eq!(Vertex::ATTRIBUTES[0].offset, 0);
        assert_eq!(Vertex::ATTRIBUTES[1].offset, 12);
    }
}
