// Fetches from the ND-buffer pyramid: the ND-buffer's mip levels, level 0 the buffer itself,
// levels 1..4 the `nd_mips` pass's halvings. Samples far from the receiver stand for many
// pixels; reading them from the level whose texel matches that area neither aliases nor
// fetches from all over the full-resolution buffer. Requires the including shader's
// `nd_pyramid` (all levels in one view) and frame.glsl.
#ifndef VKAO_ND_PYRAMID_GLSL
#define VKAO_ND_PYRAMID_GLSL

// One fetch whatever the level (a per-pixel lod): level k of the frame's W×H ND-buffer is
// max(W >> k, 1) × max(H >> k, 1), and its last row and column take the pixels beyond.
uvec4 fetch_nd_level(ivec2 pixel, int level) {
    ivec2 size = max(ivec2(frame.viewport.xy) >> level, ivec2(1));
    return texelFetch(nd_pyramid, min(pixel >> level, size - 1), level);
}

// floor(½·log2(pixels)) − 1, clamped to the pyramid: the float's exponent is floor(log2), and
// floor(½·floor(a)) = floor(½·a). (Integer bits rather than log2: a SIMD rasteriser evaluates
// this for every tap even with the pyramid off.)
int nd_level_for_area(float pixels, uint use_mips) {
    int floor_log2 = (floatBitsToInt(max(pixels, 1.0)) >> 23) - 127;
    return use_mips == 0u ? 0 : clamp((floor_log2 >> 1) - 1, 0, int(VKAO_ND_MIP_LEVELS));
}

#endif
