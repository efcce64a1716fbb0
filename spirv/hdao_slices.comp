#version 450
// The AO pass on slices (hdao_slices_pass.glsl): each 32x32 group fills the shared tile
// (hdao_tile.glsl) of one listed tile of one slice (hdao_slices_classify.comp), then each thread
// tests its valley pairs in slice texels. Built four times: fixed taps or -DRANDOM_TAPS, each
// reading the pre-processed slices or (-DDIRECT) the engine's depth and normals.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "hdao_slices_pass.glsl"
#include "hdao_tile.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

void main() {
    Camera cam = camera();
    uvec3 entry = listed_tile(gl_WorkGroupID.x);
    int slice = int(entry.z);
    uvec2 layer = uvec2(entry.z % FACTOR, entry.z / FACTOR);
    int f = int(FACTOR);
    ivec2 lt = ivec2(gl_LocalInvocationID.xy);
    ivec2 st = ivec2(entry.xy * 32u) + lt; // slice texel
    [[unroll]] for (int i = 0; i < 4; ++i) {
        ivec2 c = st + TILE_FILL[i] - 16;
        tile_store(lt + TILE_FILL[i], position(c, layer, slice), c * f + ivec2(layer), cam,
                   USE_NORMALS, FP32_POSITIONS);
    }
    barrier();

    uvec2 p = uvec2(st) * FACTOR + layer; // the scaled pixel this thread computes
    if (any(greaterThanEqual(uvec2(st), pc.slice_size)) || any(greaterThanEqual(p, pc.scaled_size))) {
        return;
    }
    ivec2 c = lt + 16;
    vec3 P = tile_load(c, ivec2(p), cam, USE_NORMALS, FP32_POSITIONS);
    if (!needs_ao(texelFetch(u_depth, ivec2(source_texel(p)), 0).r, P.z, pc.view_distance_discard)) {
        imageStore(u_ao, ivec2(p), vec4(1.0));
        return;
    }
    AoParams ao = AoParams(pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist,
                           pc.linear_intensity, pc.view_distance_fade, pc.view_distance_discard,
                           pc.fade_interval_length);
    int rotation = int(pattern_rotation(p, FACTOR, uint(slice)));
    imageStore(u_ao, ivec2(p), vec4(tile_ao(P, c, st, f, ivec2(layer), VALLEYS, rotation,
                                            TAP_SOURCE, cam, ao, USE_NORMALS, FP32_POSITIONS)));
}
