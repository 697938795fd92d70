//! What the reference ray-traces: a scene's triangles, a set of spheres, or both, behind the two
//! queries AO needs (closest hit for primary rays, any hit within a cap for occlusion).

use super::bvh::{Ray, SurfaceHit};
use super::spheres::SphereSet;
use super::triangles::TriangleSet;
use crate::error::{Error, Result};
use crate::scene::{Aabb, Scene, Sphere};

/// The geometry of a reference render.
#[derive(Clone, Copy, Debug)]
pub enum ReferenceGeometry<'a> {
    /// Every triangle of every object.
    Mesh(&'a Scene),
    /// Exact spheres (molecules: one per atom).
    Spheres(&'a [Sphere]),
    /// Both at once, e.g. an analytic sphere over a triangle ground plane.
    Mixed { scene: &'a Scene, spheres: &'a [Sphere] },
}

pub struct Tracer {
    triangles: Option<TriangleSet>,
    spheres: Option<SphereSet>,
    bounds: Aabb,
}

impl Tracer {
    /// Checks the geometry (a scene must pass [`Scene::validate`]; spheres need finite centres
    /// and finite positive radii) and builds the BVHs.
    pub fn new(geometry: &ReferenceGeometry) -> Result<Self> {
        let (scene, spheres) = match *geometry {
            ReferenceGeometry::Mesh(scene) => (Some(scene), None),
            ReferenceGeometry::Spheres(spheres) => {
                if spheres.is_empty() {
                    return Err(Error::invalid("spheres", "the sphere set is empty"));
                }
                (None, Some(spheres))
            }
            ReferenceGeometry::Mixed { scene, spheres } => (Some(scene), Some(spheres)),
        };
        let mut bounds = Aabb::empty();
        if let Some(scene) = scene {
            scene.validate()?;
            bounds = bounds.union(&scene.bounds());
        }
        if let Some(spheres) = spheres {
            for (i, s) in spheres.iter().enumerate() {
                if !(s.center().is_finite() && s.radius.is_finite() && s.radius > 0.0) {
                    return Err(Error::invalid(
                        "spheres",
                        format!(
                            "sphere {i} (centre {:?}, radius {}) needs a finite centre and radius > 0",
                            s.center, s.radius
                        ),
                    ));
                }
                bounds = bounds.union(&Aabb { min: s.center() - s.radius, max: s.center() + s.radius });
            }
        }
        Ok(Tracer {
            triangles: scene.map(TriangleSet::new),
            spheres: spheres.filter(|s| !s.is_empty()).map(SphereSet::new),
            bounds,
        })
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    pub fn closest_hit(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<SurfaceHit> {
        let on_triangles = self.triangles.as_ref().and_then(|set| set.closest_hit(ray, t_min, t_max));
        // Spheres only need to beat the triangle hit, if there is one.
        let t_max = on_triangles.map_or(t_max, |hit| hit.t);
        let on_spheres = self.spheres.as_ref().and_then(|set| set.closest_hit(ray, t_min, t_max));
        on_spheres.or(on_triangles)
    }

    /// Whether anything lies on `ray` within distance `t_max`.
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.triangles.as_ref().is_some_and(|set| set.occluded(ray, t_max))
            || self.spheres.as_ref().is_some_and(|set| set.occluded(ray, t_max))
    }
}
