#version 460
// The ND-buffer's back layer (see nd_back_layer.glsl).
#include "nd_back_layer.glsl"
