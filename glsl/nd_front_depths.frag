#version 460
// The front layer, also writing its depth into nd_depths (`--gtao-peel on`).
#define VKAO_ND_DEPTHS
#include "nd_front_layer.glsl"
