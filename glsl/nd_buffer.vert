#version 460
// ND-buffer geometry pass (paper §4.1), shared by the front- and back-face layers.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;  // world space, as in the scene file
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_view_normal;
layout(location = 1) out float v_view_depth;

void main() {
    vec4 view_position = frame.view * vec4(in_position, 1.0);
    v_view_normal = mat3(frame.normal_view) * in_normal;
    v_view_depth = -view_position.z;
    gl_Position = frame.proj * view_position;
}
