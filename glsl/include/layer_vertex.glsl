// The transform of the ND layers' vertex shaders (nd_buffer.vert, nd_peel.vert): a scene vertex
// to clip space, and its linear view depth, which the layers store.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;  // world space, as in the scene file

// Sets gl_Position; returns the view position (its -z is the linear depth).
vec4 transform_layer_vertex() {
    vec4 view_position = frame.view * vec4(in_position, 1.0);
    gl_Position = frame.proj * view_position;
    return view_position;
}
