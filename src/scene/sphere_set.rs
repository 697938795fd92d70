//! Sphere sets approximating a mesh's solid: the distant occluders of paper §5 ("a
//! combination of Lloyd clustering and an optimizing step", after Wang et al. 2006).
//!
//! Steps of [`build_sphere_set`]:
//! 1. Voxelise the solid ([`voxel`](super::voxel)): scanline parity for closed meshes, a
//!    6-vote majority for open ones such as scans with holes.
//! 2. Cluster the inside voxel centres into `k` groups by Lloyd's algorithm
//!    ([`lloyd`](super::lloyd)), k-means++ seeded with a fixed seed.
//! 3. One sphere per cluster, centred on the cluster mean. Its radius starts as the
//!    volume-equivalent one, `(3·V/4π)^⅓` for the cluster's voxel volume `V`. The
//!    optimising step then picks, per sphere, the radius that minimises
//!    `E(r) = uncovered(r) + λ·overshoot(r) + μ·overlap(r)`, counted in voxels: the
//!    cluster's own voxels farther than `r` from the centre, the voxels outside the
//!    solid within `r`, and the voxels of other clusters within `r`
//!    ([`SphereSetOptions::overshoot_weight`] `λ = 1`,
//!    [`SphereSetOptions::overlap_weight`] `μ = 0.1` by default). `E` changes only at
//!    voxel distances, so its exact minimum on the grid is found by one sweep over sorted
//!    distances. With `λ = 1` a sphere grows while it gains more of its cluster than it
//!    spills outside the solid; the small `μ` keeps interior spheres from swallowing
//!    their neighbours, since the distant pass adds up overlapping occluders (on the
//!    bunny at K = 256, `μ = 0.1` lowers the mean overlap from 1.49 to 1.31 for 1.5
//!    points of coverage). Unlike Wang et al. the centres are not moved by the optimiser.
//! 4. Quality ([`SphereSetQuality`]) is measured on the same voxel grid.
//! 5. Each sphere is bound to nearby rest-pose vertices ([`binding`](super::binding)) so
//!    it can follow a deforming mesh (paper Fig. 5).

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use super::binding::{bind_spheres, SphereBinding};
use super::lloyd::{inside_samples, lloyd};
use super::voxel::{voxelise, InsideTest, VoxelGrid};
use super::{Mesh, SceneError, Sphere};

/// Parameters of [`build_sphere_set`].
#[derive(Clone, Debug, PartialEq)]
pub struct SphereSetOptions {
    /// Voxels along the longest side of the mesh bounds (clamped to 4..=512). The
    /// default 96 keeps the bunny at K = 256 near 0.2 s; quality barely changes at 128.
    pub resolution: usize,
    /// Upper bound on Lloyd rounds (it stops earlier once at most 1 in 1000 samples
    /// changes cluster in a round).
    pub lloyd_iterations: usize,
    /// Seed of the k-means++ seeding; the same seed gives the same spheres.
    pub seed: u64,
    /// Run the optimising step; `false` keeps the volume-equivalent radii.
    pub optimise_radii: bool,
    /// `λ` in the optimising step's objective: the cost of one voxel of overshoot
    /// relative to one uncovered voxel of the sphere's cluster.
    pub overshoot_weight: f32,
    /// `μ` in the optimising step's objective: the cost of covering one voxel of a
    /// neighbouring cluster (overlap, which the additive distant pass counts twice).
    pub overlap_weight: f32,
    /// Rest-pose vertices each sphere is bound to (8 surround the centre, one per octant).
    pub binding_vertices: usize,
}

impl Default for SphereSetOptions {
    fn default() -> Self {
        Self {
            resolution: 96,
            lloyd_iterations: 16,
            seed: 0x5eed_5eed,
            optimise_radii: true,
            overshoot_weight: 1.0,
            overlap_weight: 0.1,
            binding_vertices: 8,
        }
    }
}

/// How well the union of the spheres matches the voxelised solid.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereSetQuality {
    /// Fraction of the solid's voxels inside at least one sphere.
    pub volume_coverage: f32,
    /// Fraction of the union's voxels that lie outside the solid.
    pub overshoot: f32,
    /// Mean number of spheres containing a covered solid voxel (1 = no overlap). Overlap
    /// matters because the distant pass adds occlusion sphere by sphere.
    pub mean_overlap: f32,
    /// Voxels classified inside the solid.
    pub inside_voxels: usize,
    /// Edge of one voxel in world units.
    pub voxel_size: f32,
    /// Grid size in voxels, padding included.
    pub grid: [usize; 3],
    pub inside_test: InsideTest,
    /// Voxel columns whose ray crossed the surface an odd number of times (holes).
    pub odd_columns: usize,
    /// Lloyd rounds run, and whether they converged before the limit.
    pub lloyd_iterations: usize,
    pub lloyd_converged: bool,
}

/// Spheres fitted to one mesh.
#[derive(Clone, Debug)]
pub struct SphereSet {
    pub spheres: Vec<Sphere>,
    pub quality: SphereSetQuality,
    /// Wall-clock time of [`build_sphere_set`], binding and quality measurement included.
    pub build_seconds: f64,
    /// Whether the mesh passed the closedness test (else the majority-vote solid was used).
    pub closed: bool,
    pub binding: SphereBinding,
}

/// Spheres per mesh object when `--spheres` is not given.
///
/// Few and large: the distant pass adds (or multiplies) spheres independently, so a solid
/// filled with many overlapping small spheres is counted several times along every ray through
/// it. Measured against the ray-traced reference (bunny on a ground plane, combined MAE):
/// K = 8: 0.056, 16: 0.078, 32: 0.103, 64: 0.128, one per 200 triangles (280): 0.110.
pub const DEFAULT_SPHERES_PER_OBJECT: usize = 8;

/// The sphere count for a mesh when none is given: [`DEFAULT_SPHERES_PER_OBJECT`], fewer for
/// meshes too small to need them (one per 8 triangles, at least 1).
pub fn default_sphere_count(mesh: &Mesh) -> usize {
    (mesh.triangle_count() / 8).clamp(1, DEFAULT_SPHERES_PER_OBJECT)
}

/// Fits about `k` spheres to the solid bounded by `mesh` (see the module docs).
///
/// Fewer than `k` spheres come back when the solid has fewer inside voxels than `k`, or
/// a cluster ends up empty. Errors: the mesh fails [`Mesh::validate`], `k` is 0, or the
/// mesh encloses no voxel at this resolution.
pub fn build_sphere_set(mesh: &Mesh, k: usize, options: &SphereSetOptions) -> Result<SphereSet, SceneError> {
    let start = Instant::now();
    mesh.validate()?;
    if k == 0 {
        return Err(SceneError::SphereSet {
            object: mesh.name.clone(),
            message: "the sphere count must be at least 1".into(),
        });
    }
    let solid = voxelise(mesh, options.resolution)?;
    let grid = &solid.grid;
    let samples = inside_samples(grid);
    let clustering = lloyd(&samples, k, options.lloyd_iterations, options.seed);

    // Sample indices grouped by cluster (counting sort keeps them in sample order).
    let clusters = group_by_label(&clustering.labels, clustering.centres.len());
    let mut owner = vec![u32::MAX; grid.voxel_count()];
    for (&voxel, &label) in samples.voxels.iter().zip(&clustering.labels) {
        owner[voxel as usize] = label;
    }
    let spheres: Vec<Sphere> = clusters
        .par_iter()
        .zip(&clustering.centres)
        .enumerate()
        .filter(|(_, (members, _))| !members.is_empty())
        .map(|(cluster, (members, &centroid))| {
            let own: Vec<Vec3> = members.iter().map(|&i| samples.points[i as usize]).collect();
            let centre = centre_inside(grid, centroid, &own);
            Sphere::new(centre, fit_radius(grid, &owner, cluster as u32, centre, &own, options))
        })
        .collect();

    let (volume_coverage, overshoot, mean_overlap) = measure(grid, &spheres);
    let quality = SphereSetQuality {
        volume_coverage,
        overshoot,
        mean_overlap,
        inside_voxels: samples.points.len(),
        voxel_size: grid.voxel_size,
        grid: grid.dims,
        inside_test: solid.test,
        odd_columns: solid.odd_columns,
        lloyd_iterations: clustering.iterations,
        lloyd_converged: clustering.converged,
    };
    let binding = bind_spheres(&mesh.positions, &spheres, options.binding_vertices);
    Ok(SphereSet {
        spheres,
        quality,
        build_seconds: start.elapsed().as_secs_f64(),
        closed: solid.closed,
        binding,
    })
}

/// The cluster's centroid if it lies in the solid, else its member nearest to the centroid.
/// A cluster of a thin, bent solid (the boards meeting in a shelf's corner, a room's walls)
/// has its centroid in the free space they enclose, and a sphere there, however its radius is
/// chosen, stands for empty space: it occluded the middle of every cell as a dark blob.
fn centre_inside(grid: &VoxelGrid, centroid: Vec3, own: &[Vec3]) -> Vec3 {
    if grid.is_inside_point(centroid) {
        return centroid;
    }
    let nearest = |a: &Vec3, b: &Vec3| a.distance_squared(centroid).total_cmp(&b.distance_squared(centroid));
    own.iter().copied().min_by(nearest).unwrap_or(centroid)
}

fn group_by_label(labels: &[u32], clusters: usize) -> Vec<Vec<u32>> {
    let mut groups = vec![Vec::new(); clusters];
    for (i, &label) in labels.iter().enumerate() {
        if let Some(group) = groups.get_mut(label as usize) {
            group.push(i as u32);
        }
    }
    groups
}

/// The radius of sphere `cluster`: volume-equivalent, or the minimiser of
/// `uncovered + λ·overshoot + μ·overlap` over the voxel grid (module docs, step 3).
/// `owner` gives each grid voxel's cluster (`u32::MAX` outside the solid).
fn fit_radius(
    grid: &VoxelGrid,
    owner: &[u32],
    cluster: u32,
    centre: Vec3,
    own: &[Vec3],
    options: &SphereSetOptions,
) -> f32 {
    let h = grid.voxel_size;
    let volume_radius = (3.0 * own.len() as f32 / (4.0 * std::f32::consts::PI)).cbrt() * h;
    if !options.optimise_radii {
        return volume_radius;
    }
    let mut own_distances: Vec<f32> = own.iter().map(|p| p.distance(centre)).collect();
    own_distances.sort_unstable_by(f32::total_cmp);
    let reach = own_distances.last().copied().unwrap_or(0.0);

    // Outside and foreign voxels within `reach` (a sphere never needs to be larger) and
    // one voxel beyond, where the surface goes if the sphere covers its whole cluster.
    let (mut outside, mut foreign) = (Vec::new(), Vec::new());
    let local = (centre - grid.origin) / h - 0.5;
    let limit = reach + h;
    let lo = (local - limit / h).floor().as_i64vec3();
    let hi = (local + limit / h).ceil().as_i64vec3();
    for z in lo.z..=hi.z {
        for y in lo.y..=hi.y {
            for x in lo.x..=hi.x {
                let d = grid.center_signed([x, y, z]).distance(centre);
                if d > limit {
                    continue;
                }
                if !grid.is_inside([x, y, z]) {
                    outside.push(d);
                } else if owner[grid.index(x as usize, y as usize, z as usize)] != cluster {
                    foreign.push(d);
                }
            }
        }
    }
    outside.sort_unstable_by(f32::total_cmp);
    foreign.sort_unstable_by(f32::total_cmp);

    // Sweep the candidate radii (the own distances) in increasing order.
    let (lambda, mu) = (options.overshoot_weight.max(0.0), options.overlap_weight.max(0.0));
    let n = own_distances.len();
    let (mut spilled, mut shared) = (0, 0);
    let mut best = (f32::INFINITY, 0usize);
    for j in 0..n {
        let r = own_distances[j];
        if j + 1 < n && own_distances[j + 1] == r {
            continue; // Take a group of equal distances as a whole.
        }
        spilled += outside[spilled..].iter().take_while(|&&d| d <= r).count();
        shared += foreign[shared..].iter().take_while(|&&d| d <= r).count();
        let cost = (n - j - 1) as f32 + lambda * spilled as f32 + mu * shared as f32;
        if cost < best.0 {
            best = (cost, j);
        }
    }
    // Put the surface halfway to the next voxel centre rather than through the last one
    // it contains, so the sphere's volume matches the voxels it claims.
    let r = own_distances.get(best.1).copied().unwrap_or(volume_radius);
    let beyond = |list: &[f32]| list.iter().copied().find(|&d| d > r);
    let next = [own_distances.get(best.1 + 1).copied(), beyond(&outside), beyond(&foreign)]
        .into_iter()
        .flatten()
        .fold(r + h, f32::min);
    (0.5 * (r + next)).max(0.5 * h)
}

/// `(coverage, overshoot, mean overlap)` of the spheres against the grid's solid.
/// Counting happens on the grid grown to contain every sphere, so overshoot beyond the
/// mesh bounds is counted too.
fn measure(grid: &VoxelGrid, spheres: &[Sphere]) -> (f32, f32, f32) {
    let h = grid.voxel_size;
    let voxel_range = |s: &Sphere| {
        let local = (s.center() - grid.origin) / h - 0.5;
        let steps = s.radius / h;
        ((local - steps).floor().as_i64vec3(), (local + steps).ceil().as_i64vec3())
    };
    let (mut lo, mut hi) = ([0i64; 3], grid.dims.map(|d| d as i64 - 1));
    for s in spheres {
        let (a, b) = voxel_range(s);
        for axis in 0..3 {
            lo[axis] = lo[axis].min(a[axis]);
            hi[axis] = hi[axis].max(b[axis]);
        }
    }
    let dims = [0, 1, 2].map(|a| (hi[a] - lo[a] + 1) as usize);
    let slice = dims[0] * dims[1];

    // Per z-slice: for each voxel, how many spheres contain its centre; then the totals.
    let totals = (0..dims[2])
        .into_par_iter()
        .map(|zi| {
            let mut counts = vec![0u16; slice];
            let z = lo[2] + zi as i64;
            for s in spheres {
                let (a, b) = voxel_range(s);
                if z < a.z || z > b.z {
                    continue;
                }
                let r2 = s.radius * s.radius;
                for y in a.y..=b.y {
                    for x in a.x..=b.x {
                        if grid.center_signed([x, y, z]).distance_squared(s.center()) <= r2 {
                            let cell = (x - lo[0]) as usize + dims[0] * (y - lo[1]) as usize;
                            counts[cell] = counts[cell].saturating_add(1);
                        }
                    }
                }
            }
            let mut t = [0u64; 4]; // covered inside, union, union outside, overlap sum
            for (cell, &count) in counts.iter().enumerate() {
                let c = [lo[0] + (cell % dims[0]) as i64, lo[1] + (cell / dims[0]) as i64, z];
                let inside = grid.is_inside(c);
                if count > 0 {
                    t[1] += 1;
                    if inside {
                        t[0] += 1;
                        t[3] += u64::from(count);
                    } else {
                        t[2] += 1;
                    }
                }
            }
            t
        })
        .reduce(|| [0; 4], |a, b| [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]);
    let inside_total = grid.inside_count() as f64;
    let ratio = |a: u64, b: f64| if b > 0.0 { (a as f64 / b) as f32 } else { 0.0 };
    (ratio(totals[0], inside_total), ratio(totals[2], totals[1] as f64), ratio(totals[3], totals[0] as f64))
}
