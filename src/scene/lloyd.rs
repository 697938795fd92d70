//! Lloyd (k-means) clustering of the voxel samples of a solid: the first step of the
//! sphere-set fit (paper §5, after Wang et al. 2006).
//!
//! Each cluster becomes one sphere, so clusters should be compact blobs of similar volume;
//! k-means on points that fill the solid gives exactly that.
//!
//! * Seeding: k-means++ (Arthur & Vassilvitskii 2007) driven by a fixed-seed SplitMix64
//!   generator, so the same input always gives the same spheres. It runs on the bricks'
//!   sample means weighted by their sample counts (about 40× fewer points than samples;
//!   seeding is `O(points × k)` and sequential in `k`), or on the samples themselves
//!   when there are fewer bricks than clusters.
//! * Assignment: samples are stored in bricks of `BRICK³` voxels. Per brick only the
//!   centres that can be nearest to some point of the brick are tested (those whose
//!   distance to the brick's box is at most the smallest farthest-corner distance), which
//!   turns the `samples × k` scan into roughly `samples × (a few dozen)`.
//! * Every reduction is either integer or sequential in a fixed order, so the result does
//!   not depend on the number of threads.

use std::ops::Range;

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use super::voxel::VoxelGrid;

/// Brick edge in voxels for the assignment pruning: small enough that a brick sees few
/// candidate centres, large enough that the per-brick candidate search is amortised.
const BRICK: usize = 4;
/// Samples per parallel work item in the seeding passes.
const CHUNK: usize = 4096;

/// The inside voxel centres of a grid, grouped brick by brick.
#[derive(Clone, Debug)]
pub struct Samples {
    pub points: Vec<Vec3>,
    /// Grid index of each point's voxel.
    pub voxels: Vec<u32>,
    pub bricks: Vec<Brick>,
}

/// A contiguous run of samples and the box around them.
#[derive(Clone, Debug)]
pub struct Brick {
    pub range: Range<usize>,
    pub min: Vec3,
    pub max: Vec3,
}

/// The outcome of [`lloyd`]: `centres[c]` is the mean of the samples labelled `c`
/// (or a reseeded point for a cluster that ended up empty).
#[derive(Clone, Debug)]
pub struct Clustering {
    pub centres: Vec<Vec3>,
    pub labels: Vec<u32>,
    /// Assignment and update rounds run.
    pub iterations: usize,
    /// Whether the last assignment moved at most 1 in 1000 samples to another cluster.
    pub converged: bool,
}

/// The inside voxels of `grid` as sample points.
pub fn inside_samples(grid: &VoxelGrid) -> Samples {
    let [nx, ny, nz] = grid.dims;
    let inside = grid.inside_flags();
    let mut samples = Samples { points: Vec::new(), voxels: Vec::new(), bricks: Vec::new() };
    for bz in (0..nz).step_by(BRICK) {
        for by in (0..ny).step_by(BRICK) {
            for bx in (0..nx).step_by(BRICK) {
                let start = samples.points.len();
                let (mut min, mut max) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
                for z in bz..(bz + BRICK).min(nz) {
                    for y in by..(by + BRICK).min(ny) {
                        for x in bx..(bx + BRICK).min(nx) {
                            let index = grid.index(x, y, z);
                            if inside[index] {
                                let p = grid.center(x, y, z);
                                min = min.min(p);
                                max = max.max(p);
                                samples.points.push(p);
                                samples.voxels.push(index as u32);
                            }
                        }
                    }
                }
                if samples.points.len() > start {
                    samples.bricks.push(Brick { range: start..samples.points.len(), min, max });
                }
            }
        }
    }
    samples
}

/// Clusters the samples into at most `k` clusters (fewer only if there are fewer
/// distinct samples), running at most `max_iterations` Lloyd rounds and stopping early
/// once an assignment moves at most 1 in 1000 samples.
pub fn lloyd(samples: &Samples, k: usize, max_iterations: usize, seed: u64) -> Clustering {
    let points = &samples.points;
    let mut rng = SplitMix64(seed);
    let k = k.min(points.len());
    let mut centres = if samples.bricks.len() >= k {
        let (means, counts): (Vec<Vec3>, Vec<f32>) = samples
            .bricks
            .iter()
            .map(|brick| {
                let sum: DVec3 = points[brick.range.clone()].iter().map(|p| p.as_dvec3()).sum();
                ((sum / brick.range.len() as f64).as_vec3(), brick.range.len() as f32)
            })
            .unzip();
        seed_centres(&means, &counts, k, &mut rng)
    } else {
        seed_centres(points, &vec![1.0; points.len()], k, &mut rng)
    };
    let mut labels = vec![u32::MAX; points.len()];
    let mut distances = vec![0f32; points.len()];
    let mut iterations = 0;
    let mut converged = false;
    while iterations < max_iterations.max(1) {
        let changed = assign(samples, &centres, &mut labels, &mut distances);
        // The tail of Lloyd's algorithm moves a handful of boundary samples per round for
        // many rounds; once fewer than 1 in 1000 move, the spheres no longer change visibly.
        if changed <= points.len() / 1000 {
            converged = true;
            break;
        }
        update_centres(points, &labels, &distances, &mut centres);
        iterations += 1;
    }
    Clustering { centres, labels, iterations, converged }
}

/// Weighted k-means++: each new centre is a point drawn with probability proportional to
/// its weight times its squared distance to the nearest centre so far. The first centre
/// is drawn uniformly.
fn seed_centres(points: &[Vec3], weights: &[f32], k: usize, rng: &mut SplitMix64) -> Vec<Vec3> {
    if points.is_empty() || k == 0 {
        return Vec::new();
    }
    let mut centres = vec![points[rng.below(points.len())]];
    let mut nearest = vec![f32::INFINITY; points.len()];
    let mut scores = vec![0f32; points.len()];
    let mut chunk_sums = vec![0f64; points.len().div_ceil(CHUNK)];
    while centres.len() < k {
        let newest = centres[centres.len() - 1];
        nearest
            .par_chunks_mut(CHUNK)
            .zip(scores.par_chunks_mut(CHUNK))
            .zip(points.par_chunks(CHUNK).zip(weights.par_chunks(CHUNK)))
            .zip(chunk_sums.par_iter_mut())
            .for_each(|(((nearest, scores), (points, weights)), sum)| {
                for (((d, score), p), w) in nearest.iter_mut().zip(scores.iter_mut()).zip(points).zip(weights)
                {
                    *d = d.min(p.distance_squared(newest));
                    *score = w * *d;
                }
                *sum = scores.iter().map(|&s| f64::from(s)).sum();
            });
        let total: f64 = chunk_sums.iter().sum();
        if total <= 0.0 {
            break; // Every point coincides with a centre: no more distinct points.
        }
        centres.push(points[draw_weighted(&scores, &chunk_sums, rng.unit() * total)]);
    }
    centres
}

/// The index where the running sum of `weights` first exceeds `target`.
fn draw_weighted(weights: &[f32], chunk_sums: &[f64], mut target: f64) -> usize {
    for (chunk, &sum) in chunk_sums.iter().enumerate() {
        if target < sum {
            let start = chunk * CHUNK;
            let mut last_positive = start;
            for (offset, &w) in weights[start..].iter().take(CHUNK).enumerate() {
                if w > 0.0 {
                    last_positive = start + offset;
                    target -= f64::from(w);
                    if target < 0.0 {
                        return last_positive;
                    }
                }
            }
            return last_positive; // Rounding left a sliver at the end of the chunk.
        }
        target -= sum;
    }
    // Rounding pushed the target past the end: take the heaviest sample.
    weights.iter().enumerate().fold(0, |best, (i, &w)| if w > weights[best] { i } else { best })
}

/// Labels every sample with its nearest centre (lowest index on ties) and records the
/// squared distance. Returns how many labels changed.
fn assign(samples: &Samples, centres: &[Vec3], labels: &mut [u32], distances: &mut [f32]) -> usize {
    let per_brick: Vec<Vec<(u32, f32)>> = samples
        .bricks
        .par_iter()
        .map(|brick| {
            let candidates = candidates_for(brick, centres);
            samples.points[brick.range.clone()]
                .iter()
                .map(|p| {
                    let mut best = (u32::MAX, f32::INFINITY);
                    for &c in &candidates {
                        let d = p.distance_squared(centres[c as usize]);
                        if d < best.1 {
                            best = (c, d);
                        }
                    }
                    best
                })
                .collect()
        })
        .collect();
    let mut changed = 0;
    for (brick, results) in samples.bricks.iter().zip(per_brick) {
        for (i, (label, distance)) in brick.range.clone().zip(results) {
            changed += usize::from(labels[i] != label);
            labels[i] = label;
            distances[i] = distance;
        }
    }
    changed
}

/// Centres that may be the nearest for some point of the brick, in increasing index order.
fn candidates_for(brick: &Brick, centres: &[Vec3]) -> Vec<u32> {
    let near = |c: Vec3| (c - c.clamp(brick.min, brick.max)).length_squared();
    let far = |c: Vec3| {
        let corner = Vec3::select((c - brick.min).cmpgt(brick.max - c), brick.min, brick.max);
        c.distance_squared(corner)
    };
    let bound = centres.iter().map(|&c| far(c)).fold(f32::INFINITY, f32::min);
    // A little slack so rounding never drops the true nearest centre.
    let bound = bound * (1.0 + 1e-5) + f32::EPSILON;
    (0..centres.len() as u32).filter(|&c| near(centres[c as usize]) <= bound).collect()
}

/// Moves each centre to the mean of its samples. A cluster left empty is restarted at
/// the sample farthest from its own centre, the point worst served by the current set.
fn update_centres(points: &[Vec3], labels: &[u32], distances: &[f32], centres: &mut [Vec3]) {
    let mut sums = vec![DVec3::ZERO; centres.len()];
    let mut counts = vec![0usize; centres.len()];
    for (p, &label) in points.iter().zip(labels) {
        sums[label as usize] += p.as_dvec3();
        counts[label as usize] += 1;
    }
    let mut empty = Vec::new();
    for (c, (centre, (&sum, &count))) in centres.iter_mut().zip(sums.iter().zip(&counts)).enumerate() {
        if count > 0 {
            *centre = (sum / count as f64).as_vec3();
        } else {
            empty.push(c);
        }
    }
    if !empty.is_empty() {
        let mut worst: Vec<usize> = (0..points.len()).collect();
        worst.sort_unstable_by(|&a, &b| distances[b].total_cmp(&distances[a]).then(a.cmp(&b)));
        for (c, sample) in empty.into_iter().zip(worst) {
            centres[c] = points[sample];
        }
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): tiny, fast and good enough for seeding.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples_of(points: Vec<Vec3>) -> Samples {
        let (mut min, mut max) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for &p in &points {
            min = min.min(p);
            max = max.max(p);
        }
        let n = points.len();
        Samples { voxels: (0..n as u32).collect(), bricks: vec![Brick { range: 0..n, min, max }], points }
    }

    #[test]
    fn two_separated_blobs_give_their_means() {
        let mut points = Vec::new();
        for i in 0..50 {
            let t = i as f32 / 50.0;
            points.push(Vec3::new(t, 0.0, 0.0));
            points.push(Vec3::new(10.0 + t, 0.0, 0.0));
        }
        let clustering = lloyd(&samples_of(points), 2, 20, 7);
        assert!(clustering.converged);
        let mut xs: Vec<f32> = clustering.centres.iter().map(|c| c.x).collect();
        xs.sort_by(f32::total_cmp);
        assert!((xs[0] - 0.49).abs() < 1e-4 && (xs[1] - 10.49).abs() < 1e-4, "{xs:?}");
    }

    #[test]
    fn more_clusters_than_distinct_points_stops_seeding() {
        let clustering = lloyd(&samples_of(vec![Vec3::ONE; 5]), 3, 5, 1);
        assert_eq!(clustering.centres.len(), 1);
        assert!(clustering.labels.iter().all(|&l| l == 0));
    }

    #[test]
    fn candidate_pruning_keeps_the_nearest_centre() {
        let brick = Brick { range: 0..0, min: Vec3::ZERO, max: Vec3::ONE };
        let centres = [Vec3::new(5.0, 0.5, 0.5), Vec3::new(-0.2, 0.5, 0.5), Vec3::new(1.3, 0.5, 0.5)];
        let candidates = candidates_for(&brick, &centres);
        assert_eq!(candidates, vec![1, 2]);
    }

    #[test]
    fn weighted_draw_respects_zero_weights() {
        let weights = vec![0.0, 0.0, 1.0, 0.0];
        let sums = vec![1.0];
        assert_eq!(draw_weighted(&weights, &sums, 0.0), 2);
        assert_eq!(draw_weighted(&weights, &sums, 0.999), 2);
        assert_eq!(draw_weighted(&weights, &sums, 5.0), 2);
    }
}
