#version 460
// Peeled back layer: the nearest back face behind the peeled front layer, where that solid
// ends along the ray (nd_peel.y). Fragments at or in front of the peeled front layer's depth are
// dropped.
#include "vkao_interface.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_ND_PEEL_DEPTH) uniform sampler2D behind_depth;

layout(location = 0) in float v_view_depth;  // from nd_peel.vert
layout(location = 0) out vec2 out_depths;  // nd_peel; the write mask keeps .y

void main() {
    if (gl_FragCoord.z <= texelFetch(behind_depth, ivec2(gl_FragCoord.xy), 0).r) discard;
    out_depths = vec2(0.0, v_view_depth);
}
