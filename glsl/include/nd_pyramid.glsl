// Fetches from the ND-buffer pyramid: level 0 is the ND-buffer itself, levels 1..4 the
// `nd_mips` pass's halvings. Samples far from the receiver stand for many pixels; reading
// them from the level whose texel matches that area neither aliases nor fetches from all over
// the full-resolution buffer. Requires the including shader's `nd_layers` and `nd_mip1..4`.
#ifndef VKAO_ND_PYRAMID_GLSL
#define VKAO_ND_PYRAMID_GLSL

uvec4 fetch_nd_level(ivec2 pixel, int level) {
    if (level <= 0) return texelFetch(nd_layers, pixel, 0);
    ivec2 q = pixel >> level;
    if (level == 1) return texelFetch(nd_mip1, min(q, textureSize(nd_mip1, 0) - 1), 0);
    if (level == 2) return texelFetch(nd_mip2, min(q, textureSize(nd_mip2, 0) - 1), 0);
    if (level == 3) return texelFetch(nd_mip3, min(q, textureSize(nd_mip3, 0) - 1), 0);
    return texelFetch(nd_mip4, min(q, textureSize(nd_mip4, 0) - 1), 0);
}

// The level whose texel covers about `pixels` pixels (a sample's share of the search disc),
// 0 when the pyramid is off.
int nd_level_for_area(float pixels, uint use_mips) {
    if (use_mips == 0u) return 0;
    return clamp(int(floor(0.5 * log2(max(pixels, 1.0)))) - 1, 0, int(VKAO_ND_MIP_LEVELS));
}

#endif
