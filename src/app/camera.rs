//! The camera of a command: `--camera-json`, or `--eye/--target/--up/--fov-y/--size` with
//! whatever is missing derived from the scene's bounds.

use glam::Vec3;
use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::scene::camera::Camera;
use crate::scene::Scene;

/// Camera options as given on the command line; anything missing is derived from the scene.
#[derive(Debug, Clone, Default)]
pub struct CameraArgs {
    pub eye: Option<Vec3>,
    pub target: Option<Vec3>,
    pub up: Option<Vec3>,
    pub fov_y_deg: Option<f32>,
    pub size: Option<(u32, u32)>,
    pub camera_json: Option<PathBuf>,
}

pub const DEFAULT_SIZE: (u32, u32) = (1024, 768);
pub const DEFAULT_FOV_Y_DEG: f32 = 45.0;

pub fn resolve_camera(args: &CameraArgs, scene: &Scene) -> Result<Camera> {
    let bounds = scene.bounds();
    let extent = bounds.max - bounds.min;
    if !extent.is_finite() || extent.max_element() <= 0.0 || bounds.diagonal() >= f32::MAX / 4.0 {
        return Err(Error::invalid(
            "--scene",
            format!(
                "{}: the scene has zero or non-finite extent ({:?} to {:?})",
                scene.source, bounds.min, bounds.max
            ),
        ));
    }
    if let Some(path) = &args.camera_json {
        if args.eye.is_some() || args.target.is_some() || args.up.is_some() || args.fov_y_deg.is_some() {
            return Err(Error::invalid(
                "--camera-json",
                "cannot be combined with --eye/--target/--up/--fov-y",
            ));
        }
        let camera = Camera::from_json_file(path)?;
        if let Some(size) = args.size {
            if size != (camera.width, camera.height) {
                return Err(Error::invalid("--size", "differs from the size in --camera-json"));
            }
        }
        return Ok(camera);
    }
    let (width, height) = args.size.unwrap_or(DEFAULT_SIZE);
    let fov = args.fov_y_deg.unwrap_or(DEFAULT_FOV_Y_DEG);
    let bounds = scene.bounds();
    let up = args.up.unwrap_or(Vec3::Y);
    if args.eye.is_none() && args.target.is_none() {
        return Camera::framing_up(&bounds, width, height, fov, up);
    }
    let target = args.target.unwrap_or_else(|| bounds.center());
    let eye = match args.eye {
        Some(eye) => eye,
        None => Camera::framing_up(&bounds, width, height, fov, up)?.eye,
    };
    let (near, far) = Camera::planes_for(&bounds, eye);
    Camera::look_at(eye, target, up, fov, near, far, width, height)
}
