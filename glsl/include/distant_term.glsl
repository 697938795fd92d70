// What `ao_distant` holds, read back as occlusion: the accumulated occlusion (sum, the union's
// resolved popcount), or with the product an optical depth −log(accessibility). Shared by the
// combine pass and the viewer's display, so both read the term the same way.
#ifndef VKAO_DISTANT_TERM_GLSL
#define VKAO_DISTANT_TERM_GLSL

float distant_term_occlusion(float value, bool optical_depth) {
    return optical_depth ? 1.0 - exp(-max(value, 0.0)) : clamp(value, 0.0, 1.0);
}

#endif
