// The HDAO kernel as pure functions, shared by the passes (hdao-reference.md section 2).
// The tap tables are the same as src/hdao.rs (tests/freshness.rs compares them; the GPU tests use both).

#ifndef AMD_AO_COMMON_GLSL
#define AMD_AO_COMMON_GLSL

// AMD's LOW pattern: its own 8-entry list.
const ivec2 TAPS_LOW[8] = ivec2[8](
    ivec2(0, -9), ivec2(2, -6), ivec2(0, -3), ivec2(8, -3),
    ivec2(6, 0), ivec2(4, 3), ivec2(2, 6), ivec2(9, 6));

// MEDIUM (first 16), HIGH (first 24), ULTRA (all 32).
const ivec2 TAPS[32] = ivec2[32](
    ivec2(0, -9), ivec2(4, -9), ivec2(2, -6), ivec2(6, -6),
    ivec2(0, -3), ivec2(4, -3), ivec2(8, -3), ivec2(2, 0),
    ivec2(6, 0), ivec2(9, 0), ivec2(4, 3), ivec2(8, 3),
    ivec2(2, 6), ivec2(6, 6), ivec2(9, 6), ivec2(4, 9),
    ivec2(10, 0), ivec2(-12, 12), ivec2(9, -14), ivec2(-8, -6),
    ivec2(11, -7), ivec2(-9, 1), ivec2(-2, -13), ivec2(-7, -3),
    ivec2(4, 7), ivec2(3, -13), ivec2(12, 3), ivec2(-12, 8),
    ivec2(-10, 13), ivec2(12, 1), ivec2(9, 13), ivec2(0, -5));

ivec2 fixed_tap(int valleys, int k) {
    return valleys == 8 ? TAPS_LOW[k] : TAPS[k];
}

// AMD's rotation choice (hdao-reference.md 2.5): per pixel (x * y mod 64) without
// de-interleaving, per slice with it.
uint pattern_rotation(uvec2 pixel, uint factor, uint slice) {
    return factor == 1u ? (pixel.x * pixel.y) % 64u : slice % 64u;
}

// The depth convention, a specialization constant of every pass that reads depth
// (m_DepthConvention): false: 0 at the near plane, 1 at the far plane (D3D's, AMD's); true:
// reversed, 1 at the near plane, 0 at the far plane. (If/else, not ?: on the constant: llvmpipe
// miscompiles selects on specialization constants.)
layout(constant_id = 10) const bool REVERSED_DEPTH = false;
// The projection (m_Projection): false: perspective; true: orthographic, depth linear between
// the planes (z = q_times_near + q * d) and xy = ndc times the view volume's half extents.
layout(constant_id = 11) const bool ORTHOGRAPHIC = false;
// The working precision of the AO passes' shared tile (m_WorkingPrecision): false: AMD's (xy as
// an fp16 pair, z fp32); true: fp32: z fp32 and xy rebuilt per tap from the tap's pixel, with
// normals plus the displacement's deviation from that rebuild in fp16 (bounded by the normal
// scale, so its error does not grow with distance).
layout(constant_id = 12) const bool FP32_POSITIONS = false;
// AOFX 2.0's working precision (m_WorkingPrecision AOFX2_FP16), a constant of the passes that
// linearise the engine's depth into positions themselves (the fused and direct AO passes and
// their classifications): view z rounded to fp16 as AOFX 2.0's R16F pre-process stores it
// (depth only: before xy is rebuilt from it; with normals: the displaced x, y and z, as its
// RGBA16F stores them). The pre-processed slices are fp16 already.
layout(constant_id = 13) const bool FP16_Z = false;

// Round to fp16 and back (packHalf2x16 rounds to nearest even; an R16F store may not: lavapipe
// rounds toward zero).
float fp16_round(float v) {
    return unpackHalf2x16(packHalf2x16(vec2(v, 0.0))).x;
}

// The view z a depth-only position is built from: rounded to fp16 in AOFX 2.0's precision.
float stored_z(float z) {
    if (FP16_Z) { // an if: selects on specialization constants (see above)
        return fp16_round(z);
    }
    return z;
}

// Standard: NaN and >= 1 become 1 (the far plane), < 0 becomes 0 (src/hdao.rs sanitize_depth).
// Reversed: NaN and <= 0 become 0 (the far plane), > 1 becomes 1.
float sanitize_depth(float d) {
    if (REVERSED_DEPTH) {
        return d > 0.0 ? min(d, 1.0) : 0.0;
    }
    return d < 1.0 ? max(d, 0.0) : 1.0;
}

// At or past the far plane, or NaN.
bool is_sky(float d) {
    if (REVERSED_DEPTH) {
        return !(d > 0.0);
    }
    return !(d < 1.0);
}

// Standard: z = Q * n / (Q - d). Reversed: z = Q * n / (Q - 1 + d), with q = Q - 1 passed
// (src/hdao.rs CameraConstants). An infinite far plane is Q = 1.
float view_z(float d, float q, float q_times_near) {
    if (ORTHOGRAPHIC) {
        precise float z = q_times_near + q * d;
        return z;
    }
    if (REVERSED_DEPTH) {
        return q_times_near / (q + d);
    }
    return q_times_near / (q - d);
}

// View-space position of pixel p (texel units, centre at +0.5) at view z.
// `precise` keeps the exact f32 operation order the CPU reference reproduces.
// `center`: where the view axis meets the image, in NDC (m_ProjectionCenter; 0 for a centred
// frustum, where 1 + 0 keeps every bit).
vec2 view_xy(ivec2 p, float z, vec2 rcp2_size, float tan_h, float tan_v, vec2 center) {
    precise float ndc_x = (float(p.x) + 0.5) * rcp2_size.x - (1.0 + center.x);
    precise float ndc_y = (float(p.y) + 0.5) * rcp2_size.y - (1.0 + center.y);
    if (ORTHOGRAPHIC) {
        precise float ox = ndc_x * tan_h;
        precise float oy = ndc_y * (-tan_v);
        return vec2(ox, oy);
    }
    precise float x = (ndc_x * z) * tan_h;
    precise float y = (ndc_y * z) * (-tan_v);
    return vec2(x, y);
}

// The low two bits: AMD's form (0): n - 0.5; 1: n * 2 - 1; 2: n as stored. Bit 2
// (src/hdao.rs NORMAL_DECODE_FLIP_Z): the normals are right-handed (-z forward), so z is negated
// into the kernel's left-handed view space (exact, and absent from the default's word).
vec3 decode_normal(vec3 n, uint mode) {
    uint form = mode & 3u;
    vec3 d;
    if (form == 0u) {
        d = n - 0.5;
    } else if (form == 1u) {
        d = n * 2.0 - 1.0;
    } else {
        d = n;
    }
    if ((mode & 4u) != 0u) {
        d.z = -d.z;
    }
    return d;
}

float tap_weight(float d, float reject, float accept, float recip_fade) {
    return d > accept ? clamp((reject - d) * recip_fade, 0.0, 1.0) : 0.0;
}

// A decoded normal the kernel can displace along: finite and not (nearly) zero-length, a test
// of unitless values, so the same at every scene scale. The others (a cleared G-buffer texel,
// NaN, Inf) displace nothing, and a pixel whose own normal is one of them takes the depth-only
// AO (hdao_tile.glsl); a NaN would otherwise reach every pair the texel is in.
bool usable_normal(vec3 n) {
    return all(lessThan(abs(n), vec3(1e18))) && dot(n, n) >= 1e-6;
}

// The decoded normal of an engine texel, or 0 where it is not usable.
vec3 engine_normal(sampler2D normal, ivec2 src, uint mode) {
    vec3 n = decode_normal(texelFetch(normal, src, 0).xyz, mode);
    return usable_normal(n) ? n : vec3(0.0);
}

vec3 safe_normalize(vec3 v) {
    float l = length(v);
    return l > 1e-30 ? v / l : vec3(0.0);
}

// The pair's contribution: both sides in front by more than the accept radius, faded toward the
// reject radius, times the cubed angle term.
float valley(vec3 P, float D0, vec3 A, vec3 B, float reject, float accept, float recip_fade) {
    float wA = tap_weight(D0 - length(A), reject, accept, recip_fade);
    float wB = tap_weight(D0 - length(B), reject, accept, recip_fade);
    float w = wA * wB;
    if (w > 0.0) {
        float a = clamp(dot(safe_normalize(P - A), safe_normalize(P - B)) + 0.9, 0.0, 1.0) * 1.2;
        return w * a * a * a;
    }
    return 0.0;
}

// occ / N * intensity, then 1 - saturate, then the distance fade toward 1. The fade divides by
// the interval's length, as AMD's kernel does (a reciprocal uploaded and multiplied by gives
// other bits); the length is finite and > 0 (settings validation), so t is never NaN.
float finish_ao(float occ, int valleys, float intensity, float z, float fade, float fade_interval_length) {
    float ao = 1.0 - clamp(occ / float(valleys) * intensity, 0.0, 1.0);
    float t = clamp((z - fade) / fade_interval_length, 0.0, 1.0);
    return mix(ao, 1.0, t);
}

// Point sampling between two sizes of one image: the texel of the image of source_size under
// the centre of pixel p of the image of `size` (the pre-process's decimation, the upsample).
uvec2 point_source(uvec2 p, uvec2 source_size, uvec2 size) {
    return min(((2u * p + 1u) * source_size) / (2u * size), source_size - 1u);
}

// What turns a depth texel into a view-space position: the AO passes' push constants.
struct Camera {
    vec2 rcp2_size;     // 2 / the size of the pixel grid positions are built on
    float q;            // far / (far - near) (src/hdao.rs CameraConstants)
    float q_times_near;
    float tan_h;
    float tan_v;
    float normal_scale;
    uint normal_decode;
    vec2 center;        // m_ProjectionCenter (view_xy)
};

// The position of slice texel c of the slice at `layer` of a factor x factor de-interleave,
// read straight from the engine's depth (and normals) at pixel c * factor + layer and
// linearised in fp32 (then rounded to fp16 in AOFX 2.0's precision, FP16_Z); a
// full-resolution layer is factor 1, layer 0 (then the clamp to full_size changes nothing). The
// texel is clamped at the slice's edge (and at the image's, for the padding slices of an odd
// size).
vec3 depth_position(sampler2D depth, sampler2D normal, ivec2 c, int factor, ivec2 layer,
                    ivec2 slice_size, ivec2 full_size, Camera cam, bool normals) {
    ivec2 cc = clamp(c, ivec2(0), slice_size - 1);
    ivec2 q = cc * factor + layer;
    ivec2 src = min(q, full_size - 1);
    float d = sanitize_depth(texelFetch(depth, src, 0).r);
    float z = view_z(d, cam.q, cam.q_times_near);
    vec2 xy;
    if (normals) {
        // AMD stores the displaced position of the texel itself (clamped at the border).
        xy = view_xy(q, z, cam.rcp2_size, cam.tan_h, cam.tan_v, cam.center);
        vec3 n = engine_normal(normal, src, cam.normal_decode);
        precise vec2 dxy = xy + n.xy * cam.normal_scale;
        precise float dz = z + n.z * cam.normal_scale;
        if (FP16_Z) {
            xy = vec2(fp16_round(dxy.x), fp16_round(dxy.y));
            z = fp16_round(dz);
        } else {
            xy = dxy;
            z = dz;
        }
    } else {
        // AMD rebuilds xy from the (unclamped) tap position, z from the clamped texel.
        ivec2 qu = c * factor + layer;
        z = stored_z(z);
        xy = view_xy(qu, z, cam.rcp2_size, cam.tan_h, cam.tan_v, cam.center);
    }
    return vec3(xy, z);
}

// The position of slice texel c of the pre-processed slice `slice` (at `layer`): z, or with
// normals (z, displaced x, y, z), as preprocess.comp stored them; without normals xy comes from
// the unclamped slice coordinate, re-projected to its scaled pixel.
vec3 slice_position(sampler2DArray pre, ivec2 c, int slice, int factor, ivec2 layer,
                    ivec2 slice_size, Camera cam, bool normals) {
    ivec2 cc = clamp(c, ivec2(0), slice_size - 1);
    vec4 v = texelFetch(pre, ivec3(cc, slice), 0);
    vec2 xy;
    float z;
    if (normals) {
        xy = v.yz;
        z = v.w;
    } else {
        z = v.x;
        ivec2 q = c * factor + layer;
        xy = view_xy(q, z, cam.rcp2_size, cam.tan_h, cam.tan_v, cam.center);
    }
    return vec3(xy, z);
}

// Whether the AO pass computes a pixel: neither sky (its raw depth) nor beyond the discard
// distance (its position's z); the others are 1. The classification asks it of the same
// position, so that a tile it leaves out is one whose every pixel the AO pass would set to 1.
bool needs_ao(float raw_depth, float z, float view_distance_discard) {
    return !(is_sky(raw_depth) || z > view_distance_discard);
}

// The input set every pass that reads the engine's images shares (set 0).
#define INPUT_SET \
    layout(set = 0, binding = 0) uniform sampler2D u_depth; \
    layout(set = 0, binding = 1) uniform sampler2D u_normal;

#endif
