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
// In the fp32 working precision .x is the normals' fp16 term (0 without normals).
shared uvec2 s_t[64][64];

// Where the taps read their texels' values (AMD_AO_KERNEL, chosen per device at AO_Initialize):
// true: the shared tile; false: each tap computes its texel's value itself (texel fetches, no
// shared memory, no barrier). The values are the same bits either way (tap_value), so the
// output is too; only the speed differs, and by device (on some llvmpipe hosts every shared
// load is several times dearer than a texel fetch).
layout(constant_id = 14) const bool TILE_READS = true;

// Thread t of the group fills tile cells t + TILE_FILL[i] with slice texels (its own) +
// TILE_FILL[i] - 16.
const ivec2 TILE_FILL[4] = ivec2[4](ivec2(0, 0), ivec2(0, 32), ivec2(32, 0), ivec2(32, 32));

// What the pass provides (defined in its entry file, after this include): the cached value of
// slice texel c, the position a cached value of c stands for, and c's depth-only position (the
// fallback of a pixel whose normal is not usable).
uvec2 texel_value(ivec2 c);
vec3 texel_position(uvec2 s, ivec2 c);
vec3 depth_only_position(ivec2 c);

// The cached value of position v of pixel q (in the fp32 working precision only z, and the
// normals' displacement of xy from q's own xy).
uvec2 tile_encode(vec3 v, ivec2 q, Camera cam, bool normals, bool fp32) {
    uint xy = 0u;
    if (fp32) {
        if (normals) {
            precise vec2 dev = v.xy - view_xy(q, v.z, cam.rcp2_size, cam.tan_h, cam.tan_v, cam.center);
            xy = packHalf2x16(dev);
        }
    } else {
        xy = packHalf2x16(v.xy);
    }
    return uvec2(xy, floatBitsToUint(v.z));
}

// The position value s (tile_encode at pixel q) stands for.
vec3 tile_decode(uvec2 s, ivec2 q, Camera cam, bool normals, bool fp32) {
    float z = uintBitsToFloat(s.y);
    if (fp32) {
        vec2 xy = view_xy(q, z, cam.rcp2_size, cam.tan_h, cam.tan_v, cam.center);
        if (normals) {
            precise vec2 d = xy + unpackHalf2x16(s.x);
            xy = d;
        }
        return vec3(xy, z);
    }
    return vec3(unpackHalf2x16(s.x), z);
}

// The fp32 working precision with the engine's normals: the displaced z in fp32 and, in fp16,
// the normal's displacement of xy from the xy rebuilt at the displaced z, divided by the normal
// scale: n.xy - ndc * tan * n.z (perspective; n.xy orthographic). It is a function of the
// normal and the pixel only, so its fp16 rounding is the same at every scene scale (the
// deviation itself, rounded in view units, was not: a different rounding a scale flipped
// accept-radius ties, up to 33/255 between centimetres and metres).
uvec2 engine_fp32_value(vec3 n, float z, ivec2 q, Camera cam) {
    precise float dz = z + n.z * cam.normal_scale;
    vec2 e = n.xy;
    if (!ORTHOGRAPHIC) { // an if: selects on specialization constants (common.glsl)
        precise float ndc_x = (float(q.x) + 0.5) * cam.rcp2_size.x - (1.0 + cam.center.x);
        precise float ndc_y = (float(q.y) + 0.5) * cam.rcp2_size.y - (1.0 + cam.center.y);
        precise float ex = n.x - (ndc_x * cam.tan_h) * n.z;
        precise float ey = n.y - (ndc_y * (-cam.tan_v)) * n.z;
        e = vec2(ex, ey);
    }
    return uvec2(packHalf2x16(e), floatBitsToUint(dz));
}

// The position an engine_fp32_value stands for: xy rebuilt at pixel q (the texel's own, clamped
// as depth_position clamps it) and the displaced z, plus the normal scale times the fp16 term.
vec3 engine_fp32_position(uvec2 s, ivec2 q, Camera cam) {
    float z = uintBitsToFloat(s.y);
    vec2 xy = view_xy(q, z, cam.rcp2_size, cam.tan_h, cam.tan_v, cam.center);
    precise vec2 d = xy + unpackHalf2x16(s.x) * cam.normal_scale;
    return vec3(d, z);
}

// The cached value of slice texel c of a layer read straight from the engine's depth (and
// normals), as common.glsl depth_position reads it.
uvec2 engine_value(sampler2D depth, sampler2D normal, ivec2 c, int factor, ivec2 layer,
                   ivec2 slice_size, ivec2 full_size, Camera cam, bool normals, bool fp32) {
    if (fp32 && normals) {
        ivec2 q = clamp(c, ivec2(0), slice_size - 1) * factor + layer;
        ivec2 src = min(q, full_size - 1);
        float z = view_z(sanitize_depth(texelFetch(depth, src, 0).r), cam.q, cam.q_times_near);
        return engine_fp32_value(engine_normal(normal, src, cam.normal_decode), z, q, cam);
    }
    vec3 v = depth_position(depth, normal, c, factor, layer, slice_size, full_size, cam, normals);
    return tile_encode(v, c * factor + layer, cam, normals, fp32);
}

// The position engine_value's s of slice texel c stands for.
vec3 engine_position(uvec2 s, ivec2 c, int factor, ivec2 layer, ivec2 slice_size, Camera cam,
                     bool normals, bool fp32) {
    if (fp32 && normals) {
        return engine_fp32_position(s, clamp(c, ivec2(0), slice_size - 1) * factor + layer, cam);
    }
    return tile_decode(s, c * factor + layer, cam, normals, fp32);
}

// Fills the tile of the group whose thread 0 computes slice texel `origin` (TILE_READS only;
// the barrier is in uniform control flow: the constant is the same for every invocation).
void tile_fill(ivec2 lt, ivec2 st) {
    if (TILE_READS) {
        [[unroll]] for (int i = 0; i < 4; ++i) {
            ivec2 cell = lt + TILE_FILL[i];
            s_t[cell.y][cell.x] = texel_value(st + TILE_FILL[i] - 16);
        }
        barrier();
    }
}

// The value of slice texel c, at tile cell `cell`.
uvec2 tap_value(ivec2 cell, ivec2 c) {
    if (TILE_READS) {
        return s_t[cell.y][cell.x];
    }
    return texel_value(c);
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

// Taps from the tile (or the texels, TILE_READS false), or depth only (the fallback).
const int TAPS_CACHED = 0;
const int TAPS_DEPTH_ONLY = 1;

// The valley loop of the pixel at position P, tile cell c, slice texel t, its taps from
// `source` (a constant at every call, so each call is its own loop after inlining).
float valley_ao(vec3 P, ivec2 c, ivec2 t, int valleys, int rotation, uint tap_source,
                AoParams ao, int source) {
    float D0 = length(P);
    float occ = 0.0;
    // Unrolled so every fixed tap offset is a constant (a loop over a constant array indexed at
    // run time costs up to 7x on llvmpipe at 16 and 24 valleys).
    [[unroll]] for (int k = 0; k < valleys; ++k) {
        ivec2 o = tap_offset(valleys, k, rotation, tap_source);
        vec3 A;
        vec3 B;
        if (source == TAPS_CACHED) {
            A = texel_position(tap_value(c + o, t + o), t + o);
            B = texel_position(tap_value(c - o, t - o), t - o);
        } else {
            A = depth_only_position(t + o);
            B = depth_only_position(t - o);
        }
        occ += valley(P, D0, A, B, ao.reject_radius, ao.accept_radius, ao.recip_fade_out_dist);
    }
    return finish_ao(occ, valleys, ao.linear_intensity, P.z, ao.view_distance_fade,
                     ao.fade_interval_length);
}

// The AO of the pixel at tile cell c (slice texel t), at position P (its cached position). A
// pixel whose own normal is not usable (`depth_only`) takes the depth-only AO: its taps
// rebuilt without normals, read per tap (rare pixels: no tile of their own).
float tile_ao(vec3 P, ivec2 c, ivec2 t, int valleys, int rotation, uint tap_source, AoParams ao,
              bool depth_only) {
    if (depth_only) {
        return valley_ao(depth_only_position(t), c, t, valleys, rotation, tap_source, ao,
                         TAPS_DEPTH_ONLY);
    }
    return valley_ao(P, c, t, valleys, rotation, tap_source, ao, TAPS_CACHED);
}

#endif
