//! `FrameUniforms`: the per-frame constants every pass sees at set 0, binding 0.

use bytemuck::{Pod, Zeroable};
use glam::Mat4;

use crate::scene::camera::Camera;

/// Mirrors `glsl/include/frame.glsl` (std140: mat4 and vec4 members only, so no padding).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view: [f32; 16],
    pub proj: [f32; 16],
    pub inv_proj: [f32; 16],
    pub normal_view: [f32; 16],
    pub inv_view: [f32; 16],
    /// width, height, 1/width, 1/height
    pub viewport: [f32; 4],
    /// near, far, 0, 0
    pub clip: [f32; 4],
    /// 1/P00, 1/P11, P20, P21: for a perspective projection with w = −z,
    /// view.xy / depth = (ndc + zw) · xy.
    pub unproject: [f32; 4],
    /// The picture within the frame: x0, y0, x1, y1 in pixels (end exclusive); the rest of
    /// the frame is guard band.
    pub visible: [i32; 4],
}

impl FrameUniforms {
    /// `camera` sees the whole frame (guard band included); `visible` is the picture in it.
    pub fn from_camera(camera: &Camera, visible: ash::vk::Rect2D) -> Self {
        let (w, h) = (camera.width as f32, camera.height as f32);
        // Normals transform with the inverse transpose; for a rigid look-at view it equals the
        // view's rotation, but a --camera-json view may carry scale.
        let normal_view = Mat4::from_mat3(glam::Mat3::from_mat4(camera.view).inverse().transpose());
        FrameUniforms {
            view: camera.view.to_cols_array(),
            proj: camera.proj.to_cols_array(),
            inv_proj: camera.proj.inverse().to_cols_array(),
            normal_view: normal_view.to_cols_array(),
            inv_view: camera.view.inverse().to_cols_array(),
            viewport: [w, h, 1.0 / w, 1.0 / h],
            clip: [camera.near, camera.far, 0.0, 0.0],
            unproject: [
                1.0 / camera.proj.x_axis.x,
                1.0 / camera.proj.y_axis.y,
                camera.proj.z_axis.x,
                camera.proj.z_axis.y,
            ],
            visible: [
                visible.offset.x,
                visible.offset.y,
                visible.offset.x + visible.extent.width as i32,
                visible.offset.y + visible.extent.height as i32,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn std140_layout_matches_frame_glsl() {
        assert_eq!(offset_of!(FrameUniforms, view), 0);
        assert_eq!(offset_of!(FrameUniforms, proj), 64);
        assert_eq!(offset_of!(FrameUniforms, inv_proj), 128);
        assert_eq!(offset_of!(FrameUniforms, normal_view), 192);
        assert_eq!(offset_of!(FrameUniforms, inv_view), 256);
        assert_eq!(offset_of!(FrameUniforms, viewport), 320);
        assert_eq!(offset_of!(FrameUniforms, clip), 336);
        assert_eq!(offset_of!(FrameUniforms, unproject), 352);
        assert_eq!(offset_of!(FrameUniforms, visible), 368);
        assert_eq!(size_of::<FrameUniforms>(), 384);
    }
}
