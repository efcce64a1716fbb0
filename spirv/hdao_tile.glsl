// The shared-tile HDAO kernel (hdao-reference.md 2.3-2.4) of the AO passes (hdao.comp over a
// full-resolution layer, hdao_slices.comp over de-interleaved slices), as functions of their
// inputs: the passes differ only in where a texel's position comes from (common.glsl
// depth_position or slice_position) and in their bindings. A group of 32x32 threads fills a
// 64x64 tile (a 16-texel apron) of view-space positions into shared memory (xy as an fp16 pair,
// z as fp32: 8 B a texel, 32 KiB a group), then each thread tests its valley pairs on the tile.
// A pixel of the tile is named by its slice texel t (the pixel (t * factor + layer) of the
// layer's image; a full-resolution layer is factor 1, layer 0).
// -DRANDOM_TAPS: the taps come from the random patterns (set 2), a binding of their own.
// Needs GL_EXT_control_flow_attributes.

#ifndef AMD_AO_HDAO_TILE_GLSL
#define AMD_AO_HDAO_TILE_GLSL

#include "common.glsl"
#include "ao_params.glsl"

// The valley test's radii and the AO's intensity and distance fade (the passes' push constants).
struct AoParams {
    AO_RADII_MEMBERS
    AO_FADE_MEMBERS
};

// [y][x]: (packHalf2x16(x, y), floatBitsToUint(z)). One array, so that a tap is one shared load
// of two components: as two arrays it was two loads, and llvmpipe runs a loop over the lanes for
// every shared load (0.73x the pass time at 1080p with one array; the output is the same bits).
// In the fp32 working precision .x is the normals' fp16 deviation (0 without normals).
shared uvec2 s_t[64][64];

// Thread t of the group fills tile cells t + TILE_FILL[i] with slice texels (its own) +
// TILE_FILL[i] - 16.
const ivec2 TILE_FILL[4] = ivec2[4](ivec2(0, 0), ivec2(0, 32), ivec2(32, 0), ivec2(32, 32));

// Caches position v of pixel q in tile cell `cell` (in the fp32 working precision only z, and
// the normals' displacement of xy from q's own xy).
void tile_store(ivec2 cell, vec3 v, ivec2 q, Camera cam, bool normals, bool fp32) {
    uint xy = 0u;
    if (fp32) {
        if (normals) {
            precise vec2 dev = v.xy - view_xy(q, v.z, cam.rcp2_size, cam.tan_h, cam.tan_v);
            xy = packHalf2x16(dev);
        }
    } else {
        xy = packHalf2x16(v.xy);
    }
    s_t[cell.y][cell.x] = uvec2(xy, floatBitsToUint(v.z));
}

// The position tile cell `cell` caches for pixel q.
vec3 tile_load(ivec2 cell, ivec2 q, Camera cam, bool normals, bool fp32) {
    uvec2 s = s_t[cell.y][cell.x];
    float z = uintBitsToFloat(s.y);
    if (fp32) {
        vec2 xy = view_xy(q, z, cam.rcp2_size, cam.tan_h, cam.tan_v);
        if (normals) {
            precise vec2 d = xy + unpackHalf2x16(s.x);
            xy = d;
        }
        return vec3(xy, z);
    }
    return vec3(unpackHalf2x16(s.x), z);
}

#ifdef RANDOM_TAPS
// The random patterns (set 2): 64 rotations x 32 taps, as ivec2 (AMD's RANDOM_CB, here a
// storage buffer since 32 KiB of int4 exceeds the guaranteed uniform range) and as R8G8_SINT
// texels (AMD's RANDOM_SRV).
layout(set = 2, binding = 0, std430) readonly buffer Patterns { ivec2 u_pattern[]; };
layout(set = 2, binding = 1) uniform isamplerBuffer u_pattern_texels;
#endif

// Tap k's offset: the fixed table, or (-DRANDOM_TAPS) tap k of pattern `rotation`, read from the
// storage buffer (tap_source 0) or the texel buffer (1).
ivec2 tap_offset(int valleys, int k, int rotation, uint tap_source) {
#ifdef RANDOM_TAPS
    int i = rotation * 32 + k;
    ivec2 o;
    if (tap_source == 0u) { // an if: vector selects on specialization constants miscompile on llvmpipe
        o = u_pattern[i];
    } else {
        o = texelFetch(u_pattern_texels, i).xy;
    }
    return o;
#else
    return fixed_tap(valleys, k);
#endif
}

// The AO of the pixel at tile cell c (slice texel t), at position P (tile_load of that cell),
// from its valley pairs on the filled tile.
float tile_ao(vec3 P, ivec2 c, ivec2 t, int factor, ivec2 layer, int valleys, int rotation,
              uint tap_source, Camera cam, AoParams ao, bool normals, bool fp32) {
    float D0 = length(P);
    float occ = 0.0;
    // Unrolled so every fixed tap offset is a constant (a loop over a constant array indexed at
    // run time costs up to 7x on llvmpipe at 16 and 24 valleys).
    [[unroll]] for (int k = 0; k < valleys; ++k) {
        ivec2 o = tap_offset(valleys, k, rotation, tap_source);
        vec3 A = tile_load(c + o, (t + o) * factor + layer, cam, normals, fp32);
        vec3 B = tile_load(c - o, (t - o) * factor + layer, cam, normals, fp32);
        occ += valley(P, D0, A, B, ao.reject_radius, ao.accept_radius, ao.recip_fade_out_dist);
    }
    return finish_ao(occ, valleys, ao.linear_intensity, P.z, ao.view_distance_fade,
                     ao.fade_interval_length);
}

#endif
