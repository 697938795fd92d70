//! The visibility bitmask of the union of occluders (paper §8.2), the CPU twin of
//! `glsl/include/direction_mask.glsl`.
//!
//! A receiver's hemisphere holds K = [`MASK_RINGS`] × [`MASK_SECTORS`] cosine-distributed
//! directions, one bit each. Every occluder sets the bits of the directions it blocks and the
//! occluders merge with OR, so a sphere hidden behind another adds nothing, where a sum
//! (`add`) counts it again and a product (`multiply`) counts it as independent.
//! Occlusion = popcount / K.
//!
//! **Estimator.** Cell (ring i, sector j) of the unit square maps to the direction with
//! sin²β = u = (i + ξ_u)/RINGS and φ = 2π(j + ξ_v,i)/SECTORS (Malley's method: uniform in
//! the square is cosine-distributed on the hemisphere). A pixel's jitter ξ places every
//! direction uniformly within its cell, so each bit's expectation is its cell's share of the
//! blocked cosine-weighted solid angle, and E[popcount/K] is exactly the occlusion of the
//! union, however small a cone is. The pixel-to-pixel jitter makes the error noise, which the
//! denoise pass averages away.
//!
//! The GPU evaluates the GLSL version; this one exists so tests can check it against a direct
//! per-direction test, the closed form and the GPU output.

use glam::{Vec2, Vec3, Vec4};

use crate::occlusion::{fast_acos, fast_atan2};
use crate::scene::surfels::SurfelPatch;
use crate::shader_interface::{MASK_RINGS, MASK_SECTORS};

/// Directions per receiver: bits of the mask.
pub const MASK_DIRECTIONS: u32 = MASK_RINGS * MASK_SECTORS;
/// Each ring's sectors are offset by the golden ratio's fraction from the previous ring's.
const RING_TWIST: f32 = 0.618_034;
const FULL_RING: u32 = (1 << MASK_SECTORS) - 1;
// Two rings per 32-bit word, all in one R32G32B32A32_UINT texel (as the GLSL packs them).
const _: () = assert!(MASK_SECTORS == 16 && MASK_RINGS == 8);

/// 128 bits, two rings per word (ring i in word i/2, bits 16·(i mod 2) and up).
pub type Mask = [u32; 4];

/// A receiver's tangent frame and jitter.
#[derive(Clone, Copy, Debug)]
pub struct MaskFrame {
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
    pub ring_jitter: f32,
    pub sector_jitter: f32,
}

/// The shader's per-pixel jitter: two rank-1 lattices over the pixel grid, 32-bit fixed point.
pub fn mask_jitter(x: u32, y: u32) -> (f32, f32) {
    let u = x.wrapping_mul(3_242_174_889).wrapping_add(y.wrapping_mul(2_447_445_413));
    let v =
        x.wrapping_mul(2_447_445_413).wrapping_add(y.wrapping_mul(1_772_655_621)).wrapping_add(2_654_435_769);
    ((u >> 8) as f32 / 16_777_216.0, (v >> 8) as f32 / 16_777_216.0)
}

impl MaskFrame {
    /// Frame around the unit normal `n` (Duff et al. 2017) with the given jitter.
    pub fn new(n: Vec3, ring_jitter: f32, sector_jitter: f32) -> MaskFrame {
        let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
        let a = -1.0 / (s + n.z);
        let b = n.x * n.y * a;
        MaskFrame {
            t: Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
            b: Vec3::new(b, s + n.y * n.y * a, -n.y),
            n,
            ring_jitter,
            sector_jitter,
        }
    }

    fn sector_offset(&self, ring: u32) -> f32 {
        (self.sector_jitter + ring as f32 * RING_TWIST).fract()
    }

    /// Direction of bit (ring, sector), world space.
    pub fn direction(&self, ring: u32, sector: u32) -> Vec3 {
        let u = (ring as f32 + self.ring_jitter) / MASK_RINGS as f32;
        let phi = std::f32::consts::TAU * (sector as f32 + self.sector_offset(ring)) / MASK_SECTORS as f32;
        let sin_beta = u.sqrt();
        self.t * (sin_beta * phi.cos()) + self.b * (sin_beta * phi.sin()) + self.n * (1.0 - u).sqrt()
    }
}

/// `count` consecutive sectors of a ring from sector `first` (any integer), wrapping.
fn sector_run(first: i32, count: i32) -> u32 {
    if count <= 0 {
        return 0;
    }
    if count >= MASK_SECTORS as i32 {
        return FULL_RING;
    }
    let run = (1u32 << count) - 1;
    let shift = (first as u32) & (MASK_SECTORS - 1);
    ((run << shift) | (run >> (MASK_SECTORS - shift))) & FULL_RING
}

/// The directions blocked by a cone with unit `axis` and sin² of its half-angle, per ring
/// (same steps as the GLSL `cone_mask`).
pub fn cone_mask(f: &MaskFrame, axis: Vec3, sin_alpha2: f32) -> Mask {
    let mut mask = [0u32; 4];
    let z = axis.dot(f.n);
    let sin_alpha = sin_alpha2.sqrt();
    if z <= -sin_alpha {
        return mask;
    }
    let cos_alpha = (1.0 - sin_alpha2).max(0.0).sqrt();
    let (x, y) = (axis.dot(f.t), axis.dot(f.b));
    let sin_theta = (1.0 - z * z).max(0.0).sqrt();
    let cos_near = z * cos_alpha + sin_theta * sin_alpha;
    let cos_far = z * cos_alpha - sin_theta * sin_alpha;
    let u_min = if z >= cos_alpha { 0.0 } else { 1.0 - cos_near * cos_near };
    let u_max = if cos_far <= 0.0 { 1.0 } else { 1.0 - cos_far * cos_far };
    let rings = MASK_RINGS as f32;
    let first_ring = ((u_min * rings - f.ring_jitter - 1e-3).ceil() as i32).max(0);
    let last_ring = ((u_max * rings - f.ring_jitter + 1e-3).floor() as i32).min(MASK_RINGS as i32 - 1);
    let sectors_per_radian = MASK_SECTORS as f32 / std::f32::consts::TAU;
    let axis_sector = fast_atan2(y, x) * sectors_per_radian;
    for i in first_ring..=last_ring {
        let u = (i as f32 + f.ring_jitter) / rings;
        let cos_beta = (1.0 - u).sqrt();
        let reach = u.sqrt() * sin_theta;
        let need = cos_alpha - cos_beta * z;
        let bits = if need <= -reach {
            FULL_RING
        } else if need >= reach {
            0
        } else {
            let half_width = fast_acos(need / reach) * sectors_per_radian;
            let offset = f.sector_offset(i as u32);
            let first = (axis_sector - half_width - offset).ceil() as i32;
            let last = (axis_sector + half_width - offset).floor() as i32;
            sector_run(first, last - first + 1)
        };
        mask[(i >> 1) as usize] |= bits << (MASK_SECTORS * (i as u32 & 1));
    }
    mask
}

/// The same set, by testing every direction against the cone (the reference for `cone_mask`).
pub fn cone_mask_direct(f: &MaskFrame, axis: Vec3, sin_alpha2: f32) -> Mask {
    let cos_alpha = (1.0 - sin_alpha2).max(0.0).sqrt();
    let mut mask = [0u32; 4];
    for ring in 0..MASK_RINGS {
        for sector in 0..MASK_SECTORS {
            if f.direction(ring, sector).dot(axis) >= cos_alpha {
                let bit = ring * MASK_SECTORS + sector;
                mask[(bit / 32) as usize] |= 1 << (bit % 32);
            }
        }
    }
    mask
}

/// The bits a sphere (centre, radius) blocks for a receiver at `p` (no split, no falloff).
pub fn sphere_mask(f: &MaskFrame, p: Vec3, sphere: Vec4) -> Mask {
    let to_centre = sphere.truncate() - p;
    let d2 = to_centre.length_squared();
    if d2 <= sphere.w * sphere.w * 1.0001 {
        return [0; 4];
    }
    cone_mask(f, to_centre / d2.sqrt(), sphere.w * sphere.w / d2)
}

/// The bits a surfel's planar patch blocks for a receiver at `p` (the GLSL
/// `surfel_patch_hits` at the finest level: no reach limit, and without the shader's margin of
/// 1e-4 of the receiver's depth off the plane, which needs the camera), tested per direction
/// over all of them: `surfel` is its centre, `m` its unit normal toward its front, `patch` its
/// shape.
/// A two-sided patch (an open sheet's) blocks from behind as from the front.
pub fn patch_mask(f: &MaskFrame, p: Vec3, surfel: Vec3, m: Vec3, patch: &SurfelPatch) -> Mask {
    let to_centre = surfel - p;
    let behind = -m.dot(to_centre) < 0.0;
    let m = if patch.is_two_sided() && behind { -m } else { m };
    let in_front = -m.dot(to_centre);
    let mut mask = [0u32; 4];
    if in_front <= 1e-3 * to_centre.length() {
        return mask;
    }
    let (u_axis, v_axis) = crate::scene::surfels::patch_axes(m);
    for ring in 0..MASK_RINGS {
        for sector in 0..MASK_SECTORS {
            let omega = f.direction(ring, sector);
            let toward = -omega.dot(m);
            if toward <= 0.0 {
                continue;
            }
            let q = omega * (in_front / toward) - to_centre;
            let uv = Vec2::new(q[u_axis], q[v_axis]);
            if patch.contains(uv) {
                let bit = ring * MASK_SECTORS + sector;
                mask[(bit / 32) as usize] |= 1 << (bit % 32);
            }
        }
    }
    mask
}

pub fn union(a: Mask, b: Mask) -> Mask {
    std::array::from_fn(|i| a[i] | b[i])
}

pub fn mask_occlusion(mask: Mask) -> f32 {
    mask.iter().map(|w| w.count_ones()).sum::<u32>() as f32 / MASK_DIRECTIONS as f32
}

/// Form factor from a receiver (normal toward the rectangle) to a parallel rectangle at
/// height `h` with one corner straight above it and sides `x`, `y` (for tests).
pub fn parallel_corner_form_factor(x: f32, y: f32, h: f32) -> f32 {
    let (x, y) = (x / h, y / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / std::f32::consts::TAU
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::occlusion::sphere_cap_occlusion;

    /// The patches of a ceiling of tiles over a receiver: their union is the big rectangle's
    /// cosine-weighted solid angle, on average over the jitter. Equal-area cones (one per tile)
    /// fall short of it (gaps between them), which is why the union uses patches.
    #[test]
    fn patch_tiles_block_the_rectangles_form_factor() {
        let (h, tile, tiles) = (0.5f32, 0.25f32, 8);
        let half = 0.5 * tile * tiles as f32;
        let centres: Vec<Vec3> = (0..tiles * tiles)
            .map(|i| {
                let (a, b) = ((i % tiles) as f32, (i / tiles) as f32);
                Vec3::new(-half + tile * (a + 0.5), h, -half + tile * (b + 0.5))
            })
            .collect();
        // Facing down: dominant axis y, (u, v) = (z, x).
        let rect = SurfelPatch::rectangle(Vec4::new(0.0, 0.0, 0.5 * tile, 0.5 * tile));
        let p = Vec3::new(0.3, 0.0, -0.2);
        let expected = [
            (half - p.x, half - p.z),
            (half + p.x, half - p.z),
            (half - p.x, half + p.z),
            (half + p.x, half + p.z),
        ]
        .iter()
        .map(|(x, y)| parallel_corner_form_factor(*x, *y, h))
        .sum::<f32>();
        let (mut patches, mut cones, n) = (0.0, 0.0, 4096);
        for k in 0..n {
            let (u, v) = mask_jitter(k % 64, k / 64);
            let f = MaskFrame::new(Vec3::Y, u, v);
            let mut union_patches = [0u32; 4];
            let mut union_cones = [0u32; 4];
            for c in &centres {
                union_patches = union(union_patches, patch_mask(&f, p, *c, -Vec3::Y, &rect));
                // The former proxy: the sphere of radius² A·cosφ/π.
                let to_centre = *c - p;
                let cos_phi = to_centre.y / to_centre.length();
                let r2 = tile * tile * cos_phi / std::f32::consts::PI;
                union_cones =
                    union(union_cones, cone_mask(&f, to_centre.normalize(), r2 / to_centre.length_squared()));
            }
            patches += mask_occlusion(union_patches);
            cones += mask_occlusion(union_cones);
        }
        let (patches, cones) = (patches / n as f32, cones / n as f32);
        println!("form factor {expected:.4}: patches {patches:.4}, cones {cones:.4}");
        assert!((patches - expected).abs() < 0.01 * expected, "patches {patches} vs {expected}");
        assert!(cones < 0.95 * expected, "cones {cones} vs {expected}");
    }

    /// Four tiles block exactly what the rectangle they tile blocks, direction for direction.
    #[test]
    fn tiles_block_what_their_union_blocks() {
        let p = Vec3::new(0.1, 0.0, 0.05);
        let big = patch_mask(
            &MaskFrame::new(Vec3::Y, 0.3, 0.7),
            p,
            Vec3::new(0.0, 0.4, 0.0),
            -Vec3::Y,
            &SurfelPatch::rectangle(Vec4::new(0.0, 0.0, 0.5, 0.5)),
        );
        for k in 0..64 {
            let (u, v) = mask_jitter(k, 3 * k + 1);
            let f = MaskFrame::new(Vec3::Y, u, v);
            let big = patch_mask(
                &f,
                p,
                Vec3::new(0.0, 0.4, 0.0),
                -Vec3::Y,
                &SurfelPatch::rectangle(Vec4::new(0.0, 0.0, 0.5, 0.5)),
            );
            let mut tiles = [0u32; 4];
            for (dz, dx) in [(-0.25, -0.25), (-0.25, 0.25), (0.25, -0.25), (0.25, 0.25)] {
                // (u, v) = (z, x): a rectangle offset from the surfel's centre works as well.
                let tile = patch_mask(
                    &f,
                    p,
                    Vec3::new(0.0, 0.4, 0.0),
                    -Vec3::Y,
                    &SurfelPatch::rectangle(Vec4::new(dz, dx, 0.25, 0.25)),
                );
                tiles = union(tiles, tile);
            }
            let differing: u32 = big.iter().zip(&tiles).map(|(a, b)| (a ^ b).count_ones()).sum();
            assert_eq!(differing, 0, "jitter {k}");
        }
        assert!(mask_occlusion(big) > 0.3);
    }

    fn random(state: &mut u64) -> f32 {
        *state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (*state >> 40) as f32 / (1u64 << 24) as f32
    }

    fn random_unit(state: &mut u64) -> Vec3 {
        loop {
            let v = Vec3::new(random(state), random(state), random(state)) * 2.0 - 1.0;
            if v.length_squared() > 0.01 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }

    #[test]
    fn directions_are_unit_and_in_the_hemisphere() {
        let f = MaskFrame::new(Vec3::new(0.3, -0.5, 0.8).normalize(), 0.37, 0.81);
        assert!(f.t.dot(f.b).abs() < 1e-6 && f.t.dot(f.n).abs() < 1e-6 && f.b.dot(f.n).abs() < 1e-6);
        for ring in 0..MASK_RINGS {
            for sector in 0..MASK_SECTORS {
                let d = f.direction(ring, sector);
                assert!((d.length() - 1.0).abs() < 1e-5);
                assert!(d.dot(f.n) > 0.0);
            }
        }
    }

    #[test]
    fn sector_runs_wrap_around_the_ring() {
        assert_eq!(sector_run(0, 3), 0b111);
        assert_eq!(sector_run(14, 3), 0b1100_0000_0000_0001);
        assert_eq!(sector_run(-1, 2), 0b1000_0000_0000_0001);
        assert_eq!(sector_run(5, 0), 0);
        assert_eq!(sector_run(5, 40), FULL_RING);
    }

    /// The per-ring intervals set exactly the bits a direct test of all 128 directions sets,
    /// except for directions within the polynomial acos's error of the cone's edge.
    #[test]
    fn ring_intervals_match_the_direct_test() {
        let mut state = 11u64;
        let mut mismatches = 0;
        for _ in 0..4000 {
            let n = random_unit(&mut state);
            let f = MaskFrame::new(n, random(&mut state), random(&mut state));
            let axis = random_unit(&mut state);
            let sin_alpha = 0.02 + 0.9 * random(&mut state);
            let sin_alpha2 = sin_alpha * sin_alpha;
            let fast = cone_mask(&f, axis, sin_alpha2);
            let direct = cone_mask_direct(&f, axis, sin_alpha2);
            let cos_alpha = (1.0 - sin_alpha2).sqrt();
            for bit in 0..MASK_DIRECTIONS {
                let differs = ((fast[(bit / 32) as usize] ^ direct[(bit / 32) as usize]) >> (bit % 32)) & 1;
                if differs != 0 {
                    let d = f.direction(bit / MASK_SECTORS, bit % MASK_SECTORS);
                    let margin = (d.dot(axis) - cos_alpha).abs();
                    assert!(margin < 2e-4, "bit {bit} differs {margin} inside the cone's edge");
                    mismatches += 1;
                }
            }
        }
        assert!(mismatches < 40, "{mismatches} edge mismatches");
    }

    /// Unbiased for small cones: averaged over many pixels, one sphere's mask occlusion is its
    /// analytic occlusion, cosθ (r/d)² above the horizon, within 2%, even for a cone far
    /// smaller than one direction's share of the hemisphere (1/128).
    #[test]
    fn one_small_sphere_is_counted_right_in_expectation() {
        for (cos_theta, sin_alpha) in [(1.0f32, 0.02f32), (0.8, 0.05), (0.5, 0.03), (0.3, 0.2), (0.9, 0.3)] {
            let n = Vec3::Z;
            let axis = Vec3::new((1.0 - cos_theta * cos_theta).sqrt(), 0.0, cos_theta);
            // Over the pixels of a 512² image, each with the shader's jitter.
            let side = 512u32;
            let mut sum = 0.0f64;
            for y in 0..side {
                for x in 0..side {
                    let (ring_jitter, sector_jitter) = mask_jitter(x, y);
                    let f = MaskFrame::new(n, ring_jitter, sector_jitter);
                    sum += mask_occlusion(cone_mask(&f, axis, sin_alpha * sin_alpha)) as f64;
                }
            }
            let mean = sum / (side * side) as f64;
            let expected = sphere_cap_occlusion(cos_theta, sin_alpha * sin_alpha) as f64;
            assert!(
                (mean - expected).abs() < 0.02 * expected,
                "cosθ {cos_theta} sinα {sin_alpha}: mean {mean:.6}, closed form {expected:.6}"
            );
        }
    }

    /// A straddling sphere: only the part above the horizon counts, as in the closed form.
    #[test]
    fn a_sphere_on_the_horizon_counts_its_upper_part() {
        let mut state = 9u64;
        let axis = Vec3::new(1.0, 0.0, 0.1).normalize();
        let sin_alpha2 = 0.25f32;
        let trials = 50_000;
        let mut sum = 0.0f64;
        for _ in 0..trials {
            let f = MaskFrame::new(Vec3::Z, random(&mut state), random(&mut state));
            sum += mask_occlusion(cone_mask(&f, axis, sin_alpha2)) as f64;
        }
        let expected = sphere_cap_occlusion(axis.z, sin_alpha2) as f64;
        assert!(
            ((sum / trials as f64) - expected).abs() < 0.02 * expected,
            "{} vs {expected}",
            sum / trials as f64
        );
    }

    /// Receiver on a plane under sphere A (r 1, centre 2 up) and sphere B (r 1.5, centre 6 up)
    /// inside A's cone: the union is A's cone alone, accessibility 1 − (1/2)² = 0.75, where
    /// adding gives 1 − 0.25 − 0.0625 and multiplying 0.75 · 0.9375.
    #[test]
    fn a_sphere_hidden_behind_another_adds_nothing() {
        let a = Vec4::new(0.0, 0.0, 2.0, 1.0);
        let b = Vec4::new(0.0, 0.0, 6.0, 1.5);
        let mut state = 3u64;
        for _ in 0..100 {
            let f = MaskFrame::new(Vec3::Z, random(&mut state), random(&mut state));
            let mask_a = sphere_mask(&f, Vec3::ZERO, a);
            let both = union(mask_a, sphere_mask(&f, Vec3::ZERO, b));
            assert_eq!(both, mask_a);
            // Rings 0 and 1 (u < 1/4) lie wholly inside a 30° cone: exactly 32 of 128 bits.
            assert_eq!(1.0 - mask_occlusion(both), 0.75);
        }
    }

    #[test]
    fn pixel_jitter_is_in_the_unit_square_and_varies() {
        let mut seen = std::collections::HashSet::new();
        for y in 0..8 {
            for x in 0..8 {
                let (u, v) = mask_jitter(x, y);
                assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
                seen.insert(((u * 64.0) as u32, (v * 64.0) as u32));
            }
        }
        assert!(seen.len() > 50, "{} distinct cells of 64", seen.len());
    }
}
