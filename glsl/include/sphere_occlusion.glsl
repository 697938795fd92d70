// Analytic occlusion of a sphere, shared by the image-space and distant-occluder passes.
// Mirrors `sphere_occlusion` in src/occlusion.rs line by line (tested there against numerical
// integration of paper eq. 1).
//
// Receiver point p with unit normal n; sphere centre c, radius r. With h = |c-p|/r and
// cosθ = n·(c-p)/|c-p|, the cosine-weighted fraction of the hemisphere the sphere covers is
//   cosθ / h²                      when the sphere is wholly above the horizon (cosθ ≥ 1/h),
//   0                              when it is wholly below (cosθ ≤ -1/h),
//   the clipped-cap form factor    when it straddles the horizon (below), which joins both
//                                  ends continuously;
//   1                              when p is inside the sphere.
// The straddling case is the exact form factor of a sphere cut by the tangent plane
// (Snyder 1996, "Area light sources for real-time graphics").
#ifndef VKAO_SPHERE_OCCLUSION_GLSL
#define VKAO_SPHERE_OCCLUSION_GLSL

const float VKAO_PI = 3.14159265358979;

float sphere_occlusion(vec3 p, vec3 n, vec3 c, float r) {
    vec3 to_centre = c - p;
    float d2 = dot(to_centre, to_centre);
    float r2 = r * r;
    if (d2 <= r2) return 1.0;
    float h2 = d2 / r2;
    float cos_theta = dot(n, to_centre) * inversesqrt(d2);
    float k2 = 1.0 - h2 * cos_theta * cos_theta;
    if (k2 <= 0.0) {
        // Not straddling: wholly above (cosθ > 0) or wholly below the horizon.
        return max(cos_theta, 0.0) / h2;
    }
    float sin_theta2 = max(1.0 - cos_theta * cos_theta, 1e-12);
    float h2m1 = h2 - 1.0;
    float clipped = cos_theta * acos(clamp(-cos_theta * sqrt(h2m1 / sin_theta2), -1.0, 1.0))
                  - sqrt(k2 * h2m1);
    return clamp((clipped / h2 + atan(sqrt(k2 / h2m1))) / VKAO_PI, 0.0, 1.0);
}

#endif
