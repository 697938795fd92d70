// Distant-occluder billboards (paper §5.1), shared by the scatter pass's two vertex shaders
// (summed occlusion, and the union of occluders): one unit quad per sphere, instanced, turned
// into the screen rectangle that bounds the sphere's sphere of influence S(C, d_far).
//
// The perspective projection of a sphere is an ellipse whose bounding box follows from the two
// tangent lines through the eye in the x–z and in the y–z planes (exact, hence tight and
// conservative). When the eye is inside S, or S reaches the near plane (where tangents through
// the eye stop bounding the clipped sphere), the rectangle is the whole screen: conservative,
// and rare for distant occluders.
//
// Its depth bounds the receivers in depth, so that the early depth test drops those the
// occluder cannot reach before they are shaded (on a SIMD rasteriser such as lavapipe a
// fragment the shader rejects still costs nearly the whole shader):
//   - at full resolution against the front layer's depth buffer: the far side of S, and the
//     test keeps receivers in front of it;
//   - at reduced resolution against `depth_reduced`, which holds each block's receiver in
//     reverse depth (distant_reduced_depth.frag). A surfel reaches only receivers in front of
//     its plane, so there its billboard follows that plane (the patch's, moved toward its
//     front by half of `surfel_plane_margin`): the receivers in the plane itself, a floor's
//     under each of its surfels, or a wall's, fail the test. Seen from its front, receivers
//     that count are nearer than the plane; seen from behind, beyond it: those surfels are a
//     second draw with the test reversed (VKAO_BILLBOARD_BOUNDS_BEYOND).
#ifndef VKAO_DISTANT_BILLBOARD_GLSL
#define VKAO_DISTANT_BILLBOARD_GLSL
#include "frame.glsl"
#include "distant_constants.glsl"
#include "distant_occlusion.glsl"

// Slopes (lateral / depth) of the two tangents from the eye to a circle at lateral offset u,
// depth w > R, radius R.
vec2 tangent_slopes(float u, float w, float R) {
    float t = sqrt(max(u * u + w * w - R * R, 0.0));
    return vec2((u * t - R * w) / (w * t + R * u), (u * t + R * w) / (w * t - R * u));
}

// A surfel (view-space unit normal m ≠ 0) reaches only receivers in front of its patch: the
// half of its sphere of influence on m's side, within the box c + [−d, d]·t + [−d, d]·b +
// [0, d]·m. Where the box lies wholly in front of the near plane, its projected corners bound
// that half on screen (the rectangle is intersected with the sphere's), so the receivers
// behind a wall's surfels (the floor beyond it, the wall's other side) are not rasterised.
void clip_to_half_space(vec3 c, float d_far, vec3 m, inout vec2 lo, inout vec2 hi) {
    if (dot(m, m) == 0.0) return;
    vec3 t = normalize(abs(m.x) < 0.9 ? cross(m, vec3(1.0, 0.0, 0.0)) : cross(m, vec3(0.0, 1.0, 0.0)));
    vec3 b = cross(m, t);
    vec2 box_lo = vec2(1e30);
    vec2 box_hi = vec2(-1e30);
    for (int i = 0; i < 8; ++i) {
        vec3 corner = c + d_far * ((float(i & 1) * 2.0 - 1.0) * t + (float((i >> 1) & 1) * 2.0 - 1.0) * b + float(i >> 2) * m);
        float depth = -corner.z;
        if (depth <= frame.clip.x) return;  // crosses the near plane: keep the sphere's bound
        // ndc = view xy / (depth · unproject.xy) − unproject.zw (see frame.unproject).
        vec2 ndc = corner.xy / (depth * frame.unproject.xy) - frame.unproject.zw;
        box_lo = min(box_lo, ndc);
        box_hi = max(box_hi, ndc);
    }
    lo = max(lo, box_lo);
    hi = min(hi, box_hi);
}

// Reverse depth where the view ray through `ndc` meets the plane {x : m·x = k} (view space):
// near·(m·r)/k for the ray r at linear depth 1. Affine in ndc, so the rasteriser interpolates
// it exactly across the billboard; ≤ 0 where the ray never meets the plane (clamped to 0:
// infinitely far), > 1 where it meets it before the near plane (clamped to 1).
float plane_reverse_depth(vec2 ndc, vec3 m, float k) {
    return frame.clip.x * dot(m, frame_ndc_ray(ndc)) / k;
}

// Relative rounding of the depth the rasteriser interpolates across a billboard.
const float PLANE_DEPTH_ROUNDING = 1e-6;

// A vertex outside the clip volume: the whole quad collapses.
const vec4 COLLAPSED = vec4(2.0, 2.0, 0.0, 1.0);

// Clip position of this vertex of the billboard bounding `reach` (view-space centre, radius:
// the occluder's sphere of influence, d_far around its centre) and, for a surfel, the half of
// it in front of its patch (`half_normal`: its view-space unit normal, zero for a sphere).
vec4 billboard_position(vec4 reach, vec3 half_normal) {
    vec3 c = reach.xyz;
    float d_far = reach.w;
    vec2 lo = vec2(-1.0);
    vec2 hi = vec2(1.0);
    float w = -c.z;
    if (dot(c, c) > d_far * d_far && w - d_far > frame.clip.x) {
        vec2 sx = tangent_slopes(c.x, w, d_far);
        vec2 sy = tangent_slopes(c.y, w, d_far);
        // ndc = P_diag · slope − P2 (see frame.unproject); P11 < 0 flips y, hence min/max.
        vec2 x = sx / frame.unproject.x - frame.unproject.z;
        vec2 y = sy / frame.unproject.y - frame.unproject.w;
        lo = clamp(vec2(min(x.x, x.y), min(y.x, y.y)), vec2(-1.0), vec2(1.0));
        hi = clamp(vec2(max(x.x, x.y), max(y.x, y.y)), vec2(-1.0), vec2(1.0));
    }
    clip_to_half_space(c, d_far, half_normal, lo, hi);
    hi = max(hi, lo);  // an empty intersection collapses the quad
    vec2 corner = vec2(gl_VertexIndex & 1, gl_VertexIndex >> 1);  // triangle strip of 4
    vec2 ndc = mix(lo, hi, corner);
    // An influence sphere wholly in front of the near plane reaches no visible receiver.
    float far_z = c.z - d_far;
    if (far_z >= -frame.clip.x) return COLLAPSED;
    if (params.downsample <= 1u) {
        // The front layer's depth: the far side of S, which the GREATER_OR_EQUAL test keeps
        // receivers in front of (never background, cleared to 1), so clamp below 1.
        float depth = (frame.proj[2][2] * far_z + frame.proj[3][2]) / -far_z;
        return vec4(ndc, clamp(depth, 0.0, 0.99999994), 1.0);
    }
    // The plane the depth follows: m·x = k, the patch's moved toward its front by half the
    // margin of the nearest receiver the surfel can reach. The eye (the origin) is in front of
    // it where k < 0.
    float k = dot(half_normal, c) + 0.5 * surfel_plane_margin(max(-far_z - 2.0 * d_far, frame.clip.x));
    bool planar = params.billboard_bounds != VKAO_BILLBOARD_BOUNDS_FAR_SIDE && dot(half_normal, half_normal) > 0.0 && k != 0.0;
    // The rasteriser interpolates the plane's depth to about 1e-6 of the largest magnitude at
    // the quad's corners. Where that could exceed what separates the farthest receiver that
    // counts from the plane (a third of its margin, in reverse depth), as for a plane seen
    // edge-on or passing close to the eye, the far side bounds the billboard instead.
    float largest = 0.0;
    for (int i = 0; i < 4; ++i) {
        largest = max(largest, abs(plane_reverse_depth(mix(lo, hi, vec2(i & 1, i >> 1)), half_normal, k)));
    }
    planar = planar && largest * PLANE_DEPTH_ROUNDING <= SURFEL_PLANE_MARGIN / 3.0 * reverse_depth(-far_z);
    bool seen_from_behind = planar && k > 0.0;
    if (seen_from_behind != (params.billboard_bounds == VKAO_BILLBOARD_BOUNDS_BEYOND)) return COLLAPSED;
    return vec4(ndc, planar ? plane_reverse_depth(ndc, half_normal, k) : reverse_depth(-far_z), 1.0);
}

#endif
