#version 460
// Combine and deferred shading (paper §6): merges the local (image-space) and distant AO terms
// into one accessibility, then shades the albedo buffer: ambient light scaled by accessibility
// plus one directional light (AO modulates only the ambient term, which is what it estimates).
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "distant_term.glsl"
#include "vkao_interface.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_COMBINE_ND_LAYERS) uniform usampler2D nd_layers;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_COMBINE_AO_LOCAL) uniform sampler2D ao_local;      // accessibility
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_COMBINE_AO_DISTANT) uniform sampler2D ao_distant;  // occlusion or optical depth
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_COMBINE_ALBEDO) uniform sampler2D albedo;

// Mirrors `CombineConstants` in src/passes/combine.rs.
layout(push_constant) uniform CombineConstants {
    vec4 light_direction;  // view space, towards the light; w unused
    vec4 light;            // rgb: directional light colour; a: ambient intensity
    vec4 background;       // rgb: colour where no surface was hit
    uint mode;             // VKAO_COMBINE_ADD (paper), _MULTIPLY, _MAX or _UNION
    uint distant_optical_depth;  // ao_distant holds -log(accessibility) instead of occlusion
} params;

layout(location = 0) out float out_accessibility;
layout(location = 1) out vec4 out_color;

vec3 linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uvec2 texel = texelFetch(nd_layers, pixel, 0).xy;
    if (nd_depth(texel) <= 0.0) {
        out_accessibility = 1.0;
        out_color = vec4(params.background.rgb, 1.0);
        return;
    }
    float local_occlusion = 1.0 - texelFetch(ao_local, pixel, 0).r;
    float distant_value = texelFetch(ao_distant, pixel, 0).r;
    float distant_occlusion = distant_term_occlusion(distant_value, params.distant_optical_depth != 0u);
    float occlusion;
    if (params.mode == VKAO_COMBINE_ADD) {
        occlusion = local_occlusion + distant_occlusion;  // paper §6: additive
    } else if (params.mode == VKAO_COMBINE_MULTIPLY) {
        occlusion = 1.0 - (1.0 - local_occlusion) * (1.0 - distant_occlusion);
    } else if (params.mode == VKAO_COMBINE_MAX) {
        occlusion = max(local_occlusion, distant_occlusion);
    } else {
        occlusion = distant_occlusion;  // the union: ao_distant holds both terms' occluders
    }
    float accessibility = clamp(1.0 - occlusion, 0.0, 1.0);
    out_accessibility = accessibility;

    vec3 n = nd_normal(texel);
    vec3 base = texelFetch(albedo, pixel, 0).rgb;
    float direct = max(dot(n, params.light_direction.xyz), 0.0);
    vec3 color = base * (params.light.a * accessibility + params.light.rgb * direct);
    out_color = vec4(linear_to_srgb(color), 1.0);
}
