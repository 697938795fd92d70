//! Sphere geometry for the reference (molecules, sphere sets): exact ray–sphere tests through a
//! BVH over the spheres' boxes, since a molecule has tens of thousands of atoms.

use glam::Vec3;

use super::bvh::{Bvh, Primitives, Ray, SurfaceHit};
use crate::scene::{Aabb, Sphere};

#[derive(Clone, Copy, Debug)]
struct Ball {
    center: Vec3,
    radius: f32,
}

impl Ball {
    /// Nearest crossing of the sphere's surface in `(t_min, t_max)`, entering or leaving: a ray
    /// starting inside hits where it leaves. (Hemisphere rays start inside another sphere only
    /// within the ray offset of a seam between two atoms, so no cap-independent rule is needed.)
    ///
    /// The discriminant is formed from the ray's closest-approach vector (Haines et al., Ray
    /// Tracing Gems ch. 7) rather than `b² − c`, which loses all precision for small spheres
    /// far from the ray origin.
    #[inline(always)]
    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<f32> {
        let to_origin = ray.origin - self.center;
        let b = to_origin.dot(ray.direction);
        let closest = to_origin - b * ray.direction;
        let discriminant = self.radius * self.radius - closest.length_squared();
        if discriminant < 0.0 {
            return None;
        }
        let h = discriminant.sqrt();
        let (near, far) = (-b - h, -b + h);
        if near > t_min && near < t_max {
            Some(near)
        } else if far > t_min && far < t_max {
            Some(far)
        } else {
            None
        }
    }
}

impl Primitives for Vec<Ball> {
    #[inline(always)]
    fn intersect(&self, index: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<f32> {
        self[index].intersect(ray, t_min, t_max)
    }
}

/// A set of spheres, ready for ray queries.
pub struct SphereSet {
    bvh: Bvh,
    balls: Vec<Ball>,
}

impl SphereSet {
    /// The spheres must have finite centres and finite positive radii (checked by the caller).
    pub fn new(spheres: &[Sphere]) -> Self {
        let balls: Vec<Ball> =
            spheres.iter().map(|s| Ball { center: s.center(), radius: s.radius }).collect();
        let bounds: Vec<Aabb> =
            balls.iter().map(|b| Aabb { min: b.center - b.radius, max: b.center + b.radius }).collect();
        let (bvh, order) = Bvh::build(&bounds);
        let balls = order.iter().map(|&i| balls[i as usize]).collect();
        SphereSet { bvh, balls }
    }

    #[cfg(test)]
    fn count(&self) -> usize {
        self.balls.len()
    }

    pub fn closest_hit(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<SurfaceHit> {
        let (index, t) = self.bvh.closest_hit(&self.balls, ray, t_min, t_max)?;
        let ball = &self.balls[index];
        let normal = (ray.origin + t * ray.direction - ball.center).try_normalize().unwrap_or(-ray.direction);
        // Put the point back onto the surface, so the ray offset starts from the true surface.
        let point = ball.center + ball.radius * normal;
        Some(SurfaceHit { t, point, geometric_normal: normal, shading_normal: normal })
    }

    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.bvh.any_hit(&self.balls, ray, 0.0, t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_hits_from_outside_and_inside() {
        let set = SphereSet::new(&[
            Sphere::new(Vec3::new(0.0, 0.0, -5.0), 1.0),
            Sphere::new(Vec3::new(3.0, 0.0, 0.0), 0.5),
        ]);
        assert_eq!(set.count(), 2);
        let hit = set.closest_hit(&Ray::new(Vec3::ZERO, Vec3::NEG_Z), 0.0, f32::INFINITY).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-6);
        assert!((hit.geometric_normal - Vec3::Z).length() < 1e-6);
        assert!((hit.point - Vec3::new(0.0, 0.0, -4.0)).length() < 1e-6);
        // From inside the sphere the far side is hit.
        let inside = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::X);
        assert!((set.closest_hit(&inside, 0.0, f32::INFINITY).unwrap().t - 1.0).abs() < 1e-6);
        assert!(set.occluded(&inside, 1.5) && !set.occluded(&inside, 0.5));
        // Grazing miss and a cap that stops short.
        assert!(!set.occluded(&Ray::new(Vec3::new(0.0, 1.001, 0.0), Vec3::NEG_Z), f32::INFINITY));
        assert!(!set.occluded(&Ray::new(Vec3::ZERO, Vec3::NEG_Z), 3.9));
    }

    #[test]
    fn small_far_spheres_keep_their_precision() {
        // A 1e-3 sphere at distance 1e4: the naive b² − c discriminant cancels to noise here.
        let set = SphereSet::new(&[Sphere::new(Vec3::new(0.0, 0.0, -1e4), 1e-3)]);
        assert!(set.occluded(&Ray::new(Vec3::new(0.0, 9e-4, 0.0), Vec3::NEG_Z), f32::INFINITY));
        assert!(!set.occluded(&Ray::new(Vec3::new(0.0, 1.1e-3, 0.0), Vec3::NEG_Z), f32::INFINITY));
    }
}
