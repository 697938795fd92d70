// Analytic occlusion of a sphere, shared by the image-space and distant-occluder passes.
// Mirrors src/occlusion.rs line by line (tested there against numerical integration of paper
// eq. 1).
//
// Receiver point p with unit normal n; sphere centre c, radius r, seen at angular radius α
// (sin²α = r²/|c-p|²) and at angle θ from the normal. The cosine-weighted fraction of the
// hemisphere the sphere covers is
//   cosθ · sin²α                   when the sphere is wholly above the horizon (cosθ ≥ sinα),
//   0                              when it is wholly below (cosθ ≤ -sinα),
//   the clipped-cap form factor    when it straddles the horizon (below),
//   1                              when p is inside the sphere.
// Straddling: the exact form factor of a sphere cut by the tangent plane (Snyder 1996, "Area
// light sources for real-time graphics") costs an acos and an atan. Small spheres (α < 20°)
// use instead the exact small-sphere limit, sin³α·f(t) with t = cosθ/sinα, where
// f(t) = (t·(acos(-t) + t·sqrt(1-t²)) + (2/3)(1-t²)^{3/2}) / π is replaced by a quartic in
// u = (t+1)/2 that keeps f and f' exact at both ends. Largest deviation from the exact form
// factor: 3.5e-4 (at α = 20°; smaller for smaller spheres), the same order as the tessellation
// error of the scenes it is used on. Larger spheres use the exact expression with polynomial
// acos and atan (Abramowitz & Stegun 4.4.45 and 4.4.49, errors ≤ 6.7e-5 and 1e-5 rad): the
// built-in ones cost as much as the rest of the pass on a software rasteriser.
#ifndef VKAO_SPHERE_OCCLUSION_GLSL
#define VKAO_SPHERE_OCCLUSION_GLSL

#include "fast_math.glsl"

// sin²(20°): below it, straddling spheres use the small-sphere quartic.
const float SMALL_SPHERE_SIN2 = 0.116977778;

// Occlusion of a sphere seen from outside it, from cosθ and sin²α.
float sphere_cap_occlusion(float cos_theta, float sin_alpha2) {
    float cos2 = cos_theta * cos_theta;
    if (cos2 >= sin_alpha2) {
        // Not straddling: wholly above (cosθ > 0) or wholly below the horizon.
        return max(cos_theta, 0.0) * sin_alpha2;
    }
    if (sin_alpha2 < SMALL_SPHERE_SIN2) {
        float sin_alpha = sqrt(sin_alpha2);
        float u = 0.5 * (cos_theta / sin_alpha + 1.0);
        float f = u * u * (0.38330078 + u * (1.23339844 - 0.61669922 * u));
        return sin_alpha2 * sin_alpha * f;
    }
    float h2 = 1.0 / sin_alpha2;
    float k2 = 1.0 - h2 * cos2;
    float sin_theta2 = max(1.0 - cos2, 1e-12);
    float h2m1 = h2 - 1.0;
    float clipped = cos_theta * fast_acos(clamp(-cos_theta * sqrt(h2m1 / sin_theta2), -1.0, 1.0))
                  - sqrt(k2 * h2m1);
    return clamp((clipped / h2 + fast_atan_nonnegative(sqrt(k2 / h2m1))) / VKAO_PI, 0.0, 1.0);
}

float sphere_occlusion(vec3 p, vec3 n, vec3 c, float r) {
    vec3 to_centre = c - p;
    float d2 = dot(to_centre, to_centre);
    float r2 = r * r;
    if (d2 <= r2) return 1.0;
    float inv_d = inversesqrt(d2);
    return sphere_cap_occlusion(dot(n, to_centre) * inv_d, r2 * inv_d * inv_d);
}

#endif
