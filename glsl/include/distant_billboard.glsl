// Distant-occluder billboards (paper §5.1), shared by the scatter pass's two vertex shaders
// (summed occlusion, and the union of occluders): one unit quad per sphere, instanced, turned
// into the screen rectangle that bounds the sphere's sphere of influence S(C, d_far).
//
// The perspective projection of a sphere is an ellipse whose bounding box follows from the two
// tangent lines through the eye in the x–z and in the y–z planes (exact, hence tight and
// conservative). When the eye is inside S, or S reaches the near plane (where tangents through
// the eye stop bounding the clipped sphere), the rectangle is the whole screen: conservative,
// and rare for distant occluders.
#ifndef VKAO_DISTANT_BILLBOARD_GLSL
#define VKAO_DISTANT_BILLBOARD_GLSL
#include "frame.glsl"
#include "distant_constants.glsl"

// Slopes (lateral / depth) of the two tangents from the eye to a circle at lateral offset u,
// depth w > R, radius R.
vec2 tangent_slopes(float u, float w, float R) {
    float t = sqrt(max(u * u + w * w - R * R, 0.0));
    return vec2((u * t - R * w) / (w * t + R * u), (u * t + R * w) / (w * t - R * u));
}

// Clip position of this vertex of the billboard bounding `reach` (view-space centre, radius:
// the occluder's sphere of influence, d_far around its centre).
vec4 billboard_position(vec4 reach) {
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
    // Depth of the influence sphere's far side: the pipeline's GREATER_OR_EQUAL test against the
    // front layer's depth keeps only receivers in front of it (never background, cleared to
    // 1), so clamp below 1. An influence sphere wholly in front of the near plane reaches no
    // visible receiver: its quad collapses.
    float far_z = c.z - d_far;
    float depth = (frame.proj[2][2] * far_z + frame.proj[3][2]) / -far_z;
    depth = clamp(depth, 0.0, 0.99999994);
    vec2 corner = vec2(gl_VertexIndex & 1, gl_VertexIndex >> 1);  // triangle strip of 4
    return far_z < -frame.clip.x ? vec4(mix(lo, hi, corner), depth, 1.0) : vec4(2.0, 2.0, 0.0, 1.0);
}

#endif
