#version 460
// The peeled layers' geometry pass (src/passes/nd_peel.rs): the ND vertex shader's transform
// (nd_buffer.vert) with the linear depth as its only output, since the peeled layers keep no
// normal (an output no fragment shader reads draws a validation warning once the compiler
// has dropped the unused input).
#include "frame.glsl"

layout(location = 0) in vec3 in_position;  // world space, as in the scene file

layout(location = 0) out float v_view_depth;

void main() {
    vec4 view_position = frame.view * vec4(in_position, 1.0);
    v_view_depth = -view_position.z;
    gl_Position = frame.proj * view_position;
}
