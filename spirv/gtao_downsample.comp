#version 450
// GTAO's depth pre-filter, level k from level k - 1: each texel is the mean of the 2x2 source
// texels on the nearest surface among them (those within 2 % of the nearest z), so that a far
// step of the horizon search sees the surface in front, not a mix of it and what lies behind
// (a plain mean would put a phantom surface between them). +INF when all four are sky.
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
    ivec2 last = ivec2(pc.src_size) - 1;
    float z[4];
    float zmin = uintBitsToFloat(0x7f800000u);
    for (int i = 0; i < 4; ++i) {
        ivec2 c = min(2 * g + ivec2(i & 1, i >> 1), last);
        z[i] = u_z[pc.src_offset + uint(c.y) * pc.src_size.x + uint(c.x)];
        zmin = min(zmin, z[i]);
    }
    float out_z = zmin;
    if (!isinf(zmin)) {
        float sum = 0.0;
        float n = 0.0;
        for (int i = 0; i < 4; ++i) {
            if (z[i] <= zmin * 1.02) {
                sum += z[i];
                n += 1.0;
            }
        }
        out_z = sum / n;
    }
    u_z[pc.dst_offset + uint(g.y) * pc.dst_size.x + uint(g.x)] = out_z;
}
