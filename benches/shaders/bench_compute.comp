#version 450
// Benchmark only (examples/bench_floor.rs): the compute floor of the fused HDAO pass. The same
// dispatch shape, the same unrolled valley loop over the same fixed taps and the same functions
// of common.glsl, but no memory traffic: the centre and tap positions are synthesised from the
// invocation id (a surface with a per-texel integer-hash bump, so that most pairs pass the
// weight test and take valley()'s full path), and one R8 write at the end keeps the loop alive.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "hdao_push.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

layout(constant_id = 0) const int VALLEYS = 16;

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;

// Synthetic view z of texel q: 3 units away, minus a bump of 0..7/8 of the reject radius.
float synth_z(ivec2 q) {
    return 3.0 - pc.reject_radius * 0.125 * float(((q.x * 3) ^ (q.y * 5)) & 7);
}

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    float z = synth_z(g);
    vec3 P = vec3(view_xy(g, z, pc.rcp2_size, pc.tan_h, pc.tan_v, vec2(0.0)), z);
    // View-space size of one texel at the centre's depth: taps step by it.
    vec2 step = vec2(pc.rcp2_size.x * z * pc.tan_h, -pc.rcp2_size.y * z * pc.tan_v);
    float D0 = length(P);
    float occ = 0.0;
    [[unroll]] for (int k = 0; k < VALLEYS; ++k) {
        ivec2 o = fixed_tap(VALLEYS, k);
        vec3 A = vec3(P.xy + vec2(o) * step, synth_z(g + o));
        vec3 B = vec3(P.xy - vec2(o) * step, synth_z(g - o));
        occ += valley(P, D0, A, B, pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist);
    }
    float ao = finish_ao(occ, VALLEYS, pc.linear_intensity, P.z,
                         pc.view_distance_fade, pc.fade_interval_length);
    imageStore(u_ao, g, vec4(ao));
}
