//! Deforming models (paper §5, Fig. 5): per frame, the vertices of every object are deformed on
//! the CPU and the distant spheres are moved with them — each sphere is bound to nearby
//! rest-pose vertices when its set is built, and follows their deformed positions (cheap:
//! O(spheres × bound vertices)). All buffers are reused, so a frame allocates nothing.

use glam::Vec3;
use std::time::Instant;

use crate::error::Result;
use crate::passes::geometry::Vertex;
use crate::scene::{deform_mesh, reposition_spheres, Aabb, Deformation, Scene, Sphere, SphereMotion};

pub struct Animator {
    deformation: Deformation,
    rest: Scene,
    /// Each object deforms about its own bounds, so every object bends or twists in place.
    bounds: Vec<Aabb>,
    motions: Vec<SphereMotion>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    vertices: Vec<Vertex>,
    spheres: Vec<Sphere>,
    moved: Vec<Sphere>,
}

/// One deformed frame, borrowed from the animator until the next call.
pub struct AnimatedFrame<'a> {
    pub vertices: &'a [Vertex],
    pub spheres: &'a [Sphere],
    /// CPU time to deform the vertices and move the spheres.
    pub deform_ms: f64,
    pub spheres_ms: f64,
}

impl Animator {
    pub fn new(scene: &Scene, motions: Vec<SphereMotion>, deformation: Deformation) -> Self {
        Animator {
            deformation,
            bounds: scene.objects.iter().map(|o| o.bounds()).collect(),
            rest: scene.clone(),
            motions,
            positions: Vec::new(),
            normals: Vec::new(),
            vertices: Vec::with_capacity(scene.vertex_count()),
            spheres: Vec::new(),
            moved: Vec::new(),
        }
    }

    /// Deforms every object to `time`; vertices come out in the renderer's buffer order.
    pub fn frame(&mut self, time: f32) -> Result<AnimatedFrame<'_>> {
        let start = Instant::now();
        self.vertices.clear();
        let mut object_positions: Vec<(usize, usize)> = Vec::with_capacity(self.rest.objects.len());
        for (object, mesh) in self.rest.objects.iter().enumerate() {
            deform_mesh(
                mesh,
                &self.deformation,
                &self.bounds[object],
                time,
                &mut self.positions,
                &mut self.normals,
            );
            object_positions.push((self.vertices.len(), self.positions.len()));
            self.vertices.extend(self.positions.iter().zip(&self.normals).map(|(p, n)| Vertex::new(*p, *n)));
        }
        let deform_ms = start.elapsed().as_secs_f64() * 1e3;

        let start = Instant::now();
        self.spheres.clear();
        for motion in &self.motions {
            match motion {
                SphereMotion::Bound { object, rest, binding } => {
                    let (first, count) = object_positions[*object];
                    self.positions.clear();
                    self.positions
                        .extend(self.vertices[first..first + count].iter().map(|v| Vec3::from(v.position)));
                    reposition_spheres(binding, &self.positions, rest, &mut self.moved)?;
                    self.spheres.extend_from_slice(&self.moved);
                }
                SphereMotion::Field { object, rest } => {
                    let bounds = &self.bounds[*object];
                    self.spheres.extend(
                        rest.iter()
                            .map(|s| Sphere::new(self.deformation.at(bounds, time, s.center()), s.radius)),
                    );
                }
                SphereMotion::Static { rest } => self.spheres.extend_from_slice(rest),
            }
        }
        let spheres_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(AnimatedFrame { vertices: &self.vertices, spheres: &self.spheres, deform_ms, spheres_ms })
    }
}
