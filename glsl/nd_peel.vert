#version 460
// The peeled layers' geometry pass (src/passes/nd_peel.rs): the ND vertex shader's transform
// with the linear depth as its only output, since the peeled layers keep no normal (an output
// no fragment shader reads draws a validation warning once the compiler has dropped the
// unused input).
#include "layer_vertex.glsl"

layout(location = 0) out float v_view_depth;

void main() {
    v_view_depth = -transform_layer_vertex().z;
}
