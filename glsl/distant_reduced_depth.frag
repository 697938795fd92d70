#version 460
// The distant pass at reduced resolution (`--distant-resolution half|quarter`): the depth of
// the receiver each block evaluates (distant_receiver.glsl), as the billboards' depth test
// reads it. 1 (the far plane) where the block's receiver is background, so no billboard
// passes there; the billboards sit at their influence's far side, clamped below 1.
#include "distant_constants.glsl"
#include "distant_receiver.glsl"
#include "nd_encoding.glsl"

void main() {
    float depth = nd_depth(texelFetch(nd_layers, distant_receiver_pixel(), 0).xy);
    // The projection of view z = −depth, as billboard_position computes its own depth.
    gl_FragDepth = depth > 0.0 ? (frame.proj[2][2] * -depth + frame.proj[3][2]) / depth : 1.0;
}
