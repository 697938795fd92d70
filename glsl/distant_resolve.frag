#version 460
// Union of occluders, resolved: the occlusion of a pixel's visibility bitmask, popcount / K
// (an unbiased estimate of the union's cosine-weighted solid angle; see direction_mask.glsl).
#include "vkao_interface.glsl"
#include "direction_mask.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISTANT_RESOLVE_MASK) uniform usampler2D distant_mask;

layout(location = 0) out float out_occlusion;

void main() {
    out_occlusion = mask_occlusion(texelFetch(distant_mask, ivec2(gl_FragCoord.xy), 0));
}
