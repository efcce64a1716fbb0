//! The CPU reference of the GPU's HDAO kernel (`hdao-reference.md` §2.1–§2.5), in f64.
//!
//! It mirrors the AO pass step by step: the per-texel position the shader caches in shared memory
//! (xy as fp16, z as f32, computed with the shader's `precise` f32 arithmetic), then the per-pixel
//! valley loop. Where the GPU's f32 evaluation of the strict `d > accept` test could go either way,
//! the result is an interval ([`AoRange`]) rather than one value.

use crate::hdao::{round_to_f16, taps, Camera, FovMode, LayerParams, NormalDecode, NormalSpace};
use crate::patterns::{random_patterns, ROTATIONS};

/// The camera constants the AO pass reads (`hdao-reference.md` §1.7), derived here from the
/// desc's camera with the reference's own arithmetic and never with the library's
/// `CameraConstants`: were both sides to share one derivation, a wrong Q, tangent or sign in it
/// would reach the GPU and the reference alike and no comparison could see it. The values are
/// f32, as the GPU receives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefCamera {
    /// Q = far / (far − near); 1 for an infinite far plane (the limit).
    pub q: f32,
    /// Q · near, of the rounded Q.
    pub q_times_near: f32,
    /// AMD: tan(fov · 0.5 · aspect), the argument rounded to f32; exact: aspect · tan(fov / 2).
    pub tan_half_fov_h: f32,
    /// tan(fov / 2), `fov` being the vertical field of view.
    pub tan_half_fov_v: f32,
    /// The near plane (the FP32 working precision's unit).
    pub near: f32,
    /// m_ProjectionCenter: where the view axis meets the image (NDC of its rows).
    pub center: [f32; 2],
}

impl RefCamera {
    /// From the desc's `m_Camera` (vertical FOV in radians, width / height, near, far) and
    /// `m_FovMode`, as AMD's `AO_Data` constructor computes them: in f32, each operation
    /// rounded, in its order (far − near, then far over that, then the rounded Q times near;
    /// the tangents of f32 arguments). The tangent is the f64 one rounded to f32, i.e. a
    /// correctly rounded `tanf` but for near-ties, the same on every platform.
    pub fn new(camera: &Camera, mode: FovMode) -> RefCamera {
        let tanf = |x: f32| (x as f64).tan() as f32;
        let Camera { fov, aspect, near, far } = *camera;
        let depth_range: f32 = far - near;
        let q: f32 = if far == f32::INFINITY { 1.0 } else { far / depth_range };
        let half_v: f32 = fov * 0.5;
        let tan_v = tanf(half_v);
        let tan_h = match mode {
            FovMode::Amd => tanf(half_v * aspect),
            FovMode::Exact => aspect * tan_v,
        };
        RefCamera { q, q_times_near: q * near, tan_half_fov_h: tan_h, tan_half_fov_v: tan_v, near, center: [0.0; 2] }
    }

    /// The NDC of texel coordinate `p` on a grid with `rcp2` = 2 / size along `axis`, in the
    /// shader's f32 order: (p + 0.5)·rcp2 − (1 + center).
    #[inline]
    pub fn ndc(&self, p: f32, rcp2: f32, axis: usize) -> f32 {
        (p + 0.5f32) * rcp2 - (1.0f32 + self.center[axis])
    }

    /// View z of hardware depth `d` (D3D: 0 at the near plane, 1 at the far one): solving
    /// d = Q (1 − near / z) gives z = Q·near / (Q − d). In f64 of the f32 constants.
    pub fn view_z(&self, d: f32) -> f64 {
        self.q_times_near as f64 / (self.q as f64 - sanitize_depth(d) as f64)
    }

    /// View x and y at NDC (`ndc_x`, `ndc_y`) and view z, in f32 in the shader's order: NDC y
    /// grows downward with the texture's v, view y grows upward, hence the negated tangent.
    #[inline]
    pub fn view_xy(&self, ndc_x: f32, ndc_y: f32, z: f32) -> (f32, f32) {
        ((ndc_x * z) * self.tan_half_fov_h, (ndc_y * z) * (-self.tan_half_fov_v))
    }

    /// [`view_xy`](Self::view_xy) in f64.
    #[inline]
    pub fn view_xy_f64(&self, ndc_x: f64, ndc_y: f64, z: f64) -> (f64, f64) {
        (ndc_x * z * self.tan_half_fov_h as f64, ndc_y * z * -(self.tan_half_fov_v as f64))
    }
}

/// The depth the kernel works with: the far plane for NaN and anything at or past it, the near
/// plane for anything before it (a negative depth is no position).
pub fn sanitize_depth(d: f32) -> f32 {
    if d.is_nan() || d >= 1.0 {
        1.0
    } else if d < 0.0 {
        0.0
    } else {
        d
    }
}

/// Sky: depth at or past the far plane, or NaN. The kernel writes 1 there without taps.
pub fn is_sky(d: f32) -> bool {
    d.is_nan() || d >= 1.0
}

/// The pattern rotation of a pixel (`hdao-reference.md` §2.5): `(x · y) mod 64` of the layer
/// pixel when not de-interleaved (a 32-bit multiply that wraps), else the slice index, taken
/// mod 64 as well.
pub fn rotation(pixel: [u32; 2], factor: u32, slice: u32) -> usize {
    let r = if factor > 1 { slice } else { pixel[0].wrapping_mul(pixel[1]) };
    (r % ROTATIONS as u32) as usize
}

/// ViewDistanceDiscard − ViewDistanceFade in f32 (AMD's FadeIntervalLength), which the shader
/// divides `z − Fade` by.
pub fn fade_interval_length(p: &LayerParams) -> f32 {
    p.view_distance_discard - p.view_distance_fade
}

/// How the cached positions are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// Round what the GPU stores exactly as it does: f32 arithmetic in the shader's order, xy
    /// stored as fp16, z as f32.
    Gpu,
    /// No rounding anywhere: positions computed in f64 from the f32 inputs.
    F64,
    /// m_WorkingPrecision FP32 on the GPU: f32 arithmetic in the shader's order, z f32, xy
    /// rebuilt from the tap's pixel in f32 (with normals: from the texel's pixel at the
    /// displaced z, plus the normal scale times an fp16 term of the normal and the pixel only);
    /// fp32 slices.
    GpuFp32,
    /// m_WorkingPrecision AOFX2_FP16 on the GPU: [`Precision::Gpu`] with view z rounded to
    /// fp16 where AOFX 2.0 stores it (depth only: before xy is rebuilt from it; with normals:
    /// the displaced z, x and y being fp16 already); pre-processed slices as in `Gpu`.
    GpuAofx2,
}


/// Which valley offsets the kernel takes (`hdao-reference.md` §2.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TapKind {
    /// AMD's fixed tables ([`crate::hdao::taps`]), the same for every pixel.
    Fixed,
    /// AMD's random patterns ([`crate::patterns::random_patterns`]); the rotation comes from
    /// [`rotation`]. RANDOM_CB and RANDOM_SRV read the same offsets.
    Random,
}

/// Everything one AO layer reads.
#[derive(Clone, Copy, Debug)]
pub struct RefInput<'a> {
    pub width: u32,
    pub height: u32,
    /// Hardware depth, row-major, row 0 at the top, `width * height` values.
    pub depth: &'a [f32],
    /// The normal image (`width * height` texels, xyz read, w ignored), or None for depth only.
    pub normals: Option<&'a [[f32; 4]]>,
    pub camera: RefCamera,
    pub decode: NormalDecode,
    /// m_NormalSpace: right-handed normals have their decoded z negated.
    pub normal_space: NormalSpace,
    pub params: LayerParams,
    pub precision: Precision,
    pub taps: TapKind,
}

/// One pixel's AO: `value` from the nominal f64 test, and the interval [`lo`, `hi`] the GPU's
/// result may fall in given the f32 ties on the accept radius. Without ties all three are equal.
#[derive(Clone, Copy, Debug, Default)]
pub struct AoRange {
    pub lo: f32,
    pub hi: f32,
    pub value: f32,
}

impl AoRange {
    /// Unoccluded: exactly 1 (sky, discarded pixels).
    pub const ONE: AoRange = AoRange {
        lo: 1.0,
        hi: 1.0,
        value: 1.0,
    };

    /// True where the GPU may produce either side of a tie (lo ≠ hi).
    pub fn is_ambiguous(&self) -> bool {
        self.lo != self.hi
    }
}

/// Tolerance on the accept-radius test, in view units, for a pixel at distance `d0`: how far the
/// GPU's f32 `D0 − |A|` may lie from the f64 one.
fn tie_eps(d0: f64) -> f64 {
    4e-6 * d0 + 1e-6
}

/// The offset lists a layer may use: one list for [`TapKind::Fixed`], the 64 rotations' first
/// `valleys` taps for [`TapKind::Random`] (index = rotation).
pub(crate) fn tap_sets(kind: TapKind, valleys: usize) -> Vec<Vec<[i32; 2]>> {
    match kind {
        TapKind::Fixed => vec![taps(valleys).to_vec()],
        TapKind::Random => {
            let n = valleys.min(crate::patterns::PATTERN_TAPS);
            random_patterns().iter().map(|r| r[..n].to_vec()).collect()
        }
    }
}

/// The largest |x| or |y| over a layer's offsets: the apron its cache needs.
pub(crate) fn tap_reach(sets: &[Vec<[i32; 2]>]) -> usize {
    sets.iter()
        .flatten()
        .map(|o| o[0].abs().max(o[1].abs()))
        .max()
        .unwrap_or(0) as usize
}

/// The offset lists as index steps in a cache of row length `stride`.
pub(crate) fn cell_offsets(sets: &[Vec<[i32; 2]>], stride: usize) -> Vec<Vec<isize>> {
    let stride = stride as isize;
    sets.iter()
        .map(|set| {
            set.iter()
                .map(|o| o[1] as isize * stride + o[0] as isize)
                .collect()
        })
        .collect()
}

/// The AO pass result per pixel (before the R8_UNORM store): the fused full-resolution kernel
/// (no pre-process, z in f32). Random taps use rotation `(x · y) mod 64` of the pixel.
pub fn hdao_layer(input: &RefInput) -> Vec<AoRange> {
    let w = input.width as usize;
    let h = input.height as usize;
    assert!(w > 0 && h > 0, "empty image");
    assert_eq!(input.depth.len(), w * h, "depth size");
    if let Some(n) = input.normals {
        assert_eq!(n.len(), w * h, "normal image size");
    }
    let sets = tap_sets(input.taps, input.params.valleys);
    assert!(!sets[0].is_empty(), "no valleys");
    debug_assert!(sets.len() == 1 || sets.len() == ROTATIONS);

    let pad = tap_reach(&sets);
    let near_units;
    let input = if input.precision == Precision::GpuFp32 {
        near_units = in_near_units(input);
        &near_units
    } else {
        input
    };
    let grid = Grid::build(input, pad);
    let offs = cell_offsets(&sets, grid.stride);
    // A pixel whose own normal is not usable takes the depth-only AO: the positions without
    // normals, built only when there is such a pixel.
    let unusable = |i: usize| input.normals.is_some_and(|n| !normal_is_usable(input.decode, n[i]));
    let depth_only = (0..w * h)
        .any(unusable)
        .then(|| Grid::build(&RefInput { normals: None, ..*input }, pad));

    let k = Kernel::new(&input.params, sets[0].len());
    let mut out = vec![AoRange::ONE; w * h];
    par_rows(&mut out, w, |y, row| {
        let base_row = (y + pad) * grid.stride + pad;
        for (x, slot) in row.iter_mut().enumerate() {
            if is_sky(input.depth[y * w + x]) {
                continue; // stays AoRange::ONE
            }
            let o: &[isize] = if offs.len() == 1 {
                &offs[0]
            } else {
                &offs[rotation([x as u32, y as u32], 1, 0)]
            };
            let cells = match &depth_only {
                Some(d) if unusable(y * w + x) => &d.cells,
                _ => &grid.cells,
            };
            *slot = k.pixel(cells, base_row + x, o);
        }
    });
    out
}

/// The position the FP32 working precision's tile holds for an engine texel at NDC (`nx`,
/// `ny`), view z `z0` and decoded normal `nd` (hdao_tile.glsl `engine_fp32_value`): the
/// displaced z, xy rebuilt from it, plus the normal scale times the fp16 term
/// n.xy − ndc · tan · n.z; in f32 in the shader's order.
pub(crate) fn engine_fp32_position(cam: &RefCamera, nx: f32, ny: f32, z0: f32, nd: [f32; 3], ns: f32) -> [f32; 3] {
    let z = z0 + nd[2] * ns;
    let ex = round_to_f16(nd[0] - (nx * cam.tan_half_fov_h) * nd[2]);
    let ey = round_to_f16(nd[1] - (ny * -cam.tan_half_fov_v) * nd[2]);
    let (rx, ry) = cam.view_xy(nx, ny, z);
    [rx + ex * ns, ry + ey * ns, z]
}

/// The FP32 working precision's fused and direct AO passes work in units of the near plane
/// (so that their positions are the same bits at every scene scale): Q·near is Q, and every
/// view-unit parameter is divided by near in f32 (the fade-out's reciprocal multiplied).
pub(crate) fn in_near_units<'a>(input: &RefInput<'a>) -> RefInput<'a> {
    let near = input.camera.near;
    let p = input.params;
    let params = LayerParams {
        reject_radius: p.reject_radius / near,
        accept_radius: p.accept_radius / near,
        recip_fade_out_dist: p.recip_fade_out_dist * near,
        normal_scale: p.normal_scale / near,
        view_distance_fade: p.view_distance_fade / near,
        view_distance_discard: p.view_distance_discard / near,
        ..p
    };
    RefInput { camera: RefCamera { q_times_near: input.camera.q, ..input.camera }, params, ..*input }
}

/// Whether the kernel displaces along normal texel `n` (common.glsl `usable_normal`, on the
/// normal decoded in f32): finite and not (nearly) zero-length. A texel that is not displaces
/// nothing, and its pixel takes the depth-only AO.
pub fn normal_is_usable(decode: NormalDecode, n: [f32; 4]) -> bool {
    let d = decode_f32(decode, n);
    d.iter().all(|c| c.abs() < 1e18) && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= 1e-6
}

/// The texel that decodes to no displacement (what an unusable normal is replaced by).
fn neutral_normal(decode: NormalDecode) -> [f32; 4] {
    match decode {
        NormalDecode::Amd | NormalDecode::Unorm => [0.5, 0.5, 0.5, 0.0],
        NormalDecode::Signed => [0.0; 4],
    }
}

/// Within this distance of a rounding midpoint (in 1/255 units) the GPU's f32 AO may round
/// either way.
const R8_TIE: f64 = 1e-3;

/// `round(clamp(a, 0, 1) · 255 + bias)` (halves away from zero) as the R8 code; None for NaN.
/// The rounding is done by hand: `f64::round` is a libm call here, and this runs per pixel.
#[inline]
fn r8_code(a: f32, bias: f64) -> Option<usize> {
    let v = (a as f64).clamp(0.0, 1.0) * 255.0 + bias;
    if v.is_nan() {
        return None;
    }
    let v = v.max(0.0);
    let t = v as i64; // floor, v ≥ 0
    let k = if v - t as f64 >= 0.5 { t + 1 } else { t }; // v − t is exact
    Some(k.min(255) as usize)
}

/// The 256 R8_UNORM values as f32, `code / 255`.
fn r8_table() -> &'static [f32; 256] {
    static TABLE: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0f32; 256];
        for (k, v) in t.iter_mut().enumerate() {
            *v = (k as f64 / 255.0) as f32;
        }
        t
    })
}

#[inline]
fn r8_value(table: &[f32; 256], a: f32, bias: f64) -> f32 {
    r8_code(a, bias).map_or(f32::NAN, |k| table[k])
}

/// The code of `x` if it is exactly an R8 value.
#[inline]
fn r8_exact(table: &[f32; 256], x: f32) -> Option<usize> {
    let v = x * 255.0;
    if (0.0..=255.0).contains(&v) {
        let k = (v + 0.5) as usize;
        if table[k] == x {
            return Some(k);
        }
    }
    None
}

/// One value through an R8_UNORM store (see [`store_r8`]).
#[inline]
pub(crate) fn store_r8_one(r: AoRange) -> AoRange {
    let t = r8_table();
    AoRange {
        lo: r8_value(t, r.lo, -R8_TIE),
        hi: r8_value(t, r.hi, R8_TIE),
        value: r8_value(t, r.value, 0.0),
    }
}

/// What an R8_UNORM image holds after the GPU stores `ao` into it: round(clamp(a, 0, 1) · 255)
/// / 255, applied to `lo`, `hi` and `value` each. The GPU's f32 AO may sit on the other side of a
/// rounding midpoint than the f64 value: within `R8_TIE` (1e-3 in 1/255 units) of a midpoint
/// the interval takes both neighbours (`lo` rounds with a −1e-3 bias, `hi` with +1e-3, `value`
/// unbiased). Values already on the R8 grid come back unchanged.
pub fn store_r8(ao: &[AoRange]) -> Vec<AoRange> {
    let mut out = ao.to_vec();
    store_r8_in_place(&mut out);
    out
}

/// [`store_r8`] in place.
pub(crate) fn store_r8_in_place(ao: &mut [AoRange]) {
    par_chunks_mut(ao, |r| *r = store_r8_one(*r));
}

/// `x^p` for the 256 R8 values, exactly as `(x as f64).powf(p)` of the f32 value `x`.
pub(crate) struct PowR8 {
    p: f64,
    table: &'static [f32; 256],
    lut: [f64; 256],
}

impl PowR8 {
    pub(crate) fn new(p: f32) -> Self {
        let p = p as f64;
        let table = r8_table();
        let mut lut = [0.0; 256];
        for (v, &x) in lut.iter_mut().zip(table) {
            *v = (x as f64).powf(p);
        }
        PowR8 { p, table, lut }
    }

    #[inline]
    pub(crate) fn apply(&self, x: f32) -> f64 {
        match r8_exact(self.table, x) {
            Some(k) => self.lut[k],
            None => (x as f64).powf(self.p),
        }
    }
}

/// What the output pass writes: the R8_UNORM store ([`store_r8`]), then `q.powf(pow_intensity)`;
/// applied to `lo`, `hi` and `value` each. The interval widening of the store matters here
/// since `pow` later magnifies a one-step difference (×p near 1).
pub fn output_pass(ao: &[AoRange], pow_intensity: f32) -> Vec<AoRange> {
    // The pow is of the f64 quotient code / 255 (not of its f32 rounding).
    let p = pow_intensity as f64;
    let mut lut = [0.0f32; 256];
    for (k, v) in lut.iter_mut().enumerate() {
        *v = (k as f64 / 255.0).powf(p) as f32;
    }
    let pow = |a: f32, bias: f64| -> f32 { r8_code(a, bias).map_or(f32::NAN, |k| lut[k]) };
    par_map(ao, |r| AoRange {
        lo: pow(r.lo, -R8_TIE),
        hi: pow(r.hi, R8_TIE),
        value: pow(r.value, 0.0),
    })
}

/// `data.iter_mut().for_each(f)` on all cores.
pub(crate) fn par_chunks_mut<T: Send>(data: &mut [T], f: impl Fn(&mut T) + Sync) {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    if threads == 1 || data.len() < 1 << 14 {
        data.iter_mut().for_each(f);
        return;
    }
    let chunk = data.len().div_ceil(threads);
    let f = &f;
    std::thread::scope(|s| {
        for c in data.chunks_mut(chunk) {
            s.spawn(move || c.iter_mut().for_each(f));
        }
    });
}

/// `src.iter().map(f).collect()` on all cores.
pub(crate) fn par_map<T: Sync, U: Send + Copy + Default>(
    src: &[T],
    f: impl Fn(&T) -> U + Sync,
) -> Vec<U> {
    par_from_fn(src.len(), |i| f(&src[i]))
}

/// `(0..n).map(f).collect()` on all cores.
pub(crate) fn par_from_fn<U: Send + Copy + Default>(
    n: usize,
    f: impl Fn(usize) -> U + Sync,
) -> Vec<U> {
    let mut out = vec![U::default(); n];
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    if threads == 1 || n < 1 << 14 {
        for (i, o) in out.iter_mut().enumerate() {
            *o = f(i);
        }
        return out;
    }
    let chunk = n.div_ceil(threads);
    let f = &f;
    std::thread::scope(|s| {
        for (c, o) in out.chunks_mut(chunk).enumerate() {
            s.spawn(move || {
                for (j, o) in o.iter_mut().enumerate() {
                    *o = f(c * chunk + j);
                }
            });
        }
    });
    out
}

/// The cached positions of every image coordinate a tap can reach (the image plus `pad` texels
/// on each side), each as (x, y, z, |p|).
struct Grid {
    stride: usize,
    cells: Vec<[f64; 4]>,
}

impl Grid {
    fn build(input: &RefInput, pad: usize) -> Grid {
        let w = input.width as usize;
        let h = input.height as usize;
        let stride = w + 2 * pad;
        let rows = h + 2 * pad;
        let mut cells = vec![[0.0; 4]; stride * rows];
        let pos = TexelPos::new(input);
        par_rows(&mut cells, stride, |gy, row| {
            let py = gy as i64 - pad as i64;
            for (gx, slot) in row.iter_mut().enumerate() {
                let px = gx as i64 - pad as i64;
                let p = pos.at(px, py);
                *slot = cell(p);
            }
        });
        Grid { stride, cells }
    }
}

/// A cache cell: the position and its distance to the eye.
#[inline]
pub(crate) fn cell(p: [f64; 3]) -> [f64; 4] {
    [
        p[0],
        p[1],
        p[2],
        (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt(),
    ]
}

/// Step 1 of the kernel: the position stored for image coordinate (px, py).
struct TexelPos<'a> {
    input: &'a RefInput<'a>,
    w: i64,
    h: i64,
    rcp2x: f32,
    rcp2y: f32,
    normal_scale: f32,
}

impl<'a> TexelPos<'a> {
    fn new(input: &'a RefInput<'a>) -> Self {
        TexelPos {
            input,
            w: input.width as i64,
            h: input.height as i64,
            rcp2x: (2.0f64 / input.width as f64) as f32,
            rcp2y: (2.0f64 / input.height as f64) as f32,
            normal_scale: input.params.normal_scale,
        }
    }

    fn at(&self, px: i64, py: i64) -> [f64; 3] {
        let cx = px.clamp(0, self.w - 1);
        let cy = py.clamp(0, self.h - 1);
        let i = (cy * self.w + cx) as usize;
        let d = sanitize_depth(self.input.depth[i]);
        let dec = self.input.decode;
        let normal = self.input.normals.map(|n| if normal_is_usable(dec, n[i]) { n[i] } else { neutral_normal(dec) });
        // Depth only: xy from the unclamped coordinate. With normals: everything from the texel.
        let (qx, qy) = if normal.is_some() { (cx, cy) } else { (px, py) };
        match self.input.precision {
            Precision::Gpu => self.gpu(qx, qy, d, normal, false),
            Precision::GpuAofx2 => self.gpu(qx, qy, d, normal, true),
            Precision::F64 => self.f64(qx, qy, d, normal),
            Precision::GpuFp32 => self.gpu_fp32(px, py, qx, qy, d, normal),
        }
    }

    /// FP32 working precision: depth only, z in f32 and xy rebuilt at the tap pixel (px, py).
    /// With normals (hdao_tile.glsl `engine_fp32_value`): the displaced z in f32, xy rebuilt at
    /// the texel (qx, qy) from it, plus the normal scale times the fp16 term
    /// n.xy − ndc · tan · n.z, which depends on the normal and the pixel only.
    fn gpu_fp32(&self, px: i64, py: i64, qx: i64, qy: i64, d: f32, normal: Option<[f32; 4]>) -> [f64; 3] {
        let cam = &self.input.camera;
        let ndc = |x: i64, y: i64| (cam.ndc(x as f32, self.rcp2x, 0), cam.ndc(y as f32, self.rcp2y, 1));
        let z0 = cam.q_times_near / (cam.q - d);
        let Some(n) = normal else {
            let (nx, ny) = ndc(px, py);
            let (x, y) = cam.view_xy(nx, ny, z0);
            return [x as f64, y as f64, z0 as f64];
        };
        let (nx, ny) = ndc(qx, qy);
        let nd = flip_f32(self.input.normal_space, decode_f32(self.input.decode, n));
        engine_fp32_position(cam, nx, ny, z0, nd, self.normal_scale).map(|v| v as f64)
    }

    /// The shader's `precise` f32 arithmetic, in its order, then the shared-memory storage;
    /// `fp16_z`: AOFX 2.0's z, rounded to fp16 before xy is rebuilt (depth only) or after the
    /// displacement (with normals).
    fn gpu(&self, qx: i64, qy: i64, d: f32, normal: Option<[f32; 4]>, fp16_z: bool) -> [f64; 3] {
        let cam = &self.input.camera;
        let ndc_x = cam.ndc(qx as f32, self.rcp2x, 0);
        let ndc_y = cam.ndc(qy as f32, self.rcp2y, 1);
        let mut z = cam.q_times_near / (cam.q - d);
        if fp16_z && normal.is_none() {
            z = round_to_f16(z);
        }
        let (mut x, mut y) = cam.view_xy(ndc_x, ndc_y, z);
        if let Some(n) = normal {
            let nd = flip_f32(self.input.normal_space, decode_f32(self.input.decode, n));
            x += nd[0] * self.normal_scale;
            y += nd[1] * self.normal_scale;
            z += nd[2] * self.normal_scale;
            if fp16_z {
                z = round_to_f16(z);
            }
        }
        [round_to_f16(x) as f64, round_to_f16(y) as f64, z as f64]
    }

    fn f64(&self, qx: i64, qy: i64, d: f32, normal: Option<[f32; 4]>) -> [f64; 3] {
        let cam = &self.input.camera;
        let ndc_x = (qx as f64 + 0.5) * (2.0 / self.w as f64) - (1.0 + cam.center[0] as f64);
        let ndc_y = (qy as f64 + 0.5) * (2.0 / self.h as f64) - (1.0 + cam.center[1] as f64);
        let mut z = cam.q_times_near as f64 / (cam.q as f64 - d as f64);
        let (mut x, mut y) = cam.view_xy_f64(ndc_x, ndc_y, z);
        if let Some(n) = normal {
            let nd = self.input.normal_space.apply(decode_f64(self.input.decode, n));
            let s = self.normal_scale as f64;
            x += nd[0] * s;
            y += nd[1] * s;
            z += nd[2] * s;
        }
        [x, y, z]
    }
}

/// A normal texel as a displacement direction, in f64: AMD's `n − 0.5` (no `× 2`,
/// `hdao-reference.md` §2.2), `n · 2 − 1` for UNORM-stored normals, or as stored (signed).
pub(crate) fn decode_f64(decode: NormalDecode, n: [f32; 4]) -> [f64; 3] {
    let n = [n[0] as f64, n[1] as f64, n[2] as f64];
    match decode {
        NormalDecode::Amd => n.map(|c| c - 0.5),
        NormalDecode::Unorm => n.map(|c| c * 2.0 - 1.0),
        NormalDecode::Signed => n,
    }
}

/// A decoded f32 normal in the kernel's left-handed view space (the negation is exact).
pub(crate) fn flip_f32(space: NormalSpace, n: [f32; 3]) -> [f32; 3] {
    match space {
        NormalSpace::LeftHanded => n,
        NormalSpace::RightHanded => [n[0], n[1], -n[2]],
    }
}

/// [`decode_f64`] in f32, as the shader computes it.
pub(crate) fn decode_f32(decode: NormalDecode, n: [f32; 4]) -> [f32; 3] {
    match decode {
        NormalDecode::Amd => [n[0] - 0.5f32, n[1] - 0.5f32, n[2] - 0.5f32],
        NormalDecode::Unorm => [
            n[0] * 2.0f32 - 1.0f32,
            n[1] * 2.0f32 - 1.0f32,
            n[2] * 2.0f32 - 1.0f32,
        ],
        NormalDecode::Signed => [n[0], n[1], n[2]],
    }
}

/// Steps 2–5 of the kernel with the layer's parameters in f64.
pub(crate) struct Kernel {
    reject: f64,
    accept: f64,
    recip_fade_out: f64,
    valleys: f64,
    intensity: f64,
    fade: f64,
    discard: f64,
    fade_interval_length: f64,
}

/// One side's weight: nominal, and the least and greatest the GPU may give.
#[derive(Clone, Copy)]
struct Weight {
    value: f64,
    lo: f64,
    hi: f64,
}

impl Kernel {
    pub(crate) fn new(p: &LayerParams, valleys: usize) -> Self {
        Kernel {
            reject: p.reject_radius as f64,
            accept: p.accept_radius as f64,
            recip_fade_out: p.recip_fade_out_dist as f64,
            valleys: valleys as f64,
            intensity: p.linear_intensity as f64,
            fade: p.view_distance_fade as f64,
            discard: p.view_distance_discard as f64,
            fade_interval_length: fade_interval_length(p) as f64,
        }
    }

    #[inline]
    fn weight(&self, d: f64, eps: f64) -> Weight {
        let accepted = ((self.reject - d) * self.recip_fade_out).clamp(0.0, 1.0);
        let value = if d > self.accept { accepted } else { 0.0 };
        if (d - self.accept).abs() <= eps {
            Weight {
                value,
                lo: 0.0,
                hi: accepted,
            }
        } else {
            Weight {
                value,
                lo: value,
                hi: value,
            }
        }
    }

    /// The AO of the cache cell `c` with the taps `c ± offs` (cells are (x, y, z, |p|)).
    pub(crate) fn pixel(&self, cells: &[[f64; 4]], c: usize, offs: &[isize]) -> AoRange {
        let p = cells[c];
        if p[2] > self.discard {
            return AoRange::ONE;
        }
        let d0 = p[3];
        let eps = tie_eps(d0);
        // Below this, a side is rejected whatever the GPU's rounding: skip the weight math.
        let floor = self.accept - eps;
        let (mut occ, mut occ_lo, mut occ_hi) = (0.0f64, 0.0f64, 0.0f64);
        for &o in offs {
            let a = &cells[(c as isize + o) as usize];
            let b = &cells[(c as isize - o) as usize];
            let da = d0 - a[3];
            let db = d0 - b[3];
            if da < floor || db < floor {
                continue;
            }
            let wa = self.weight(da, eps);
            let wb = self.weight(db, eps);
            if wa.hi * wb.hi <= 0.0 {
                continue;
            }
            let a3 = angle_term(&p, a, b);
            occ += wa.value * wb.value * a3;
            occ_lo += wa.lo * wb.lo * a3;
            occ_hi += wa.hi * wb.hi * a3;
        }
        let t = ((p[2] - self.fade) / self.fade_interval_length).clamp(0.0, 1.0);
        let finish = |occ: f64| -> f32 {
            let ao = 1.0 - (occ / self.valleys * self.intensity).clamp(0.0, 1.0);
            (ao + (1.0 - ao) * t) as f32
        };
        AoRange {
            lo: finish(occ_hi),
            hi: finish(occ_lo),
            value: finish(occ),
        }
    }
}

/// a³ with a = clamp(dot(normalize(P − A), normalize(P − B)) + 0.9, 0, 1) · 1.2.
#[inline]
fn angle_term(p: &[f64; 4], a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let u = unit([p[0] - a[0], p[1] - a[1], p[2] - a[2]]);
    let v = unit([p[0] - b[0], p[1] - b[1], p[2] - b[2]]);
    let a = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2] + 0.9).clamp(0.0, 1.0) * 1.2;
    a * a * a
}

#[inline]
fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l < 1e-30 {
        [0.0; 3]
    } else {
        [v[0] / l, v[1] / l, v[2] / l]
    }
}

/// Runs `f(row_index, row)` over the rows of a row-major image on all cores. Rows go out in
/// small bands, dealt round-robin so that sky-heavy regions do not unbalance the threads.
pub(crate) fn par_rows<T: Send>(data: &mut [T], width: usize, f: impl Fn(usize, &mut [T]) + Sync) {
    const BAND: usize = 8;
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let rows = data.len() / width;
    let threads = threads.min(rows.div_ceil(BAND)).max(1);
    let band_len = BAND * width;
    if threads == 1 {
        for (y, row) in data.chunks_mut(width).enumerate() {
            f(y, row);
        }
        return;
    }
    let mut lists: Vec<Vec<(usize, &mut [T])>> = (0..threads).map(|_| Vec::new()).collect();
    for (i, band) in data.chunks_mut(band_len).enumerate() {
        lists[i % threads].push((i, band));
    }
    let f = &f;
    std::thread::scope(|s| {
        for list in lists {
            s.spawn(move || {
                for (i, band) in list {
                    for (r, row) in band.chunks_mut(width).enumerate() {
                        f(i * BAND + r, row);
                    }
                }
            });
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdao::FovMode;
    use crate::testkit::default_params;
    use crate::testkit::scenes::{render, Scene, SceneKind};

    const W: u32 = 256;
    const H: u32 = 144;

    fn run(
        scene: &Scene,
        normals: bool,
        params: LayerParams,
        precision: Precision,
        mode: FovMode,
    ) -> Vec<AoRange> {
        hdao_layer(&RefInput {
            width: scene.width,
            height: scene.height,
            depth: &scene.depth,
            normals: if normals { Some(&scene.normals) } else { None },
            camera: RefCamera::new(&scene.camera, mode),
            decode: NormalDecode::Signed,
            normal_space: NormalSpace::LeftHanded,
            params,
            precision,
            taps: TapKind::Fixed,
        })
    }

    /// `run` with the default parameters for `valleys` taps and AMD's field of view.
    fn run_amd(scene: &Scene, normals: bool, valleys: usize, precision: Precision) -> Vec<AoRange> {
        run(scene, normals, default_params(valleys), precision, FovMode::Amd)
    }

    /// Distance of pixel `i` from the nearest image edge.
    fn border(i: usize) -> usize {
        let (x, y) = (i % W as usize, i / W as usize);
        x.min(W as usize - 1 - x).min(y).min(H as usize - 1 - y)
    }

    #[test]
    fn flat_wall_is_unoccluded() {
        // With normals every tap takes the clamped texel's whole position, which folds the tap
        // lattice at the image edges: pixels within a few texels of an edge then see both taps
        // of some pairs nearer than themselves (up to ~0.3 occlusion at the corners). That is the
        // kernel's real behaviour, so only the interior is checked there. Depth only rebuilds xy
        // from the unclamped coordinate and the whole image is unoccluded.
        let s = render(SceneKind::FlatWall, W, H);
        for valleys in [8, 16, 24, 32] {
            for normals in [false, true] {
                for precision in [Precision::Gpu, Precision::F64] {
                    for mode in [FovMode::Exact, FovMode::Amd] {
                        let ao = run(&s, normals, default_params(valleys), precision, mode);
                        for (i, r) in ao.iter().enumerate() {
                            if normals && border(i) < crate::hdao::APRON as usize {
                                continue;
                            }
                            for v in [r.lo, r.hi, r.value] {
                                assert!(
                                    (1.0 - v).abs() <= 1.0 / 255.0,
                                    "valleys {valleys} normals {normals} {precision:?} {mode:?} pixel {i}: {r:?}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn sky_is_exactly_one() {
        for kind in [SceneKind::Corner, SceneKind::Stairs] {
            let s = render(kind, W, H);
            for normals in [false, true] {
                let ao = run_amd(&s, normals, 32, Precision::Gpu);
                let mut sky = 0;
                for (d, r) in s.depth.iter().zip(&ao) {
                    if *d == 1.0 {
                        assert!(
                            r.lo == 1.0 && r.hi == 1.0 && r.value == 1.0,
                            "{kind:?} {r:?}"
                        );
                        sky += 1;
                    }
                }
                assert!(sky > 0);
            }
        }
    }

    #[test]
    fn corner_crease_is_occluded() {
        let s = render(SceneKind::Corner, W, H);
        // The crease (y = −1, z = 8) projects to this row.
        let tan_v = (s.camera.fov as f64 * 0.5).tan();
        let ndc_y = 1.0 / (8.0 * tan_v);
        let crease_row = ((ndc_y + 1.0) * H as f64 * 0.5 - 0.5).round() as i64;
        for normals in [false, true] {
            let ao = run_amd(&s, normals, 16, Precision::Gpu);
            // Columns away from the left and right edges (see `flat_wall_is_unoccluded`).
            let min_near = |rows: std::ops::RangeInclusive<i64>| {
                rows.flat_map(|y| (16..W as i64 - 16).map(move |x| (y * W as i64 + x) as usize))
                    .map(|i| ao[i].value)
                    .fold(1.0f32, f32::min)
            };
            let near = min_near(crease_row - 3..=crease_row + 3);
            assert!(near < 0.9, "normals {normals}: crease min AO {near}");
            // Far from the crease, on the wall's middle and the near floor, nothing is occluded.
            let wall = min_near(crease_row - 40..=crease_row - 30);
            let floor = min_near(H as i64 - 20..=H as i64 - 1);
            assert!(
                wall > 0.99 && floor > 0.99,
                "normals {normals}: wall {wall} floor {floor}"
            );
        }
    }

    #[test]
    fn ranges_are_ordered() {
        for kind in SceneKind::all() {
            let s = render(kind, W, H);
            for normals in [false, true] {
                for precision in [Precision::Gpu, Precision::F64] {
                    let ao = run_amd(&s, normals, 32, precision);
                    for r in &ao {
                        assert!(r.lo <= r.value && r.value <= r.hi, "{kind:?} {r:?}");
                        assert!((0.0..=1.0).contains(&r.lo) && r.hi <= 1.0, "{kind:?} {r:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn f64_and_gpu_precision_differ_a_little() {
        let mut any_diff = false;
        for kind in SceneKind::all() {
            let s = render(kind, W, H);
            for normals in [false, true] {
                let g = run_amd(&s, normals, 32, Precision::Gpu);
                let f = run_amd(&s, normals, 32, Precision::F64);
                let diffs: Vec<f64> = g
                    .iter()
                    .zip(&f)
                    .map(|(a, b)| (a.value as f64 - b.value as f64).abs())
                    .collect();
                let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
                any_diff |= diffs.iter().any(|&d| d > 0.0);
                assert!(
                    mean < 0.5 / 255.0,
                    "{kind:?} normals {normals}: mean |Gpu − F64| = {mean}"
                );
            }
        }
        assert!(any_diff, "fp16 storage made no difference anywhere");
    }

    /// The kernel evaluated in f32 throughout, the way the shader does, from the Gpu positions.
    fn kernel_f32(input: &RefInput) -> Vec<f32> {
        let (w, h) = (input.width as i64, input.height as i64);
        let pos = TexelPos::new(input);
        let at = |x: i64, y: i64| pos.at(x, y).map(|v| v as f32);
        let len = |v: [f32; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let unit = |v: [f32; 3]| {
            let l = len(v);
            if l < 1e-30 {
                [0.0; 3]
            } else {
                [v[0] / l, v[1] / l, v[2] / l]
            }
        };
        let p = &input.params;
        let offsets = taps(p.valleys);
        let weight = |d: f32| {
            if d > p.accept_radius {
                ((p.reject_radius - d) * p.recip_fade_out_dist).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let c = at(x, y);
                if is_sky(input.depth[(y * w + x) as usize]) || c[2] > p.view_distance_discard {
                    out.push(1.0);
                    continue;
                }
                let d0 = len(c);
                let mut occ = 0.0f32;
                for o in offsets {
                    let a = at(x + o[0] as i64, y + o[1] as i64);
                    let b = at(x - o[0] as i64, y - o[1] as i64);
                    let (wa, wb) = (weight(d0 - len(a)), weight(d0 - len(b)));
                    if wa * wb > 0.0 {
                        let u = unit([c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
                        let v = unit([c[0] - b[0], c[1] - b[1], c[2] - b[2]]);
                        let t =
                            ((u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) + 0.9).clamp(0.0, 1.0) * 1.2;
                        occ += wa * wb * t * t * t;
                    }
                }
                let ao = 1.0 - (occ / offsets.len() as f32 * p.linear_intensity).clamp(0.0, 1.0);
                let t = ((c[2] - p.view_distance_fade) / fade_interval_length(&p)).clamp(0.0, 1.0);
                out.push(ao + (1.0 - ao) * t);
            }
        }
        out
    }

    #[test]
    fn an_f32_kernel_lands_in_the_range() {
        use crate::testkit::metrics::{compare_to_range, compare_to_value};
        for kind in SceneKind::all() {
            let s = render(kind, W, H);
            for normals in [false, true] {
                let input = RefInput {
                    width: W,
                    height: H,
                    depth: &s.depth,
                    normals: if normals { Some(&s.normals) } else { None },
                    camera: RefCamera::new(&s.camera, FovMode::Amd),
                    decode: NormalDecode::Signed,
                    normal_space: NormalSpace::LeftHanded,
                    params: default_params(32),
                    precision: Precision::Gpu,
                    taps: TapKind::Fixed,
                };
                let reference = hdao_layer(&input);
                let f32_ao = kernel_f32(&input);
                let range = compare_to_range(&f32_ao, &reference);
                assert!(range.max_abs < 1e-5, "{kind:?} normals {normals}: {range}");
                // Against the nominal value alone, only the tie pixels may be far off.
                let value = compare_to_value(&f32_ao, &reference);
                let far = f32_ao
                    .iter()
                    .zip(&reference)
                    .filter(|(g, r)| (**g - r.value).abs() >= 1e-5);
                assert!(
                    far.clone().all(|(_, r)| r.is_ambiguous()),
                    "{kind:?} normals {normals}: {value}"
                );
            }
        }
    }

    #[test]
    fn output_pass_quantises_then_powers() {
        let ao = [
            AoRange {
                lo: 0.5,
                hi: 0.5,
                value: 0.5,
            },
            AoRange {
                lo: -0.2,
                hi: 1.3,
                value: 0.999,
            },
        ];
        let q = output_pass(&ao, 1.0);
        assert_eq!(q[0].value, (128.0f64 / 255.0) as f32);
        assert_eq!((q[1].lo, q[1].hi, q[1].value), (0.0, 1.0, 1.0));
        let q2 = output_pass(&ao, 2.0);
        assert_eq!(q2[0].value, ((128.0f64 / 255.0).powi(2)) as f32);
    }

    #[test]
    fn r8_rounding_is_round_half_away() {
        // The hand-made rounding against f64::round, on a dense sweep, the midpoints and the
        // values just around them.
        let old = |a: f32, bias: f64| {
            ((a as f64).clamp(0.0, 1.0) * 255.0 + bias)
                .round()
                .clamp(0.0, 255.0)
        };
        let mut xs: Vec<f32> = (0..=200_000).map(|i| i as f32 / 200_000.0).collect();
        for k in 0..256 {
            let m = (k as f32 + 0.5) / 255.0;
            xs.extend([
                m,
                f32::from_bits(m.to_bits() - 1),
                f32::from_bits(m.to_bits() + 1),
                k as f32 / 255.0,
            ]);
        }
        xs.extend([
            -1.0,
            -0.0,
            1.5,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.499_999_97,
        ]);
        for &x in &xs {
            for bias in [-R8_TIE, 0.0, R8_TIE] {
                assert_eq!(
                    r8_code(x, bias).map(|k| k as f64),
                    Some(old(x, bias)),
                    "{x} {bias}"
                );
            }
        }
        assert_eq!(r8_code(f32::NAN, 0.0), None);
        // R8 values go through the store unchanged, and through PowR8 as powf.
        let t = r8_table();
        let p = PowR8::new(2.5);
        for (k, &v) in t.iter().enumerate() {
            let r = store_r8_one(AoRange {
                lo: v,
                hi: v,
                value: v,
            });
            assert_eq!((r.lo, r.hi, r.value), (v, v, v));
            assert_eq!(r8_exact(t, v), Some(k));
            assert_eq!(p.apply(v), (v as f64).powf(2.5));
        }
        assert_eq!(p.apply(0.3), (0.3f32 as f64).powf(2.5));
    }

    #[test]
    fn the_camera_comes_from_the_desc_values() {
        // AMD's sample camera (hdao-reference.md §1.5): FOV π/4, near 0.1, far 1000.
        let cam = Camera { fov: std::f32::consts::FRAC_PI_4, aspect: 16.0 / 9.0, near: 0.1, far: 1000.0 };
        let amd = RefCamera::new(&cam, FovMode::Amd);
        let exact = RefCamera::new(&cam, FovMode::Exact);
        let close = |a: f32, b: f64| ((a as f64 - b) / b).abs() < 1e-6;
        assert!(close(amd.q, 1000.0 / 999.9) && close(amd.q_times_near, 100.0 / 999.9), "{amd:?}");
        assert!(close(amd.tan_half_fov_v, 0.414_213_562_373), "tan(π/8): {amd:?}");
        // AMD's horizontal tangent is tan(fov·aspect/2), wider than the exact aspect·tan(fov/2).
        assert!(close(amd.tan_half_fov_h, (std::f64::consts::PI / 8.0 * 16.0 / 9.0).tan()), "{amd:?}");
        assert!(close(exact.tan_half_fov_h, 0.414_213_562_373 * 16.0 / 9.0), "{exact:?}");
        assert_eq!(amd.tan_half_fov_v, exact.tan_half_fov_v);
        // AMD's f32 bits (each operation rounded to f32, computed by hand): tanH of the rounded
        // argument 0x3f32b8c3 is 0x3f56cf3d (the unrounded one gives …3c); at far 200 the
        // rounded far − near (0x4347e666) gives Q = 0x3f801065 and Q·near = 0x3dcce708, one
        // ulp above an f64 evaluation rounded once.
        assert_eq!([amd.q, amd.q_times_near, amd.tan_half_fov_h, amd.tan_half_fov_v].map(f32::to_bits), [0x3f80_0347, 0x3dcc_d20b, 0x3f56_cf3d, 0x3ed4_13cd]);
        let near200 = RefCamera::new(&Camera { far: 200.0, ..cam }, FovMode::Amd);
        assert_eq!((near200.q.to_bits(), near200.q_times_near.to_bits()), (0x3f80_1065, 0x3dcc_e708));
        // Depth 0 is the near plane, Q (1 − near/z) comes back as z, 1 and NaN are the far plane.
        assert!((amd.view_z(0.0) - 0.1).abs() < 1e-6);
        for z in [0.5f64, 3.0, 40.0] {
            let d = (1000.0 / 999.9) * (1.0 - 0.1 / z);
            assert!((amd.view_z(d as f32) - z).abs() / z < 1e-3, "z {z}");
        }
        assert!((amd.view_z(1.0) - 1000.0).abs() < 0.5 && amd.view_z(f32::NAN) == amd.view_z(1.0));
        assert!(is_sky(1.0) && is_sky(f32::NAN) && is_sky(2.0) && !is_sky(0.999_999));
        assert_eq!((sanitize_depth(-0.5), sanitize_depth(f32::INFINITY)), (0.0, 1.0));
        // An infinite far plane: Q → 1, Q·near → near.
        let inf = RefCamera::new(&Camera { far: f32::INFINITY, ..cam }, FovMode::Amd);
        assert_eq!((inf.q, inf.q_times_near), (1.0, 0.1));
        // Row 0 is the top of the image: view y up, x right, both zero on the optical axis.
        let (x, y) = amd.view_xy(-0.9, -0.9, 2.0);
        assert!(x < 0.0 && y > 0.0, "top left at ({x}, {y})");
        let (x, y) = amd.view_xy_f64(0.5, 0.5, 2.0);
        assert!(x > 0.0 && y < 0.0, "bottom right at ({x}, {y})");
        assert_eq!(amd.view_xy(0.0, 0.0, 7.0), (0.0, -0.0));
    }

    #[test]
    fn rotations_follow_the_pixel_or_the_slice() {
        assert_eq!(rotation([3, 5], 1, 9), 15);
        assert_eq!(rotation([9, 9], 1, 0), 81 - 64);
        assert_eq!(rotation([u32::MAX, 2], 1, 0), (u32::MAX.wrapping_mul(2) % 64) as usize);
        assert_eq!((rotation([100, 7], 2, 3), rotation([1, 1], 8, 63), rotation([1, 1], 8, 64)), (3, 63, 0));
        let p = LayerParams { view_distance_fade: 10.0, view_distance_discard: 14.0, ..default_params(8) };
        assert_eq!(fade_interval_length(&p), 4.0);
        // The f32 difference, as AMD uploads it: 33.3 − 1.1 rounds to 0x4200cccd (32.2).
        let p = LayerParams { view_distance_fade: 1.1, view_distance_discard: 33.3, ..p };
        assert_eq!(fade_interval_length(&p).to_bits(), 0x4200_cccd);
    }

    #[test]
    fn gpu_positions_match_the_shader_arithmetic() {
        // One texel by hand: xy fp16, z f32.
        let s = render(SceneKind::Room, 64, 36);
        let input = RefInput {
            width: 64,
            height: 36,
            depth: &s.depth,
            normals: None,
            camera: RefCamera::new(&s.camera, FovMode::Amd),
            decode: NormalDecode::Signed,
            normal_space: NormalSpace::LeftHanded,
            params: default_params(16),
            precision: Precision::Gpu,
            taps: TapKind::Fixed,
        };
        let pos = TexelPos::new(&input);
        let (px, py) = (-3i64, 40i64); // outside: xy unclamped, z from texel (0, 35)
        let cam = input.camera;
        let d = s.depth[35 * 64];
        let z = cam.q_times_near / (cam.q - d);
        let nx = (px as f32 + 0.5) * (2.0f64 / 64.0) as f32 - 1.0;
        let ny = (py as f32 + 0.5) * (2.0f64 / 36.0) as f32 - 1.0;
        let want = [
            round_to_f16(nx * z * cam.tan_half_fov_h) as f64,
            round_to_f16(ny * z * -cam.tan_half_fov_v) as f64,
            z as f64,
        ];
        assert_eq!(pos.at(px, py), want);
        // With normals the whole position is the clamped texel's.
        let with_n = RefInput {
            normals: Some(&s.normals),
            ..input
        };
        let pos_n = TexelPos::new(&with_n);
        assert_eq!(pos_n.at(px, py), pos_n.at(0, 35));
    }
}
