// Where the image-space pass samples (paper §4.2), shared with its fetch-only probe so both make
// exactly the same texture taps. Requires frame.glsl and the including shader's push constants
// `params` (r_far, pixel_focal, max_samples) and the `sampling_pattern` sampler.
#ifndef VKAO_IMAGE_SPACE_TAPS_GLSL
#define VKAO_IMAGE_SPACE_TAPS_GLSL

const float TAPS_PI = 3.14159265358979;

struct SearchDisc {
    float radius_px;          // projection of r_far at the receiver's depth
    uint samples;             // m: how many pattern offsets this pixel uses
    float pixels_per_sample;  // an even share of the disc's pixels
    vec2 rotation;            // (cos, sin) of this pixel's rotation of the pattern
    float radius_shift;       // this pixel's toroidal shift of the offsets' radii, in [0, 1)
};

// Interleaved gradient noise (Jimenez 2014): a per-pixel value in [0, 1) whose 3×3
// neighbourhoods are spread evenly, so a small blur averages many decorrelated patterns.
float gradient_noise(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

// 4×4 ordered (Bayer) index in [0, 16): every 4×4 block holds each value once.
const uint BAYER4[16] = uint[16](0u, 8u, 2u, 10u, 12u, 4u, 14u, 6u, 3u, 11u, 1u, 9u, 15u, 7u, 13u, 5u);
uint bayer4(ivec2 pixel) {
    return BAYER4[(uint(pixel.y) & 3u) * 4u + (uint(pixel.x) & 3u)];
}

// Decorrelation of the shared pattern (`fixed` keeps the paper's one pattern for every pixel):
// each pixel rotates the offsets and shifts their radii. The pattern is radius-uniform, so a
// toroidal shift of the radius keeps it radius-uniform and the area weights stay right.
void decorrelate(ivec2 pixel, inout SearchDisc disc) {
    disc.rotation = vec2(1.0, 0.0);
    disc.radius_shift = 0.0;
    float angle = 0.0;
    if (params.pattern == VKAO_PATTERN_ROTATED) {
        angle = gradient_noise(vec2(pixel)) * 6.28318530718;
        disc.radius_shift = gradient_noise(vec2(pixel) + vec2(47.0, 17.0));
    } else if (params.pattern == VKAO_PATTERN_INTERLEAVED) {
        uint index = bayer4(pixel);
        angle = (float(index) + 0.5) * (6.28318530718 / 16.0);
        disc.radius_shift = float((index * 7u) & 15u) / 16.0;
    }
    disc.rotation = vec2(cos(angle), sin(angle));
}

// Sample count from depth: using more samples than the disc has pixels would only fetch the
// same pixels again, so m = min(ceil(πR²), max_samples).
SearchDisc search_disc(float depth, ivec2 pixel) {
    SearchDisc disc;
    disc.radius_px = frame_disc_radius_px(params.r_far * params.pixel_focal / depth, pixel);
    float disc_pixels = TAPS_PI * disc.radius_px * disc.radius_px;
    disc.samples = uint(min(ceil(disc_pixels), float(params.max_samples)));
    disc.pixels_per_sample = disc_pixels / float(max(disc.samples, 1u));
    disc.rotation = vec2(1.0, 0.0);
    disc.radius_shift = 0.0;
    return disc;
}

// Pixel of sample i and the pixels it stands for (the pattern is radius-uniform, so a sample at
// offset radius |o| stands for 2|o| even shares). Returns false when it falls off the image.
bool sample_tap(ivec2 pixel, uint i, SearchDisc disc, out ivec2 q, out float sample_pixels) {
    vec2 unit_offset = texelFetch(sampling_pattern, ivec2(i, 0), 0).xy;
    if (params.pattern != VKAO_PATTERN_FIXED) {
        // Rotate, then rescale the radius r to fract(r + shift): one inverse square root.
        float r2 = max(dot(unit_offset, unit_offset), 1e-12);
        float inv_radius = inversesqrt(r2);
        vec2 rotated = vec2(unit_offset.x * disc.rotation.x - unit_offset.y * disc.rotation.y,
                            unit_offset.x * disc.rotation.y + unit_offset.y * disc.rotation.x);
        unit_offset = rotated * (fract(r2 * inv_radius + disc.radius_shift) * inv_radius);
    }
    q = pixel + ivec2(round(unit_offset * disc.radius_px));
    sample_pixels = disc.pixels_per_sample * 2.0 * length(unit_offset);
    return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, ivec2(frame.viewport.xy)));
}

#endif
