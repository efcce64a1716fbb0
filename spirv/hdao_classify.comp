#version 450
// The tile classification of the full-resolution AO pass (hdao_pass.glsl): a 32x32 tile with a
// pixel that needs AO (common.glsl needs_ao, the AO pass's own early-out on the same position)
// is appended to the tile list the AO pass is dispatched over (vkCmdDispatchIndirect); the
// others keep the 1 the AO image was cleared to. 8x8 threads a tile, each testing 16 pixels.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "hdao_pass.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

void main() {
    uint need = 0u;
    [[unroll]] for (int k = 0; k < 16; ++k) {
        ivec2 g = classified_texel(gl_WorkGroupID.xy, gl_LocalInvocationID.xy, k);
        if (all(lessThan(g, ivec2(pc.size)))) {
            float d = texelFetch(u_depth, g, 0).r;
            // Depth only, the position's z is view_z of this texel (one fetch, no xy), as stored.
            float z;
            if (USE_NORMALS) { // an if: selects on specialization constants (see common.glsl)
                z = position(g).z;
            } else {
                z = stored_z(view_z(sanitize_depth(d), pc.q, pc.q_times_near));
            }
            need |= needs_ao(d, z, pc.view_distance_discard) ? 1u : 0u;
        }
    }
    classify_tile(need != 0u, gl_WorkGroupID.xy, 0u, gl_WorkGroupID.xy, gl_NumWorkGroups.xy);
}
