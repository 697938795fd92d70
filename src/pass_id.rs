//! The registry of GPU passes: one id per pass, the single key for timer scopes, debug labels,
//! the bandwidth model, benchmark statistics, tables and frame.json.
//!
//! Every `match` on a `PassId` is exhaustive, so adding a pass means adding a variant here (and
//! its struct in `src/passes/`); the compiler then lists each place that must learn about it.

use serde::{Deserialize, Serialize};

/// A timed GPU pass. The serde names are the contract's pass names (frame.json, bench JSON).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PassId {
    /// Copies deformed vertices into the vertex buffer (animated frames only).
    VertexUpdate,
    /// ND-buffer, front faces (paper §4.1).
    NdFront,
    /// ND-buffer, nearest back faces (paper §4.1).
    NdBack,
    /// The peeled pair of ND layers behind the first (`--gtao-peel on`).
    NdPeel,
    /// The ND-buffer pyramid (`--nd-mips on`), paper §8.
    NdMips,
    /// The image-space pass's taps without its maths (benchmarks only): a bandwidth probe.
    FetchProbe,
    /// Image-space (local) AO (paper §4.2).
    ImageSpace,
    /// The local term by GTAO instead (`--local gtao`).
    Gtao,
    /// Edge-aware denoise of the local term (separable bilateral, two directions).
    Denoise,
    /// Distant occluders, scatter or gather (paper §5).
    Distant,
    /// The union of occluders' bitmask → occlusion (`--distant-accumulation bitmask`).
    DistantResolve,
    /// Edge-aware denoise of the bitmask's occlusion (same filter as `denoise`).
    DistantDenoise,
    /// The reduced-resolution distant term back to full resolution, edge-aware
    /// (`--distant-resolution half|quarter`).
    DistantUpsample,
    /// Combine and deferred shading (paper §6).
    Combine,
    /// The viewer's picture and panel (`vkao view` only): one target → the view image, then
    /// the copy to the swapchain image.
    Display,
    /// A device-local buffer copy (`vkao bench`): the device's copy bandwidth, for reference.
    CopyProbe,
}

impl PassId {
    /// Every pass, in frame order.
    pub const ALL: [PassId; 16] = [
        PassId::VertexUpdate,
        PassId::NdFront,
        PassId::NdBack,
        PassId::NdPeel,
        PassId::NdMips,
        PassId::FetchProbe,
        PassId::ImageSpace,
        PassId::Gtao,
        PassId::Denoise,
        PassId::Distant,
        PassId::DistantResolve,
        PassId::DistantUpsample,
        PassId::DistantDenoise,
        PassId::Combine,
        PassId::Display,
        PassId::CopyProbe,
    ];

    /// The contract name: frame.json, bench JSON/CSV, tables, debug labels.
    pub const fn name(self) -> &'static str {
        match self {
            PassId::VertexUpdate => "vertex_update",
            PassId::NdFront => "nd_front",
            PassId::NdBack => "nd_back",
            PassId::NdPeel => "nd_peel",
            PassId::NdMips => "nd_mips",
            PassId::FetchProbe => "fetch_probe",
            PassId::ImageSpace => "image_space",
            PassId::Gtao => "gtao",
            PassId::Denoise => "denoise",
            PassId::Distant => "distant",
            PassId::DistantResolve => "distant_resolve",
            PassId::DistantDenoise => "distant_denoise",
            PassId::DistantUpsample => "distant_upsample",
            PassId::Combine => "combine",
            PassId::Display => "display",
            PassId::CopyProbe => "copy_probe",
        }
    }

    /// Probes measure the device, not the frame: they are left out of frame totals.
    pub const fn is_probe(self) -> bool {
        match self {
            PassId::FetchProbe | PassId::CopyProbe => true,
            PassId::VertexUpdate
            | PassId::NdFront
            | PassId::NdBack
            | PassId::NdPeel
            | PassId::NdMips
            | PassId::ImageSpace
            | PassId::Gtao
            | PassId::Denoise
            | PassId::Distant
            | PassId::DistantResolve
            | PassId::DistantDenoise
            | PassId::DistantUpsample
            | PassId::Combine
            | PassId::Display => false,
        }
    }

    pub fn from_name(name: &str) -> Option<PassId> {
        PassId::ALL.into_iter().find(|id| id.name() == name)
    }
}

impl std::fmt::Display for PassId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_names_are_the_contract_names() {
        for id in PassId::ALL {
            assert_eq!(serde_json::to_value(id).unwrap(), serde_json::Value::from(id.name()));
            assert_eq!(serde_json::from_value::<PassId>(id.name().into()).unwrap(), id);
            assert_eq!(PassId::from_name(id.name()), Some(id));
        }
        let names: Vec<&str> = PassId::ALL.iter().map(|id| id.name()).collect();
        assert_eq!(
            names,
            [
                "vertex_update",
                "nd_front",
                "nd_back",
                "nd_peel",
                "nd_mips",
                "fetch_probe",
                "image_space",
                "gtao",
                "denoise",
                "distant",
                "distant_resolve",
                "distant_upsample",
                "distant_denoise",
                "combine",
                "display",
                "copy_probe"
            ]
        );
        assert_eq!(PassId::from_name("nope"), None);
    }
}
