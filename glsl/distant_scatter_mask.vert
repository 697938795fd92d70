#version 460
// Distant-occluder scatter, union of occluders: the same billboards as distant_scatter.vert;
// the fragments work in world space (as the gather version does, so both set the same bits).
#include "distant_billboard.glsl"

layout(location = 0) flat out vec4 v_world_sphere;  // as stored: world centre, radius
layout(location = 1) flat out vec4 v_world_facing;  // a surfel's normal, zero for a sphere
layout(location = 2) flat out vec4 v_rect;         // a surfel's patch rectangle
layout(location = 3) flat out uvec4 v_cell;        // and its cell's occupancy

void main() {
    vec4 sphere = spheres[gl_InstanceIndex];
    v_world_sphere = sphere;
    v_world_facing = facing[gl_InstanceIndex];
    v_rect = patches[gl_InstanceIndex].rect;
    v_cell = patches[gl_InstanceIndex].cell;
    vec3 c = (frame.view * vec4(sphere.xyz, 1.0)).xyz;
    // A two-sided patch (an open sheet's) reaches to both sides: no half-space bound.
    bool two_sided = (v_cell.y & VKAO_SURFEL_TWO_SIDED) != 0u;
    vec3 half_normal = two_sided ? vec3(0.0) : mat3(frame.view) * v_world_facing.xyz;
    gl_Position = billboard_position(vec4(c, mask_reach(sphere, v_world_facing, v_cell)), half_normal);
}
