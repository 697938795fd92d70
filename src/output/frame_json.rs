//! frame.json: everything needed to reproduce and interpret a frame (DESIGN §3 contract).
//! Fields are only ever added, never renamed. It is also a valid `--camera-json` input.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::direction_mask::MASK_DIRECTIONS;
use crate::error::Result;
use crate::gpu::{DeviceInfo, PassTiming};
use crate::params::{AoParams, DistantAccumulation, LocalMethod};
use crate::passes::gtao::{gtao_max_slices, gtao_slices, FULL_FILTER_DISC_PX, GTAO_STEPS};
use crate::scene::camera::Camera;
use crate::scene::{Occluders, Scene};
use crate::shader_interface::{MASK_RINGS, MASK_SECTORS, PATTERN_SIZE};

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FrameJson {
    pub width: u32,
    pub height: u32,
    pub view: [f32; 16],
    pub proj: [f32; 16],
    /// "zero_to_one": standard (non-reversed) Vulkan depth.
    pub depth: String,
    pub camera: CameraJson,
    pub scene: SceneJson,
    pub params: serde_json::Map<String, serde_json::Value>,
    pub device: DeviceJson,
    pub passes: Vec<PassTiming>,
    /// Fraction of pixels covered by a surface (front layer).
    pub coverage: f64,
    /// Device memory of all render targets, bytes.
    pub target_memory_bytes: u64,
    /// The distant pass's spheres: source, count, radii, per-object quality.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occluders: Option<Occluders>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CameraJson {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SceneJson {
    pub source: String,
    pub objects: usize,
    pub triangles: usize,
    /// Distant-occluder spheres (0 until a sphere set is built).
    pub spheres: usize,
    pub bounds_min: [f32; 3],
    pub bounds_max: [f32; 3],
    /// World coordinates are the file's own: the model matrix is the identity.
    pub model: [f32; 16],
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DeviceJson {
    pub name: String,
    pub driver: String,
    pub api_version: String,
}

impl FrameJson {
    pub fn new(camera: &Camera, scene: &Scene, device: &DeviceInfo, passes: Vec<PassTiming>) -> Self {
        let bounds = scene.bounds();
        FrameJson {
            width: camera.width,
            height: camera.height,
            view: camera.view.to_cols_array(),
            proj: camera.proj.to_cols_array(),
            depth: "zero_to_one".into(),
            camera: CameraJson {
                eye: camera.eye.to_array(),
                target: camera.target.to_array(),
                up: camera.up.to_array(),
                fov_y_deg: camera.fov_y_deg,
                near: camera.near,
                far: camera.far,
            },
            scene: SceneJson {
                source: scene.source.clone(),
                objects: scene.objects.len(),
                triangles: scene.triangle_count(),
                spheres: 0,
                bounds_min: bounds.min.to_array(),
                bounds_max: bounds.max.to_array(),
                model: glam::Mat4::IDENTITY.to_cols_array(),
            },
            params: serde_json::Map::new(),
            device: DeviceJson {
                name: device.name.clone(),
                driver: device.driver.clone(),
                api_version: device.api_version.clone(),
            },
            passes,
            coverage: 0.0,
            target_memory_bytes: 0,
            occluders: None,
        }
    }

    pub fn write(&self, path: &Path) -> Result<()> {
        super::write_json(path, self)
    }
}

/// The `params` object of frame.json: every AO parameter as used, in world units.
pub fn params_json(params: &AoParams) -> serde_json::Map<String, serde_json::Value> {
    let mut map = match serde_json::to_value(params) {
        Ok(serde_json::Value::Object(map)) => map,
        _ => unreachable!("AoParams serialises to an object"),
    };
    map.insert("pattern_size".into(), PATTERN_SIZE.into());
    map.insert("d_far_over_r".into(), (1.0 / params.epsilon.sqrt()).into());
    if params.denoise {
        // The filter's width per pixel: taps per side = its r_far disc radius in pixels over
        // `disc_px_per_tap`, from 1 to `max_taps_per_side`.
        map.insert(
            "denoise_width".into(),
            serde_json::json!({
                "max_taps_per_side": crate::passes::denoise::DENOISE_RADIUS,
                "disc_px_per_tap": crate::passes::denoise::DENOISE_DISC_PX_PER_TAP,
            }),
        );
    }
    if params.local && params.local_method == LocalMethod::Gtao {
        // How many slices a GTAO pixel takes: `budget` (2 · budget · taps_per_side taps ≤
        // max_samples) where its r_far disc is at least `full_filter_disc_px` in radius, else
        // budget · (full_filter_disc_px / disc)², rounded, up to `most`.
        map.insert(
            "gtao_slices".into(),
            serde_json::json!({
                "budget": gtao_slices(params.max_samples),
                "most": gtao_max_slices(params),
                "full_filter_disc_px": FULL_FILTER_DISC_PX,
                "taps_per_side": GTAO_STEPS,
            }),
        );
    }
    if params.distant_accumulation == DistantAccumulation::Bitmask {
        map.insert(
            "distant_bitmask".into(),
            serde_json::json!({
                "directions": MASK_DIRECTIONS,
                "rings": MASK_RINGS,
                "sectors": MASK_SECTORS,
                "estimator": "occlusion = popcount/K of K cosine-distributed directions, stratified \
                              (ring i: sin^2(beta) = (i + xi_u)/rings; sector j: phi = 2pi (j + xi_v)/sectors) \
                              with a per-pixel jitter xi: unbiased for the union's cosine-weighted solid angle",
            }),
        );
    }
    map
}
