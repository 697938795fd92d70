#version 460
// Fetch-only probe of the image-space pass: the same texture taps with the same formats, in the
// same order and count per pixel (the shared image_space_taps.glsl), but none of the AO maths.
// Its time is the pass's bandwidth roofline on this device: `image_space / fetch_probe` says
// how far the pass is from being bound by memory, the paper's claim (§4.1).
#include "frame.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_IMAGE_SPACE_ND_LAYERS) uniform usampler2D nd_layers;  // .xy front, .zw back
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_IMAGE_SPACE_PATTERN) uniform sampler2D sampling_pattern;
// The same image with all its levels: the pyramid (nd_pyramid.glsl).
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_IMAGE_SPACE_ND_PYRAMID) uniform usampler2D nd_pyramid;
#include "nd_pyramid.glsl"

#include "image_space_constants.glsl"
#include "image_space_taps.glsl"

layout(location = 0) out float out_value;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = uintBitsToFloat(receiver.x);
    if (depth <= 0.0) {
        out_value = 1.0;
        return;
    }
    SearchDisc disc = search_disc(depth, pixel);
    decorrelate(pixel, disc);
    // Every fetched word feeds the result, so no tap can be optimised away.
    uint folded = receiver.y;
    for (uint i = 0u; i < disc.samples; ++i) {
        ivec2 q;
        float sample_pixels;
        if (!sample_tap(pixel, i, disc, q, sample_pixels)) continue;
        uvec4 layers = fetch_nd_level(q, nd_level_for_area(sample_pixels, params.use_mips));
        folded ^= floatBitsToUint(sample_pixels) ^ layers.x ^ layers.y ^ (layers.z + layers.w);
    }
    out_value = folded == 0x9E3779B9u ? 0.5 : 1.0;
}
