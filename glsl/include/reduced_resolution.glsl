// The reduced-resolution distant term (`--distant-resolution half|quarter`): each value stands
// for an s×s block of pixels and is evaluated at the block's centre pixel. Written once here:
// the distant pass evaluates there, the upsample reads that pixel's ND texel back, and
// `gpu::pipeline::set_scaled_viewport` shifts the viewport so the rasteriser agrees.
#ifndef VKAO_REDUCED_RESOLUTION_GLSL
#define VKAO_REDUCED_RESOLUTION_GLSL
#include "frame.glsl"

// Partial blocks at the picture's right and bottom edges are evaluated at its last pixel, so
// a guard band (whose width is a multiple of 4) leaves every block as it is without one.
ivec2 block_centre_pixel(ivec2 block, int s) {
    return s <= 1 ? block : min(block * s + s / 2, frame.visible.zw - 1);
}

#endif
