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

#endif
