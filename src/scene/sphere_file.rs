//! Sphere sets as files: reading a hand-made or external set (`x y z r` per line), and
//! writing any set as an OBJ of small icospheres so it can be inspected in a mesh viewer
//! (the paper's Fig. 7 view of the occluders).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use glam::Vec3;

use super::text_file::read_text_file;
use super::{SceneError, Sphere};

/// Reads a sphere file: one sphere per line as `x y z r`, separated by whitespace.
/// Everything after `#` is a comment; blank lines are ignored. Every value must be
/// finite and every radius positive.
pub fn load_spheres_file(path: &Path) -> Result<Vec<Sphere>, SceneError> {
    parse_spheres(&read_text_file(path)?, path)
}

/// Parses the text of a sphere file; `path` names it in errors.
pub fn parse_spheres(text: &str, path: &Path) -> Result<Vec<Sphere>, SceneError> {
    let mut spheres = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let data = line.split('#').next().unwrap_or_default();
        if data.trim().is_empty() {
            continue;
        }
        let sphere = parse_line(data).map_err(|message| SceneError::SpheresFile {
            path: path.to_path_buf(),
            line: index + 1,
            message,
        })?;
        spheres.push(sphere);
    }
    if spheres.is_empty() {
        return Err(SceneError::NoSpheres { path: path.to_path_buf() });
    }
    Ok(spheres)
}

fn parse_line(data: &str) -> Result<Sphere, String> {
    let fields: Vec<&str> = data.split_whitespace().collect();
    if fields.len() != 4 {
        return Err(format!("expected 4 values 'x y z r', found {}", fields.len()));
    }
    let mut values = [0f32; 4];
    for (value, (field, what)) in values.iter_mut().zip(fields.iter().zip(["x", "y", "z", "r"])) {
        *value = field.parse::<f32>().map_err(|_| format!("{what} value '{field}' is not a number"))?;
        if !value.is_finite() {
            return Err(format!("{what} value '{field}' is not finite"));
        }
    }
    if values[3] <= 0.0 {
        return Err(format!("radius {} is not positive", values[3]));
    }
    Ok(Sphere::new(Vec3::new(values[0], values[1], values[2]), values[3]))
}

/// Writes the spheres as one OBJ object per sphere (`sphere_0`, `sphere_1`, ...), each an
/// icosphere of 80 triangles with counter-clockwise faces seen from outside (a file for
/// looking at, so coarser than the atoms the ND-buffer draws).
pub fn write_spheres_obj(spheres: &[Sphere], path: &Path) -> Result<(), SceneError> {
    let io_error = |source| SceneError::Io { path: path.to_path_buf(), source };
    let (directions, triangles) = icosphere(1);
    let mut out = BufWriter::new(File::create(path).map_err(io_error)?);
    let mut write = || -> std::io::Result<()> {
        writeln!(out, "# {} spheres written by vkao: one icosphere of 80 triangles each", spheres.len())?;
        for (i, sphere) in spheres.iter().enumerate() {
            writeln!(out, "o sphere_{i}")?;
            for &d in &directions {
                let p = sphere.center() + sphere.radius * d;
                writeln!(out, "v {} {} {}", p.x, p.y, p.z)?;
            }
            let base = i * directions.len() + 1; // OBJ indices are 1-based and global.
            for t in &triangles {
                writeln!(out, "f {} {} {}", base + t[0], base + t[1], base + t[2])?;
            }
        }
        out.flush()
    };
    write().map_err(io_error)
}

/// Subdivisions of the icosahedron each atom is drawn with: 2, 162 vertices and 320 triangles,
/// flat facets within 1% of the radius of the exact sphere that the reference and the
/// distant pass use. Once (80 triangles, within 4%) left the molecules' receivers and
/// silhouettes off the atoms' surfaces by enough to show in the suite: local MAE trpcage
/// 0.034 → 0.028, cobrotoxin 0.042 → 0.037, hiv-protease 0.056 → 0.052, md-1u19 0.056 →
/// 0.052 (three subdivisions, 1,280 triangles, gain 0.001 more). The cost is the geometry
/// passes' triangles (2.2× their time on md_1u19 under lavapipe, 4× the vertex and index
/// memory: 7.7 KB per atom).
pub const ATOM_SUBDIVISIONS: u32 = 2;

/// The most subdivisions `--atom-subdivisions` takes: 1,280 triangles an atom, the facets within
/// 0.25% of the radius (and 31 KB of vertices and indices an atom).
pub const MAX_ATOM_SUBDIVISIONS: u32 = 3;

/// Unit icosahedron subdivided `subdivisions` times: 10·4ⁿ + 2 unit directions and 20·4ⁿ
/// outward-facing triangles.
fn icosphere(subdivisions: u32) -> (Vec<Vec3>, Vec<[usize; 3]>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut vertices: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| Vec3::from_array(p).normalize())
    .collect();
    let faces: [[usize; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut triangles: Vec<[usize; 3]> = faces.to_vec();
    for _ in 0..subdivisions {
        // Each edge's midpoint is made once and shared by the two triangles beside it, so the
        // mesh stays closed.
        let mut midpoints = std::collections::HashMap::new();
        let mut midpoint = |a: usize, b: usize, vertices: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                vertices.push((vertices[a] + vertices[b]).normalize());
                vertices.len() - 1
            })
        };
        let mut finer = Vec::with_capacity(triangles.len() * 4);
        for [a, b, c] in triangles {
            let ab = midpoint(a, b, &mut vertices);
            let bc = midpoint(b, c, &mut vertices);
            let ca = midpoint(c, a, &mut vertices);
            finer.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = finer;
    }
    (vertices, triangles)
}

/// Radius of the atom icosphere's vertices for a unit sphere: its facets then have the
/// sphere's surface area, 4π. On the unit sphere every facet lies inside the sphere, so a
/// molecule drawn that way is thinner than its atoms: its pockets are too shallow and its
/// visible points lie inside the exact atom spheres that the distant pass and the reference
/// use. Chosen (with one subdivision, and the denoise filter of then) among the fits of
/// equal area, equal volume or mean radius and the circumscribing one on the suite's
/// molecules: local MAE trpcage 0.053 → 0.047, combined 0.034 → 0.021; equal volume was within
/// 0.001 locally and 0.002 worse combined, the circumscribing mesh too open.
pub fn icosphere_area_radius(subdivisions: u32) -> f32 {
    let (vertices, triangles) = icosphere(subdivisions);
    let area: f32 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    (4.0 * std::f32::consts::PI / area).sqrt()
}

/// A triangle mesh of `spheres` (one icosphere of `subdivisions` each, [`ATOM_SUBDIVISIONS`]
/// by default, exact radial normals, with each atom's surface area: [`icosphere_area_radius`]),
/// so that molecules go through the same ND-buffer passes as meshes. With the default the
/// flat facets stay within 1% of the radius of the true sphere (the image-space pass sees
/// this; the distant pass uses the exact spheres).
pub fn spheres_mesh(
    name: &str,
    spheres: &[Sphere],
    subdivisions: u32,
    albedo: Vec3,
) -> crate::error::Result<crate::scene::Mesh> {
    if subdivisions > MAX_ATOM_SUBDIVISIONS {
        return Err(crate::error::Error::invalid(
            "--atom-subdivisions",
            format!("{subdivisions} is more than {MAX_ATOM_SUBDIVISIONS}"),
        ));
    }
    let (directions, triangles) = icosphere(subdivisions);
    let vertex_radius = icosphere_area_radius(subdivisions);
    let mut positions = Vec::with_capacity(spheres.len() * directions.len());
    let mut normals = Vec::with_capacity(positions.capacity());
    let mut indices = Vec::with_capacity(spheres.len() * triangles.len() * 3);
    for sphere in spheres {
        let base = positions.len() as u32;
        for d in &directions {
            positions.push(sphere.center() + *d * (sphere.radius * vertex_radius));
            normals.push(*d);
        }
        indices.extend(triangles.iter().flat_map(|t| t.iter().map(|&i| base + i as u32)));
    }
    Ok(crate::scene::Mesh { name: name.to_string(), positions, normals, indices, albedo })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icosphere_is_closed_unit_and_faces_outward() {
        for (subdivisions, counts) in [(0, (12, 20)), (1, (42, 80)), (2, (162, 320))] {
            let (vertices, triangles) = icosphere(subdivisions);
            assert_eq!((vertices.len(), triangles.len()), counts);
            assert!(vertices.iter().all(|v| (v.length() - 1.0).abs() < 1e-6));
            for t in &triangles {
                let [a, b, c] = t.map(|i| vertices[i]);
                assert!((b - a).cross(c - a).dot(a + b + c) > 0.0, "{t:?} faces inward");
            }
            // Closed: every edge is shared by exactly two triangles, in opposite directions.
            let mut edges = std::collections::HashMap::new();
            for t in &triangles {
                for k in 0..3 {
                    *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
                }
            }
            assert!(edges.iter().all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)));
        }
    }

    #[test]
    fn an_atoms_mesh_has_the_atoms_surface_area() {
        let sphere = Sphere::new(Vec3::new(1.0, -2.0, 0.5), 1.7);
        let mesh = spheres_mesh("atom", &[sphere], ATOM_SUBDIVISIONS, Vec3::ONE).unwrap();
        let area: f32 = mesh
            .indices
            .chunks(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum();
        let sphere_area = 4.0 * std::f32::consts::PI * sphere.radius * sphere.radius;
        assert!((area / sphere_area - 1.0).abs() < 1e-4, "{area} against {sphere_area}");
        // Its surface lies within 1% of the radius of the sphere's, on both sides: the vertices
        // 0.95% outside, the facets' planes from 0.8% to 0.5% inside.
        for p in &mesh.positions {
            let r = (*p - sphere.center()).length() / sphere.radius;
            assert!((1.0..1.01).contains(&r), "{r}");
        }
        let (vertices, triangles) = icosphere(ATOM_SUBDIVISIONS);
        assert_eq!(mesh.indices.len(), 3 * triangles.len());
        for t in &triangles {
            let [a, b, c] = t.map(|i| vertices[i] * icosphere_area_radius(ATOM_SUBDIVISIONS));
            let plane_distance = (b - a).cross(c - a).normalize().dot(a);
            assert!((0.99..1.0).contains(&plane_distance), "{plane_distance}");
        }
    }
}
