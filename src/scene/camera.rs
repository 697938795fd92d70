//! The camera: look-at view, Vulkan perspective projection, auto-framing, and `--camera-json`.
//!
//! Conventions (DESIGN §2): right-handed world, view space looks down −Z (glam's right-handed `look_at`); clip
//! space is Vulkan's, y down (NDC y = −1 is image row 0), depth 0..1. Matrices are column-major.

use glam::{Mat4, Vec3, Vec4};
use std::path::Path;

use super::Aabb;
use crate::error::{Error, Result};

/// Largest image side accepted before asking the device (keeps allocations sane on typos).
pub const MAX_IMAGE_SIDE: u32 = 16384;

#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    pub width: u32,
    pub height: u32,
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
    pub view: Mat4,
    pub proj: Mat4,
}

fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(Error::invalid(
            "--size",
            format!("{width}x{height}: each side must be 1..={MAX_IMAGE_SIDE}"),
        ));
    }
    Ok(())
}

fn check_fov(fov_y_deg: f32) -> Result<()> {
    if !(fov_y_deg.is_finite() && fov_y_deg > 0.1 && fov_y_deg < 179.0) {
        return Err(Error::invalid("--fov-y", format!("{fov_y_deg} degrees: must be in (0.1, 179)")));
    }
    Ok(())
}

fn finite(name: &'static str, v: Vec3) -> Result<Vec3> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(name, format!("{v} is not finite")))
    }
}

/// Vulkan projection: right-handed view space in, depth 0..1 and y down out.
pub fn vulkan_perspective(fov_y_rad: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    glam::camera::rh::proj::vulkan::perspective(fov_y_rad, aspect, near, far)
}

impl Camera {
    #[allow(clippy::too_many_arguments)]
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y_deg: f32,
        near: f32,
        far: f32,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        check_size(width, height)?;
        let (eye, target, up) = (finite("--eye", eye)?, finite("--target", target)?, finite("--up", up)?);
        let forward = target - eye;
        if forward.length() <= 1e-6 * eye.abs().max_element().max(1.0) {
            return Err(Error::invalid("--eye/--target", "eye and target coincide"));
        }
        if up.length() == 0.0 || forward.normalize().cross(up.normalize()).length() < 1e-4 {
            return Err(Error::invalid("--up", format!("{up} is zero or parallel to the view direction")));
        }
        check_fov(fov_y_deg)?;
        if !(near.is_finite() && far.is_finite() && near > 0.0 && far > near) {
            return Err(Error::invalid("near/far", format!("near {near}, far {far}: need 0 < near < far")));
        }
        let view = glam::camera::rh::view::look_at_mat4(eye, target, up);
        let proj = vulkan_perspective(fov_y_deg.to_radians(), width as f32 / height as f32, near, far);
        Ok(Camera { width, height, eye, target, up, fov_y_deg, near, far, view, proj })
    }

    /// The same view at another image size (the projection follows the new aspect ratio).
    pub fn with_size(&self, width: u32, height: u32) -> Result<Self> {
        Self::look_at(self.eye, self.target, self.up, self.fov_y_deg, self.near, self.far, width, height)
    }

    /// The same view through a frame `border` pixels wider on every side, on the same pixel
    /// grid: pixel (x, y) of this camera is pixel (x + border, y + border) of the result. The
    /// projection is squeezed in x and y (clip xy · w/W, h/H), so any projection, off-centre
    /// ones from `--camera-json` included, keeps its rays.
    pub fn with_border(&self, border: u32) -> Camera {
        if border == 0 {
            return self.clone();
        }
        let (width, height) = (self.width + 2 * border, self.height + 2 * border);
        let squeeze = Mat4::from_scale(Vec3::new(
            self.width as f32 / width as f32,
            self.height as f32 / height as f32,
            1.0,
        ));
        let widen = height as f32 / self.height as f32;
        let fov_y_deg = (2.0 * ((0.5 * self.fov_y_deg.to_radians()).tan() * widen).atan()).to_degrees();
        Camera { width, height, fov_y_deg, proj: squeeze * self.proj, ..self.clone() }
    }

    /// Near and far planes that enclose `bounds` seen from `eye` (with margin), so depth
    /// precision is spent on the scene and nothing is clipped.
    pub fn planes_for(bounds: &Aabb, eye: Vec3) -> (f32, f32) {
        let radius = 0.5 * bounds.diagonal().max(1e-6);
        let distance = (bounds.center() - eye).length();
        let far = (distance + radius) * 1.01;
        let near = (distance - radius).max(far * 1e-4).max(1e-5) * 0.99;
        (near, far)
    }

    /// A camera that frames `bounds` from above and in front (a 3/4 view, +y up): the closest
    /// distance along that direction at which all eight corners of the box are inside the view
    /// (with a 4% margin), so the scene fills the frame rather than its bounding sphere.
    pub fn framing(bounds: &Aabb, width: u32, height: u32, fov_y_deg: f32) -> Result<Self> {
        Self::framing_up(bounds, width, height, fov_y_deg, Vec3::Y)
    }

    /// [`Camera::framing`] for a scene whose up direction is `up` (a z-up CAD part is seen
    /// from above and in front of its own ground, not from its side).
    pub fn framing_up(bounds: &Aabb, width: u32, height: u32, fov_y_deg: f32, up: Vec3) -> Result<Self> {
        check_size(width, height)?;
        check_fov(fov_y_deg)?;
        let (side, world_up, front) = up_frame(up)?;
        let aspect = width as f32 / height as f32;
        let tan_y = (0.5 * fov_y_deg.to_radians()).tan();
        let tan_x = tan_y * aspect;
        let target = bounds.center();
        let toward_eye = (0.55 * side + 0.5 * world_up + 1.0 * front).normalize();
        let right = world_up.cross(toward_eye).normalize();
        let up = toward_eye.cross(right);
        let mut distance: f32 = 1e-4 * bounds.diagonal().max(1e-6);
        for corner in bounds.corners() {
            let corner = corner - target;
            // In camera axes: the corner sits `z` toward the eye, so it is `distance - z` deep.
            let (x, y, z) = (corner.dot(right), corner.dot(up), corner.dot(toward_eye));
            distance = distance.max(z + x.abs() / tan_x).max(z + y.abs() / tan_y);
        }
        let eye = target + toward_eye * distance * 1.04;
        let (near, far) = Self::planes_for(bounds, eye);
        Self::look_at(eye, target, world_up, fov_y_deg, near, far, width, height)
    }

    /// Reads `{ "width", "height", "view": [16], "proj": [16] }` (column-major); the
    /// frame.json that `vkao render` writes is accepted as is. The matrices are used exactly as
    /// given; eye, target and planes are derived from them for reporting.
    pub fn from_json_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?;
        Self::from_json_str(&text).map_err(|message| Error::Camera { path: path.into(), message })
    }

    pub fn from_json_str(text: &str) -> std::result::Result<Self, String> {
        #[derive(serde::Deserialize)]
        struct CameraJson {
            width: u32,
            height: u32,
            view: [f32; 16],
            proj: [f32; 16],
            #[serde(default)]
            camera: Option<CameraBlock>,
        }
        #[derive(serde::Deserialize)]
        struct CameraBlock {
            target: Option<[f32; 3]>,
            up: Option<[f32; 3]>,
        }
        let parsed: CameraJson = serde_json::from_str(text).map_err(|e| format!("not a camera JSON: {e}"))?;
        check_size(parsed.width, parsed.height).map_err(|e| e.to_string())?;
        if parsed.view.iter().chain(parsed.proj.iter()).any(|v| !v.is_finite()) {
            return Err("view/proj contain non-finite numbers".into());
        }
        let view = Mat4::from_cols_array(&parsed.view);
        let proj = Mat4::from_cols_array(&parsed.proj);
        if view.determinant().abs() < 1e-12 || proj.determinant().abs() < 1e-20 {
            return Err("view or proj matrix is singular".into());
        }
        let inverse_view = view.inverse();
        let eye = inverse_view.transform_point3(Vec3::ZERO);
        let forward = inverse_view.transform_vector3(Vec3::NEG_Z).normalize();
        // Perspective with depth 0..1, right-handed: z_clip = m22 z + m32, w = -z. Every
        // pass un-projects with w = -z (the distant pass's billboards and reverse depth too), so
        // an orthographic or otherwise different last row is refused rather than misdrawn.
        let last_row = proj.row(3);
        if (last_row - Vec4::new(0.0, 0.0, -1.0, 0.0)).abs().max_element() > 1e-6 {
            return Err(format!(
                "proj is not a perspective projection with w = -z (its last row is {:?})",
                last_row.to_array()
            ));
        }
        let (m22, m32) = (proj.z_axis.z, proj.w_axis.z);
        let near = m32 / m22;
        let far = m32 / (m22 + 1.0);
        if !(near.is_finite() && far.is_finite() && near > 0.0 && far > near) {
            return Err(format!("proj is not a 0..1-depth perspective projection (near {near}, far {far})"));
        }
        let fov_y_deg = (2.0 * (1.0 / proj.y_axis.y.abs()).atan()).to_degrees();
        let block = parsed.camera;
        let target = block.as_ref().and_then(|c| c.target).map(Vec3::from).unwrap_or(eye + forward);
        let up = block
            .as_ref()
            .and_then(|c| c.up)
            .map(Vec3::from)
            .unwrap_or_else(|| inverse_view.transform_vector3(Vec3::Y));
        Ok(Camera {
            width: parsed.width,
            height: parsed.height,
            eye,
            target,
            up,
            fov_y_deg,
            near,
            far,
            view,
            proj,
        })
    }

    /// Pixels per world unit at linear view depth 1 (vertically): a length L at depth d spans
    /// L · pixel_focal / d pixels. Used by the image-space pass and its bandwidth model alike.
    pub fn pixel_focal(&self) -> f32 {
        self.proj.y_axis.y.abs() * self.height as f32 * 0.5
    }

    /// View-space position of pixel centre (col+0.5, row+0.5) at linear depth `depth`.
    pub fn unproject(&self, col: f32, row: f32, depth: f32) -> Vec3 {
        let ndc_x = (col + 0.5) / self.width as f32 * 2.0 - 1.0;
        let ndc_y = (row + 0.5) / self.height as f32 * 2.0 - 1.0;
        let at_far = self.proj.inverse() * Vec4::new(ndc_x, ndc_y, 1.0, 1.0);
        let ray = at_far.truncate() / at_far.w;
        ray * (depth / -ray.z)
    }

    /// Pixel (col, row as floats, continuous) of a world-space point, and its linear depth.
    pub fn project(&self, world: Vec3) -> (f32, f32, f32) {
        let view = self.view.transform_point3(world);
        let clip = self.proj * view.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let col = (ndc.x + 1.0) * 0.5 * self.width as f32;
        let row = (ndc.y + 1.0) * 0.5 * self.height as f32;
        (col, row, -view.z)
    }
}

/// A right-handed frame (side, up, front) around the unit `up`, with side × up = front: for
/// +y up exactly (x, y, z), so the y-up framing is unchanged; for +z up (x, z, −y).
pub fn up_frame(up: Vec3) -> Result<(Vec3, Vec3, Vec3)> {
    if !up.is_finite() || up.length() == 0.0 {
        return Err(Error::invalid("--up", format!("{up} is not a direction")));
    }
    let up = up.normalize();
    let reference = if up.x.abs() < 0.9 { Vec3::X } else { Vec3::Z };
    let side = (reference - reference.dot(up) * up).normalize();
    Ok((side, up, side.cross(up)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_border_keeps_every_pixel_ray() {
        let cam =
            Camera::look_at(Vec3::new(1.0, 2.0, 5.0), Vec3::ZERO, Vec3::Y, 50.0, 0.5, 20.0, 160, 90).unwrap();
        let wide = cam.with_border(12);
        assert_eq!((wide.width, wide.height), (184, 114));
        assert!((wide.pixel_focal() - cam.pixel_focal()).abs() < 1e-3);
        for (col, row) in [(0.0, 0.0), (159.0, 89.0), (37.0, 61.0)] {
            let a = cam.unproject(col, row, 3.0);
            let b = wide.unproject(col + 12.0, row + 12.0, 3.0);
            assert!((a - b).length() < 1e-4, "pixel ({col}, {row}): {a} vs {b}");
        }
        // The reported field of view is the wider frame's.
        let direct =
            Camera::look_at(cam.eye, cam.target, cam.up, wide.fov_y_deg, 0.5, 20.0, 184, 114).unwrap();
        assert!(direct.proj.abs_diff_eq(wide.proj, 1e-5), "{} vs {}", direct.proj, wide.proj);
    }

    #[test]
    fn projection_is_y_down_and_depth_zero_to_one() {
        let cam =
            Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 60.0, 1.0, 10.0, 100, 50).unwrap();
        // A point above the target lands in the top half (row < height/2).
        let (_, row, depth) = cam.project(Vec3::new(0.0, 1.0, 0.0));
        assert!(row < 25.0);
        assert!((depth - 5.0).abs() < 1e-5);
        let near_clip = cam.proj * Vec4::new(0.0, 0.0, -1.0, 1.0);
        let far_clip = cam.proj * Vec4::new(0.0, 0.0, -10.0, 1.0);
        assert!((near_clip.z / near_clip.w).abs() < 1e-6);
        assert!((far_clip.z / far_clip.w - 1.0).abs() < 1e-6);
    }

    #[test]
    fn json_round_trip_reproduces_matrices_and_planes() {
        let cam = Camera::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y, 45.0, 0.5, 20.0, 640, 480)
            .unwrap();
        let json = serde_json::json!({
            "width": 640, "height": 480,
            "view": cam.view.to_cols_array(), "proj": cam.proj.to_cols_array(),
            "camera": { "target": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0] }
        });
        let back = Camera::from_json_str(&json.to_string()).unwrap();
        assert_eq!(back.view, cam.view);
        assert_eq!(back.proj, cam.proj);
        assert!((back.near - 0.5).abs() < 1e-4 && (back.far - 20.0).abs() < 1e-2);
        assert!((back.fov_y_deg - 45.0).abs() < 1e-3);
        assert!((back.eye - cam.eye).length() < 1e-4);
    }

    #[test]
    fn rejects_degenerate_input() {
        let ok = |e: Vec3, t: Vec3, up: Vec3, fov: f32, w: u32| {
            Camera::look_at(e, t, up, fov, 0.1, 10.0, w, w).is_ok()
        };
        assert!(!ok(Vec3::ONE, Vec3::ONE, Vec3::Y, 60.0, 64));
        assert!(!ok(Vec3::Y, Vec3::ZERO, Vec3::Y, 60.0, 64));
        assert!(!ok(Vec3::Z, Vec3::ZERO, Vec3::Y, 0.0, 64));
        assert!(!ok(Vec3::new(f32::NAN, 0.0, 1.0), Vec3::ZERO, Vec3::Y, 60.0, 64));
        assert!(!ok(Vec3::Z, Vec3::ZERO, Vec3::Y, 60.0, 0));
        assert!(!ok(Vec3::Z, Vec3::ZERO, Vec3::Y, 60.0, 100_000));
        assert!(Camera::from_json_str("{}").is_err());
        assert!(Camera::from_json_str("not json").is_err());
    }

    #[test]
    fn framing_with_z_up_looks_down_on_the_scene() {
        let bounds = Aabb { min: Vec3::new(-2.0, -1.0, 0.0), max: Vec3::new(3.0, 1.0, 2.0) };
        let y_up = Camera::framing(&bounds, 200, 100, 40.0).unwrap();
        assert_eq!(Camera::framing_up(&bounds, 200, 100, 40.0, Vec3::Y).unwrap().view, y_up.view);
        let cam = Camera::framing_up(&bounds, 200, 100, 40.0, Vec3::Z).unwrap();
        assert!(cam.up.z > 0.8, "the picture's up leans to +z: {}", cam.up);
        assert!(cam.eye.z > bounds.center().z, "the eye is above the scene: {}", cam.eye);
        for corner in bounds.corners() {
            let (col, row, _) = cam.project(corner);
            assert!((0.0..=200.0).contains(&col) && (0.0..=100.0).contains(&row), "{corner}");
        }
        // Up in the picture is +z: the top of the box projects above its bottom.
        let (_, top, _) = cam.project(Vec3::new(0.0, 0.0, 2.0));
        let (_, bottom, _) = cam.project(Vec3::ZERO);
        assert!(top < bottom);
        assert!(Camera::framing_up(&bounds, 200, 100, 40.0, Vec3::ZERO).is_err());
    }

    #[test]
    fn framing_keeps_the_bounds_in_view() {
        let bounds = Aabb { min: Vec3::new(-2.0, 0.0, -1.0), max: Vec3::new(3.0, 2.0, 1.0) };
        let cam = Camera::framing(&bounds, 200, 100, 40.0).unwrap();
        for corner in bounds.corners() {
            let (col, row, depth) = cam.project(corner);
            assert!(
                (0.0..=200.0).contains(&col) && (0.0..=100.0).contains(&row),
                "corner {corner} at {col},{row}"
            );
            assert!(depth > cam.near && depth < cam.far);
        }
    }
}
