#version 460
// Distant-occluder scatter, union of occluders: one sphere's blocked directions at every
// receiver under its billboard; the pipeline's logic op ORs the spheres' masks together
// (paper §8.2), so occluders hidden behind others add nothing.
#include "distant_constants.glsl"
#include "distant_receiver.glsl"
#include "distant_mask.glsl"

layout(location = 0) flat in vec4 v_world_sphere;
layout(location = 1) flat in vec4 v_world_facing;
layout(location = 2) flat in vec4 v_rect;
layout(location = 3) flat in uvec4 v_cell;
layout(location = 0) out uvec4 out_mask;

void main() {
    ivec2 pixel = distant_receiver_pixel();
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(receiver);
    // Rejected fragments write an empty mask, which the OR leaves as it was, and return
    // rather than discard: lavapipe pays for a discard (the distant pass took 142 ms with
    // discards against 129 with returns) and a GPU skips the rest for a warp either way.
    out_mask = uvec4(0u);
    if (depth <= 0.0) return;
    vec3 p = distant_mask_receiver(pixel, receiver);
    float d_far = mask_reach(v_world_sphere, v_world_facing, v_cell);
    // Most fragments of a billboard lie outside its occluder's reach (beyond it, behind a
    // surfel's patch, or within a finer level's reach): reject them before decoding the normal
    // and building the direction frame.
    if (!occluder_may_reach(p, depth, v_world_sphere, v_world_facing, v_rect, v_cell, d_far)) return;
    out_mask = distant_sphere_mask(p, depth, distant_mask_frame(pixel, receiver), v_world_sphere, v_world_facing, v_rect, v_cell, d_far,
                                   params.near_distance, params.near_band, params.falloff, params.sphere_skin);
}
