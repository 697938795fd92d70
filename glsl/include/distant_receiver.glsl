// Which receiver a fragment of the distant pass evaluates. At full resolution its own pixel;
// at reduced resolution (`--distant-resolution half|quarter`) the pass rasterises into the
// top-left 1/s of its target and each fragment stands for an s×s block of pixels, evaluated
// at the block's centre pixel (the upsample pass reads the same pixel's ND texel back).
#ifndef VKAO_DISTANT_RECEIVER_GLSL
#define VKAO_DISTANT_RECEIVER_GLSL
#include "frame.glsl"
#include "distant_constants.glsl"
#include "reduced_resolution.glsl"

ivec2 distant_receiver_pixel() {
    return block_centre_pixel(ivec2(gl_FragCoord.xy), int(params.downsample));
}

#endif
