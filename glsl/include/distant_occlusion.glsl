// What one distant occluder contributes at a receiver, shared by the scatter and gather versions
// of the distant pass (paper §5), so that they agree per pixel.
#ifndef VKAO_DISTANT_OCCLUSION_GLSL
#define VKAO_DISTANT_OCCLUSION_GLSL
#include "sphere_occlusion.glsl"
#include "vkao_interface.glsl"

// Receiver p (unit normal n) and sphere (c, r) in the same space; d_far = r/sqrt(ε) is the
// radius of the sphere of influence.
//   - beyond d_far the sphere occludes less than ε and is ignored (that is what bounds the
//     billboards);
//   - a sphere whose surface is within `near` of the receiver is left to the image-space pass
//     (the near-field split of the combined method; near = 0 keeps every sphere);
//   - a receiver inside or on a sphere lies on the surface the sphere stands for (an atom's own
//     surface, or the skin of a clustered solid): the sphere is not an occluder of it.
//   - `band` > 0 turns the near split into a hand-over: the sphere's weight rises smoothly from
//     0 where its surface is `near − band` away to 1 at `near` (band 0: the hard split);
//   - `falloff` (paper §8) scales the occlusion by 1 − d²/d_far², so it reaches zero at d_far
//     continuously; on the sphere's axis that is exactly subtracting ε, what the cut drops.
// The weight (0..1) a sphere's occlusion gets at a receiver: 0 where it is not a distant
// occluder of it (beyond d_far, inside it, or the local pass's); `d2` returns |c − p|².
float distant_weight(vec3 p, vec3 c, float r, float d_far, float near, float band, uint falloff, out float d2) {
    vec3 to_centre = c - p;
    d2 = dot(to_centre, to_centre);
    float d_far2 = d_far * d_far;
    if (d2 >= d_far2 || d2 <= r * r * 1.0001) return 0.0;
    float weight = 1.0;
    if (near > 0.0) {
        float surface = sqrt(d2) - r;
        weight = band > 0.0 ? smoothstep(near - band, near, surface) : float(surface > near);
        if (weight <= 0.0) return 0.0;
    }
    if (falloff != 0u) weight *= 1.0 - d2 / d_far2;
    return weight;
}

// An occluder's radius² as seen from p, given the direction to its centre (`to_centre`,
// 1/|to_centre| = `inv_d`): a sphere's own; a surfel's (unit normal m ≠ 0, head-on radius r)
// is r²·cosφ, φ between m and the direction from the surfel to p: the stand-in sphere's
// cross-section is the patch's area as seen from p (scene/surfels.rs), 0 behind the patch or
// in its plane.
float occluder_radius2(vec3 to_centre, float inv_d, float r, vec3 m) {
    float r2 = r * r;
    return dot(m, m) > 0.0 ? r2 * max(-dot(m, to_centre) * inv_d, 0.0) : r2;
}

float distant_occlusion(vec3 p, vec3 n, vec4 sphere, vec3 m, float d_far, float near, float band, uint falloff) {
    float d2;
    float weight = distant_weight(p, sphere.xyz, sphere.w, d_far, near, band, falloff, d2);
    if (weight <= 0.0) return 0.0;
    float inv_d = inversesqrt(d2);
    vec3 to_centre = sphere.xyz - p;
    float r2 = occluder_radius2(to_centre, inv_d, sphere.w, m);
    return weight * sphere_cap_occlusion(dot(n, to_centre) * inv_d, r2 * inv_d * inv_d);
}

// What the accumulator adds for one sphere's occlusion o. Additive (the paper): o, so the
// sum over spheres is the occlusion. Multiplicative: −log(1 − o), so the sum is an optical
// depth and accessibility is exp(−sum) = Π(1 − o): overlapping occluders are treated as
// independent instead of being counted in full each time (paper §5.2's over-occlusion).
float distant_accumuland(float occlusion, uint accumulate) {
    return accumulate == VKAO_DISTANT_ACCUMULATE_OCCLUSION ? occlusion : -log(max(1.0 - occlusion, 1e-6));
}

#endif
