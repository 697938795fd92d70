// Image-space ambient occlusion (paper §4): local occlusion from screen-space neighbours.
//
// For the receiver P (front ND layer) the search disc is the projection of r_far at P's depth;
// its first m offsets from the M×1 sampling pattern pick neighbour pixels. Each neighbour s of
// both ND layers is un-projected and stands in as a sphere (paper Fig. 2):
//   area    A: the surface the sample stands for: its share of the disc's pixels (weighted for
//              the radius-uniform pattern) times the world area of one pixel at its depth,
//              divided by its facing cosine to the camera (grazing surface covers more area);
//   radius  ρ = sqrt(A·cosφ/π), φ the angle between the sample's normal and the direction to
//              P: the sphere's cross-section equals the patch's area *as seen from P*, so far
//              away it occludes exactly the patch's form factor A·cosθ·cosφ/(πd²). Surface that
//              faces away from P (cosφ ≤ 0) is skipped: along a ray from P into a closed object
//              only the entry point faces P, so counting exits too would count objects twice;
//              coplanar samples (cosφ = 0) give a flat surface exactly zero self-occlusion;
//   centre  c = s − n·ρ·pushback: the paper's push-back along −n (Fig. 2d) is a parameter;
//              1 makes the sphere tangent to the surface, the default 0 measured closer to
//              integrated AO (see `AoParams::pushback`).
// Samples farther than r_far from P contribute nothing (eq. 2); the rest add their analytic
// sphere occlusion. Output: accessibility, 1 − Σ occlusion, clamped to [0, 1].
//
// Fetches per covered pixel: 1 receiver texel + m × (1 pattern texel + 1 ND texel holding both
// layers): 16 + 24m bytes; background pixels fetch 16 bytes and exit.
//
// Shared by image_space.frag and image_space_union.frag (which defines IMAGE_SPACE_UNION and
// also writes the samples' union of occluders as a bitmask, `--combine union`).
#ifndef VKAO_IMAGE_SPACE_PASS_GLSL
#define VKAO_IMAGE_SPACE_PASS_GLSL
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "sphere_occlusion.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_IMAGE_SPACE_ND_LAYERS) uniform usampler2D nd_layers;  // .xy front, .zw back
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_IMAGE_SPACE_PATTERN) uniform sampler2D sampling_pattern;
// The same image with all its levels: the pyramid (nd_pyramid.glsl).
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_IMAGE_SPACE_ND_PYRAMID) uniform usampler2D nd_pyramid;
#include "nd_pyramid.glsl"

#include "image_space_constants.glsl"
#include "image_space_taps.glsl"

layout(location = 0) out float out_accessibility;
#ifdef IMAGE_SPACE_UNION
// The union of occluders (`--combine union`): the samples' cones in P's visibility bitmask,
// which the distant pass then ORs its spheres into.
#include "distant_mask.glsl"
layout(location = 1) out uvec4 out_mask;
#endif

// A grazing sample still stands for a bounded area (the facing cosine is clamped here).
const float MIN_FACING = 0.2;

// The sphere that the sample of one layer at a pixel whose ray is `ray` (|ray|⁻¹ given) stands
// for, as seen from P: false where it does not occlude P. `area_scale` · depth² is the sample's
// area per unit of facing: sample pixels × pixel area.
bool sample_sphere(uvec2 texel, vec3 ray, float ray_inv_length, vec3 p, float area_scale,
                   out vec3 to_centre, out float inv_centre_distance, out float radius2) {
    float depth = nd_depth(texel);
    if (depth <= 0.0) return false;
    vec3 s = ray * depth;
    vec3 to_receiver = p - s;
    float distance2 = dot(to_receiver, to_receiver);
    if (distance2 > params.r_far * params.r_far) return false;
    vec3 ns = nd_normal(texel);
    // Only surface that faces P occludes it: along any ray from P into a closed object, the
    // entry point faces P and the exit point faces away, so counting both would count the
    // object twice (this is what makes the back layer safe to add).
    float inv_distance = inversesqrt(distance2);
    float toward_receiver = dot(ns, to_receiver) * inv_distance;
    if (toward_receiver <= 0.0) return false;
    float facing_camera = max(abs(dot(ns, ray)) * ray_inv_length, MIN_FACING);
    // r² = A·cosφ/π with A = area_scale·depth²/facing (π is folded into area_scale).
    radius2 = area_scale * depth * depth * toward_receiver / facing_camera;
    if (params.sample_spheres == VKAO_SAMPLE_SPHERES_DISC) {
        // The sphere that occludes what a disc of that area facing P occludes on its axis:
        // r'² = r²d²/(r² + d²). Far away (r ≪ d) it is the same sphere; close by it grows to
        // at most touch P, so a large patch next to P (the far wall of a groove, the floor at
        // a crease) occludes nearly a half-space instead of being dropped as "P is inside".
        radius2 = radius2 * distance2 / (radius2 + distance2);
    }
    to_centre = -to_receiver;
    float centre_distance2 = distance2;
    inv_centre_distance = inv_distance;
    if (params.pushback != 0.0) {
        to_centre -= ns * (sqrt(radius2) * params.pushback);
        centre_distance2 = dot(to_centre, to_centre);
        inv_centre_distance = inversesqrt(centre_distance2);
    }
    // A receiver inside a sample's sphere lies on a surface curved tighter than the sphere:
    // the sphere no longer stands for an occluder of P, so it is skipped, not counted as 1.
    return centre_distance2 > radius2;
}

// Occlusion of P (normal n) by one layer's sample.
float sample_occlusion(uvec2 texel, vec3 ray, float ray_inv_length, vec3 p, vec3 n, float area_scale) {
    vec3 to_centre;
    float inv_d;
    float radius2;
    if (!sample_sphere(texel, ray, ray_inv_length, p, area_scale, to_centre, inv_d, radius2)) return 0.0;
    return sphere_cap_occlusion(dot(n, to_centre) * inv_d, radius2 * inv_d * inv_d);
}

#ifdef IMAGE_SPACE_UNION
// The directions of P's bitmask (world-space frame `f`) one layer's sample blocks.
uvec4 sample_mask(uvec2 texel, vec3 ray, float ray_inv_length, vec3 p, MaskFrame f, float area_scale) {
    vec3 to_centre;
    float inv_d;
    float radius2;
    if (!sample_sphere(texel, ray, ray_inv_length, p, area_scale, to_centre, inv_d, radius2)) return uvec4(0u);
    return cone_mask(f, mat3(frame.inv_view) * (to_centre * inv_d), radius2 * inv_d * inv_d);
}
#endif

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(receiver);
    if (depth <= 0.0) {
        out_accessibility = 1.0;
#ifdef IMAGE_SPACE_UNION
        out_mask = uvec4(0u);
#endif
        return;
    }
    vec3 p = frame_pixel_ray(pixel) * depth;
    vec3 n = nd_normal(receiver);
    // World area of one pixel at depth 1, with sphere_scale² and 1/π folded in.
    float area_per_pixel = params.sphere_scale * params.sphere_scale / (VKAO_PI * params.pixel_focal * params.pixel_focal);

    SearchDisc disc = search_disc(depth, pixel);
    decorrelate(pixel, disc);
    float occlusion = 0.0;
#ifdef IMAGE_SPACE_UNION
    MaskFrame f = distant_mask_frame(pixel, receiver);
    uvec4 mask = uvec4(0u);
#endif
    for (uint i = 0u; i < disc.samples; ++i) {
        ivec2 q;
        float sample_pixels;
        if (!sample_tap(pixel, i, disc, q, sample_pixels)) continue;
        uvec4 layers = fetch_nd_level(q, nd_level_for_area(sample_pixels, params.use_mips));
        vec3 ray = frame_pixel_ray(q);
        float ray_inv_length = inversesqrt(dot(ray, ray));
        float area_scale = sample_pixels * area_per_pixel;
        if (q != pixel) {
            occlusion += sample_occlusion(layers.xy, ray, ray_inv_length, p, n, area_scale);
#ifdef IMAGE_SPACE_UNION
            mask |= sample_mask(layers.xy, ray, ray_inv_length, p, f, area_scale);
#endif
        }
        if (params.use_back_layer != 0u) {
            occlusion += sample_occlusion(layers.zw, ray, ray_inv_length, p, n, area_scale);
#ifdef IMAGE_SPACE_UNION
            mask |= sample_mask(layers.zw, ray, ray_inv_length, p, f, area_scale);
#endif
        }
    }
    out_accessibility = clamp(1.0 - occlusion, 0.0, 1.0);
#ifdef IMAGE_SPACE_UNION
    out_mask = mask;
#endif
}

#endif
