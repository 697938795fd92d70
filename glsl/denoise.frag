#version 460
// Edge-aware denoise of the local AO term: one direction of a separable bilateral filter (the
// pass runs it horizontally, then vertically). It removes the high-frequency noise that the
// per-pixel decorrelation of the sampling pattern trades structured error for, without
// blurring across creases or silhouettes:
//   - spatial weight: a Gaussian over the tap offset (σ = radius / 2), the radius one tap per
//     `disc_px_per_tap` pixels of the pixel's r_far disc, 1 to `radius`: AO changes over the
//     disc's scale, so a small disc (a molecule's atoms) gets a narrow filter;
//   - plane weight 1/(1 + x²), x the tap's distance off the receiver's tangent plane over a
//     small fraction of its depth: taps on another surface (a step, a silhouette, the other
//     side of a crease) drop out;
//   - normal weight max(n·n_q, 0)^8: taps whose normal turns away (a crease, a corner).
// The weights are rational and squarings rather than exp/pow: on a software rasteriser the
// transcendental functions would cost more than the taps themselves.
// Background taps never contribute; a background pixel passes its value through.
#include "frame.glsl"
#include "nd_encoding.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DENOISE_ND_LAYERS) uniform usampler2D nd_layers;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DENOISE_SOURCE) uniform sampler2D source;

// Mirrors `DenoiseConstants` in src/passes/denoise.rs.
layout(push_constant) uniform DenoiseConstants {
    ivec2 direction;        // (1, 0) or (0, 1)
    int radius;             // taps on each side
    float plane_tolerance;  // off-plane distance, as a fraction of depth, at weight 1/2
    float spatial_falloff;  // 1/(2σ²), σ the spatial Gaussian's width in pixels
    float disc_px_at_unit_depth;    // r_far in pixels at depth 1; 0: `radius` everywhere
    float disc_px_per_tap;          // taps per side = disc radius / this, 1..radius
} params;

layout(location = 0) out float out_value;

// The receiver as every tap of its filter compares with it.
struct Receiver {
    vec3 p;                // view space
    vec3 n;                // its normal
    float inv_tolerance;   // 1 / (plane tolerance · depth)
};

// Adds the tap at pixel q, of spatial weight `spatial`, to `sum` and `weights`.
void accumulate_tap(ivec2 q, float spatial, Receiver receiver, inout float sum, inout float weights) {
    if (any(lessThan(q, frame.visible.xy)) || any(greaterThanEqual(q, frame.visible.zw))) return;
    uvec2 tap = texelFetch(nd_layers, q, 0).xy;
    float tap_depth = nd_depth(tap);
    if (tap_depth <= 0.0) return;
    vec3 offset = frame_pixel_ray(q) * tap_depth - receiver.p;
    float off_plane = dot(receiver.n, offset) * receiver.inv_tolerance;
    float facing = max(dot(receiver.n, nd_normal(tap)), 0.0);
    facing *= facing;
    facing *= facing;
    float w = spatial / (1.0 + off_plane * off_plane) * (facing * facing);
    sum += w * texelFetch(source, q, 0).r;
    weights += w;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    float centre_value = texelFetch(source, pixel, 0).r;
    uvec2 centre = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(centre);
    if (depth <= 0.0 || params.radius <= 0) {
        out_value = centre_value;
        return;
    }
    Receiver receiver = Receiver(frame_pixel_ray(pixel) * depth, nd_normal(centre), 1.0 / (params.plane_tolerance * depth));
    // Only the picture was shaded (the guard band holds no AO).
    float sum = centre_value;
    float weights = 1.0;
    int radius = params.radius;
    float spatial_falloff = params.spatial_falloff;
    if (params.disc_px_at_unit_depth > 0.0) {
        float disc_px = params.disc_px_at_unit_depth / depth;
        radius = clamp(int(disc_px / params.disc_px_per_tap), 1, params.radius);
        float sigma = 0.5 * float(radius);
        spatial_falloff = 0.5 / (sigma * sigma);
    }
    // The spatial weight exp(−k²·f) by recurrence, three exponentials per pixel rather than
    // one per tap: exp(−(k+1)²·f) = exp(−k²·f) · exp(−(2k+1)·f), and that ratio is itself
    // multiplied by exp(−2f) from one k to the next.
    float spatial = exp(-spatial_falloff);
    float spatial_ratio = exp(-3.0 * spatial_falloff);
    float ratio_step = exp(-2.0 * spatial_falloff);
    for (int k = 1; k <= radius; ++k) {
        accumulate_tap(pixel - params.direction * k, spatial, receiver, sum, weights);
        accumulate_tap(pixel + params.direction * k, spatial, receiver, sum, weights);
        spatial *= spatial_ratio;
        spatial_ratio *= ratio_step;
    }
    out_value = sum / weights;
}
