// The push block of the full-resolution AO pass (hdao_pass.glsl), also the one the benchmark's
// kernels (benches/shaders) are dispatched with, so that every variant gets the same bytes.
// Same layout as HdaoPush in src/passes/hdao.rs (a test checks size and offsets).

#ifndef AMD_AO_HDAO_PUSH_GLSL
#define AMD_AO_HDAO_PUSH_GLSL

layout(push_constant) uniform Push {
    uvec2 size;
    vec2 rcp2_size;         // 2 / size
    float q;                // far / (far - near)
    float q_times_near;
    float tan_h;
    float tan_v;
    float reject_radius;
    float accept_radius;
    float recip_fade_out_dist;
    float linear_intensity;
    float normal_scale;
    float view_distance_fade;
    float view_distance_discard;
    float fade_interval_length; // discard - fade
    uint normal_decode;
} pc;

#endif
