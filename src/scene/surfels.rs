//! Surfels: the distant occluders of objects without a volume to fill with spheres (walls,
//! floors, roofs, single-sided sheets, triangle soups).
//!
//! The surface is cut into cells of a grid of side `spacing`; the triangles of each cell that
//! face about the same way (one of six normal directions) make one surfel: the area-weighted
//! centroid, the area-weighted mean normal `m`, and the projected area `A = |Σ aᵢ nᵢ|`.
//! The distant pass sizes a surfel *per receiver*, as the image-space pass sizes its samples
//! (paper §4.2): seen from P at angle φ to `m` it is the sphere of radius² `A·cosφ/π`, whose
//! cross-section is the patch's area as seen from P, so far away it occludes the patch's form
//! factor. A receiver behind the patch (cosφ ≤ 0) or in its plane (a receiver on the same
//! wall) gets nothing: a flat surface does not occlude itself, and the two faces of a thin
//! slab occlude only their own sides.

use std::collections::HashMap;

use glam::Vec3;

use super::{Mesh, Sphere};

/// One surfel: `sphere.radius` is `sqrt(A/π)` (its size seen head-on), `facing` the unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surfel {
    pub sphere: Sphere,
    pub facing: Vec3,
}

#[derive(Default)]
struct Cell {
    area: f32,
    weighted_position: Vec3,
    weighted_normal: Vec3,
}

/// Which of the six axis directions a unit normal is nearest (so a thin slab's two faces, or
/// the two sides of a fold, fall into different surfels of a cell).
fn normal_bucket(n: Vec3) -> u8 {
    let a = n.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    axis * 2 + (n[axis as usize] < 0.0) as u8
}

/// Total triangle area of `mesh`.
pub fn surface_area(mesh: &Mesh) -> f32 {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum()
}

/// Surfels of `mesh` on a grid of side `spacing` (world units). Each triangle is split into
/// points a cell or less apart, so large triangles spread over the cells they cross.
pub fn surface_surfels(mesh: &Mesh, spacing: f32) -> Vec<Surfel> {
    let mut cells: HashMap<([i32; 3], u8), Cell> = HashMap::new();
    let cell_of = |p: Vec3| (p / spacing).floor().as_ivec3().to_array();
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
        let cross = (b - a).cross(c - a);
        let area = 0.5 * cross.length();
        // Degenerate (zero-area or non-finite) triangles stand for no surface.
        if area.is_nan() || area <= 0.0 {
            continue;
        }
        let normal = cross / (2.0 * area);
        let bucket = normal_bucket(normal);
        // n² sub-triangles of edges at most half a cell: every cell the triangle crosses gets
        // its share of the area.
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        let n = ((2.0 * longest / spacing).ceil() as usize).clamp(1, 256);
        let share = area / (n * n) as f32;
        for i in 0..n {
            for j in 0..n - i {
                // The centroids of the upward and (where present) downward sub-triangles.
                let mut points = vec![((i as f32 + 1.0 / 3.0), (j as f32 + 1.0 / 3.0))];
                if i + j + 1 < n {
                    points.push((i as f32 + 2.0 / 3.0, j as f32 + 2.0 / 3.0));
                }
                for (u, v) in points {
                    let p = a + (b - a) * (u / n as f32) + (c - a) * (v / n as f32);
                    let cell = cells.entry((cell_of(p), bucket)).or_default();
                    cell.area += share;
                    cell.weighted_position += p * share;
                    cell.weighted_normal += normal * share;
                }
            }
        }
    }
    let mut keys: Vec<_> = cells.keys().copied().collect();
    keys.sort_unstable();
    keys.into_iter()
        .filter_map(|key| {
            let cell = &cells[&key];
            let projected = cell.weighted_normal.length();
            (projected > 0.0).then(|| Surfel {
                sphere: Sphere::new(
                    cell.weighted_position / cell.area,
                    (projected / std::f32::consts::PI).sqrt(),
                ),
                facing: cell.weighted_normal / projected,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_becomes_one_surfel_per_cell_with_its_area() {
        let plane = super::super::ground_plane("floor", Vec3::ZERO, 2.0, 4, Vec3::ONE);
        let surfels = surface_surfels(&plane, 1.0);
        // A 4 × 4 square on a grid of side 1: 16 cells (the plane lies on a cell boundary in y,
        // so all in one layer).
        assert_eq!(surfels.len(), 16);
        let area: f32 =
            surfels.iter().map(|s| std::f32::consts::PI * s.sphere.radius * s.sphere.radius).sum();
        assert!((area - 16.0).abs() < 1e-3, "area {area}");
        for s in &surfels {
            assert!((s.facing - Vec3::Y).length() < 1e-5);
            assert!((s.sphere.radius - (1.0 / std::f32::consts::PI).sqrt()).abs() < 1e-4);
            assert!(s.sphere.center().y.abs() < 1e-6);
        }
    }

    #[test]
    fn a_thin_slabs_faces_make_separate_surfels() {
        // Within one grid cell (x, z in 0.5..1.5, spacing 2).
        let mut top = super::super::ground_plane("top", Vec3::new(1.0, 0.01, 1.0), 0.5, 1, Vec3::ONE);
        let bottom = super::super::ground_plane("bottom", Vec3::new(1.0, 0.0, 1.0), 0.5, 1, Vec3::ONE);
        // The bottom face looks down.
        let offset = top.positions.len() as u32;
        top.positions.extend(bottom.positions.iter().copied());
        top.normals.extend(bottom.normals.iter().map(|n| -*n));
        top.indices.extend(
            bottom.indices.chunks_exact(3).flat_map(|t| [t[0] + offset, t[2] + offset, t[1] + offset]),
        );
        let surfels = surface_surfels(&top, 2.0);
        assert_eq!(surfels.len(), 2);
        let ups = surfels.iter().filter(|s| s.facing.y > 0.99).count();
        let downs = surfels.iter().filter(|s| s.facing.y < -0.99).count();
        assert_eq!((ups, downs), (1, 1));
    }
}
