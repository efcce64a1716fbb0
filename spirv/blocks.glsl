// Blur skipping's block buffer (set 1, binding 1) and push block, shared by its two steps
// (blur_flags.comp, blur_list.comp). Layout of the buffer: the vkCmdDispatchIndirect arguments
// (4 uint), the list (one uint per 16x16 block: x | y << 16), then the flags (one uint per
// block, row-major).

#ifndef AMD_AO_BLOCKS_GLSL
#define AMD_AO_BLOCKS_GLSL

layout(set = 1, binding = 1, std430) buffer Blocks { uint u_groups[4]; uint u_data[]; };

// Same layout as BlockPush in src/passes/layers.rs.
layout(push_constant) uniform Push {
    uvec2 size;
    uvec2 blocks;
} pc;

#endif
