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
float distant_occlusion(vec3 p, vec3 n, vec3 c, float r, float d_far, float near) {
    vec3 to_centre = c - p;
    float d2 = dot(to_centre, to_centre);
    float r2 = r * r;
    float reach = r + near;
    if (d2 >= d_far * d_far || d2 <= max(r2 * 1.0001, reach * reach)) return 0.0;
    float inv_d = inversesqrt(d2);
    return sphere_cap_occlusion(dot(n, to_centre) * inv_d, r2 * inv_d * inv_d);
}

// What the accumulator adds for one sphere's occlusion o. Additive (the paper): o, so the
// sum over spheres is the occlusion. Multiplicative: −log(1 − o), so the sum is an optical
// depth and accessibility is exp(−sum) = Π(1 − o): overlapping occluders are treated as
// independent instead of being counted in full each time (paper §5.2's over-occlusion).
float distant_accumuland(float occlusion, uint accumulate) {
    return accumulate == VKAO_DISTANT_ACCUMULATE_OCCLUSION ? occlusion : -log(max(1.0 - occlusion, 1e-6));
}

#endif
