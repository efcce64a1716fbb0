#version 450
// Blur skipping, step 1: one group per 16x16 block of the blur's input records whether every
// texel of the block is exactly 1 (R8 255). Step 2 (blur_list.comp) lists the blocks the blur
// must run on. Layout of the block buffer: the vkCmdDispatchIndirect arguments (4 uint), the
// list (one uint per block: x | y << 16), then the flags (one uint per block, row-major).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

INPUT_SET
layout(set = 1, binding = 0) uniform sampler2D u_in;
layout(set = 1, binding = 1, std430) buffer Blocks { uint u_groups[4]; uint u_data[]; };

// Same layout as BlockPush in src/passes/layers.rs.
layout(push_constant) uniform Push {
    uvec2 size;
    uvec2 blocks;
} pc;

shared uint s_all_one;

void main() {
    if (gl_LocalInvocationIndex == 0u) {
        s_all_one = 1u;
    }
    barrier();
    ivec2 c = ivec2(gl_GlobalInvocationID.xy);
    if (all(lessThan(uvec2(c), pc.size)) && texelFetch(u_in, c, 0).r < 1.0) {
        atomicAnd(s_all_one, 0u);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        uint n = pc.blocks.x * pc.blocks.y;
        u_data[n + gl_WorkGroupID.y * pc.blocks.x + gl_WorkGroupID.x] = s_all_one;
    }
}
