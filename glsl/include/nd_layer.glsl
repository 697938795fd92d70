// Fragment side of the ND-buffer layers: the normal and depth every layer writes.
#ifndef VKAO_ND_LAYER_GLSL
#define VKAO_ND_LAYER_GLSL
#include "nd_encoding.glsl"

layout(location = 0) in vec3 v_view_normal;
layout(location = 1) in float v_view_depth;

// The pipeline's colour write mask keeps only this layer's half (.xy front, .zw back).
layout(location = 0) out uvec4 out_nd;

// The interpolated normal is renormalised; a degenerate one (zero-area or bad input normals)
// falls back to facing the camera rather than producing NaNs downstream.
// `side` is +1, or −1 to turn the normal around (a face seen from behind).
uvec2 nd_texel_oriented(float side) {
    float len = length(v_view_normal);
    vec3 n = len > 1e-12 ? side * v_view_normal / len : vec3(0.0, 0.0, 1.0);
    return nd_pack(n, v_view_depth);
}

uvec2 nd_texel() { return nd_texel_oriented(1.0); }

#endif
