#version 460
// One level of the ND-buffer pyramid (paper §8; McGuire et al.'s Scalable Ambient Obscurance
// does this for depth): each texel takes one of the four texels below it, on a rotated grid
// (the child at (x & 1, y & 1) swapped), so that every level keeps real, un-averaged depths
// and normals of both layers; averaging would invent surfaces between a foreground and a
// background. A background child is passed over for a covered one, so silhouettes do not erode.
#include "vkao_interface.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_ND_MIPS_SOURCE) uniform usampler2D source;

layout(location = 0) out uvec4 out_texel;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 limit = textureSize(source, 0) - 1;
    ivec2 base = 2 * pixel;
    ivec2 first = min(base + ivec2(pixel.y & 1, pixel.x & 1), limit);
    uvec4 texel = texelFetch(source, first, 0);
    for (int k = 0; k < 4 && texel.x == 0u; ++k) {
        texel = texelFetch(source, min(base + ivec2(k & 1, k >> 1), limit), 0);
    }
    out_texel = texel;
}
