//! The HDAO kernel's constants, shared by the GPU passes and the CPU reference.
//!
//! Everything here is pure data and arithmetic: the tap tables of AMD's AOFX
//! (`hdao-reference.md` §2.5), the camera constants (§1.7) and the per-layer
//! parameters the kernel reads. The GLSL side (`spirv/common.glsl`) holds the
//! same tables; `tests/freshness.rs` checks that they agree, and the GPU-vs-reference tests use both.

/// AMD's LOW pattern: its own 8-entry list (not a prefix of MEDIUM).
pub const TAPS_LOW: [[i32; 2]; 8] = [
    [0, -9],
    [2, -6],
    [0, -3],
    [8, -3],
    [6, 0],
    [4, 3],
    [2, 6],
    [9, 6],
];

/// AMD's MEDIUM (first 16), HIGH (first 24) and ULTRA (all 32) patterns.
pub const TAPS: [[i32; 2]; 32] = [
    // MEDIUM
    [0, -9],
    [4, -9],
    [2, -6],
    [6, -6],
    [0, -3],
    [4, -3],
    [8, -3],
    [2, 0],
    [6, 0],
    [9, 0],
    [4, 3],
    [8, 3],
    [2, 6],
    [6, 6],
    [9, 6],
    [4, 9],
    // HIGH adds
    [10, 0],
    [-12, 12],
    [9, -14],
    [-8, -6],
    [11, -7],
    [-9, 1],
    [-2, -13],
    [-7, -3],
    // ULTRA adds
    [4, 7],
    [3, -13],
    [12, 3],
    [-12, 8],
    [-10, 13],
    [12, 1],
    [9, 13],
    [0, -5],
];

/// Thread-group edge of the AO pass and the apron of its shared tile.
pub const GROUP_DIM: u32 = 32;
pub const APRON: u32 = 16;
pub const TILE_DIM: u32 = GROUP_DIM + 2 * APRON;

/// Number of valley pairs for a sample-count index (AO_SAMPLE_COUNT).
pub fn valley_count(sample_count_index: u32) -> usize {
    match sample_count_index {
        0 => 8,
        1 => 16,
        2 => 24,
        _ => 32,
    }
}

/// The tap offsets used for `valleys` pairs (8, 16, 24 or 32).
pub fn taps(valleys: usize) -> &'static [[i32; 2]] {
    if valleys == 8 {
        &TAPS_LOW
    } else {
        &TAPS[..valleys.min(32)]
    }
}

/// How the horizontal half-FOV tangent is derived from the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FovMode {
    /// AMD's form, `tan(fov * 0.5 * aspect)` (faithful; the default).
    Amd,
    /// The exact form, `aspect * tan(fov * 0.5)`.
    Exact,
}

/// How a texel of the normal image becomes a displacement direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalDecode {
    /// AMD's form, `n - 0.5` with no `* 2` (faithful; the default).
    Amd,
    /// Normals stored as `n * 0.5 + 0.5`: decoded as `n * 2 - 1`.
    Unorm,
    /// Normals stored raw in [-1, 1]: used as they are.
    Signed,
}

impl NormalDecode {
    pub fn apply(self, n: [f64; 3]) -> [f64; 3] {
        match self {
            NormalDecode::Amd => [n[0] - 0.5, n[1] - 0.5, n[2] - 0.5],
            NormalDecode::Unorm => [n[0] * 2.0 - 1.0, n[1] * 2.0 - 1.0, n[2] * 2.0 - 1.0],
            NormalDecode::Signed => n,
        }
    }
    pub fn index(self) -> u32 {
        match self {
            NormalDecode::Amd => 0,
            NormalDecode::Unorm => 1,
            NormalDecode::Signed => 2,
        }
    }
}

/// The view space of the normal image (m_NormalSpace): AMD's left-handed +z forward, or a
/// right-handed -z forward one, whose decoded z the kernels negate (bit 2 of the shaders'
/// `normal_decode`, so the default's word, and every output, stays as it was).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NormalSpace {
    #[default]
    LeftHanded,
    RightHanded,
}

/// The bit of the shaders' `normal_decode` word that negates the decoded z.
pub const NORMAL_DECODE_FLIP_Z: u32 = 4;

impl NormalSpace {
    /// A decoded normal in the kernel's (left-handed) view space.
    pub fn apply(self, n: [f64; 3]) -> [f64; 3] {
        match self {
            NormalSpace::LeftHanded => n,
            NormalSpace::RightHanded => [n[0], n[1], -n[2]],
        }
    }
    /// The shaders' `normal_decode` word for `decode` in this space.
    pub fn decode_word(self, decode: NormalDecode) -> u32 {
        decode.index() | if self == NormalSpace::RightHanded { NORMAL_DECODE_FLIP_Z } else { 0 }
    }
}

/// The camera as AMD's desc gives it: vertical FOV in radians, width / height, near and far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub fov: f32,
    pub aspect: f32,
    pub near: f32,
    pub far: f32,
}

/// AO_Data's camera constants (`hdao-reference.md` §1.7), in f32 as the GPU receives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraConstants {
    pub q: f32,
    pub q_times_near: f32,
    pub tan_half_fov_h: f32,
    pub tan_half_fov_v: f32,
    /// Where the view axis meets the image, in NDC of the image's rows (m_ProjectionCenter):
    /// the kernels compute `ndc = (p + 0.5)·2/size − (1 + center)`; 0 keeps every bit.
    pub center: [f32; 2],
}

impl CameraConstants {
    pub fn new(camera: &Camera, mode: FovMode) -> Self {
        Self::with_depth(camera, mode, false)
    }

    /// With the depth convention: `reversed` passes `q = Q − 1` (the shaders then compute
    /// `z = Q·n / (q + d)`, i.e. `Q·n / (Q − 1 + d)`); an infinite far plane has Q = 1.
    pub fn with_depth(camera: &Camera, mode: FovMode, reversed: bool) -> Self {
        Self::with_projection(camera, mode, reversed, false)
    }

    /// Orthographic (`ortho`): the shaders compute `z = q_times_near + q·d` with
    /// `q_times_near = n, q = f − n` (reversed: `f` and `−(f − n)`), and `x = ndc_x·tan_h`,
    /// `y = −ndc_y·tan_v` with `tan_h`, `tan_v` the view volume's half width and half height
    /// (`m_Fov` is its height).
    pub fn with_projection(camera: &Camera, mode: FovMode, reversed: bool, ortho: bool) -> Self {
        // Everything in f32, in the order AMD's `AO_Data` constructor writes it (AOFX 2.0,
        // `AMD_AOFX_OPAQUE.h`): each operation rounds, as AMD's float arithmetic does, so the
        // constants carry AMD's bits and not those of an f64 evaluation rounded once (Q and
        // Q·near land one ulp apart for many near/far pairs, tanH at AMD's sample camera).
        let (near, far) = (camera.near, camera.far);
        let half = camera.fov * 0.5f32; // exact
        if ortho {
            // No AMD counterpart; the same f32 style for consistency.
            let depth_range = far - near;
            return CameraConstants {
                q: if reversed { -depth_range } else { depth_range },
                q_times_near: if reversed { far } else { near },
                tan_half_fov_h: half * camera.aspect,
                tan_half_fov_v: half,
                center: [0.0; 2],
            };
        }
        let z_distance = far - near;
        // An infinite far plane has the limit Q = 1 (inf / inf would be NaN).
        let q_full = if far.is_infinite() { 1.0f32 } else { far / z_distance };
        // The rounded Q, as AMD multiplies it.
        let q_times_near = q_full * near;
        // Exact for Q in [1, 2] (Sterbenz).
        let q = if reversed { q_full - 1.0 } else { q_full };
        let tan_v = tanf(half);
        let tan_h = match mode {
            // `tanf(m_Fov * 0.5f * m_Aspect)`: the argument is rounded to f32 before the tangent.
            FovMode::Amd => tanf(half * camera.aspect),
            FovMode::Exact => camera.aspect * tan_v,
        };
        CameraConstants { q, q_times_near, tan_half_fov_h: tan_h, tan_half_fov_v: tan_v, center: [0.0; 2] }
    }

    /// An off-centre frustum: the view axis meets the image at `center` (NDC of the image's rows).
    pub fn with_center(mut self, center: [f32; 2]) -> Self {
        self.center = center;
        self
    }

    /// For images whose row 0 is the bottom of the view (m_ImageYDirection BOTTOM_UP): the
    /// kernels compute `y = -ndc_y * tan_v`, so a negated `tan_v` puts every pixel at the
    /// mirrored view-space y, bit for bit (a negation rounds nothing). Whatever divides by
    /// `tan_v` (a pixels-per-view-unit scale) must use its magnitude.
    pub fn with_rows_bottom_up(mut self, bottom_up: bool) -> Self {
        if bottom_up {
            self.tan_half_fov_v = -self.tan_half_fov_v;
        }
        self
    }

    /// The same perspective depth with lengths in units of the near plane (`Q·n` becomes `Q`;
    /// reversed, `q + 1`: exact, `q = Q − 1` being exact). Q, the tangents and the depth are
    /// ratios and keep their bits, so positions built from these are the same bits whatever
    /// the scene's unit: the FP32 working precision's AO passes use them (`LayerParams::in_units`)
    /// to be scale invariant; in view units an f32 rounding of `Q·n` and of every z differs
    /// per unit and flips accept-radius ties (up to 10/255 depth only on the stairs scene).
    pub fn in_near_units(&self, reversed: bool) -> CameraConstants {
        let q_full = if reversed { self.q + 1.0 } else { self.q };
        CameraConstants { q_times_near: q_full, ..*self }
    }

    /// View-space z from hardware depth: `z = Q·n / (Q − d)`, after the kernel's sanitising of
    /// `d`: NaN and anything ≥ 1 become 1 (the far plane), anything below 0 becomes 0.
    pub fn view_z(&self, d: f32) -> f64 {
        let d = sanitize_depth(d) as f64;
        self.q_times_near as f64 / (self.q as f64 - d)
    }
}

/// C's `tanf`, deterministically: the f64 tangent of the f32 argument, rounded to f32. That is
/// the correctly rounded result unless the exact tangent lies within about 2^-29 of an f32 ulp of
/// a rounding tie, and it does not depend on the platform's `tanf` (which `f32::tan` calls, and
/// whose last bit varies between C libraries). Any `tanf` AMD was linked with that is accurate to
/// better than a quarter ulp gives the same bits at AMD's sample camera (its tangents lie 0.12
/// and 0.24 ulp from their f32 values).
pub fn tanf(x: f32) -> f32 {
    (x as f64).tan() as f32
}

/// The kernel's depth sanitising, written the way the shader writes it
/// (`d < 1.0 ? max(d, 0.0) : 1.0`), so NaN goes to 1.
pub fn sanitize_depth(d: f32) -> f32 {
    if d < 1.0 {
        d.max(0.0)
    } else {
        1.0
    }
}

/// True where the kernel writes 1 without taking taps because the pixel is sky
/// (hardware depth at or past the far plane, or NaN).
pub fn is_sky(d: f32) -> bool {
    d.partial_cmp(&1.0) != Some(std::cmp::Ordering::Less)
}

/// Hardware depth for view-space z (the inverse of [`CameraConstants::view_z`]), in f64:
/// `d = Q (1 − n / z)`.
pub fn hardware_depth(camera: &Camera, z: f64) -> f64 {
    let near = camera.near as f64;
    let far = camera.far as f64;
    let q = far / (far - near);
    q * (1.0 - near / z)
}

/// One layer's kernel parameters, validated (see `settings.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerParams {
    pub valleys: usize,
    pub reject_radius: f32,
    pub accept_radius: f32,
    pub recip_fade_out_dist: f32,
    pub linear_intensity: f32,
    pub normal_scale: f32,
    pub view_distance_fade: f32,
    pub view_distance_discard: f32,
    pub pow_intensity: f32,
}

impl LayerParams {
    /// AMD's `m_FadeIntervalLength`, `Discard − Fade` in f32: the kernel divides by it
    /// (`(z − Fade) / length`), as AMD's does. Validation keeps `0 ≤ Fade < Discard`, both
    /// finite, so the length is finite and positive (an f32 difference of two distinct values is
    /// never 0) and the division never gives NaN for a finite z.
    /// The view-unit fields in units of `unit` (f32 divisions; the fade-out's reciprocal
    /// multiplied): the kernel's parameters for [`CameraConstants::in_near_units`].
    pub fn in_units(&self, unit: f32) -> LayerParams {
        LayerParams {
            reject_radius: self.reject_radius / unit,
            accept_radius: self.accept_radius / unit,
            recip_fade_out_dist: self.recip_fade_out_dist * unit,
            normal_scale: self.normal_scale / unit,
            view_distance_fade: self.view_distance_fade / unit,
            view_distance_discard: self.view_distance_discard / unit,
            ..*self
        }
    }

    pub fn fade_interval_length(&self) -> f32 {
        self.view_distance_discard - self.view_distance_fade
    }
}

/// Rounds an f32 to the nearest fp16 value (ties to even) and returns it as f32, the way
/// `packHalf2x16` stores it. Overflow goes to ±Inf, NaN stays NaN.
pub fn round_to_f16(x: f32) -> f32 {
    f16_bits_to_f32(f32_to_f16_bits(x))
}

pub fn f32_to_f16_bits(x: f32) -> u16 {
    let bits = x.to_bits();
    let sign = ((bits >> 16) & 0x8000) as u16;
    let exp = ((bits >> 23) & 0xff) as i32;
    let mant = bits & 0x7f_ffff;
    if exp == 0xff {
        // Inf or NaN
        return sign | 0x7c00 | if mant != 0 { 0x200 } else { 0 };
    }
    let e = exp - 127 + 15;
    if e >= 0x1f {
        return sign | 0x7c00;
    }
    if e <= 0 {
        // Subnormal half (or zero).
        if e < -10 {
            return sign;
        }
        let m = mant | 0x80_0000; // implicit bit
        let shift = (14 - e) as u32; // 1 - e + 13
        let half = m >> shift;
        let rem = m & ((1 << shift) - 1);
        let halfway = 1 << (shift - 1);
        let mut h = half;
        if rem > halfway || (rem == halfway && (half & 1) == 1) {
            h += 1;
        }
        return sign | h as u16;
    }
    let mut h = ((e as u32) << 10) | (mant >> 13);
    let rem = mant & 0x1fff;
    if rem > 0x1000 || (rem == 0x1000 && (h & 1) == 1) {
        h += 1; // may carry into the exponent, which is the right result (up to Inf)
    }
    sign | h as u16
}

pub fn f16_bits_to_f32(h: u16) -> f32 {
    let sign = ((h & 0x8000) as u32) << 16;
    let exp = ((h >> 10) & 0x1f) as u32;
    let mant = (h & 0x3ff) as u32;
    let bits = if exp == 0 {
        if mant == 0 {
            sign
        } else {
            // subnormal: value = mant * 2^-24
            let v = mant as f32 * (1.0 / 16_777_216.0);
            return if sign != 0 { -v } else { v };
        }
    } else if exp == 0x1f {
        sign | 0x7f80_0000 | (mant << 13)
    } else {
        sign | ((exp + 127 - 15) << 23) | (mant << 13)
    };
    f32::from_bits(bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_quality_is_a_prefix_of_the_next_and_low_is_drawn_from_medium() {
        for (index, valleys) in [(0u32, 8usize), (1, 16), (2, 24), (3, 32)] {
            assert_eq!(valley_count(index), valleys);
            assert_eq!(taps(valleys).len(), valleys, "{valleys} valleys");
        }
        assert_eq!(taps(16), &taps(24)[..16]);
        assert_eq!(taps(24), &taps(32)[..24]);
        // LOW is its own list, not MEDIUM's first 8, but every LOW offset is one of MEDIUM's
        // (hdao-reference.md §2.5), in MEDIUM's order.
        assert_eq!(taps(8), &TAPS_LOW[..]);
        assert_ne!(taps(8), &TAPS[..8]);
        let medium = taps(16);
        let positions: Vec<usize> =
            TAPS_LOW.iter().map(|t| medium.iter().position(|m| m == t).unwrap_or_else(|| panic!("{t:?} not in MEDIUM"))).collect();
        assert!(positions.windows(2).all(|w| w[0] < w[1]), "{positions:?}");
        // Where AOFX departs from the classic HDAO 16-tap list: (9,0) and (9,6), not (10,0) and
        // (10,6); (10,0) only comes with HIGH.
        assert_eq!((medium[9], medium[14]), ([9, 0], [9, 6]));
        assert!(!medium.contains(&[10, 0]) && !medium.contains(&[10, 6]));
        assert_eq!(taps(24)[16], [10, 0]);
    }

    #[test]
    fn every_valley_is_a_distinct_mirrored_pair() {
        // A valley reads c + o and c − o: a zero offset would compare the centre with itself,
        // and o twice (or o and −o) would count one valley twice.
        for list in [&TAPS[..], &TAPS_LOW[..]] {
            let mut seen = std::collections::HashSet::new();
            for t in list {
                assert_ne!(*t, [0, 0]);
                assert!(seen.insert(*t), "{t:?} twice");
                assert!(!seen.contains(&[-t[0], -t[1]]), "{t:?} and its mirror");
            }
        }
    }

    #[test]
    fn both_taps_of_every_valley_stay_in_the_shared_tile() {
        // The thread's centre is cache cell t + APRON for t in [0, GROUP_DIM); both c + o and
        // c − o must index the TILE_DIM-wide cache for every thread of the group.
        for t in TAPS.iter().chain(TAPS_LOW.iter()) {
            for axis in 0..2 {
                for thread in 0..GROUP_DIM as i32 {
                    let c = thread + APRON as i32;
                    for p in [c + t[axis], c - t[axis]] {
                        assert!((0..TILE_DIM as i32).contains(&p), "{t:?} from thread {thread}: cell {p}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_four_loads_per_thread_fill_the_tile_once() {
        // Each thread loads at its position offset by (±APRON, ±APRON) into cells t, t+(0,G),
        // t+(G,0), t+(G,G) (§2.3): together they must cover every cell of the tile exactly once,
        // which holds only when the tile is the group plus an apron of half a group each side.
        let (g, tile) = (GROUP_DIM as usize, TILE_DIM as usize);
        let mut hits = vec![0u32; tile * tile];
        for ty in 0..g {
            for tx in 0..g {
                for (dx, dy) in [(0, 0), (0, g), (g, 0), (g, g)] {
                    hits[(ty + dy) * tile + tx + dx] += 1;
                }
            }
        }
        assert!(hits.iter().all(|&h| h == 1), "tile {tile} for group {g}");
        // 8 bytes per cached texel (fp16 xy + fp32 z): AMD's 32 KiB per group.
        assert_eq!(tile * tile * 8, 32 * 1024);
    }

    #[test]
    fn depth_round_trip() {
        let cam = Camera { fov: 0.785, aspect: 1.7, near: 0.1, far: 1000.0 };
        let k = CameraConstants::new(&cam, FovMode::Amd);
        for z in [0.1, 0.5, 3.0, 10.0, 99.0, 500.0] {
            let d = hardware_depth(&cam, z) as f32;
            let back = k.view_z(d);
            assert!((back - z).abs() / z < 2e-3, "z {z} -> d {d} -> {back}");
        }
        assert!((k.view_z(1.0) - 1000.0).abs() < 0.1);
        assert!((k.view_z(0.0) - 0.1).abs() < 1e-6);
        assert!((k.view_z(f32::NAN) - 1000.0).abs() < 0.1);
        assert!(is_sky(f32::NAN) && is_sky(1.0) && !is_sky(0.999));
    }

    #[test]
    fn fov_modes() {
        let cam = Camera { fov: 1.0, aspect: 2.0, near: 0.1, far: 100.0 };
        let a = CameraConstants::new(&cam, FovMode::Amd);
        let e = CameraConstants::new(&cam, FovMode::Exact);
        assert!((a.tan_half_fov_h - 1.0f32.tan()).abs() < 1e-6);
        assert!((e.tan_half_fov_h - 2.0 * 0.5f32.tan()).abs() < 1e-6);
        assert_eq!(a.tan_half_fov_v, e.tan_half_fov_v);
    }

    #[test]
    fn camera_constants_carry_amds_f32_bits() {
        // Each constant as AMD's constructor computes it, one f32 operation at a time (computed
        // by hand with every operation rounded to f32; an f64 evaluation rounded once differs
        // where noted). FOV π/4 = 0x3f490fdb, aspect 16/9 = 0x3fe38e39, near 0.1 = 0x3dcccccd.
        let fov = std::f32::consts::FRAC_PI_4;
        let aspect = 16.0f32 / 9.0;
        let bits = |k: CameraConstants| [k.q, k.q_times_near, k.tan_half_fov_h, k.tan_half_fov_v].map(f32::to_bits);
        // far 1000: z_distance = 1000 − 0.1 = 0x4479f99a, Q = 1000 / that = 0x3f800347,
        // Q·near = 0x3dccd20b; fov·0.5 = 0x3ec90fdb, tan = 0x3ed413cd; fov·0.5·aspect rounds to
        // 0x3f32b8c3 first, whose tangent is 0x3f56cf3d (the unrounded argument gives ...3c).
        let k = CameraConstants::new(&Camera { fov, aspect, near: 0.1, far: 1000.0 }, FovMode::Amd);
        assert_eq!(bits(k), [0x3f80_0347, 0x3dcc_d20b, 0x3f56_cf3d, 0x3ed4_13cd]);
        // far 200: z_distance 0x4347e666, Q = 0x3f801065 (1.0005003; the f64 quotient rounds to
        // ...64), Q·near of that rounded Q = 0x3dcce708 (f64: ...07).
        let k = CameraConstants::new(&Camera { fov, aspect, near: 0.1, far: 200.0 }, FovMode::Amd);
        assert_eq!(bits(k), [0x3f80_1065, 0x3dcc_e708, 0x3f56_cf3d, 0x3ed4_13cd]);
        // Exact mode: aspect · tanV in f32 = 0x3f3c8361.
        let k = CameraConstants::new(&Camera { fov, aspect, near: 0.1, far: 200.0 }, FovMode::Exact);
        assert_eq!(k.tan_half_fov_h.to_bits(), 0x3f3c_8361);
        // Reversed: q = Q − 1, exact; an infinite far plane keeps Q = 1 and Q·near = near.
        let r = CameraConstants::with_depth(&Camera { fov, aspect, near: 0.1, far: 200.0 }, FovMode::Amd, true);
        assert_eq!((r.q, r.q_times_near), (f32::from_bits(0x3f80_1065) - 1.0, k.q_times_near));
        let inf = CameraConstants::with_depth(&Camera { fov, aspect, near: 0.1, far: f32::INFINITY }, FovMode::Amd, true);
        assert_eq!((inf.q, inf.q_times_near), (0.0, 0.1));
        assert_eq!(tanf(0.0), 0.0);
    }

    #[test]
    fn f16_rounding() {
        for &(x, h) in &[
            (0.0f32, 0x0000u16),
            (1.0, 0x3c00),
            (-2.0, 0xc000),
            (65504.0, 0x7bff),
            (65520.0, 0x7c00),
            (1.0 + 1.0 / 2048.0, 0x3c00), // tie to even, down
            (1.0 + 3.0 / 2048.0, 0x3c02), // tie to even, up
            (5.960_464_5e-8, 0x0001),
            (f32::INFINITY, 0x7c00),
        ] {
            assert_eq!(f32_to_f16_bits(x), h, "{x}");
        }
        for h in 0u16..0x7c00 {
            let f = f16_bits_to_f32(h);
            assert_eq!(f32_to_f16_bits(f), h);
        }
    }
}
