#version 450
// The tile classification of the AO pass on slices (hdao_slices_pass.glsl): one group per tile
// of one slice (x = tile.x * F*F + slice, y = tile.y, so that the slices of a tile run as
// neighbouring groups). A tile with a pixel that needs AO (common.glsl needs_ao, the AO pass's
// own early-out on the same position) is appended to the list the AO pass runs over; the others
// keep the 1 the AO image was cleared to. 8x8 threads a tile, each testing 16 slice texels.
// Built twice: reading the pre-processed slices, and -DDIRECT.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "hdao_slices_pass.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

void main() {
    uint ff = FACTOR * FACTOR;
    int slice = int(gl_WorkGroupID.x % ff);
    uvec2 layer = uvec2(uint(slice) % FACTOR, uint(slice) / FACTOR);
    uvec2 tile = uvec2(gl_WorkGroupID.x / ff, gl_WorkGroupID.y);
    uint need = 0u;
    [[unroll]] for (int k = 0; k < 16; ++k) {
        ivec2 st = classified_texel(tile, gl_LocalInvocationID.xy, k);
        uvec2 p = uvec2(st) * FACTOR + layer;
        if (all(lessThan(uvec2(st), pc.slice_size)) && all(lessThan(p, pc.scaled_size))) {
            float d = texelFetch(u_depth, ivec2(source_texel(p)), 0).r;
            float z;
            if (DIRECT_SOURCE && !USE_NORMALS) {
                // The slice texel is inside: position() would fetch this same texel.
                z = stored_z(view_z(sanitize_depth(d), pc.q, pc.q_times_near));
            } else {
                z = position(st, layer, slice).z;
            }
            need |= needs_ao(d, z, pc.view_distance_discard) ? 1u : 0u;
        }
    }
    classify_tile(need != 0u, tile, uint(slice), gl_WorkGroupID.xy, gl_NumWorkGroups.xy);
}
