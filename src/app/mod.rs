//! The commands behind the CLI, as library functions (tests drive them directly): one file per
//! command. Each resolves nothing itself: it receives a scene, camera and parameters already
//! resolved (`scene::load_scene_with_occluders`, [`camera::resolve_camera`],
//! `params::AoParams::resolve`) and runs the device.

pub mod bench;
pub mod camera;
pub mod eval;
pub mod reference;
pub mod render;
pub mod view;

pub use bench::{bench, BenchJob};
pub use camera::{resolve_camera, CameraArgs, DEFAULT_FOV_Y_DEG, DEFAULT_SIZE};
pub use reference::{reference, ReferenceReport};
pub use render::{render, AnimationJob, RenderJob, RenderReport};

use crate::error::{Error, Result};
use crate::gpu::Device;

/// Fails when the validation layers (if on) reported any error so far.
pub(crate) fn check_validation(device: &Device) -> Result<()> {
    match device.validation() {
        Some(v) if v.errors() > 0 => Err(Error::invalid(
            "frame",
            format!(
                "{} Vulkan validation error(s) reported (first: {})",
                v.errors(),
                v.first_error().unwrap_or_default()
            ),
        )),
        _ => Ok(()),
    }
}
