//! Analytic sphere occlusion (DESIGN §1), the CPU twin of `glsl/include/sphere_occlusion.glsl`.
//!
//! AO convention (paper eq. 1): A(p, n) = (1/π) ∫ V(ω) max(n·ω, 0) dω is the *accessibility*;
//! the occlusion a sphere causes is the cosine-weighted fraction of the hemisphere it hides.
//! Both GPU passes evaluate the GLSL version; this one exists so that tests can check the maths
//! against numerical integration and against the GPU output.

use glam::Vec3;

/// sin²(20°): below it, straddling spheres use the small-sphere quartic (see the GLSL).
pub const SMALL_SPHERE_SIN2: f32 = 0.116_977_78;

/// Abramowitz & Stegun 4.4.45, |error| ≤ 6.7e-5 rad (as in the GLSL).
pub fn fast_acos(x: f32) -> f32 {
    let ax = x.abs();
    let r = (1.0 - ax).sqrt() * (1.570_728_8 + ax * (-0.212_114_4 + ax * (0.074_261 - 0.018_729_3 * ax)));
    if x >= 0.0 {
        r
    } else {
        std::f32::consts::PI - r
    }
}

/// Abramowitz & Stegun 4.4.49: atan(t) for t in [0, 1].
fn fast_atan_unit(t: f32) -> f32 {
    let t2 = t * t;
    t * (0.999_866 + t2 * (-0.330_299_5 + t2 * (0.180_141 + t2 * (-0.085_133 + t2 * 0.020_835_1))))
}

/// Abramowitz & Stegun 4.4.49 on [0, 1], reflected above 1; |error| ≤ 1e-5 rad.
pub fn fast_atan_nonnegative(x: f32) -> f32 {
    let a = fast_atan_unit(if x > 1.0 { 1.0 / x } else { x });
    if x > 1.0 {
        std::f32::consts::FRAC_PI_2 - a
    } else {
        a
    }
}

/// atan2(y, x) from the same polynomial, reflected into every octant (0 at the origin), as the
/// GTAO pass computes its taps' angles and the direction mask its cones' axes; |error| ≤ 1e-5
/// rad.
pub fn fast_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let mut a = fast_atan_unit(ax.min(ay) / ax.max(ay).max(1e-30));
    if ay > ax {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// Two [`fast_atan2`] at once with one division, as the GTAO pass computes a tap's two angles:
/// both ratios min/max come from 1/(max₀·max₁), the maxima clamped at 1e-18 so that the
/// product stays a normal float. Equal to `fast_atan2` within rounding.
pub fn fast_atan2_pair(y: [f32; 2], x: [f32; 2]) -> [f32; 2] {
    use std::f32::consts::{FRAC_PI_2, PI};
    let (ax, ay) = ([x[0].abs(), x[1].abs()], [y[0].abs(), y[1].abs()]);
    let smaller = [ax[0].min(ay[0]), ax[1].min(ay[1])];
    let larger = [ax[0].max(ay[0]).max(1e-18), ax[1].max(ay[1]).max(1e-18)];
    let inv_product = 1.0 / (larger[0] * larger[1]);
    let ratios =
        [(smaller[0] * larger[1] * inv_product).min(1.0), (smaller[1] * larger[0] * inv_product).min(1.0)];
    std::array::from_fn(|k| {
        let mut a = fast_atan_unit(ratios[k]);
        if ay[k] > ax[k] {
            a = FRAC_PI_2 - a;
        }
        if x[k] < 0.0 {
            a = PI - a;
        }
        if y[k] < 0.0 {
            -a
        } else {
            a
        }
    })
}

/// Occlusion of a sphere seen from outside it, from cosθ (centre direction vs normal) and
/// sin²α = r²/d². Same branches and constants as the GLSL function, in f32.
pub fn sphere_cap_occlusion(cos_theta: f32, sin_alpha2: f32) -> f32 {
    let cos2 = cos_theta * cos_theta;
    if cos2 >= sin_alpha2 {
        return cos_theta.max(0.0) * sin_alpha2;
    }
    if sin_alpha2 < SMALL_SPHERE_SIN2 {
        let sin_alpha = sin_alpha2.sqrt();
        let u = 0.5 * (cos_theta / sin_alpha + 1.0);
        let f = u * u * (0.383_300_78 + u * (1.233_398_4 - 0.616_699_2 * u));
        return sin_alpha2 * sin_alpha * f;
    }
    let h2 = 1.0 / sin_alpha2;
    let k2 = 1.0 - h2 * cos2;
    let sin_theta2 = (1.0 - cos2).max(1e-12);
    let h2m1 = h2 - 1.0;
    let clipped = cos_theta * fast_acos((-cos_theta * (h2m1 / sin_theta2).sqrt()).clamp(-1.0, 1.0))
        - (k2 * h2m1).sqrt();
    ((clipped / h2 + fast_atan_nonnegative((k2 / h2m1).sqrt())) / std::f32::consts::PI).clamp(0.0, 1.0)
}

/// Occlusion of the sphere (`c`, `r`) at receiver `p` with unit normal `n`, in [0, 1].
pub fn sphere_occlusion(p: Vec3, n: Vec3, c: Vec3, r: f32) -> f32 {
    let to_centre = c - p;
    let d2 = to_centre.dot(to_centre);
    let r2 = r * r;
    if d2 <= r2 {
        return 1.0;
    }
    let inv_d = 1.0 / d2.sqrt();
    sphere_cap_occlusion(n.dot(to_centre) * inv_d, r2 * inv_d * inv_d)
}

/// d_far of a sphere of radius `r`: where a sphere straight above the receiver occludes exactly
/// `epsilon` (cosθ (r/d)² = ε ⇒ d = r/√ε). Beyond it the sphere is ignored (paper §5).
pub fn influence_radius(r: f32, epsilon: f32) -> f32 {
    r / epsilon.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (1/π)∫ V cos over the hemisphere by a fine midpoint rule in (cos²θ, φ), which is
    /// cosine-weighted: equal cells carry equal weight. V = ray hits the sphere.
    fn integrated(p: Vec3, n: Vec3, c: Vec3, r: f32) -> f64 {
        let (tangent, bitangent) = n.any_orthonormal_pair();
        let cells = 1000;
        let mut hit = 0u64;
        for i in 0..cells {
            let u = (i as f64 + 0.5) / cells as f64;
            let sin_t = u.sqrt();
            let cos_t = (1.0 - u).sqrt();
            for j in 0..cells {
                let phi = (j as f64 + 0.5) / cells as f64 * std::f64::consts::TAU;
                let dir = (tangent.as_dvec3() * (sin_t * phi.cos())
                    + bitangent.as_dvec3() * (sin_t * phi.sin())
                    + n.as_dvec3() * cos_t)
                    .normalize();
                let oc = (p - c).as_dvec3();
                let b = oc.dot(dir);
                let disc = b * b - (oc.length_squared() - (r as f64).powi(2));
                if disc >= 0.0 && -b + disc.sqrt() > 0.0 {
                    hit += 1;
                }
            }
        }
        hit as f64 / (cells * cells) as f64
    }

    #[test]
    fn matches_numerical_integration_above_across_and_below_the_horizon() {
        let p = Vec3::ZERO;
        let n = Vec3::Y;
        let r = 0.5;
        let mut worst: f64 = 0.0;
        // Elevation of the centre from +60° down to -40°: wholly above, straddling, wholly below;
        // the distances give angular radii from 3.8° (small-sphere quartic) to 39° (exact).
        for elevation_deg in [60.0f32, 35.0, 20.0, 10.0, 4.0, 1.0, 0.0, -2.0, -5.0, -15.0, -25.0, -40.0] {
            for distance in [0.8f32, 1.5, 3.0, 7.5] {
                let e = elevation_deg.to_radians();
                let c = Vec3::new(e.cos(), e.sin(), 0.0) * distance;
                let analytic = sphere_occlusion(p, n, c, r) as f64;
                let numeric = integrated(p, n, c, r);
                worst = worst.max((analytic - numeric).abs());
                // 3.5e-4 is the quartic's largest deviation from the exact form factor (at
                // α = 20°); the integration grid adds a few 1e-5.
                assert!(
                    (analytic - numeric).abs() < 4e-4,
                    "elevation {elevation_deg}°, d {distance}: analytic {analytic}, numeric {numeric}"
                );
            }
        }
        println!("worst |analytic - numeric| = {worst:.2e}");
    }

    /// The exact clipped-cap form factor (the branch used for large spheres), in f64.
    fn exact_cap(cos_theta: f64, sin_alpha2: f64) -> f64 {
        let h2 = 1.0 / sin_alpha2;
        let k2 = 1.0 - h2 * cos_theta * cos_theta;
        if k2 <= 0.0 {
            return cos_theta.max(0.0) / h2;
        }
        let h2m1 = h2 - 1.0;
        let st2 = (1.0 - cos_theta * cos_theta).max(1e-300);
        let clipped =
            cos_theta * (-cos_theta * (h2m1 / st2).sqrt()).clamp(-1.0, 1.0).acos() - (k2 * h2m1).sqrt();
        (clipped / h2 + (k2 / h2m1).sqrt().atan()) / std::f64::consts::PI
    }

    #[test]
    fn polynomial_acos_and_atan_are_within_their_stated_errors() {
        for i in 0..=2000 {
            let x = -1.0 + i as f32 / 1000.0;
            assert!((fast_acos(x) - x.acos()).abs() < 7e-5, "acos({x})");
            let y = i as f32 / 100.0;
            assert!((fast_atan_nonnegative(y) - y.atan()).abs() < 1.2e-5, "atan({y})");
        }
        // Every octant of the circle, at radii from tiny to large.
        for i in 0..3600 {
            let angle = (i as f32 / 3600.0 - 0.5) * std::f32::consts::TAU;
            for radius in [1e-6f32, 1.0, 1e4] {
                let (y, x) = (radius * angle.sin(), radius * angle.cos());
                assert!((fast_atan2(y, x) - y.atan2(x)).abs() < 1.2e-5, "atan2({y}, {x})");
            }
        }
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn paired_atan2_is_two_single_ones() {
        // Pairs of points at very different radii (the shared division multiplies them) in
        // every octant, the origin included.
        let radii = [0.0f32, 1e-7, 1e-3, 1.0, 37.0, 1e4];
        for i in 0..720 {
            let angles = [(i as f32 / 720.0 - 0.5) * std::f32::consts::TAU, (i as f32 * 0.37).sin() * 3.1];
            for (r0, r1) in radii.iter().flat_map(|&a| radii.iter().map(move |&b| (a, b))) {
                let y = [r0 * angles[0].sin(), r1 * angles[1].sin()];
                let x = [r0 * angles[0].cos(), r1 * angles[1].cos()];
                let pair = fast_atan2_pair(y, x);
                for k in 0..2 {
                    let single = fast_atan2(y[k], x[k]);
                    assert!(
                        (pair[k] - single).abs() < 2e-6,
                        "atan2({}, {}): {} against {single}",
                        y[k],
                        x[k],
                        pair[k]
                    );
                }
            }
        }
    }

    #[test]
    fn approximations_stay_within_their_stated_bound() {
        let mut worst: f64 = 0.0;
        // Up to α = 80°: closer to touching, f32 rounding of 1/sin²α - 1 dominates (9e-4 at 89°).
        for alpha_tenths in (1..800).step_by(3) {
            let sin_alpha = (alpha_tenths as f64 * 0.1).to_radians().sin();
            for i in 0..=400 {
                let cos_theta = sin_alpha * (-1.0 + 2.0 * i as f64 / 400.0);
                let approx = sphere_cap_occlusion(cos_theta as f32, (sin_alpha * sin_alpha) as f32) as f64;
                worst = worst.max((approx - exact_cap(cos_theta, sin_alpha * sin_alpha)).abs());
            }
        }
        println!("worst deviation from the exact form factor (quartic, fast acos/atan): {worst:.2e}");
        assert!(worst < 3.6e-4, "{worst}");
    }

    #[test]
    fn closed_forms_at_the_ends() {
        // Straight above: (r/d)².
        let occ = sphere_occlusion(Vec3::ZERO, Vec3::Y, Vec3::new(0.0, 4.0, 0.0), 1.0);
        assert!((occ - 1.0 / 16.0).abs() < 1e-7);
        // Tangent to the horizon plane from below: exactly zero (no self-occlusion of flat
        // surfaces by pushed-back samples depends on this).
        let (d, r) = (3.0f32, 0.6f32);
        let below = -(r / d).asin();
        let tangent_centre = Vec3::new(below.cos(), below.sin(), 0.0) * d;
        assert!(sphere_occlusion(Vec3::ZERO, Vec3::Y, tangent_centre, r * 0.999) == 0.0);
        assert!(sphere_occlusion(Vec3::ZERO, Vec3::Y, tangent_centre, r * 1.01) > 0.0);
        // Inside: fully occluded.
        assert_eq!(sphere_occlusion(Vec3::ZERO, Vec3::Y, Vec3::new(0.1, 0.0, 0.0), 1.0), 1.0);
        assert!((influence_radius(1.0, 1.0 / 256.0) - 16.0).abs() < 1e-5);
    }
}
