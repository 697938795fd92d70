#version 460
// The distant term from reduced resolution back to full (`--distant-resolution half|quarter`):
// a joint bilateral upsample. Each full-resolution pixel blends the 4×4 nearest block values,
// each evaluated at its block's centre pixel (see reduced_resolution.glsl), with
//   - a tent over the distance to the block centre (two blocks wide on each side: the
//     distant term varies slowly, and the bitmask's per-receiver noise is smoothed too);
//   - the denoise pass's plane weight 1/(1 + x²), x the block receiver's distance off this
//     pixel's tangent plane over a fraction of its depth, and normal weight max(n·n_b, 0)^8,
//     so values do not leak across silhouettes and creases.
// Where every block receiver lies on another surface (a thin object between block centres),
// the most similar one is taken; background blocks never contribute.
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "reduced_resolution.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISTANT_UPSAMPLE_ND_LAYERS) uniform usampler2D nd_layers;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISTANT_UPSAMPLE_SOURCE) uniform sampler2D source;

// Mirrors `UpsampleConstants` in src/passes/distant.rs.
layout(push_constant) uniform UpsampleConstants {
    int downsample;         // 2 or 4: pixels per block side
    float plane_tolerance;  // off-plane distance, as a fraction of depth, at weight 1/2
} params;

layout(location = 0) out float out_value;

// The fallback's floor on the cosine between normals (cos⁸ = 2⁻¹⁶⁰, still a normal float's
// logarithm): below it, blocks differ by their distance off the tangent plane alone.
const float MIN_COSINE = 1.0 / 1048576.0;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(receiver);
    if (depth <= 0.0) {
        out_value = 0.0;
        return;
    }
    vec3 p = frame_pixel_ray(pixel) * depth;
    vec3 n = nd_normal(receiver);
    float inv_tolerance = 1.0 / (params.plane_tolerance * depth);
    int s = params.downsample;
    // In block units, where block b's centre pixel b·s + s/2 sits at b.
    vec2 at = (vec2(pixel) - float(s / 2)) / float(s);
    ivec2 first = ivec2(floor(at)) - 1;
    // The blocks the distant pass evaluated: those of the picture (frame.visible).
    ivec2 blocks_begin = frame.visible.xy / s;
    ivec2 blocks_end = (frame.visible.zw + s - 1) / s;
    float sum = 0.0;
    float weights = 0.0;
    float best_similarity = -1e30;
    float best_value = 0.0;
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
            ivec2 block = first + ivec2(i, j);
            if (any(lessThan(block, blocks_begin)) || any(greaterThanEqual(block, blocks_end))) continue;
            ivec2 centre = block_centre_pixel(block, s);
            uvec2 tap = texelFetch(nd_layers, centre, 0).xy;
            float tap_depth = nd_depth(tap);
            if (tap_depth <= 0.0) continue;
            float value = texelFetch(source, block, 0).r;
            float off_plane = dot(n, frame_pixel_ray(centre) * tap_depth - p) * inv_tolerance;
            float cosine = dot(n, nd_normal(tap));
            float facing = max(cosine, 0.0);
            facing *= facing;
            facing *= facing;
            float off_plane_weight = 1.0 + off_plane * off_plane;
            float similarity = facing * facing / off_plane_weight;
            vec2 distance = abs(vec2(block) - at);
            float w = (2.0 - distance.x) * (2.0 - distance.y) * similarity;
            sum += w * value;
            weights += w;
            // The same similarity in the log domain, with the cosine floored: where every
            // block is on another surface their similarities are products of tiny factors
            // (cos⁸ of nearly perpendicular normals) that underflow to denormals or zero,
            // and which block wins must not depend on whether the rasteriser flushes them.
            float log_similarity = 8.0 * log2(max(cosine, MIN_COSINE)) - log2(off_plane_weight);
            if (log_similarity > best_similarity) {
                best_similarity = log_similarity;
                best_value = value;
            }
        }
    }
    out_value = weights > 1e-3 ? sum / weights : best_value;
}
