// What one distant occluder contributes at a receiver, shared by the scatter and gather versions
// of the distant pass (paper §5), so that they agree per pixel.
#ifndef VKAO_DISTANT_OCCLUSION_GLSL
#define VKAO_DISTANT_OCCLUSION_GLSL
#include "sphere_occlusion.glsl"
#include "vkao_interface.glsl"

// A surfel counts only for receivers in front of its plane by more than 1e-3 of their distance
// to its centre and by more than this fraction of their linear depth (`depth`): not for those
// in the plane, such as a floor's own receivers under each of its surfels. At reduced
// resolution its billboard's depth follows that plane moved toward its front by half the
// margin of the nearest receiver it can reach (distant_billboard.glsl), so the depth test
// rejects the receivers in the plane and keeps every one that counts, with room for rounding
// on either side (reverse depth resolves about 1e-7 of a receiver's depth).
const float SURFEL_PLANE_MARGIN = 1e-4;

float surfel_plane_margin(float depth) {
    return SURFEL_PLANE_MARGIN * depth;
}

// The radius a surfel reaches as under the union of occluders (its reach is this over √ε, times
// `surfel_mask_reach`): its own, but for a flat patch of a partly covered cell (a thin pole's,
// a table leg's, a wall edge's) at least that of a patch of the hand-over floor of a full cell
// (side/√π). The coarser level takes over no nearer than that (scene/occluders.rs,
// SURFEL_HANDOVER_FLOOR), and a shorter reach left the directions toward the patch blocked by
// neither level in between. Curved pieces (a marble's, a torus's slivers) keep their own
// reach: raising them too cost 2.4× the billboard fragments on the default scene for no gain.
// `cell.x`: the cell's side (float bits; 0 for a patch without a cell).
float surfel_reach_radius(vec4 sphere, uvec4 cell) {
    if ((cell.y & VKAO_SURFEL_FLAT) == 0u) return sphere.w;
    const float INV_SQRT_PI = 0.56418958;
    float floor_fraction = uintBitsToFloat(VKAO_SURFEL_HANDOVER_FLOOR_BITS);
    return max(sphere.w, floor_fraction * INV_SQRT_PI * uintBitsToFloat(cell.x));
}

// Whether p, at `in_front` before a surfel's plane and distance² d2 from its centre, lies
// within the margin of the plane (see SURFEL_PLANE_MARGIN).
bool near_surfel_plane(float in_front, float d2, float depth) {
    return in_front <= max(1e-3 * sqrt(d2), surfel_plane_margin(depth));
}

// Receiver p (unit normal n, linear depth `depth`) and sphere (c, r) in the same space;
// d_far = r/sqrt(ε) is the radius of the sphere of influence.
//   - beyond d_far the sphere occludes less than ε and is ignored (that is what bounds the
//     billboards);
//   - a sphere whose surface is within `near` of the receiver is left to the image-space pass
//     (the near-field split of the combined method; near = 0 keeps every sphere);
//   - a receiver inside or on a sphere lies on the surface the sphere stands for (an atom's own
//     surface, or the skin of a clustered solid): the sphere is not an occluder of it.
//   - `band` > 0 turns the near split into a hand-over: the sphere's weight rises smoothly from
//     0 where its surface is `near − band` away to 1 at `near` (band 0: the hard split);
//   - `falloff` (paper §8) scales the occlusion by 1 − d²/d_far², so it reaches zero at d_far
//     continuously; on the sphere's axis that is exactly subtracting ε, what the cut drops.
//   - `skin` > 0 (`--sphere-skin`, a fraction of r; 0 for atoms): a sphere fitted inside a
//     mesh's solid pokes out of the faces it stands near (its radius trades covering the
//     cluster against spilling out of the solid), and a receiver on such a face just outside
//     the sphere saw the cap that pokes out as an occluder at full weight, while one just
//     inside it, on the surface the sphere stands for, saw nothing: a hard circle on the face,
//     dark around its edge. The weight rises smoothly from 0 at the sphere's surface to 1 at
//     `skin`·r from it, so the circle's edge is gone; what lies within that skin of a sphere is
//     the surfels' and the local term's to count.
//   - a surfel (unit normal m ≠ 0, head-on radius r, scene/surfels.rs) stands in as the
//     sphere of radius² r²·cosφ, φ between m and the direction from the surfel to p: its
//     cross-section is the patch's area as seen from p, 0 behind the patch or within
//     `surfel_plane_margin` of its plane.
//     Its reach stays d_far, that of its head-on size: cutting each surfel where it occludes
//     less than ε (d_far·√cosφ) halves the billboard fragments but drops what many grazing
//     surfels of a wall add up to (suite: combined MAE 0.0715 → 0.0817).
// What an occluder is at receiver p: false where it is not a distant occluder of p (beyond
// its reach, p inside it, behind a surfel, or the local pass's); else its weight (0..1), its
// radius² as seen from p, the vector to its centre and 1/|that|.
//   - a surfel of a coarser level (m.w > 0: scene/occluders.rs, SURFEL_LEVELS) takes over from
//     the finer level, whose full cells reach m.w·d_far: its weight rises as d²/(m.w·d_far)²
//     there, the complement of the finer level's falloff, so the levels hand over smoothly.
bool distant_occluder(vec3 p, float depth, vec4 sphere, vec4 m, float d_far, float near, float band, uint falloff, float skin,
                      out vec3 to_centre, out float inv_d, out float weight, out float radius2) {
    to_centre = sphere.xyz - p;
    float d2 = dot(to_centre, to_centre);
    float r = sphere.w;
    weight = 0.0;
    radius2 = 0.0;
    inv_d = 0.0;
    if (d2 <= r * r * 1.0001) return false;
    inv_d = inversesqrt(d2);
    bool surfel = dot(m.xyz, m.xyz) > 0.0;
    float in_front = -dot(m.xyz, to_centre);
    float facing = surfel ? max(in_front * inv_d, 0.0) : 1.0;
    float reach2 = d_far * d_far;
    if (d2 >= reach2 || (surfel && near_surfel_plane(in_front, d2, depth))) return false;
    float inner = m.w * d_far;
    weight = m.w > 0.0 ? min(d2 / (inner * inner), 1.0) : 1.0;
    // How far p lies off the sphere's surface (the near split's and the skin's distance).
    float surface = sqrt(d2) - r;
    if (near > 0.0) {
        weight *= band > 0.0 ? smoothstep(near - band, near, surface) : float(surface > near);
        if (weight <= 0.0) return false;
    }
    if (falloff != 0u) weight *= 1.0 - d2 / reach2;
    if (!surfel && skin > 0.0) {
        weight *= smoothstep(0.0, skin * r, surface);
        if (weight <= 0.0) return false;
    }
    radius2 = r * r * facing;
    return true;
}

float distant_occlusion(vec3 p, float depth, vec3 n, vec4 sphere, vec4 m, float d_far, float near, float band,
                        uint falloff, float skin) {
    vec3 to_centre;
    float inv_d;
    float weight;
    float r2;
    if (!distant_occluder(p, depth, sphere, m, d_far, near, band, falloff, skin, to_centre, inv_d, weight, r2)) return 0.0;
    return weight * sphere_cap_occlusion(dot(n, to_centre) * inv_d, r2 * inv_d * inv_d);
}

// What the accumulator adds for one sphere's occlusion o. Additive (the paper): o, so the
// sum over spheres is the occlusion. Multiplicative: −log(1 − o), so the sum is an optical
// depth and accessibility is exp(−sum) = Π(1 − o): overlapping occluders are treated as
// independent instead of being counted in full each time (paper §5.2's over-occlusion).
float distant_accumuland(float occlusion, uint accumulate) {
    return accumulate == VKAO_DISTANT_ACCUMULATE_OCCLUSION ? occlusion : -log(max(1.0 - occlusion, 1e-6));
}

#endif
