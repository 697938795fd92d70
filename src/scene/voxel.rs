//! Solid voxelisation of a triangle mesh: the sample domain for sphere-set fitting (paper §5).
//!
//! Lloyd clustering needs points that fill the solid, and the fit's quality is measured as
//! volume, so both work on a regular grid of voxels classified inside or outside.
//!
//! The inside test shoots one ray per voxel column along an axis and counts surface
//! crossings below each voxel centre (scanline parity fill). Crossings are found per
//! triangle by a 2D point-in-triangle test of the column centre, made exact at shared
//! edges and vertices: each edge function is evaluated with its endpoints in a canonical
//! order (so the two triangles of an edge see exactly opposite values), and a column
//! centre lying exactly on an edge is resolved by symbolic perturbation (Edelsbrunner &
//! Mücke's simulation of simplicity, perturbing the point by `(ε, ε²)`). A ray through a
//! shared edge or vertex of a closed mesh is therefore counted exactly once.
//!
//! * Closed meshes (every edge shared by exactly two triangles, in opposite directions;
//!   see [`is_closed`]): parity along z only.
//! * Open meshes (range scans with holes in their base, say), or closed meshes on
//!   which some column saw an odd number of crossings: each of the three axes votes twice,
//!   once with the parity counted from below and once from above. The two agree for a
//!   ray that crosses the surface an even number of times; a ray through a hole sees one
//!   crossing too few, which flips only the count from one side. A voxel is inside when
//!   at least 4 of the 6 votes say so. A hole therefore only misclassifies voxels whose
//!   rays along at least two axes run through holes.

use std::collections::HashMap;

use glam::Vec3;
use rayon::prelude::*;

use super::{Mesh, SceneError};

/// Triangles per parallel work item when collecting crossings.
const TRIANGLE_CHUNK: usize = 2048;
/// Largest accepted grid resolution: 512³ voxels need 134 MB of flags and as many votes.
pub const MAX_RESOLUTION: usize = 512;
/// Empty voxels around the mesh bounds, so spheres that stick out can be seen to overshoot.
const PAD_VOXELS: usize = 1;

/// How the inside/outside classification was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InsideTest {
    /// Crossing parity along z (closed meshes).
    Parity,
    /// Majority of the from-below and from-above parities along x, y and z (open meshes).
    MajorityVote,
}

/// A regular grid of cubic voxels with an inside flag each. Voxel `(x, y, z)` spans
/// `origin + [x, x+1] × voxel_size` (and so on) and has index `x + nx·(y + ny·z)`.
#[derive(Clone, Debug)]
pub struct VoxelGrid {
    pub origin: Vec3,
    pub voxel_size: f32,
    pub dims: [usize; 3],
    inside: Vec<bool>,
}

impl VoxelGrid {
    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    pub fn coords(&self, index: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }

    pub fn center(&self, x: usize, y: usize, z: usize) -> Vec3 {
        self.center_signed([x as i64, y as i64, z as i64])
    }

    /// Centre of a voxel given by signed coordinates, which may lie outside the grid.
    pub fn center_signed(&self, c: [i64; 3]) -> Vec3 {
        self.origin + (Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) + 0.5) * self.voxel_size
    }

    /// Whether the point lies in a voxel inside the solid.
    pub fn is_inside_point(&self, p: Vec3) -> bool {
        let voxel = ((p - self.origin) / self.voxel_size).floor().as_i64vec3();
        self.is_inside([voxel.x, voxel.y, voxel.z])
    }

    /// Whether the voxel is inside the solid; everything beyond the grid is outside.
    pub fn is_inside(&self, c: [i64; 3]) -> bool {
        let in_grid = (0..3).all(|a| c[a] >= 0 && (c[a] as usize) < self.dims[a]);
        in_grid && self.inside[self.index(c[0] as usize, c[1] as usize, c[2] as usize)]
    }

    pub fn inside_flags(&self) -> &[bool] {
        &self.inside
    }

    pub fn inside_count(&self) -> usize {
        self.inside.iter().filter(|&&inside| inside).count()
    }

    pub fn voxel_count(&self) -> usize {
        self.inside.len()
    }
}

/// A voxelised solid and how it was obtained.
#[derive(Clone, Debug)]
pub struct Voxelisation {
    pub grid: VoxelGrid,
    /// The mesh passed [`is_closed`].
    pub closed: bool,
    pub test: InsideTest,
    /// Columns along the parity axes whose rays crossed the surface an odd number of
    /// times: holes (open meshes) or numerically degenerate geometry (closed meshes).
    pub odd_columns: usize,
}

/// Whether the mesh bounds a solid: after merging vertices with identical positions,
/// every edge of a non-degenerate triangle is used exactly once in each direction
/// (two triangles per edge, consistently oriented).
pub fn is_closed(mesh: &Mesh) -> bool {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(mesh.positions.len());
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let next = ids.len() as u32;
            *ids.entry(p.to_array().map(f32::to_bits)).or_insert(next)
        })
        .collect();
    let mut edges: Vec<u64> = Vec::with_capacity(mesh.indices.len());
    for triangle in mesh.indices.chunks_exact(3) {
        let Some(corners) =
            triangle.iter().map(|&i| welded.get(i as usize).copied()).collect::<Option<Vec<u32>>>()
        else {
            return false;
        };
        if corners[0] == corners[1] || corners[1] == corners[2] || corners[2] == corners[0] {
            continue; // Collapsed after welding: no area, no edges.
        }
        for e in 0..3 {
            edges.push(edge_key(corners[e], corners[(e + 1) % 3]));
        }
    }
    if edges.is_empty() {
        return false;
    }
    edges.sort_unstable();
    if edges.windows(2).any(|pair| pair[0] == pair[1]) {
        return false;
    }
    edges
        .iter()
        .all(|&key| edges.binary_search(&edge_key((key & 0xffff_ffff) as u32, (key >> 32) as u32)).is_ok())
}

fn edge_key(from: u32, to: u32) -> u64 {
    (u64::from(from) << 32) | u64::from(to)
}

/// Voxelises the solid bounded by `mesh` on a grid whose longest side has `resolution`
/// voxels (clamped to 4..=512, which bounds memory at about 300 MB; plus padding),
/// choosing the inside test as described in the module docs.
pub fn voxelise(mesh: &Mesh, resolution: usize) -> Result<Voxelisation, SceneError> {
    let failure =
        |message: &str| SceneError::SphereSet { object: mesh.name.clone(), message: message.into() };
    let bounds = mesh.bounds();
    let extent = bounds.max - bounds.min;
    let longest = extent.max_element();
    if bounds.is_empty() || !longest.is_finite() || longest <= 0.0 {
        return Err(failure("its bounds have no extent"));
    }
    let resolution = resolution.clamp(4, MAX_RESOLUTION);
    let voxel_size = longest / resolution as f32;
    let dims = extent.to_array().map(|e| ((e / voxel_size).ceil() as usize).max(1) + 2 * PAD_VOXELS);
    let size = Vec3::new(dims[0] as f32, dims[1] as f32, dims[2] as f32) * voxel_size;
    // Centred on the bounds, so symmetric meshes get symmetric voxelisations.
    let origin = bounds.center() - 0.5 * size;
    let mut grid = VoxelGrid { origin, voxel_size, dims, inside: vec![false; dims.iter().product()] };

    let closed = is_closed(mesh);
    let mut test = InsideTest::Parity;
    let mut odd_columns = 0;
    if closed {
        let mut inside = vec![false; grid.voxel_count()];
        let crossings = column_crossings(mesh, &grid, 2);
        odd_columns = fill_axis(&grid, 2, &crossings, |voxel, below, _| inside[voxel] = below);
        grid.inside = inside;
    }
    if !closed || odd_columns > 0 {
        test = InsideTest::MajorityVote;
        let mut votes = vec![0u8; grid.voxel_count()];
        odd_columns = 0;
        for axis in 0..3 {
            let crossings = column_crossings(mesh, &grid, axis);
            odd_columns += fill_axis(&grid, axis, &crossings, |voxel, below, above| {
                votes[voxel] += u8::from(below) + u8::from(above);
            });
        }
        grid.inside = votes.into_iter().map(|votes| votes >= 4).collect();
    }
    if grid.inside_count() == 0 {
        return Err(failure("it encloses no voxel of the grid (flat, or too thin for the resolution)"));
    }
    Ok(Voxelisation { grid, closed, test, odd_columns })
}

/// The two axes spanning the plane of columns for rays along `axis`.
fn plane_axes(axis: usize) -> (usize, usize) {
    ((axis + 1) % 3, (axis + 2) % 3)
}

/// Every (column, depth) where a ray along `axis` through a column centre crosses a
/// triangle, sorted by column then depth. Coordinates are in voxel units from the
/// grid origin, so column centres sit at `i + 0.5`.
fn column_crossings(mesh: &Mesh, grid: &VoxelGrid, axis: usize) -> Vec<(u32, f32)> {
    let (u, v) = plane_axes(axis);
    let (nu, nv) = (grid.dims[u], grid.dims[v]);
    let to_grid = |p: Vec3| {
        let local = (p - grid.origin) / grid.voxel_size;
        [f64::from(local[u]), f64::from(local[v]), f64::from(local[axis])]
    };
    let chunks: Vec<Vec<(u32, f32)>> = mesh
        .indices
        .par_chunks(3 * TRIANGLE_CHUNK)
        .map(|chunk| {
            let mut found = Vec::new();
            for triangle in chunk.chunks_exact(3) {
                let corner = |k: usize| mesh.positions.get(triangle[k] as usize).map(|&p| to_grid(p));
                let (Some(a), Some(b), Some(c)) = (corner(0), corner(1), corner(2)) else { continue };
                let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                if area == 0.0 || !area.is_finite() {
                    continue; // Edge-on: covers no column (its neighbours do, consistently).
                }
                let column_range = |k: usize, n: usize| {
                    let lo = a[k].min(b[k]).min(c[k]);
                    let hi = a[k].max(b[k]).max(c[k]);
                    let first = (lo - 0.5).ceil().max(0.0) as usize;
                    let last = ((hi - 0.5).floor().min(n as f64 - 1.0)).max(-1.0) as i64;
                    first as i64..=last
                };
                for j in column_range(1, nv) {
                    for i in column_range(0, nu) {
                        let p = [i as f64 + 0.5, j as f64 + 0.5];
                        let w = [edge_side(b, c, p), edge_side(c, a, p), edge_side(a, b, p)];
                        let sign = area.signum();
                        if w.iter().all(|&(side, _)| side == sign) {
                            let (wa, wb, wc) = (w[0].1, w[1].1, w[2].1);
                            let depth = (wa * a[2] + wb * b[2] + wc * c[2]) / area;
                            found.push(((i as usize + nu * j as usize) as u32, depth as f32));
                        }
                    }
                }
            }
            found
        })
        .collect();
    let mut crossings: Vec<(u32, f32)> = chunks.concat();
    crossings.sort_unstable_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
    crossings
}

/// Which side of the directed edge `a -> b` the point `p` lies on (+1 left, -1 right),
/// never 0: exact ties are broken by simulation of simplicity. Also returns the edge
/// function value (twice the signed area of `a, b, p`) for barycentric interpolation.
fn edge_side(a: [f64; 3], b: [f64; 3], p: [f64; 2]) -> (f64, f64) {
    // Evaluate with the endpoints in lexicographic order so that the reversed edge of
    // the neighbouring triangle gets exactly the negated value.
    let swapped = (a[0], a[1]) > (b[0], b[1]);
    let (s, t) = if swapped { (b, a) } else { (a, b) };
    let mut w = (t[0] - s[0]) * (p[1] - s[1]) - (t[1] - s[1]) * (p[0] - s[0]);
    let mut side = w.signum();
    if w == 0.0 {
        w = 0.0; // No negative zero in the barycentric sum.
                 // p + (ε, ε²): dw = -(t.y - s.y)·ε + (t.x - s.x)·ε².
        let dy = t[1] - s[1];
        side = if dy != 0.0 { -dy.signum() } else { (t[0] - s[0]).signum() };
    }
    if swapped {
        (-side, -w)
    } else {
        (side, w)
    }
}

/// Walks each column along `axis` and calls `visit(voxel, parity_below, parity_above)`
/// for every voxel of a column that has crossings. Returns the number of columns with an
/// odd number of crossings.
fn fill_axis(
    grid: &VoxelGrid,
    axis: usize,
    crossings: &[(u32, f32)],
    mut visit: impl FnMut(usize, bool, bool),
) -> usize {
    let (u, v) = plane_axes(axis);
    let nu = grid.dims[u];
    let mut odd_columns = 0;
    for column in crossings.chunk_by(|x, y| x.0 == y.0) {
        let id = column[0].0 as usize;
        let (i, j) = (id % nu, id / nu);
        let total = column.len();
        odd_columns += total % 2;
        let mut below = 0;
        for k in 0..grid.dims[axis] {
            let depth = k as f32 + 0.5;
            while below < total && column[below].1 < depth {
                below += 1;
            }
            let mut c = [0; 3];
            c[axis] = k;
            c[u] = i;
            c[v] = j;
            visit(grid.index(c[0], c[1], c[2]), below % 2 == 1, (total - below) % 2 == 1);
        }
    }
    odd_columns
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::uv_sphere;

    #[test]
    fn uv_sphere_is_closed_and_its_voxel_volume_is_right() {
        let mesh = uv_sphere("s", Vec3::ZERO, 1.0, 24, 48, Vec3::ONE);
        assert!(is_closed(&mesh));
        let solid = voxelise(&mesh, 40).expect("voxelise");
        assert_eq!(solid.test, InsideTest::Parity);
        assert_eq!(solid.odd_columns, 0);
        let volume = solid.grid.inside_count() as f32 * solid.grid.voxel_size.powi(3);
        let exact = 4.0 / 3.0 * std::f32::consts::PI;
        assert!((volume / exact - 1.0).abs() < 0.03, "{volume} vs {exact}");
    }

    #[test]
    fn removing_a_triangle_opens_the_mesh_and_the_vote_still_fills_it() {
        let mut mesh = uv_sphere("s", Vec3::ZERO, 1.0, 24, 48, Vec3::ONE);
        mesh.indices.truncate(mesh.indices.len() - 3);
        assert!(!is_closed(&mesh));
        let solid = voxelise(&mesh, 32).expect("voxelise");
        assert_eq!(solid.test, InsideTest::MajorityVote);
        let volume = solid.grid.inside_count() as f32 * solid.grid.voxel_size.powi(3);
        assert!((volume / (4.0 / 3.0 * std::f32::consts::PI) - 1.0).abs() < 0.05, "{volume}");
    }

    #[test]
    fn shared_edge_ties_count_once() {
        // Two triangles sharing the diagonal of a unit square; the point on the diagonal
        // must land in exactly one of them.
        let a = [0.0, 0.0, 0.0];
        let b = [1.0, 0.0, 0.0];
        let c = [1.0, 1.0, 0.0];
        let d = [0.0, 1.0, 0.0];
        for p in [[0.5, 0.5], [0.0, 0.0], [1.0, 1.0], [0.25, 0.25]] {
            let inside = |t: [[f64; 3]; 3]| {
                [edge_side(t[1], t[2], p), edge_side(t[2], t[0], p), edge_side(t[0], t[1], p)]
                    .iter()
                    .all(|&(side, _)| side == 1.0)
            };
            let hits = usize::from(inside([a, b, c])) + usize::from(inside([a, c, d]));
            assert!(hits <= 1, "{p:?}");
            if p == [0.5, 0.5] || p == [0.25, 0.25] {
                assert_eq!(hits, 1, "{p:?}");
            }
        }
    }
}
