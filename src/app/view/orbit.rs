//! The viewer's camera: orbit, pan and zoom about a target with the mouse, fly with the keys.
//! It starts from the command line's camera and, until moved, renders exactly that camera
//! (so the viewer's first frames equal `vkao render`'s for the same options).

use glam::{Quat, Vec3};

use crate::error::Result;
use crate::scene::camera::Camera;
use crate::scene::mesh::Aabb;

/// Radians of orbit per pixel of mouse motion.
const ORBIT_PER_PIXEL: f32 = 0.005;
/// The view direction stays at least this far (radians) from the up axis, so the view never flips.
const POLE_MARGIN: f32 = 0.02;
/// Zoom factor per wheel step.
const ZOOM_PER_STEP: f32 = 0.9;
/// Fly speed: scene diagonals per second.
const FLY_DIAGONALS_PER_SECOND: f32 = 0.25;

#[derive(Clone, Debug)]
pub struct OrbitCamera {
    home: Camera,
    bounds: Aabb,
    eye: Vec3,
    target: Vec3,
    up: Vec3,
    moved: bool,
}

impl OrbitCamera {
    pub fn new(home: &Camera, bounds: Aabb) -> Self {
        OrbitCamera {
            home: home.clone(),
            bounds,
            eye: home.eye,
            target: home.target,
            up: home.up.normalize(),
            moved: false,
        }
    }

    /// Back to the starting camera.
    pub fn reset(&mut self) {
        *self = OrbitCamera::new(&self.home, self.bounds);
    }

    #[cfg(test)]
    fn eye(&self) -> Vec3 {
        self.eye
    }

    #[cfg(test)]
    fn target(&self) -> Vec3 {
        self.target
    }

    fn forward(&self) -> Vec3 {
        (self.target - self.eye).normalize()
    }

    fn right(&self) -> Vec3 {
        self.forward().cross(self.up).normalize()
    }

    /// Rotates the eye about the target: `dx` about the up axis, `dy` towards or away from it
    /// (mouse pixels).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        let offset = self.eye - self.target;
        let yawed = Quat::from_axis_angle(self.up, -dx * ORBIT_PER_PIXEL) * offset;
        let angle_to_up = yawed.normalize().dot(self.up).clamp(-1.0, 1.0).acos();
        let new_angle =
            (angle_to_up + dy * ORBIT_PER_PIXEL).clamp(POLE_MARGIN, std::f32::consts::PI - POLE_MARGIN);
        // A right-handed turn about offset × up brings the offset towards up.
        let axis = yawed.cross(self.up).normalize();
        self.eye = self.target + Quat::from_axis_angle(axis, angle_to_up - new_angle) * yawed;
        self.moved = true;
    }

    /// Moves eye and target in the image plane (mouse pixels at a `height`-pixel image).
    pub fn pan(&mut self, dx: f32, dy: f32, height: u32) {
        let distance = (self.eye - self.target).length();
        // World units per pixel at the target's distance.
        let per_pixel =
            2.0 * distance * (self.home.fov_y_deg.to_radians() * 0.5).tan() / height.max(1) as f32;
        let camera_up = self.right().cross(self.forward());
        let shift = (-dx * self.right() + dy * camera_up) * per_pixel;
        self.eye += shift;
        self.target += shift;
        self.moved = true;
    }

    /// Moves the eye towards the target (`steps` > 0) or away from it.
    pub fn zoom(&mut self, steps: f32) {
        let offset = self.eye - self.target;
        let min_distance = 1e-3 * self.bounds.diagonal().max(1e-6);
        let scaled = offset * ZOOM_PER_STEP.powf(steps);
        self.eye = self.target
            + if scaled.length() < min_distance { offset.normalize() * min_distance } else { scaled };
        self.moved = true;
    }

    /// Flies eye and target along `direction` (camera space: x right, y up, z forward) for
    /// `seconds`.
    pub fn fly(&mut self, direction: Vec3, seconds: f32) {
        if direction == Vec3::ZERO || seconds <= 0.0 {
            return;
        }
        let speed = FLY_DIAGONALS_PER_SECOND * self.bounds.diagonal().max(1e-6);
        let world = direction.x * self.right() + direction.y * self.up + direction.z * self.forward();
        let step = world.normalize() * speed * seconds;
        self.eye += step;
        self.target += step;
        self.moved = true;
    }

    /// The camera for a `width`×`height` image: the starting camera itself until moved, then
    /// one whose near and far planes enclose the scene from the new eye.
    pub fn camera(&self, width: u32, height: u32) -> Result<Camera> {
        if !self.moved {
            return self.home.with_size(width, height);
        }
        let (near, far) = Camera::planes_for(&self.bounds, self.eye);
        Camera::look_at(self.eye, self.target, self.up, self.home.fov_y_deg, near, far, width, height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start() -> OrbitCamera {
        let bounds = Aabb { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) };
        let home =
            Camera::look_at(Vec3::new(0.0, 1.0, 4.0), Vec3::ZERO, Vec3::Y, 45.0, 0.5, 10.0, 64, 48).unwrap();
        OrbitCamera::new(&home, bounds)
    }

    #[test]
    fn unmoved_camera_is_the_starting_camera() {
        let orbit = start();
        let camera = orbit.camera(64, 48).unwrap();
        assert_eq!(camera.view, orbit.home.view);
        assert_eq!(camera.proj, orbit.home.proj);
    }

    #[test]
    fn orbit_keeps_the_distance_and_never_crosses_the_pole() {
        let mut orbit = start();
        let distance = (orbit.eye() - orbit.target()).length();
        orbit.orbit(300.0, 0.0);
        assert!(((orbit.eye() - orbit.target()).length() - distance).abs() < 1e-4);
        assert!((orbit.eye().y - 1.0).abs() < 1e-4, "a horizontal drag keeps the height");
        for _ in 0..100 {
            orbit.orbit(0.0, 500.0);
        }
        let to_eye = (orbit.eye() - orbit.target()).normalize();
        assert!(to_eye.dot(Vec3::Y).acos() >= POLE_MARGIN * 0.99, "stopped short of the up axis");
        assert!(orbit.camera(64, 48).is_ok(), "the view never aligns with up");
        orbit.reset();
        assert_eq!(orbit.eye(), Vec3::new(0.0, 1.0, 4.0));
    }

    #[test]
    fn zoom_pan_and_fly_move_as_named() {
        let mut orbit = start();
        let before = (orbit.eye() - orbit.target()).length();
        orbit.zoom(1.0);
        assert!(((orbit.eye() - orbit.target()).length() - before * ZOOM_PER_STEP).abs() < 1e-5);
        let target = orbit.target();
        orbit.pan(10.0, 0.0, 48);
        assert!(orbit.target().x < target.x, "dragging right moves the scene right, the camera left");
        let eye = orbit.eye();
        orbit.fly(Vec3::Z, 1.0);
        let moved = orbit.eye() - eye;
        assert!(moved.dot(orbit.forward()) > 0.0);
        assert!((moved.length() - FLY_DIAGONALS_PER_SECOND * 2.0 * 3f32.sqrt()).abs() < 1e-4);
    }
}
