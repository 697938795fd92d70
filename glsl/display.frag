#version 460
// The viewer's display pass (`vkao view`): shows one of the frame's targets as the picture and
// draws the text panel over it. It only reads what the renderer's passes wrote; the greys are
// the values the output files hold (ao.png is accessibility written as is, final.png the
// combine pass's sRGB bytes), so a screenshot of a view compares directly with those files.
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "distant_term.glsl"
#include "vkao_interface.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_ND_LAYERS) uniform usampler2D nd_layers;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_AO_LOCAL) uniform sampler2D ao_local;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_AO_LOCAL_RAW) uniform sampler2D ao_local_raw;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_AO_DISTANT) uniform sampler2D ao_distant;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_AO_COMBINED) uniform sampler2D ao_combined;
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_FINAL) uniform sampler2D final_color;
// 8×8 glyphs of ASCII 0..127, two 32-bit words per glyph (rows 0–3, 4–7), bit 0 = leftmost.
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_FONT, std430) readonly buffer Font { uint glyph_rows[]; } font;
// The panel: `columns × rows` character codes, row-major; 0 is an empty cell (no backdrop).
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_DISPLAY_TEXT, std430) readonly buffer Text { uint cells[]; } text;

// Mirrors `DisplayConstants` in src/passes/display.rs.
layout(push_constant) uniform DisplayConstants {
    uint view;                // VKAO_VIEW_*
    uint distant_optical_depth;  // ao_distant holds -log(accessibility) (multiplicative accumulation)
    uint columns;             // text grid; 0 hides the panel
    uint rows;
    uint scale;               // screen pixels per glyph pixel
    uint highlight_row;       // drawn inverted (the selected control); ~0u for none
    uint pad0;
    uint pad1;
} params;

vec3 picture(ivec2 pixel) {
    uvec4 texel = texelFetch(nd_layers, pixel, 0);
    switch (params.view) {
    case VKAO_VIEW_FINAL: return texelFetch(final_color, pixel, 0).rgb;
    case VKAO_VIEW_AO: return vec3(texelFetch(ao_combined, pixel, 0).r);
    case VKAO_VIEW_AO_LOCAL: return vec3(texelFetch(ao_local, pixel, 0).r);
    case VKAO_VIEW_AO_LOCAL_RAW: return vec3(texelFetch(ao_local_raw, pixel, 0).r);
    case VKAO_VIEW_AO_DISTANT:
        return vec3(1.0 - distant_term_occlusion(texelFetch(ao_distant, pixel, 0).r, params.distant_optical_depth != 0u));
    case VKAO_VIEW_NORMALS:
        return nd_depth(texel.xy) > 0.0 ? nd_normal(texel.xy) * 0.5 + 0.5 : vec3(0.0);
    default: {
        // Depth of the front (VIEW_DEPTH) or back layer: near white, far black, no surface black.
        float depth = nd_depth(params.view == VKAO_VIEW_DEPTH ? texel.xy : texel.zw);
        float near = frame.clip.x, far = frame.clip.y;
        return depth > 0.0 ? vec3(1.0 - clamp((depth - near) / (far - near), 0.0, 1.0)) : vec3(0.0);
    }
    }
}

// The panel's cover of `pixel`: x = 1 inside a non-empty cell, y = 1 where its glyph is set.
vec2 panel(ivec2 pixel) {
    if (params.columns == 0u) return vec2(0.0);
    uvec2 cell_px = uvec2(pixel) / params.scale;
    uvec2 cell = cell_px / 8u;
    if (cell.x >= params.columns || cell.y >= params.rows) return vec2(0.0);
    uint code = text.cells[cell.y * params.columns + cell.x];
    if (code == 0u) return vec2(0.0);
    uvec2 bit = cell_px % 8u;
    uint word = font.glyph_rows[(code & 127u) * 2u + bit.y / 4u];
    uint row_bits = (word >> ((bit.y % 4u) * 8u)) & 0xffu;
    bool set = ((row_bits >> bit.x) & 1u) != 0u;
    if (cell.y == params.highlight_row) set = !set;
    return vec2(1.0, set ? 1.0 : 0.0);
}

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    // The view is the picture; the targets hold it at frame.visible (inside the guard band).
    vec3 color = picture(pixel + frame.visible.xy);
    vec2 cover = panel(pixel);
    // A translucent backdrop behind each line keeps the text readable on any picture.
    color = mix(color, mix(color * 0.25, vec3(1.0), cover.y), cover.x);
    out_color = vec4(color, 1.0);
}
