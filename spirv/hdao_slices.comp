#version 450
// The HDAO pass on pre-processed input (AMD_AOFX_Deinterleave.hlsl, hdao-reference.md 2.3):
// one dispatch over all F*F slices, the slice from the group index (group.x mod F*F), taps in slice
// texels, positions re-projected with the slice's texel offset, the result scattered straight
// into the layer's (scaled) AO image. Built four times: fixed taps or -DRANDOM_TAPS, each
// reading the pre-processed slices (scale < 1) or, with -DDIRECT (scale 1), the engine's depth
// and normals at the slice texels, linearised in the tile fill (no pre-process pass).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

#ifdef CLASSIFY
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in; // a thread tests 16 texels
#else
layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;
#endif

layout(constant_id = 0) const int VALLEYS = 8;
layout(constant_id = 1) const bool USE_NORMALS = false;
layout(constant_id = 2) const uint TAP_SOURCE = 0u;
layout(constant_id = 3) const uint FACTOR = 1u;
layout(constant_id = 4) const bool SCALED = false; // scale < 1: the source texel needs the division

INPUT_SET
#ifdef DIRECT
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;
TILE_SET(1)
#else
layout(set = 1, binding = 0) uniform sampler2DArray u_pre;
layout(set = 1, binding = 1, r8) uniform writeonly image2D u_ao;
TILE_SET(2)
#endif
#ifdef RANDOM_TAPS
PATTERN_SET
#endif

// Same layout as SlicePush in src/passes/layers.rs.
layout(push_constant) uniform Push {
    uvec2 full_size;
    uvec2 scaled_size;
    uvec2 slice_size;
    vec2 rcp2_scaled;
    float tan_h;
    float tan_v;
    float reject_radius;
    float accept_radius;
    float recip_fade_out_dist;
    float linear_intensity;
    float view_distance_fade;
    float view_distance_discard;
    float recip_fade_interval;
    float q;
    float q_times_near;
    float normal_scale;
    uint normal_decode;
} pc;

#ifndef CLASSIFY
// [y][x]: (packHalf2x16(x, y), floatBitsToUint(z)). One array, so that a tap is one shared load
// of two components: as two arrays it was two loads, and llvmpipe runs a loop over the lanes for
// every shared load (0.73x the pass time at 1080p with one array; the output is the same bits).
// In the fp32 working precision .x is the normals' fp16 deviation (0 without normals).
shared uvec2 s_t[64][64];
#endif

uvec2 source_texel(uvec2 p) {
    // At scale 1 the source texel is p itself (the formula reduces to it); skipping the vector
    // integer division matters on CPU rasterisers.
    // (An if, not ?: : a vector select on a specialization constant miscompiles on llvmpipe.)
    if (SCALED) {
        return min(((2u * p + 1u) * pc.full_size) / (2u * pc.scaled_size), pc.full_size - 1u);
    }
    return p;
}

// The position the tile caches for slice texel c of slice (layer, slice) (xy before the fp16
// packing).
vec3 position(ivec2 c, uvec2 layer, int slice) {
    ivec2 cc = clamp(c, ivec2(0), ivec2(pc.slice_size) - 1);
    vec2 xy;
    float z;
#ifdef DIRECT
    {
        // Scale 1: the slice texel cc is the engine's texel cc * F + layer (clamped at the
        // image's edge for the padding slices of an odd size), linearised here in fp32.
        ivec2 q = cc * int(FACTOR) + ivec2(layer);
        ivec2 src = min(q, ivec2(pc.full_size) - 1);
        float d = sanitize_depth(texelFetch(u_depth, src, 0).r);
        z = view_z(d, pc.q, pc.q_times_near);
        if (USE_NORMALS) {
            xy = view_xy(q, z, pc.rcp2_scaled, pc.tan_h, pc.tan_v);
            vec3 n = decode_normal(texelFetch(u_normal, src, 0).xyz, pc.normal_decode);
            precise vec2 dxy = xy + n.xy * pc.normal_scale;
            precise float dz = z + n.z * pc.normal_scale;
            xy = dxy;
            z = dz;
        } else {
            ivec2 qu = c * int(FACTOR) + ivec2(layer);
            xy = view_xy(qu, z, pc.rcp2_scaled, pc.tan_h, pc.tan_v);
        }
    }
#else
    vec4 v = texelFetch(u_pre, ivec3(cc, slice), 0);
    if (USE_NORMALS) {
        xy = v.yz;
        z = v.w;
    } else {
        z = v.x;
        // xy from the unclamped slice coordinate, re-projected to its scaled pixel.
        ivec2 q = c * int(FACTOR) + ivec2(layer);
        xy = view_xy(q, z, pc.rcp2_scaled, pc.tan_h, pc.tan_v);
    }
#endif
    return vec3(xy, z);
}

#ifdef CLASSIFY
// The tile classification (-DCLASSIFY): one group per tile of one slice (x = tile.x * F*F +
// slice, y = tile.y, so that the slices of a tile run as neighbouring groups). A tile with a
// pixel that is neither sky nor beyond the discard distance (the AO pass's own early-out, on the
// same position) is appended to the list the AO pass runs over; the others keep the 1 the AO
// image was cleared to. 8x8 threads a tile, each testing the slice texels (x + 8i, y + 8j).
void main() {
    uint ff = FACTOR * FACTOR;
    int slice = int(gl_WorkGroupID.x % ff);
    uvec2 layer = uvec2(uint(slice) % FACTOR, uint(slice) / FACTOR);
    uvec2 tile = uvec2(gl_WorkGroupID.x / ff, gl_WorkGroupID.y);
    uint need = 0u;
    [[unroll]] for (int j = 0; j < 4; ++j) {
        [[unroll]] for (int i = 0; i < 4; ++i) {
            ivec2 st = ivec2(tile * 32u) + ivec2(gl_LocalInvocationID.xy) + ivec2(8 * i, 8 * j);
            uvec2 p = uvec2(st) * FACTOR + layer;
            if (all(lessThan(uvec2(st), pc.slice_size)) && all(lessThan(p, pc.scaled_size))) {
                float d = texelFetch(u_depth, ivec2(source_texel(p)), 0).r;
                float z;
#ifdef DIRECT
                if (!USE_NORMALS) {
                    // The slice texel is inside: position() would fetch this same texel.
                    z = view_z(sanitize_depth(d), pc.q, pc.q_times_near);
                } else {
                    z = position(st, layer, slice).z;
                }
#else
                z = position(st, layer, slice).z;
#endif
                bool skip = is_sky(d) || z > pc.view_distance_discard;
                need |= skip ? 0u : 1u;
            }
        }
    }
    classify_tile(need != 0u, tile, uint(slice));
}
#else
void load_texel(ivec2 c, uvec2 layer, int slice, ivec2 cell) {
    vec3 v = position(c, layer, slice);
    uint xy = 0u;
    if (FP32_POSITIONS) {
        if (USE_NORMALS) {
            ivec2 q = c * int(FACTOR) + ivec2(layer);
            precise vec2 dev = v.xy - view_xy(q, v.z, pc.rcp2_scaled, pc.tan_h, pc.tan_v);
            xy = packHalf2x16(dev);
        }
    } else {
        xy = packHalf2x16(v.xy);
    }
    s_t[cell.y][cell.x] = uvec2(xy, floatBitsToUint(v.z));
}

// The position cached for slice texel t of slice `layer` (its scaled pixel t * F + layer).
vec3 cached(ivec2 cell, ivec2 t, uvec2 layer) {
    uvec2 s = s_t[cell.y][cell.x];
    float z = uintBitsToFloat(s.y);
    if (FP32_POSITIONS) {
        ivec2 q = t * int(FACTOR) + ivec2(layer);
        vec2 xy = view_xy(q, z, pc.rcp2_scaled, pc.tan_h, pc.tan_v);
        if (USE_NORMALS) {
            precise vec2 d = xy + unpackHalf2x16(s.x);
            xy = d;
        }
        return vec3(xy, z);
    }
    return vec3(unpackHalf2x16(s.x), z);
}

void main() {
    // The group works on a listed tile of one slice.
    uvec3 entry = LISTED_TILE(gl_WorkGroupID.x);
    int slice = int(entry.z);
    uvec2 layer = uvec2(entry.z % FACTOR, entry.z / FACTOR);
    uvec2 tile = entry.xy;
    ivec2 lt = ivec2(gl_LocalInvocationID.xy);
    ivec2 st = ivec2(tile * 32u) + lt; // slice texel
    load_texel(st + ivec2(-16, -16), layer, slice, lt);
    load_texel(st + ivec2(-16, 16), layer, slice, lt + ivec2(0, 32));
    load_texel(st + ivec2(16, -16), layer, slice, lt + ivec2(32, 0));
    load_texel(st + ivec2(16, 16), layer, slice, lt + ivec2(32, 32));
    barrier();

    uvec2 p = uvec2(st) * FACTOR + layer; // the scaled pixel this thread computes
    if (any(greaterThanEqual(uvec2(st), pc.slice_size)) || any(greaterThanEqual(p, pc.scaled_size))) {
        return;
    }
    ivec2 c = lt + 16;
    vec3 P = cached(c, st, layer);
    if (is_sky(texelFetch(u_depth, ivec2(source_texel(p)), 0).r) || P.z > pc.view_distance_discard) {
        imageStore(u_ao, ivec2(p), vec4(1.0));
        return;
    }
    float D0 = length(P);
    float occ = 0.0;
#ifdef RANDOM_TAPS
    int base = int(pattern_rotation(p, FACTOR, uint(slice))) * 32;
#endif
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
        occ += valley(P, D0, cached(c + o, st + o, layer), cached(c - o, st - o, layer),
                      pc.reject_radius, pc.accept_radius, pc.recip_fade_out_dist);
    }
    float ao = finish_ao(occ, VALLEYS, pc.linear_intensity, P.z,
                         pc.view_distance_fade, pc.recip_fade_interval);
    imageStore(u_ao, ivec2(p), vec4(ao));
}
#endif
