// Front layer: the nearest surface, whichever way it faces. For closed meshes that is always a
// front face (they are drawn with back faces culled); an open sheet (a single-sided wall, a
// folded card) is drawn without culling and is also seen from behind, as the reference tracer
// sees it, with its normal turned toward the camera. Also writes albedo for the combine pass,
// and with VKAO_ND_DEPTHS (`--gtao-peel on`) its linear depth into nd_depths.x.
#ifndef VKAO_ND_FRONT_LAYER_GLSL
#define VKAO_ND_FRONT_LAYER_GLSL
#include "nd_layer.glsl"

layout(push_constant) uniform Draw {
    vec4 albedo;  // per object, linear RGB
} draw;

layout(location = 1) out vec4 out_albedo;
#ifdef VKAO_ND_DEPTHS
layout(location = 2) out vec4 out_depths;
#endif

void main() {
    out_nd = uvec4(nd_texel_oriented(gl_FrontFacing ? 1.0 : -1.0), 0u, 0u);
    out_albedo = vec4(draw.albedo.rgb, 1.0);
#ifdef VKAO_ND_DEPTHS
    out_depths = vec4(v_view_depth, 0.0, 0.0, 0.0);
#endif
}

#endif
