//! Combine and deferred shading (paper §6): one full-screen pass that merges the local and
//! distant AO terms into `ao_combined` and shades the albedo buffer into `final_color`.
//!
//! The two terms overlap in the near field: an occluder closer than `r_far` is seen by the
//! image-space pass and, if it is part of a sphere set, by the distant pass too. `--combine`
//! chooses how they meet: `add` is the paper's `1 − clamp(o_local + o_distant)` (counts that
//! overlap twice), `multiply` treats the terms as independent (`a_local · a_distant`), `max`
//! keeps the larger occlusion (never counts an occluder twice, misses separate ones). With the
//! distant pass leaving the near field to the image-space pass (`--distant-near`, default
//! r_far), `max` measured best against the reference in every scene tried.

use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};
use std::sync::Arc;

use super::fullscreen::{fullscreen_pipeline, record_fullscreen, FullscreenTarget};
use crate::error::Result;
use crate::gpu::descriptors::{DescriptorBindings, DescriptorSetLayout, Sampler};
use crate::gpu::pipeline::GraphicsPipeline;
use crate::gpu::{shaders, Device};
use crate::passes::targets::{FrameTargets, AO_COMBINED_FORMAT, FINAL_FORMAT};
use crate::scene::camera::Camera;
use crate::shader_interface::{
    BINDING_COMBINE_ALBEDO, BINDING_COMBINE_AO_DISTANT, BINDING_COMBINE_AO_LOCAL, BINDING_COMBINE_ND_LAYERS,
};

/// Mirrors the push constants of `glsl/combine.frag`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct CombineConstants {
    pub light_direction: [f32; 4],
    pub light: [f32; 4],
    pub background: [f32; 4],
    pub mode: u32,
    /// 1 when ao_distant holds optical depth (multiplicative accumulation), 0 for occlusion.
    pub distant_optical_depth: u32,
    pub pad: [u32; 2],
}

/// World-space direction towards the key light: from above, front-left.
pub const LIGHT_DIRECTION_WORLD: Vec3 = Vec3::new(-0.4, 0.85, 0.35);

impl CombineConstants {
    pub fn new(params: &crate::params::AoParams, camera: &Camera) -> Self {
        let to_light = camera.view.transform_vector3(LIGHT_DIRECTION_WORLD.normalize()).normalize();
        CombineConstants {
            light_direction: to_light.extend(0.0).to_array(),
            // Ambient 0.6, directional 0.55: ambient dominates so the AO stays readable.
            light: Vec4::new(0.55, 0.53, 0.5, 0.6).to_array(),
            background: [0.02, 0.02, 0.025, 1.0],
            mode: params.combine.shader_value(),
            distant_optical_depth: params.distant_holds_optical_depth() as u32,
            pad: [0; 2],
        }
    }
}

pub struct CombinePass {
    device: Arc<Device>,
    pipeline: GraphicsPipeline,
    bindings: DescriptorBindings,
    _sampler: Sampler,
}

impl CombinePass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
    ) -> Result<Self> {
        let sampler = Sampler::nearest_clamp(device, "combine nearest sampler")?;
        let inputs = [
            (BINDING_COMBINE_ND_LAYERS, targets.nd_layers.view),
            (BINDING_COMBINE_AO_LOCAL, targets.ao_local.view),
            (BINDING_COMBINE_AO_DISTANT, targets.ao_distant.view),
            (BINDING_COMBINE_ALBEDO, targets.albedo.view),
        ];
        let bindings = DescriptorBindings::sampled_images(device, "combine", &inputs, &sampler)?;
        let pipeline = fullscreen_pipeline(
            device,
            "combine",
            &shaders::COMBINE_FRAG,
            &[frame_layout.raw, bindings.layout.raw],
            std::mem::size_of::<CombineConstants>() as u32,
            &[AO_COMBINED_FORMAT, FINAL_FORMAT],
        )?;
        Ok(CombinePass { device: device.clone(), pipeline, bindings, _sampler: sampler })
    }

    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        targets: &FrameTargets,
        frame_set: vk::DescriptorSet,
        constants: &CombineConstants,
    ) {
        record_fullscreen(
            &self.device,
            cmd,
            &self.pipeline,
            &[frame_set, self.bindings.set],
            bytemuck::bytes_of(constants),
            FullscreenTarget {
                images: &[&targets.ao_combined, &targets.final_color],
                clear: None,
                area: targets.visible,
                coverage: None,
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_constants_match_combine_frag() {
        assert_eq!(std::mem::offset_of!(CombineConstants, light), 16);
        assert_eq!(std::mem::offset_of!(CombineConstants, background), 32);
        assert_eq!(std::mem::offset_of!(CombineConstants, mode), 48);
        assert_eq!(std::mem::size_of::<CombineConstants>(), 64);
    }
}
