#version 450
// GTAO's depth pre-filter and tile classification, one pass: per 32x32 tile (8x8 threads, 16
// pixels each) the engine's depth as view-space z (fp32, the library's depth conventions,
// common.glsl), +INF for sky (at or past the far plane, NaN), at full size (level 0) and, by
// point decimation, at 1/2, 1/4 and 1/8 (level k holds the full-size pixels (x, y) * 2^k: the
// thread of such a pixel writes it there too, so no level waits for another); and the tile is
// appended to the horizon pass's list when one of its pixels needs AO (not sky, not beyond the
// discard distance: the horizon pass's own early-out on the same z). The horizon pass and its
// far steps read one float a tap instead of a depth to linearise; a mean or a minimum of each
// 2x2 would fatten thin occluders (measured: the fence scene 3.7 dB worse with the
// nearest-surface mean). The CPU reference (src/testkit/gtao_ref.rs) applies the same rule.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

INPUT_SET
// The levels, one after the other, row-major (a storage buffer: llvmpipe reads one far faster
// than an image).
layout(set = 1, binding = 0, std430) writeonly buffer Z { float u_z[]; };
#define TILE_LIST_BINDING 1
#include "tile_list.glsl"

// Same layout as ViewZPush in src/passes/gtao_prefilter.rs.
layout(push_constant) uniform Push {
    uvec2 size;
    float q;
    float q_times_near;
    uvec4 level_offset; // where each level starts in u_z (x: level 0, at 0)
    uvec4 level_width;
    float view_distance_discard;
} pc;

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

void main() {
    bool need = false;
    [[unroll]] for (int k = 0; k < 16; ++k) {
        ivec2 g = classified_texel(gl_WorkGroupID.xy, gl_LocalInvocationID.xy, k);
        if (all(lessThan(g, ivec2(pc.size)))) {
            float d = texelFetch(u_depth, g, 0).r;
            float z = is_sky(d) ? uintBitsToFloat(0x7f800000u) : view_z(sanitize_depth(d), pc.q, pc.q_times_near);
            u_z[g.y * int(pc.size.x) + g.x] = z;
            for (int l = 1; l < 4; ++l) {
                int m = (1 << l) - 1;
                if (((g.x | g.y) & m) == 0) {
                    uvec2 t = uvec2(g >> l);
                    u_z[pc.level_offset[l] + t.y * pc.level_width[l] + t.x] = z;
                }
            }
            need = need || needs_ao(d, z, pc.view_distance_discard);
        }
    }
    classify_tile(need, gl_WorkGroupID.xy, 0u, gl_WorkGroupID.xy, gl_NumWorkGroups.xy);
}
