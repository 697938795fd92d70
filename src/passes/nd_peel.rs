//! The peeled pair of layers (depth peeling, Everitt 2001): behind the solid that the front
//! and back ND layers bound along each ray, the next one: the linear depth of its nearest
//! front face (.x of `nd_peel`) and of the nearest back face behind that (.y). Molecules need
//! it: the atoms that occlude a receiver just beside a front atom's silhouette are hidden
//! behind that atom, between its back face and the receiver, where neither of the first two
//! layers sees them. Only gtao reads it (`--gtao-peel on`).
//!
//! Two geometry passes, each dropping the fragments at or in front of a depth it samples: the
//! front faces against the back layer's depth buffer, then the back faces against the peeled
//! front faces' own (`depth_peel`). The second pass tests its depth in `depth_back`, which the
//! first has finished reading.

use ash::vk;
use std::sync::Arc;

use crate::error::Result;
use crate::gpu::barrier::{image_barrier, transition, Use};
use crate::gpu::descriptors::{DescriptorBindings, DescriptorSetLayout, Sampler};
use crate::gpu::pipeline::{set_full_viewport, GraphicsPipeline};
use crate::gpu::{shaders, Device, Image};
use crate::passes::geometry::{layer_depth_attachment, layer_pipeline, LayerVertexStage, SceneGeometry};
use crate::passes::targets::{FrameTargets, ND_PEEL_FORMAT};
use crate::shader_interface::BINDING_ND_PEEL_DEPTH;

pub struct NdPeelPass {
    device: Arc<Device>,
    /// Front faces behind the back layer (back faces culled).
    front: GraphicsPipeline,
    /// Back faces behind the peeled front faces (front faces culled).
    back: GraphicsPipeline,
    /// Samples `depth_back` (the front pass).
    behind_back_layer: DescriptorBindings,
    /// Samples `depth_peel` (the back pass).
    behind_peeled_front: DescriptorBindings,
    _sampler: Sampler,
}

impl NdPeelPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
    ) -> Result<Self> {
        let sampler = Sampler::nearest_clamp(device, "nd_peel nearest sampler")?;
        let bindings = |name: &str, depth: &Image| {
            DescriptorBindings::sampled_images(device, name, &[(BINDING_ND_PEEL_DEPTH, depth.view)], &sampler)
        };
        let behind_back_layer = bindings("nd_peel (front faces)", &targets.depth_back)?;
        let behind_peeled_front = bindings("nd_peel (back faces)", &targets.depth_peel)?;
        let set_layouts = [frame_layout.raw, behind_back_layer.layout.raw];
        let pipeline = |name, fragment, cull_mode, write_mask| {
            layer_pipeline(
                device,
                name,
                (&LayerVertexStage::DEPTH_ONLY, fragment),
                &set_layouts,
                0,
                cull_mode,
                &[(ND_PEEL_FORMAT, write_mask)],
            )
        };
        let (front_depth, back_depth) = (vk::ColorComponentFlags::R, vk::ColorComponentFlags::G);
        let front =
            pipeline("nd_peel front", &shaders::ND_PEEL_FRONT_FRAG, vk::CullModeFlags::BACK, front_depth)?;
        let back =
            pipeline("nd_peel back", &shaders::ND_PEEL_BACK_FRAG, vk::CullModeFlags::FRONT, back_depth)?;
        Ok(NdPeelPass {
            device: device.clone(),
            front,
            back,
            behind_back_layer,
            behind_peeled_front,
            _sampler: sampler,
        })
    }

    /// Records both peeled layers into `nd_peel`, after the ND pass's back layer (whose depth
    /// buffer it reads), leaving `nd_peel` sampled.
    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        targets: &FrameTargets,
        geometry: &SceneGeometry,
        frame_set: vk::DescriptorSet,
    ) {
        let device = &*self.device;
        let peel = &targets.nd_peel;
        transition(
            device,
            cmd,
            &[
                image_barrier(peel, Use::DISCARD, Use::COLOR_ATTACHMENT),
                image_barrier(&targets.depth_back, Use::DEPTH_ATTACHMENT, Use::FRAGMENT_SAMPLED),
                image_barrier(&targets.depth_peel, Use::DISCARD, Use::DEPTH_ATTACHMENT),
            ],
        );
        let front =
            Layer { pipeline: &self.front, set: self.behind_back_layer.set, depth: &targets.depth_peel };
        self.record_layer(cmd, targets, geometry, frame_set, front, vk::AttachmentLoadOp::CLEAR);
        // The back layer's depth has been read: it becomes the second layer's depth test.
        transition(
            device,
            cmd,
            &[
                image_barrier(&targets.depth_peel, Use::DEPTH_ATTACHMENT, Use::FRAGMENT_SAMPLED),
                image_barrier(&targets.depth_back, Use::FRAGMENT_SAMPLED, Use::DEPTH_ATTACHMENT),
            ],
        );
        let back =
            Layer { pipeline: &self.back, set: self.behind_peeled_front.set, depth: &targets.depth_back };
        self.record_layer(cmd, targets, geometry, frame_set, back, vk::AttachmentLoadOp::LOAD);
        transition(device, cmd, &[image_barrier(peel, Use::COLOR_ATTACHMENT, Use::FRAGMENT_SAMPLED)]);
    }

    /// One layer: the geometry drawn into its channel of `nd_peel` (cleared by the first)
    /// with `layer`'s test.
    fn record_layer(
        &self,
        cmd: vk::CommandBuffer,
        targets: &FrameTargets,
        geometry: &SceneGeometry,
        frame_set: vk::DescriptorSet,
        layer: Layer<'_>,
        load: vk::AttachmentLoadOp,
    ) {
        let device = &*self.device;
        let color = [vk::RenderingAttachmentInfo::default()
            .image_view(targets.nd_peel.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(load)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } })];
        let depth = layer_depth_attachment(layer.depth.view);
        let rendering = vk::RenderingInfo::default()
            .render_area(targets.whole())
            .layer_count(1)
            .color_attachments(&color)
            .depth_attachment(&depth);
        // SAFETY: cmd is recording; all bound objects outlive the submission (owned by the renderer).
        unsafe {
            device.raw.cmd_begin_rendering(cmd, &rendering);
            device.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, layer.pipeline.raw);
            set_full_viewport(device, cmd, targets.extent);
            device.raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layer.pipeline.layout,
                0,
                &[frame_set, layer.set],
                &[],
            );
        }
        geometry.record_draws(device, cmd, |_| {});
        // SAFETY: cmd is recording the rendering begun above.
        unsafe { device.raw.cmd_end_rendering(cmd) };
    }
}

/// One peeled layer: its pipeline, the set with the depth it lies behind, its depth test.
struct Layer<'a> {
    pipeline: &'a GraphicsPipeline,
    set: vk::DescriptorSet,
    depth: &'a Image,
}
