// The interface of the AO pass over a full-resolution layer without de-interleaving (AMD's v1.0
// design: the depth is linearised while the tile is filled, no pre-process pass), shared by its
// two kernels: hdao_classify.comp lists the tiles with a pixel needing AO, hdao.comp computes
// them. Specialization constants, bindings, the push block, and the kernel's inputs from them.

#ifndef AMD_AO_HDAO_PASS_GLSL
#define AMD_AO_HDAO_PASS_GLSL

#include "common.glsl"

layout(constant_id = 0) const int VALLEYS = 8;          // 8, 16, 24 or 32 pairs
layout(constant_id = 1) const bool USE_NORMALS = false;
layout(constant_id = 2) const uint TAP_SOURCE = 0u;     // random taps: 0 storage buffer (CB), 1 texel buffer (SRV)

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;
#define TILE_LIST_BINDING 1
#include "tile_list.glsl"

#include "hdao_push.glsl"

Camera camera() {
    return Camera(pc.rcp2_size, pc.q, pc.q_times_near, pc.tan_h, pc.tan_v, pc.normal_scale,
                  pc.normal_decode, vec2(pc.center_x, pc.center_y));
}

// The position of pixel p (clamped at the image's edge for the texel it reads).
vec3 position(ivec2 p) {
    return depth_position(u_depth, u_normal, p, 1, ivec2(0), ivec2(pc.size), ivec2(pc.size),
                          camera(), USE_NORMALS);
}

#endif
