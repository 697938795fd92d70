//! The viewer's controls: which key does what, and how a control changes the AO parameters.
//! Keys and scripted actions (`--at FRAME:key=NAME`) go through the same table, so a test
//! drives exactly what a user presses.

use crate::params::{
    AoOverrides, AoParams, CombineMode, DistantAccumulation, DistantMode, DistantResolution, LocalMethod,
};
use crate::passes::ViewBuffer;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    Show(ViewBuffer),
    CycleLocal,
    CycleDistant,
    CycleAccumulation,
    CycleCombine,
    CycleDistantResolution,
    ToggleDenoise,
    /// GTAO's peeled layers (`--gtao-peel`).
    TogglePeel,
    /// GTAO's slice boost where the disc is small (`--gtao-slice-boost`): 1, 2, 4, 8.
    CycleSliceBoost,
    /// Multiplies r_far.
    ScaleRFar(f32),
    /// Doubles (true) or halves max_samples.
    MoreSamples(bool),
    /// Multiplies epsilon.
    ScaleEpsilon(f32),
    TogglePlay,
    TogglePanel,
    Save,
    Screenshot,
    ResetCamera,
    Quit,
}

/// The slice boosts the O key steps through (the default, 4, among them).
const SLICE_BOOSTS: [u32; 4] = [1, 2, 4, crate::params::MAX_GTAO_SLICE_BOOST];

/// Step of the r_far keys: five presses double it.
const R_FAR_STEP: f32 = 1.148_698_4; // 2^(1/5)

/// The key table: key name (winit's character, or a named key in lower case) → action.
pub fn action_for_key(name: &str) -> Option<Action> {
    let show = |n: usize| Some(Action::Show(ViewBuffer::ALL[n]));
    match name {
        "1" => show(0),
        "2" => show(1),
        "3" => show(2),
        "4" => show(3),
        "5" => show(4),
        "6" => show(5),
        "7" => show(6),
        "8" => show(7),
        "l" | "L" => Some(Action::CycleLocal),
        "g" | "G" => Some(Action::CycleDistant),
        "b" | "B" => Some(Action::CycleAccumulation),
        "c" | "C" => Some(Action::CycleCombine),
        "v" | "V" => Some(Action::CycleDistantResolution),
        "n" | "N" => Some(Action::ToggleDenoise),
        "k" | "K" => Some(Action::TogglePeel),
        "o" | "O" => Some(Action::CycleSliceBoost),
        "r" | "R" => Some(Action::ScaleRFar(R_FAR_STEP)),
        "f" | "F" => Some(Action::ScaleRFar(1.0 / R_FAR_STEP)),
        "=" | "+" => Some(Action::MoreSamples(true)),
        "-" | "_" => Some(Action::MoreSamples(false)),
        "]" => Some(Action::ScaleEpsilon(2.0)),
        "[" => Some(Action::ScaleEpsilon(0.5)),
        "space" => Some(Action::TogglePlay),
        "h" | "H" => Some(Action::TogglePanel),
        "p" | "P" => Some(Action::Save),
        "f12" => Some(Action::Screenshot),
        "home" | "0" => Some(Action::ResetCamera),
        "escape" => Some(Action::Quit),
        _ => None,
    }
}

/// Keys held to fly: (key, direction in camera space: x right, y up, z forward).
pub fn fly_direction(name: &str) -> Option<[f32; 3]> {
    match name {
        "w" | "W" => Some([0.0, 0.0, 1.0]),
        "s" | "S" => Some([0.0, 0.0, -1.0]),
        "a" | "A" => Some([-1.0, 0.0, 0.0]),
        "d" | "D" => Some([1.0, 0.0, 0.0]),
        "e" | "E" => Some([0.0, 1.0, 0.0]),
        "q" | "Q" => Some([0.0, -1.0, 0.0]),
        _ => None,
    }
}

fn next<T: Copy + PartialEq>(cycle: &[T], current: T) -> T {
    let at = cycle.iter().position(|c| *c == current).map_or(0, |i| i + 1);
    cycle[at % cycle.len()]
}

/// The overrides after a parameter control, from the parameters in use; `None` for actions
/// that are not parameter changes. The caller resolves them (`AoParams::resolve`), so derived
/// parameters (the near split follows r_far) and validation stay those of the command line.
pub fn changed_overrides(action: Action, overrides: &AoOverrides, current: &AoParams) -> Option<AoOverrides> {
    let mut next_overrides = overrides.clone();
    match action {
        Action::CycleLocal => {
            next_overrides.local_method =
                Some(next(&[LocalMethod::Gtao, LocalMethod::Paper], current.local_method));
        }
        Action::CycleDistant => {
            let cycle = [DistantMode::Scatter, DistantMode::Gather, DistantMode::Off];
            next_overrides.distant = Some(next(&cycle, current.distant));
        }
        Action::CycleAccumulation => {
            let cycle =
                [DistantAccumulation::Bitmask, DistantAccumulation::Multiply, DistantAccumulation::Add];
            next_overrides.distant_accumulation = Some(next(&cycle, current.distant_accumulation));
        }
        Action::CycleCombine => {
            let cycle = [CombineMode::Max, CombineMode::Add, CombineMode::Multiply, CombineMode::Union];
            next_overrides.combine = Some(next(&cycle, current.combine));
        }
        Action::CycleDistantResolution => {
            let cycle = [DistantResolution::Full, DistantResolution::Half, DistantResolution::Quarter];
            next_overrides.distant_resolution = Some(next(&cycle, current.distant_resolution));
        }
        Action::ToggleDenoise => next_overrides.denoise = Some(!current.denoise),
        Action::TogglePeel => next_overrides.gtao_peel = Some(!current.gtao_peel),
        Action::CycleSliceBoost => {
            next_overrides.gtao_slice_boost = Some(next(&SLICE_BOOSTS, current.gtao_slice_boost));
        }
        Action::ScaleRFar(factor) => next_overrides.r_far = Some(current.r_far * factor),
        Action::MoreSamples(more) => {
            let samples = if more { current.max_samples.saturating_mul(2) } else { current.max_samples / 2 };
            next_overrides.max_samples = Some(samples);
        }
        Action::ScaleEpsilon(factor) => next_overrides.epsilon = Some(current.epsilon * factor),
        _ => return None,
    }
    Some(next_overrides)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{load_scene_with_occluders, OccluderArgs};

    #[test]
    fn every_view_has_a_number_key_and_keys_are_unambiguous() {
        for (index, view) in ViewBuffer::ALL.iter().enumerate() {
            assert_eq!(action_for_key(&(index + 1).to_string()), Some(Action::Show(*view)));
        }
        // A fly key is never also an action key (holding W must not toggle anything).
        for key in ["w", "a", "s", "d", "q", "e"] {
            assert!(fly_direction(key).is_some());
            assert_eq!(action_for_key(key), None, "{key}");
        }
        assert_eq!(action_for_key("z"), None);
    }

    #[test]
    fn parameter_controls_change_what_they_name_and_resolve() {
        let (scene, occluders) =
            load_scene_with_occluders("sphere-on-plane", &OccluderArgs::default()).unwrap();
        let overrides = AoOverrides::default();
        let params = AoParams::resolve(&overrides, &scene, &occluders).unwrap();
        let apply = |action| {
            let changed = changed_overrides(action, &overrides, &params).expect("a parameter control");
            AoParams::resolve(&changed, &scene, &occluders).unwrap()
        };
        let wider = apply(Action::ScaleRFar(R_FAR_STEP));
        assert!((wider.r_far / params.r_far - R_FAR_STEP).abs() < 1e-6);
        // Derived values follow, as on the command line: with the product the near split is r_far.
        let multiply =
            AoOverrides { distant_accumulation: Some(DistantAccumulation::Multiply), ..overrides.clone() };
        let params_multiply = AoParams::resolve(&multiply, &scene, &occluders).unwrap();
        let changed = changed_overrides(Action::ScaleRFar(R_FAR_STEP), &multiply, &params_multiply).unwrap();
        let wider_multiply = AoParams::resolve(&changed, &scene, &occluders).unwrap();
        assert_eq!(wider_multiply.distant_near, wider_multiply.r_far);
        assert_eq!(apply(Action::MoreSamples(true)).max_samples, params.max_samples * 2);
        assert_eq!(apply(Action::MoreSamples(false)).max_samples, params.max_samples / 2);
        assert_eq!(apply(Action::ToggleDenoise).denoise, !params.denoise);
        assert_eq!(apply(Action::TogglePeel).gtao_peel, !params.gtao_peel);
        assert_eq!(apply(Action::CycleSliceBoost).gtao_slice_boost, 8, "from the default 4");
        assert_ne!(apply(Action::CycleLocal).local_method, params.local_method);
        assert_ne!(apply(Action::CycleDistant).distant, params.distant);
        assert_ne!(apply(Action::CycleAccumulation).distant_accumulation, params.distant_accumulation);
        assert_ne!(apply(Action::CycleCombine).combine, params.combine);
        assert_ne!(apply(Action::CycleDistantResolution).distant_resolution, params.distant_resolution);
        assert!((apply(Action::ScaleEpsilon(2.0)).epsilon / params.epsilon - 2.0).abs() < 1e-6);
        assert_eq!(changed_overrides(Action::Save, &overrides, &params), None);
    }

    #[test]
    fn cycles_wrap_around() {
        let cycle = [DistantMode::Scatter, DistantMode::Gather, DistantMode::Off];
        assert_eq!(next(&cycle, DistantMode::Off), DistantMode::Scatter);
        assert_eq!(next(&cycle, DistantMode::Scatter), DistantMode::Gather);
    }
}
