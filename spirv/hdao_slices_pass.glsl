// The interface of the AO pass on pre-processed input (AMD_AOFX_Deinterleave.hlsl,
// hdao-reference.md 2.3), shared by its two kernels: hdao_slices_classify.comp lists the tiles
// (of every slice) with a pixel needing AO, hdao_slices.comp computes them. One dispatch covers
// all F*F slices of the layer, taps in slice texels, positions re-projected with the slice's
// texel offset, the result scattered straight into the layer's (scaled) AO image. The positions
// come from the pre-processed slices (scale < 1) or, with -DDIRECT (scale 1, other bindings),
// from the engine's depth and normals at the slice texels, linearised in the tile fill (no
// pre-process pass).

#ifndef AMD_AO_HDAO_SLICES_PASS_GLSL
#define AMD_AO_HDAO_SLICES_PASS_GLSL

#include "common.glsl"

layout(constant_id = 0) const int VALLEYS = 8;
layout(constant_id = 1) const bool USE_NORMALS = false;
layout(constant_id = 2) const uint TAP_SOURCE = 0u;
layout(constant_id = 3) const uint FACTOR = 1u;
layout(constant_id = 4) const bool SCALED = false; // scale < 1: the source texel needs the division

INPUT_SET
#ifdef DIRECT
const bool DIRECT_SOURCE = true;
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;
#define TILE_LIST_BINDING 1
#else
const bool DIRECT_SOURCE = false;
layout(set = 1, binding = 0) uniform sampler2DArray u_pre;
layout(set = 1, binding = 1, r8) uniform writeonly image2D u_ao;
#define TILE_LIST_BINDING 2
#endif
#include "tile_list.glsl"
#include "ao_params.glsl"

// Same layout as SlicePush in src/passes/hdao.rs (a test checks size and offsets).
layout(push_constant) uniform Push {
    uvec2 full_size;
    uvec2 scaled_size;
    uvec2 slice_size;
    vec2 rcp2_scaled;
    float tan_h;
    float tan_v;
    AO_RADII_MEMBERS
    AO_FADE_MEMBERS
    float q;
    float q_times_near;
    float normal_scale;
    uint normal_decode;
    float center_x;      // m_ProjectionCenter
    float center_y;
} pc;

Camera camera() {
    return Camera(pc.rcp2_scaled, pc.q, pc.q_times_near, pc.tan_h, pc.tan_v, pc.normal_scale,
                  pc.normal_decode, vec2(pc.center_x, pc.center_y));
}

// The engine's texel under scaled pixel p (the sky test reads its raw depth).
uvec2 source_texel(uvec2 p) {
    // At scale 1 the source texel is p itself (the formula reduces to it); skipping the vector
    // integer division matters on CPU rasterisers.
    // (An if, not ?: : a vector select on a specialization constant miscompiles on llvmpipe.)
    if (SCALED) {
        return point_source(p, pc.full_size, pc.scaled_size);
    }
    return p;
}

// The position of slice texel c of slice `slice` (at `layer`).
vec3 position(ivec2 c, uvec2 layer, int slice) {
#ifdef DIRECT
    return depth_position(u_depth, u_normal, c, int(FACTOR), ivec2(layer), ivec2(pc.slice_size),
                          ivec2(pc.full_size), camera(), USE_NORMALS);
#else
    return slice_position(u_pre, c, slice, int(FACTOR), ivec2(layer), ivec2(pc.slice_size),
                          camera(), USE_NORMALS);
#endif
}

#endif
