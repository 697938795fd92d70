//! What `vkao bench --json` writes (contract: fields are added, never renamed).

use super::PassReport;
use crate::gpu::DeviceInfo;
use crate::params::DistantMode;
use crate::stats::Summary;

/// `config` of one bench run (contract: extend, never rename).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchConfigJson {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub max_samples: u32,
    pub r_far: f32,
    pub spheres: usize,
    pub distant: DistantMode,
    pub triangles: usize,
    pub coverage: f64,
    pub warmup: u32,
    pub frames: u32,
    /// Whether this run's frames alternated with the other runs' of its `vkao bench`
    /// (`--interleave`), or ran one after another.
    pub interleaved: bool,
    /// The sweep this run belongs to, as `key=value` (absent for a single run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<String>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRunJson {
    pub config: BenchConfigJson,
    pub passes: Vec<PassReport>,
    /// Median of the image-space pass's fetch-only probe at this run's size and sample count.
    pub fetch_probe_ms: Option<f64>,
    pub cpu_frame_ms: Summary,
    pub gpu_total_median_ms: f64,
    /// Device memory of all render targets, bytes.
    pub memory_bytes: u64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ProbesJson {
    /// Device-local buffer copy, 256 MiB, read + written bytes per second.
    pub copy_gb_per_s: f64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchJson {
    pub device: DeviceInfo,
    pub probes: ProbesJson,
    pub runs: Vec<BenchRunJson>,
}
