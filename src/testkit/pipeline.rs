//! The CPU reference of the whole multi-layer pipeline (`hdao-reference.md` §3): per layer the
//! pre-process (downscale + de-interleave), the AO pass on the pre-processed slices (or the fused
//! full-resolution kernel of [`reference`](super::reference)), the upsample, the blur decision,
//! the combine, the separable bilateral blur and the output pass.
//!
//! Every stage works on [`AoRange`] intervals: `lo` and `hi` go through the same operation as
//! `value`, and every result the GPU stores in an R8_UNORM image goes through [`store_r8`].
//! Where a strict `<` depth test of the upsample or the blur could go either way in the GPU's f32
//! arithmetic (within 1e-5 · z), the interval covers both outcomes.

use crate::hdao::{round_to_f16, LayerParams, NormalDecode};
use crate::testkit::reference::{
    cell, cell_offsets, decode_f32, decode_f64, engine_fp32_position, hdao_layer, in_near_units, is_sky, output_pass, par_from_fn, par_rows,
    rotation, sanitize_depth, store_r8_in_place, store_r8_one, tap_reach,
    tap_sets, AoRange, Kernel, PowR8, Precision, RefCamera, RefInput, TapKind,
};

/// Relative tolerance of the upsample's and the blur's depth tests (and of the upsample's
/// nearest-depth choice), times the centre's view z.
const DEPTH_TIE: f64 = 1e-5;

/// One layer's sizes: the full input, the scaled image and the de-interleaved slices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerGeom {
    /// Full (input and output) size.
    pub width: u32,
    pub height: u32,
    pub scale: f32,
    /// De-interleave factor F (1, 2, 4 or 8); F² slices.
    pub factor: u32,
    /// `max(1, floor(full · scale))`, the multiply in f32.
    pub scaled_width: u32,
    pub scaled_height: u32,
    /// `ceil(scaled / F)`.
    pub slice_width: u32,
    pub slice_height: u32,
}

impl LayerGeom {
    pub fn new(width: u32, height: u32, scale: f32, factor: u32) -> LayerGeom {
        assert!(width > 0 && height > 0, "empty image");
        assert!(scale > 0.0 && scale <= 1.0, "scale {scale} outside (0, 1]");
        assert!(
            matches!(factor, 1 | 2 | 4 | 8),
            "de-interleave factor {factor}"
        );
        let scaled = |n: u32| ((n as f32 * scale).floor() as u32).max(1);
        let (w, h) = (scaled(width), scaled(height));
        LayerGeom {
            width,
            height,
            scale,
            factor,
            scaled_width: w,
            scaled_height: h,
            slice_width: w.div_ceil(factor),
            slice_height: h.div_ceil(factor),
        }
    }

    /// True for the layers the fused full-resolution kernel runs (scale 1, F 1): no pre-process.
    pub fn is_fused(&self) -> bool {
        self.scale == 1.0 && self.factor == 1
    }

    pub fn slice_count(&self) -> usize {
        (self.factor * self.factor) as usize
    }

    /// Texels per slice.
    pub fn slice_len(&self) -> usize {
        self.slice_width as usize * self.slice_height as usize
    }

    /// `scaled_width * scaled_height`.
    pub fn scaled_len(&self) -> usize {
        self.scaled_width as usize * self.scaled_height as usize
    }

    /// The full-resolution texel a scaled coordinate decimates from, per axis:
    /// `min(floor((2p + 1) · full / (2 · scaled)), full − 1)`. Coordinates past the scaled image
    /// (slice padding) clamp.
    pub fn src(&self, p: [u32; 2]) -> [u32; 2] {
        [
            decimate(p[0], self.width, self.scaled_width),
            decimate(p[1], self.height, self.scaled_height),
        ]
    }

    /// The scaled texel the point upsample reads for full pixel `p`:
    /// `min(floor((2p + 1) · scaled / (2 · full)), scaled − 1)`.
    pub fn upsample_src(&self, p: [u32; 2]) -> [u32; 2] {
        [
            decimate(p[0], self.scaled_width, self.width),
            decimate(p[1], self.scaled_height, self.height),
        ]
    }

    /// The slice and slice texel of scaled pixel `p`: slice `sx + F · sy` with `(sx, sy) = p mod
    /// F`, texel `p / F`.
    pub fn slice_of(&self, p: [u32; 2]) -> (usize, [u32; 2]) {
        let f = self.factor;
        let s = (p[0] % f + f * (p[1] % f)) as usize;
        (s, [p[0] / f, p[1] / f])
    }

    /// The scaled coordinate of slice texel `t` in slice `s` (may lie past the scaled image).
    pub fn scaled_of(&self, s: usize, t: [u32; 2]) -> [u32; 2] {
        let f = self.factor;
        [t[0] * f + s as u32 % f, t[1] * f + s as u32 / f]
    }

    /// Index of slice texel `t` of slice `s` in the pre-processed buffer.
    pub fn pre_index(&self, s: usize, t: [u32; 2]) -> usize {
        s * self.slice_len() + t[1] as usize * self.slice_width as usize + t[0] as usize
    }
}

/// `min(floor((2p + 1) · to / (2 · from)), to − 1)` in u64: the texel of a `to`-long axis whose
/// span holds the centre of texel `p` of a `from`-long axis.
fn decimate(p: u32, to: u32, from: u32) -> u32 {
    let v = (2 * p as u64 + 1) * to as u64 / (2 * from as u64);
    v.min(to as u64 - 1) as u32
}

/// `(2 / n)` in f32, the shader's `rcp2_size`.
fn rcp2(n: u32) -> f32 {
    (2.0f64 / n as f64) as f32
}

/// The pre-process pass (§3.1): for every texel of every slice, the decimated depth as view z,
/// and with normals the displaced position. Layout `slice * slice_len + t.y * slice_width + t.x`.
///
/// Depth only: `[fp16(z), 0, 0, 0]` (an R16_SFLOAT texel). With normals: `[fp16(z), fp16(x),
/// fp16(y), fp16(z + n.z · scale)]` (RGBA16F: `.x` raw z, `.yzw` the displaced position), x and y
/// from the scaled coordinate, whose padding texels lie past the image. [`Precision::F64`]
/// computes in f64 and rounds to f32 only (no fp16).
pub fn preprocess(input: &RefInput, g: &LayerGeom) -> Vec<[f32; 4]> {
    slices_of(input, g, true, false)
}

/// What the direct slice AO pass (scale 1, F > 1: no pre-process pass) caches, as slices in the
/// layout of [`preprocess`]: z linearised in f32 without the fp16 rounding; with normals the
/// displaced x and y rounded to fp16 (the tile's packed xy) and z in f32. In
/// [`Precision::GpuAofx2`] z is rounded to fp16 too: exactly what the pre-process stores. In
/// [`Precision::GpuFp32`] with normals the slices hold the final positions (the tile's scale-free
/// normal term, `reference::engine_fp32_position`), to be read as they are.
pub fn slices_direct(input: &RefInput, g: &LayerGeom) -> Vec<[f32; 4]> {
    assert_eq!(g.scale, 1.0, "the direct slice pass is for scale-1 layers");
    slices_of(input, g, input.precision == Precision::GpuAofx2, true)
}

fn slices_of(input: &RefInput, g: &LayerGeom, fp16_z: bool, direct: bool) -> Vec<[f32; 4]> {
    check_input(input, g);
    let zr = |z: f32| if fp16_z { round_to_f16(z) } else { z };
    let cam = &input.camera;
    let ns = input.params.normal_scale;
    let (rx, ry) = (rcp2(g.scaled_width), rcp2(g.scaled_height));
    let sw = g.slice_width as usize;
    let sh = g.slice_height as usize;
    let mut out = vec![[0.0f32; 4]; g.slice_count() * g.slice_len()];
    par_rows(&mut out, sw, |r, row| {
        let s = r / sh;
        let ty = (r % sh) as u32;
        for (tx, texel) in row.iter_mut().enumerate() {
            let p = g.scaled_of(s, [tx as u32, ty]);
            let q = g.src(p);
            let i = q[1] as usize * g.width as usize + q[0] as usize;
            let d = sanitize_depth(input.depth[i]);
            let normal = input.normals.map(|n| n[i]);
            *texel = match input.precision {
                Precision::Gpu | Precision::GpuFp32 | Precision::GpuAofx2 => {
                    let zr = |z: f32| if input.precision == Precision::GpuFp32 { z } else { zr(z) };
                    let round_to_f16 = |v: f32| if input.precision == Precision::GpuFp32 { v } else { round_to_f16(v) };
                    let z = cam.q_times_near / (cam.q - d);
                    match normal {
                        None => [zr(z), 0.0, 0.0, 0.0],
                        Some(n) if direct && input.precision == Precision::GpuFp32 => {
                            let ndc_x = cam.ndc(p[0] as f32, rx, 0);
                            let ndc_y = cam.ndc(p[1] as f32, ry, 1);
                            let [x, y, zd] = engine_fp32_position(cam, ndc_x, ndc_y, z, decode_f32(input.decode, n), ns);
                            [z, x, y, zd]
                        }
                        Some(n) => {
                            let ndc_x = cam.ndc(p[0] as f32, rx, 0);
                            let ndc_y = cam.ndc(p[1] as f32, ry, 1);
                            let (mut x, mut y) = cam.view_xy(ndc_x, ndc_y, z);
                            let nd = decode_f32(input.decode, n);
                            x += nd[0] * ns;
                            y += nd[1] * ns;
                            let zd = z + nd[2] * ns;
                            [zr(z), round_to_f16(x), round_to_f16(y), zr(zd)]
                        }
                    }
                }
                Precision::F64 => {
                    let z = cam.q_times_near as f64 / (cam.q as f64 - d as f64);
                    match normal {
                        None => [z as f32, 0.0, 0.0, 0.0],
                        Some(n) => {
                            let ndc_x = (p[0] as f64 + 0.5) * (2.0 / g.scaled_width as f64) - (1.0 + cam.center[0] as f64);
                            let ndc_y = (p[1] as f64 + 0.5) * (2.0 / g.scaled_height as f64) - (1.0 + cam.center[1] as f64);
                            let nd = decode_f64(input.decode, n);
                            let s = ns as f64;
                            let (vx, vy) = cam.view_xy_f64(ndc_x, ndc_y, z);
                            let (x, y) = (vx + nd[0] * s, vy + nd[1] * s);
                            let zd = z + nd[2] * s;
                            [z as f32, x as f32, y as f32, zd as f32]
                        }
                    }
                }
            };
        }
    });
    out
}

/// The scaled image (`scaled_width * scaled_height`, row-major) of the pre-processed `.x`.
pub fn reinterleave(pre: &[[f32; 4]], g: &LayerGeom) -> Vec<f32> {
    assert_eq!(
        pre.len(),
        g.slice_count() * g.slice_len(),
        "pre-processed size"
    );
    let (w, h) = (g.scaled_width, g.scaled_height);
    let mut out = Vec::with_capacity(g.scaled_len());
    for y in 0..h {
        for x in 0..w {
            let (s, t) = g.slice_of([x, y]);
            out.push(pre[g.pre_index(s, t)][0]);
        }
    }
    out
}

/// The AO pass on pre-processed slices (all slices, as the GPU's one dispatch), for the scaled
/// image (`scaled_width * scaled_height`), before the R8 store.
///
/// A slice cell c (taps reach ±16 slice texels) reads texel clamp(c) of the same slice. Depth
/// only: z is that texel's `.x` and xy is rebuilt from the unclamped scaled coordinate
/// `c · F + (sx, sy)` with `rcp2` of the scaled size (xy stored as fp16). With normals: the
/// texel's `.yzw` is the position. Sky is tested on the raw depth at the pixel's source texel.
/// Tap offsets are in slice texels; random taps use [`rotation`]`(p, F, slice)`.
pub fn hdao_preprocessed(input: &RefInput, g: &LayerGeom, pre: &[[f32; 4]]) -> Vec<AoRange> {
    check_input(input, g);
    assert_eq!(
        pre.len(),
        g.slice_count() * g.slice_len(),
        "pre-processed size"
    );
    let sets = tap_sets(input.taps, input.params.valleys);
    assert!(!sets[0].is_empty(), "no valleys");
    let pad = tap_reach(&sets);

    let f = g.factor as i64;
    let (sw, sh) = (g.slice_width as usize, g.slice_height as usize);
    let stride = sw + 2 * pad;
    let rows = sh + 2 * pad;
    let slice_cells = stride * rows;
    let cam = &input.camera;
    let (rx, ry) = (rcp2(g.scaled_width), rcp2(g.scaled_height));
    let with_normals = input.normals.is_some();

    let mut cells = vec![[0.0f64; 4]; g.slice_count() * slice_cells];
    par_rows(&mut cells, stride, |r, row| {
        let s = r / rows;
        let cy = (r % rows) as i64 - pad as i64;
        let (sx, sy) = (s as i64 % f, s as i64 / f);
        let ty = cy.clamp(0, sh as i64 - 1) as u32;
        for (gx, slot) in row.iter_mut().enumerate() {
            let cx = gx as i64 - pad as i64;
            let tx = cx.clamp(0, sw as i64 - 1) as u32;
            let t = pre[g.pre_index(s, [tx, ty])];
            let pos = if with_normals && input.precision == Precision::GpuFp32 {
                // xy rebuilt at the unclamped slice texel's pixel plus the fp16 deviation.
                let (qx, qy) = (cx * f + sx, cy * f + sy);
                let ndc_x = cam.ndc(qx as f32, rx, 0);
                let ndc_y = cam.ndc(qy as f32, ry, 1);
                let z = t[3];
                let (bx, by) = cam.view_xy(ndc_x, ndc_y, z);
                [(bx + round_to_f16(t[1] - bx)) as f64, (by + round_to_f16(t[2] - by)) as f64, z as f64]
            } else if with_normals {
                [t[1] as f64, t[2] as f64, t[3] as f64]
            } else {
                let (qx, qy) = (cx * f + sx, cy * f + sy);
                let z = t[0];
                match input.precision {
                    Precision::Gpu | Precision::GpuFp32 | Precision::GpuAofx2 => {
                        let ndc_x = cam.ndc(qx as f32, rx, 0);
                        let ndc_y = cam.ndc(qy as f32, ry, 1);
                        let (x, y) = cam.view_xy(ndc_x, ndc_y, z);
                        if input.precision == Precision::GpuFp32 {
                            [x as f64, y as f64, z as f64]
                        } else {
                            [round_to_f16(x) as f64, round_to_f16(y) as f64, z as f64]
                        }
                    }
                    Precision::F64 => {
                        let ndc_x = (qx as f64 + 0.5) * (2.0 / g.scaled_width as f64) - (1.0 + cam.center[0] as f64);
                        let ndc_y = (qy as f64 + 0.5) * (2.0 / g.scaled_height as f64) - (1.0 + cam.center[1] as f64);
                        let z = z as f64;
                        let (x, y) = cam.view_xy_f64(ndc_x, ndc_y, z);
                        [x, y, z]
                    }
                }
            };
            *slot = cell(pos);
        }
    });

    let offs = cell_offsets(&sets, stride);
    let k = Kernel::new(&input.params, sets[0].len());
    let w = g.scaled_width as usize;
    let mut out = vec![AoRange::ONE; g.scaled_len()];
    par_rows(&mut out, w, |y, row| {
        let fu = g.factor as usize;
        let (sy, ty) = (y % fu, y / fu);
        // Slice by slice, so that the taps of consecutive pixels stay in one slice's cache.
        for sx in 0..fu.min(w) {
            let s = sx + fu * sy;
            let base = s * slice_cells + (ty + pad) * stride + pad;
            for (tx, x) in (sx..w).step_by(fu).enumerate() {
                let p = [x as u32, y as u32];
                let q = g.src(p);
                if is_sky(input.depth[q[1] as usize * g.width as usize + q[0] as usize]) {
                    continue; // stays AoRange::ONE
                }
                let o: &[isize] = if offs.len() == 1 {
                    &offs[0]
                } else {
                    &offs[rotation(p, g.factor, s as u32)]
                };
                row[x] = k.pixel(&cells, base + tx, o);
            }
        }
    });
    out
}

fn check_input(input: &RefInput, g: &LayerGeom) {
    assert_eq!(
        (input.width, input.height),
        (g.width, g.height),
        "layer geometry size"
    );
    let n = g.width as usize * g.height as usize;
    assert_eq!(input.depth.len(), n, "depth size");
    if let Some(nrm) = input.normals {
        assert_eq!(nrm.len(), n, "normal image size");
    }
}

/// AMD's point upsample: full pixel p copies scaled texel [`LayerGeom::upsample_src`]`(p)`.
pub fn upsample_point(ao: &[AoRange], g: &LayerGeom) -> Vec<AoRange> {
    assert_eq!(ao.len(), g.scaled_len(), "scaled AO size");
    let (w, fw) = (g.scaled_width as usize, g.width as usize);
    let cols: Vec<usize> = (0..g.width)
        .map(|x| g.upsample_src([x, 0])[0] as usize)
        .collect();
    let mut out = vec![AoRange::ONE; fw * g.height as usize];
    par_rows(&mut out, fw, |y, row| {
        let sy = g.upsample_src([0, y as u32])[1] as usize;
        for (slot, &sx) in row.iter_mut().zip(&cols) {
            *slot = ao[sy * w + sx];
        }
    });
    out
}

/// Per-axis bilinear set-up of the bilateral upsample: the two scaled texels (clamped) and the
/// fraction toward the second.
fn bilinear_axis(p: u32, full: u32, scaled: u32) -> ([usize; 2], f64) {
    let pos = (p as f64 + 0.5) * (scaled as f64 / full as f64) - 0.5;
    let i0 = pos.floor();
    let f = pos - i0;
    let clamp = |i: f64| i.clamp(0.0, scaled as f64 - 1.0) as usize;
    ([clamp(i0), clamp(i0 + 1.0)], f)
}

/// Our depth-guided upsample (an option; AMD's is compiled out): the four bilinear neighbours,
/// each kept only where its view z (at its source texel) is within `threshold` of the pixel's
/// (strict `<`), renormalised; with no weight above 1e-5 the neighbour nearest in depth (first
/// of (0,0), (1,0), (0,1), (1,1) on equal). Not R8-stored here.
pub fn upsample_bilateral(
    ao: &[AoRange],
    g: &LayerGeom,
    depth: &[f32],
    camera: &RefCamera,
    threshold: f32,
) -> Vec<AoRange> {
    assert_eq!(ao.len(), g.scaled_len(), "scaled AO size");
    let (w, fw, fh) = (g.scaled_width as usize, g.width as usize, g.height as usize);
    assert_eq!(depth.len(), fw * fh, "depth size");
    let zs: Vec<f64> = (0..g.scaled_len())
        .map(|i| {
            let q = g.src([(i % w) as u32, (i / w) as u32]);
            camera.view_z(depth[q[1] as usize * fw + q[0] as usize])
        })
        .collect();
    let cols: Vec<([usize; 2], f64)> = (0..g.width)
        .map(|x| bilinear_axis(x, g.width, g.scaled_width))
        .collect();
    let t = threshold as f64;
    let mut out = vec![AoRange::ONE; fw * fh];
    par_rows(&mut out, fw, |y, row| {
        let (ys, fy) = bilinear_axis(y as u32, g.height, g.scaled_height);
        for (x, slot) in row.iter_mut().enumerate() {
            let (xs, fx) = cols[x];
            let zp = camera.view_z(depth[y * fw + x]);
            let eps = DEPTH_TIE * zp.abs();
            let idx = [
                ys[0] * w + xs[0],
                ys[0] * w + xs[1],
                ys[1] * w + xs[0],
                ys[1] * w + xs[1],
            ];
            let bil = [
                (1.0 - fx) * (1.0 - fy),
                fx * (1.0 - fy),
                (1.0 - fx) * fy,
                fx * fy,
            ];
            let dz = idx.map(|i| (zs[i] - zp).abs());
            let pass = dz.map(|d| d < t);
            let ambiguous = dz.map(|d| (d - t).abs() <= eps);
            let vals = idx.map(|i| ao[i]);
            *slot = bilateral_pick(&bil, &dz, pass, ambiguous, &vals, eps);
        }
    });
    out
}

/// The bilateral upsample's result over every outcome of the ambiguous depth tests.
fn bilateral_pick(
    bil: &[f64; 4],
    dz: &[f64; 4],
    pass: [bool; 4],
    ambiguous: [bool; 4],
    vals: &[AoRange; 4],
    eps: f64,
) -> AoRange {
    let outcome = |mask: [bool; 4]| -> AoRange {
        let (mut lo, mut hi, mut v, mut ws) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..4 {
            if mask[i] {
                ws += bil[i];
                lo += bil[i] * vals[i].lo as f64;
                hi += bil[i] * vals[i].hi as f64;
                v += bil[i] * vals[i].value as f64;
            }
        }
        if ws > 1e-5 {
            return AoRange {
                lo: (lo / ws) as f32,
                hi: (hi / ws) as f32,
                value: (v / ws) as f32,
            };
        }
        // The nearest in depth; neighbours within eps of the nearest are possible too.
        let mut best = 0;
        for i in 1..4 {
            if dz[i] < dz[best] {
                best = i;
            }
        }
        let mut r = vals[best];
        for i in 0..4 {
            if dz[i] - dz[best] <= eps {
                r.lo = r.lo.min(vals[i].lo);
                r.hi = r.hi.max(vals[i].hi);
            }
        }
        r
    };
    let mut r = outcome(pass);
    if ambiguous.iter().any(|&a| a) {
        for bits in 0..16u32 {
            let mut mask = pass;
            let mut valid = true;
            for i in 0..4 {
                let on = bits & (1 << i) != 0;
                if ambiguous[i] {
                    mask[i] = on;
                } else if on {
                    valid = false; // enumerate each mask once
                }
            }
            if valid {
                let o = outcome(mask);
                r.lo = r.lo.min(o.lo);
                r.hi = r.hi.max(o.hi);
            }
        }
    }
    r
}

/// The combine (AMD's "dilate"): per pixel the min over the layers of `ao^pow`, then the R8
/// store. `layers` holds each active layer's full-resolution AO and its pow intensity.
pub fn combine(layers: &[(&[AoRange], f32)]) -> Vec<AoRange> {
    assert!(!layers.is_empty(), "combine of no layers");
    let n = layers[0].0.len();
    assert!(
        layers.iter().all(|(a, _)| a.len() == n),
        "layer sizes differ"
    );
    let pows: Vec<PowR8> = layers.iter().map(|&(_, p)| PowR8::new(p)).collect();
    par_from_fn(n, |i| {
        let (mut lo, mut hi, mut v) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
        for ((a, _), pw) in layers.iter().zip(&pows) {
            lo = lo.min(pw.apply(a[i].lo));
            hi = hi.min(pw.apply(a[i].hi));
            v = v.min(pw.apply(a[i].value));
        }
        store_r8_one(AoRange {
            lo: lo as f32,
            hi: hi as f32,
            value: v as f32,
        })
    })
}

/// The direction of one blur pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlurAxis {
    Horizontal,
    Vertical,
}

/// The blur radii AMD's enum offers.
pub const BLUR_RADII: [u32; 4] = [2, 4, 8, 16];

/// What the blur reads besides the AO: the full-resolution hardware depth, the camera, the
/// radius (2, 4, 8 or 16) and the depth threshold (view units).
#[derive(Clone, Copy, Debug)]
pub struct BlurInput<'a> {
    pub width: u32,
    pub height: u32,
    pub depth: &'a [f32],
    pub camera: RefCamera,
    pub radius: u32,
    pub threshold: f32,
}

/// One pass of AMD's separable bilateral blur (§3.4, the approximate filter), then the R8 store.
///
/// Radius K, σ = K/2, G(x) = exp(−x²/2σ²)/√(2πσ²). The centre weighs G(0) with no depth test.
/// For i stepping by 2 over [0, K) and [K+1, 2K+1), the pair (c − K + i, c − K + i + 1), both
/// clamped to the image along the axis, contributes its mean AO with weight G(i − K + 0.5) where
/// the view z of the mean *hardware* depth of the pair (f32, each sanitised) is within
/// `threshold` of the centre's (strict `<`). The result is Σ w·ao / Σ w (the centre's weight
/// keeps Σ w above AMD's 1e-5 fallback, which is kept anyway).
pub fn blur_pass(ao: &[AoRange], b: &BlurInput, axis: BlurAxis) -> Vec<AoRange> {
    assert!(BLUR_RADII.contains(&b.radius), "blur radius {}", b.radius);
    let (w, h) = (b.width as usize, b.height as usize);
    assert_eq!(ao.len(), w * h, "AO size");
    assert_eq!(b.depth.len(), w * h, "depth size");
    let filter = LineFilter::new(b.radius, b.threshold);
    let camera = &b.camera;
    match axis {
        BlurAxis::Horizontal => {
            let mut out = vec![AoRange::ONE; w * h];
            par_rows(&mut out, w, |y, row| {
                let r = y * w..(y + 1) * w;
                filter.run(&ao[r.clone()], &b.depth[r], camera, row);
            });
            out
        }
        BlurAxis::Vertical => {
            // Along the columns of the transposed images.
            let at = transpose(ao, w, h);
            let dt = transpose(b.depth, w, h);
            let mut out_t = vec![AoRange::ONE; w * h];
            par_rows(&mut out_t, h, |x, col| {
                let r = x * h..(x + 1) * h;
                filter.run(&at[r.clone()], &dt[r], camera, col);
            });
            transpose(&out_t, h, w)
        }
    }
}

/// Both passes of the blur: horizontal, R8 store, vertical, R8 store.
pub fn blur(ao: &[AoRange], b: &BlurInput) -> Vec<AoRange> {
    blur_pass(
        &blur_pass(ao, b, BlurAxis::Horizontal),
        b,
        BlurAxis::Vertical,
    )
}

fn transpose<T: Copy>(a: &[T], w: usize, h: usize) -> Vec<T> {
    let mut out = Vec::with_capacity(a.len());
    for x in 0..w {
        out.extend((0..h).map(|y| a[y * w + x]));
    }
    out
}

/// The blur along one line of pixels.
struct LineFilter {
    k: i64,
    threshold: f64,
    centre_weight: f64,
    /// (i − K, weight) for every pair tap: the pair starts at c + (i − K).
    taps: Vec<(i64, f64)>,
}

impl LineFilter {
    fn new(radius: u32, threshold: f32) -> Self {
        let k = radius as i64;
        let sigma = radius as f64 / 2.0;
        let g = |x: f64| {
            (-(x * x) / (2.0 * sigma * sigma)).exp()
                / (2.0 * std::f64::consts::PI * sigma * sigma).sqrt()
        };
        let taps = (0..k)
            .step_by(2)
            .chain((k + 1..2 * k + 1).step_by(2))
            .map(|i| (i - k, g(i as f64 - k as f64 + 0.5)))
            .collect();
        LineFilter {
            k,
            threshold: threshold as f64,
            centre_weight: g(0.0),
            taps,
        }
    }

    fn run(&self, ao: &[AoRange], depth: &[f32], camera: &RefCamera, out: &mut [AoRange]) {
        let n = ao.len() as i64;
        let k = self.k;
        // Pair quantities for every pair start j in [−K, n + K): AO mean, view z of the mean depth.
        let clamp = |j: i64| j.clamp(0, n - 1) as usize;
        let pairs: Vec<([f64; 3], f64)> = (-k..n + k)
            .map(|j| {
                let (a, b) = (ao[clamp(j)], ao[clamp(j + 1)]);
                let m = [
                    (a.lo as f64 + b.lo as f64) * 0.5,
                    (a.hi as f64 + b.hi as f64) * 0.5,
                    (a.value as f64 + b.value as f64) * 0.5,
                ];
                let d = (sanitize_depth(depth[clamp(j)]) + sanitize_depth(depth[clamp(j + 1)]))
                    / 2.0f32;
                (m, camera.view_z(d))
            })
            .collect();
        let mut amb: Vec<(f64, f64, f64)> = Vec::with_capacity(self.taps.len());
        for (c, slot) in out.iter_mut().enumerate() {
            let zc = camera.view_z(depth[c]);
            let eps = DEPTH_TIE * zc.abs();
            let a = ao[c];
            let w0 = self.centre_weight;
            // Sums over the centre and the taps whose test is certain; the ambiguous ones apart.
            let (mut lo, mut hi, mut v, mut ws) =
                (w0 * a.lo as f64, w0 * a.hi as f64, w0 * a.value as f64, w0);
            let (mut v_amb, mut ws_amb) = (0.0, 0.0);
            amb.clear();
            for &(off, wt) in &self.taps {
                let (m, zp) = pairs[(c as i64 + off + k) as usize];
                let dz = (zp - zc).abs();
                let pass = dz < self.threshold;
                if (dz - self.threshold).abs() <= eps {
                    amb.push((wt, m[0], m[1]));
                    if pass {
                        v_amb += wt * m[2];
                        ws_amb += wt;
                    }
                } else if pass {
                    lo += wt * m[0];
                    hi += wt * m[1];
                    v += wt * m[2];
                    ws += wt;
                }
            }
            let fallback = |s: f64, wsum: f64, centre: f32| {
                if wsum > 1e-5 {
                    s / wsum
                } else {
                    centre as f64
                }
            };
            let value = fallback(v + v_amb, ws + ws_amb, a.value);
            let (rlo, rhi) = if amb.is_empty() {
                (fallback(lo, ws, a.lo), fallback(hi, ws, a.hi))
            } else {
                extreme_means(lo, hi, ws, &mut amb, a)
            };
            *slot = store_r8_one(AoRange {
                lo: rlo as f32,
                hi: rhi as f32,
                value: value as f32,
            });
        }
    }
}

/// The least weighted mean of the `lo` values and the greatest of the `hi` values over every
/// subset of the ambiguous taps `amb` (weight, lo, hi) added to the certain sums. The extreme
/// subset of a weighted mean is a prefix of the taps sorted by value, so the prefixes suffice.
fn extreme_means(
    lo: f64,
    hi: f64,
    ws: f64,
    amb: &mut [(f64, f64, f64)],
    centre: AoRange,
) -> (f64, f64) {
    let mean = |s: f64, wsum: f64, c: f32| if wsum > 1e-5 { s / wsum } else { c as f64 };
    // The best of the means over the prefixes of `amb` in its order, starting from `sum`; `value`
    // picks a tap's lo or hi, `better` min or max.
    type Tap = (f64, f64, f64);
    let sweep = |amb: &[Tap], sum: f64, c: f32, value: fn(&Tap) -> f64, better: fn(f64, f64) -> f64| {
        let (mut s, mut wsum) = (sum, ws);
        let mut best = mean(s, wsum, c);
        for t in amb {
            s += t.0 * value(t);
            wsum += t.0;
            best = better(best, mean(s, wsum, c));
        }
        best
    };
    amb.sort_by(|a, b| a.1.total_cmp(&b.1));
    let best_lo = sweep(amb, lo, centre.lo, |t| t.1, f64::min);
    amb.sort_by(|a, b| b.2.total_cmp(&a.2));
    let best_hi = sweep(amb, hi, centre.hi, |t| t.2, f64::max);
    (best_lo, best_hi)
}

/// One layer of the pipeline (AMD's per-layer desc fields).
#[derive(Clone, Copy, Debug)]
pub struct LayerDesc {
    /// `m_MultiResLayerScale`, in (0, 1].
    pub scale: f32,
    /// De-interleave factor 1, 2, 4 or 8 (`m_LayerProcess`).
    pub factor: u32,
    /// Valley pairs 8, 16, 24 or 32 (`m_SampleCount`); overrides `params.valleys`.
    pub valleys: usize,
    /// `m_TapType`: RANDOM_CB and RANDOM_SRV are both [`TapKind::Random`].
    pub taps: TapKind,
    /// Depth plus normals (the desc's `m_NormalOption` applies to all layers; kept per layer
    /// here).
    pub normals: bool,
    pub params: LayerParams,
    /// `m_BilateralBlurRadius`: 2, 4, 8, 16, or None.
    pub blur_radius: Option<u32>,
    /// `m_DepthUpsampleThreshold`: the blur's (and the bilateral upsample's) depth cutoff, in
    /// view units.
    pub upsample_threshold: f32,
}

/// How a scaled layer comes back to full resolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Upsample {
    /// AMD's point sampling.
    Point,
    /// Ours: depth-guided bilinear ([`upsample_bilateral`]).
    Bilateral,
}

/// Everything the pipeline reads.
#[derive(Clone, Debug)]
pub struct PipelineInput<'a> {
    pub width: u32,
    pub height: u32,
    /// Hardware depth, row-major, row 0 at the top.
    pub depth: &'a [f32],
    /// The normal image; needed when any layer has `normals`.
    pub normals: Option<&'a [[f32; 4]]>,
    pub camera: RefCamera,
    pub decode: NormalDecode,
    /// Three entries, None = off.
    pub layers: Vec<Option<LayerDesc>>,
    pub upsample: Upsample,
    pub precision: Precision,
}

/// One active layer's intermediate images.
#[derive(Clone, Debug)]
pub struct LayerStages {
    pub geom: LayerGeom,
    /// The pre-process output ([`preprocess`]); None for the fused layers (scale 1, F 1).
    pub preprocessed: Option<Vec<[f32; 4]>>,
    /// The AO pass, scaled size, after the R8 store.
    pub ao_scaled: Vec<AoRange>,
    /// Full size: after the upsample (`== ao_scaled` at scale 1) and the separate blur if any.
    pub ao_full: Vec<AoRange>,
}

/// The pipeline's intermediate and final images.
#[derive(Clone, Debug)]
pub struct PipelineOutput {
    /// Per desc layer, None where off.
    pub layers: Vec<Option<LayerStages>>,
    /// The combine, when it ran (more than one active layer, or a blur).
    pub combined: Option<Vec<AoRange>>,
    /// The blur of the combined image (after H and V), when the layers share a radius.
    pub blurred: Option<Vec<AoRange>>,
    /// What the output pass writes (the host path's R32_SFLOAT target).
    pub output: Vec<AoRange>,
}

/// The end-to-end reference.
///
/// Blur rule (AMD's §3.3 with bugs 4 and 12 fixed): if two active layers have different radii
/// (None counts as a radius), each active layer with a radius is blurred on its own with its own
/// threshold, then combined. Otherwise the layers are combined and, if their common radius is
/// not None, the combined image is blurred once with that radius and the threshold of the first
/// active layer. The output pass applies the pow only when no combine ran (one layer, no blur).
/// With every layer off the output is 1 everywhere (AMD counts inactive layers as 1).
pub fn pipeline(input: &PipelineInput) -> PipelineOutput {
    let (w, h) = (input.width, input.height);
    let n = w as usize * h as usize;
    assert!(n > 0, "empty image");
    assert_eq!(input.depth.len(), n, "depth size");

    let mut layers: Vec<Option<LayerStages>> = input
        .layers
        .iter()
        .map(|desc| desc.as_ref().map(|d| run_layer(input, d)))
        .collect();
    let active: Vec<(usize, LayerDesc)> = input
        .layers
        .iter()
        .enumerate()
        .filter_map(|(i, d)| d.map(|d| (i, d)))
        .collect();
    if active.is_empty() {
        return PipelineOutput {
            layers,
            combined: None,
            blurred: None,
            output: vec![AoRange::ONE; n],
        };
    }

    let separate = active
        .windows(2)
        .any(|p| p[0].1.blur_radius != p[1].1.blur_radius);
    if separate {
        for &(i, d) in &active {
            if let Some(r) = d.blur_radius {
                let st = layers[i].as_mut().expect("active layer");
                st.ao_full = blur(&st.ao_full, &blur_input(input, r, d.upsample_threshold));
            }
        }
    }
    let shared_radius = if separate {
        None
    } else {
        active[0].1.blur_radius
    };
    let any_blur = active.iter().any(|(_, d)| d.blur_radius.is_some());

    let combined = if active.len() > 1 || any_blur {
        let ins: Vec<(&[AoRange], f32)> = active
            .iter()
            .map(|&(i, d)| {
                let st = layers[i].as_ref().expect("active layer");
                (&st.ao_full[..], d.params.pow_intensity)
            })
            .collect();
        Some(combine(&ins))
    } else {
        None
    };
    let blurred = shared_radius.map(|r| {
        let c = combined.as_ref().expect("a blur implies a combine");
        blur(c, &blur_input(input, r, active[0].1.upsample_threshold))
    });
    let output = match (&blurred, &combined) {
        (Some(b), _) => output_pass(b, 1.0),
        (None, Some(c)) => output_pass(c, 1.0),
        (None, None) => {
            let (i, d) = active[0];
            let st = layers[i].as_ref().expect("active layer");
            output_pass(&st.ao_full, d.params.pow_intensity)
        }
    };
    PipelineOutput {
        layers,
        combined,
        blurred,
        output,
    }
}

fn blur_input<'a>(input: &PipelineInput<'a>, radius: u32, threshold: f32) -> BlurInput<'a> {
    BlurInput {
        width: input.width,
        height: input.height,
        depth: input.depth,
        camera: input.camera,
        radius,
        threshold,
    }
}

/// The layer's own passes: AO (fused or pre-processed), R8 store, upsample.
fn run_layer(input: &PipelineInput, d: &LayerDesc) -> LayerStages {
    let geom = LayerGeom::new(input.width, input.height, d.scale, d.factor);
    let normals = if d.normals {
        Some(
            input
                .normals
                .expect("a layer with normals needs the normal image"),
        )
    } else {
        None
    };
    let rin = RefInput {
        width: input.width,
        height: input.height,
        depth: input.depth,
        normals,
        camera: input.camera,
        decode: input.decode,
        normal_space: crate::hdao::NormalSpace::LeftHanded,
        params: LayerParams {
            valleys: d.valleys,
            ..d.params
        },
        precision: input.precision,
        taps: d.taps,
    };
    let (preprocessed, mut ao_scaled) = if geom.is_fused() {
        (None, hdao_layer(&rin))
    } else if d.scale == 1.0 {
        // De-interleaved at scale 1: no pre-process pass (nothing stored to compare). FP32 works
        // in units of the near plane here, and with normals its slices hold final positions.
        let rin = if rin.precision == Precision::GpuFp32 { in_near_units(&rin) } else { rin };
        let slices = slices_direct(&rin, &geom);
        let read = if rin.precision == Precision::GpuFp32 && d.normals { RefInput { precision: Precision::Gpu, ..rin } } else { rin };
        (None, hdao_preprocessed(&read, &geom, &slices))
    } else {
        // FP32: the pre-process and the AO over its slices work in units of the near plane too.
        let rin = if rin.precision == Precision::GpuFp32 { in_near_units(&rin) } else { rin };
        let pre = preprocess(&rin, &geom);
        let ao = hdao_preprocessed(&rin, &geom, &pre);
        (Some(pre), ao)
    };
    store_r8_in_place(&mut ao_scaled);
    let ao_full = if d.scale < 1.0 {
        match input.upsample {
            // Copies of R8 values: the R8 store would leave them as they are.
            Upsample::Point => upsample_point(&ao_scaled, &geom),
            Upsample::Bilateral => {
                let mut up = upsample_bilateral(
                    &ao_scaled,
                    &geom,
                    input.depth,
                    &input.camera,
                    d.upsample_threshold,
                );
                store_r8_in_place(&mut up);
                up
            }
        }
    } else {
        ao_scaled.clone()
    };
    LayerStages {
        geom,
        preprocessed,
        ao_scaled,
        ao_full,
    }
}

/// A layer desc with the library's defaults ([`default_params`](super::default_params)) and
/// no blur; the upsample threshold is AMD's default 0.05.
pub fn default_layer(
    scale: f32,
    factor: u32,
    valleys: usize,
    taps: TapKind,
    normals: bool,
) -> LayerDesc {
    LayerDesc {
        scale,
        factor,
        valleys,
        taps,
        normals,
        params: super::default_params(valleys),
        blur_radius: None,
        upsample_threshold: 0.05,
    }
}

/// AMD's multi-resolution set-up "v1.0": three layers at scales 1, 0.25 and 0.12, none
/// de-interleaved.
pub fn amd_v1_layers(valleys: usize, taps: TapKind, normals: bool) -> Vec<Option<LayerDesc>> {
    [1.0, 0.25, 0.12]
        .iter()
        .map(|&s| Some(default_layer(s, 1, valleys, taps, normals)))
        .collect()
}

/// AMD's set-up "v2.0": layer 0 at full resolution, layer 1 at full resolution de-interleaved
/// 8×8, layer 2 off.
pub fn amd_v2_layers(valleys: usize, taps: TapKind, normals: bool) -> Vec<Option<LayerDesc>> {
    vec![
        Some(default_layer(1.0, 1, valleys, taps, normals)),
        Some(default_layer(1.0, 8, valleys, taps, normals)),
        None,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdao::{taps, FovMode};
    use crate::testkit::reference::fade_interval_length;
    use crate::patterns::random_patterns;
    use crate::testkit::default_params;
    use crate::testkit::scenes::{render, Scene, SceneKind};

    fn layer_input<'a>(
        s: &'a Scene,
        normals: bool,
        valleys: usize,
        taps: TapKind,
        precision: Precision,
    ) -> RefInput<'a> {
        RefInput {
            width: s.width,
            height: s.height,
            depth: &s.depth,
            normals: if normals { Some(&s.normals) } else { None },
            camera: RefCamera::new(&s.camera, FovMode::Amd),
            decode: NormalDecode::Signed,
            normal_space: crate::hdao::NormalSpace::LeftHanded,
            params: default_params(valleys),
            precision,
            taps,
        }
    }

    fn pipe_input<'a>(
        s: &'a Scene,
        layers: Vec<Option<LayerDesc>>,
        upsample: Upsample,
    ) -> PipelineInput<'a> {
        PipelineInput {
            width: s.width,
            height: s.height,
            depth: &s.depth,
            normals: Some(&s.normals),
            camera: RefCamera::new(&s.camera, FovMode::Amd),
            decode: NormalDecode::Signed,
            layers,
            upsample,
            precision: Precision::Gpu,
        }
    }

    fn r(v: f32) -> AoRange {
        AoRange {
            lo: v,
            hi: v,
            value: v,
        }
    }

    fn code(v: f32) -> f32 {
        (v as f64 * 255.0).round() as f32 / 255.0
    }

    #[test]
    fn geometry() {
        let g = LayerGeom::new(333, 197, 0.25, 8);
        assert_eq!((g.scaled_width, g.scaled_height), (83, 49));
        assert_eq!((g.slice_width, g.slice_height), (11, 7));
        assert_eq!((g.slice_count(), g.slice_len()), (64, 77));
        assert!(!g.is_fused() && LayerGeom::new(5, 5, 1.0, 1).is_fused());
        assert_eq!(LayerGeom::new(3, 1, 0.12, 1).scaled_width, 1); // max(1, 0)
                                                                   // 1920 · 0.12 in f32 is 230.4.
        assert_eq!(LayerGeom::new(1920, 1080, 0.12, 1).scaled_width, 230);
        // W = 7 → w = 3: src(p) = min(floor((2p + 1) · 7 / 6), 6); p = 3 is padding.
        let g = LayerGeom::new(7, 7, 0.5, 2);
        assert_eq!(g.scaled_width, 3);
        let src: Vec<u32> = (0..4).map(|p| g.src([p, p])[0]).collect();
        assert_eq!(src, [1, 3, 5, 6]);
        let up: Vec<u32> = (0..7).map(|p| g.upsample_src([p, 0])[0]).collect();
        assert_eq!(up, [0, 0, 1, 1, 1, 2, 2]);
        // Scale 1: both maps are the identity.
        let g = LayerGeom::new(41, 3, 1.0, 4);
        for p in 0..41 {
            assert_eq!(g.src([p, 0])[0], p);
            assert_eq!(g.upsample_src([p, 0])[0], p);
        }
        assert_eq!(g.src([43, 3]), [40, 2]);
        // Slices: p = t · F + (sx, sy).
        let (s, t) = g.slice_of([13, 2]);
        assert_eq!((s, t), (1 + 4 * 2, [3, 0]));
        assert_eq!(g.scaled_of(s, t), [13, 2]);
    }

    #[test]
    fn reinterleave_is_exact() {
        let s = render(SceneKind::Room, 333, 197);
        for normals in [false, true] {
            let input = layer_input(&s, normals, 16, TapKind::Fixed, Precision::Gpu);
            let cam = input.camera;
            for scale in [1.0, 0.5, 0.25] {
                for f in [1, 2, 4, 8] {
                    let g = LayerGeom::new(333, 197, scale, f);
                    let pre = preprocess(&input, &g);
                    let img = reinterleave(&pre, &g);
                    assert_eq!(img.len(), g.scaled_len());
                    for (i, &z) in img.iter().enumerate() {
                        let p = [
                            (i % g.scaled_width as usize) as u32,
                            (i / g.scaled_width as usize) as u32,
                        ];
                        let q = g.src(p);
                        let d = sanitize_depth(s.depth[q[1] as usize * 333 + q[0] as usize]);
                        let want = round_to_f16(cam.q_times_near / (cam.q - d));
                        assert_eq!(
                            z.to_bits(),
                            want.to_bits(),
                            "scale {scale} F {f} normals {normals} p {p:?}"
                        );
                    }
                    // The padding texels hold their clamped source.
                    let last =
                        g.pre_index(g.slice_count() - 1, [g.slice_width - 1, g.slice_height - 1]);
                    let q = g.src(
                        g.scaled_of(g.slice_count() - 1, [g.slice_width - 1, g.slice_height - 1]),
                    );
                    let d = sanitize_depth(s.depth[q[1] as usize * 333 + q[0] as usize]);
                    assert_eq!(pre[last][0], round_to_f16(cam.q_times_near / (cam.q - d)));
                }
            }
        }
    }

    /// AOFX 2.0 pre-processes every layer, scale 1 included, into fp16 slices; the fused and
    /// direct passes round z in their tile fill instead. Both must give the same bits: the
    /// AOFX2_FP16 model of each scale-1 path against AMD's precision over pre-processed slices
    /// (F = 1 for the fused path), and differ from AMD_FP16 (so the mode does something).
    #[test]
    fn aofx2_fp16_z_is_the_pre_processed_path_at_scale_1() {
        let bits = |v: &[AoRange]| v.iter().map(|r| (r.lo.to_bits(), r.hi.to_bits(), r.value.to_bits())).collect::<Vec<_>>();
        let s = render(SceneKind::Stairs, 160, 96);
        for normals in [false, true] {
            for taps in [TapKind::Fixed, TapKind::Random] {
                let amd = layer_input(&s, normals, 16, taps, Precision::Gpu);
                let aofx2 = layer_input(&s, normals, 16, taps, Precision::GpuAofx2);
                for f in [1, 2, 4] {
                    let g = LayerGeom::new(160, 96, 1.0, f);
                    let want = hdao_preprocessed(&amd, &g, &preprocess(&amd, &g));
                    let (got, mode0) = if f == 1 {
                        (hdao_layer(&aofx2), hdao_layer(&amd))
                    } else {
                        (hdao_preprocessed(&aofx2, &g, &slices_direct(&aofx2, &g)), hdao_preprocessed(&amd, &g, &slices_direct(&amd, &g)))
                    };
                    assert!(bits(&got) == bits(&want), "normals {normals} {taps:?} F {f}: AOFX2_FP16 is not the pre-processed path");
                    let differ = got.iter().zip(&mode0).filter(|(a, b)| a.value != b.value).count();
                    assert!(differ > 0, "normals {normals} {taps:?} F {f}: AOFX2_FP16 changes nothing");
                }
            }
        }
    }

    #[test]
    fn preprocess_with_normals_by_hand() {
        let s = render(SceneKind::Stairs, 96, 64);
        let input = layer_input(&s, true, 16, TapKind::Fixed, Precision::Gpu);
        let g = LayerGeom::new(96, 64, 0.5, 4);
        let pre = preprocess(&input, &g);
        let cam = input.camera;
        let ns = input.params.normal_scale;
        for (slice, t) in [(0usize, [0u32, 0u32]), (5, [3, 2]), (15, [11, 7])] {
            let p = g.scaled_of(slice, t);
            let q = g.src(p);
            let i = q[1] as usize * 96 + q[0] as usize;
            let z = cam.q_times_near / (cam.q - sanitize_depth(s.depth[i]));
            let ndc_x = (p[0] as f32 + 0.5) * (2.0f64 / 48.0) as f32 - 1.0;
            let ndc_y = (p[1] as f32 + 0.5) * (2.0f64 / 32.0) as f32 - 1.0;
            let n = s.normals[i];
            let x = (ndc_x * z) * cam.tan_half_fov_h + n[0] * ns;
            let y = (ndc_y * z) * (-cam.tan_half_fov_v) + n[1] * ns;
            let want = [
                round_to_f16(z),
                round_to_f16(x),
                round_to_f16(y),
                round_to_f16(z + n[2] * ns),
            ];
            assert_eq!(pre[g.pre_index(slice, t)], want, "slice {slice} t {t:?}");
        }
    }

    /// The pre-processed AO of pixel p straight from the spec, in f64 (the nominal value).
    fn brute_ao(input: &RefInput, g: &LayerGeom, pre: &[[f32; 4]], p: [u32; 2]) -> f32 {
        let q = g.src(p);
        if is_sky(input.depth[q[1] as usize * g.width as usize + q[0] as usize]) {
            return 1.0;
        }
        let f = g.factor as i64;
        let (s, t) = g.slice_of(p);
        let (sx, sy) = (s as i64 % f, s as i64 / f);
        let cam = input.camera;
        let fetch = |c: [i64; 2]| -> [f64; 3] {
            let tc = [
                c[0].clamp(0, g.slice_width as i64 - 1) as u32,
                c[1].clamp(0, g.slice_height as i64 - 1) as u32,
            ];
            let v = pre[g.pre_index(s, tc)];
            if input.normals.is_some() {
                return [v[1] as f64, v[2] as f64, v[3] as f64];
            }
            let ndc_x =
                ((c[0] * f + sx) as f32 + 0.5) * (2.0f64 / g.scaled_width as f64) as f32 - 1.0;
            let ndc_y =
                ((c[1] * f + sy) as f32 + 0.5) * (2.0f64 / g.scaled_height as f64) as f32 - 1.0;
            [
                round_to_f16((ndc_x * v[0]) * cam.tan_half_fov_h) as f64,
                round_to_f16((ndc_y * v[0]) * (-cam.tan_half_fov_v)) as f64,
                v[0] as f64,
            ]
        };
        let prm = &input.params;
        let c = [t[0] as i64, t[1] as i64];
        let pc = fetch(c);
        if pc[2] > prm.view_distance_discard as f64 {
            return 1.0;
        }
        let len = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let unit = |v: [f64; 3]| {
            let l = len(v);
            [v[0] / l, v[1] / l, v[2] / l]
        };
        let weight = |d: f64| {
            if d > prm.accept_radius as f64 {
                ((prm.reject_radius as f64 - d) * prm.recip_fade_out_dist as f64).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let offsets: Vec<[i32; 2]> = match input.taps {
            TapKind::Fixed => taps(prm.valleys).to_vec(),
            TapKind::Random => {
                random_patterns()[rotation(p, g.factor, s as u32)][..prm.valleys].to_vec()
            }
        };
        let d0 = len(pc);
        let mut occ = 0.0;
        for o in &offsets {
            let a = fetch([c[0] + o[0] as i64, c[1] + o[1] as i64]);
            let b = fetch([c[0] - o[0] as i64, c[1] - o[1] as i64]);
            let w = weight(d0 - len(a)) * weight(d0 - len(b));
            if w > 0.0 {
                let u = unit([pc[0] - a[0], pc[1] - a[1], pc[2] - a[2]]);
                let v = unit([pc[0] - b[0], pc[1] - b[1], pc[2] - b[2]]);
                let ang = ((u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) + 0.9).clamp(0.0, 1.0) * 1.2;
                occ += w * ang * ang * ang;
            }
        }
        let ao = 1.0 - (occ / offsets.len() as f64 * prm.linear_intensity as f64).clamp(0.0, 1.0);
        let tf = ((pc[2] - prm.view_distance_fade as f64) / fade_interval_length(&prm) as f64)
            .clamp(0.0, 1.0);
        (ao + (1.0 - ao) * tf) as f32
    }

    #[test]
    fn preprocessed_ao_matches_the_spec_pixel_by_pixel() {
        let configs = [
            (1.0, 2, 8),
            (0.5, 1, 16),
            (0.5, 4, 24),
            (1.0, 8, 32),
            (0.25, 2, 32),
        ];
        // Occluded pixels per configuration, so that each one exercises the taps.
        let mut occluded = [0usize; 5];
        for kind in [SceneKind::Room, SceneKind::Stairs] {
            let s = render(kind, 96, 64);
            for normals in [false, true] {
                for taps in [TapKind::Fixed, TapKind::Random] {
                    for (ci, &(scale, f, valleys)) in configs.iter().enumerate() {
                        let mut input = layer_input(&s, normals, valleys, taps, Precision::Gpu);
                        input.params.valleys = valleys;
                        let g = LayerGeom::new(96, 64, scale, f);
                        let pre = preprocess(&input, &g);
                        let ao = hdao_preprocessed(&input, &g, &pre);
                        for (i, a) in ao.iter().enumerate() {
                            let p = [
                                (i % g.scaled_width as usize) as u32,
                                (i / g.scaled_width as usize) as u32,
                            ];
                            let b = brute_ao(&input, &g, &pre, p);
                            assert!(
                                (a.value - b).abs() < 1e-6 && a.lo <= a.value && a.value <= a.hi,
                                "{kind:?} normals {normals} {taps:?} scale {scale} F {f}: p {p:?} {a:?} vs {b}"
                            );
                            occluded[ci] += (a.value < 0.99) as usize;
                        }
                    }
                }
            }
        }
        assert!(
            occluded.iter().all(|&n| n > 0),
            "occluded pixels per configuration: {occluded:?}"
        );
    }

    /// The pre-process at scale 1, F 1 without the fp16 rounding of z (x and y still fp16): what
    /// the fused kernel caches.
    fn pre_like_fused(input: &RefInput) -> Vec<[f32; 4]> {
        let cam = input.camera;
        let (w, h) = (input.width as usize, input.height as usize);
        let (rx, ry) = ((2.0f64 / w as f64) as f32, (2.0f64 / h as f64) as f32);
        (0..w * h)
            .map(|i| {
                let z = cam.q_times_near / (cam.q - sanitize_depth(input.depth[i]));
                match input.normals {
                    None => [z, 0.0, 0.0, 0.0],
                    Some(nrm) => {
                        let ndc_x = ((i % w) as f32 + 0.5) * rx - 1.0;
                        let ndc_y = ((i / w) as f32 + 0.5) * ry - 1.0;
                        let nd = decode_f32(input.decode, nrm[i]);
                        let ns = input.params.normal_scale;
                        let x = (ndc_x * z) * cam.tan_half_fov_h + nd[0] * ns;
                        let y = (ndc_y * z) * (-cam.tan_half_fov_v) + nd[1] * ns;
                        [z, round_to_f16(x), round_to_f16(y), z + nd[2] * ns]
                    }
                }
            })
            .collect()
    }

    #[test]
    fn f1_scale1_preprocessed_path_against_the_fused_kernel() {
        for kind in SceneKind::all() {
            let s = render(kind, 333, 197);
            let g = LayerGeom::new(333, 197, 1.0, 1);
            for normals in [false, true] {
                for taps in [TapKind::Fixed, TapKind::Random] {
                    let input = layer_input(&s, normals, 16, taps, Precision::Gpu);
                    let fused = hdao_layer(&input);
                    // Without the fp16 z the two paths are the same computation, bit for bit.
                    let same = hdao_preprocessed(&input, &g, &pre_like_fused(&input));
                    for (a, b) in fused.iter().zip(&same) {
                        assert_eq!(
                            (a.lo, a.hi, a.value),
                            (b.lo, b.hi, b.value),
                            "{kind:?} normals {normals} {taps:?}"
                        );
                    }
                    // With it, the fp16 z is the only difference.
                    let pre = hdao_preprocessed(&input, &g, &preprocess(&input, &g));
                    let diffs: Vec<f64> = fused
                        .iter()
                        .zip(&pre)
                        .map(|(a, b)| (a.value as f64 - b.value as f64).abs())
                        .collect();
                    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
                    let max = diffs.iter().cloned().fold(0.0, f64::max);
                    let over = diffs.iter().filter(|&&d| d > 1.0 / 255.0).count();
                    println!(
                        "{:>9} normals {normals:5} {taps:?}: fp16-z vs fused mean {:.3}/255 max {:.1}/255, {over} of {} pixels over 1/255",
                        kind.name(),
                        mean * 255.0,
                        max * 255.0,
                        diffs.len()
                    );
                    assert!(
                        mean < 2.0 / 255.0,
                        "{kind:?} normals {normals} {taps:?}: mean {mean}"
                    );
                    // F64: no fp16 anywhere, the paths agree up to the f32 storage of z.
                    let input64 = layer_input(&s, normals, 16, taps, Precision::F64);
                    let fused64 = hdao_layer(&input64);
                    let pre64 = hdao_preprocessed(&input64, &g, &preprocess(&input64, &g));
                    for (a, b) in fused64.iter().zip(&pre64) {
                        let overlap = a.lo <= b.hi + 1e-5 && b.lo <= a.hi + 1e-5;
                        assert!(
                            overlap
                                && ((a.value - b.value).abs() < 1e-4
                                    || a.is_ambiguous()
                                    || b.is_ambiguous()),
                            "{kind:?} normals {normals} {taps:?} F64: {a:?} vs {b:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn random_taps_change_the_fused_result() {
        let s = render(SceneKind::Room, 256, 144);
        let fixed = hdao_layer(&layer_input(&s, false, 16, TapKind::Fixed, Precision::Gpu));
        let random = hdao_layer(&layer_input(&s, false, 16, TapKind::Random, Precision::Gpu));
        let differ = fixed
            .iter()
            .zip(&random)
            .filter(|(a, b)| a.value != b.value)
            .count();
        assert!(differ > 1000, "{differ} pixels differ");
        // Pixels on row 0 and column 0 use rotation 0: same as the brute force of rotation 0.
        let input = layer_input(&s, false, 16, TapKind::Random, Precision::Gpu);
        let same = hdao_preprocessed(
            &input,
            &LayerGeom::new(256, 144, 1.0, 1),
            &pre_like_fused(&input),
        );
        for (a, b) in random.iter().zip(&same) {
            assert_eq!(a.value, b.value);
        }
    }

    #[test]
    fn point_upsample_of_a_known_image() {
        let g = LayerGeom::new(7, 5, 0.5, 1); // scaled 3 × 2
        assert_eq!((g.scaled_width, g.scaled_height), (3, 2));
        let img: Vec<AoRange> = (0..6).map(|i| r(i as f32 / 10.0)).collect();
        let up = upsample_point(&img, &g);
        // Columns [0,0,1,1,1,2,2]; rows floor((2y+1)·2/10) = [0,0,1,1,1].
        let cols = [0, 0, 1, 1, 1, 2, 2];
        let rows = [0, 0, 1, 1, 1];
        for y in 0..5 {
            for x in 0..7 {
                assert_eq!(
                    up[y * 7 + x].value,
                    (rows[y] * 3 + cols[x]) as f32 / 10.0,
                    "({x}, {y})"
                );
            }
        }
    }

    /// A scene of two flat halves: left (or top) at view z 2, the rest at z 4.
    fn two_halves(w: u32, h: u32, vertical_split: bool) -> Scene {
        let mut s = render(SceneKind::FlatWall, w, h);
        for y in 0..h as usize {
            for x in 0..w as usize {
                let near = if vertical_split {
                    x < w as usize / 2
                } else {
                    y < h as usize / 2
                };
                let z = if near { 2.0 } else { 4.0 };
                s.depth[y * w as usize + x] = crate::hdao::hardware_depth(&s.camera, z) as f32;
            }
        }
        s
    }

    #[test]
    fn bilateral_upsample_keeps_to_its_side() {
        let (w, h) = (64, 40);
        let s = two_halves(w, h, true);
        let cam = RefCamera::new(&s.camera, FovMode::Amd);
        let g = LayerGeom::new(w, h, 0.25, 1);
        let lo = code(0.2);
        let hi = code(0.8);
        let scaled: Vec<AoRange> = (0..g.scaled_len())
            .map(|i| {
                let q = g.src([(i % g.scaled_width as usize) as u32, 0]);
                r(if q[0] < w / 2 { lo } else { hi })
            })
            .collect();
        let up = upsample_bilateral(&scaled, &g, &s.depth, &cam, 0.05);
        for (i, a) in up.iter().enumerate() {
            let want = if (i % w as usize) < w as usize / 2 {
                lo
            } else {
                hi
            };
            assert!(
                (a.value - want).abs() < 1e-6 && !a.is_ambiguous(),
                "pixel {i}: {a:?}"
            );
        }
        // A huge threshold: plain bilinear, which mixes across the step.
        let mixed = upsample_bilateral(&scaled, &g, &s.depth, &cam, 100.0);
        let x = w as usize / 2;
        assert!(
            mixed[x].value > lo + 0.05 && mixed[x].value < hi - 0.05,
            "{:?}",
            mixed[x]
        );
        // A constant image stays constant.
        let c = vec![r(code(0.6)); g.scaled_len()];
        for a in upsample_bilateral(&c, &g, &s.depth, &cam, 0.05) {
            assert!((a.value - code(0.6)).abs() < 1e-6);
        }
    }

    #[test]
    fn bilateral_upsample_tie_takes_both_outcomes() {
        let (w, h) = (8, 2);
        let mut s = two_halves(w, h, true);
        let cam = RefCamera::new(&s.camera, FovMode::Amd);
        let g = LayerGeom::new(w, h, 0.5, 1);
        // Make the right half's z exactly threshold away from the left's: a tie.
        let zl = cam.view_z(s.depth[0]);
        let thr = 0.5f32;
        let dr = crate::hdao::hardware_depth(&s.camera, zl + thr as f64) as f32;
        for y in 0..h as usize {
            for x in w as usize / 2..w as usize {
                s.depth[y * w as usize + x] = dr;
            }
        }
        let scaled: Vec<AoRange> = (0..g.scaled_len())
            .map(|i| r(if i % 4 < 2 { 0.2 } else { 0.8 }))
            .collect();
        let up = upsample_bilateral(&scaled, &g, &s.depth, &cam, thr);
        // Pixel 3 (left, next to the step) mixes its neighbour's 0.8 in or not.
        let a = up[3];
        assert!(
            a.is_ambiguous() && a.lo <= 0.2 + 1e-6 && a.hi > 0.3,
            "{a:?}"
        );
        assert!(a.lo <= a.value && a.value <= a.hi);
    }

    #[test]
    fn combine_is_the_min_of_the_pows() {
        let a = vec![r(code(0.5)), r(code(0.9)), r(1.0)];
        let b = vec![r(code(0.8)), r(code(0.3)), r(1.0)];
        let c = combine(&[(&a, 2.0), (&b, 1.0)]);
        let want = [
            (code(0.5) as f64).powi(2).min(code(0.8) as f64),
            (code(0.9) as f64).powi(2).min(code(0.3) as f64),
            1.0,
        ];
        for (got, want) in c.iter().zip(want) {
            assert_eq!(got.value, code(want as f32));
        }
        // An interval stays ordered through the min.
        let x = vec![AoRange {
            lo: 0.2,
            hi: 0.6,
            value: 0.4,
        }];
        let y = vec![r(0.5)];
        let m = combine(&[(&x, 1.0), (&y, 1.0)])[0];
        assert_eq!((m.lo, m.value, m.hi), (code(0.2), code(0.4), code(0.5)));
    }

    fn blur_in(s: &Scene, radius: u32, threshold: f32) -> BlurInput<'_> {
        BlurInput {
            width: s.width,
            height: s.height,
            depth: &s.depth,
            camera: RefCamera::new(&s.camera, FovMode::Amd),
            radius,
            threshold,
        }
    }

    #[test]
    fn blur_of_a_constant_is_the_constant() {
        let s = render(SceneKind::Room, 96, 64);
        let c = code(0.37);
        let img = vec![r(c); 96 * 64];
        for k in BLUR_RADII {
            for thr in [0.05, 1e6] {
                let b = blur_in(&s, k, thr);
                for axis in [BlurAxis::Horizontal, BlurAxis::Vertical] {
                    assert!(blur_pass(&img, &b, axis)
                        .iter()
                        .all(|a| (a.lo, a.hi, a.value) == (c, c, c)));
                }
                assert!(blur(&img, &b).iter().all(|a| a.value == c));
            }
        }
    }

    #[test]
    fn blur_does_not_cross_a_depth_step() {
        for vertical_split in [true, false] {
            let (w, h) = (70, 45);
            let s = two_halves(w, h, vertical_split);
            let (a, b) = (code(0.2), code(0.8));
            let img: Vec<AoRange> = (0..(w * h) as usize)
                .map(|i| {
                    let near = if vertical_split {
                        (i % w as usize) < w as usize / 2
                    } else {
                        (i / w as usize) < h as usize / 2
                    };
                    r(if near { a } else { b })
                })
                .collect();
            for k in BLUR_RADII {
                let out = blur(&img, &blur_in(&s, k, 0.05));
                for (o, i) in out.iter().zip(&img) {
                    assert_eq!(
                        (o.lo, o.hi, o.value),
                        (i.value, i.value, i.value),
                        "K {k} split {vertical_split}"
                    );
                }
                // Without the depth test the halves mix near the step.
                let mixed = blur(&img, &blur_in(&s, k, 1e6));
                assert!(mixed.iter().zip(&img).any(|(o, i)| o.value != i.value));
            }
        }
    }

    /// One blur pass straight from the spec, per pixel, no precomputation.
    fn brute_blur_pass(ao: &[AoRange], b: &BlurInput, axis: BlurAxis) -> Vec<f32> {
        let (w, h) = (b.width as i64, b.height as i64);
        let k = b.radius as i64;
        let sigma = k as f64 / 2.0;
        let g = |x: f64| {
            (-x * x / (2.0 * sigma * sigma)).exp()
                / (2.0 * std::f64::consts::PI * sigma * sigma).sqrt()
        };
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let at = |j: i64| -> usize {
                    match axis {
                        BlurAxis::Horizontal => (y * w + j.clamp(0, w - 1)) as usize,
                        BlurAxis::Vertical => (j.clamp(0, h - 1) * w + x) as usize,
                    }
                };
                let c = (y * w + x) as usize;
                let pos = if axis == BlurAxis::Horizontal { x } else { y };
                let zc = b.camera.view_z(b.depth[c]);
                let (mut sum, mut ws) = (g(0.0) * ao[c].value as f64, g(0.0));
                for i in (0..k).step_by(2).chain((k + 1..2 * k + 1).step_by(2)) {
                    let (i0, i1) = (at(pos - k + i), at(pos - k + i + 1));
                    let ap = (ao[i0].value as f64 + ao[i1].value as f64) / 2.0;
                    let dp = (sanitize_depth(b.depth[i0]) + sanitize_depth(b.depth[i1])) / 2.0;
                    if (b.camera.view_z(dp) - zc).abs() < b.threshold as f64 {
                        let wt = g(i as f64 - k as f64 + 0.5);
                        sum += wt * ap;
                        ws += wt;
                    }
                }
                out.push(code((sum / ws) as f32));
            }
        }
        out
    }

    #[test]
    fn blur_matches_the_spec_pixel_by_pixel() {
        let s = render(SceneKind::Room, 61, 43);
        let ao: Vec<AoRange> = (0..61 * 43)
            .map(|i| r(((i * 37) % 256) as f32 / 255.0))
            .collect();
        for k in BLUR_RADII {
            for thr in [0.05, 0.5] {
                let b = blur_in(&s, k, thr);
                for axis in [BlurAxis::Horizontal, BlurAxis::Vertical] {
                    let got = blur_pass(&ao, &b, axis);
                    let want = brute_blur_pass(&ao, &b, axis);
                    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                        assert!(g.lo <= g.value && g.value <= g.hi, "{g:?}");
                        // Off by a step only where the f64 sum sits on a rounding midpoint.
                        assert!(
                            (g.value - w).abs() < 1e-6 || (g.lo..=g.hi).contains(w),
                            "K {k} {axis:?} pixel {i}: {g:?} vs {w}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn blur_tie_takes_both_outcomes() {
        let (w, h) = (16, 1);
        let mut s = two_halves(w, h, true);
        let cam = RefCamera::new(&s.camera, FovMode::Amd);
        let thr = 0.5f32;
        // The right half at z = zl + thr (up to the f32 depth): the pairs that lie wholly on the
        // right sit on the threshold of the left's last pixel.
        let zl = cam.view_z(s.depth[0]);
        let dr = crate::hdao::hardware_depth(&s.camera, zl + thr as f64) as f32;
        for x in 8..16 {
            s.depth[x] = dr;
        }
        let ao: Vec<AoRange> = (0..16)
            .map(|x| r(if x < 8 { code(0.2) } else { code(0.8) }))
            .collect();
        let out = blur_pass(&ao, &blur_in(&s, 4, thr), BlurAxis::Horizontal);
        let a = out[7];
        assert!(
            a.is_ambiguous() && a.lo <= code(0.2) && a.hi > code(0.3),
            "{a:?}"
        );
    }

    fn single(s: &Scene, valleys: usize, taps: TapKind, normals: bool) -> Vec<AoRange> {
        let mut layers = vec![
            Some(default_layer(1.0, 1, valleys, taps, normals)),
            None,
            None,
        ];
        layers[0].as_mut().unwrap().params.pow_intensity = 1.0;
        pipeline(&pipe_input(s, layers, Upsample::Point)).output
    }

    #[test]
    fn amd_setups_run() {
        let s = render(SceneKind::Room, 333, 197);
        for normals in [false, true] {
            for taps in [TapKind::Fixed, TapKind::Random] {
                let one = single(&s, 16, taps, normals);
                // The single layer is the existing reference's output.
                let input = layer_input(&s, normals, 16, taps, Precision::Gpu);
                let want = output_pass(&hdao_layer(&input), 1.0);
                assert!(one
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.value == b.value && a.lo == b.lo && a.hi == b.hi));
                for upsample in [Upsample::Point, Upsample::Bilateral] {
                    for (name, layers) in [
                        ("v1.0", amd_v1_layers(16, taps, normals)),
                        ("v2.0", amd_v2_layers(16, taps, normals)),
                    ] {
                        let out = pipeline(&pipe_input(&s, layers, upsample));
                        assert!(out.combined.is_some() && out.blurred.is_none());
                        assert_eq!(out.output.len(), one.len());
                        for a in &out.output {
                            assert!(a.value.is_finite() && a.lo.is_finite() && a.hi.is_finite());
                            assert!(
                                (0.0..=1.0).contains(&a.lo)
                                    && a.hi <= 1.0
                                    && a.lo <= a.value
                                    && a.value <= a.hi,
                                "{a:?}"
                            );
                        }
                        // The min over the layers never exceeds layer 0.
                        assert!(out
                            .output
                            .iter()
                            .zip(&one)
                            .all(|(a, b)| a.value <= b.value + 1e-6));
                        let differ = out
                            .output
                            .iter()
                            .zip(&one)
                            .filter(|(a, b)| a.value != b.value)
                            .count();
                        let mean = |v: &[AoRange]| {
                            v.iter().map(|a| a.value as f64).sum::<f64>() / v.len() as f64
                        };
                        println!(
                            "{name} normals {normals:5} {taps:?} {upsample:?}: mean AO {:.4} (single layer {:.4}), {differ} pixels differ",
                            mean(&out.output),
                            mean(&one)
                        );
                        assert!(
                            differ > one.len() / 50,
                            "{name}: only {differ} pixels differ"
                        );
                        // v1.0's layer 1 (scale 0.25) is pre-processed; v2.0's (8x8 at scale
                        // 1) reads the depth in its slice pass.
                        let st = out.layers[1].as_ref().unwrap();
                        assert_eq!(st.preprocessed.is_some(), name == "v1.0");
                        assert!(out.layers[0].as_ref().unwrap().preprocessed.is_none());
                    }
                }
            }
        }
    }

    /// The AO values alone, to compare two stages' outputs.
    fn values(v: &[AoRange]) -> Vec<f32> {
        v.iter().map(|a| a.value).collect()
    }

    #[test]
    fn blur_decision() {
        let (w, h) = (128, 96);
        let s = render(SceneKind::Room, w, h);
        let cam = RefCamera::new(&s.camera, FovMode::Amd);
        let lay = |scale: f32, f: u32, radius: Option<u32>, thr: f32, pow: f32| {
            let mut d = default_layer(scale, f, 16, TapKind::Fixed, false);
            d.blur_radius = radius;
            d.upsample_threshold = thr;
            d.params.pow_intensity = pow;
            Some(d)
        };
        let b = |thr: f32, radius: u32| BlurInput {
            width: w,
            height: h,
            depth: &s.depth,
            camera: cam,
            radius,
            threshold: thr,
        };

        // One layer, no blur: no combine, the output pass applies the pow.
        let o = pipeline(&pipe_input(
            &s,
            vec![lay(1.0, 1, None, 0.05, 2.0), None, None],
            Upsample::Point,
        ));
        assert!(o.combined.is_none() && o.blurred.is_none());
        let st = o.layers[0].as_ref().unwrap();
        assert_eq!(values(&o.output), values(&output_pass(&st.ao_full, 2.0)));

        // One layer with a blur: combine (pow), then one blur, output without pow.
        let o = pipeline(&pipe_input(
            &s,
            vec![None, lay(0.5, 2, Some(4), 0.3, 2.0), None],
            Upsample::Point,
        ));
        let st = o.layers[1].as_ref().unwrap();
        let c = combine(&[(&st.ao_full, 2.0)]);
        let bl = blur(&c, &b(0.3, 4));
        assert_eq!(values(o.combined.as_ref().unwrap()), values(&c));
        assert_eq!(values(o.blurred.as_ref().unwrap()), values(&bl));
        assert_eq!(values(&o.output), values(&bl));

        // Shared radius, layer 0 off: the first active layer's threshold (AMD's bug 4 fixed).
        let o = pipeline(&pipe_input(
            &s,
            vec![
                None,
                lay(1.0, 4, Some(8), 0.001, 1.0),
                lay(0.5, 1, Some(8), 5.0, 1.0),
            ],
            Upsample::Point,
        ));
        let l1 = &o.layers[1].as_ref().unwrap().ao_full;
        let l2 = &o.layers[2].as_ref().unwrap().ao_full;
        let c = combine(&[(l1, 1.0), (l2, 1.0)]);
        let bl = blur(&c, &b(0.001, 8));
        assert_eq!(values(o.blurred.as_ref().unwrap()), values(&bl));
        let other = blur(&c, &b(5.0, 8));
        assert!(
            bl.iter().zip(&other).any(|(x, y)| x.value != y.value),
            "the thresholds make no difference here"
        );

        // Different radii: each layer with a radius blurred on its own, then the combine.
        let o = pipeline(&pipe_input(
            &s,
            vec![
                lay(1.0, 1, Some(2), 0.1, 1.0),
                lay(0.25, 1, None, 0.05, 3.0),
                None,
            ],
            Upsample::Bilateral,
        ));
        assert!(o.combined.is_some() && o.blurred.is_none());
        let plain = pipeline(&pipe_input(
            &s,
            vec![
                lay(1.0, 1, None, 0.1, 1.0),
                lay(0.25, 1, None, 0.05, 3.0),
                None,
            ],
            Upsample::Bilateral,
        ));
        let l0 = &o.layers[0].as_ref().unwrap().ao_full;
        let l0_plain = &plain.layers[0].as_ref().unwrap().ao_full;
        assert_eq!(values(l0), values(&blur(l0_plain, &b(0.1, 2))));
        let l1 = &o.layers[1].as_ref().unwrap().ao_full;
        let c = combine(&[(l0, 1.0), (l1, 3.0)]);
        assert_eq!(values(&o.output), values(&c));

        // Every layer off: 1.
        let o = pipeline(&pipe_input(&s, vec![None, None, None], Upsample::Point));
        assert!(o.output.iter().all(|a| a.value == 1.0));
    }

    #[test]
    fn upsampled_layer_at_scale_one_is_the_scaled_one() {
        let s = render(SceneKind::Stairs, 96, 64);
        let o = pipeline(&pipe_input(
            &s,
            vec![
                None,
                Some(default_layer(1.0, 2, 16, TapKind::Random, true)),
                None,
            ],
            Upsample::Bilateral,
        ));
        let st = o.layers[1].as_ref().unwrap();
        assert_eq!(st.ao_full.len(), 96 * 64);
        assert!(st
            .ao_full
            .iter()
            .zip(&st.ao_scaled)
            .all(|(a, b)| a.value == b.value));
        // Point and bilateral upsample agree at scale 1 too.
        let g = st.geom;
        let p = upsample_point(&st.ao_scaled, &g);
        let b = upsample_bilateral(
            &st.ao_scaled,
            &g,
            &s.depth,
            &RefCamera::new(&s.camera, FovMode::Amd),
            0.05,
        );
        assert!(p
            .iter()
            .zip(&b)
            .zip(&st.ao_scaled)
            .all(|((x, y), z)| x.value == z.value && (y.value - z.value).abs() < 1e-6));
    }
}
