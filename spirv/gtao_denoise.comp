#version 450
// GTAO's edge-aware spatial denoiser, one pass: per pixel of the listed tiles, the mean of its
// 3x3 neighbourhood weighted by the edges the horizon pass stored (left, right, up, down in
// [0, 1]: 0 across a depth discontinuity; a diagonal by the product of the two edges on its
// way), the pixel itself with weight 1. The slice rotation's dither differs between
// neighbours, so the mean integrates more directions than each pixel traced.
#extension GL_GOOGLE_include_directive : require

// The last pass writes the layer's AO image (the output reads it), the others the buffer
// `u_dst`. The AO and the edges are buffers, one entry a pixel, row-major (gtao.comp).
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_out;
#define TILE_LIST_BINDING 1
#include "tile_list.glsl"
layout(set = 1, binding = 2, std430) readonly buffer Src { float u_src[]; };
layout(set = 1, binding = 3, std430) writeonly buffer Dst { float u_dst[]; };
layout(set = 1, binding = 4, std430) readonly buffer Edges { uint u_edges[]; };

// m_GtaoResolution HALF: the grid is the half-resolution one (gtao.comp), a group still one
// 32x32 tile of the full image (16x16 threads, specialization constants 15 and 16).
layout(constant_id = 14) const bool HALF = false;

// Same layout as DenoisePush in src/passes/gtao_denoise.rs.
layout(push_constant) uniform Push {
    uvec2 size; // the grid's
    uint last; // this pass writes u_out
} pc;

float ao_at(ivec2 p) {
    return u_src[uint(p.y) * pc.size.x + uint(p.x)];
}

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;
layout(local_size_x_id = 15, local_size_y_id = 16) in;

void main() {
    ivec2 g = ivec2(listed_tile(gl_WorkGroupID.x).xy) * (HALF ? 16 : 32) + ivec2(gl_LocalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    uint i = uint(g.y) * pc.size.x + uint(g.x);
    vec4 e = unpackUnorm4x8(u_edges[i]); // left, right, up, down
    ivec2 last = ivec2(pc.size) - 1;
    float sum = u_src[i];
    float wsum = 1.0;
    // Cross neighbours.
    ivec2 off[4] = ivec2[4](ivec2(-1, 0), ivec2(1, 0), ivec2(0, -1), ivec2(0, 1));
    for (int k = 0; k < 4; ++k) {
        float w = e[k];
        if (w > 0.0) {
            sum += w * ao_at(clamp(g + off[k], ivec2(0), last));
            wsum += w;
        }
    }
    // Diagonals: (left|right) x (up|down).
    for (int k = 0; k < 4; ++k) {
        int h = k & 1;
        int v = 2 + (k >> 1);
        float w = 0.5 * e[h] * e[v];
        if (w > 0.0) {
            sum += w * ao_at(clamp(g + off[h] + off[v], ivec2(0), last));
            wsum += w;
        }
    }
    if (pc.last != 0u) {
        imageStore(u_out, g, vec4(sum / wsum));
    } else {
        u_dst[i] = sum / wsum;
    }
}
