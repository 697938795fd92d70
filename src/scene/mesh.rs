//! Triangle meshes and scenes as the renderer consumes them: indexed triangle lists with
//! one normal per vertex and one diffuse albedo per object.
//!
//! Everything that reaches the GPU passes through [`Scene::validate`] first, so the
//! upload and shading code can index and normalise without defensive checks.

use glam::Vec3;

use super::SceneError;

/// Axis-aligned bounding box. The empty box has `min > max` on every axis so that
/// extending it by any point yields exactly that point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// A box containing nothing; the identity for [`Aabb::extend`] and [`Aabb::union`].
    pub fn empty() -> Self {
        Self { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) }
    }

    pub fn extend(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    /// Centre of the box; the origin for an empty box, so camera framing code never sees NaN.
    pub fn center(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            (self.min + self.max) * 0.5
        }
    }

    /// Length of the main diagonal (the scene's scale for camera and AO radii); 0 when empty.
    pub fn diagonal(&self) -> f32 {
        if self.is_empty() {
            0.0
        } else {
            (self.max - self.min).length()
        }
    }

    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }
}

/// One drawable object: an indexed triangle list, counter-clockwise front faces.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position.
    pub normals: Vec<Vec3>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
    /// Linear diffuse reflectance in [0, 1].
    pub albedo: Vec3,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    pub fn bounds(&self) -> Aabb {
        let mut bounds = Aabb::empty();
        for &p in &self.positions {
            bounds.extend(p);
        }
        bounds
    }

    /// Replaces the normals with area-weighted averages of the adjacent faces' normals.
    ///
    /// Weighting by area keeps slivers from skewing the result. Vertices with no usable
    /// face (unreferenced, or only degenerate or non-finite triangles) get +y, so the
    /// output is always finite and unit length. Triangles with out-of-range indices are
    /// skipped rather than trusted: this runs on unvalidated file data.
    pub fn compute_smooth_normals(&mut self) {
        let mut sums = vec![Vec3::ZERO; self.positions.len()];
        for triangle in self.indices.chunks_exact(3) {
            let corners = [triangle[0] as usize, triangle[1] as usize, triangle[2] as usize];
            let (Some(&a), Some(&b), Some(&c)) = (
                self.positions.get(corners[0]),
                self.positions.get(corners[1]),
                self.positions.get(corners[2]),
            ) else {
                continue;
            };
            // The cross product's length is twice the area: exactly the weight we want.
            let weighted_normal = (b - a).cross(c - a);
            if !weighted_normal.is_finite() {
                continue;
            }
            for corner in corners {
                sums[corner] += weighted_normal;
            }
        }
        self.normals = sums.into_iter().map(|sum| sum.try_normalize().unwrap_or(Vec3::Y)).collect();
    }

    /// Checks the invariants the renderer relies on; see [`SceneError`] for each failure.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.indices.len() % 3 != 0 {
            return Err(SceneError::PartialTriangle {
                object: self.name.clone(),
                index_count: self.indices.len(),
            });
        }
        if self.indices.is_empty() {
            return Err(SceneError::Empty { source: format!("object '{}'", self.name) });
        }
        if self.normals.len() != self.positions.len() {
            return Err(SceneError::NormalCountMismatch {
                object: self.name.clone(),
                normals: self.normals.len(),
                positions: self.positions.len(),
            });
        }
        if let Some(&index) = self.indices.iter().find(|&&i| i as usize >= self.positions.len()) {
            return Err(SceneError::IndexOutOfRange {
                object: self.name.clone(),
                index,
                vertex_count: self.positions.len(),
            });
        }
        let non_finite =
            self.positions.iter().zip(&self.normals).position(|(p, n)| !p.is_finite() || !n.is_finite());
        if let Some(vertex) = non_finite {
            return Err(SceneError::NonFinite { object: self.name.clone(), vertex });
        }
        Ok(())
    }
}

/// Everything drawn in one frame. `source` names where it came from (a file path or a
/// built-in scene's name) for messages and reports.
#[derive(Clone, Debug)]
pub struct Scene {
    pub source: String,
    pub objects: Vec<Mesh>,
}

impl Scene {
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(Mesh::triangle_count).sum()
    }

    pub fn vertex_count(&self) -> usize {
        self.objects.iter().map(|mesh| mesh.positions.len()).sum()
    }

    pub fn bounds(&self) -> Aabb {
        self.objects.iter().fold(Aabb::empty(), |bounds, mesh| bounds.union(&mesh.bounds()))
    }

    /// Validates every object. Object names in the errors are qualified as
    /// `source/object`, so a message points at both the file and the object in it.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.triangle_count() == 0 {
            return Err(SceneError::Empty { source: self.source.clone() });
        }
        for mesh in &self.objects {
            mesh.validate().map_err(|error| qualify_object(error, &self.source))?;
        }
        Ok(())
    }
}

fn qualify_object(error: SceneError, source: &str) -> SceneError {
    let qualify = |object: String| format!("{source}/{object}");
    match error {
        SceneError::IndexOutOfRange { object, index, vertex_count } => {
            SceneError::IndexOutOfRange { object: qualify(object), index, vertex_count }
        }
        SceneError::NonFinite { object, vertex } => SceneError::NonFinite { object: qualify(object), vertex },
        SceneError::PartialTriangle { object, index_count } => {
            SceneError::PartialTriangle { object: qualify(object), index_count }
        }
        SceneError::NormalCountMismatch { object, normals, positions } => {
            SceneError::NormalCountMismatch { object: qualify(object), normals, positions }
        }
        SceneError::Empty { source: object } => SceneError::Empty { source: format!("{source}: {object}") },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle(name: &str) -> Mesh {
        let mut mesh = Mesh {
            name: name.into(),
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: Vec::new(),
            indices: vec![0, 1, 2],
            albedo: Vec3::splat(0.5),
        };
        mesh.compute_smooth_normals();
        mesh
    }

    #[test]
    fn aabb_empty_is_identity_and_reports_safe_metrics() {
        let empty = Aabb::empty();
        assert!(empty.is_empty());
        assert_eq!(empty.center(), Vec3::ZERO);
        assert_eq!(empty.diagonal(), 0.0);
        let mut b = Aabb::empty();
        b.extend(Vec3::new(1.0, 2.0, 3.0));
        assert!(!b.is_empty());
        assert_eq!(b.min, b.max);
        b.extend(Vec3::new(-1.0, 0.0, 3.0));
        assert_eq!(b.center(), Vec3::new(0.0, 1.0, 3.0));
        assert!((b.diagonal() - 8f32.sqrt()).abs() < 1e-6);
        assert_eq!(b.union(&Aabb::empty()), b);
        assert_eq!(Aabb::empty().union(&b), b);
    }

    #[test]
    fn smooth_normals_follow_right_hand_rule_and_weight_by_area() {
        let mesh = triangle("t");
        assert!(mesh.normals.iter().all(|&n| (n - Vec3::Z).length() < 1e-6));

        // Two faces sharing vertex 0: a large one facing +z and a small one facing +x.
        let mut mesh = Mesh {
            name: "pair".into(),
            positions: vec![
                Vec3::ZERO,
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
            ],
            normals: Vec::new(),
            indices: vec![0, 1, 2, 0, 3, 4],
            albedo: Vec3::ONE,
        };
        mesh.compute_smooth_normals();
        let shared = mesh.normals[0];
        assert!(shared.z > 0.99 && shared.x > 0.0, "{shared}");
    }

    #[test]
    fn smooth_normals_fall_back_for_degenerate_and_unreferenced_vertices() {
        let mut mesh = Mesh {
            name: "degenerate".into(),
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::ONE],
            normals: Vec::new(),
            // The second triangle is out of range and must be ignored, not panic.
            indices: vec![0, 1, 2, 0, 1, 7],
            albedo: Vec3::ONE,
        };
        mesh.compute_smooth_normals();
        assert_eq!(mesh.normals, vec![Vec3::Y; 4]);
    }

    #[test]
    fn validate_reports_each_broken_invariant() {
        assert!(triangle("ok").validate().is_ok());

        let mut m = triangle("partial");
        m.indices.push(0);
        assert!(matches!(m.validate(), Err(SceneError::PartialTriangle { index_count: 4, .. })));

        let mut m = triangle("range");
        m.indices[2] = 3;
        assert!(matches!(m.validate(), Err(SceneError::IndexOutOfRange { index: 3, vertex_count: 3, .. })));

        let mut m = triangle("nan");
        m.positions[1].y = f32::NAN;
        assert!(matches!(m.validate(), Err(SceneError::NonFinite { vertex: 1, .. })));

        let mut m = triangle("inf-normal");
        m.normals[2].x = f32::INFINITY;
        assert!(matches!(m.validate(), Err(SceneError::NonFinite { vertex: 2, .. })));

        let mut m = triangle("normals");
        m.normals.pop();
        assert!(matches!(m.validate(), Err(SceneError::NormalCountMismatch { .. })));

        let mut m = triangle("none");
        m.indices.clear();
        assert!(matches!(m.validate(), Err(SceneError::Empty { .. })));
    }

    #[test]
    fn scene_validate_rejects_empty_and_names_file_and_object() {
        let empty = Scene { source: "nothing".into(), objects: Vec::new() };
        assert!(matches!(empty.validate(), Err(SceneError::Empty { source }) if source == "nothing"));

        let mut broken = triangle("body");
        broken.positions[0].x = f32::NAN;
        let scene = Scene { source: "bunny.obj".into(), objects: vec![triangle("ok"), broken] };
        let error = scene.validate().err().map(|e| e.to_string());
        assert_eq!(error.as_deref(), Some("vertex 0 of object 'bunny.obj/body' has a non-finite coordinate"));
        assert_eq!(scene.triangle_count(), 2);
        assert_eq!(scene.vertex_count(), 6);
        let bounds = scene.bounds();
        assert_eq!(bounds.max, Vec3::new(1.0, 1.0, 0.0));
    }
}
