// ND-buffer texel encoding (paper §4.1): both layers in one R32G32B32A32_UINT texel per pixel,
// front layer in .xy, back layer in .zw; per layer:
//   x = linear view depth (positive distance along -Z), as float bits; 0 means "no surface"
//   y = view-space unit normal, octahedral-mapped and packed as two snorm16
// One 16-byte fetch gives the image-space pass position and normal of a sample in both layers,
// with full float precision where it matters (depth drives the un-projection).
#ifndef VKAO_ND_ENCODING_GLSL
#define VKAO_ND_ENCODING_GLSL

vec2 oct_wrap(vec2 v) {
    return (1.0 - abs(v.yx)) * vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
}

vec2 oct_encode(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    return n.z >= 0.0 ? n.xy : oct_wrap(n.xy);
}

// The normal's direction before normalisation (|n|₁ = 1), for a test that can take its
// length into account without a square root.
vec3 oct_decode_direction(vec2 e) {
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) n.xy = oct_wrap(n.xy);
    return n;
}

vec3 oct_decode(vec2 e) {
    return normalize(oct_decode_direction(e));
}

uvec2 nd_pack(vec3 normal, float depth) {
    return uvec2(floatBitsToUint(depth), packSnorm2x16(oct_encode(normal)));
}

float nd_depth(uvec2 texel) { return uintBitsToFloat(texel.x); }
vec3 nd_normal(uvec2 texel) { return oct_decode(unpackSnorm2x16(texel.y)); }
vec3 nd_normal_direction(uvec2 texel) { return oct_decode_direction(unpackSnorm2x16(texel.y)); }

#endif
