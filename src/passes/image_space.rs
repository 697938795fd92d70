//! Image-space AO pass (paper §4.2): a full-screen triangle whose fragment shader gathers
//! local occlusion from screen-space neighbours in both ND layers, using the M×1 sampling
//! pattern. The maths and the choice of sphere size and push-back are documented in
//! `glsl/image_space.frag`.
//!
//! The pass also owns its fetch-only probe (`glsl/fetch_probe.frag`): the same taps through the
//! same descriptor set without the AO maths, timed by benchmarks as the pass's roofline.

use ash::vk;
use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

use super::fullscreen::{fullscreen_pipeline, record_fullscreen, FullscreenTarget};
use super::sampling_pattern::{sampling_pattern, PATTERN_SIZE};
use crate::error::Result;
use crate::gpu::descriptors::{write_sampled_image, DescriptorBindings, DescriptorSetLayout, Sampler};
use crate::gpu::pipeline::GraphicsPipeline;
use crate::gpu::{shaders, Device, Image};
use crate::params::{AoParams, OccluderLayers};
use crate::passes::targets::{FrameTargets, AO_DISTANT_MASK_FORMAT, AO_LOCAL_FORMAT};
use crate::scene::camera::Camera;
use crate::shader_interface::{
    BINDING_IMAGE_SPACE_ND_LAYERS, BINDING_IMAGE_SPACE_ND_PYRAMID, BINDING_IMAGE_SPACE_PATTERN,
};

/// Mirrors `glsl/include/image_space_constants.glsl` (std430 scalars, 36 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ImageSpaceConstants {
    pub r_far: f32,
    pub pixel_focal: f32,
    pub pushback: f32,
    pub sphere_scale: f32,
    pub max_samples: u32,
    pub use_back_layer: u32,
    pub pattern: u32,
    pub sample_spheres: u32,
    pub use_mips: u32,
}

impl ImageSpaceConstants {
    pub fn new(params: &AoParams, camera: &Camera) -> Self {
        ImageSpaceConstants {
            r_far: params.r_far,
            pixel_focal: camera.pixel_focal(),
            pushback: params.pushback,
            sphere_scale: params.sphere_scale,
            max_samples: params.max_samples,
            use_back_layer: (params.layers == OccluderLayers::Both) as u32,
            pattern: params.pattern.shader_value(),
            sample_spheres: params.sample_spheres.shader_value(),
            use_mips: params.nd_mips as u32,
        }
    }
}

pub struct ImageSpaceInputs<'a> {
    pub targets: &'a FrameTargets,
    /// Where the term goes: `ao_local`, or `ao_local_raw` when the denoise pass follows.
    pub output: &'a Image,
    pub frame_set: vk::DescriptorSet,
    pub constants: ImageSpaceConstants,
    /// `--combine union`: also write the samples' cones into this visibility bitmask
    /// (`ao_distant_mask`, which the distant pass then ORs its spheres into).
    pub union_mask: Option<&'a Image>,
}

pub struct ImageSpacePass {
    device: Arc<Device>,
    pipeline: GraphicsPipeline,
    /// The same pass writing the union of its samples' occluders as a second target.
    union: GraphicsPipeline,
    probe: GraphicsPipeline,
    bindings: DescriptorBindings,
    sampler: Sampler,
    pattern: Image,
    pattern_seed: u64,
}

fn upload_pattern(device: &Arc<Device>, seed: u64) -> Result<Image> {
    let texels = sampling_pattern(seed);
    Image::with_data(
        device,
        "sampling pattern",
        vk::Format::R32G32_SFLOAT,
        vk::Extent2D { width: PATTERN_SIZE, height: 1 },
        bytemuck::cast_slice(&texels),
    )
}

impl ImageSpacePass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
        pattern_seed: u64,
    ) -> Result<Self> {
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let fragment = vk::ShaderStageFlags::FRAGMENT;
        let layout = [
            (BINDING_IMAGE_SPACE_ND_LAYERS, sampled, fragment),
            (BINDING_IMAGE_SPACE_PATTERN, sampled, fragment),
            (BINDING_IMAGE_SPACE_ND_PYRAMID, sampled, fragment),
        ];
        let bindings = DescriptorBindings::new(device, "image_space", &layout)?;
        let set = bindings.set;
        let sampler = Sampler::nearest_clamp(device, "image_space nearest sampler")?;
        let pattern = upload_pattern(device, pattern_seed)?;
        // SAFETY: the set was just allocated; no command buffer has bound it yet.
        unsafe {
            write_sampled_image(device, set, BINDING_IMAGE_SPACE_ND_LAYERS, targets.nd_layers.view, &sampler);
            write_sampled_image(device, set, BINDING_IMAGE_SPACE_PATTERN, pattern.view, &sampler);
            let pyramid = targets.nd_layers.all_levels_view;
            write_sampled_image(device, set, BINDING_IMAGE_SPACE_ND_PYRAMID, pyramid, &sampler);
        }

        let set_layouts = [frame_layout.raw, bindings.layout.raw];
        let push_bytes = std::mem::size_of::<ImageSpaceConstants>() as u32;
        let pipeline = |name, fragment, formats: &[vk::Format]| {
            fullscreen_pipeline(device, name, fragment, &set_layouts, push_bytes, formats)
        };
        let probe = pipeline("fetch_probe", &shaders::FETCH_PROBE_FRAG, &[AO_LOCAL_FORMAT])?;
        let union = pipeline(
            "image_space (union)",
            &shaders::IMAGE_SPACE_UNION_FRAG,
            &[AO_LOCAL_FORMAT, AO_DISTANT_MASK_FORMAT],
        )?;
        let pipeline = pipeline("image_space", &shaders::IMAGE_SPACE_FRAG, &[AO_LOCAL_FORMAT])?;
        Ok(ImageSpacePass {
            device: device.clone(),
            pipeline,
            union,
            probe,
            bindings,
            sampler,
            pattern,
            pattern_seed,
        })
    }

    /// Regenerates the sampling pattern when the seed changed.
    ///
    /// # Safety
    /// No submitted frame that uses this pass may still be executing (the pattern and its
    /// descriptor are replaced): call it between frames, after the fence.
    pub unsafe fn set_pattern_seed(&mut self, seed: u64) -> Result<()> {
        if seed != self.pattern_seed {
            self.pattern = upload_pattern(&self.device, seed)?;
            self.pattern_seed = seed;
            // SAFETY: the caller guarantees no frame using the set is in flight.
            unsafe {
                write_sampled_image(
                    &self.device,
                    self.bindings.set,
                    BINDING_IMAGE_SPACE_PATTERN,
                    self.pattern.view,
                    &self.sampler,
                )
            };
        }
        Ok(())
    }

    pub fn record(&self, cmd: vk::CommandBuffer, inputs: &ImageSpaceInputs<'_>) {
        match inputs.union_mask {
            Some(mask) => self.record_with(&self.union, cmd, inputs, &[inputs.output, mask]),
            None => self.record_with(&self.pipeline, cmd, inputs, &[inputs.output]),
        }
    }

    /// Records the fetch-only probe into the same target (the real pass, recorded after it,
    /// overwrites the probe's output).
    pub fn record_fetch_probe(&self, cmd: vk::CommandBuffer, inputs: &ImageSpaceInputs<'_>) {
        self.record_with(&self.probe, cmd, inputs, &[inputs.output]);
    }

    fn record_with(
        &self,
        pipeline: &GraphicsPipeline,
        cmd: vk::CommandBuffer,
        inputs: &ImageSpaceInputs<'_>,
        images: &[&Image],
    ) {
        record_fullscreen(
            &self.device,
            cmd,
            pipeline,
            &[inputs.frame_set, self.bindings.set],
            bytemuck::bytes_of(&inputs.constants),
            FullscreenTarget { images, clear: None, area: inputs.targets.visible, coverage: None },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn push_constants_match_image_space_frag() {
        assert_eq!(offset_of!(ImageSpaceConstants, r_far), 0);
        assert_eq!(offset_of!(ImageSpaceConstants, pixel_focal), 4);
        assert_eq!(offset_of!(ImageSpaceConstants, pushback), 8);
        assert_eq!(offset_of!(ImageSpaceConstants, sphere_scale), 12);
        assert_eq!(offset_of!(ImageSpaceConstants, max_samples), 16);
        assert_eq!(offset_of!(ImageSpaceConstants, use_back_layer), 20);
        assert_eq!(offset_of!(ImageSpaceConstants, pattern), 24);
        assert_eq!(offset_of!(ImageSpaceConstants, sample_spheres), 28);
        assert_eq!(offset_of!(ImageSpaceConstants, use_mips), 32);
        assert_eq!(size_of::<ImageSpaceConstants>(), 36);
    }
}
