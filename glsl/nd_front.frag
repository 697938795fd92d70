#version 460
// Front layer: nearest front faces (back faces culled). Also writes albedo for the combine pass.
#include "nd_layer.glsl"

layout(push_constant) uniform Draw {
    vec4 albedo;  // per object, linear RGB
} draw;

layout(location = 1) out vec4 out_albedo;

void main() {
    out_nd = uvec4(nd_texel(), 0u, 0u);
    out_albedo = vec4(draw.albedo.rgb, 1.0);
}
