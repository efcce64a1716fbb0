#version 450
// One direction of AMD's separable depth-guided bilateral blur (BilateralFilter.hlsl, "approximate
// filter", hdao-reference.md 3.4): the centre at Gaussian(0), then K/2 taps per side, each the
// average of a texel pair (AO and raw hardware depth, linearised after averaging) weighted by
// Gaussian(i - K + 0.5) and kept only if its linear depth is within m_DepthUpsampleThreshold of
// the centre's. sigma = K / 2. Both axes are clamped (AMD checked only the pass axis).
// Dispatched over the 16x16 blocks that blur_list.comp listed (the others are all 1).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

layout(constant_id = 0) const int RADIUS = 2;       // K: 2, 4, 8 or 16
layout(constant_id = 1) const bool HORIZONTAL = true;

INPUT_SET
layout(set = 1, binding = 0) uniform sampler2D u_in;
layout(set = 1, binding = 1, r8) uniform writeonly image2D u_out;
// The blocks blur_list.comp listed (the blur runs only there, one group per 16x16 block).
layout(set = 1, binding = 2, std430) readonly buffer Blocks { uint u_groups[4]; uint u_blocks[]; };

layout(push_constant) uniform Push {
    uvec2 size;
    float q;
    float q_times_near;
    float threshold;
} pc;

float gaussian(float x) {
    float sigma = float(RADIUS) * 0.5;
    return exp(-(x * x) / (2.0 * sigma * sigma)) / sqrt(2.0 * 3.14159265358979 * sigma * sigma);
}

void main() {
    uint e = u_blocks[gl_WorkGroupID.x];
    ivec2 c = ivec2(e & 0xFFFFu, e >> 16) * 16 + ivec2(gl_LocalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(c), pc.size))) {
        return;
    }
    // Built from scalars: a vector select on a specialization constant came out as (1, 1)
    // (a diagonal blur) on llvmpipe.
    int along_x = HORIZONTAL ? 1 : 0;
    ivec2 axis = ivec2(along_x, 1 - along_x);
    ivec2 hi = ivec2(pc.size) - 1;
    float ao_c = texelFetch(u_in, c, 0).r;
    float zc = view_z(sanitize_depth(texelFetch(u_depth, c, 0).r), pc.q, pc.q_times_near);
    float w0 = gaussian(0.0);
    float sum = w0 * ao_c;
    float wsum = w0;
    // i over [0, K) and over [K+1, 2K+1), stepping by 2: K/2 pairs on each side.
    for (int side = 0; side < 2; ++side) {
        int first = side == 0 ? 0 : RADIUS + 1;
        for (int j = 0; j < RADIUS / 2; ++j) {
            int i = first + 2 * j;
            ivec2 x0 = clamp(c + axis * (i - RADIUS), ivec2(0), hi);
            ivec2 x1 = clamp(c + axis * (i - RADIUS + 1), ivec2(0), hi);
            float a = (texelFetch(u_in, x0, 0).r + texelFetch(u_in, x1, 0).r) * 0.5;
            float d = (sanitize_depth(texelFetch(u_depth, x0, 0).r) + sanitize_depth(texelFetch(u_depth, x1, 0).r)) * 0.5;
            float z = view_z(d, pc.q, pc.q_times_near);
            float w = abs(z - zc) < pc.threshold ? gaussian(float(i - RADIUS) + 0.5) : 0.0;
            sum += w * a;
            wsum += w;
        }
    }
    imageStore(u_out, c, vec4(wsum > 1e-5 ? sum / wsum : ao_c));
}
