//! The image-space pass's sampling pattern (paper §4.2): an M×1 texture of 2D offsets in the unit
//! disc, read by the shader instead of computing sample positions in shader arithmetic.
//!
//! Each pixel uses the first m of the M offsets (m follows from its depth), so every prefix must
//! cover the disc evenly. The offsets are the Halton (2, 3) sequence, which is stratified at
//! every prefix length, jittered by a seeded random toroidal shift (Cranley–Patterson rotation),
//! and mapped to polar coordinates with the radius *uniform* (not area-uniform): sample density
//! falls as 1/r, so nearby surface, whose occlusion falls off as 1/d², is sampled densely (the
//! contact region of a crease needs it). The shader weights each sample by the area it stands
//! for, 2·|offset| of an area-uniform sample's share, which averages to 1 over the disc.
//! The seed makes the pattern reproducible; different seeds give independent jitters.

pub use crate::shader_interface::PATTERN_SIZE;

fn radical_inverse(mut index: u32, base: u32) -> f32 {
    let (mut result, mut scale) = (0.0f64, 1.0f64 / base as f64);
    while index > 0 {
        result += (index % base) as f64 * scale;
        index /= base;
        scale /= base as f64;
    }
    result as f32
}

/// SplitMix64: a tiny, well-mixed generator so the seed → jitter mapping is stable forever.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn unit_float(state: &mut u64) -> f32 {
    (splitmix64(state) >> 40) as f32 / (1u64 << 24) as f32
}

/// Polar map from the unit square to the unit disc with the radius uniform in [0, 1).
fn radial_disc(u: f32, v: f32) -> [f32; 2] {
    let phi = v * std::f32::consts::TAU;
    [u * phi.cos(), u * phi.sin()]
}

/// The `PATTERN_SIZE` offsets for `seed`, as (x, y) pairs in the unit disc.
pub fn sampling_pattern(seed: u64) -> Vec<[f32; 2]> {
    let mut state = seed;
    let shift = (unit_float(&mut state), unit_float(&mut state));
    (1..=PATTERN_SIZE)
        .map(|i| {
            let u = (radical_inverse(i, 2) + shift.0).fract();
            let v = (radical_inverse(i, 3) + shift.1).fract();
            radial_disc(u, v)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_lie_in_the_unit_disc_and_are_reproducible() {
        let a = sampling_pattern(7);
        assert_eq!(a.len(), PATTERN_SIZE as usize);
        assert!(a.iter().all(|[x, y]| x * x + y * y <= 1.0 + 1e-6));
        assert_eq!(a, sampling_pattern(7));
        assert_ne!(a, sampling_pattern(8));
    }

    #[test]
    fn every_prefix_covers_the_disc_evenly() {
        // Each quadrant of the disc holds a quarter of any prefix, within a small tolerance, and
        // the inner half of the radius (r < 1/2) holds half of it; the area weights 2r
        // average to 1.
        let pattern = sampling_pattern(3);
        for m in [8usize, 16, 36, 64, 256] {
            let prefix = &pattern[..m];
            for quadrant in 0..4 {
                let count = prefix
                    .iter()
                    .filter(|[x, y]| ((*x >= 0.0) as usize) + 2 * ((*y >= 0.0) as usize) == quadrant)
                    .count();
                let share = count as f32 / m as f32;
                assert!(
                    (share - 0.25).abs() <= 0.25 / (m as f32).sqrt() + 0.05,
                    "m {m} quadrant {quadrant}: {share}"
                );
            }
            let inner = prefix.iter().filter(|[x, y]| x * x + y * y < 0.25).count() as f32 / m as f32;
            assert!((inner - 0.5).abs() <= 0.5 / (m as f32).sqrt() + 0.05, "m {m}: inner share {inner}");
            let weight = prefix.iter().map(|[x, y]| 2.0 * (x * x + y * y).sqrt()).sum::<f32>() / m as f32;
            assert!((weight - 1.0).abs() <= 1.0 / (m as f32).sqrt() + 0.05, "m {m}: mean weight {weight}");
        }
    }
}
