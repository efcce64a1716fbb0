#version 450
// The output pass: the layer's AO to the power m_PowIntensity (AMD's combine for one layer),
// written as (ao, ao, ao, ao) into the engine's image under its write mask or blend state.
layout(set = 0, binding = 0) uniform sampler2D u_ao;

layout(push_constant) uniform Push {
    float pow_intensity;
} pc;

layout(location = 0) out vec4 o_color;

void main() {
    float ao = texelFetch(u_ao, ivec2(gl_FragCoord.xy), 0).r;
    // pow(ao, 1) is ao (the default exponent): skipping it saves most of the pass on CPU
    // rasterisers; a uniform branch on the GPU.
    if (pc.pow_intensity != 1.0) {
        ao = pow(ao, pc.pow_intensity);
    }
    o_color = vec4(ao);
}
