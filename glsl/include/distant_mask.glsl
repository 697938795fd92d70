// The distant pass's union of occluders (`--distant-accumulation bitmask`), shared by its
// scatter and gather versions so that both set the same bits: both work in world space from
// the same receiver reconstruction, so scatter ∪ = gather ∪ bit for bit.
#ifndef VKAO_DISTANT_MASK_GLSL
#define VKAO_DISTANT_MASK_GLSL
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "direction_mask.glsl"
#include "distant_occlusion.glsl"

// World-space receiver of a front-layer texel (depth > 0), and its direction frame.
vec3 distant_mask_receiver(ivec2 pixel, uvec2 texel) {
    return (frame.inv_view * vec4(frame_pixel_ray(pixel) * nd_depth(texel), 1.0)).xyz;
}

// The jitter follows the fragment (a block at reduced resolution), not the receiver pixel:
// the lattice stays well spread over the fragments actually evaluated, rather than sampled
// at every s-th pixel (which left block-sized blotches after the upsample).
MaskFrame distant_mask_frame(ivec2 pixel, uvec2 texel) {
    return mask_frame(normalize(mat3(frame.inv_view) * nd_normal(texel)), ivec2(gl_FragCoord.xy));
}

// The bits a surfel blocks in the union: the directions from p that hit the planar patch it
// stands for, tested exactly per direction (scene/surfels.rs): the plane through its centre
// c with unit normal m (toward its front), over the rectangle `rect` along the world axes
// (u, v) across m's dominant axis (xy: the rectangle's centre offset from c, zw: half sizes).
// A wall's surfels are its grid cells, so their patches tile it without gaps seen from any
// angle; the equal-area cones of `cone_mask` leave gaps between neighbours at grazing angles
// (a room's walls came out far too open). A patch ends where its triangles end in the cell,
// so it does not poke through a nearby surface. A coarser level starts where the finer
// level's full cells stop reaching, less its own half-diagonal: the levels overlap (which
// the union does not count twice) rather than leave a gap. The reach is d_far, as for the
// cones; the falloff and the near split do not apply (a partial patch would leave gaps).
// Where a surfel of a coarser level starts to count (0: from its centre, the finest level):
// where the finer level's full cells stop reaching, less this patch's bounding radius.
float surfel_inner_reach(vec4 m, vec4 rect, float d_far) {
    vec2 corner = abs(rect.xy) + rect.zw;
    return m.w > 0.0 ? m.w * d_far - length(corner) : 0.0;
}

// Whether `uv` (relative to the surfel's centre) lies in a quarter of its cell that its
// triangles touch (`SurfelPatch::contains` in scene/surfels.rs).
bool in_occupied_quarter(vec2 uv, uvec4 cell) {
    if ((cell.y & VKAO_SURFEL_FULL_OCCUPANCY) == VKAO_SURFEL_FULL_OCCUPANCY) return true;
    vec2 corner = vec2(uintBitsToFloat(cell.z), uintBitsToFloat(cell.w));
    vec2 quarter = clamp(floor((uv - corner) / (0.25 * uintBitsToFloat(cell.x))), vec2(0.0), vec2(3.0));
    return (cell.y & (1u << uint(quarter.y * 4.0 + quarter.x))) != 0u;
}

// Where a surfel's patch can block anything at p, the cone bounding it: false beyond its
// reach, behind (unless two-sided: then m is turned toward p) or in the plane of its patch,
// or (a coarser level) within the finer level's reach. Else the vector to its centre, its
// squared distance, p's height in front of its plane, and the patch's bounding radius².
bool surfel_reaches(vec3 p, vec4 surfel, inout vec4 m, vec4 rect, uvec4 cell, float d_far, out vec3 to_centre,
                    out float d2, out float in_front, out float bound2) {
    to_centre = surfel.xyz - p;
    d2 = dot(to_centre, to_centre);
    in_front = -dot(m.xyz, to_centre);
    if ((cell.y & VKAO_SURFEL_TWO_SIDED) != 0u && in_front < 0.0) {
        m.xyz = -m.xyz;
        in_front = -in_front;
    }
    vec2 corner = abs(rect.xy) + rect.zw;
    bound2 = dot(corner, corner);
    if (d2 >= d_far * d_far || in_front <= 1e-3 * sqrt(d2)) return false;
    float start = surfel_inner_reach(m, rect, d_far);
    return !(start > 0.0 && d2 < start * start);
}

// Whether an occluder can block anything at p at all: the tests its mask starts with (within
// reach; for a surfel also in front of its patch and beyond the finer level's reach), so the
// scatter pass can discard on them before building the receiver's direction frame.
bool occluder_may_reach(vec3 p, vec4 sphere, vec4 m, vec4 rect, uvec4 cell, float d_far) {
    vec3 to_centre = sphere.xyz - p;
    if (dot(m.xyz, m.xyz) == 0.0) return dot(to_centre, to_centre) < d_far * d_far;
    float d2;
    float in_front;
    float bound2;
    return surfel_reaches(p, sphere, m, rect, cell, d_far, to_centre, d2, in_front, bound2);
}

// Of the `candidates` (the directions inside the patch's bounding cone), those whose ray
// meets the patch, tested exactly per direction.
uvec4 surfel_patch_hits(uvec4 candidates, MaskFrame f, vec3 to_centre, float in_front, vec4 m, vec4 rect, uvec4 cell) {
    // The (u, v) axes: after m's dominant axis in cyclic order, ties to the earlier axis.
    vec3 a = abs(m.xyz);
    int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    int u_axis = (axis + 1) % 3;
    int v_axis = (axis + 2) % 3;
    vec2 lo = rect.xy - rect.zw;
    vec2 hi = rect.xy + rect.zw;
    uvec4 hits = uvec4(0u);
    float sector_angle = 2.0 * VKAO_PI / float(MASK_SECTORS);
    for (int w = 0; w < 4; ++w) {
        uint bits = candidates[w];
        while (bits != 0u) {
            int bit = findLSB(bits);
            bits &= bits - 1u;
            // Direction of bit (ring, sector), as cone_mask lays them out.
            int ring = 2 * w + (bit >= int(MASK_SECTORS) ? 1 : 0);
            int sector = bit & int(MASK_SECTORS - 1u);
            float u = (float(ring) + f.ring_jitter) / float(MASK_RINGS);
            float phi = (float(sector) + fract(f.sector_jitter + float(ring) * MASK_RING_TWIST)) * sector_angle;
            vec3 omega = sqrt(1.0 - u) * f.n + sqrt(u) * (cos(phi) * f.t + sin(phi) * f.b);
            float toward = -dot(omega, m.xyz);
            if (toward <= 0.0) continue;
            // Where the ray meets the patch's plane, relative to c.
            vec3 q = omega * (in_front / toward) - to_centre;
            vec2 uv = vec2(q[u_axis], q[v_axis]);
            if (all(greaterThanEqual(uv, lo)) && all(lessThanEqual(uv, hi)) && in_occupied_quarter(uv, cell)) {
                hits[w] |= 1u << uint(bit);
            }
        }
    }
    return hits;
}

// The bits one sphere (or surfel, unit normal m ≠ 0: its patch) blocks. A sphere's near-split
// and falloff weight w shrinks its cone to sin²α' = w sin²α: above the horizon the cone's cosine-weighted solid angle is cosθ sin²α,
// so its expected occlusion is scaled by w exactly, as in the additive accumulation.
// Both kinds go through one cone_mask (a sphere's cone, or the cone bounding a patch): a
// rasteriser that runs both sides of a branch (lavapipe does) then evaluates it once.
uvec4 distant_sphere_mask(vec3 p, MaskFrame f, vec4 sphere, vec4 m, vec4 rect, uvec4 cell, float d_far, float near,
                          float band, uint falloff) {
    bool surfel = dot(m.xyz, m.xyz) > 0.0;
    vec3 to_centre;
    float d2;
    float in_front;
    float bound2;
    float inv_d;
    float weight;
    float r2;
    bool counts;
    vec3 axis;
    float sin_alpha2;
    if (surfel) {
        counts = surfel_reaches(p, sphere, m, rect, cell, d_far, to_centre, d2, in_front, bound2);
        axis = to_centre * inversesqrt(d2);
        sin_alpha2 = bound2 / d2;
    } else {
        counts = distant_occluder(p, sphere, m, d_far, near, band, falloff, to_centre, inv_d, weight, r2);
        axis = to_centre * inv_d;
        sin_alpha2 = weight * r2 * inv_d * inv_d;
    }
    if (!counts) return uvec4(0u);
    uvec4 cone = cone_mask(f, axis, sin_alpha2);
    if (!surfel) return cone;
    // Candidates: the directions inside the patch's bounding cone (all of them, close to it).
    uvec4 candidates = d2 > bound2 ? cone : uvec4(0xffffffffu);
    return surfel_patch_hits(candidates, f, to_centre, in_front, m, rect, cell);
}

#endif
