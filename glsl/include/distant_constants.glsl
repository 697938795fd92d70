// Push constants and bindings of the distant pass (scatter and gather).
// Mirrors `DistantConstants` in src/passes/distant.rs (layout tested there).
#ifndef VKAO_DISTANT_CONSTANTS_GLSL
#define VKAO_DISTANT_CONSTANTS_GLSL

layout(push_constant) uniform DistantConstants {
    float inv_sqrt_epsilon;  // d_far = r · inv_sqrt_epsilon
    uint sphere_count;
    float near_distance;     // spheres whose surface is nearer than this are the local pass's
    uint accumulate;         // 0: occlusion (additive), 1: optical depth -log(1 - o) (multiplicative)
} params;

layout(set = 1, binding = 0) uniform usampler2D nd_layers;  // .xy: front layer
// World-space spheres: xyz centre, w radius.
layout(std430, set = 1, binding = 1) readonly buffer Spheres {
    vec4 spheres[];
};

#endif
