// The distant pass's union of occluders (`--distant-accumulation bitmask`), shared by its
// scatter and gather versions so that both set the same bits: both work in world space from
// the same receiver reconstruction, so scatter ∪ = gather ∪ bit for bit.
#ifndef VKAO_DISTANT_MASK_GLSL
#define VKAO_DISTANT_MASK_GLSL
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "direction_mask.glsl"
#include "distant_occlusion.glsl"

// World-space receiver of a front-layer texel (depth > 0), and its direction frame.
vec3 distant_mask_receiver(ivec2 pixel, uvec2 texel) {
    return (frame.inv_view * vec4(frame_pixel_ray(pixel) * nd_depth(texel), 1.0)).xyz;
}

// The jitter follows the fragment (a block at reduced resolution), not the receiver pixel:
// the lattice stays well spread over the fragments actually evaluated, rather than sampled
// at every s-th pixel (which left block-sized blotches after the upsample).
MaskFrame distant_mask_frame(ivec2 pixel, uvec2 texel) {
    return mask_frame(normalize(mat3(frame.inv_view) * nd_normal(texel)), ivec2(gl_FragCoord.xy));
}

// The bits one sphere (or surfel, unit normal m ≠ 0) blocks. The split's and the falloff's weight w shrinks the cone to
// sin²α' = w sin²α: above the horizon the cone's cosine-weighted solid angle is cosθ sin²α,
// so its expected occlusion is scaled by w exactly, as in the additive accumulation.
uvec4 distant_sphere_mask(vec3 p, MaskFrame f, vec4 sphere, vec4 m, float d_far, float near, float band,
                          uint falloff) {
    vec3 to_centre;
    float inv_d;
    float weight;
    float r2;
    if (!distant_occluder(p, sphere, m, d_far, near, band, falloff, to_centre, inv_d, weight, r2)) return uvec4(0u);
    return cone_mask(f, to_centre * inv_d, weight * r2 * inv_d * inv_d);
}

#endif
