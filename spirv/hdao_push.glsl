// The push block of the full-resolution AO pass (hdao_pass.glsl), also the one the benchmark's
// kernels (benches/shaders) are dispatched with, so that every variant gets the same bytes.
// Same layout as HdaoPush in src/passes/hdao.rs (a test checks size and offsets).

#ifndef AMD_AO_HDAO_PUSH_GLSL
#define AMD_AO_HDAO_PUSH_GLSL

#include "ao_params.glsl"

layout(push_constant) uniform Push {
    uvec2 size;
    vec2 rcp2_size;         // 2 / size
    float q;                // far / (far - near)
    float q_times_near;
    float tan_h;
    float tan_v;
    AO_RADII_MEMBERS
    float normal_scale;
    AO_FADE_MEMBERS
    uint normal_decode;
    float center_x;         // m_ProjectionCenter
    float center_y;
} pc;

#endif
