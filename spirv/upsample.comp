#version 450
// Upsample of a scaled layer's AO to full resolution (hdao-reference.md 3.3 step 1): AMD's
// point upsample (the faithful default), or a depth-aware bilateral upsample over the 2x2
// bilinear footprint, which keeps edges where point upsampling flickers.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

layout(constant_id = 0) const bool BILATERAL = false;

INPUT_SET
layout(set = 1, binding = 0) uniform sampler2D u_scaled;
layout(set = 1, binding = 1, r8) uniform writeonly image2D u_out;

// Same layout as UpsamplePush in src/passes/layers.rs.
layout(push_constant) uniform Push {
    uvec2 full_size;
    uvec2 scaled_size;
    float q;
    float q_times_near;
    float threshold;  // m_DepthUpsampleThreshold, view units
} pc;

float linear_depth(uvec2 full_texel) {
    return view_z(sanitize_depth(texelFetch(u_depth, ivec2(full_texel), 0).r), pc.q, pc.q_times_near);
}

void main() {
    uvec2 P = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(P, pc.full_size))) {
        return;
    }
    float ao;
    if (!BILATERAL) {
        uvec2 u = point_source(P, pc.scaled_size, pc.full_size);
        ao = texelFetch(u_scaled, ivec2(u), 0).r;
    } else {
        vec2 pos = (vec2(P) + 0.5) * vec2(pc.scaled_size) / vec2(pc.full_size) - 0.5;
        vec2 i0 = floor(pos);
        vec2 f = pos - i0;
        float zP = linear_depth(P);
        float sum = 0.0;
        float wsum = 0.0;
        float best = 1e30;
        float best_ao = 1.0;
        for (int k = 0; k < 4; ++k) {
            ivec2 o = ivec2(k & 1, k >> 1);
            ivec2 texel = clamp(ivec2(i0) + o, ivec2(0), ivec2(pc.scaled_size) - 1);
            float a = texelFetch(u_scaled, texel, 0).r;
            float dz = abs(linear_depth(point_source(uvec2(texel), pc.full_size, pc.scaled_size)) - zP);
            float wb = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
            float w = dz < pc.threshold ? wb : 0.0;
            sum += w * a;
            wsum += w;
            if (dz < best) {
                best = dz;
                best_ao = a;
            }
        }
        ao = wsum > 1e-5 ? sum / wsum : best_ao;
    }
    imageStore(u_out, ivec2(P), vec4(ao));
}
