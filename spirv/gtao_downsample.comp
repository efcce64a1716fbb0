#version 450
// GTAO's depth pre-filter, level k from level k - 1: each texel is the top-left one of the 2x2
// below it, so that level k holds the full-size pixels (x, y) * 2^k (point decimation). A far
// step of the horizon search reads a level (a cache-friendlier read) and sees exactly the
// surfaces a full-size read at that pixel would: a mean or a minimum of the 2x2 would fatten
// thin occluders (measured: the fence scene 3.7 dB worse with the nearest-surface mean).
// The CPU reference (src/testkit/gtao_ref.rs) applies the same rule.
#extension GL_GOOGLE_include_directive : require

// The levels, one after the other, row-major (gtao_viewz.comp).
layout(set = 1, binding = 0, std430) buffer Z { float u_z[]; };

// Same layout as DownPush in src/passes/gtao_prefilter.rs.
layout(push_constant) uniform Push {
    uvec2 src_size;
    uvec2 dst_size;
    uint src_offset; // where each level starts in u_z
    uint dst_offset;
} pc;

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.dst_size))) {
        return;
    }
    ivec2 c = 2 * g; // inside the source: dst_size = ceil(src_size / 2)
    float out_z = u_z[pc.src_offset + uint(c.y) * pc.src_size.x + uint(c.x)];
    u_z[pc.dst_offset + uint(g.y) * pc.dst_size.x + uint(g.x)] = out_z;
}
