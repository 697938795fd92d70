//! Random numbers and hemisphere directions for the reference's Monte-Carlo AO estimate.
//!
//! Every pixel seeds its own generator from `(seed, pixel index)`, so an image does not depend
//! on how rayon schedules rows onto threads. Directions are cosine-weighted (Malley's method:
//! a uniform point on the unit disc lifted onto the hemisphere), so the estimator of paper
//! eq. 1, `A = (1/π)∫ V(ω) max(n·ω, 0) dω`, is simply the fraction of unoccluded rays.

use glam::Vec3;

/// SplitMix64 (Steele, Lea & Flood 2014): tiny, fast, and good enough for jittering strata.
#[derive(Clone, Debug)]
pub struct Rng(u64);

const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator of one pixel. Mixing the pixel index before combining it with the seed
    /// keeps neighbouring pixels' streams unrelated.
    pub fn for_pixel(seed: u64, pixel: u64) -> Self {
        Rng(mix64(seed ^ mix64(pixel.wrapping_add(GOLDEN_GAMMA))))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN_GAMMA);
        mix64(self.0)
    }

    /// Uniform in [0, 1): the top 24 bits, so every value is exactly representable.
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u32 << 24) as f32)
    }
}

/// Jittered stratification of `count` points on the unit square: the largest `k × k` grid with
/// `k² ≤ count` gets one jittered point per cell, the remaining `count − k²` points are plain
/// uniform. Every point is uniformly distributed on its own, so the estimate stays unbiased; the
/// grid only lowers its variance.
#[derive(Clone, Copy, Debug)]
pub struct Strata {
    side: u32,
}

impl Strata {
    pub fn new(count: u32) -> Self {
        let mut side = (count as f64).sqrt() as u32;
        // Guard the float square root at perfect squares.
        while (side + 1) * (side + 1) <= count {
            side += 1;
        }
        while side * side > count {
            side -= 1;
        }
        Strata { side }
    }

    /// Point `i` of the pattern, jittered with `rng`.
    pub fn point(&self, i: u32, rng: &mut Rng) -> (f32, f32) {
        let (jx, jy) = (rng.next_f32(), rng.next_f32());
        if i < self.side * self.side {
            let inv = 1.0 / self.side as f32;
            let (cx, cy) = ((i % self.side) as f32, (i / self.side) as f32);
            ((cx + jx) * inv, (cy + jy) * inv)
        } else {
            (jx, jy)
        }
    }
}

/// Shirley–Chiu concentric map from the unit square to the unit disc: area-preserving and
/// low-distortion, so strata on the square stay compact on the disc.
pub fn concentric_disc(u: f32, v: f32) -> (f32, f32) {
    let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let (radius, angle) = if a.abs() > b.abs() {
        (a, std::f32::consts::FRAC_PI_4 * (b / a))
    } else {
        (b, std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (a / b))
    };
    (radius * angle.cos(), radius * angle.sin())
}

/// Cosine-weighted direction around +z (Malley's method): density `cos θ / π`.
pub fn cosine_hemisphere(u: f32, v: f32) -> Vec3 {
    let (x, y) = concentric_disc(u, v);
    Vec3::new(x, y, (1.0 - x * x - y * y).max(0.0).sqrt())
}

/// Two unit tangents completing the unit normal `n` to a right-handed frame, without a branch
/// on a "not parallel" helper axis (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
pub fn tangent_frame(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vec3::new(b, sign + n.y * n.y * a, -n.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_deterministic_uniform_and_per_pixel() {
        let mut a = Rng::for_pixel(7, 12);
        let mut b = Rng::for_pixel(7, 12);
        let mut c = Rng::for_pixel(7, 13);
        let xs: Vec<f32> = (0..10_000).map(|_| a.next_f32()).collect();
        assert!(xs.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert_eq!(xs[..5], (0..5).map(|_| b.next_f32()).collect::<Vec<_>>()[..]);
        assert_ne!(xs[0], c.next_f32());
        let mean = xs.iter().map(|&x| x as f64).sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }

    #[test]
    fn strata_cover_each_cell_once() {
        for count in [1, 2, 3, 4, 15, 16, 17, 64, 100] {
            let strata = Strata::new(count);
            assert!(strata.side * strata.side <= count && (strata.side + 1).pow(2) > count);
            let mut rng = Rng::for_pixel(1, 2);
            let side = strata.side;
            let mut seen = vec![0; (side * side) as usize];
            for i in 0..side * side {
                let (u, v) = strata.point(i, &mut rng);
                let cell = ((v * side as f32) as u32).min(side - 1) * side
                    + ((u * side as f32) as u32).min(side - 1);
                seen[cell as usize] += 1;
            }
            assert!(seen.iter().all(|&s| s == 1), "count {count}: {seen:?}");
        }
    }

    #[test]
    fn cosine_directions_have_the_right_moments() {
        // Under the density cos θ / π: E[cos θ] = 2/3, E[cos² θ] = 1/2, tangential means 0.
        let strata = Strata::new(4096);
        let mut rng = Rng::for_pixel(3, 4);
        let (mut z, mut z2, mut x) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..4096 {
            let (u, v) = strata.point(i, &mut rng);
            let d = cosine_hemisphere(u, v);
            assert!((d.length() - 1.0).abs() < 1e-5 && d.z >= 0.0);
            z += d.z as f64;
            z2 += (d.z * d.z) as f64;
            x += d.x as f64;
        }
        assert!((z / 4096.0 - 2.0 / 3.0).abs() < 2e-3, "{}", z / 4096.0);
        assert!((z2 / 4096.0 - 0.5).abs() < 2e-3);
        assert!((x / 4096.0).abs() < 2e-3);
    }

    #[test]
    fn tangent_frame_is_orthonormal_for_any_normal() {
        for n in [
            Vec3::Z,
            Vec3::NEG_Z,
            Vec3::X,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
            Vec3::new(0.0, 1e-7, -1.0),
        ] {
            let n = n.normalize();
            let (t, b) = tangent_frame(n);
            assert!((t.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
            assert!(t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5);
            assert!((t.cross(b) - n).length() < 1e-5);
        }
    }
}
