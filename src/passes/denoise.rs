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

use super::fullscreen::{
    fullscreen_pipeline_specialized, record_fullscreen, FullscreenTarget, COVERAGE_TEST, FULLY_OPEN,
    NO_OCCLUSION,
};
use crate::error::Result;
use crate::gpu::descriptors::{DescriptorBindings, DescriptorSetLayout, Sampler};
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
/// A pixel filters with one tap per side for every 8 pixels of its r_far disc's radius (1 to
/// `DENOISE_RADIUS`, σ half of that): AO changes over the disc's scale, and where the disc is
/// a dozen pixels (a molecule's atoms, a scene seen whole) a 7-tap filter blurs it. Chosen on
/// the suite's tuning cases among 12 and 8 pixels per tap and a radius of 1 or 2 everywhere:
/// local mean MAE / SSIM 0.0255 / 0.929 → 0.0243 / 0.933 (the default scene 0.023 → 0.018,
/// trpcage 0.047 → 0.044); held out 0.0326 / 0.913 → 0.0308 / 0.921 (md-1u19 0.081 → 0.071,
/// the globule 0.043 → 0.038). 12 pixels per tap loses the courtyard (0.006 → 0.007) and the
/// poles' SSIM; a radius of 1 everywhere the large discs' SSIM (blocks-closeup 0.899 → 0.872).
/// The distant term's filter follows the same disc (combined 0.0212 → 0.0206 tuning).
/// With it, a value (range) weight on the distant term, which had kept the molecules'
/// pockets dark under the wide filter (hiv-protease combined 0.045 → 0.029), measures
/// slightly worse (0.024 → 0.025) and is not used.
pub const DENOISE_DISC_PX_PER_TAP: f32 = 8.0;

/// Mirrors the push constants of `glsl/denoise.frag` (20 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DenoiseConstants {
    pub direction: [i32; 2],
    pub radius: i32,
    pub plane_tolerance: f32,
    /// 1/(2σ²).
    pub spatial_falloff: f32,
    /// r_far's radius in pixels at view depth 1 (the local term's search disc); 0: every pixel
    /// filters with `radius`. See [`DENOISE_DISC_PX_PER_TAP`].
    pub disc_px_at_unit_depth: f32,
    /// A pixel's taps per side are its disc's radius over this, from 1 to `radius`.
    pub disc_px_per_tap: f32,
}

pub struct DenoisePass {
    device: Arc<Device>,
    /// Writes the R16 targets (`ao_denoise_tmp`, `ao_local`) of the local term, shading only
    /// pixels with a surface (`COVERAGE_TEST`: the background of the local term is 1, which
    /// the targets are cleared to).
    pipeline: GraphicsPipeline,
    /// Writes `ao_denoise_tmp` for the distant term's first direction, shading only pixels
    /// with a surface (the background of the distant term is occlusion 0, which the targets are
    /// cleared to).
    distant_first_pipeline: GraphicsPipeline,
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
        let sampler = Sampler::nearest_clamp(device, "denoise nearest sampler")?;
        let bindings = |name: &str, source: &Image| {
            let images =
                [(BINDING_DENOISE_ND_LAYERS, targets.nd_layers.view), (BINDING_DENOISE_SOURCE, source.view)];
            DescriptorBindings::sampled_images(device, name, &images, &sampler)
        };
        let first = bindings("denoise (horizontal)", &targets.ao_local_raw)?;
        let second = bindings("denoise (vertical)", &targets.ao_denoise_tmp)?;
        let distant_first = bindings("distant denoise (horizontal)", &targets.ao_distant_raw)?;
        let pipeline_for = |name, format, depth| {
            fullscreen_pipeline_specialized(
                device,
                name,
                &shaders::DENOISE_FRAG,
                &[frame_layout.raw, first.layout.raw],
                std::mem::size_of::<DenoiseConstants>() as u32,
                &[format],
                &[],
                depth,
            )
        };
        let pipeline = pipeline_for("denoise", AO_LOCAL_FORMAT, Some(COVERAGE_TEST))?;
        let distant_first_pipeline =
            pipeline_for("distant denoise (horizontal)", AO_LOCAL_FORMAT, Some(COVERAGE_TEST))?;
        let distant_pipeline = pipeline_for("distant denoise", AO_DISTANT_FORMAT, Some(COVERAGE_TEST))?;
        Ok(DenoisePass {
            device: device.clone(),
            pipeline,
            distant_first_pipeline,
            distant_pipeline,
            first,
            second,
            distant_first,
            _sampler: sampler,
        })
    }

    /// `ao_local_raw` (or `ao_distant_raw`) → (horizontal) → `ao_denoise_tmp` → (vertical) →
    /// `ao_local` (or `ao_distant`). `disc_px_at_unit_depth`: r_far's radius in pixels at view
    /// depth 1 (`r_far · pixel_focal`), which narrows the filter where the disc is small; both
    /// terms follow the local term's disc.
    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        targets: &FrameTargets,
        frame_set: vk::DescriptorSet,
        term: DenoisedTerm,
        disc_px_at_unit_depth: f32,
    ) {
        // Only pixels with a surface are filtered: the background keeps the value the term's
        // passes give it, accessibility 1 for the local term (as gtao and image_space leave it),
        // occlusion 0 for the distant term (as the resolve and the upsample leave it).
        let (first, first_pipeline, second_pipeline, output, clear, coverage) = match term {
            DenoisedTerm::Local => (
                &self.first,
                &self.pipeline,
                &self.pipeline,
                &targets.ao_local,
                Some(FULLY_OPEN),
                Some(&targets.depth_front),
            ),
            DenoisedTerm::Distant => (
                &self.distant_first,
                &self.distant_first_pipeline,
                &self.distant_pipeline,
                &targets.ao_distant,
                Some(NO_OCCLUSION),
                Some(&targets.depth_front),
            ),
        };
        let constants = |direction| DenoiseConstants {
            direction,
            radius: DENOISE_RADIUS,
            plane_tolerance: DENOISE_PLANE_TOLERANCE,
            spatial_falloff: 0.5 / (DENOISE_SIGMA * DENOISE_SIGMA),
            disc_px_at_unit_depth,
            disc_px_per_tap: DENOISE_DISC_PX_PER_TAP,
        };
        for (set, direction, pipeline, output) in [
            (first, [1, 0], first_pipeline, &targets.ao_denoise_tmp),
            (&self.second, [0, 1], second_pipeline, output),
        ] {
            record_fullscreen(
                &self.device,
                cmd,
                pipeline,
                &[frame_set, set.set],
                bytemuck::bytes_of(&constants(direction)),
                FullscreenTarget { images: &[output], clear, area: targets.visible, coverage },
            );
        }
    }
}

/// Which term a denoise pass filters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DenoisedTerm {
    Local,
    Distant,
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
        assert_eq!(offset_of!(DenoiseConstants, disc_px_at_unit_depth), 20);
        assert_eq!(offset_of!(DenoiseConstants, disc_px_per_tap), 24);
        assert_eq!(size_of::<DenoiseConstants>(), 28);
    }
}
