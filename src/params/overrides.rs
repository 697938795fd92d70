//! AO parameters as a user gave them: every field optional. [`AoParams::resolve`] is the one
//! place that turns them into the parameters a frame uses (scene-derived defaults, derived
//! rules, validation), for the CLI, sweeps, tests and the library alike.

use super::{
    AoParams, CombineMode, DistantAccumulation, DistantMode, DistantResolution, GtaoThickness, LocalMethod,
    OccluderLayers, PatternMode, SampleSpheres,
};
use crate::error::Result;

/// The near split's hand-over band as a fraction of `distant_near` (0: the hard split).
/// Chosen on the suite: 0, 0.5 and 1 give combined MAE 0.1749, 0.1758, 0.1773 and SSIM 0.712,
/// 0.717, 0.719 on the tuning cases; 0.5 removes the visible disc edges at no measurable cost.
pub const DEFAULT_NEAR_BAND_FRACTION: f32 = 0.5;
use crate::scene::{Occluders, Scene};

/// Which AO terms a frame computes (`--passes local,distant`); the combine always runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct AoTerms {
    pub local: bool,
    pub distant: bool,
}

/// Unset fields take the scene's defaults when resolved (and are left out when serialised).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct AoOverrides {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r_far: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_samples: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pattern_seed: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pushback: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sphere_scale: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layers: Option<OccluderLayers>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pattern: Option<PatternMode>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_spheres: Option<SampleSpheres>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub denoise: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nd_mips: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub local_method: Option<LocalMethod>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gtao_thickness: Option<GtaoThickness>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gtao_crossing: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gtao_peel: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gtao_slice_boost: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distant: Option<DistantMode>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub combine: Option<CombineMode>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distant_accumulation: Option<DistantAccumulation>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distant_near: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distant_near_band: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub falloff: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distant_resolution: Option<DistantResolution>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub guard_band: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sphere_skin: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terms: Option<AoTerms>,
}

impl AoOverrides {
    /// `self`, with every field that `top` sets taken from `top` (a sweep point over the
    /// command line's options).
    pub fn with(&self, top: &AoOverrides) -> AoOverrides {
        AoOverrides {
            r_far: top.r_far.or(self.r_far),
            max_samples: top.max_samples.or(self.max_samples),
            pattern_seed: top.pattern_seed.or(self.pattern_seed),
            pushback: top.pushback.or(self.pushback),
            sphere_scale: top.sphere_scale.or(self.sphere_scale),
            layers: top.layers.or(self.layers),
            pattern: top.pattern.or(self.pattern),
            sample_spheres: top.sample_spheres.or(self.sample_spheres),
            denoise: top.denoise.or(self.denoise),
            nd_mips: top.nd_mips.or(self.nd_mips),
            local_method: top.local_method.or(self.local_method),
            gtao_thickness: top.gtao_thickness.or(self.gtao_thickness),
            gtao_crossing: top.gtao_crossing.or(self.gtao_crossing),
            gtao_peel: top.gtao_peel.or(self.gtao_peel),
            gtao_slice_boost: top.gtao_slice_boost.or(self.gtao_slice_boost),
            epsilon: top.epsilon.or(self.epsilon),
            distant: top.distant.or(self.distant),
            combine: top.combine.or(self.combine),
            distant_accumulation: top.distant_accumulation.or(self.distant_accumulation),
            distant_near: top.distant_near.or(self.distant_near),
            distant_near_band: top.distant_near_band.or(self.distant_near_band),
            falloff: top.falloff.or(self.falloff),
            distant_resolution: top.distant_resolution.or(self.distant_resolution),
            guard_band: top.guard_band.or(self.guard_band),
            sphere_skin: top.sphere_skin.or(self.sphere_skin),
            terms: top.terms.or(self.terms),
        }
    }
}

impl AoParams {
    /// The parameters of a frame of `scene`: `overrides` where given, the scene's defaults
    /// ([`AoParams::defaults_for`]) elsewhere, then the derived rules, then validation.
    ///
    /// Derived rules (written here and nowhere else):
    /// - the near-field split `distant_near`, unless given: none (0) with the union of
    ///   occluders (`bitmask`, the default, or `--combine union`), which counts overlapping
    ///   occluders once; with the sum or the product it is the `r_far` actually used, so the
    ///   distant pass leaves the near field to the local term;
    /// - the hand-over band of that split is `DEFAULT_NEAR_BAND_FRACTION` of it, unless given;
    /// - the distant pass runs at quarter resolution unless the occluders are the geometry
    ///   (atoms) or the union of both terms is asked for (then full), unless given;
    /// - with the distant term not requested (`terms.distant == false`), the distant pass is off;
    /// - GTAO's thickness is the ND-buffer's layers when the distant pass runs on occluders,
    ///   infinite (`none`) otherwise, unless given;
    /// - the distant spheres' skin is 0 where they are the geometry (atoms), unless given.
    pub fn resolve(overrides: &AoOverrides, scene: &Scene, occluders: &Occluders) -> Result<AoParams> {
        let defaults = AoParams::defaults_for(scene);
        let r_far = overrides.r_far.unwrap_or(defaults.r_far);
        let terms = overrides.terms.unwrap_or(AoTerms { local: true, distant: true });
        let distant_accumulation = overrides.distant_accumulation.unwrap_or(defaults.distant_accumulation);
        let combine = overrides.combine.unwrap_or(defaults.combine);
        // The union counts overlapping occluders once, and `max` never adds the local term to
        // it: nothing near a receiver is counted twice, so there is no near split. Chosen on
        // the suite (README, "Evaluation suite"): with surfels, combined MAE 0.0715 → 0.0553
        // (held out 0.0557 → 0.0463), lower on every mesh case; with spheres only
        // (`--surfels off`) 0.1265 → 0.1209. The sum and the product keep the split.
        let exact_union =
            distant_accumulation == DistantAccumulation::Bitmask || combine == CombineMode::Union;
        let distant_near = overrides.distant_near.unwrap_or(if exact_union { 0.0 } else { r_far });
        // Stand-in occluders (surfels and fitted spheres, at r_far's scale) give a distant term
        // that varies slowly over a surface: one receiver per 4×4 block. Chosen on the suite
        // (README, "Distant pass at reduced resolution"): on its mesh cases combined MAE
        // 0.0665 → 0.0674 (tuning) and 0.0479 → 0.0481 (held out) for about a ninth of the
        // distant pass's time. Atoms are the geometry and carry contact detail at their own
        // scale (molecules' MAE rose 0.034–0.053 → 0.059–0.113), and the union ORs the
        // full-resolution image-space samples in: both stay at full resolution.
        let distant_resolution = overrides.distant_resolution.unwrap_or(
            if occluders.are_the_geometry() || combine == CombineMode::Union {
                DistantResolution::Full
            } else {
                DistantResolution::Quarter
            },
        );
        let distant =
            if terms.distant { overrides.distant.unwrap_or(defaults.distant) } else { DistantMode::Off };
        // GTAO's thickness: narrow alone, the measured layers beside a distant term. What lies
        // hidden behind a thin object's back layer is then the distant occluders' to count, and
        // infinite thickness would only add the halo behind thin poles and slats. Chosen on the
        // suite (README, "GTAO thickness beside the distant term"): combined MAE 0.0332 → 0.0301
        // on the tuning cases and 0.0290 → 0.0284 held out; alone, layer thickness leaves what
        // is hidden behind sheets open (local MAE held out 0.0405 → 0.0519, shelving pod 0.038
        // → 0.108), so the local term alone keeps infinite thickness except where a tap is
        // narrow on screen (`GtaoThickness::Narrow`). Beside the distant term, narrow measured
        // worse than the layers (combined, tuning cases: 0.0266 against 0.0250).
        let distant_term_runs = distant != DistantMode::Off && occluders.count > 0;
        let gtao_thickness = overrides.gtao_thickness.unwrap_or(if distant_term_runs {
            GtaoThickness::Layers
        } else {
            defaults.gtao_thickness
        });
        let params = AoParams {
            r_far,
            max_samples: overrides.max_samples.unwrap_or(defaults.max_samples),
            pattern_seed: overrides.pattern_seed.unwrap_or(defaults.pattern_seed),
            pushback: overrides.pushback.unwrap_or(defaults.pushback),
            sphere_scale: overrides.sphere_scale.unwrap_or(defaults.sphere_scale),
            layers: overrides.layers.unwrap_or(defaults.layers),
            pattern: overrides.pattern.unwrap_or(defaults.pattern),
            sample_spheres: overrides.sample_spheres.unwrap_or(defaults.sample_spheres),
            denoise: overrides.denoise.unwrap_or(defaults.denoise),
            nd_mips: overrides.nd_mips.unwrap_or(defaults.nd_mips),
            local_method: overrides.local_method.unwrap_or(defaults.local_method),
            gtao_thickness,
            gtao_crossing: overrides.gtao_crossing.unwrap_or(defaults.gtao_crossing),
            gtao_peel: overrides.gtao_peel.unwrap_or(defaults.gtao_peel),
            gtao_slice_boost: overrides.gtao_slice_boost.unwrap_or(defaults.gtao_slice_boost),
            epsilon: overrides.epsilon.unwrap_or(defaults.epsilon),
            distant,
            combine,
            distant_accumulation,
            distant_near,
            distant_near_band: overrides
                .distant_near_band
                .unwrap_or(DEFAULT_NEAR_BAND_FRACTION * distant_near),
            falloff: overrides.falloff.unwrap_or(defaults.falloff),
            distant_resolution,
            local: terms.local,
            guard_band: overrides.guard_band.unwrap_or(defaults.guard_band),
            // Atoms are their own surface: a receiver just off one is occluded by it in full.
            sphere_skin: overrides.sphere_skin.unwrap_or(if occluders.are_the_geometry() {
                0.0
            } else {
                defaults.sphere_skin
            }),
        };
        params.validate()?;
        Ok(params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    fn sphere() -> Scene {
        crate::scene::builtin_scene("sphere").unwrap()
    }

    #[test]
    fn no_overrides_resolve_to_the_scene_defaults() {
        let scene = sphere();
        // Occluders that are not the geometry: the distant pass at quarter resolution.
        assert_eq!(
            AoParams::resolve(&AoOverrides::default(), &scene, &Occluders::default()).unwrap(),
            AoParams { distant_resolution: DistantResolution::Quarter, ..AoParams::defaults_for(&scene) }
        );
        let atoms = Occluders { source: "atoms".into(), ..Default::default() };
        assert_eq!(
            AoParams::resolve(&AoOverrides::default(), &scene, &atoms).unwrap(),
            AoParams { sphere_skin: 0.0, ..AoParams::defaults_for(&scene) }
        );
    }

    #[test]
    fn stand_in_spheres_get_a_skin_and_atoms_none_unless_given() {
        let scene = sphere();
        let fitted = AoParams::resolve(&AoOverrides::default(), &scene, &Occluders::default()).unwrap();
        assert_eq!(fitted.sphere_skin, crate::params::DEFAULT_SPHERE_SKIN);
        let atoms = Occluders { source: "atoms".into(), ..Default::default() };
        assert_eq!(AoParams::resolve(&AoOverrides::default(), &scene, &atoms).unwrap().sphere_skin, 0.0);
        let given = AoOverrides { sphere_skin: Some(0.25), ..Default::default() };
        assert_eq!(AoParams::resolve(&given, &scene, &atoms).unwrap().sphere_skin, 0.25);
        let absurd = AoOverrides { sphere_skin: Some(-1.0), ..Default::default() };
        assert!(AoParams::resolve(&absurd, &scene, &atoms).is_err());
    }

    #[test]
    fn distant_near_follows_the_r_far_used_unless_given() {
        let scene = sphere();
        let none = Occluders::default();
        let multiply = AoOverrides {
            r_far: Some(0.3),
            distant_accumulation: Some(DistantAccumulation::Multiply),
            ..Default::default()
        };
        let p = AoParams::resolve(&multiply, &scene, &none).unwrap();
        assert_eq!((p.r_far, p.distant_near), (0.3, 0.3));
        let given = AoOverrides { r_far: Some(0.3), distant_near: Some(0.0), ..Default::default() };
        assert_eq!(AoParams::resolve(&given, &scene, &none).unwrap().distant_near, 0.0);
    }

    /// The union counts overlapping occluders once: no near split, for atoms and stand-ins
    /// alike; a sum or product (which would count overlapping near ones over and over) keeps
    /// the split.
    #[test]
    fn the_union_has_no_near_split() {
        let scene = sphere();
        let atoms = Occluders { source: "atoms".into(), ..Default::default() };
        let fitted = Occluders { source: "lloyd".into(), ..Default::default() };
        let bitmask = AoOverrides {
            r_far: Some(0.3),
            distant_accumulation: Some(DistantAccumulation::Bitmask),
            ..Default::default()
        };
        let multiply =
            AoOverrides { distant_accumulation: Some(DistantAccumulation::Multiply), ..bitmask.clone() };
        let near = |o: &AoOverrides, occluders: &Occluders| {
            let p = AoParams::resolve(o, &scene, occluders).unwrap();
            (p.distant_near, p.distant_near_band)
        };
        assert_eq!(near(&bitmask, &atoms), (0.0, 0.0));
        assert_eq!(near(&bitmask, &fitted), (0.0, 0.0));
        assert_eq!(near(&multiply, &atoms), (0.3, 0.15));
        assert_eq!(near(&multiply, &fitted), (0.3, 0.15));
        let given = AoOverrides { distant_near: Some(0.2), ..bitmask.clone() };
        assert_eq!(near(&given, &atoms).0, 0.2);
    }

    #[test]
    fn gtao_thickness_is_the_layers_beside_a_distant_term() {
        let scene = sphere();
        let fitted = Occluders { source: "lloyd".into(), count: 8, ..Default::default() };
        let thickness = |o: &AoOverrides, occluders: &Occluders| {
            AoParams::resolve(o, &scene, occluders).unwrap().gtao_thickness
        };
        let local_only =
            AoOverrides { terms: Some(AoTerms { local: true, distant: false }), ..Default::default() };
        assert_eq!(thickness(&AoOverrides::default(), &fitted), GtaoThickness::Layers);
        assert_eq!(thickness(&local_only, &fitted), GtaoThickness::Narrow);
        let distant_off = AoOverrides { distant: Some(DistantMode::Off), ..Default::default() };
        assert_eq!(thickness(&distant_off, &fitted), GtaoThickness::Narrow);
        // No occluders to count what is hidden behind a sheet: infinite thickness but where a
        // tap is narrow on screen.
        assert_eq!(thickness(&AoOverrides::default(), &Occluders::default()), GtaoThickness::Narrow);
        let given = AoOverrides { gtao_thickness: Some(GtaoThickness::None), ..Default::default() };
        assert_eq!(thickness(&given, &fitted), GtaoThickness::None);
    }

    #[test]
    fn terms_switch_the_passes_off() {
        let scene = sphere();
        let none = Occluders::default();
        let only_local = AoOverrides {
            distant: Some(DistantMode::Gather),
            terms: Some(AoTerms { local: true, distant: false }),
            ..Default::default()
        };
        let p = AoParams::resolve(&only_local, &scene, &none).unwrap();
        assert_eq!((p.local, p.distant), (true, DistantMode::Off));
        let only_distant =
            AoOverrides { terms: Some(AoTerms { local: false, distant: true }), ..Default::default() };
        let p = AoParams::resolve(&only_distant, &scene, &none).unwrap();
        assert_eq!((p.local, p.distant), (false, DistantMode::Scatter));
    }

    #[test]
    fn top_overrides_win_and_resolve_validates() {
        let cli = AoOverrides { max_samples: Some(16), r_far: Some(0.2), ..Default::default() };
        let point = AoOverrides { max_samples: Some(8), ..Default::default() };
        let merged = cli.with(&point);
        assert_eq!((merged.max_samples, merged.r_far), (Some(8), Some(0.2)));
        let bad = AoOverrides { max_samples: Some(0), ..Default::default() };
        assert!(matches!(
            AoParams::resolve(&bad, &sphere(), &Occluders::default()),
            Err(Error::InvalidParameter { name: "--max-samples", .. })
        ));
    }
}
