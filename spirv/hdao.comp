#version 450
// The AO pass over a full-resolution layer (hdao_pass.glsl): each 32x32 group fills the shared
// tile (hdao_tile.glsl) of one listed tile (hdao_classify.comp) straight from the engine's
// depth (or, TILE_READS false, each tap reads its texels), then each thread tests its valley
// pairs. Built twice: fixed taps and -DRANDOM_TAPS.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "hdao_pass.glsl"
#include "hdao_tile.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

uvec2 texel_value(ivec2 p) {
    return engine_value(u_depth, u_normal, p, 1, ivec2(0), ivec2(pc.size), ivec2(pc.size), camera(),
                        USE_NORMALS, FP32_POSITIONS);
}

vec3 texel_position(uvec2 s, ivec2 p) {
    return engine_position(s, p, 1, ivec2(0), ivec2(pc.size), camera(), USE_NORMALS, FP32_POSITIONS);
}

vec3 depth_only_position(ivec2 p) {
    uvec2 s = engine_value(u_depth, u_normal, p, 1, ivec2(0), ivec2(pc.size), ivec2(pc.size),
                           camera(), false, FP32_POSITIONS);
    return engine_position(s, p, 1, ivec2(0), ivec2(pc.size), camera(), false, FP32_POSITIONS);
}

void main() {
    ivec2 t = ivec2(gl_LocalInvocationID.xy);
    ivec2 g = ivec2(listed_tile(gl_WorkGroupID.x).xy) * 32 + t;
    tile_fill(t, g);

    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    ivec2 c = t + 16;
    vec3 P = texel_position(tap_value(c, g), g);
    if (!needs_ao(texelFetch(u_depth, g, 0).r, P.z, pc.view_distance_discard)) {
        imageStore(u_ao, g, vec4(1.0));
        return;
    }
    AoParams ao = AoParams(pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist,
                           pc.linear_intensity, pc.view_distance_fade, pc.view_distance_discard,
                           pc.fade_interval_length);
    int rotation = int(pattern_rotation(uvec2(g), 1u, 0u));
    bool depth_only = false;
    if (USE_NORMALS) { // an if: selects on specialization constants (common.glsl)
        depth_only = !usable_normal(decode_normal(texelFetch(u_normal, g, 0).xyz, pc.normal_decode));
    }
    imageStore(u_ao, g, vec4(tile_ao(P, c, g, VALLEYS, rotation, TAP_SOURCE, ao, depth_only)));
}
