// Per-frame uniforms shared by every pass: set 0, binding 0.
// Mirrors `FrameUniforms` in src/renderer/uniforms.rs (std140; layout tested there).
#ifndef VKAO_FRAME_GLSL
#define VKAO_FRAME_GLSL

#include "vkao_interface.glsl"

layout(set = VKAO_SET_FRAME, binding = VKAO_BINDING_FRAME_UNIFORMS, std140) uniform FrameUniforms {
    mat4 view;         // world -> view (right-handed, looking down -Z)
    mat4 proj;         // view -> Vulkan clip space (y down, depth 0..1)
    mat4 inv_proj;     // clip -> view, to un-project ND samples
    mat4 normal_view;  // inverse-transpose of view's 3x3 (in a mat4 for std140)
    mat4 inv_view;     // view -> world
    vec4 viewport;     // width, height, 1/width, 1/height (pixels)
    vec4 clip;         // near, far, unused, unused
    vec4 unproject;    // xy: 1/P00, 1/P11; zw: P20, P21 (perspective: view xy = (ndc + zw) * xy * depth)
    ivec4 visible;     // the picture within the frame (the rest is guard band): x0, y0, x1, y1 (end exclusive)
} frame;

// viewport is the whole frame, guard band included: pixel coordinates are the frame's.

// View-space ray through the point `ndc` of the screen, scaled to linear depth 1.
vec3 frame_ndc_ray(vec2 ndc) {
    return vec3((ndc + frame.unproject.zw) * frame.unproject.xy, -1.0);
}

// View-space ray through the centre of `pixel`, scaled to linear depth 1: position = ray · depth.
vec3 frame_pixel_ray(ivec2 pixel) {
    return frame_ndc_ray((vec2(pixel) + 0.5) * frame.viewport.zw * 2.0 - 1.0);
}

// The r_far disc's radius in pixels, `disc_px` (r_far's projection at the receiver), capped at
// the distance from `pixel` to the frame's farthest corner: every other pixel lies within that,
// so a wider disc would only spread its taps off the frame, where nothing is found (with r_far
// larger than the scene the local term came out open).
float frame_disc_radius_px(float disc_px, ivec2 pixel) {
    vec2 centre = vec2(pixel) + 0.5;
    vec2 farthest_corner = max(centre, frame.viewport.xy - centre);
    return min(disc_px, length(farthest_corner));
}

// Reverse depth: near / linear depth (0 infinitely far), as the distant pass's reduced-resolution
// depth test holds it. Its relative precision is the same at any distance, so a plane a small
// fraction of a surfel's reach off its patch stays apart from the patch's own receivers in the
// test however far the eye is.
float reverse_depth(float linear_depth) {
    return frame.clip.x / linear_depth;
}

#endif
