//! Denoise pass: an edge-aware (depth- and normal-weighted) separable bilateral filter of the
//! local AO term, run horizontally into a scratch target, then vertically into `ao_local`.
//! It exists because a per-pixel decorrelated sampling pattern turns the structured error of
//! a shared pattern (ghost copies of edges) into high-frequency noise, which a small
//! geometry-aware blur removes while creases and silhouettes stay sharp. The weights are
//! documented in `glsl/denoise.frag`.
//!
//! The same filter denoises the union of occluders' distant term (pass `distant_denoise`):
//! `ao_distant_raw` → `ao_denoise_tmp` → `ao_distant`, whose bitmask estimate is noise of
//! the same kind.

use ash::vk;
use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

use super::fullscreen::{fullscreen_pipeline, record_fullscreen, FullscreenTarget};
use crate::error::Result;
use crate::gpu::descriptors::{write_sampled_image, DescriptorBindings, DescriptorSetLayout, Sampler};
use crate::gpu::pipeline::GraphicsPipeline;
use crate::gpu::{shaders, Device, Image};
use crate::passes::targets::{FrameTargets, AO_DISTANT_FORMAT, AO_LOCAL_FORMAT};
use crate::shader_interface::{BINDING_DENOISE_ND_LAYERS, BINDING_DENOISE_SOURCE};

/// Taps on each side of a pixel, per direction (a 7×7 footprint).
pub const DENOISE_RADIUS: i32 = 3;
/// A tap this far off the receiver's tangent plane, as a fraction of its depth, gets weight
/// 1/2: neighbours on the same surface pass, a step or silhouette does not.
pub const DENOISE_PLANE_TOLERANCE: f32 = 0.02;
/// Width σ of the spatial Gaussian, pixels.
pub const DENOISE_SIGMA: f32 = 0.5 * DENOISE_RADIUS as f32;
/// The distant term's taps whose value differs from the pixel's by this much get half weight
/// (a range weight, 1/(1 + (Δ/t)²)). Its noise is small: the bitmask's 128 stratified
/// directions leave a standard deviation of at most √(¼/128) ≈ 0.044, so 0.125 (about 3σ)
/// keeps the noise filtered and the true contrast of a molecule's pockets, a few pixels wide,
/// which the depth and normal weights alone let the filter blur (hiv-protease's combined MAE
/// 0.048 → 0.038). Chosen on the suite among 1/4, 1/8 and 1/16 (mesh cases: no change; their
/// distant term is smooth). The local term has none: there the range weight keeps the
/// noise of its few slices too (SSIM of poles 0.876 → 0.853 at 1/4, kiva-shelf 0.880 → 0.855).
pub const DISTANT_DENOISE_VALUE_TOLERANCE: f32 = 0.125;

/// Mirrors the push constants of `glsl/denoise.frag` (20 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DenoiseConstants {
    pub direction: [i32; 2],
    pub radius: i32,
    pub plane_tolerance: f32,
    /// 1/(2σ²).
    pub spatial_falloff: f32,
    /// 1 / the value difference at which a tap's weight halves; 0: no value weight.
    pub inverse_value_tolerance: f32,
}

pub struct DenoisePass {
    device: Arc<Device>,
    /// Writes the R16 targets (`ao_denoise_tmp`, `ao_local`).
    pipeline: GraphicsPipeline,
    /// Writes the R32 `ao_distant`.
    distant_pipeline: GraphicsPipeline,
    /// Reads `ao_local_raw` (first direction) and `ao_denoise_tmp` (second direction).
    first: DescriptorBindings,
    second: DescriptorBindings,
    /// Reads `ao_distant_raw` (first direction of the distant term).
    distant_first: DescriptorBindings,
    _sampler: Sampler,
}

impl DenoisePass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
    ) -> Result<Self> {
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let fragment = vk::ShaderStageFlags::FRAGMENT;
        let layout =
            [(BINDING_DENOISE_ND_LAYERS, sampled, fragment), (BINDING_DENOISE_SOURCE, sampled, fragment)];
        let sampler = Sampler::nearest_clamp(device, "denoise nearest sampler")?;
        let bindings = |name: &str, source: &Image| -> Result<DescriptorBindings> {
            let bindings = DescriptorBindings::new(device, name, &layout)?;
            // SAFETY: the set was just allocated; no command buffer has bound it yet.
            unsafe {
                write_sampled_image(
                    device,
                    bindings.set,
                    BINDING_DENOISE_ND_LAYERS,
                    targets.nd_layers.view,
                    &sampler,
                );
                write_sampled_image(device, bindings.set, BINDING_DENOISE_SOURCE, source.view, &sampler);
            }
            Ok(bindings)
        };
        let first = bindings("denoise (horizontal)", &targets.ao_local_raw)?;
        let second = bindings("denoise (vertical)", &targets.ao_denoise_tmp)?;
        let distant_first = bindings("distant denoise (horizontal)", &targets.ao_distant_raw)?;
        let pipeline_for = |name, format| {
            fullscreen_pipeline(
                device,
                name,
                &shaders::DENOISE_FRAG,
                &[frame_layout.raw, first.layout.raw],
                std::mem::size_of::<DenoiseConstants>() as u32,
                &[format],
            )
        };
        let pipeline = pipeline_for("denoise", AO_LOCAL_FORMAT)?;
        let distant_pipeline = pipeline_for("distant denoise", AO_DISTANT_FORMAT)?;
        Ok(DenoisePass {
            device: device.clone(),
            pipeline,
            distant_pipeline,
            first,
            second,
            distant_first,
            _sampler: sampler,
        })
    }

    /// `ao_local_raw` → (horizontal) → `ao_denoise_tmp` → (vertical) → `ao_local`.
    pub fn record(&self, cmd: vk::CommandBuffer, targets: &FrameTargets, frame_set: vk::DescriptorSet) {
        let term = DenoisedTerm {
            first: &self.first,
            second_pipeline: &self.pipeline,
            output: &targets.ao_local,
            value_tolerance: None,
        };
        self.record_directions(cmd, frame_set, targets, &term);
    }

    /// `ao_distant_raw` → (horizontal) → `ao_denoise_tmp` → (vertical) → `ao_distant`.
    pub fn record_distant(
        &self,
        cmd: vk::CommandBuffer,
        targets: &FrameTargets,
        frame_set: vk::DescriptorSet,
    ) {
        let term = DenoisedTerm {
            first: &self.distant_first,
            second_pipeline: &self.distant_pipeline,
            output: &targets.ao_distant,
            value_tolerance: Some(DISTANT_DENOISE_VALUE_TOLERANCE),
        };
        self.record_directions(cmd, frame_set, targets, &term);
    }

    fn record_directions(
        &self,
        cmd: vk::CommandBuffer,
        frame_set: vk::DescriptorSet,
        targets: &FrameTargets,
        term: &DenoisedTerm<'_>,
    ) {
        let constants = |direction| DenoiseConstants {
            direction,
            radius: DENOISE_RADIUS,
            plane_tolerance: DENOISE_PLANE_TOLERANCE,
            spatial_falloff: 0.5 / (DENOISE_SIGMA * DENOISE_SIGMA),
            inverse_value_tolerance: term.value_tolerance.map_or(0.0, |t| 1.0 / t),
        };
        for (set, direction, pipeline, output) in [
            (term.first, [1, 0], &self.pipeline, &targets.ao_denoise_tmp),
            (&self.second, [0, 1], term.second_pipeline, term.output),
        ] {
            record_fullscreen(
                &self.device,
                cmd,
                pipeline,
                &[frame_set, set.set],
                bytemuck::bytes_of(&constants(direction)),
                FullscreenTarget { images: &[output], clear: None, area: targets.visible },
            );
        }
    }
}

/// One term through the two directions: where the first reads, what the second writes.
struct DenoisedTerm<'a> {
    /// Reads the raw term (first direction).
    first: &'a DescriptorBindings,
    /// Writes the term's own format (second direction).
    second_pipeline: &'a GraphicsPipeline,
    output: &'a Image,
    value_tolerance: Option<f32>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn push_constants_match_denoise_frag() {
        assert_eq!(offset_of!(DenoiseConstants, direction), 0);
        assert_eq!(offset_of!(DenoiseConstants, radius), 8);
        assert_eq!(offset_of!(DenoiseConstants, plane_tolerance), 12);
        assert_eq!(offset_of!(DenoiseConstants, spatial_falloff), 16);
        assert_eq!(offset_of!(DenoiseConstants, inverse_value_tolerance), 20);
        assert_eq!(size_of::<DenoiseConstants>(), 24);
    }
}
