//! A sphere: the occluder primitive of the distant-occluder pass (paper §5) and of molecules.

use glam::Vec3;

#[repr(C)]
#[derive(
    Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
pub struct Sphere {
    pub center: [f32; 3],
    pub radius: f32,
}

impl Sphere {
    pub fn new(center: Vec3, radius: f32) -> Self {
        Sphere { center: center.to_array(), radius }
    }

    pub fn center(&self) -> Vec3 {
        Vec3::from(self.center)
    }
}
