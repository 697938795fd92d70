#version 460
// Peeled front layer (depth peeling): the nearest front face behind the back layer, i.e. the
// next solid along the ray after the one the first two layers bound (an atom hidden behind
// the front atom). Fragments at or in front of the back layer's depth are dropped. Only its
// linear depth is kept (nd_peel.x): gtao takes the hidden solid as a stretch of the tap's
// ray and needs no normal.
#include "vkao_interface.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_ND_PEEL_DEPTH) uniform sampler2D behind_depth;

layout(location = 0) in float v_view_depth;  // from nd_peel.vert
layout(location = 0) out vec2 out_depths;  // nd_peel; the write mask keeps .x

void main() {
    if (gl_FragCoord.z <= texelFetch(behind_depth, ivec2(gl_FragCoord.xy), 0).r) discard;
    out_depths = vec2(v_view_depth, 0.0);
}
