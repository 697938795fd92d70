//! The scene's triangles on the GPU: one interleaved vertex buffer, one index buffer, and a
//! draw range per object (objects keep their own albedo).

use ash::vk;
use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::gpu::{Buffer, Device};
use crate::scene::Scene;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

impl Vertex {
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
}

pub struct SceneGeometry {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub draws: Vec<DrawRange>,
    pub triangles: usize,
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
            });
            vertices.extend(
                object
                    .positions
                    .iter()
                    .zip(&object.normals)
                    .map(|(p, n)| Vertex { position: p.to_array(), normal: n.to_array() }),
            );
            indices.extend_from_slice(&object.indices);
        }
        Ok(SceneGeometry {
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
