#version 450
// Blur skipping, step 2: one thread per 16x16 block (8x8 blocks a group, no barrier). The blur's
// reach is at most 16 texels along each axis, so when the block and its 8 neighbours hold only
// 1s, both blur directions give exactly 1 there (every weighted mean of 1s is 1): the block's
// scratch texels (the horizontal pass's output, which the vertical pass reads) are written as 1
// here, and the final image already holds 1. Every other block is appended to the list the two
// blur passes are dispatched over (vkCmdDispatchIndirect).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_scratch;
#include "blocks.glsl"

void main() {
    uvec2 b = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(b, pc.blocks))) {
        return;
    }
    uint n = pc.blocks.x * pc.blocks.y;
    uint skip = 1u;
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            ivec2 nb = ivec2(b) + ivec2(dx, dy);
            if (all(greaterThanEqual(nb, ivec2(0))) && all(lessThan(nb, ivec2(pc.blocks)))) {
                skip &= u_data[n + uint(nb.y) * pc.blocks.x + uint(nb.x)];
            }
        }
    }
    if (skip == 0u) {
        uint i = atomicAdd(u_groups[0], 1u);
        u_data[i] = b.x | (b.y << 16);
        return;
    }
    ivec2 o = ivec2(b) * 16;
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) {
            ivec2 c = o + ivec2(x, y);
            if (all(lessThan(uvec2(c), pc.size))) {
                imageStore(u_scratch, c, vec4(1.0));
            }
        }
    }
}
