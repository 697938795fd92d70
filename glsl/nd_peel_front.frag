#version 460
// Peeled front layer (depth peeling): the nearest front face behind the back layer, i.e. the
// next solid along the ray after the one the first two layers bound (an atom hidden behind
// the front atom). Fragments at or in front of the back layer's depth are dropped.
#include "vkao_interface.glsl"
#include "nd_layer.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_ND_PEEL_DEPTH) uniform sampler2D behind_depth;

void main() {
    if (gl_FragCoord.z <= texelFetch(behind_depth, ivec2(gl_FragCoord.xy), 0).r) discard;
    out_nd = uvec4(nd_texel(), 0u, 0u);
}
