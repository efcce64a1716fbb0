#version 450
// GTAO (m_Technique GTAO): horizon-based ambient occlusion after Jimenez et al. 2016, with the
// visibility bitmask of Therrien, Levesque and Gilet 2023 when the thickness is > 0. One thread a
// pixel of one 32x32 tile the classification listed (hdao_classify.comp, depth only); every
// position in fp32 from the engine's depth with the library's depth conventions (common.glsl).
// The CPU reference (src/testkit/gtao_ref.rs) is written separately from this file; the math is
// in docs/algorithm.md.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 1) const bool USE_NORMALS = false;

INPUT_SET
layout(set = 1, binding = 0, r8) uniform writeonly image2D u_ao;
#define TILE_LIST_BINDING 1
#include "tile_list.glsl"

// Same layout as GtaoPush in src/passes/gtao.rs (a test checks the offsets).
layout(push_constant) uniform Push {
    uvec2 size;
    vec2 rcp2_size;            // 2 / size
    float q;
    float q_times_near;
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
} pc;

layout(local_size_x = 32, local_size_y = 32, local_size_z = 1) in;

const float PI = 3.14159265358979;
const float HALF_PI = 1.57079632679490;
const int SECTORS = 32;

vec3 position_at(ivec2 p, float d) {
    float z = view_z(d, pc.q, pc.q_times_near);
    return vec3(view_xy(p, z, pc.rcp2_size, pc.tan_h, pc.tan_v), z);
}

bool inside(ivec2 p) {
    return all(greaterThanEqual(p, ivec2(0))) && all(lessThan(p, ivec2(pc.size)));
}

bool finite3(vec3 v) {
    return !(any(isinf(v)) || any(isnan(v)));
}

// Integer noise, so that the reference reproduces it bit for bit: the slice rotation is Roberts'
// R2 dither (fract(a1 x + a2 y), 32-bit fixed point) advanced by the golden ratio per frame; the
// step offset is a hash of (x, y, frame).
uint hash32(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

float unit_float(uint u) {
    return float(u >> 8) * (1.0 / 16777216.0);
}

vec2 pixel_noise(uvec2 p, uint frame) {
    uint r = p.x * 3242174889u + p.y * 2447445414u + frame * 2654435769u;
    uint s = hash32(p.x ^ hash32(p.y ^ hash32(frame)));
    return vec2(unit_float(r), unit_float(s));
}

// The normal from depth: per axis the neighbour with the smaller depth difference (so that an
// edge does not smear), facing the camera; -V when no neighbour gives one.
vec3 depth_normal(ivec2 g, vec3 P, vec3 V) {
    vec3 nb[4];
    bool ok[4];
    ivec2 off[4] = ivec2[4](ivec2(-1, 0), ivec2(1, 0), ivec2(0, -1), ivec2(0, 1));
    for (int i = 0; i < 4; ++i) {
        ivec2 q = g + off[i];
        ok[i] = inside(q);
        nb[i] = ok[i] ? position_at(q, sanitize_depth(texelFetch(u_depth, q, 0).r)) : P;
        ok[i] = ok[i] && finite3(nb[i]);
    }
    vec3 dx = vec3(0.0);
    if (ok[0] && (!ok[1] || abs(nb[0].z - P.z) <= abs(nb[1].z - P.z))) {
        dx = P - nb[0];
    } else if (ok[1]) {
        dx = nb[1] - P;
    }
    vec3 dy = vec3(0.0);
    if (ok[2] && (!ok[3] || abs(nb[2].z - P.z) <= abs(nb[3].z - P.z))) {
        dy = P - nb[2];
    } else if (ok[3]) {
        dy = nb[3] - P;
    }
    // dx points right, dy down the image: cross(dx, dy) faces the camera.
    vec3 n = cross(dx, dy);
    float l = length(n);
    if (!(l > 0.0) || !finite3(n)) {
        return -V;
    }
    return n / l;
}

// The signed cosine-weighted integral over the slice from angle 0 (the view vector) to t, for
// the projected normal at angle n: the integrand is cos(t - n) |sin t|.
float arc(float t, float n) {
    float g = 0.25 * (-cos(2.0 * t - n) + cos(n) + 2.0 * t * sin(n));
    return t >= 0.0 ? g : -g;
}

// A sample's weight: 1 within the radius, falling linearly to 0 over the last `falloff` of it.
float falloff_weight(float dist) {
    if (pc.falloff > 0.0) {
        return clamp((pc.radius - dist) / (pc.falloff * pc.radius), 0.0, 1.0);
    }
    return dist < pc.radius ? 1.0 : 0.0;
}

void main() {
    ivec2 g = ivec2(listed_tile(gl_WorkGroupID.x).xy) * 32 + ivec2(gl_LocalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(g), pc.size))) {
        return;
    }
    float raw = texelFetch(u_depth, g, 0).r;
    vec3 P = position_at(g, sanitize_depth(raw));
    if (!needs_ao(raw, P.z, pc.view_distance_discard)) {
        imageStore(u_ao, g, vec4(1.0));
        return;
    }
    vec3 V;
    if (ORTHOGRAPHIC) {
        V = vec3(0.0, 0.0, -1.0);
    } else {
        V = normalize(-P);
    }
    vec3 N;
    if (USE_NORMALS) {
        vec3 n = decode_normal(texelFetch(u_normal, g, 0).xyz, pc.normal_decode);
        float l = length(n);
        if (l > 1e-6 && finite3(n)) {
            N = n / l;
        } else {
            N = depth_normal(g, P, V);
        }
    } else {
        N = depth_normal(g, P, V);
    }

    // Pixels per view unit along x and y at this depth.
    float sx = float(pc.size.x) * 0.5 / pc.tan_h;
    float sy = float(pc.size.y) * 0.5 / pc.tan_v;
    if (!ORTHOGRAPHIC) {
        sx /= P.z;
        sy /= P.z;
    }
    float ao = 1.0;
    if (pc.radius * min(sx, sy) >= 1.0) {
        vec2 xi = pixel_noise(uvec2(g), pc.frame);
        float visible = 0.0;
        float open = 0.0;
        for (uint k = 0u; k < pc.slices; ++k) {
            float phi = (float(k) + xi.x) * PI / float(pc.slices);
            vec2 dir = vec2(cos(phi), sin(phi)); // pixels, y down
            vec2 dv = vec2(dir.x / sx, -dir.y / sy); // view units per pixel along dir
            float r_px = min(pc.radius / length(dv), pc.max_radius_px);
            vec3 D = normalize(vec3(dv, 0.0));
            vec3 ortho_dir = D - dot(D, V) * V;
            vec3 axis = normalize(cross(D, V));
            vec3 pn = N - axis * dot(N, axis);
            float len = length(pn);
            if (!(len > 1e-6)) {
                continue;
            }
            float cos_n = clamp(dot(pn, V) / len, -1.0, 1.0);
            float n = sign(dot(pn, ortho_dir)) * acos(cos_n);
            float lo = n - HALF_PI;
            float hi = n + HALF_PI;
            // Classic: the cosines of the highest horizon each side (-1: negative, 1: positive),
            // starting at the hemisphere's edge. Bitmask: the occluded sectors of [lo, hi].
            float edge_neg = cos(lo);
            float edge_pos = cos(hi);
            float hc_neg = edge_neg;
            float hc_pos = edge_pos;
            uint mask = 0u;
            for (int side = -1; side <= 1; side += 2) {
                for (uint j = 0u; j < pc.steps; ++j) {
                    float t = (float(j) + xi.y) / float(pc.steps);
                    float off = max(t * t * r_px, 1.0);
                    ivec2 s = ivec2(floor(vec2(g) + 0.5 + float(side) * off * dir));
                    if (!inside(s)) {
                        break;
                    }
                    float sraw = texelFetch(u_depth, s, 0).r;
                    if (is_sky(sraw)) {
                        continue;
                    }
                    vec3 S = position_at(s, sanitize_depth(sraw));
                    vec3 w = S - P;
                    float dist = length(w);
                    if (!(dist > 0.0) || !finite3(w)) {
                        continue;
                    }
                    float weight = falloff_weight(dist);
                    float c = dot(w, V) / dist;
                    if (pc.thickness > 0.0) {
                        if (weight < 0.5) {
                            continue;
                        }
                        vec3 ray;
                        if (ORTHOGRAPHIC) {
                            ray = vec3(0.0, 0.0, 1.0);
                        } else {
                            ray = normalize(S);
                        }
                        vec3 wb = S + pc.thickness * ray - P;
                        float cb = dot(wb, V) / length(wb);
                        float tf = float(side) * acos(clamp(c, -1.0, 1.0));
                        float tb = float(side) * acos(clamp(cb, -1.0, 1.0));
                        float u0 = clamp((min(tf, tb) - lo) / PI, 0.0, 1.0);
                        float u1 = clamp((max(tf, tb) - lo) / PI, 0.0, 1.0);
                        // Sectors whose centre (i + 0.5) / 32 lies in [u0, u1].
                        int i0 = int(ceil(u0 * float(SECTORS) - 0.5));
                        int i1 = min(int(floor(u1 * float(SECTORS) - 0.5)), SECTORS - 1);
                        if (i0 <= i1) {
                            uint count = uint(i1 - i0 + 1);
                            uint bits = count >= 32u ? 0xffffffffu : ((1u << count) - 1u);
                            mask |= bits << uint(i0);
                        }
                    } else {
                        float h = mix(side < 0 ? edge_neg : edge_pos, c, weight);
                        if (side < 0) {
                            hc_neg = max(hc_neg, h);
                        } else {
                            hc_pos = max(hc_pos, h);
                        }
                    }
                }
            }
            float slice_open = arc(hi, n) - arc(lo, n);
            float slice_visible;
            if (pc.thickness > 0.0) {
                // Each unoccluded sector counts with its exact cosine-weighted integral.
                slice_visible = 0.0;
                bool run = false;
                float start = 0.0;
                for (int i = 0; i <= SECTORS; ++i) {
                    bool occluded = i == SECTORS || ((mask >> uint(i)) & 1u) != 0u;
                    float a = lo + float(i) * (PI / float(SECTORS));
                    if (!occluded && !run) {
                        start = arc(a, n);
                        run = true;
                    } else if (occluded && run) {
                        slice_visible += arc(a, n) - start;
                        run = false;
                    }
                }
            } else {
                float h0 = clamp(-acos(clamp(hc_neg, -1.0, 1.0)), lo, hi);
                float h1 = clamp(acos(clamp(hc_pos, -1.0, 1.0)), lo, hi);
                slice_visible = max(arc(h1, n) - arc(h0, n), 0.0);
            }
            visible += len * slice_visible;
            open += len * slice_open;
        }
        // The ratio to what the same slices give unoccluded: exactly 1 on an open surface.
        float v = open > 0.0 ? clamp(visible / open, 0.0, 1.0) : 1.0;
        ao = pow(clamp(1.0 - pc.intensity * (1.0 - v), 0.0, 1.0), pc.power);
    }
    float fade = clamp((P.z - pc.view_distance_fade) / pc.fade_interval_length, 0.0, 1.0);
    imageStore(u_ao, g, vec4(mix(ao, 1.0, fade)));
}
