#version 450
// GTAO's depth pre-filter, level 0: the engine's depth as view-space z (fp32, the library's
// depth conventions, common.glsl), +INF for sky (at or past the far plane, NaN), so that the
// horizon pass and its coarser levels read one float a tap instead of a depth to linearise.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

INPUT_SET
// The levels, one after the other, row-major (a storage buffer: llvmpipe reads one far faster
// than an image).
layout(set = 1, binding = 0, std430) writeonly buffer Z { float u_z[]; };

// Same layout as ViewZPush in src/passes/gtao_prefilter.rs.
layout(push_constant) uniform Push {
    uvec2 size;
    float q;
    float q_times_near;
} pc;

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    float d = texelFetch(u_depth, g, 0).r;
    float z = is_sky(d) ? uintBitsToFloat(0x7f800000u) : view_z(sanitize_depth(d), pc.q, pc.q_times_near);
    u_z[g.y * int(pc.size.x) + g.x] = z;
}
