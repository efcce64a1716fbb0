#version 450
// GTAO (m_Technique GTAO): horizon-based ambient occlusion after Jimenez et al. 2016, with the
// visibility bitmask of Therrien, Levesque and Gilet 2023 when the thickness is > 0. One thread a
// pixel (HALF: a pixel of the half-resolution grid) of one 32x32 tile the pre-filter listed
// (gtao_viewz.comp); every position in fp32 from the pre-filter's view z.
// The CPU reference (src/testkit/gtao_ref.rs) is written separately from this file; the math is
// in docs/algorithm.md.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

layout(constant_id = 1) const bool USE_NORMALS = false;
// m_Thickness > 0: the visibility bitmask, else the classic horizons. A specialization, not a
// branch on the push constant: llvmpipe runs both sides of a branch it cannot prove uniform, and
// the bitmask's step code cost the classic horizons a third of their time (measured at 1080p).
// The plan builds both pipelines; each frame picks one by its thickness.
layout(constant_id = 2) const bool BITMASK = false;
// m_GtaoResolution HALF: one thread a pixel of the half-resolution grid, the full-size pixels
// (2x, 2y) (pre-filter level 1); a group is still one 32x32 tile of the full image (16x16
// threads, specialization constants 15 and 16), and the AO (with the edges) always goes to the
// buffer, which the denoiser and then the upsample (gtao_upsample.comp) read.
layout(constant_id = 14) const bool HALF = false;

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;
#define TILE_LIST_BINDING 1
#include "tile_list.glsl"
// With the denoiser on: the AO (its first pass reads it) and the edges (left, right, up, down
// packed as unorm8; 1: the same surface, 0: a discontinuity), one a pixel, row-major (storage
// buffers: llvmpipe reads one far faster than an image).
layout(set = 1, binding = 2, std430) writeonly buffer Noisy { float u_noisy[]; };
layout(set = 1, binding = 4, std430) writeonly buffer Edges { uint u_edges[]; };
// The depth pre-filter's view z (+INF: sky), full size and 1/2, 1/4, 1/8, one level after the
// other, row-major (gtao_viewz.comp).
layout(set = 1, binding = 3, std430) readonly buffer Z { float u_z[]; };

// Same layout as GtaoPush in src/passes/gtao.rs (a test checks the offsets).
layout(push_constant) uniform Push {
    uvec2 size;
    vec2 rcp2_size;            // 2 / size
    float tan_h;
    float tan_v;
    float radius;              // m_WorldRadius
    float thickness;           // m_Thickness (0: classic horizons)
    float falloff;             // m_FalloffRange
    float intensity;
    float power;
    float view_distance_fade;
    float view_distance_discard;
    float fade_interval_length; // discard - fade (divided by, as the HDAO kernel does)
    float max_radius_px;       // the screen radius's clamp
    uint slices;
    uint steps;
    uint frame;
    uint normal_decode;
    uint flags;                // 1: the denoiser runs (write the edges); 2: the AO goes to
                               // u_noisy (the denoiser or the upsample reads it)
    uvec4 level_offset;        // where each level starts in u_z
    uvec4 level_width;
    float center_x;            // m_ProjectionCenter
    float center_y;
} pc;

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;
layout(local_size_x_id = 15, local_size_y_id = 16) in;

const float PI = 3.14159265358979;
const float HALF_PI = 1.57079632679490;
const int SECTORS = 32;

// The view-space position at the full-size pixel coordinate c (texel centres at +0.5) and view z.
vec3 position_xy(vec2 c, float z) {
    vec2 ndc = c * pc.rcp2_size - (1.0 + vec2(pc.center_x, pc.center_y));
    if (ORTHOGRAPHIC) {
        return vec3(ndc.x * pc.tan_h, -ndc.y * pc.tan_v, z);
    }
    return vec3(ndc.x * z * pc.tan_h, -ndc.y * z * pc.tan_v, z);
}

// The pixels this pass computes: every one, or level 1's (HALF: ceil(size / 2)).
uvec2 grid_size() {
    return HALF ? (pc.size + 1u) >> 1 : pc.size;
}

// The index of grid pixel p in the AO and edge buffers.
uint pixel_index(ivec2 p) {
    return uint(p.y) * grid_size().x + uint(p.x);
}

// The AO goes to the layer's image, or to the buffer the denoiser or the upsample reads.
void store_ao(ivec2 g, float ao) {
    if ((pc.flags & 2u) != 0u) {
        u_noisy[pixel_index(g)] = ao;
    } else {
        imageStore(u_ao, g, vec4(ao));
    }
}

float z_at(ivec2 p) {
    return u_z[uint(p.y) * pc.size.x + uint(p.x)];
}

// A step's view z and the full-size pixel centre it belongs to: level 0 below 16 pixels from the
// centre, then one level coarser per doubling (level k holds the pixels (x, y) * 2^k, see
// gtao_viewz.comp): far steps snap to a coarser grid of the same pixels. A level's texel is at
// most 1/8 of the step's offset (measured: as fast as 1/4 on llvmpipe, 0.06 dB better on the
// meshes, 0.26 on the analytic scenes; full-size reads everywhere 0.06 dB better again, but up
// to 1.5x the horizon pass's time).
vec3 step_sample(ivec2 s, float off) {
    int level = off < 16.0 ? 0 : (off < 32.0 ? 1 : (off < 64.0 ? 2 : 3));
    ivec2 t = s >> level;
    float z = u_z[pc.level_offset[level] + uint(t.y) * pc.level_width[level] + uint(t.x)];
    return vec3(vec2(t << level) + 0.5, z);
}

bool inside(ivec2 p) {
    return all(greaterThanEqual(p, ivec2(0))) && all(lessThan(p, ivec2(pc.size)));
}

bool finite3(vec3 v) {
    return !(any(isinf(v)) || any(isnan(v)));
}

// The noise, reproduced bit for bit by the reference: the slice rotation is Roberts' R2 dither
// (fract(a1 x + a2 y), 32-bit fixed point) advanced by the golden ratio per frame; the step
// offset is interleaved gradient noise (Jimenez 2014), shifted 5.588238 pixels a frame, in
// `precise` f32 (no fused multiply-add, the reference's rounding). Both differ between
// neighbours the way the 3x3 denoiser averages best.
float unit_float(uint u) {
    return float(u >> 8) * (1.0 / 16777216.0);
}

vec2 pixel_noise(uvec2 p, uint frame) {
    uint r = p.x * 3242174889u + p.y * 2447445414u + frame * 2654435769u;
    precise float fx = float(p.x) + 5.588238 * float(frame % 64u);
    precise float inner = 0.06711056 * fx + 0.00583715 * float(p.y);
    precise float f = inner - floor(inner);
    precise float outer = 52.982918 * f;
    return vec2(unit_float(r), outer - floor(outer));
}

// The normal from depth (neighbours `spacing` pixels away): per axis the neighbour with the smaller depth difference (so that an
// edge does not smear), facing the camera; -V when no neighbour gives one. `zn`: the left,
// right, upper and lower neighbours' view z (+INF outside the image or sky).
vec3 depth_normal(ivec2 g, int spacing, vec3 P, vec3 V, vec4 zn) {
    vec3 nb[4];
    ivec2 off[4] = ivec2[4](ivec2(-1, 0), ivec2(1, 0), ivec2(0, -1), ivec2(0, 1));
    for (int i = 0; i < 4; ++i) {
        nb[i] = position_xy(vec2(g + spacing * off[i]) + 0.5, zn[i]);
    }
    bool ok[4] = bool[4](!isinf(zn[0]), !isinf(zn[1]), !isinf(zn[2]), !isinf(zn[3]));
    vec3 dx = vec3(0.0);
    if (ok[0] && (!ok[1] || abs(zn[0] - P.z) <= abs(zn[1] - P.z))) {
        dx = P - nb[0];
    } else if (ok[1]) {
        dx = nb[1] - P;
    }
    vec3 dy = vec3(0.0);
    if (ok[2] && (!ok[3] || abs(zn[2] - P.z) <= abs(zn[3] - P.z))) {
        dy = P - nb[2];
    } else if (ok[3]) {
        dy = nb[3] - P;
    }
    vec3 n = cross(dx, dy);
    float l = length(n);
    if (!(l > 0.0) || !finite3(n)) {
        return V;
    }
    n /= l;
    return dot(n, V) < 0.0 ? -n : n;
}

// The denoiser's edge weight toward each neighbour: 1 while the neighbour lies on the pixel's
// surface (its z off by less than 0.5 % of the pixel's from both the pixel's and the straight
// line through the opposite neighbour), falling to 0 at 1.5 %.
vec4 edges_of(float z, vec4 zn) {
    vec4 d = zn - z;
    vec4 planar = abs(d + d.yxwz);
    vec4 dev = min(abs(d), planar) / z;
    vec4 e = clamp(1.5 - dev * 100.0, 0.0, 1.0);
    return mix(e, vec4(0.0), isinf(zn));
}

// acos to about 7e-5 rad (Abramowitz & Stegun 4.4.45): llvmpipe's acos is several times the
// cost, and the AO's error from this is far below one 8-bit step.
float fast_acos(float x) {
    float a = abs(x);
    float r = sqrt(max(1.0 - a, 0.0)) * (1.5707288 + a * (-0.2121144 + a * (0.0742610 - 0.0187293 * a)));
    return x >= 0.0 ? r : PI - r;
}

// The cosine-weighted measure of the slice from angle 0 (the view vector) to the signed angle t
// of cosine c and sine s (the integral of cos(u - n) |sin u| over [0, t], signed like t), for
// the projected normal at angle n: trigonometry-free, cos(2t - n) = cos 2t cos n + sin 2t sin n.
float arc_cs(float t, float c, float s, float cos_n, float sin_n) {
    float g = 0.25 * (cos_n + 2.0 * t * sin_n - ((2.0 * c * c - 1.0) * cos_n + 2.0 * s * c * sin_n));
    return t >= 0.0 ? g : -g;
}

// The signed angle on side `side` (+1: along the slice direction, -1: against it) whose cosine
// against the view vector is c, with its sine.
vec2 side_angle(float c, float side) {
    return vec2(side * fast_acos(c), side * sqrt(max(1.0 - c * c, 0.0)));
}

// A sample's weight: 1 within the radius, falling linearly to 0 over the last `falloff` of it
// (`falloff_mul` = 1 / (falloff * radius), once a pixel). Both sides computed, then selected:
// no division in the step.
float falloff_weight(float dist, float falloff_mul) {
    float ramp = clamp((pc.radius - dist) * falloff_mul, 0.0, 1.0);
    return pc.falloff > 0.0 ? ramp : (dist < pc.radius ? 1.0 : 0.0);
}

void main() {
    // g: the grid pixel (its noise, its buffer entry); f: the full-size pixel it is.
    int spacing = HALF ? 2 : 1;
    ivec2 g = ivec2(listed_tile(gl_WorkGroupID.x).xy) * (32 / spacing) + ivec2(gl_LocalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), grid_size()))) {
        return;
    }
    ivec2 f = g * spacing;
    float zc = z_at(f);
    if (isinf(zc) || zc > pc.view_distance_discard) {
        store_ao(g, 1.0);
        if ((pc.flags & 1u) != 0u) {
            u_edges[pixel_index(g)] = 0u;
        }
        return;
    }
    vec3 P = position_xy(vec2(f) + 0.5, zc);
    vec3 V;
    if (ORTHOGRAPHIC) {
        V = vec3(0.0, 0.0, -1.0);
    } else {
        V = normalize(-P);
    }
    ivec2 last = ivec2(pc.size) - 1;
    ivec2 last_grid = ivec2(grid_size()) - 1;
    vec4 zn = vec4(uintBitsToFloat(0x7f800000u));
    bool need_nb = (pc.flags & 1u) != 0u;
    vec3 N = vec3(0.0);
    bool have_n = false;
    if (USE_NORMALS) {
        vec3 n = decode_normal(texelFetch(u_normal, f, 0).xyz, pc.normal_decode);
        float l = length(n);
        have_n = l > 1e-6 && finite3(n);
        if (have_n) {
            N = n / l;
        }
    }
    if (need_nb || !have_n) {
        // The grid's neighbours (HALF: level 1's, two full-size pixels away).
        if (g.x > 0) zn.x = z_at(f + ivec2(-spacing, 0));
        if (g.x < last_grid.x) zn.y = z_at(f + ivec2(spacing, 0));
        if (g.y > 0) zn.z = z_at(f + ivec2(0, -spacing));
        if (g.y < last_grid.y) zn.w = z_at(f + ivec2(0, spacing));
    }
    if (!have_n) {
        N = depth_normal(f, spacing, P, V, zn);
    }
    if (need_nb) {
        // Neighbours beyond the discard distance may lie in tiles no pass writes: weight 0.
        vec4 ze = mix(zn, vec4(uintBitsToFloat(0x7f800000u)), greaterThan(zn, vec4(pc.view_distance_discard)));
        u_edges[pixel_index(g)] = packUnorm4x8(edges_of(zc, ze));
    }

    // Pixels per view unit along x and y at this depth.
    float sx = float(pc.size.x) * 0.5 / pc.tan_h;
    float sy = float(pc.size.y) * 0.5 / pc.tan_v;
    if (!ORTHOGRAPHIC) {
        sx /= P.z;
        sy /= P.z;
    }
    float ao = 1.0;
    // abs: rows bottom-up (m_ImageYDirection) negate tan_v, and with it sy.
    if (pc.radius * min(sx, abs(sy)) >= 1.0) {
        vec2 xi = pixel_noise(uvec2(g), pc.frame);
        const bool bitmask = BITMASK;
        float falloff_mul = pc.falloff > 0.0 ? 1.0 / (pc.falloff * pc.radius) : 0.0;
        float visible = 0.0;
        float open = 0.0;
        vec2 pg = vec2(f) + 0.5;
        // The slices' directions: the noise's rotation, then turned by pi / slices each (one
        // sin and cos a pixel, not a slice).
        float phi0 = xi.x * PI / float(pc.slices);
        vec2 dir = vec2(cos(phi0), sin(phi0)); // pixels, y down
        vec2 turn = vec2(cos(PI / float(pc.slices)), sin(PI / float(pc.slices)));
        float thick2 = pc.thickness * pc.thickness;
        for (uint k = 0u; k < pc.slices; ++k) {
            if (k > 0u) {
                dir = vec2(dir.x * turn.x - dir.y * turn.y, dir.x * turn.y + dir.y * turn.x);
            }
            vec2 dv = vec2(dir.x / sx, -dir.y / sy); // view units per pixel along dir
            float rl = inversesqrt(dot(dv, dv));
            float r_px = min(pc.radius * rl, pc.max_radius_px);
            vec3 D = vec3(dv * rl, 0.0);
            vec3 ortho_dir = D - dot(D, V) * V;
            vec3 axis = cross(D, V);
            vec3 pn = N - axis * (dot(N, axis) / dot(axis, axis));
            float len = length(pn);
            if (!(len > 1e-6)) {
                continue;
            }
            float cos_n = clamp(dot(pn, V) / len, -1.0, 1.0);
            float sgn = dot(pn, ortho_dir) >= 0.0 ? 1.0 : -1.0;
            float n = sgn * fast_acos(cos_n);
            float sin_n = sgn * sqrt(max(1.0 - cos_n * cos_n, 0.0));
            // The cosine-weighted measure of the half disc [n - pi/2, n + pi/2], and of
            // [n - pi/2, 0] (negative: the measure from 0 back to n - pi/2).
            float slice_open = cos_n + n * sin_n;
            float base = -0.5 * (cos_n + (n - HALF_PI) * sin_n);
            // Classic: the cosines of the highest horizon each side, from the half disc's edges
            // (cos(n + pi/2) = -sin n on the positive side, cos(n - pi/2) = sin n on the
            // negative): a horizon never leaves the half disc. Bitmask: 32 sectors of equal
            // cosine-weighted measure, so that the visible fraction is a bit count.
            float hc_pos = -sin_n;
            float hc_neg = sin_n;
            uint mask = 0u;
            float to_unit = 1.0 / slice_open;
            // Both sides in one iteration and no branch in the step (llvmpipe runs 8 pixels in
            // lock step: masks are cheaper than divergent control flow). A step outside the image
            // reads a clamped texel and counts for nothing; once outside, the further steps along
            // the same ray are too (the search's break).
            // The steps are spread evenly over the radius: every occluder within R counts the
            // same, at any distance (a denser start, the t^2 of XeGTAO's default, measured 0.35
            // dB worse on the mesh scenes and 1 dB on the analytic ones).
            for (uint j = 0u; j < pc.steps; ++j) {
                float t = (float(j) + xi.y) / float(pc.steps);
                float off = max(t * r_px, 1.0);
                [[unroll]] for (int side = 0; side < 2; ++side) {
                    float fs = side == 0 ? -1.0 : 1.0;
                    float edge = -fs * sin_n; // the half disc's edge on this side, as a cosine
                    ivec2 s = ivec2(floor(pg + fs * off * dir));
                    bool valid = inside(s);
                    vec3 sz = step_sample(clamp(s, ivec2(0), last), off);
                    vec3 w = position_xy(sz.xy, sz.z) - P;
                    float d2 = dot(w, w);
                    float wv = dot(w, V);
                    float rd = inversesqrt(d2);
                    float dist = d2 * rd;
                    valid = valid && !isinf(sz.z) && dist > 0.0 && !isinf(d2);
                    float weight = falloff_weight(dist, falloff_mul);
                    float c = clamp(wv * rd, -1.0, 1.0);
                    if (bitmask) {
                        // The back face: the sample pushed away from the eye by the thickness
                        // along the pixel's view direction. Both cosines clamped to the half disc.
                        float cb = (wv - pc.thickness) * inversesqrt(d2 - 2.0 * pc.thickness * wv + thick2);
                        float cf = clamp(c, edge, 1.0);
                        cb = clamp(cb, edge, 1.0);
                        vec2 af = side_angle(cf, fs);
                        vec2 ab = side_angle(cb, fs);
                        float uf = (arc_cs(af.x, cf, af.y, cos_n, sin_n) - base) * to_unit;
                        float ub = (arc_cs(ab.x, cb, ab.y, cos_n, sin_n) - base) * to_unit;
                        // Sectors whose centre (i + 0.5) / 32 lies between the two.
                        int i0 = clamp(int(ceil(min(uf, ub) * float(SECTORS) - 0.5)), 0, SECTORS);
                        int i1 = clamp(int(floor(max(uf, ub) * float(SECTORS) - 0.5)), -1, SECTORS - 1);
                        uint count = uint(max(i1 - i0 + 1, 0));
                        uint bits = count >= 32u ? 0xffffffffu : ((1u << count) - 1u);
                        bool hit = valid && weight >= 0.5 && count > 0u;
                        mask |= hit ? (bits << uint(min(i0, 31))) : 0u;
                    } else {
                        float h = valid ? mix(edge, c, weight) : edge;
                        if (side == 0) {
                            hc_neg = max(hc_neg, h);
                        } else {
                            hc_pos = max(hc_pos, h);
                        }
                    }
                }
            }
            float slice_visible;
            if (bitmask) {
                slice_visible = slice_open * float(32 - bitCount(mask)) * (1.0 / 32.0);
            } else {
                hc_neg = min(hc_neg, 1.0);
                hc_pos = min(hc_pos, 1.0);
                vec2 a0 = side_angle(hc_neg, -1.0);
                vec2 a1 = side_angle(hc_pos, 1.0);
                slice_visible = max(arc_cs(a1.x, hc_pos, a1.y, cos_n, sin_n) - arc_cs(a0.x, hc_neg, a0.y, cos_n, sin_n), 0.0);
            }
            visible += len * slice_visible;
            open += len * slice_open;
        }
        // The ratio to what the same slices give unoccluded: exactly 1 on an open surface.
        float v = open > 0.0 ? clamp(visible / open, 0.0, 1.0) : 1.0;
        ao = clamp(1.0 - pc.intensity * (1.0 - v), 0.0, 1.0);
        if (pc.power != 1.0) {
            ao = pow(ao, pc.power);
        }
    }
    float fade = clamp((zc - pc.view_distance_fade) / pc.fade_interval_length, 0.0, 1.0);
    store_ao(g, mix(ao, 1.0, fade));
}
