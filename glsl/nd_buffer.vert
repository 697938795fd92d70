#version 460
// ND-buffer geometry pass (paper §4.1), shared by the front- and back-face layers.
#include "layer_vertex.glsl"

layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_view_normal;
layout(location = 1) out float v_view_depth;

void main() {
    v_view_depth = -transform_layer_vertex().z;
    v_view_normal = mat3(frame.normal_view) * in_normal;
}
