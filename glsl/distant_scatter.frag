#version 460
// Distant-occluder scatter: one sphere's occlusion at every receiver under its billboard; the
// blend unit adds the spheres up (paper §5.1).
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "distant_constants.glsl"
#include "distant_receiver.glsl"
#include "distant_occlusion.glsl"

layout(location = 0) flat in vec4 v_sphere;
layout(location = 1) flat in vec4 v_facing;
layout(location = 0) out float out_occlusion;

void main() {
    ivec2 pixel = distant_receiver_pixel();
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(receiver);
    if (depth <= 0.0) {
        out_occlusion = 0.0;
        return;
    }
    vec3 p = frame_pixel_ray(pixel) * depth;
    float d_far = v_sphere.w * params.inv_sqrt_epsilon;
    // Most fragments of a billboard lie outside its sphere of influence: reject them before
    // decoding the normal.
    vec3 to_centre = v_sphere.xyz - p;
    if (dot(to_centre, to_centre) >= d_far * d_far) {
        out_occlusion = 0.0;
        return;
    }
    float occlusion = distant_occlusion(p, depth, nd_normal(receiver), v_sphere, v_facing, d_far,
                                         params.near_distance, params.near_band, params.falloff, params.sphere_skin);
    out_occlusion = distant_accumuland(occlusion, params.accumulate);
}
