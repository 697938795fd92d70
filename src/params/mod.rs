//! Parameters of the AO method, with scene-derived defaults and validation. All distances are
//! in world units (DESIGN §2); frame.json records the values actually used.

use serde::{Deserialize, Serialize};

mod modes;
mod overrides;
pub use modes::{
    CombineMode, DistantAccumulation, DistantMode, DistantResolution, GtaoThickness, LocalMethod,
    OccluderLayers, PatternMode, SampleSpheres,
};
pub use overrides::{AoOverrides, AoTerms, DEFAULT_NEAR_BAND_FRACTION};

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::shader_interface::PATTERN_SIZE;

/// `on` or `off`, as the command line and sweeps spell a switch.
pub fn parse_on_off(text: &str) -> std::result::Result<bool, String> {
    match text {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("expected on or off, got {text:?}")),
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AoParams {
    /// Far fall-off distance of the image-space pass (paper §4.1, eq. 2), world units.
    pub r_far: f32,
    /// Upper bound on samples per pixel; each pixel uses m ≤ this many, from its depth.
    pub max_samples: u32,
    /// Seed of the jittered sampling pattern.
    pub pattern_seed: u64,
    /// How far each sample sphere is pushed back along −n, as a fraction of its radius.
    /// 1 is the paper's tangent placement (Fig. 2d). The default is 0: spheres are sized by the
    /// sample's area as seen from the receiver, which already gives a flat surface exactly zero
    /// self-occlusion, and centring them on the surface measured closest to integrated AO
    /// (floor–wall crease, 256 samples: mean error 0.006 at 0 against 0.029 at 1).
    pub pushback: f32,
    /// Multiplies the radius of every sample sphere (1 = the area the sample stands for).
    pub sphere_scale: f32,
    pub layers: OccluderLayers,
    /// How each pixel uses the sampling pattern (`fixed`: the paper's shared pattern).
    pub pattern: PatternMode,
    /// How a sample's stand-in sphere is sized near the receiver.
    pub sample_spheres: SampleSpheres,
    /// Whether far samples of the local term read the ND-buffer pyramid (`nd_mips` pass).
    pub nd_mips: bool,
    /// Which method computes the local term (the paper's image-space pass, or GTAO).
    pub local_method: LocalMethod,
    /// GTAO only: how thick the surfaces found along a slice are taken to be.
    pub gtao_thickness: GtaoThickness,
    /// GTAO only: between a tap within r_far and the next beyond it, search for where the
    /// surface crosses the r_far sphere (a wall seen edge-on); see glsl/gtao.frag.
    #[serde(default = "default_gtao_crossing")]
    pub gtao_crossing: bool,
    /// GTAO only: the taps also see the next solid behind the first along their ray, from the
    /// peeled pair of ND layers (`nd_peel` pass); see src/passes/nd_peel.rs.
    #[serde(default = "default_gtao_peel")]
    pub gtao_peel: bool,
    /// GTAO only: where a pixel's r_far disc is too small for the denoise to filter at its full
    /// width, the pass takes more slices itself, up to this many times the budget's (1: every
    /// pixel takes the budget's slices). See `gtao_pixel_slices` in src/passes/gtao.rs.
    #[serde(default = "default_gtao_slice_boost")]
    pub gtao_slice_boost: u32,
    /// Whether the edge-aware denoise pass filters the local term (`ao_local`); the raw term
    /// is `ao_local_raw` either way.
    pub denoise: bool,
    /// Occlusion below which a distant sphere is ignored: d_far = r/√ε (paper §5).
    pub epsilon: f32,
    pub distant: DistantMode,
    /// How the local and distant terms are merged (paper §6: add).
    pub combine: CombineMode,
    /// How the distant pass sums its spheres.
    pub distant_accumulation: DistantAccumulation,
    /// Distant spheres whose surface is within this distance of the receiver are left to the
    /// image-space pass (the near-field split); 0 keeps every sphere. Unless given, it is the
    /// `r_far` in use (see [`AoParams::resolve`]).
    pub distant_near: f32,
    /// Width of the near split's hand-over: a sphere's weight rises from 0 where its surface
    /// is `distant_near − band` away to 1 at `distant_near` (0: the hard split). Unless given,
    /// a fixed fraction of `distant_near` (see [`AoParams::resolve`]).
    pub distant_near_band: f32,
    /// Each distant sphere's occlusion reaches zero continuously at d_far (paper §8).
    pub falloff: bool,
    /// One distant receiver per pixel, or per 2×2 / 4×4 block (then upsampled).
    pub distant_resolution: DistantResolution,
    /// Whether the image-space (local) pass runs; off, ao_local reads as fully open.
    pub local: bool,
    /// Extra frame rendered around the image on every side, as a fraction of the image height
    /// (0: none). The ND-buffer covers the wider frame, so the local and distant passes see
    /// occluders just outside the picture; every pass after the ND-buffer shades the picture
    /// only, and the outputs are the picture. See [`guard_band_pixels`].
    #[serde(default)]
    pub guard_band: f32,
    /// A distant sphere's weight rises from 0 at its surface to 1 this fraction of its radius
    /// off it (glsl/include/distant_occlusion.glsl): a sphere fitted inside a solid pokes out
    /// of its faces, and without the skin it drew a hard circle on them. 0 for atoms, which
    /// are their own surface. See [`DEFAULT_SPHERE_SKIN`].
    #[serde(default)]
    pub sphere_skin: f32,
}

fn default_gtao_crossing() -> bool {
    true
}

fn default_gtao_peel() -> bool {
    true
}

fn default_gtao_slice_boost() -> u32 {
    DEFAULT_GTAO_SLICE_BOOST
}

/// `gtao_slice_boost`, chosen on the evaluation suite's tuning cases (README, "More slices
/// where the denoise is narrow"): local mean MAE 0.0199, 0.0181, 0.0178, 0.0178 at 1, 2, 4
/// and 7 (held out 0.0262, 0.0236, 0.0231, 0.0230): 4 takes nearly all the gain of 7 for at
/// most half its extra slices.
pub const DEFAULT_GTAO_SLICE_BOOST: u32 = 4;
/// Largest `--gtao-slice-boost` (a pixel never takes more than the shader's
/// `GTAO_MAX_SLICES` slices, whatever the boost).
pub const MAX_GTAO_SLICE_BOOST: u32 = 8;

/// Largest `--guard-band`: a frame three times the image height tall.
pub const MAX_GUARD_BAND: f32 = 1.0;

/// The guard band in pixels on each side for an image `height` pixels tall: `fraction` of the
/// height, rounded up to a multiple of 8. The reduced-resolution distant pass's 4×4 (and 2×2)
/// blocks then fall on the picture exactly as they do without a band, and start on an even
/// block, so the rasteriser's 2×2 quads cover them as they would without one.
pub fn guard_band_pixels(fraction: f32, height: u32) -> u32 {
    let pixels = (fraction.max(0.0) * height as f32).ceil() as u32;
    pixels.div_ceil(8) * 8
}

/// `r_far` default as a fraction of the scene's bounding-box diagonal: local detail, not the
/// whole scene (distant occluders are the other pass's job).
pub const R_FAR_FRACTION_OF_DIAGONAL: f32 = 0.04;
pub const DEFAULT_MAX_SAMPLES: u32 = 36;
/// 1/255: a sphere is dropped only where its occlusion is below one step of an 8-bit output
/// (d_far ≈ 16 r).
pub const DEFAULT_EPSILON: f32 = 1.0 / 255.0;
/// Chosen on the evaluation suite (README, "Guard band"). A band of b·height covers the taps
/// of receivers whose r_far disc fits in it, i.e. at view depth ≥ 1.21·r_far/b (45° field of
/// view): 0.2 left the close-ups' receivers, a few r_far from the camera, without the
/// occluders beside and below the picture. Local mean MAE on the tuning set 0.0293, 0.0276,
/// 0.0267 at 0.2, 0.35, 0.5 (blocks-closeup 0.081, 0.059, 0.051; 1.0 gives 0.047 for 2.2× the
/// memory again); held out 0.0353 → 0.0339 at 0.5 (stairs-closeup 0.036 → 0.024,
/// courtyard-inside 0.054 → 0.046); no other case moves by more than 0.001. At 4:3 the frame
/// has 3.5× the picture's pixels (1.86× at 0.2): 250 against 133 target bytes per pixel.
pub const DEFAULT_GUARD_BAND: f32 = 0.5;

/// `sphere_skin` for stand-in spheres (fitted inside meshes, or from `--spheres-file`), chosen
/// on the evaluation suite's tuning cases (README, "Fitted spheres without hard circles").
pub const DEFAULT_SPHERE_SKIN: f32 = 2.0;
/// Largest `--sphere-skin`: beyond a few radii a sphere no longer reaches the receivers near
/// the solid it stands for at all.
pub const MAX_SPHERE_SKIN: f32 = 8.0;

impl AoParams {
    /// Defaults, measured against the CPU reference (README, "Evaluation suite"): the paper's additive
    /// choices (`--combine add --distant-accumulation add --distant-near 0`) over-occlude;
    /// leaving the near field to the image-space pass, multiplying distant occluders and
    /// combining by `max` roughly halved the combined error on a molecule and cut it by a
    /// third on the default scene.
    pub fn defaults_for(scene: &Scene) -> Self {
        let diagonal = scene.bounds().diagonal();
        let r_far = if diagonal > 0.0 { diagonal * R_FAR_FRACTION_OF_DIAGONAL } else { 1.0 };
        AoParams {
            r_far,
            max_samples: DEFAULT_MAX_SAMPLES,
            pattern_seed: 1,
            pushback: 0.0,
            sphere_scale: 1.0,
            layers: OccluderLayers::Both,
            // Chosen on the evaluation suite's tuning cases and checked on its held-out ones
            // (README, "Evaluation suite"): per-pixel rotation plus the edge-aware denoise cut
            // the local term's mean MAE from 0.064 to 0.045 and raised its SSIM from 0.72 to
            // 0.84; disc-bounded sample spheres measured brighter (bias +0.037 vs +0.021).
            pattern: PatternMode::Rotated,
            sample_spheres: SampleSpheres::Area,
            denoise: true,
            // GTAO measured more accurate than the paper's term at equal taps on the suite
            // (local MAE 0.039 vs 0.045, SSIM 0.89 vs 0.84; README), and faster on lavapipe.
            // Alone, narrow thickness: layer thickness removes the halos of thin poles and
            // slats but leaves what is hidden behind sheets open (kiva shelf 0.098 vs 0.034
            // with infinite thickness); narrow takes the layers only for taps narrow on screen
            // (README, "GTAO thickness: narrow"). Beside a distant term, `AoParams::resolve`
            // takes the layers.
            nd_mips: false,
            local_method: LocalMethod::Gtao,
            gtao_thickness: GtaoThickness::Narrow,
            // Chosen on the suite (README, "Walls seen edge-on"): local MAE tuning 0.0243 →
            // 0.0240, held out 0.0308 → 0.0278 (courtyard-inside 0.046 → 0.030, shelves
            // 0.064 → 0.047); on lavapipe it costs the gtao pass about 1.4× (README, "The
            // GTAO pass on a SIMD rasteriser").
            gtao_crossing: true,
            // Chosen on the suite (README, "Peeled layers"): local MAE tuning 0.0240 → 0.0208,
            // held out 0.0277 → 0.0241 (the proteins 0.044–0.075 → 0.034–0.056, the pigeonhole
            // shelves 0.047 → 0.032), no case worse by more than 0.0001; gtao +28% on lavapipe.
            gtao_peel: true,
            gtao_slice_boost: DEFAULT_GTAO_SLICE_BOOST,
            epsilon: DEFAULT_EPSILON,
            distant: DistantMode::Scatter,
            combine: CombineMode::Max,
            // The union of occluders (paper §8.2), chosen on the suite: combined mean MAE 0.161
            // (multiply) → 0.140, SSIM 0.744 → 0.781; on proteins, with no near split (their
            // atoms are exact occluders), MAE 0.17 → 0.04 and bias −0.16 → −0.01.
            distant_accumulation: DistantAccumulation::Bitmask,
            // No near split under the union (see `AoParams::resolve`).
            distant_near: 0.0,
            distant_near_band: 0.0,
            // §8 falloff, chosen on the suite: combined MAE 0.1817 → 0.1749 on the tuning
            // cases, 0.1387 → 0.1324 held out.
            falloff: true,
            // Full here; `AoParams::resolve` lowers it to quarter for stand-in occluders.
            distant_resolution: DistantResolution::Full,
            local: true,
            guard_band: DEFAULT_GUARD_BAND,
            // `AoParams::resolve` keeps it for stand-in spheres, 0 for atoms.
            sphere_skin: DEFAULT_SPHERE_SKIN,
        }
    }

    /// Whether the image-space pass writes its samples into the union's bitmask
    /// (`--combine union` with the local term on).
    pub fn local_joins_union(&self) -> bool {
        self.combine == CombineMode::Union && self.local
    }

    /// Whether `ao_distant` holds optical depth −log(accessibility) (the product) rather than
    /// occlusion; the passes that read it (combine, the viewer's display) convert by this.
    pub fn distant_holds_optical_depth(&self) -> bool {
        self.distant_accumulation == DistantAccumulation::Multiply
    }

    /// Whether a frame writes the union of occluders' bitmask (and resolves it).
    pub fn writes_distant_mask(&self) -> bool {
        self.distant_accumulation == DistantAccumulation::Bitmask
            && (self.distant != DistantMode::Off || self.local_joins_union())
    }

    pub fn validate(&self) -> Result<()> {
        if !(self.r_far.is_finite() && self.r_far > 0.0) {
            return Err(Error::invalid(
                "--r-far",
                format!("{}: must be a positive, finite distance", self.r_far),
            ));
        }
        if self.max_samples == 0 || self.max_samples > PATTERN_SIZE {
            return Err(Error::invalid(
                "--max-samples",
                format!("{}: must be 1..={PATTERN_SIZE} (the sampling-pattern size)", self.max_samples),
            ));
        }
        if !(1..=MAX_GTAO_SLICE_BOOST).contains(&self.gtao_slice_boost) {
            return Err(Error::invalid(
                "--gtao-slice-boost",
                format!(
                    "{}: must be 1..={MAX_GTAO_SLICE_BOOST} (1: no more slices anywhere)",
                    self.gtao_slice_boost
                ),
            ));
        }
        if !(self.pushback.is_finite() && (0.0..=4.0).contains(&self.pushback)) {
            return Err(Error::invalid("--pushback", format!("{}: must be in [0, 4]", self.pushback)));
        }
        if !(self.sphere_scale.is_finite() && self.sphere_scale > 0.0 && self.sphere_scale <= 16.0) {
            return Err(Error::invalid(
                "--sphere-scale",
                format!("{}: must be in (0, 16]", self.sphere_scale),
            ));
        }
        if !(self.distant_near.is_finite() && self.distant_near >= 0.0) {
            return Err(Error::invalid(
                "--distant-near",
                format!("{}: must be a distance >= 0", self.distant_near),
            ));
        }
        if !(self.distant_near_band.is_finite() && self.distant_near_band >= 0.0) {
            return Err(Error::invalid(
                "--distant-near-band",
                format!("{}: must be a distance >= 0", self.distant_near_band),
            ));
        }
        if !(self.epsilon.is_finite() && self.epsilon >= 1e-6 && self.epsilon < 1.0) {
            return Err(Error::invalid(
                "--epsilon",
                format!("{}: must be in [1e-6, 1) (d_far = r/sqrt(epsilon))", self.epsilon),
            ));
        }
        if !(self.guard_band.is_finite() && (0.0..=MAX_GUARD_BAND).contains(&self.guard_band)) {
            return Err(Error::invalid(
                "--guard-band",
                format!(
                    "{}: must be in [0, {MAX_GUARD_BAND}] (a fraction of the image height)",
                    self.guard_band
                ),
            ));
        }
        if !(self.sphere_skin.is_finite() && (0.0..=MAX_SPHERE_SKIN).contains(&self.sphere_skin)) {
            return Err(Error::invalid(
                "--sphere-skin",
                format!(
                    "{}: must be in [0, {MAX_SPHERE_SKIN}] (radii off a sphere's surface)",
                    self.sphere_skin
                ),
            ));
        }
        if self.combine == CombineMode::Union && self.distant_resolution != DistantResolution::Full {
            return Err(Error::invalid(
                "--distant-resolution",
                "--combine union ORs the image-space samples into the full-resolution mask: it needs \
                 --distant-resolution full",
            ));
        }
        if self.combine == CombineMode::Union
            && (self.local_method != LocalMethod::Paper
                || self.distant_accumulation != DistantAccumulation::Bitmask)
        {
            return Err(Error::invalid(
                "--combine",
                "union merges the paper's sample spheres with the distant spheres in one bitmask: \
                 it needs --local paper and --distant-accumulation bitmask",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> AoParams {
        AoParams::defaults_for(&crate::scene::builtin_scene("sphere").unwrap())
    }

    #[test]
    fn defaults_are_valid_and_scene_derived() {
        let p = params();
        p.validate().unwrap();
        // Literal values, not the constants: a changed default must fail here. The unit
        // sphere's bounding-box diagonal is 2·√3, and r_far is 4% of it.
        assert!((p.r_far - 0.138_564).abs() < 1e-5, "r_far {}", p.r_far);
        assert_eq!((p.distant_near, p.distant_near_band), (0.0, 0.0), "no near split under the union");
        assert_eq!(p.distant_resolution, DistantResolution::Full);
        assert!(p.falloff);
        assert_eq!(p.guard_band, 0.5);
        assert_eq!((p.max_samples, p.pattern_seed, p.pushback, p.sphere_scale), (36, 1, 0.0, 1.0));
        assert_eq!(
            (p.pattern, p.sample_spheres, p.denoise),
            (PatternMode::Rotated, SampleSpheres::Area, true)
        );
        assert_eq!((p.local_method, p.gtao_thickness), (LocalMethod::Gtao, GtaoThickness::Narrow));
        assert!((p.epsilon - 0.003_921_57).abs() < 1e-8);
        assert_eq!(
            (p.layers, p.distant, p.combine, p.distant_accumulation, p.local),
            (
                OccluderLayers::Both,
                DistantMode::Scatter,
                CombineMode::Max,
                DistantAccumulation::Bitmask,
                true
            )
        );
    }

    #[test]
    fn combine_union_needs_the_papers_term_and_the_bitmask() {
        let union = AoParams {
            combine: CombineMode::Union,
            local_method: LocalMethod::Paper,
            distant_accumulation: DistantAccumulation::Bitmask,
            ..params()
        };
        union.validate().unwrap();
        for bad in [
            AoParams { local_method: LocalMethod::Gtao, ..union.clone() },
            AoParams { distant_accumulation: DistantAccumulation::Multiply, ..union.clone() },
        ] {
            let message = bad.validate().unwrap_err().to_string();
            assert!(message.contains("--local paper") && message.contains("bitmask"), "{message}");
        }
    }

    #[test]
    fn rejects_bad_values() {
        for r_far in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                AoParams { r_far, ..params() }.validate(),
                Err(Error::InvalidParameter { name: "--r-far", .. })
            ));
        }
        for gtao_slice_boost in [0, MAX_GTAO_SLICE_BOOST + 1] {
            assert!(matches!(
                AoParams { gtao_slice_boost, ..params() }.validate(),
                Err(Error::InvalidParameter { name: "--gtao-slice-boost", .. })
            ));
        }
        for max_samples in [0, PATTERN_SIZE + 1] {
            assert!(matches!(
                AoParams { max_samples, ..params() }.validate(),
                Err(Error::InvalidParameter { name: "--max-samples", .. })
            ));
        }
        assert!(AoParams { max_samples: PATTERN_SIZE, ..params() }.validate().is_ok());
        assert!(AoParams { pushback: -0.1, ..params() }.validate().is_err());
        assert!(AoParams { sphere_scale: 0.0, ..params() }.validate().is_err());
        for guard_band in [-0.1, 1.5, f32::NAN] {
            assert!(matches!(
                AoParams { guard_band, ..params() }.validate(),
                Err(Error::InvalidParameter { name: "--guard-band", .. })
            ));
        }
        assert!(AoParams { guard_band: MAX_GUARD_BAND, ..params() }.validate().is_ok());
        for sphere_skin in [-0.5, MAX_SPHERE_SKIN + 1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                AoParams { sphere_skin, ..params() }.validate(),
                Err(Error::InvalidParameter { name: "--sphere-skin", .. })
            ));
        }
        assert!(AoParams { sphere_skin: 0.0, ..params() }.validate().is_ok());
        assert!(AoParams { sphere_skin: MAX_SPHERE_SKIN, ..params() }.validate().is_ok());
    }

    #[test]
    fn guard_band_pixels_are_whole_blocks_of_eight() {
        assert_eq!(guard_band_pixels(0.0, 768), 0);
        assert_eq!(guard_band_pixels(0.2, 768), 160); // 153.6 → 154 → 160
        assert_eq!(guard_band_pixels(0.2, 240), 48);
        assert_eq!(guard_band_pixels(0.01, 100), 8);
        assert_eq!(guard_band_pixels(1.0, 120), 120);
    }

    #[test]
    fn frame_json_without_a_guard_band_still_reads() {
        // frame.json written before the guard band existed has no such field: no band.
        let mut json = serde_json::to_value(params()).unwrap();
        json.as_object_mut().unwrap().remove("guard_band");
        let read: AoParams = serde_json::from_value(json).unwrap();
        assert_eq!(read.guard_band, 0.0);
    }
}
