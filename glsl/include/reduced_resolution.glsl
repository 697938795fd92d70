// The reduced-resolution distant term (`--distant-resolution half|quarter`): each value stands
// for an s×s block of pixels and is evaluated at the block's centre pixel. Written once here:
// the distant pass evaluates there, the upsample reads that pixel's ND texel back, and
// `gpu::pipeline::set_scaled_viewport` shifts the viewport so the rasteriser agrees.
#ifndef VKAO_REDUCED_RESOLUTION_GLSL
#define VKAO_REDUCED_RESOLUTION_GLSL
#include "frame.glsl"

ivec2 block_centre_pixel(ivec2 block, int s) {
    return s <= 1 ? block : min(block * s + s / 2, ivec2(frame.viewport.xy) - 1);
}

#endif
