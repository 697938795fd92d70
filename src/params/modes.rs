//! The method's modes: small enums that the CLI parses (clap), frame.json records (serde,
//! lowercase) and the passes turn into shader constants.

use serde::{Deserialize, Serialize};

use crate::shader_interface::{
    COMBINE_ADD, COMBINE_MAX, COMBINE_MULTIPLY, COMBINE_UNION, DISTANT_ACCUMULATE_BITMASK,
    DISTANT_ACCUMULATE_OCCLUSION, DISTANT_ACCUMULATE_OPTICAL_DEPTH, GTAO_THICKNESS_LAYERS,
    GTAO_THICKNESS_NARROW, GTAO_THICKNESS_NONE, PATTERN_FIXED, PATTERN_INTERLEAVED, PATTERN_ROTATED,
    SAMPLE_SPHERES_AREA, SAMPLE_SPHERES_DISC,
};

/// Which ND layers the image-space pass takes occluders from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum OccluderLayers {
    /// Front and back faces (paper §4.1): hidden sides of occluders count.
    Both,
    /// Front faces only (for comparison).
    Front,
}

/// How the distant pass runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum DistantMode {
    /// Instanced sphere-of-influence billboards with additive blending (paper §5).
    Scatter,
    /// One full-screen pass looping over every sphere (baseline).
    Gather,
    /// No distant pass.
    Off,
}

/// How the distant pass sums its spheres (the accumulator's meaning).
/// Resolution of the distant pass (`--distant-resolution`): the distant term varies slowly
/// over a surface, so it can be evaluated at one receiver per 2×2 or 4×4 block of pixels and
/// brought back to full resolution by an edge-aware upsample (pass `distant_upsample`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum DistantResolution {
    Full,
    Half,
    Quarter,
}

impl DistantResolution {
    /// Pixels per side of the block one distant receiver stands for.
    pub const fn factor(self) -> u32 {
        match self {
            DistantResolution::Full => 1,
            DistantResolution::Half => 2,
            DistantResolution::Quarter => 4,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum DistantAccumulation {
    /// Σ o (the paper): accessibility 1 − clamp(Σ o).
    Add,
    /// Σ −log(1 − o): accessibility exp(−Σ) = Π (1 − o), occluders treated as independent.
    Multiply,
    /// The union (paper §8.2): a per-pixel bitmask of 128 cosine-distributed directions,
    /// spheres OR their blocked directions in; accessibility 1 − popcount/128. Hidden
    /// occluders add nothing.
    Bitmask,
}

impl DistantAccumulation {
    /// `DistantConstants::accumulate`: what the shader accumulates.
    pub fn shader_value(self) -> u32 {
        match self {
            DistantAccumulation::Add => DISTANT_ACCUMULATE_OCCLUSION,
            DistantAccumulation::Multiply => DISTANT_ACCUMULATE_OPTICAL_DEPTH,
            DistantAccumulation::Bitmask => DISTANT_ACCUMULATE_BITMASK,
        }
    }

    /// Accessibility from the accumulator value (`ao_distant`: for the bitmask, its resolved
    /// occlusion).
    pub fn accessibility(self, accumulated: f32) -> f32 {
        match self {
            DistantAccumulation::Add | DistantAccumulation::Bitmask => 1.0 - accumulated.clamp(0.0, 1.0),
            DistantAccumulation::Multiply => (-accumulated.max(0.0)).exp(),
        }
    }
}

/// How the local and distant terms are merged into one accessibility (paper §6: add).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum CombineMode {
    /// 1 − clamp(o_local + o_distant): the paper's additive combination.
    Add,
    /// a_local · a_distant.
    Multiply,
    /// 1 − max(o_local, o_distant).
    Max,
    /// One union of occluders for both terms (paper §8.2): the image-space pass's sample
    /// spheres and the distant spheres OR into one bitmask, so nothing is counted twice and no
    /// near split is needed. Needs `--local paper` and `--distant-accumulation bitmask`.
    Union,
}

impl CombineMode {
    /// `CombineConstants::mode`: the branch `combine.frag` takes.
    pub fn shader_value(self) -> u32 {
        match self {
            CombineMode::Add => COMBINE_ADD,
            CombineMode::Multiply => COMBINE_MULTIPLY,
            CombineMode::Max => COMBINE_MAX,
            CombineMode::Union => COMBINE_UNION,
        }
    }
}

/// How each pixel of the image-space pass uses the shared M×1 sampling pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum PatternMode {
    /// The paper's: every pixel uses the same offsets (structured error: ghost copies).
    Fixed,
    /// Rotated and radially shifted per pixel by interleaved gradient noise.
    Rotated,
    /// Rotated and radially shifted by a 4×4 ordered index (16 patterns per 4×4 block).
    Interleaved,
}

impl PatternMode {
    pub fn shader_value(self) -> u32 {
        match self {
            PatternMode::Fixed => PATTERN_FIXED,
            PatternMode::Rotated => PATTERN_ROTATED,
            PatternMode::Interleaved => PATTERN_INTERLEAVED,
        }
    }
}

/// How the image-space pass sizes the sphere that stands in for a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SampleSpheres {
    /// The sample's area as seen from the receiver; dropped when the receiver is inside it.
    Area,
    /// Bounded to occlude what a disc of that area occludes: the same far away, never
    /// containing the receiver close by.
    Disc,
}

impl SampleSpheres {
    pub fn shader_value(self) -> u32 {
        match self {
            SampleSpheres::Area => SAMPLE_SPHERES_AREA,
            SampleSpheres::Disc => SAMPLE_SPHERES_DISC,
        }
    }
}

/// Which method computes the local term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum LocalMethod {
    /// The paper's image-space pass (§4): sample spheres from both ND layers.
    Paper,
    /// Ground-truth-based AO (horizon search per slice) on the same ND-buffer.
    Gtao,
}

/// How thick GTAO takes what it finds along a slice to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum GtaoThickness {
    /// From a tap's front face to its back face (the ND-buffer's second layer).
    Layers,
    /// Infinitely thick (classic GTAO; thin objects cast halos).
    None,
    /// Layers where a thin tap is also narrow on screen (poles, slats: no halo), infinitely
    /// thick elsewhere (a sheet's hidden part counts as solid).
    Narrow,
}

impl GtaoThickness {
    pub fn shader_value(self) -> u32 {
        match self {
            GtaoThickness::Layers => GTAO_THICKNESS_LAYERS,
            GtaoThickness::None => GTAO_THICKNESS_NONE,
            GtaoThickness::Narrow => GTAO_THICKNESS_NARROW,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader_interface::GLSL_DEFINES;

    fn define(name: &str) -> u32 {
        GLSL_DEFINES.iter().find(|(n, _)| *n == name).map(|(_, v)| *v).expect("defined")
    }

    #[test]
    fn modes_map_to_the_shader_constants_by_name() {
        assert_eq!(CombineMode::Add.shader_value(), define("VKAO_COMBINE_ADD"));
        assert_eq!(CombineMode::Multiply.shader_value(), define("VKAO_COMBINE_MULTIPLY"));
        assert_eq!(CombineMode::Max.shader_value(), define("VKAO_COMBINE_MAX"));
        assert_eq!(DistantAccumulation::Add.shader_value(), define("VKAO_DISTANT_ACCUMULATE_OCCLUSION"));
        assert_eq!(
            DistantAccumulation::Multiply.shader_value(),
            define("VKAO_DISTANT_ACCUMULATE_OPTICAL_DEPTH")
        );
        assert_eq!(PatternMode::Fixed.shader_value(), define("VKAO_PATTERN_FIXED"));
        assert_eq!(PatternMode::Rotated.shader_value(), define("VKAO_PATTERN_ROTATED"));
        assert_eq!(PatternMode::Interleaved.shader_value(), define("VKAO_PATTERN_INTERLEAVED"));
        assert_eq!(SampleSpheres::Area.shader_value(), define("VKAO_SAMPLE_SPHERES_AREA"));
        assert_eq!(SampleSpheres::Disc.shader_value(), define("VKAO_SAMPLE_SPHERES_DISC"));
        assert_eq!(GtaoThickness::Layers.shader_value(), define("VKAO_GTAO_THICKNESS_LAYERS"));
        assert_eq!(GtaoThickness::None.shader_value(), define("VKAO_GTAO_THICKNESS_NONE"));
        assert_eq!(GtaoThickness::Narrow.shader_value(), define("VKAO_GTAO_THICKNESS_NARROW"));
    }
}
