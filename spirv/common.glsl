// The HDAO kernel as pure functions, shared by the passes (hdao-reference.md section 2).
// The tap tables are the same as src/hdao.rs (a unit test and the GPU tests check both).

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
vec2 view_xy(ivec2 p, float z, vec2 rcp2_size, float tan_h, float tan_v) {
    precise float ndc_x = (float(p.x) + 0.5) * rcp2_size.x - 1.0;
    precise float ndc_y = (float(p.y) + 0.5) * rcp2_size.y - 1.0;
    if (ORTHOGRAPHIC) {
        precise float ox = ndc_x * tan_h;
        precise float oy = ndc_y * (-tan_v);
        return vec2(ox, oy);
    }
    precise float x = (ndc_x * z) * tan_h;
    precise float y = (ndc_y * z) * (-tan_v);
    return vec2(x, y);
}

// AMD's form (mode 0): n - 0.5. Mode 1: n * 2 - 1. Mode 2: n as stored.
vec3 decode_normal(vec3 n, uint mode) {
    if (mode == 0u) return n - 0.5;
    if (mode == 1u) return n * 2.0 - 1.0;
    return n;
}

float tap_weight(float d, float reject, float accept, float recip_fade) {
    return d > accept ? clamp((reject - d) * recip_fade, 0.0, 1.0) : 0.0;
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

// occ / N * intensity, then 1 - saturate, then the distance fade toward 1.
float finish_ao(float occ, int valleys, float intensity, float z, float fade, float recip_fade_interval) {
    float ao = 1.0 - clamp(occ / float(valleys) * intensity, 0.0, 1.0);
    float t = clamp((z - fade) * recip_fade_interval, 0.0, 1.0);
    return mix(ao, 1.0, t);
}

// The input set every pass that reads the engine's images shares (set 0).
#define INPUT_SET \
    layout(set = 0, binding = 0) uniform sampler2D u_depth; \
    layout(set = 0, binding = 1) uniform sampler2D u_normal;

// The random patterns (set 2): 64 rotations x 32 taps, as ivec2 (AMD's RANDOM_CB, here a
// storage buffer since 32 KiB of int4 exceeds the guaranteed uniform range) and as R8G8_SINT
// texels (AMD's RANDOM_SRV).
#define PATTERN_SET \
    layout(set = 2, binding = 0, std430) readonly buffer Patterns { ivec2 u_pattern[]; }; \
    layout(set = 2, binding = 1) uniform isamplerBuffer u_pattern_texels;

// The tile list of an AO pass (set 1, binding b): the vkCmdDispatchIndirect arguments, then one
// entry per tile that holds a pixel needing AO: x | y << 10 | slice << 20 (in 32x32 tiles), then
// (from index N = the classification's group count) one flag per tile, zeroed every frame, then
// (from index 2N) the tiled output pass's vkCmdDrawIndirect arguments (its instance count).
#define TILE_BUFFER(b) \
    layout(set = 1, binding = b, std430) buffer Tiles { uint u_groups[4]; uint u_tiles[]; };

// The tile the AO pass's group `index` works on: (x, y, slice).
#define LISTED_TILE(index) \
    uvec3(u_tiles[index] & 1023u, (u_tiles[index] >> 10) & 1023u, u_tiles[index] >> 20)

// The classification (-DCLASSIFY, one group a tile): classify_tile(need, tile, slice), called by
// threads of the group, appends the tile to the list once when any of them needs AO. No barrier
// and no shared memory: the first thread to set the tile's flag appends it (on llvmpipe a group
// with a barrier runs as coroutines, about 6 us a group: 13 ms at 1080p for a pass that reads
// the depth in 0.5 ms). Tiles left out keep the 1 the AO image was cleared to.
#define CLASSIFY_FUNCTIONS \
    void classify_tile(bool need, uvec2 tile, uint slice) { \
        if (need) { \
            uint n = gl_NumWorkGroups.x * gl_NumWorkGroups.y; \
            uint flag = n + gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x; \
            if (atomicOr(u_tiles[flag], 1u) == 0u) { \
                uint i = atomicAdd(u_groups[0], 1u); \
                u_tiles[i] = tile.x | (tile.y << 10) | (slice << 20); \
                atomicAdd(u_tiles[2u * n + 1u], 1u); /* the tiled output's instance count */ \
            } \
        } \
    }

#ifdef CLASSIFY
#define TILE_SET(b) TILE_BUFFER(b) CLASSIFY_FUNCTIONS
#else
#define TILE_SET(b) TILE_BUFFER(b)
#endif

#endif
