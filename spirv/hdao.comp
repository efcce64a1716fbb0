#version 450
// The AO pass over a full-resolution layer (hdao_pass.glsl): each 32x32 group fills the shared
// tile (hdao_tile.glsl) of one listed tile (hdao_classify.comp) straight from the engine's
// depth, then each thread tests its valley pairs. Built twice: fixed taps and -DRANDOM_TAPS.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "hdao_pass.glsl"
#include "hdao_tile.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

void main() {
    Camera cam = camera();
    ivec2 t = ivec2(gl_LocalInvocationID.xy);
    ivec2 g = ivec2(listed_tile(gl_WorkGroupID.x).xy) * 32 + t;
    [[unroll]] for (int i = 0; i < 4; ++i) {
        ivec2 p = g + TILE_FILL[i] - 16;
        tile_store(t + TILE_FILL[i], position(p), p, cam, USE_NORMALS, FP32_POSITIONS);
    }
    barrier();

    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    ivec2 c = t + 16;
    vec3 P = tile_load(c, g, cam, USE_NORMALS, FP32_POSITIONS);
    if (!needs_ao(texelFetch(u_depth, g, 0).r, P.z, pc.view_distance_discard)) {
        imageStore(u_ao, g, vec4(1.0));
        return;
    }
    AoParams ao = AoParams(pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist,
                           pc.linear_intensity, pc.view_distance_fade, pc.view_distance_discard,
                           pc.fade_interval_length);
    int rotation = int(pattern_rotation(uvec2(g), 1u, 0u));
    imageStore(u_ao, g, vec4(tile_ao(P, c, g, 1, ivec2(0), VALLEYS, rotation, TAP_SOURCE, cam, ao,
                                     USE_NORMALS, FP32_POSITIONS)));
}
