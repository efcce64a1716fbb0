#version 450
// m_EnableCapture: copies one frame's inputs and output into a host-visible buffer: the
// engine's depth (.r), the AO the output pass writes (the final AO image to the power the
// output pass applies, the same expression as output.frag) and, with normals, the normal
// texel as the engine stored it. Layout of `data`: depth[n], ao[n], normals[4n] (n = w*h).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

INPUT_SET
layout(set = 1, binding = 0) uniform sampler2D u_ao;
layout(set = 1, binding = 1, std430) writeonly buffer Capture { float data[]; };

// Same layout as CapturePush in src/capture.rs.
layout(push_constant) uniform Push {
    uvec2 size;
    float pow_intensity;
    uint normals;
} pc;

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(p, pc.size))) {
        return;
    }
    uint n = pc.size.x * pc.size.y;
    uint i = p.y * pc.size.x + p.x;
    data[i] = texelFetch(u_depth, ivec2(p), 0).r;
    float ao = texelFetch(u_ao, ivec2(p), 0).r;
    if (pc.pow_intensity != 1.0) { // as output.frag
        ao = pow(ao, pc.pow_intensity);
    }
    data[n + i] = ao;
    if (pc.normals != 0u) {
        vec4 v = texelFetch(u_normal, ivec2(p), 0);
        data[2u * n + 4u * i + 0u] = v.x;
        data[2u * n + 4u * i + 1u] = v.y;
        data[2u * n + 4u * i + 2u] = v.z;
        data[2u * n + 4u * i + 3u] = v.w;
    }
}
