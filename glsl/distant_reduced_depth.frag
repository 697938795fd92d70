#version 460
// The distant pass at reduced resolution (`--distant-resolution half|quarter`): the depth of
// the receiver each block evaluates (distant_receiver.glsl), as the billboards' depth test
// reads it, in reverse depth (frame.glsl, distant_billboard.glsl). Blocks whose receiver is background
// keep the clear value: 0 (infinitely far) in `depth_reduced`, which no billboard is behind,
// and 1 (the near plane) in `depth_reduced_beyond`, which no billboard is in front of.
#include "distant_constants.glsl"
#include "distant_receiver.glsl"
#include "nd_encoding.glsl"

void main() {
    float depth = nd_depth(texelFetch(nd_layers, distant_receiver_pixel(), 0).xy);
    if (depth <= 0.0) discard;
    gl_FragDepth = reverse_depth(depth);
}
