#version 460
// Back layer: nearest back faces (front faces culled), so the image-space pass also sees the
// hidden side of occluders (paper §4.1). The stored normal is the surface's outward normal.
#include "nd_layer.glsl"

void main() {
    out_nd = uvec4(0u, 0u, nd_texel());
}
