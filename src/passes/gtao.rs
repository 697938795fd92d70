//! GTAO pass: the local term by ground-truth-based ambient occlusion (Jimenez et al. 2016), a
//! horizon search along per-pixel rotated screen slices, computed from the same ND-buffer as the
//! paper's image-space pass and denoised by the same denoise pass, so the two local methods can
//! be compared like for like (`--local paper|gtao`). The ND-buffer's back layer serves as the
//! thickness of what a slice finds (`--gtao-thickness layers`). Details in `glsl/gtao.frag`.

use ash::vk;
use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

use super::fullscreen::{
    fullscreen_pipeline_specialized, record_fullscreen, FullscreenTarget, COVERAGE_TEST, FULLY_OPEN,
};
use crate::error::Result;
use crate::gpu::descriptors::{DescriptorBindings, DescriptorSetLayout, Sampler};
use crate::gpu::pipeline::GraphicsPipeline;
use crate::gpu::{shaders, Device, Image};
use crate::params::{AoParams, GtaoThickness};
use crate::passes::targets::{FrameTargets, AO_LOCAL_FORMAT};
use crate::scene::camera::Camera;
use crate::shader_interface::{BINDING_GTAO_ND_LAYERS, BINDING_GTAO_ND_PEEL, BINDING_GTAO_ND_PYRAMID};

/// Taps per side of a slice (a constant of the shader too).
pub use crate::shader_interface::{GTAO_MAX_SLICES, GTAO_STEPS};

/// Slices for a tap budget: 2 · slices · steps taps ≤ `max_samples` (at least one slice, at
/// most the shader's `GTAO_MAX_SLICES`), so `max_samples` means the same number of ND fetches
/// as for the paper's pass.
pub fn gtao_slices(max_samples: u32) -> u32 {
    (max_samples / (2 * GTAO_STEPS)).clamp(1, GTAO_MAX_SLICES)
}

/// Mirrors the push constants of `glsl/gtao.frag` (28 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GtaoConstants {
    pub r_far: f32,
    pub pixel_focal: f32,
    pub slices: u32,
    /// Taps per side: always `GTAO_STEPS` (the size of the shader's array of tap offsets),
    /// passed at run time so that the shader's tap loop is not unrolled.
    pub steps: u32,
    pub use_mips: u32,
    /// Where the per-pixel noise (each pixel's slice rotation and tap jitter) is read, shifted
    /// by this many pixels: `--pattern-seed`'s share of the GTAO term ([`noise_shift`]).
    pub noise_shift: [u32; 2],
}

/// The pixel shift of GTAO's per-pixel noise for `--pattern-seed seed`: none for the default
/// seed 1 (so its frames stay as they were), else a hash of the seed into 0..1024 on each
/// axis. Another seed gives each pixel another rotation and jitter, independent of the first
/// (the noise is a hash of the pixel), so frames of several seeds average toward the
/// estimator's converged value, and their spread measures its noise.
pub fn noise_shift(seed: u64) -> [u32; 2] {
    if seed == 1 {
        return [0, 0];
    }
    // SplitMix64's finaliser: neighbouring seeds land far apart.
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    [(z & 1023) as u32, ((z >> 10) & 1023) as u32]
}

impl GtaoConstants {
    pub fn new(params: &AoParams, camera: &Camera) -> Self {
        GtaoConstants {
            r_far: params.r_far,
            pixel_focal: camera.pixel_focal(),
            slices: gtao_slices(params.max_samples),
            steps: GTAO_STEPS,
            use_mips: params.nd_mips as u32,
            noise_shift: noise_shift(params.pattern_seed),
        }
    }
}

/// The modes compiled into a GTAO pipeline (the shader's specialisation constants): a SIMD
/// rasteriser runs every branch a tap has for all its pixels, so a mode switched by a push
/// constant would cost its code even when off.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GtaoVariant {
    /// `--gtao-thickness` (constant 1).
    pub thickness: GtaoThickness,
    /// `--gtao-crossing` (constant 0).
    pub crossing: bool,
    /// `--gtao-peel` (constant 2).
    pub peel: bool,
}

impl GtaoVariant {
    pub fn new(params: &AoParams) -> Self {
        GtaoVariant {
            thickness: params.gtao_thickness,
            crossing: params.gtao_crossing,
            peel: params.gtao_peel,
        }
    }

    /// Every variant, each once: the order of `GtaoPass::pipelines`.
    fn all() -> impl Iterator<Item = GtaoVariant> {
        [GtaoThickness::Layers, GtaoThickness::None, GtaoThickness::Narrow].into_iter().flat_map(
            |thickness| {
                [(false, false), (true, false), (false, true), (true, true)]
                    .map(|(crossing, peel)| GtaoVariant { thickness, crossing, peel })
            },
        )
    }

    /// The specialisation constants, in `constant_id` order.
    fn constants(self) -> [u32; 3] {
        [self.crossing as u32, self.thickness.shader_value(), self.peel as u32]
    }
}

pub struct GtaoPass {
    device: Arc<Device>,
    /// One pipeline per variant, in `GtaoVariant::all` order.
    pipelines: Vec<(GtaoVariant, GraphicsPipeline)>,
    bindings: DescriptorBindings,
    _sampler: Sampler,
}

impl GtaoPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
    ) -> Result<Self> {
        let sampler = Sampler::nearest_clamp(device, "gtao nearest sampler")?;
        let images = [
            (BINDING_GTAO_ND_LAYERS, targets.nd_layers.view),
            (BINDING_GTAO_ND_PYRAMID, targets.nd_layers.all_levels_view),
            (BINDING_GTAO_ND_PEEL, targets.nd_peel.view),
        ];
        let bindings = DescriptorBindings::sampled_images(device, "gtao", &images, &sampler)?;
        // Lavapipe compiles each pipeline on its first draw only, so the variants not drawn
        // cost nothing there.
        let pipelines = GtaoVariant::all()
            .map(|variant| {
                let name = format!(
                    "gtao {:?}{}{}",
                    variant.thickness,
                    if variant.crossing { " crossing" } else { "" },
                    if variant.peel { " peel" } else { "" }
                );
                let pipeline = fullscreen_pipeline_specialized(
                    device,
                    &name.to_lowercase(),
                    &shaders::GTAO_FRAG,
                    &[frame_layout.raw, bindings.layout.raw],
                    std::mem::size_of::<GtaoConstants>() as u32,
                    &[AO_LOCAL_FORMAT],
                    &variant.constants(),
                    Some(COVERAGE_TEST),
                )?;
                Ok((variant, pipeline))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(GtaoPass { device: device.clone(), pipelines, bindings, _sampler: sampler })
    }

    /// Writes the local term into `output` (`ao_local`, or `ao_local_raw` before denoising)
    /// over `area` (the picture; its slices march into the guard band around it), with the
    /// pipeline of `variant`. Only pixels with a surface in `depth_front` are shaded (see
    /// `COVERAGE_TEST`); the background is cleared to 1, fully open.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        output: &Image,
        depth_front: &Image,
        area: vk::Rect2D,
        frame_set: vk::DescriptorSet,
        constants: &GtaoConstants,
        variant: GtaoVariant,
    ) {
        let (_, pipeline) =
            self.pipelines.iter().find(|(v, _)| *v == variant).expect("GtaoPass::new builds every variant");
        record_fullscreen(
            &self.device,
            cmd,
            pipeline,
            &[frame_set, self.bindings.set],
            bytemuck::bytes_of(constants),
            FullscreenTarget {
                images: &[output],
                clear: Some(FULLY_OPEN),
                area,
                coverage: Some(depth_front),
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn push_constants_match_gtao_frag() {
        assert_eq!(offset_of!(GtaoConstants, r_far), 0);
        assert_eq!(offset_of!(GtaoConstants, pixel_focal), 4);
        assert_eq!(offset_of!(GtaoConstants, slices), 8);
        assert_eq!(offset_of!(GtaoConstants, steps), 12);
        assert_eq!(offset_of!(GtaoConstants, use_mips), 16);
        assert_eq!(offset_of!(GtaoConstants, noise_shift), 20);
        assert_eq!(size_of::<GtaoConstants>(), 28);
    }

    #[test]
    fn the_default_seed_leaves_the_noise_in_place_and_others_move_it() {
        assert_eq!(noise_shift(1), [0, 0]);
        let shifts: Vec<[u32; 2]> = (0..64).filter(|&s| s != 1).map(noise_shift).collect();
        assert!(shifts.iter().all(|s| s[0] < 1024 && s[1] < 1024));
        let mut distinct = shifts.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), shifts.len(), "two seeds share a shift");
        assert_eq!(noise_shift(7), noise_shift(7));
    }

    #[test]
    fn the_tap_budget_is_the_papers() {
        assert_eq!(gtao_slices(36), 3);
        assert_eq!(2 * gtao_slices(36) * GTAO_STEPS, 36);
        assert_eq!(gtao_slices(4), 1);
        assert!(2 * gtao_slices(100) * GTAO_STEPS <= 100);
        // The largest budget the CLI accepts fills the shader's per-slice arrays, no more.
        assert_eq!(gtao_slices(crate::shader_interface::PATTERN_SIZE), GTAO_MAX_SLICES);
    }
}
