#version 450
// Benchmark only (examples/bench_floor.rs): the bandwidth floor of the fused HDAO pass. The same
// dispatch shape (32x32 groups over the image), bindings and push block as hdao.comp, but each
// thread only reads its own depth texel and writes one R8 texel: no taps, no shared memory.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "hdao_push.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    float d = sanitize_depth(texelFetch(u_depth, g, 0).r);
    imageStore(u_ao, g, vec4(d));
}
