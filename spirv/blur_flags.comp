#version 450
// Blur skipping, step 1: one group per 16x16 block of the blur's input clears the block's flag
// ("every texel is exactly 1", R8 255; set to 1 by vkCmdFillBuffer each frame) when a texel is
// below 1. Step 2 (blur_list.comp) lists the blocks the blur must run on (blocks.glsl: the
// block buffer). 4x4 threads a block, each
// testing 4x4 texels, and no barrier (on llvmpipe a group with a barrier runs as coroutines,
// about 6 us a group: 8160 groups at 1080p); at most 16 atomics a block.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 1) in;

INPUT_SET
layout(set = 1, binding = 0) uniform sampler2D u_in;
#include "blocks.glsl"

void main() {
    ivec2 base = ivec2(gl_WorkGroupID.xy) * 16 + ivec2(gl_LocalInvocationID.xy);
    uint below = 0u;
    [[unroll]] for (int j = 0; j < 4; ++j) {
        [[unroll]] for (int i = 0; i < 4; ++i) {
            ivec2 c = base + ivec2(4 * i, 4 * j);
            if (all(lessThan(uvec2(c), pc.size))) {
                below |= texelFetch(u_in, c, 0).r < 1.0 ? 1u : 0u;
            }
        }
    }
    if (below != 0u) {
        uint n = pc.blocks.x * pc.blocks.y;
        atomicAnd(u_data[n + gl_WorkGroupID.y * pc.blocks.x + gl_WorkGroupID.x], 0u);
    }
}
