//! `vkao bench --sweep KEY=V1,V2,...`: one benchmark run per value. Values are parsed and
//! checked when the arguments are parsed, so a bad one fails before any device is created.

#[cfg(test)]
use crate::params::DistantMode;
use crate::params::{parse_on_off, AoOverrides, MAX_GTAO_SLICE_BOOST, MAX_GUARD_BAND, MAX_SPHERE_SKIN};
use crate::scene::MAX_SPHERES_PER_OBJECT;
use crate::shader_interface::PATTERN_SIZE;

/// The parameter a sweep varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepKey {
    Size,
    MaxSamples,
    Spheres,
    Distant,
    Pattern,
    Denoise,
    SampleSpheres,
    Local,
    GtaoThickness,
    GtaoCrossing,
    GtaoPeel,
    GtaoSliceBoost,
    NdMips,
    Falloff,
    DistantAccumulation,
    DistantResolution,
    GuardBand,
    SphereSkin,
}

impl SweepKey {
    pub const ALL: [SweepKey; 18] = [
        SweepKey::Size,
        SweepKey::MaxSamples,
        SweepKey::Spheres,
        SweepKey::Distant,
        SweepKey::Pattern,
        SweepKey::Denoise,
        SweepKey::SampleSpheres,
        SweepKey::Local,
        SweepKey::GtaoThickness,
        SweepKey::GtaoCrossing,
        SweepKey::GtaoPeel,
        SweepKey::GtaoSliceBoost,
        SweepKey::NdMips,
        SweepKey::Falloff,
        SweepKey::DistantAccumulation,
        SweepKey::DistantResolution,
        SweepKey::GuardBand,
        SweepKey::SphereSkin,
    ];

    /// As written on the command line and in `config.sweep` (`max_samples=16`).
    pub const fn name(self) -> &'static str {
        match self {
            SweepKey::Size => "size",
            SweepKey::MaxSamples => "max_samples",
            SweepKey::Spheres => "spheres",
            SweepKey::Distant => "distant",
            SweepKey::Pattern => "pattern",
            SweepKey::Denoise => "denoise",
            SweepKey::SampleSpheres => "sample_spheres",
            SweepKey::Local => "local",
            SweepKey::GtaoThickness => "gtao_thickness",
            SweepKey::GtaoCrossing => "gtao_crossing",
            SweepKey::GtaoPeel => "gtao_peel",
            SweepKey::GtaoSliceBoost => "gtao_slice_boost",
            SweepKey::NdMips => "nd_mips",
            SweepKey::Falloff => "falloff",
            SweepKey::DistantAccumulation => "distant_accumulation",
            SweepKey::DistantResolution => "distant_resolution",
            SweepKey::GuardBand => "guard_band",
            SweepKey::SphereSkin => "sphere_skin",
        }
    }
}

/// What one sweep point changes in the benchmarked frame.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepChange {
    /// The image size (the camera keeps its view).
    Size { width: u32, height: u32 },
    /// Distant spheres per mesh object (the sphere sets are refitted).
    SpheresPerObject(usize),
    /// AO parameters, over the command line's.
    Params(AoOverrides),
}

/// One run of a sweep: the value as written and what it changes.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub value: String,
    pub change: SweepChange,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub key: SweepKey,
    pub points: Vec<SweepPoint>,
}

impl Sweep {
    /// `key=value` of each point, as recorded in `config.sweep`.
    pub fn label(&self, point: &SweepPoint) -> String {
        format!("{}={}", self.key.name(), point.value)
    }
}

/// Largest image side a sweep accepts (devices allow at most this much, typically less; the
/// renderer checks the device's own limit).
const MAX_SIDE: u32 = 16384;

/// A mode value as the command line spells it (`gather`, `rotated`, ...), for sweep `key`.
fn mode<T: clap::ValueEnum>(key: SweepKey, value: &str) -> Result<T, String> {
    T::from_str(value, true).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|v| v.get_name().to_string())
            .collect();
        format!("{} {value:?}: {}", key.name(), names.join(", "))
    })
}

fn on_off(key: SweepKey, value: &str) -> Result<bool, String> {
    parse_on_off(value).map_err(|_| format!("{} {value:?}: on or off", key.name()))
}

fn parse_change(key: SweepKey, value: &str) -> Result<SweepChange, String> {
    // Every key but size and spheres changes one AO parameter over the command line's.
    let params = |overrides: AoOverrides| Ok(SweepChange::Params(overrides));
    let none = AoOverrides::default;
    match key {
        SweepKey::Size => {
            let (w, h) = value
                .split_once(['x', 'X'])
                .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
                .ok_or_else(|| format!("size {value:?} is not WxH"))?;
            if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
                return Err(format!("size {value:?}: sides must be 1..={MAX_SIDE}"));
            }
            Ok(SweepChange::Size { width: w, height: h })
        }
        SweepKey::MaxSamples => match value.parse::<u32>() {
            Ok(m) if (1..=PATTERN_SIZE).contains(&m) => {
                params(AoOverrides { max_samples: Some(m), ..none() })
            }
            _ => Err(format!("max_samples {value:?}: must be 1..={PATTERN_SIZE}")),
        },
        SweepKey::Spheres => match value.parse::<usize>() {
            Ok(k) if (1..=MAX_SPHERES_PER_OBJECT).contains(&k) => Ok(SweepChange::SpheresPerObject(k)),
            _ => Err(format!("spheres {value:?}: must be 1..={MAX_SPHERES_PER_OBJECT} per object")),
        },
        SweepKey::Distant => params(AoOverrides { distant: Some(mode(key, value)?), ..none() }),
        SweepKey::Pattern => params(AoOverrides { pattern: Some(mode(key, value)?), ..none() }),
        SweepKey::SampleSpheres => params(AoOverrides { sample_spheres: Some(mode(key, value)?), ..none() }),
        SweepKey::Local => params(AoOverrides { local_method: Some(mode(key, value)?), ..none() }),
        SweepKey::GtaoThickness => params(AoOverrides { gtao_thickness: Some(mode(key, value)?), ..none() }),
        SweepKey::Denoise => params(AoOverrides { denoise: Some(on_off(key, value)?), ..none() }),
        SweepKey::NdMips => params(AoOverrides { nd_mips: Some(on_off(key, value)?), ..none() }),
        SweepKey::GtaoCrossing => params(AoOverrides { gtao_crossing: Some(on_off(key, value)?), ..none() }),
        SweepKey::GtaoPeel => params(AoOverrides { gtao_peel: Some(on_off(key, value)?), ..none() }),
        SweepKey::GtaoSliceBoost => match value.parse::<u32>() {
            Ok(b) if (1..=MAX_GTAO_SLICE_BOOST).contains(&b) => {
                params(AoOverrides { gtao_slice_boost: Some(b), ..none() })
            }
            _ => Err(format!("gtao_slice_boost {value:?}: must be 1..={MAX_GTAO_SLICE_BOOST}")),
        },
        SweepKey::Falloff => params(AoOverrides { falloff: Some(on_off(key, value)?), ..none() }),
        SweepKey::DistantAccumulation => {
            params(AoOverrides { distant_accumulation: Some(mode(key, value)?), ..none() })
        }
        SweepKey::DistantResolution => {
            params(AoOverrides { distant_resolution: Some(mode(key, value)?), ..none() })
        }
        SweepKey::GuardBand => match value.parse::<f32>() {
            Ok(f) if f.is_finite() && (0.0..=MAX_GUARD_BAND).contains(&f) => {
                params(AoOverrides { guard_band: Some(f), ..none() })
            }
            _ => Err(format!(
                "guard_band {value:?}: must be a fraction of the height in [0, {MAX_GUARD_BAND}]"
            )),
        },
        SweepKey::SphereSkin => match value.parse::<f32>() {
            Ok(f) if f.is_finite() && (0.0..=MAX_SPHERE_SKIN).contains(&f) => {
                params(AoOverrides { sphere_skin: Some(f), ..none() })
            }
            _ => Err(format!("sphere_skin {value:?}: must be a sphere's radii in [0, {MAX_SPHERE_SKIN}]")),
        },
    }
}

impl std::str::FromStr for Sweep {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let (key, values) =
            text.split_once('=').ok_or_else(|| format!("expected KEY=V1,V2,..., got {text:?}"))?;
        let names: Vec<&str> = SweepKey::ALL.iter().map(|k| k.name()).collect();
        let key = SweepKey::ALL
            .into_iter()
            .find(|k| k.name() == key)
            .ok_or_else(|| format!("unknown sweep {key:?} ({})", names.join(", ")))?;
        let points = values
            .split(',')
            .map(str::trim)
            .filter(|v| !v.is_empty())
            .map(|value| Ok(SweepPoint { value: value.to_string(), change: parse_change(key, value)? }))
            .collect::<Result<Vec<_>, String>>()?;
        if points.is_empty() {
            return Err(format!("sweep {:?} has no values", key.name()));
        }
        Ok(Sweep { key, points })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_parse_into_typed_changes() {
        let sweep: Sweep = "size=320x240, 64X48".parse().unwrap();
        assert_eq!(sweep.key, SweepKey::Size);
        assert_eq!(sweep.points[1].change, SweepChange::Size { width: 64, height: 48 });
        assert_eq!(sweep.label(&sweep.points[0]), "size=320x240");
        let sweep: Sweep = "distant=gather".parse().unwrap();
        assert_eq!(
            sweep.points[0].change,
            SweepChange::Params(AoOverrides { distant: Some(DistantMode::Gather), ..Default::default() })
        );
        let sweep: Sweep = "spheres=4,16".parse().unwrap();
        assert_eq!(sweep.points[1].change, SweepChange::SpheresPerObject(16));
        let sweep: Sweep = "sphere_skin=0,2".parse().unwrap();
        assert_eq!(
            sweep.points[1].change,
            SweepChange::Params(AoOverrides { sphere_skin: Some(2.0), ..Default::default() })
        );
        let sweep: Sweep = "gtao_slice_boost=1,4".parse().unwrap();
        assert_eq!(
            sweep.points[1].change,
            SweepChange::Params(AoOverrides { gtao_slice_boost: Some(4), ..Default::default() })
        );
    }

    #[test]
    fn bad_values_fail_at_parsing() {
        for bad in [
            "size=abc",
            "size=0x10",
            "size=10",
            "max_samples=0",
            "max_samples=257",
            "max_samples=x",
            "spheres=0",
            "distant=sideways",
            "pattern=spiral",
            "denoise=maybe",
            "sphere_skin=-1",
            "sphere_skin=9",
            "sphere_skin=NaN",
            "gtao_slice_boost=0",
            "gtao_slice_boost=9",
            "gtao_slice_boost=2.5",
            "colour=red",
            "size=",
            "size",
        ] {
            assert!(bad.parse::<Sweep>().is_err(), "{bad} was accepted");
        }
    }
}
