#version 460
// One triangle that covers the whole viewport (no vertex buffer): the deferred passes run their
// fragment shader once per pixel (paper §4.2 uses a full-screen quad; a triangle avoids the
// diagonal seam where a quad's two triangles would shade some pixels twice).
void main() {
    vec2 corner = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    // At the far plane (depth 1): a pass that tests the front layer's depth buffer with GREATER
    // shades only pixels where a surface was drawn (COVERAGE_TEST in src/passes/fullscreen.rs).
    gl_Position = vec4(corner * 2.0 - 1.0, 1.0, 1.0);
}
