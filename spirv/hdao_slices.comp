#version 450
// The AO pass on slices (hdao_slices_pass.glsl): each 32x32 group fills the shared tile
// (hdao_tile.glsl) of one listed tile of one slice (hdao_slices_classify.comp; TILE_READS false:
// no tile, each tap reads its texels), then each thread tests its valley pairs in slice texels.
// Built four times: fixed taps or -DRANDOM_TAPS, each reading the pre-processed slices or
// (-DDIRECT) the engine's depth and normals.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "hdao_slices_pass.glsl"
#include "hdao_tile.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

// The group's slice and its layer (from its tile list entry).
int g_slice;
ivec2 g_layer;

uvec2 texel_value(ivec2 c) {
#ifdef DIRECT
    return engine_value(u_depth, u_normal, c, int(FACTOR), g_layer, ivec2(pc.slice_size),
                        ivec2(pc.full_size), camera(), USE_NORMALS, FP32_POSITIONS);
#else
    vec3 v = slice_position(u_pre, c, g_slice, int(FACTOR), g_layer, ivec2(pc.slice_size), camera(),
                            USE_NORMALS);
    return tile_encode(v, c * int(FACTOR) + g_layer, camera(), USE_NORMALS, FP32_POSITIONS);
#endif
}

vec3 texel_position(uvec2 s, ivec2 c) {
#ifdef DIRECT
    return engine_position(s, c, int(FACTOR), g_layer, ivec2(pc.slice_size), camera(), USE_NORMALS,
                           FP32_POSITIONS);
#else
    return tile_decode(s, c * int(FACTOR) + g_layer, camera(), USE_NORMALS, FP32_POSITIONS);
#endif
}

// Without normals: the pre-processed slices' z (.x, the undisplaced z in both formats) or the
// engine's depth, as a depth-only layer reads them.
vec3 depth_only_position(ivec2 c) {
    ivec2 q = c * int(FACTOR) + g_layer;
#ifdef DIRECT
    uvec2 s = engine_value(u_depth, u_normal, c, int(FACTOR), g_layer, ivec2(pc.slice_size),
                           ivec2(pc.full_size), camera(), false, FP32_POSITIONS);
#else
    vec3 v = slice_position(u_pre, c, g_slice, int(FACTOR), g_layer, ivec2(pc.slice_size), camera(),
                            false);
    uvec2 s = tile_encode(v, q, camera(), false, FP32_POSITIONS);
#endif
    return tile_decode(s, q, camera(), false, FP32_POSITIONS);
}

void main() {
    uvec3 entry = listed_tile(gl_WorkGroupID.x);
    g_slice = int(entry.z);
    uvec2 layer = uvec2(entry.z % FACTOR, entry.z / FACTOR);
    g_layer = ivec2(layer);
    ivec2 lt = ivec2(gl_LocalInvocationID.xy);
    ivec2 st = ivec2(entry.xy * 32u) + lt; // slice texel
    tile_fill(lt, st);

    uvec2 p = uvec2(st) * FACTOR + layer; // the scaled pixel this thread computes
    if (any(greaterThanEqual(uvec2(st), pc.slice_size)) || any(greaterThanEqual(p, pc.scaled_size))) {
        return;
    }
    ivec2 c = lt + 16;
    vec3 P = texel_position(tap_value(c, st), st);
    ivec2 src = ivec2(source_texel(p));
    if (!needs_ao(texelFetch(u_depth, src, 0).r, P.z, pc.view_distance_discard)) {
        imageStore(u_ao, ivec2(p), vec4(1.0));
        return;
    }
    AoParams ao = AoParams(pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist,
                           pc.linear_intensity, pc.view_distance_fade, pc.view_distance_discard,
                           pc.fade_interval_length);
    int rotation = int(pattern_rotation(p, FACTOR, uint(g_slice)));
    bool depth_only = false;
    if (USE_NORMALS) { // an if: selects on specialization constants (common.glsl)
        depth_only = !usable_normal(decode_normal(texelFetch(u_normal, src, 0).xyz, pc.normal_decode));
    }
    imageStore(u_ao, ivec2(p), vec4(tile_ao(P, c, st, VALLEYS, rotation, TAP_SOURCE, ao, depth_only)));
}
