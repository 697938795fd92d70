// Push constants and bindings of the distant pass (scatter and gather).
// Mirrors `DistantConstants` in src/passes/distant.rs (layout tested there).
#ifndef VKAO_DISTANT_CONSTANTS_GLSL
#define VKAO_DISTANT_CONSTANTS_GLSL

#include "vkao_interface.glsl"
#include "distant_occlusion.glsl"

layout(push_constant) uniform DistantConstants {
    float inv_sqrt_epsilon;  // d_far = r · inv_sqrt_epsilon
    uint sphere_count;
    float near_distance;     // spheres whose surface is nearer than this are the local pass's
    uint accumulate;         // VKAO_DISTANT_ACCUMULATE_OCCLUSION or _OPTICAL_DEPTH (-log(1 - o))
    float near_band;         // width of the hand-over below near_distance (0: hard split)
    uint falloff;            // 1: occlusion scaled by 1 - d²/d_far² (reaches 0 at d_far)
    uint downsample;         // 1, or 2 / 4: one receiver per 2×2 / 4×4 block (see distant_receiver.glsl)
    float surfel_mask_reach; // a surfel's reach under the union, a fraction of its d_far (see mask_reach)
    uint billboard_bounds;   // VKAO_BILLBOARD_BOUNDS_*: what the billboards' depth bounds (distant_billboard.glsl)
    float sphere_skin;       // a sphere's weight rises over this fraction of r off its surface (distant_occluder)
} params;

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISTANT_ND_LAYERS) uniform usampler2D nd_layers;  // .xy: front layer
// World-space spheres: xyz centre, w radius.
layout(std430, set = VKAO_SET_PASS, binding = VKAO_BINDING_DISTANT_SPHERES) readonly buffer Spheres {
    vec4 spheres[];
};
// Per sphere: a surfel's unit normal in xyz (world space), zero for a sphere.
layout(std430, set = VKAO_SET_PASS, binding = VKAO_BINDING_DISTANT_FACING) readonly buffer Facing {
    vec4 facing[];
};
// Per sphere: a surfel's patch (scene/surfels.rs, `SurfelPatch`), zero for a sphere:
//   rect: a rectangle along the world axes across its normal's dominant axis (xy: centre
//         offset from the surfel's centre, zw: half sizes);
//   cell: its grid cell's side (float bits), the 4 × 4 mask of the cell's quarters its
//         triangles touch (0xffff: all), the cell's corner relative to the centre (float bits).
struct SurfelPatch {
    vec4 rect;
    uvec4 cell;
};
layout(std430, set = VKAO_SET_PASS, binding = VKAO_BINDING_DISTANT_PATCHES) readonly buffer Patches {
    SurfelPatch patches[];
};

// How far the union of occluders takes an occluder: d_far = r/√ε for a sphere, a fraction of
// that for a surfel (`SURFEL_MASK_REACH` in scene/occluders.rs, beside the surfel levels it is
// chosen with). A surfel there is a planar patch whose blocked directions are exact at any
// distance, so its reach is no fall-off but a level of detail: the next coarser level takes
// over where the finer one's full cells stop reaching (`surfel_reach_radius`: a flat patch of a
// partly covered cell reaches as far as the hand-over).
float mask_reach(vec4 sphere, vec4 m, uvec4 cell) {
    if (dot(m.xyz, m.xyz) == 0.0) return sphere.w * params.inv_sqrt_epsilon;
    return params.surfel_mask_reach * surfel_reach_radius(sphere, cell) * params.inv_sqrt_epsilon;
}

#endif
