//! ND-buffer (paper §4.1): two layers of view-space normal and linear depth per pixel.
//!
//! The front layer keeps the nearest surface whichever way it faces: closed meshes are drawn
//! with back faces culled (the nearest surface is always a front face), open ones without (an
//! open sheet seen from behind turns its normal toward the camera). The back layer culls front
//! faces and keeps the nearest back face, i.e. the hidden far side of the first occluder along
//! each ray (for a sheet seen from behind: the sheet itself). The image-space AO pass samples
//! both, so the occluder behind a visible surface is not missed. The front pass also writes
//! albedo for the deferred combine. The two front pipelines are built with identical layouts
//! (compatible in Vulkan's sense), so the sets and push constants bound once serve both.
//!
//! Both layers share one `R32G32B32A32_UINT` image: the front pass clears it and writes .xy,
//! the back pass loads it and writes .zw (colour write masks), so one fetch reads both layers.

use ash::vk;
use std::sync::Arc;

use crate::error::Result;
use crate::gpu::barrier::{image_barrier, transition, Use};
use crate::gpu::descriptors::DescriptorSetLayout;
use crate::gpu::pipeline::{set_full_viewport, GraphicsPipeline};
use crate::gpu::{shaders, Device};
use crate::pass_id::PassId;
use crate::passes::geometry::{layer_depth_attachment, layer_pipeline, LayerVertexStage, SceneGeometry};
use crate::passes::targets::{FrameTargets, ALBEDO_FORMAT, ND_FORMAT};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NdLayer {
    Front,
    Back,
}

impl NdLayer {
    pub fn pass_id(self) -> PassId {
        match self {
            NdLayer::Front => PassId::NdFront,
            NdLayer::Back => PassId::NdBack,
        }
    }
}

pub struct NdInputs<'a> {
    pub targets: &'a FrameTargets,
    pub geometry: &'a SceneGeometry,
    pub frame_set: vk::DescriptorSet,
}

pub struct NdBufferPass {
    device: Arc<Device>,
    /// Closed surfaces: back faces culled (they are only ever seen from outside).
    front: GraphicsPipeline,
    /// Open surfaces: both facings, a back face's normal turned toward the camera.
    front_two_sided: GraphicsPipeline,
    back: GraphicsPipeline,
}

/// Per-draw push constants of `nd_front.frag`.
const PUSH_BYTES: u32 = 16;

impl NdBufferPass {
    pub fn new(device: &Arc<Device>, frame_layout: &DescriptorSetLayout) -> Result<Self> {
        let set_layouts = [frame_layout.raw];
        let pipeline = |name, fragment, cull_mode, attachments: &[_]| {
            layer_pipeline(
                device,
                name,
                (&LayerVertexStage::NORMAL_AND_DEPTH, fragment),
                &set_layouts,
                PUSH_BYTES,
                cull_mode,
                attachments,
            )
        };
        let front_half = (ND_FORMAT, vk::ColorComponentFlags::R | vk::ColorComponentFlags::G);
        let back_half = (ND_FORMAT, vk::ColorComponentFlags::B | vk::ColorComponentFlags::A);
        let albedo = (ALBEDO_FORMAT, vk::ColorComponentFlags::RGBA);
        let front_pipeline =
            |name, cull_mode| pipeline(name, &shaders::ND_FRONT_FRAG, cull_mode, &[front_half, albedo]);
        let front = front_pipeline("nd_front", vk::CullModeFlags::BACK)?;
        let front_two_sided = front_pipeline("nd_front (two-sided)", vk::CullModeFlags::NONE)?;
        let back = pipeline("nd_back", &shaders::ND_BACK_FRAG, vk::CullModeFlags::FRONT, &[back_half])?;
        Ok(NdBufferPass { device: device.clone(), front, front_two_sided, back })
    }

    pub fn record(&self, cmd: vk::CommandBuffer, layer: NdLayer, inputs: &NdInputs<'_>) {
        let device = &*self.device;
        let targets = inputs.targets;
        let nd = &targets.nd_layers;
        // Front: starts the frame's ND image (cleared; depth 0 reads as "no surface") and albedo.
        // Back: adds its half to what the front pass wrote, so the image is loaded, not cleared.
        let (pipeline, colors, nd_from, nd_load): (_, Vec<_>, _, _) = match layer {
            NdLayer::Front => {
                (&self.front, vec![nd, &targets.albedo], Use::DISCARD, vk::AttachmentLoadOp::CLEAR)
            }
            NdLayer::Back => (&self.back, vec![nd], Use::COLOR_ATTACHMENT, vk::AttachmentLoadOp::LOAD),
        };
        let mut barriers = vec![image_barrier(nd, nd_from, Use::COLOR_ATTACHMENT)];
        if layer == NdLayer::Front {
            barriers.push(image_barrier(&targets.albedo, Use::DISCARD, Use::COLOR_ATTACHMENT));
        }
        // Each layer has its own depth buffer; the front one is kept for the early depth tests
        // of the gtao pass (pixels with a surface) and the distant pass.
        let depth = match layer {
            NdLayer::Front => &targets.depth_front,
            NdLayer::Back => &targets.depth_back,
        };
        barriers.push(image_barrier(depth, Use::DISCARD, Use::DEPTH_ATTACHMENT));
        transition(device, cmd, &barriers);

        let color_attachments: Vec<_> = colors
            .iter()
            .enumerate()
            .map(|(i, image)| {
                vk::RenderingAttachmentInfo::default()
                    .image_view(image.view)
                    .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(if i == 0 { nd_load } else { vk::AttachmentLoadOp::CLEAR })
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .clear_value(vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } })
            })
            .collect();
        // Both kept: the front one for later depth tests, the back one for the peeled layers.
        let depth_attachment = layer_depth_attachment(depth.view);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: targets.extent })
            .layer_count(1)
            .color_attachments(&color_attachments)
            .depth_attachment(&depth_attachment);

        let geometry = inputs.geometry;
        // SAFETY: cmd is recording; all bound objects outlive the submission (owned by the renderer).
        unsafe {
            device.raw.cmd_begin_rendering(cmd, &rendering);
            device.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
            set_full_viewport(device, cmd, targets.extent);
            device.raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                pipeline.layout,
                0,
                &[inputs.frame_set],
                &[],
            );
        }
        let mut bound = pipeline;
        geometry.record_draws(device, cmd, |draw| {
            // The front layer draws open surfaces without culling (same layout, same sets).
            let wanted =
                if layer == NdLayer::Front && draw.two_sided { &self.front_two_sided } else { pipeline };
            // SAFETY: cmd is recording inside the rendering begun above; the pipelines are the
            // pass's own, with the layout the sets and push constants were bound with.
            unsafe {
                if !std::ptr::eq(wanted, bound) {
                    device.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, wanted.raw);
                    bound = wanted;
                }
                device.raw.cmd_push_constants(
                    cmd,
                    pipeline.layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytemuck::bytes_of(&draw.albedo),
                );
            }
        });
        // SAFETY: cmd is recording the rendering begun above.
        unsafe { device.raw.cmd_end_rendering(cmd) };

        // The ND image is complete (and sampled by later passes) only after the back layer. The
        // front layer's depth is only tested from here on (gtao's coverage, the distant
        // billboards).
        let done: Vec<_> = match layer {
            NdLayer::Front => vec![
                image_barrier(&targets.albedo, Use::COLOR_ATTACHMENT, Use::FRAGMENT_SAMPLED),
                image_barrier(&targets.depth_front, Use::DEPTH_ATTACHMENT, Use::DEPTH_TEST_READ),
            ],
            NdLayer::Back => vec![image_barrier(nd, Use::COLOR_ATTACHMENT, Use::FRAGMENT_SAMPLED)],
        };
        transition(device, cmd, &done);
    }
}

/// Decodes one ND texel on the CPU exactly as `glsl/include/nd_encoding.glsl` does:
/// returns (linear view depth, view-space unit normal); depth 0 means no surface.
pub fn decode_texel(depth_bits: u32, packed_normal: u32) -> (f32, glam::Vec3) {
    let snorm = |v: u16| (v as i16 as f32 / 32767.0).clamp(-1.0, 1.0);
    let e = glam::Vec2::new(snorm(packed_normal as u16), snorm((packed_normal >> 16) as u16));
    let mut n = glam::Vec3::new(e.x, e.y, 1.0 - e.x.abs() - e.y.abs());
    if n.z < 0.0 {
        let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
        let wrapped = glam::Vec2::new((1.0 - n.y.abs()) * sign(n.x), (1.0 - n.x.abs()) * sign(n.y));
        n.x = wrapped.x;
        n.y = wrapped.y;
    }
    (f32::from_bits(depth_bits), n.normalize_or_zero())
}

#[cfg(test)]
mod tests {
    use super::decode_texel;
    use glam::Vec3;

    /// CPU copy of the GLSL encoder, to check the decoder inverts it.
    fn encode(n: Vec3) -> u32 {
        let n = n / (n.x.abs() + n.y.abs() + n.z.abs());
        let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
        let e = if n.z >= 0.0 {
            glam::Vec2::new(n.x, n.y)
        } else {
            glam::Vec2::new((1.0 - n.y.abs()) * sign(n.x), (1.0 - n.x.abs()) * sign(n.y))
        };
        let q = |v: f32| ((v.clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16 as u32;
        q(e.x) | (q(e.y) << 16)
    }

    #[test]
    fn octahedral_normals_round_trip_within_snorm16_precision() {
        let mut worst: f32 = 0.0;
        for i in 0..500 {
            let t = i as f32 * 0.618_034;
            let z = 1.0 - 2.0 * ((i as f32 + 0.5) / 500.0);
            let r = (1.0 - z * z).sqrt();
            let n =
                Vec3::new(r * (t * std::f32::consts::TAU).cos(), r * (t * std::f32::consts::TAU).sin(), z);
            let (depth, back) = decode_texel(7.5f32.to_bits(), encode(n));
            assert_eq!(depth, 7.5);
            // Chord length, not angle_between: f32 acos near 1 is far less precise than the encoding.
            worst = worst.max((n - back).length());
        }
        // One snorm16 step is 1/32767 in octahedral space, a few 1e-5 on the sphere.
        assert!(worst < 1e-4, "worst error {worst}");
    }
}
