// Polynomial inverse trigonometric functions, shared by the passes that would otherwise take
// the built-in ones per sample (sphere occlusion, GTAO's tap angles, the direction mask's
// cones): on a software rasteriser the built-ins cost a large share of those passes.
// Mirrored in src/occlusion.rs, where their errors are tested.
#ifndef VKAO_FAST_MATH_GLSL
#define VKAO_FAST_MATH_GLSL

const float VKAO_PI = 3.14159265358979;

// acos(x) for x in [−1, 1] (Abramowitz & Stegun 4.4.45, within 6.7e-5 rad).
float fast_acos(float x) {
    float ax = abs(x);
    float r = sqrt(1.0 - ax) * (1.5707288 + ax * (-0.2121144 + ax * (0.0742610 - 0.0187293 * ax)));
    return x >= 0.0 ? r : VKAO_PI - r;
}

// atan(t) for t in [0, 1] (Abramowitz & Stegun 4.4.49, within 1e-5 rad).
float fast_atan_unit(float t) {
    float t2 = t * t;
    return t * (0.9998660 + t2 * (-0.3302995 + t2 * (0.1801410 + t2 * (-0.0851330 + t2 * 0.0208351))));
}

// atan(x) for x ≥ 0: reflected above 1.
float fast_atan_nonnegative(float x) {
    float a = fast_atan_unit(x > 1.0 ? 1.0 / x : x);
    return x > 1.0 ? 0.5 * VKAO_PI - a : a;
}

// atan(y, x) in [−π, π] (0 at the origin), to within 1e-5 rad, reflected into every octant:
// on lavapipe it measured 3–4% faster than the built-in in GTAO and in the distant pass.
float fast_atan2(float y, float x) {
    float ax = abs(x);
    float ay = abs(y);
    float a = fast_atan_unit(min(ax, ay) / max(max(ax, ay), 1e-30));
    a = ay > ax ? 0.5 * VKAO_PI - a : a;
    a = x < 0.0 ? VKAO_PI - a : a;
    return y < 0.0 ? -a : a;
}

// Two fast_atan2 at once, (atan(y.x, x.x), atan(y.y, x.y)), with one division for both (the
// slowest instruction of each on a SIMD rasteriser): 1/(m₀·m₁) gives both ratios. The
// magnitudes are clamped at 1e-18 so that the product stays a normal float.
vec2 fast_atan2_pair(vec2 y, vec2 x) {
    vec2 ax = abs(x);
    vec2 ay = abs(y);
    vec2 smaller = min(ax, ay);
    vec2 larger = max(max(ax, ay), vec2(1e-18));
    float inv_product = 1.0 / (larger.x * larger.y);
    vec2 t = min(smaller * larger.yx * inv_product, vec2(1.0));
    vec2 a = vec2(fast_atan_unit(t.x), fast_atan_unit(t.y));
    a = mix(a, 0.5 * VKAO_PI - a, greaterThan(ay, ax));
    a = mix(a, VKAO_PI - a, lessThan(x, vec2(0.0)));
    return mix(a, -a, lessThan(y, vec2(0.0)));
}

#endif
