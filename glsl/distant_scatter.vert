#version 460
// Distant-occluder scatter (paper §5.1), summed occlusion: the billboard of one sphere's
// sphere of influence (see distant_billboard.glsl); the fragments work in view space.
#include "distant_billboard.glsl"

layout(location = 0) flat out vec4 v_sphere;  // view-space centre, radius
layout(location = 1) flat out vec4 v_facing;  // view-space surfel normal (xyz), its inner reach (w)

void main() {
    vec4 sphere = spheres[gl_InstanceIndex];
    vec3 c = (frame.view * vec4(sphere.xyz, 1.0)).xyz;
    v_sphere = vec4(c, sphere.w);
    vec4 m = facing[gl_InstanceIndex];
    v_facing = vec4(mat3(frame.view) * m.xyz, m.w);
    gl_Position = billboard_position(vec4(c, sphere.w * params.inv_sqrt_epsilon), v_facing.xyz);
}
