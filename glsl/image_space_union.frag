#version 460
// Image-space ambient occlusion (paper §4) that also writes its samples' cones into the
// receiver's visibility bitmask (`--combine union`, paper §8.2).
#define IMAGE_SPACE_UNION
#include "image_space_pass.glsl"
