#version 450
// Benchmark only (src/testkit/xegtao.rs): an XeGTAO-style GTAO, the "widely used GTAO
// implementation" an engine programmer would pick instead of this library, at its High preset
// (3 slices x 3 steps a side, one denoiser pass, fp32 depths). Written from Intel XeGTAO's
// published algorithm, formulas and default constants (docs/quality.md, "The XeGTAO-style
// baseline"), not from its code; src/testkit/xegtao_ref.rs is the same algorithm on the CPU.
// Standalone: it uses nothing of the library's kernels. Positions in fp32 from hardware depth
// with the exact projection (x right, y up, z forward). Built three times:
// -DPREFILTER: view z of depth level pc.level (0: from the depth image; 1-4: the falloff-weighted
//   mean of 2x2 texels of the level above), all five in one buffer;
// (default) the main pass: per pixel the edges for the denoiser and the 8-bit working term;
// -DDENOISE: XeGTAO's edge-aware 3x3 denoiser, its final pass, into the output image.
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(push_constant) uniform Push {
    uvec2 size;
    float q;             // far / (far - near): z = q_times_near / (q - d)
    float q_times_near;
    float tan_h;         // tan of the half FOV, horizontal and vertical
    float tan_v;
    float radius;        // XeGTAO's Radius (view units), before its multiplier
    uint level;          // PREFILTER: the level written
} pc;

layout(set = 0, binding = 0) uniform sampler2D u_depth;
layout(set = 0, binding = 1) uniform sampler2D u_normals;
// The five depth levels, level k's row-major texels after those of the levels above it.
layout(set = 1, binding = 0, std430) buffer Levels { float z[]; } u_levels;
// Per pixel the edges L, R, T, B, 2 bits each (XeGTAO's R8 packing), and the working term.
layout(set = 1, binding = 1, std430) buffer Edges { uint e[]; } u_edges;
layout(set = 1, binding = 2, std430) buffer Raw { float v[]; } u_raw;
layout(set = 1, binding = 3, r32f) uniform writeonly image2D u_out;

const float PI = 3.14159265358979;
const float RADIUS_MULTIPLIER = 1.457;
const float FALLOFF_RANGE = 0.615;
const float SAMPLE_POWER = 2.0;
const float FINAL_POWER = 2.2;
const float MIP_OFFSET = 3.30;
const int SLICES = 3;
const int STEPS = 3;
const int LEVELS = 5;
const float TOO_CLOSE = 1.3;
const float BLUR_BETA = 1.2;
const float TERM_SCALE = 1.5;
const float MIN_VISIBILITY = 0.03;
const float CENTRE_BIAS = 0.99999;

ivec2 level_size(int k) {
    ivec2 s = ivec2(pc.size);
    for (int i = 0; i < k; ++i) {
        s = max(s / 2, ivec2(1));
    }
    return s;
}

int level_offset(int k) {
    int o = 0;
    ivec2 s = ivec2(pc.size);
    for (int i = 0; i < k; ++i) {
        o += s.x * s.y;
        s = max(s / 2, ivec2(1));
    }
    return o;
}

// XeGTAO's falloff for the effect radius `e`: (mul, add) of weight = sat(dist * mul + add).
vec2 falloff(float e) {
    float range = FALLOFF_RANGE * e;
    float from = e * (1.0 - FALLOFF_RANGE);
    return vec2(-1.0 / range, from / range + 1.0);
}

float rnd(float x) {
    return sign(x) * floor(abs(x) + 0.5);
}

float z0(ivec2 p) {
    p = clamp(p, ivec2(0), ivec2(pc.size) - 1);
    return u_levels.z[p.y * int(pc.size.x) + p.x];
}

#if defined(PREFILTER)
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    int k = int(pc.level);
    ivec2 ds = level_size(k);
    if (any(greaterThanEqual(p, ds))) {
        return;
    }
    if (k == 0) {
        float d = texelFetch(u_depth, p, 0).r;
        u_levels.z[p.y * ds.x + p.x] = pc.q_times_near / (pc.q - min(d, 1.0));
        return;
    }
    ivec2 ss = level_size(k - 1);
    int so = level_offset(k - 1);
    vec4 v;
    [[unroll]] for (int i = 0; i < 4; ++i) {
        ivec2 c = min(2 * p + ivec2(i & 1, i >> 1), ss - 1);
        v[i] = u_levels.z[so + c.y * ss.x + c.x];
    }
    vec2 f = falloff(0.75 * pc.radius * RADIUS_MULTIPLIER);
    float m = max(max(v.x, v.y), max(v.z, v.w));
    vec4 w = clamp((m - v) * f.x + f.y, 0.0, 1.0);
    u_levels.z[level_offset(k) + p.y * ds.x + p.x] = dot(w, v) / dot(w, vec4(1.0));
}

#elif defined(DENOISE)
vec4 edges(ivec2 p) {
    p = clamp(p, ivec2(0), ivec2(pc.size) - 1);
    uint e = u_edges.e[p.y * int(pc.size.x) + p.x];
    return vec4((e >> 6) & 3u, (e >> 4) & 3u, (e >> 2) & 3u, e & 3u) / 3.0;
}

float raw(ivec2 p) {
    p = clamp(p, ivec2(0), ivec2(pc.size) - 1);
    return u_raw.v[p.y * int(pc.size.x) + p.x];
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, ivec2(pc.size)))) {
        return;
    }
    vec4 c = edges(p);
    vec4 el = edges(p + ivec2(-1, 0)), er = edges(p + ivec2(1, 0));
    vec4 et = edges(p + ivec2(0, -1)), eb = edges(p + ivec2(0, 1));
    // XeGTAO's edge-leakage fix: a pixel with edges nearly all round is blurred a little anyway.
    float edginess = clamp(4.0 - 2.5 - dot(c, vec4(1.0)), 0.0, 1.0) / (4.0 - 2.5) * 0.5;
    c = clamp(c + edginess, 0.0, 1.0);
    const float dw = 0.85 * 0.5;
    float wtl = dw * (c.x * el.z + c.z * et.x);
    float wtr = dw * (c.z * et.y + c.y * er.z);
    float wbl = dw * (c.w * eb.x + c.x * el.w);
    float wbr = dw * (c.y * er.w + c.w * eb.y);
    float sum = BLUR_BETA * raw(p) + c.x * raw(p + ivec2(-1, 0)) + c.y * raw(p + ivec2(1, 0))
        + c.z * raw(p + ivec2(0, -1)) + c.w * raw(p + ivec2(0, 1))
        + wtl * raw(p + ivec2(-1, -1)) + wtr * raw(p + ivec2(1, -1))
        + wbl * raw(p + ivec2(-1, 1)) + wbr * raw(p + ivec2(1, 1));
    float weight = BLUR_BETA + dot(c, vec4(1.0)) + wtl + wtr + wbl + wbr;
    float ao = rnd(clamp(sum / weight * TERM_SCALE, 0.0, 1.0) * 255.0) / 255.0;
    imageStore(u_out, p, vec4(ao));
}

#else
float fastacos(float x) {
    float r = (-0.156583 * abs(x) + PI / 2.0) * sqrt(1.0 - abs(x));
    return x >= 0.0 ? r : PI - r;
}

// The Hilbert-curve index of (x, y) in a 64x64 tile (XeGTAO's noise index).
uint hilbert(uint x, uint y) {
    uint index = 0u;
    for (uint cur = 32u; cur > 0u; cur >>= 1) {
        uint rx = (x & cur) > 0u ? 1u : 0u;
        uint ry = (y & cur) > 0u ? 1u : 0u;
        index += cur * cur * ((3u * rx) ^ ry);
        if (ry == 0u) {
            if (rx == 1u) {
                x = 63u - x;
                y = 63u - y;
            }
            uint t = x;
            x = y;
            y = t;
        }
    }
    return index;
}

vec3 view_pos(vec2 uv, float z) {
    return vec3((2.0 * uv.x - 1.0) * pc.tan_h * z, (1.0 - 2.0 * uv.y) * pc.tan_v * z, z);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = ivec2(pc.size);
    if (any(greaterThanEqual(p, size))) {
        return;
    }
    int i = p.y * size.x + p.x;
    float zr = z0(p);

    // The denoiser's edges, from level 0 around the pixel.
    vec4 e = vec4(z0(p + ivec2(-1, 0)), z0(p + ivec2(1, 0)), z0(p + ivec2(0, -1)), z0(p + ivec2(0, 1))) - zr;
    float slr = (e.y - e.x) * 0.5;
    float stb = (e.w - e.z) * 0.5;
    e = min(abs(e), abs(e + vec4(slr, -slr, stb, -stb)));
    e = clamp(1.25 - e / (zr * 0.011), 0.0, 1.0);
    uvec4 eq = uvec4(floor(e * 2.9 + 0.5));
    u_edges.e[i] = (eq.x << 6) | (eq.y << 4) | (eq.z << 2) | eq.w;

    ivec2 lsize[LEVELS];
    int loff[LEVELS];
    [[unroll]] for (int k = 0; k < LEVELS; ++k) {
        lsize[k] = level_size(k);
        loff[k] = level_offset(k);
    }

    vec2 uv = (vec2(p) + 0.5) / vec2(size);
    float zc = zr * CENTRE_BIAS;
    vec3 P = view_pos(uv, zc);
    vec3 V = normalize(-P);
    vec3 nv = texelFetch(u_normals, p, 0).xyz;
    vec3 N = dot(nv, nv) > 0.0 ? normalize(nv) : V;
    float effect = pc.radius * RADIUS_MULTIPLIER;
    vec2 f = falloff(effect);
    float ssr = effect / (zc * 2.0 * pc.tan_h / float(size.x));
    float vis = clamp((10.0 - ssr) / 100.0, 0.0, 1.0) * 0.5;
    float min_s = TOO_CLOSE / ssr;
    float index = float(hilbert(uint(p.x) & 63u, uint(p.y) & 63u));
    float noise_slice = fract(0.5 + index * 0.7548776662466927);
    float noise_sample = fract(0.5 + index * 0.5698402909980532);

    [[unroll]] for (int slice = 0; slice < SLICES; ++slice) {
        float phi = (float(slice) + noise_slice) / float(SLICES) * PI;
        float cp = cos(phi), sp = sin(phi);
        vec2 omega = vec2(cp, -sp) * ssr;
        vec3 D = vec3(cp, sp, 0.0);
        vec3 O = D - dot(D, V) * V;
        vec3 A = normalize(cross(O, V));
        vec3 pn = N - A * dot(N, A);
        float len = length(pn);
        float cos_n = clamp(dot(pn, V) / len, 0.0, 1.0);
        float n = sign(dot(O, pn)) * fastacos(cos_n);
        float low0 = cos(n + PI / 2.0), low1 = cos(n - PI / 2.0);
        float hc0 = low0, hc1 = low1;
        [[unroll]] for (int step = 0; step < STEPS; ++step) {
            float step_noise = fract(noise_sample + float(slice + step * STEPS) * 0.6180339887498948482);
            float t = pow((float(step) + step_noise) / float(STEPS), SAMPLE_POWER) + min_s;
            vec2 off = t * omega;
            int level = int(floor(clamp(log2(length(off)) - MIP_OFFSET, 0.0, float(LEVELS - 1)) + 0.5));
            off = vec2(rnd(off.x), rnd(off.y)) / vec2(size);
            [[unroll]] for (int side = 0; side < 2; ++side) {
                vec2 ps = side == 0 ? uv + off : uv - off;
                ivec2 texel = clamp(ivec2(floor(ps * vec2(lsize[level]))), ivec2(0), lsize[level] - 1);
                float zs = u_levels.z[loff[level] + texel.y * lsize[level].x + texel.x];
                vec3 d = view_pos(ps, zs) - P;
                float dist = length(d);
                float w = clamp(dist * f.x + f.y, 0.0, 1.0);
                if (side == 0) {
                    hc0 = max(hc0, mix(low0, dot(d / dist, V), w));
                } else {
                    hc1 = max(hc1, mix(low1, dot(d / dist, V), w));
                }
            }
        }
        len = mix(len, 1.0, 0.05);
        float h0 = -fastacos(hc1), h1 = fastacos(hc0);
        float sn = sin(n);
        vis += len * ((cos_n + 2.0 * h0 * sn - cos(2.0 * h0 - n)) / 4.0 + (cos_n + 2.0 * h1 * sn - cos(2.0 * h1 - n)) / 4.0);
    }
    vis /= float(SLICES);
    vis = max(MIN_VISIBILITY, pow(max(vis, 0.0), FINAL_POWER));
    u_raw.v[i] = rnd(clamp(vis / TERM_SCALE, 0.0, 1.0) * 255.0) / 255.0;
}
#endif
