#version 460
// The ND-buffer's front layer (see nd_front_layer.glsl).
#include "nd_front_layer.glsl"
