#version 460
// Distant-occluder gather baseline, union of occluders: every receiver ORs the masks of all
// spheres in registers; the same functions as the scatter version, so both give the same bits.
#include "distant_constants.glsl"
#include "distant_receiver.glsl"
#include "distant_mask.glsl"

layout(location = 0) out uvec4 out_mask;

void main() {
    ivec2 pixel = distant_receiver_pixel();
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(receiver);
    if (depth <= 0.0) {
        out_mask = uvec4(0u);
        return;
    }
    vec3 p = distant_mask_receiver(pixel, receiver);
    MaskFrame f = distant_mask_frame(pixel, receiver);
    uvec4 mask = uvec4(0u);
    for (uint i = 0u; i < params.sphere_count; ++i) {
        vec4 sphere = spheres[i];
        mask |= distant_sphere_mask(p, depth, f, sphere, facing[i], patches[i].rect, patches[i].cell, mask_reach(sphere, facing[i], patches[i].cell),
                                    params.near_distance, params.near_band, params.falloff, params.sphere_skin);
    }
    out_mask = mask;
}
