#version 450
// GTAO's upsample (m_GtaoResolution HALF): per full-size pixel of the listed tiles, the AO of
// the half-resolution grid (whose pixel (x, y) is the full-size pixel (2x, 2y), gtao.comp)
// from its up to 4 nearest grid pixels: bilinear weights, each divided by the square of
// (1e-3 + the relative depth difference to this pixel), so that a grid pixel on another surface
// counts for almost nothing and, when all are on other surfaces, the nearest in depth wins. A
// pixel on a grid pixel takes its AO exactly. Sky, and grid pixels beyond the discard distance
// (whose tiles no pass may have written), weigh 0; a pixel with no grid pixel left gets 1.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require

layout(set = 1, binding = 0, r8) uniform writeonly image2D u_out;
#define TILE_LIST_BINDING 1
#include "tile_list.glsl"
layout(set = 1, binding = 2, std430) readonly buffer Src { float u_src[]; };
// The depth pre-filter's levels (gtao_viewz.comp): level 0 (full size) from 0, level 1 (the
// grid) from `grid_offset`.
layout(set = 1, binding = 3, std430) readonly buffer Z { float u_z[]; };

// Same layout as UpsamplePush in src/passes/gtao_upsample.rs.
layout(push_constant) uniform Push {
    uvec2 size;
    uvec2 grid;
    uint grid_offset;
    float view_distance_discard;
} pc;

// One invocation a 2x2 quad of full-size pixels, (2x, 2y) to (2x + 1, 2y + 1): they share the
// grid pixels (x, y) to (x + 1, y + 1), read once. 16x16 quads cover a 32x32 tile of the list.
layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

bool beyond(float z) {
    return isinf(z) || z > pc.view_distance_discard;
}

void main() {
    ivec2 g0 = ivec2(listed_tile(gl_WorkGroupID.x).xy) * 16 + ivec2(gl_LocalInvocationID.xy);
    ivec2 p0 = g0 * 2;
    if (any(greaterThanEqual(uvec2(p0), pc.size))) {
        return;
    }
    // The four grid pixels (g0 + o, o in {0, 1}²): whether each counts at all, its z and AO.
    bool usable[4];
    float zg[4];
    float ag[4];
    [[unroll]] for (int k = 0; k < 4; ++k) {
        ivec2 g = g0 + ivec2(k & 1, k >> 1);
        usable[k] = all(lessThan(g, ivec2(pc.grid)));
        zg[k] = 0.0;
        ag[k] = 1.0;
        if (usable[k]) {
            uint i = uint(g.y) * pc.grid.x + uint(g.x);
            zg[k] = u_z[pc.grid_offset + i];
            ag[k] = u_src[i];
            usable[k] = !beyond(zg[k]);
        }
    }
    [[unroll]] for (int q = 0; q < 4; ++q) {
        ivec2 p = p0 + ivec2(q & 1, q >> 1);
        if (any(greaterThanEqual(uvec2(p), pc.size))) {
            continue;
        }
        float z = u_z[uint(p.y) * pc.size.x + uint(p.x)];
        float ao = 1.0;
        if (!beyond(z)) {
            vec2 fr = vec2(q & 1, q >> 1) * 0.5;
            float sum = 0.0;
            float wsum = 0.0;
            [[unroll]] for (int k = 0; k < 4; ++k) {
                ivec2 o = ivec2(k & 1, k >> 1);
                float wb = (o.x == 1 ? fr.x : 1.0 - fr.x) * (o.y == 1 ? fr.y : 1.0 - fr.y);
                if (wb > 0.0 && usable[k]) {
                    float d = 1e-3 + abs(zg[k] - z) / z;
                    float w = wb / (d * d);
                    sum += w * ag[k];
                    wsum += w;
                }
            }
            if (wsum > 0.0) {
                ao = sum / wsum;
            }
        }
        imageStore(u_out, p, vec4(ao));
    }
}
