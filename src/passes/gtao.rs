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
use crate::passes::denoise::{DENOISE_DISC_PX_PER_TAP, DENOISE_RADIUS};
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

/// The disc radius (pixels) from which the denoise filters at its full width: its taps per side
/// grow with the disc, one per `DENOISE_DISC_PX_PER_TAP` pixels, up to `DENOISE_RADIUS`.
pub const FULL_FILTER_DISC_PX: f32 = DENOISE_DISC_PX_PER_TAP * DENOISE_RADIUS as f32;

/// The most slices a pixel takes under `params` (`max_slices` of the push constants): the
/// budget's times `--gtao-slice-boost`, at most `GTAO_MAX_SLICES`; the budget's alone without
/// the denoise, whose footprint the boost makes up for.
pub fn gtao_max_slices(params: &AoParams) -> u32 {
    let slices = gtao_slices(params.max_samples);
    if params.denoise {
        (slices * params.gtao_slice_boost).min(GTAO_MAX_SLICES)
    } else {
        slices
    }
}

/// Slices of a pixel whose r_far disc is `disc_px` pixels in radius: `slices` where the
/// denoise filters at its full width, and where the disc is smaller, slices ·
/// (FULL_FILTER_DISC_PX / disc_px)², rounded, up to `max_slices`. The denoise's footprint, the
/// pixels whose independent noise it averages, shrinks with the disc's area below that width,
/// and the pass makes up for the loss with slices of its own. Mirrors `pixel_slices` in
/// glsl/gtao.frag (the same f32 arithmetic).
pub fn gtao_pixel_slices(slices: u32, max_slices: u32, disc_px: f32) -> u32 {
    let wanted = slices as f32 * (FULL_FILTER_DISC_PX * FULL_FILTER_DISC_PX) / (disc_px * disc_px).max(1.0);
    ((wanted + 0.5) as u32).clamp(slices, max_slices.max(slices))
}

/// Mirrors the push constants of `glsl/gtao.frag` (36 bytes).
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
    /// The most slices a pixel takes where the denoise is narrow (`slices` · the boost, at most
    /// `GTAO_MAX_SLICES`), and the disc radius in pixels from which it takes only `slices`.
    pub max_slices: u32,
    pub full_filter_disc_px: f32,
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
            max_slices: gtao_max_slices(params),
            full_filter_disc_px: FULL_FILTER_DISC_PX,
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
        assert_eq!(offset_of!(GtaoConstants, max_slices), 28);
        assert_eq!(offset_of!(GtaoConstants, full_filter_disc_px), 32);
        assert_eq!(size_of::<GtaoConstants>(), 36);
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
    fn pixels_take_more_slices_only_below_the_denoises_full_width() {
        let (slices, max) = (3, 12);
        // From the full width on, the budget's.
        for disc in [FULL_FILTER_DISC_PX, 1.5 * FULL_FILTER_DISC_PX, 1e6] {
            assert_eq!(gtao_pixel_slices(slices, max, disc), slices, "disc {disc}");
        }
        // Below it, slices · (full / disc)², rounded: 24 px → 3, 16 px → 6.75 → 7, 12 px → 12.
        assert_eq!(gtao_pixel_slices(slices, max, 16.0), 7);
        assert_eq!(gtao_pixel_slices(slices, max, 12.0), 12);
        // Never more than the most, however small the disc (zero included).
        for disc in [8.0, 1.0, 0.0] {
            assert_eq!(gtao_pixel_slices(slices, max, disc), max, "disc {disc}");
        }
        // Never fewer than the budget's as the disc shrinks, and never more as it grows.
        let discs: Vec<f32> = (1..400).map(|k| k as f32 * 0.1).collect();
        let taken: Vec<u32> = discs.iter().map(|&d| gtao_pixel_slices(slices, max, d)).collect();
        assert!(taken.windows(2).all(|w| w[0] >= w[1]), "not monotone in the disc: {taken:?}");
        // A most below the budget (no boost) leaves the budget's everywhere.
        assert_eq!(gtao_pixel_slices(slices, 1, 4.0), slices);
    }

    #[test]
    fn the_most_slices_follow_the_boost_and_stop_at_the_shaders_arrays() {
        let scene = crate::scene::builtin_scene("sphere").unwrap();
        let params = AoParams::defaults_for(&scene);
        assert_eq!(gtao_max_slices(&params), gtao_slices(params.max_samples) * params.gtao_slice_boost);
        assert_eq!(gtao_max_slices(&AoParams { gtao_slice_boost: 1, ..params.clone() }), 3);
        // Without the denoise there is no footprint to make up for.
        assert_eq!(gtao_max_slices(&AoParams { denoise: false, ..params.clone() }), 3);
        let large = AoParams { max_samples: 144, gtao_slice_boost: 8, ..params };
        assert_eq!(gtao_max_slices(&large), GTAO_MAX_SLICES);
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
