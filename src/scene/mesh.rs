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

    /// The eight corners, corner i taking max on x, y, z where bits 0, 1, 2 of i are set.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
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

    /// Normals for a mesh whose file gives none: area-weighted averages as in
    /// [`Mesh::compute_smooth_normals`], but at each corner only over the adjacent faces within
    /// `crease_degrees` of that corner's own face. A vertex on a sharp edge (a box's corner, a
    /// CAD part's rim) is split into one vertex per side, so each face keeps its own normal
    /// there; without the split a slab's narrow side face inherits its large neighbours'
    /// normals, pointing up at its top and down at its bottom, and both the shading and the
    /// AO built around those normals are wrong across it. A vertex whose faces all lie within
    /// the angle keeps its index and gets exactly the smooth normal; the copies of split
    /// vertices are appended after the original vertices. Degenerate and out-of-range
    /// triangles are skipped as in `compute_smooth_normals`.
    pub fn compute_creased_normals(&mut self, crease_degrees: f32) {
        self.compute_smooth_normals();
        let cos_crease = crease_degrees.to_radians().cos();
        let count = self.positions.len();
        // Per triangle: its area-weighted normal (None if degenerate or out of range).
        let weighted: Vec<Option<Vec3>> = self
            .indices
            .chunks_exact(3)
            .map(|t| {
                let corner = |i: usize| self.positions.get(t[i] as usize).copied();
                let (a, b, c) = (corner(0)?, corner(1)?, corner(2)?);
                let normal = (b - a).cross(c - a);
                (normal.is_finite() && normal.length_squared() > 0.0).then_some(normal)
            })
            .collect();
        let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); count];
        for (triangle, normal) in weighted.iter().enumerate() {
            if normal.is_some() {
                for &vertex in &self.indices[3 * triangle..3 * triangle + 3] {
                    adjacent[vertex as usize].push(triangle);
                }
            }
        }
        // The normal each vertex keeps at its own index: the first corner's (set on first use).
        let mut kept: Vec<Option<Vec3>> = vec![None; count];
        let mut copies: std::collections::HashMap<(u32, [u32; 3]), u32> = std::collections::HashMap::new();
        for triangle in 0..weighted.len() {
            let Some(own) = weighted[triangle] else { continue };
            let own_unit = own.normalize();
            for slot in 3 * triangle..3 * triangle + 3 {
                let vertex = self.indices[slot];
                let faces = &adjacent[vertex as usize];
                let smooth = faces
                    .iter()
                    .all(|&other| weighted[other].is_some_and(|n| n.normalize().dot(own_unit) >= cos_crease));
                let normal = if smooth {
                    self.normals[vertex as usize]
                } else {
                    let sum: Vec3 = faces
                        .iter()
                        .filter_map(|&other| weighted[other])
                        .filter(|n| n.normalize().dot(own_unit) >= cos_crease)
                        .sum();
                    sum.try_normalize().unwrap_or(own_unit)
                };
                match kept[vertex as usize] {
                    None => kept[vertex as usize] = Some(normal),
                    Some(first) if first == normal => {}
                    Some(_) => {
                        let key = (vertex, normal.to_array().map(f32::to_bits));
                        let copy = *copies.entry(key).or_insert_with(|| {
                            self.positions.push(self.positions[vertex as usize]);
                            self.normals.push(normal);
                            (self.positions.len() - 1) as u32
                        });
                        self.indices[slot] = copy;
                    }
                }
            }
        }
        for (vertex, normal) in kept.into_iter().enumerate() {
            if let Some(normal) = normal {
                self.normals[vertex] = normal;
            }
        }
    }

    /// Whether the surface is closed: every edge, matched by its end points' positions (split
    /// vertices share them), is shared by an even number of triangles. An open sheet (a ground
    /// plane, a wall of one quad, a CAD part's unclosed shell) has edges of one triangle.
    pub fn is_closed(&self) -> bool {
        use rayon::prelude::*;
        let key = |p: Vec3| p.to_array().map(f32::to_bits);
        // One 64-bit hash per undirected edge (collisions would need two different edges to
        // agree in 64 bits, and could only make an open mesh look closed).
        let mix = |h: u64, x: u32| (h ^ x as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(29);
        let mut edges: Vec<u64> = self
            .indices
            .par_chunks_exact(3)
            .flat_map_iter(|t| {
                let corner = |i: usize| self.positions.get(t[i] as usize).map(|p| key(*p));
                let corners = [corner(0), corner(1), corner(2)];
                (0..3).filter_map(move |i| {
                    let (a, b) = (corners[i]?, corners[(i + 1) % 3]?);
                    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
                    Some(lo.iter().chain(&hi).fold(0xcbf2_9ce4_8422_2325, |h, x| mix(h, *x)))
                })
            })
            .collect();
        edges.par_sort_unstable();
        edges.chunk_by(|a, b| a == b).all(|run| run.len() % 2 == 0)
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

    /// A unit cube of 8 shared vertices and 12 outward triangles.
    fn shared_vertex_cube() -> Mesh {
        let positions =
            (0..8).map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, (i >> 2) as f32)).collect();
        #[rustfmt::skip]
        let indices = vec![
            0, 2, 1, 1, 2, 3, // -z
            4, 5, 6, 5, 7, 6, // +z
            0, 1, 4, 1, 5, 4, // -y
            2, 6, 3, 3, 6, 7, // +y
            0, 4, 2, 2, 4, 6, // -x
            1, 3, 5, 3, 7, 5, // +x
        ];
        Mesh { name: "cube".into(), positions, normals: Vec::new(), indices, albedo: Vec3::ONE }
    }

    #[test]
    fn creased_normals_give_each_face_of_a_box_its_own_normal() {
        let mut cube = shared_vertex_cube();
        cube.compute_creased_normals(45.0);
        // Every corner of every triangle carries its face's normal: 3 normals per corner.
        assert_eq!(cube.positions.len(), 24);
        assert_eq!(cube.normals.len(), 24);
        for triangle in cube.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|i| cube.positions[triangle[i] as usize]);
            let face = (b - a).cross(c - a).normalize();
            for &vertex in triangle {
                assert!((cube.normals[vertex as usize] - face).length() < 1e-6, "{face}");
            }
        }
        // The copies sit where their originals do: the surface is unchanged.
        let mut corners: Vec<[u32; 3]> =
            cube.positions.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
        corners.sort_unstable();
        corners.dedup();
        assert_eq!(corners.len(), 8);
    }

    #[test]
    fn a_box_is_closed_and_a_sheet_or_a_box_with_a_face_missing_is_not() {
        let mut cube = shared_vertex_cube();
        assert!(cube.is_closed());
        // Split vertices share positions: still closed.
        cube.compute_creased_normals(45.0);
        assert!(cube.is_closed());
        let mut open = shared_vertex_cube();
        open.indices.truncate(30);
        assert!(!open.is_closed());
        assert!(!crate::scene::ground_plane("g", Vec3::ZERO, 1.0, 4, Vec3::ONE).is_closed());
        assert!(crate::scene::uv_sphere("s", Vec3::ZERO, 1.0, 8, 16, Vec3::ONE).is_closed());
    }

    #[test]
    fn creased_normals_leave_a_smooth_surface_as_smoothing_does() {
        let sphere = crate::scene::uv_sphere("s", Vec3::ZERO, 1.0, 16, 32, Vec3::ONE);
        let (mut smooth, mut creased) = (sphere.clone(), sphere);
        smooth.compute_smooth_normals();
        creased.compute_creased_normals(45.0);
        assert_eq!(creased.positions, smooth.positions);
        assert_eq!(creased.indices, smooth.indices);
        assert_eq!(creased.normals, smooth.normals);
        // Above the box's 90° edges nothing is split: the smooth normals, bit for bit.
        let (mut smooth, mut wide) = (shared_vertex_cube(), shared_vertex_cube());
        smooth.compute_smooth_normals();
        wide.compute_creased_normals(100.0);
        assert_eq!((wide.positions, wide.normals), (smooth.positions, smooth.normals));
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
