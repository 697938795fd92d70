#version 460
// Distant-occluder gather baseline: every receiver loops over all spheres. Same function as the
// scatter version; it exists to measure the paper's claim that scattering billboards through
// the rasteriser beats gathering (§5). Works in world space: the receiver is transformed once
// per pixel instead of every sphere once per pixel.
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "distant_constants.glsl"
#include "distant_receiver.glsl"
#include "distant_occlusion.glsl"

layout(location = 0) out float out_occlusion;

void main() {
    ivec2 pixel = distant_receiver_pixel();
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(receiver);
    if (depth <= 0.0) {
        out_occlusion = 0.0;
        return;
    }
    vec3 p = (frame.inv_view * vec4(frame_pixel_ray(pixel) * depth, 1.0)).xyz;
    vec3 n = normalize(mat3(frame.inv_view) * nd_normal(receiver));
    float occlusion = 0.0;
    for (uint i = 0u; i < params.sphere_count; ++i) {
        vec4 sphere = spheres[i];
        float o = distant_occlusion(p, depth, n, sphere, facing[i], sphere.w * params.inv_sqrt_epsilon,
                                    params.near_distance, params.near_band, params.falloff, params.sphere_skin);
        occlusion += distant_accumuland(o, params.accumulate);
    }
    out_occlusion = occlusion;
}
