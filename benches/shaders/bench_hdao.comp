#version 450
// Benchmark only (examples/bench_floor.rs): hdao.comp (depth only, fixed taps) with the knobs
// the floor benchmark tries, to find what keeps the fused pass from its floor. The library's
// kernel is not changed by any of them.
//   spec 0 VALLEYS; spec 3 LOCAL: the group is LOCAL x LOCAL; spec 4 APRON: the tile's apron
//   (hdao.comp: 32 and 16; the taps need only their largest offset: 9 up to 16 valleys, 14 above).
//   The tile (LOCAL + 2 APRON)^2 is filled by a strided loop over the group's threads.
//   -DVEC3: the tile as three fp32 arrays (x, y, z) instead of packed fp16 xy + fp32 z.
//   -DSKY_TILE: the sky test from the tile's z (z == view_z(1)) instead of a second texelFetch.
//   -DZ_ONLY: the tile holds z only (fp32, 4 B a texel); xy is rebuilt from the cell per tap
//   (fp32 xy, as the naive kernel: not bit-equal to hdao.comp).
//   -DFILL2D: the tile filled by a 2D strided loop (no division) instead of a 1D one.
//   -DIMAGE_LOAD: depth read as an r32f storage image (imageLoad) instead of texelFetch.
//   -DPACKED: one uvec2 array (packed fp16 xy, z's bits) instead of two arrays: one shared load
//   of two components a tap instead of two loads (llvmpipe loops over the lanes once a load).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "hdao_push.glsl"

layout(local_size_x_id = 3, local_size_y_id = 3, local_size_z = 1) in;

layout(constant_id = 0) const int VALLEYS = 16;
layout(constant_id = 3) const int LOCAL = 32;
layout(constant_id = 4) const int APRON = 16;
const int TILE = LOCAL + 2 * APRON;

#ifdef IMAGE_LOAD
layout(set = 0, binding = 0, r32f) uniform readonly image2D u_depth_image;
#define DEPTH(p) imageLoad(u_depth_image, p).r
#else
INPUT_SET
#define DEPTH(p) texelFetch(u_depth, p, 0).r
#endif
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;

#if defined(PACKED)
shared uvec2 s_p[TILE * TILE]; // (packHalf2x16(x, y), floatBitsToUint(z))
#else
#if defined(Z_ONLY)
#elif defined(VEC3)
shared float s_x[TILE * TILE];
shared float s_y[TILE * TILE];
#else
shared uint s_xy[TILE * TILE]; // packHalf2x16(x, y)
#endif
shared float s_z[TILE * TILE];
#endif

void load_texel(ivec2 p, int cell) {
    ivec2 c = clamp(p, ivec2(0), ivec2(pc.size) - 1);
    float z = view_z(sanitize_depth(DEPTH(c)), pc.q, pc.q_times_near);
#ifndef Z_ONLY
    vec2 xy = view_xy(p, z, pc.rcp2_size, pc.tan_h, pc.tan_v, vec2(0.0));
#endif
#if defined(PACKED)
    s_p[cell] = uvec2(packHalf2x16(xy), floatBitsToUint(z));
#else
#if defined(Z_ONLY)
#elif defined(VEC3)
    s_x[cell] = xy.x;
    s_y[cell] = xy.y;
#else
    s_xy[cell] = packHalf2x16(xy);
#endif
    s_z[cell] = z;
#endif
}

ivec2 g_origin; // the tile's cell 0 in pixels

vec3 cached(ivec2 cell) {
    int i = cell.y * TILE + cell.x;
#if defined(PACKED)
    uvec2 v = s_p[i];
    return vec3(unpackHalf2x16(v.x), uintBitsToFloat(v.y));
#elif defined(Z_ONLY)
    float z = s_z[i];
    return vec3(view_xy(g_origin + cell, z, pc.rcp2_size, pc.tan_h, pc.tan_v, vec2(0.0)), z);
#elif defined(VEC3)
    return vec3(s_x[i], s_y[i], s_z[i]);
#else
    return vec3(unpackHalf2x16(s_xy[i]), s_z[i]);
#endif
}

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    ivec2 t = ivec2(gl_LocalInvocationID.xy);
    ivec2 origin = ivec2(gl_WorkGroupID.xy) * LOCAL - APRON;
    g_origin = origin;
#ifdef FILL2D
    for (int y = t.y; y < TILE; y += LOCAL) {
        for (int x = t.x; x < TILE; x += LOCAL) {
            load_texel(origin + ivec2(x, y), y * TILE + x);
        }
    }
#else
    for (int i = t.y * LOCAL + t.x; i < TILE * TILE; i += LOCAL * LOCAL) {
        ivec2 cell = ivec2(i % TILE, i / TILE);
        load_texel(origin + cell, i);
    }
#endif
#ifndef NO_BARRIER
    barrier();
#endif

    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    ivec2 c = t + APRON;
    vec3 P = cached(c);
#ifdef SKY_TILE
    bool sky = P.z == view_z(1.0, pc.q, pc.q_times_near);
#else
    bool sky = is_sky(DEPTH(g));
#endif
    if (sky || P.z > pc.view_distance_discard) {
        imageStore(u_ao, g, vec4(1.0));
        return;
    }
    float D0 = length(P);
    float occ = 0.0;
    [[unroll]] for (int k = 0; k < VALLEYS; ++k) {
        ivec2 o = fixed_tap(VALLEYS, k);
        occ += valley(P, D0, cached(c + o), cached(c - o),
                      pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist);
    }
    float ao = finish_ao(occ, VALLEYS, pc.linear_intensity, P.z,
                         pc.view_distance_fade, pc.fade_interval_length);
    imageStore(u_ao, g, vec4(ao));
}
