#version 450
// Combine (AMD's "dilate", hdao-reference.md 3.3 step 4): per active layer ao^m_PowIntensity,
// the minimum across the active layers.
layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

layout(constant_id = 0) const uint ACTIVE_MASK = 1u; // bit i = layer i

layout(set = 1, binding = 0) uniform sampler2D u_layer0;
layout(set = 1, binding = 1) uniform sampler2D u_layer1;
layout(set = 1, binding = 2) uniform sampler2D u_layer2;
layout(set = 1, binding = 3, r8) uniform writeonly image2D u_out;

layout(push_constant) uniform Push {
    uvec2 size;
    vec4 pow_intensity; // xyz: layers 0, 1, 2
} pc;

// pow(a, 1) is a (the default exponent): skipped, as it is most of the pass on CPU rasterisers.
float layer_pow(float a, float e) {
    return e != 1.0 ? pow(a, e) : a;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(p), pc.size))) {
        return;
    }
    float ao = 1.0;
    if ((ACTIVE_MASK & 1u) != 0u) ao = min(ao, layer_pow(texelFetch(u_layer0, p, 0).r, pc.pow_intensity.x));
    if ((ACTIVE_MASK & 2u) != 0u) ao = min(ao, layer_pow(texelFetch(u_layer1, p, 0).r, pc.pow_intensity.y));
    if ((ACTIVE_MASK & 4u) != 0u) ao = min(ao, layer_pow(texelFetch(u_layer2, p, 0).r, pc.pow_intensity.z));
    imageStore(u_out, p, vec4(ao));
}
