#version 450
// The output pass over the listed tiles only (one fused full-resolution layer, no blending,
// every channel of the engine's format written): instance i draws the i-th listed tile (a
// per-instance attribute read from the tile list, bound as a vertex buffer) as two triangles
// (clipped at the image's edge by the viewport). The render pass cleared the image to
// 1 (loadOp CLEAR), which is the output of every tile the classification left out (their AO is
// 1, and 1 to any power is 1), so a frame that is mostly sky writes mostly by the clear.
layout(location = 0) in uint a_tile; // x | y << 10 | slice << 20, in 32x32 tiles

// Same layout as OutputPush in src/passes/output.rs.
layout(push_constant) uniform Push {
    float pow_intensity;
    uint width;
    uint height;
} pc;

void main() {
    uint t = a_tile;
    // The quad's corners for vertices 0..5: (0,0) (1,0) (0,1) (0,1) (1,0) (1,1).
    uint v = uint(gl_VertexIndex);
    vec2 corner = vec2(float((0x32u >> v) & 1u), float((0x2Cu >> v) & 1u));
    vec2 p = (vec2(float(t & 1023u), float((t >> 10) & 1023u)) + corner) * 32.0;
    vec2 size = vec2(float(pc.width), float(pc.height));
    gl_Position = vec4(min(p, size) / size * 2.0 - 1.0, 0.0, 1.0);
}
