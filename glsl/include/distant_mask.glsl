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
// where the finer level's surfels in its cell stop reaching (m.w of its own reach: its d_far
// from its own radius, not from `surfel_reach_radius`, as scene/occluders.rs computes m.w),
// less this patch's bounding radius. `d_far`: its reach (mask_reach).
float surfel_inner_reach(vec4 surfel, vec4 m, vec4 rect, uvec4 cell, float d_far) {
    vec2 corner = abs(rect.xy) + rect.zw;
    float own_reach = d_far * surfel.w / surfel_reach_radius(surfel, cell);
    return m.w > 0.0 ? m.w * own_reach - length(corner) : 0.0;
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
// reach, behind (unless two-sided: then m is turned toward p) or within the margin of the
// plane of its patch (`near_surfel_plane`; `depth`: p's linear depth),
// or (a coarser level) within the finer level's reach. Else the vector to its centre, its
// squared distance, p's height in front of its plane, and the patch's bounding radius².
bool surfel_reaches(vec3 p, float depth, vec4 surfel, inout vec4 m, vec4 rect, uvec4 cell, float d_far, out vec3 to_centre,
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
    if (d2 >= d_far * d_far || near_surfel_plane(in_front, d2, depth)) return false;
    float start = surfel_inner_reach(surfel, m, rect, cell, d_far);
    return !(start > 0.0 && d2 < start * start);
}

// Whether an occluder can block anything at p at all: the tests its mask starts with (within
// reach; for a surfel also in front of its patch and beyond the finer level's reach), so the
// scatter pass can return early on them, before building the receiver's direction frame.
bool occluder_may_reach(vec3 p, float depth, vec4 sphere, vec4 m, vec4 rect, uvec4 cell, float d_far) {
    vec3 to_centre = sphere.xyz - p;
    if (dot(m.xyz, m.xyz) == 0.0) return dot(to_centre, to_centre) < d_far * d_far;
    float d2;
    float in_front;
    float bound2;
    return surfel_reaches(p, depth, sphere, m, rect, cell, d_far, to_centre, d2, in_front, bound2);
}

// One sector's turn of the azimuth, 2π / MASK_SECTORS, as (cos, sin).
const float SECTOR_ANGLE = 2.0 * VKAO_PI / float(MASK_SECTORS);
const vec2 SECTOR_STEP = vec2(cos(SECTOR_ANGLE), sin(SECTOR_ANGLE));

// Of the `candidates` (the directions inside the patch's bounding cone), those whose ray
// meets the patch, tested exactly per direction. Ring by ring (only the rings that hold
// candidates): the ring's polar angle and azimuth offset give one cos/sin pair, and each
// direction's azimuth is that offset turned by its sector's start (a table), so a candidate
// costs a few multiply-adds rather than a cos and a sin. Directions are taken in the patch's
// own coordinates: how fast they close in on its plane (along −m) and their components along
// its (u, v) axes.
uvec4 surfel_patch_hits(uvec4 candidates, MaskFrame f, vec3 to_centre, float in_front, vec4 m, vec4 rect, uvec4 cell) {
    // The (u, v) axes: after m's dominant axis in cyclic order, ties to the earlier axis.
    vec3 a = abs(m.xyz);
    int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    vec3 e_u = vec3(equal(ivec3(0, 1, 2), ivec3((axis + 1) % 3)));
    vec3 e_v = vec3(equal(ivec3(0, 1, 2), ivec3((axis + 2) % 3)));
    vec3 n_patch = vec3(-dot(f.n, m.xyz), dot(f.n, e_u), dot(f.n, e_v));
    vec3 t_patch = vec3(-dot(f.t, m.xyz), dot(f.t, e_u), dot(f.t, e_v));
    vec3 b_patch = vec3(-dot(f.b, m.xyz), dot(f.b, e_u), dot(f.b, e_v));
    vec2 centre_uv = vec2(dot(to_centre, e_u), dot(to_centre, e_v));
    vec2 lo = rect.xy - rect.zw;
    vec2 hi = rect.xy + rect.zw;
    // The rings that hold candidates (two 16-sector rings per word).
    int first_ring = int(MASK_RINGS);
    int last_ring = -1;
    for (int w = 3; w >= 0; --w) {
        if (candidates[w] != 0u) first_ring = 2 * w + ((candidates[w] & 0xffffu) == 0u ? 1 : 0);
    }
    for (int w = 0; w < 4; ++w) {
        if (candidates[w] != 0u) last_ring = 2 * w + ((candidates[w] >> 16u) != 0u ? 1 : 0);
    }
    uvec4 hits = uvec4(0u);
    for (int ring = first_ring; ring <= last_ring; ++ring) {
        uint shift = MASK_SECTORS * uint(ring & 1);
        uint bits = (candidates[ring >> 1] >> shift) & ((1u << MASK_SECTORS) - 1u);
        // Direction of bit (ring, sector), as cone_mask lays them out.
        float u = (float(ring) + f.ring_jitter) / float(MASK_RINGS);
        float offset = fract(f.sector_jitter + float(ring) * MASK_RING_TWIST) * SECTOR_ANGLE;
        vec3 along_n = sqrt(1.0 - u) * n_patch;
        vec3 along_t = sqrt(u) * t_patch;
        vec3 along_b = sqrt(u) * b_patch;
        // A ring's candidates are one run of sectors (cone_mask), the whole ring close to the
        // patch: walk it from its first sector (a set bit whose predecessor is clear), turning
        // the azimuth by one sector per step.
        uint before = ((bits << 1u) | (bits >> (MASK_SECTORS - 1u))) & ((1u << MASK_SECTORS) - 1u);
        uint run_starts = bits & ~before;
        int first = run_starts != 0u ? findLSB(run_starts) : 0;
        int count = bitCount(bits);
        float angle = float(first) * SECTOR_ANGLE + offset;
        vec2 azimuth = vec2(cos(angle), sin(angle));
        uint ring_hits = 0u;  // this ring's, placed in the mask once after its candidates
        for (int step = 0; step < count; ++step) {
            vec3 omega = along_n + azimuth.x * along_t + azimuth.y * along_b;  // (toward, u, v)
            // Where the ray meets the patch's plane, relative to c.
            vec2 uv = omega.yz * (in_front / omega.x) - centre_uv;
            if (omega.x > 0.0 && all(greaterThanEqual(uv, lo)) && all(lessThanEqual(uv, hi)) && in_occupied_quarter(uv, cell)) {
                ring_hits |= 1u << (uint(first + step) & (MASK_SECTORS - 1u));
            }
            azimuth = vec2(azimuth.x * SECTOR_STEP.x - azimuth.y * SECTOR_STEP.y, azimuth.y * SECTOR_STEP.x + azimuth.x * SECTOR_STEP.y);
        }
        hits[ring >> 1] |= ring_hits << shift;
    }
    return hits;
}

// The bits one sphere (or surfel, unit normal m ≠ 0: its patch) blocks. A sphere's near-split,
// skin and falloff weight w shrinks its cone to sin²α' = w sin²α: above the horizon the cone's cosine-weighted solid angle is cosθ sin²α,
// so its expected occlusion is scaled by w exactly, as in the additive accumulation.
// Both kinds go through one cone_mask (a sphere's cone, or the cone bounding a patch): a
// rasteriser that runs both sides of a branch (lavapipe does) then evaluates it once.
uvec4 distant_sphere_mask(vec3 p, float depth, MaskFrame f, vec4 sphere, vec4 m, vec4 rect, uvec4 cell, float d_far, float near,
                          float band, uint falloff, float skin) {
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
        counts = surfel_reaches(p, depth, sphere, m, rect, cell, d_far, to_centre, d2, in_front, bound2);
        // Close to the patch (within its bounding sphere) no cone around its centre bounds
        // it: then the candidates are the directions toward its plane, the half-space
        // around −m (a 90° cone).
        bool close = d2 <= bound2;
        axis = close ? -m.xyz : to_centre * inversesqrt(d2);
        sin_alpha2 = close ? 1.0 : bound2 / d2;
    } else {
        counts = distant_occluder(p, depth, sphere, m, d_far, near, band, falloff, skin, to_centre, inv_d, weight, r2);
        axis = to_centre * inv_d;
        sin_alpha2 = weight * r2 * inv_d * inv_d;
    }
    if (!counts) return uvec4(0u);
    uvec4 cone = cone_mask(f, axis, sin_alpha2);
    if (!surfel) return cone;
    // Candidates: the directions inside the patch's bounding cone (or toward its plane).
    return surfel_patch_hits(cone, f, to_centre, in_front, m, rect, cell);
}

#endif
