#version 460
// Front layer: the nearest surface, whichever way it faces. For closed meshes that is always a
// front face (they are drawn with back faces culled); an open sheet (a single-sided wall, a
// folded card) is drawn without culling and is also seen from behind, as the reference tracer
// sees it, with its normal turned toward the camera. Also writes albedo for the combine pass.
#include "nd_layer.glsl"

layout(push_constant) uniform Draw {
    vec4 albedo;  // per object, linear RGB
} draw;

layout(location = 1) out vec4 out_albedo;

void main() {
    out_nd = uvec4(nd_texel_oriented(gl_FrontFacing ? 1.0 : -1.0), 0u, 0u);
    out_albedo = vec4(draw.albedo.rgb, 1.0);
}
