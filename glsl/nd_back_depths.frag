#version 460
// The back layer, also writing its depth into nd_depths (`--gtao-peel on`).
#define VKAO_ND_DEPTHS
#include "nd_back_layer.glsl"
