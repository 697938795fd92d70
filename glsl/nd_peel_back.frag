#version 460
// Peeled back layer: the nearest back face behind the peeled front layer, where that solid
// ends along the ray. Fragments at or in front of the peeled front layer's depth are dropped.
#include "vkao_interface.glsl"
#include "nd_layer.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_ND_PEEL_DEPTH) uniform sampler2D behind_depth;

void main() {
    if (gl_FragCoord.z <= texelFetch(behind_depth, ivec2(gl_FragCoord.xy), 0).r) discard;
    out_nd = uvec4(0u, 0u, nd_texel());
}
