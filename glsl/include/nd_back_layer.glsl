// Back layer: nearest back faces (front faces culled), so the image-space pass also sees the
// hidden side of occluders (paper §4.1). The stored normal is the surface's outward normal.
// With VKAO_ND_DEPTHS (`--gtao-peel on`) also its linear depth into nd_depths.y.
#ifndef VKAO_ND_BACK_LAYER_GLSL
#define VKAO_ND_BACK_LAYER_GLSL
#include "nd_layer.glsl"

#ifdef VKAO_ND_DEPTHS
layout(location = 1) out vec4 out_depths;
#endif

void main() {
    out_nd = uvec4(0u, 0u, nd_texel());
#ifdef VKAO_ND_DEPTHS
    out_depths = vec4(0.0, v_view_depth, 0.0, 0.0);
#endif
}

#endif
