// A receiver's visibility bitmask (paper §8.2): K = RINGS × SECTORS cosine-distributed
// directions of its hemisphere, one bit each; an occluder sets the bits of the directions it
// blocks and occluders merge with OR, so a sphere hidden behind another (inside its cone)
// adds nothing. Occlusion = popcount / K. Mirrors src/direction_mask.rs (tested there against
// a direct per-direction test and the closed form).
//
// Directions (Malley's method): cell (ring i, sector j) of the unit square maps to
//   u = (i + ξ_u) / RINGS,  φ = 2π (j + ξ_v,i) / SECTORS,  sinβ = √u, cosβ = √(1 − u)
// (β from the normal). A pixel's jitter ξ moves every direction within its cell, so each bit
// is a uniformly placed sample of its cell and E[popcount] = K × the cosine-weighted solid
// angle of the union of occluders: unbiased however small a cone is. The jitter varies from
// pixel to pixel (low-discrepancy), so the denoise pass averages neighbouring estimates.
//
// Cone → bits, per ring rather than per direction: a ring's directions lie at one polar angle
// β, so the cone (axis at θ_c, φ_c; half-angle α) covers the azimuths |φ − φ_c| ≤ h with
//   cos h = (cosα − cosβ cosθ_c) / (sinβ sinθ_c),
// one contiguous run of sectors, set with a shift and a rotate. Rings the cone cannot reach
// (outside θ_c ± α) are skipped, so a small distant sphere costs one or two rings.
#ifndef VKAO_DIRECTION_MASK_GLSL
#define VKAO_DIRECTION_MASK_GLSL
#include "fast_math.glsl"
#include "vkao_interface.glsl"

// Packing: two 16-sector rings per 32-bit word, 8 rings in a uvec4 (asserted in
// src/direction_mask.rs, where the sizes are checked at compile time).
const uint MASK_RINGS = VKAO_MASK_RINGS;
const uint MASK_SECTORS = VKAO_MASK_SECTORS;
const float MASK_DIRECTIONS = float(VKAO_MASK_RINGS * VKAO_MASK_SECTORS);
// Each ring's sectors are offset by the golden ratio's fraction from the previous ring's.
const float MASK_RING_TWIST = 0.618033989;

struct MaskFrame {
    vec3 t;
    vec3 b;
    vec3 n;
    float ring_jitter;    // ξ_u in [0, 1)
    float sector_jitter;  // ξ_v in [0, 1) (ring 0; later rings add MASK_RING_TWIST)
};

// Per-pixel jitter: two R2-style rank-1 lattices over the pixel grid (Roberts 2018), in 32-bit
// fixed point so every shader computes the same bits: neighbouring pixels get well-spread values.
vec2 mask_jitter(ivec2 pixel) {
    uvec2 q = uvec2(pixel);
    uint u = q.x * 3242174889u + q.y * 2447445413u;
    uint v = q.x * 2447445413u + q.y * 1772655621u + 2654435769u;
    return vec2(uvec2(u, v) >> 8u) * (1.0 / 16777216.0);
}

// Orthonormal frame around the unit normal n (Duff et al. 2017, branchless).
MaskFrame mask_frame(vec3 n, ivec2 pixel) {
    MaskFrame f;
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    f.t = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    f.b = vec3(b, s + n.y * n.y * a, -n.y);
    f.n = n;
    vec2 jitter = mask_jitter(pixel);
    f.ring_jitter = jitter.x;
    f.sector_jitter = jitter.y;
    return f;
}

// `count` consecutive sectors of a ring starting at sector `first` (any integer), wrapping.
uint sector_run(int first, int count) {
    if (count <= 0) return 0u;
    if (count >= int(MASK_SECTORS)) return (1u << MASK_SECTORS) - 1u;
    uint run = (1u << uint(count)) - 1u;
    uint shift = uint(first) & (MASK_SECTORS - 1u);
    return ((run << shift) | (run >> (MASK_SECTORS - shift))) & ((1u << MASK_SECTORS) - 1u);
}

// The directions blocked by a cone of unit axis `axis` and sin²(half-angle) `sin_alpha2`.
uvec4 cone_mask(MaskFrame f, vec3 axis, float sin_alpha2) {
    uvec4 mask = uvec4(0u);
    float z = dot(axis, f.n);
    float sin_alpha = sqrt(sin_alpha2);
    if (z <= -sin_alpha) return mask;  // wholly below the horizon
    float cos_alpha = sqrt(max(1.0 - sin_alpha2, 0.0));
    float x = dot(axis, f.t);
    float y = dot(axis, f.b);
    float sin_theta = sqrt(max(1.0 - z * z, 0.0));
    // Rings the cone can reach: polar angles θ_c − α ..  θ_c + α, as u = sin²β.
    float cos_near = z * cos_alpha + sin_theta * sin_alpha;  // cos(θ_c − α)
    float cos_far = z * cos_alpha - sin_theta * sin_alpha;   // cos(θ_c + α)
    float u_min = z >= cos_alpha ? 0.0 : 1.0 - cos_near * cos_near;
    float u_max = cos_far <= 0.0 ? 1.0 : 1.0 - cos_far * cos_far;
    float rings = float(MASK_RINGS);
    int first_ring = max(int(ceil(u_min * rings - f.ring_jitter - 1e-3)), 0);
    int last_ring = min(int(floor(u_max * rings - f.ring_jitter + 1e-3)), int(MASK_RINGS) - 1);
    float sectors_per_radian = float(MASK_SECTORS) / (2.0 * VKAO_PI);
    float axis_sector = fast_atan2(y, x) * sectors_per_radian;
    for (int i = first_ring; i <= last_ring; ++i) {
        float u = (float(i) + f.ring_jitter) / rings;
        float cos_beta = sqrt(1.0 - u);
        float reach = sqrt(u) * sin_theta;
        float need = cos_alpha - cos_beta * z;
        uint bits;
        if (need <= -reach) {
            bits = (1u << MASK_SECTORS) - 1u;  // the whole ring
        } else if (need >= reach) {
            bits = 0u;
        } else {
            float half_width = fast_acos(need / reach) * sectors_per_radian;
            float offset = fract(f.sector_jitter + float(i) * MASK_RING_TWIST);
            int first = int(ceil(axis_sector - half_width - offset));
            int last = int(floor(axis_sector + half_width - offset));
            bits = sector_run(first, last - first + 1);
        }
        mask[i >> 1] |= bits << (MASK_SECTORS * uint(i & 1));  // two rings per word
    }
    return mask;
}

float mask_occlusion(uvec4 mask) {
    uvec4 counts = uvec4(bitCount(mask));
    return float(counts.x + counts.y + counts.z + counts.w) / MASK_DIRECTIONS;
}

#endif
