#version 450
// Benchmark only (examples/tradeoff.rs, src/testkit/ssao.rs): the hemisphere SSAO of the
// common tutorials, as an engine programmer would write it instead of using this library.
// Per pixel: 64 samples of a hemisphere kernel around the normal (scaled toward the centre),
// turned by a 4x4 tiled rotation noise (Gram-Schmidt TBN), each occluded when the depth at its
// projected pixel is in front of it by more than the bias, weighted by the range check; then,
// built with -DBLUR, a 4x4 box blur of that image (the noise's tile size). Standalone: it uses
// nothing of the library's kernel. Positions in fp32 from hardware depth with the exact
// projection (x right, y up, z forward).
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(push_constant) uniform Push {
    uvec2 size;
    float q;             // far / (far - near): z = q_times_near / (q - d)
    float q_times_near;
    float tan_h;         // tan of the half FOV, horizontal and vertical
    float tan_v;
    float radius;        // the hemisphere's radius (view units)
    float bias;          // the self-occlusion bias (view units)
} pc;

#ifndef BLUR
layout(set = 0, binding = 0) uniform sampler2D u_depth;
layout(set = 0, binding = 1) uniform sampler2D u_normals;
layout(set = 1, binding = 0, r32f) uniform writeonly image2D u_raw;
// 64 kernel samples (xyz, tangent space, z >= 0 along the normal), then 16 noise vectors (xy).
layout(set = 1, binding = 1, std430) readonly buffer Kernel { vec4 samples[64]; vec4 noise[16]; } u_kernel;

float view_z(float d) {
    return pc.q_times_near / (pc.q - min(d, 1.0));
}

vec3 view_pos(ivec2 p, float z) {
    vec2 ndc = (vec2(p) + 0.5) * 2.0 / vec2(pc.size) - 1.0;
    return vec3(ndc.x * pc.tan_h * z, -ndc.y * pc.tan_v * z, z);
}

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    float d = texelFetch(u_depth, g, 0).r;
    if (!(d < 1.0)) {
        imageStore(u_raw, g, vec4(1.0));
        return;
    }
    vec3 P = view_pos(g, view_z(d));
    vec3 n = normalize(texelFetch(u_normals, g, 0).xyz);
    vec3 r = u_kernel.noise[(g.x & 3) + 4 * (g.y & 3)].xyz;
    vec3 t = normalize(r - n * dot(r, n));
    vec3 b = cross(n, t);
    float occlusion = 0.0;
    for (int i = 0; i < 64; ++i) {
        vec3 k = u_kernel.samples[i].xyz;
        vec3 s = P + (t * k.x + b * k.y + n * k.z) * pc.radius;
        // The sample's pixel; samples behind the eye or off screen count as open.
        if (s.z <= 0.0) {
            continue;
        }
        vec2 ndc = vec2(s.x / (s.z * pc.tan_h), -s.y / (s.z * pc.tan_v));
        ivec2 sp = ivec2(floor((ndc * 0.5 + 0.5) * vec2(pc.size)));
        if (any(lessThan(sp, ivec2(0))) || any(greaterThanEqual(uvec2(sp), pc.size))) {
            continue;
        }
        float scene_z = view_z(texelFetch(u_depth, sp, 0).r);
        float range = smoothstep(0.0, 1.0, pc.radius / abs(P.z - scene_z));
        occlusion += (scene_z <= s.z - pc.bias ? 1.0 : 0.0) * range;
    }
    imageStore(u_raw, g, vec4(1.0 - occlusion / 64.0));
}
#else
layout(set = 1, binding = 0, r32f) uniform readonly image2D u_raw;
layout(set = 1, binding = 1, r32f) uniform writeonly image2D u_ao;

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    // The texels -2..1 around g in both directions, clamped at the borders.
    float sum = 0.0;
    [[unroll]] for (int y = -2; y < 2; ++y) {
        [[unroll]] for (int x = -2; x < 2; ++x) {
            sum += imageLoad(u_raw, clamp(g + ivec2(x, y), ivec2(0), ivec2(pc.size) - 1)).r;
        }
    }
    imageStore(u_ao, g, vec4(sum / 16.0));
}
#endif
