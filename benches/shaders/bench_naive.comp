#version 450
// Benchmark only (examples/bench_floor.rs): the HDAO algorithm of hdao.comp written naively:
// no shared memory, every tap fetched straight from the depth image (texelFetch + linearise +
// view_xy per tap, in fp32: hdao.comp stores xy as fp16, so outputs differ slightly).
// -DF16_XY rounds xy to fp16 as hdao.comp's tile does: then the outputs are equal.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "hdao_push.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

layout(constant_id = 0) const int VALLEYS = 16;

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;

// As hdao.comp's load_texel (depth only): z from the clamped texel, xy from the tap position.
vec3 position(ivec2 p) {
    ivec2 c = clamp(p, ivec2(0), ivec2(pc.size) - 1);
    float z = view_z(sanitize_depth(texelFetch(u_depth, c, 0).r), pc.q, pc.q_times_near);
    vec2 xy = view_xy(p, z, pc.rcp2_size, pc.tan_h, pc.tan_v, vec2(0.0));
#ifdef F16_XY
    xy = unpackHalf2x16(packHalf2x16(xy));
#endif
    return vec3(xy, z);
}

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    float d = texelFetch(u_depth, g, 0).r;
    vec3 P = position(g);
    if (is_sky(d) || P.z > pc.view_distance_discard) {
        imageStore(u_ao, g, vec4(1.0));
        return;
    }
    float D0 = length(P);
    float occ = 0.0;
    [[unroll]] for (int k = 0; k < VALLEYS; ++k) {
        ivec2 o = fixed_tap(VALLEYS, k);
        occ += valley(P, D0, position(g + o), position(g - o),
                      pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist);
    }
    float ao = finish_ao(occ, VALLEYS, pc.linear_intensity, P.z,
                         pc.view_distance_fade, pc.fade_interval_length);
    imageStore(u_ao, g, vec4(ao));
}
