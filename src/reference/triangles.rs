//! Triangle geometry for the reference: every object of a [`Scene`] in one BVH, with the
//! Möller–Trumbore ray–triangle test (double-sided, as occlusion has no back-face culling).
//!
//! Triangles are stored in BVH leaf order as `(v0, e1, e2)`, which is what the test consumes,
//! with the three vertex normals alongside for interpolated shading normals.

use glam::Vec3;

use super::bvh::{Bvh, Primitives, Ray, SurfaceHit};
use crate::scene::{Aabb, Scene};

#[derive(Clone, Copy, Debug)]
struct Triangle {
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
}

impl Triangle {
    /// Möller & Trumbore 1997: `(t, u, v)` with the hit at `v0 + u·e1 + v·e2`. Edges are
    /// inclusive (`u, v ≥ 0`, `u + v ≤ 1`), so a ray through a shared edge hits at least one of
    /// its triangles in all but the rarest rounding cases; this test is not watertight.
    #[inline(always)]
    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        let p = ray.direction.cross(self.e2);
        let det = self.e1.dot(p);
        // Parallel to the plane (or a degenerate triangle): no single crossing point.
        if det.abs() < f32::MIN_POSITIVE {
            return None;
        }
        let inv_det = 1.0 / det;
        let s = ray.origin - self.v0;
        let u = s.dot(p) * inv_det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(self.e1);
        let v = ray.direction.dot(q) * inv_det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = self.e2.dot(q) * inv_det;
        (t > t_min && t < t_max).then_some((t, u, v))
    }
}

/// All triangles of a scene, ready for ray queries.
pub struct TriangleSet {
    bvh: Bvh,
    triangles: Vec<Triangle>,
    normals: Vec<[Vec3; 3]>,
}

impl Primitives for Vec<Triangle> {
    #[inline(always)]
    fn intersect(&self, index: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<f32> {
        self[index].intersect(ray, t_min, t_max).map(|(t, _, _)| t)
    }
}

impl TriangleSet {
    /// Gathers every object's triangles. The scene must have passed [`Scene::validate`]
    /// (indices in range). Zero-area triangles are dropped: no ray can hit them.
    pub fn new(scene: &Scene) -> Self {
        let mut triangles = Vec::with_capacity(scene.triangle_count());
        let mut normals = Vec::with_capacity(scene.triangle_count());
        for mesh in &scene.objects {
            for corners in mesh.indices.chunks_exact(3) {
                let [a, b, c] = [corners[0], corners[1], corners[2]].map(|i| i as usize);
                let (v0, v1, v2) = (mesh.positions[a], mesh.positions[b], mesh.positions[c]);
                let (e1, e2) = (v1 - v0, v2 - v0);
                if e1.cross(e2) == Vec3::ZERO {
                    continue;
                }
                triangles.push(Triangle { v0, e1, e2 });
                normals.push([mesh.normals[a], mesh.normals[b], mesh.normals[c]]);
            }
        }
        let bounds: Vec<Aabb> = triangles
            .iter()
            .map(|t| {
                let mut b = Aabb::empty();
                for p in [t.v0, t.v0 + t.e1, t.v0 + t.e2] {
                    b.extend(p);
                }
                b
            })
            .collect();
        let (bvh, order) = Bvh::build(&bounds);
        let triangles = order.iter().map(|&i| triangles[i as usize]).collect();
        let normals = order.iter().map(|&i| normals[i as usize]).collect();
        TriangleSet { bvh, triangles, normals }
    }

    #[cfg(test)]
    fn count(&self) -> usize {
        self.triangles.len()
    }

    pub fn closest_hit(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<SurfaceHit> {
        let (index, _) = self.bvh.closest_hit(&self.triangles, ray, t_min, t_max)?;
        let triangle = &self.triangles[index];
        // Repeat the winning test for its barycentrics (cheaper than carrying them through
        // every candidate of the traversal).
        let (t, u, v) = triangle.intersect(ray, t_min, t_max)?;
        let geometric_normal = triangle.e1.cross(triangle.e2).normalize();
        let [n0, n1, n2] = self.normals[index];
        let shading_normal =
            ((1.0 - u - v) * n0 + u * n1 + v * n2).try_normalize().unwrap_or(geometric_normal);
        // From the barycentrics rather than origin + t·direction: the error then scales with the
        // triangle's coordinates, not with the distance travelled.
        let point = triangle.v0 + u * triangle.e1 + v * triangle.e2;
        Some(SurfaceHit { t, point, geometric_normal, shading_normal })
    }

    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.bvh.any_hit(&self.triangles, ray, 0.0, t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Mesh;

    fn quad_scene() -> Scene {
        let mesh = Mesh {
            name: "quad".into(),
            positions: vec![
                Vec3::new(-1.0, 0.0, -1.0),
                Vec3::new(1.0, 0.0, -1.0),
                Vec3::new(1.0, 0.0, 1.0),
                Vec3::new(-1.0, 0.0, 1.0),
            ],
            normals: vec![Vec3::Y, Vec3::Y, Vec3::new(1.0, 1.0, 0.0).normalize(), Vec3::Y],
            // The second triangle is degenerate and must be dropped.
            indices: vec![0, 2, 1, 0, 3, 2, 0, 0, 1],
            albedo: Vec3::ONE,
        };
        Scene { source: "test".into(), objects: vec![mesh] }
    }

    #[test]
    fn hits_report_distance_point_and_both_normals() {
        let set = TriangleSet::new(&quad_scene());
        assert_eq!(set.count(), 2);
        let ray = Ray::new(Vec3::new(0.5, 2.0, 0.25), Vec3::NEG_Y);
        let hit = set.closest_hit(&ray, 0.0, f32::INFINITY).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-6);
        assert!((hit.point - Vec3::new(0.5, 0.0, 0.25)).length() < 1e-6);
        assert!((hit.geometric_normal.abs() - Vec3::Y).length() < 1e-6);
        // Interpolated towards the tilted normal at (1, 0, 1).
        assert!(hit.shading_normal.x > 0.0 && (hit.shading_normal.length() - 1.0).abs() < 1e-5);
        assert!(set.closest_hit(&ray, 0.0, 1.5).is_none());
        assert!(set.occluded(&ray, 2.5) && !set.occluded(&ray, 1.9));
        // Double-sided: from below as well.
        assert!(set.occluded(&Ray::new(Vec3::new(0.5, -1.0, 0.25), Vec3::Y), f32::INFINITY));
        // Outside the quad.
        assert!(!set.occluded(&Ray::new(Vec3::new(1.5, 1.0, 0.0), Vec3::NEG_Y), f32::INFINITY));
    }
}
