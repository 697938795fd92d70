#version 460
// Image-space ambient occlusion (paper §4); the pass is in include/image_space_pass.glsl.
#include "image_space_pass.glsl"
