// Push constants of the image-space pass and its fetch-only probe.
// Mirrors `ImageSpaceConstants` in src/passes/image_space.rs (layout tested there).
#ifndef VKAO_IMAGE_SPACE_CONSTANTS_GLSL
#define VKAO_IMAGE_SPACE_CONSTANTS_GLSL

layout(push_constant) uniform ImageSpaceConstants {
    float r_far;
    float pixel_focal;    // pixels per world unit at view depth 1 (P11 * height / 2)
    float pushback;
    float sphere_scale;
    uint max_samples;
    uint use_back_layer;
    uint pattern;         // VKAO_PATTERN_FIXED, _ROTATED or _INTERLEAVED (per-pixel decorrelation)
    uint sample_spheres;  // VKAO_SAMPLE_SPHERES_AREA or _DISC (how a sample's sphere is sized)
    uint use_mips;        // 1: far samples read the ND-buffer pyramid
} params;

#endif
