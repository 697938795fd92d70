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
};

// Sample count from depth: using more samples than the disc has pixels would only fetch the
// same pixels again, so m = min(ceil(πR²), max_samples).
SearchDisc search_disc(float depth) {
    SearchDisc disc;
    disc.radius_px = params.r_far * params.pixel_focal / depth;
    float disc_pixels = TAPS_PI * disc.radius_px * disc.radius_px;
    disc.samples = uint(min(ceil(disc_pixels), float(params.max_samples)));
    disc.pixels_per_sample = disc_pixels / float(max(disc.samples, 1u));
    return disc;
}

// Pixel of sample i and the pixels it stands for (the pattern is radius-uniform, so a sample at
// offset radius |o| stands for 2|o| even shares). Returns false when it falls off the image.
bool sample_tap(ivec2 pixel, uint i, SearchDisc disc, out ivec2 q, out float sample_pixels) {
    vec2 unit_offset = texelFetch(sampling_pattern, ivec2(i, 0), 0).xy;
    q = pixel + ivec2(round(unit_offset * disc.radius_px));
    sample_pixels = disc.pixels_per_sample * 2.0 * length(unit_offset);
    return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, ivec2(frame.viewport.xy)));
}

#endif
