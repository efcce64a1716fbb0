#version 450
// The pre-process pass (AMD_Deinterleave.hlsl, hdao-reference.md 3.1): point-downscale the
// engine's depth to the layer's scale, linearise it, optionally displace the position along the
// normal, and de-interleave it into F*F slices of a 2D-array image. Each 32x32 group stages its
// values in a 32x33 shared array (the extra column against bank conflicts) and the threads are
// re-arranged so that each writes one texel of one slice.
// Built four times: depth only (R16_SFLOAT z) and with -DNORMALS (RGBA16F: z, displaced x, y,
// z), each also with -DFP32 (R32_SFLOAT / RGBA32F, for m_WorkingPrecision FP32).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

layout(constant_id = 0) const uint FACTOR = 1u; // 1, 2, 4 or 8
layout(constant_id = 1) const bool SCALED = false; // scale < 1: the source texel needs the division

INPUT_SET
#if defined(NORMALS) && defined(FP32)
layout(set = 1, binding = 0, rgba32f) uniform writeonly image2DArray u_out;
shared vec4 s_value[32][33];
#elif defined(NORMALS)
layout(set = 1, binding = 0, rgba16f) uniform writeonly image2DArray u_out;
shared vec4 s_value[32][33];
#elif defined(FP32)
layout(set = 1, binding = 0, r32f) uniform writeonly image2DArray u_out;
shared float s_value[32][33];
#else
layout(set = 1, binding = 0, r16f) uniform writeonly image2DArray u_out;
shared float s_value[32][33];
#endif

// Same layout as PrePush in src/passes/layers.rs.
layout(push_constant) uniform Push {
    uvec2 full_size;
    uvec2 scaled_size;
    uvec2 slice_size;
    vec2 rcp2_scaled;  // 2 / scaled size
    float q;
    float q_times_near;
    float tan_h;
    float tan_v;
    float normal_scale;
    uint normal_decode;
    float center_x;    // m_ProjectionCenter
    float center_y;
} pc;

// Round to fp16 here (packHalf2x16 rounds to nearest even), so the R16F store is exact: image
// stores may round toward zero on some implementations (lavapipe does).
float f16(float v) {
#ifdef FP32
    return v; // m_WorkingPrecision FP32: R32F / RGBA32F slices, no rounding
#else
    return unpackHalf2x16(packHalf2x16(vec2(v, 0.0))).x;
#endif
}

// Point decimation: the full-resolution texel under the scaled pixel's centre.
uvec2 source_texel(uvec2 p) {
    // At scale 1 the formula reduces to p (clamped for the padding past the image).
    // (An if, not ?: : a vector select on a specialization constant miscompiles on llvmpipe.)
    if (SCALED) {
        return point_source(p, pc.full_size, pc.scaled_size);
    }
    return min(p, pc.full_size - 1u);
}

void main() {
    uvec2 t = gl_LocalInvocationID.xy;
    uvec2 p = gl_WorkGroupID.xy * 32u + t; // scaled pixel (may be padding past the scaled size)
    uvec2 src = source_texel(p);
    float d = sanitize_depth(texelFetch(u_depth, ivec2(src), 0).r);
    float z = view_z(d, pc.q, pc.q_times_near);
#ifdef NORMALS
    vec2 xy = view_xy(ivec2(p), z, pc.rcp2_scaled, pc.tan_h, pc.tan_v, vec2(pc.center_x, pc.center_y));
    vec3 nrm = decode_normal(texelFetch(u_normal, ivec2(src), 0).xyz, pc.normal_decode);
    precise vec2 dxy = xy + nrm.xy * pc.normal_scale;
    precise float dz = z + nrm.z * pc.normal_scale;
    s_value[t.y][t.x] = vec4(f16(z), f16(dxy.x), f16(dxy.y), f16(dz));
#else
    s_value[t.y][t.x] = f16(z);
#endif
    barrier();

    // Re-arranged: thread t writes texel `within` of slice `layer` for this group.
    uint run = 32u / FACTOR;
    uvec2 layer = t / run;
    uvec2 within = t % run;
    uvec2 src_cell = within * FACTOR + layer;
    uvec2 slice_texel = gl_WorkGroupID.xy * run + within;
    if (all(lessThan(slice_texel, pc.slice_size))) {
        int slice = int(layer.x + FACTOR * layer.y);
#ifdef NORMALS
        imageStore(u_out, ivec3(slice_texel, slice), s_value[src_cell.y][src_cell.x]);
#else
        imageStore(u_out, ivec3(slice_texel, slice), vec4(s_value[src_cell.y][src_cell.x]));
#endif
    }
}
