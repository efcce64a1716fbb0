// Benchmark only: the push block of hdao.comp (HdaoPush in src/passes/hdao.rs), shared by the
// bench_*.comp kernels so that every variant is dispatched with the same bytes.
#ifndef BENCH_PUSH_GLSL
#define BENCH_PUSH_GLSL
layout(push_constant) uniform Push {
    uvec2 size;
    vec2 rcp2_size;
    float q;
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
    float recip_fade_interval;
    uint normal_decode;
} pc;
#endif
