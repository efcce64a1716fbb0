#version 450
// The HDAO pass for a full-resolution layer without de-interleaving (AMD's v1.0 design: the
// depth is linearised while the tile is filled, no pre-process pass): each 32x32 group loads a
// 64x64 tile (16-texel apron) of view-space positions into shared memory (xy as fp16 pair, z as
// fp32: 8 B a texel, 32 KiB a group), then each thread tests its valley pairs
// (hdao-reference.md 2.3-2.4). Dispatched over the tiles the classification listed. Built three
// times: fixed taps, -DRANDOM_TAPS, and -DCLASSIFY (the tile classification, below).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

#ifdef CLASSIFY
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in; // a thread tests 16 pixels
#else
layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;
#endif

layout(constant_id = 0) const int VALLEYS = 8;          // 8, 16, 24 or 32 pairs
layout(constant_id = 1) const bool USE_NORMALS = false;
layout(constant_id = 2) const uint TAP_SOURCE = 0u;     // random taps: 0 storage buffer (CB), 1 texel buffer (SRV)

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;
TILE_SET(1)
#ifdef RANDOM_TAPS
PATTERN_SET
#endif

// Same layout as HdaoPush in src/passes/hdao.rs (a test checks size and offsets).
layout(push_constant) uniform Push {
    uvec2 size;
    vec2 rcp2_size;         // 2 / size
    float q;                // far / (far - near)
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
    float recip_fade_interval; // 1 / (discard - fade)
    uint normal_decode;
} pc;

#ifndef CLASSIFY
// [y][x]: (packHalf2x16(x, y), floatBitsToUint(z)). One array, so that a tap is one shared load
// of two components: as two arrays it was two loads, and llvmpipe runs a loop over the lanes for
// every shared load (0.73x the pass time at 1080p with one array; the output is the same bits).
// In the fp32 working precision .x is the normals' fp16 deviation (0 without normals).
shared uvec2 s_t[64][64];
#endif

// The position the tile caches for tap position p (xy before the fp16 packing).
vec3 position(ivec2 p) {
    ivec2 c = clamp(p, ivec2(0), ivec2(pc.size) - 1);
    float d = sanitize_depth(texelFetch(u_depth, c, 0).r);
    float z = view_z(d, pc.q, pc.q_times_near);
    vec2 xy;
    if (USE_NORMALS) {
        // AMD stores the displaced position of the texel itself (clamped at the border).
        xy = view_xy(c, z, pc.rcp2_size, pc.tan_h, pc.tan_v);
        vec3 n = decode_normal(texelFetch(u_normal, c, 0).xyz, pc.normal_decode);
        precise vec2 dxy = xy + n.xy * pc.normal_scale;
        precise float dz = z + n.z * pc.normal_scale;
        xy = dxy;
        z = dz;
    } else {
        // AMD rebuilds xy from the (unclamped) tap position, z from the clamped texel.
        xy = view_xy(p, z, pc.rcp2_size, pc.tan_h, pc.tan_v);
    }
    return vec3(xy, z);
}

#ifndef CLASSIFY
void load_texel(ivec2 p, ivec2 cell) {
    vec3 v = position(p);
    uint xy = 0u;
    if (FP32_POSITIONS) {
        if (USE_NORMALS) {
            precise vec2 dev = v.xy - view_xy(p, v.z, pc.rcp2_size, pc.tan_h, pc.tan_v);
            xy = packHalf2x16(dev);
        }
    } else {
        xy = packHalf2x16(v.xy);
    }
    s_t[cell.y][cell.x] = uvec2(xy, floatBitsToUint(v.z));
}

// The position cached for tap pixel p.
vec3 cached(ivec2 cell, ivec2 p) {
    uvec2 s = s_t[cell.y][cell.x];
    float z = uintBitsToFloat(s.y);
    if (FP32_POSITIONS) {
        vec2 xy = view_xy(p, z, pc.rcp2_size, pc.tan_h, pc.tan_v);
        if (USE_NORMALS) {
            precise vec2 d = xy + unpackHalf2x16(s.x);
            xy = d;
        }
        return vec3(xy, z);
    }
    return vec3(unpackHalf2x16(s.x), z);
}
#endif

#ifdef CLASSIFY
// The tile classification (-DCLASSIFY): a tile with a pixel that is neither sky nor beyond the
// discard distance (the AO pass's own early-out, on the same position) is appended to the tile
// list the AO pass is dispatched over (vkCmdDispatchIndirect); the others keep the 1 the AO
// image was cleared to. 8x8 threads a tile, each testing the pixels (x + 8i, y + 8j).
void main() {
    ivec2 base = ivec2(gl_WorkGroupID.xy) * 32 + ivec2(gl_LocalInvocationID.xy);
    uint need = 0u;
    [[unroll]] for (int j = 0; j < 4; ++j) {
        [[unroll]] for (int i = 0; i < 4; ++i) {
            ivec2 g = base + ivec2(8 * i, 8 * j);
            if (all(lessThan(g, ivec2(pc.size)))) {
                float d = texelFetch(u_depth, g, 0).r;
                // Depth only, the position's z is view_z of this texel (one fetch, no xy).
                float z;
                if (USE_NORMALS) { // an if: selects on specialization constants (see common.glsl)
                    z = position(g).z;
                } else {
                    z = view_z(sanitize_depth(d), pc.q, pc.q_times_near);
                }
                bool skip = is_sky(d) || z > pc.view_distance_discard;
                need |= skip ? 0u : 1u;
            }
        }
    }
    classify_tile(need != 0u, gl_WorkGroupID.xy, 0u);
}
#else
void main() {
    ivec2 t = ivec2(gl_LocalInvocationID.xy);
    ivec2 g = ivec2(LISTED_TILE(gl_WorkGroupID.x).xy) * 32 + t;
    load_texel(g + ivec2(-16, -16), t);
    load_texel(g + ivec2(-16, 16), t + ivec2(0, 32));
    load_texel(g + ivec2(16, -16), t + ivec2(32, 0));
    load_texel(g + ivec2(16, 16), t + ivec2(32, 32));
    barrier();

    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    ivec2 c = t + 16;
    vec3 P = cached(c, g);
    if (is_sky(texelFetch(u_depth, g, 0).r) || P.z > pc.view_distance_discard) {
        imageStore(u_ao, g, vec4(1.0));
        return;
    }
    float D0 = length(P);
    float occ = 0.0;
#ifdef RANDOM_TAPS
    int base = int(pattern_rotation(uvec2(g), 1u, 0u)) * 32;
#endif
    // Unrolled so every fixed tap offset is a constant (a loop over a constant array indexed at
    // run time costs up to 7x on llvmpipe at 16 and 24 valleys).
    [[unroll]] for (int k = 0; k < VALLEYS; ++k) {
#ifdef RANDOM_TAPS
        ivec2 o;
        if (TAP_SOURCE == 0u) { // an if: vector selects on specialization constants miscompile on llvmpipe
            o = u_pattern[base + k];
        } else {
            o = texelFetch(u_pattern_texels, base + k).xy;
        }
#else
        ivec2 o = fixed_tap(VALLEYS, k);
#endif
        occ += valley(P, D0, cached(c + o, g + o), cached(c - o, g - o),
                      pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist);
    }
    float ao = finish_ao(occ, VALLEYS, pc.linear_intensity, P.z,
                         pc.view_distance_fade, pc.recip_fade_interval);
    imageStore(u_ao, g, vec4(ao));
}
#endif
