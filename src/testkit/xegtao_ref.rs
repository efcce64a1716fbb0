//! A CPU f64 reference of the benchmark's XeGTAO-style baseline: Intel XeGTAO's High preset
//! (3 slices of 3 steps per side, one final denoiser pass, fp32 working depths), written from the
//! published algorithm and default constants of XeGTAO as summarised in the project's docs, not
//! from its code. The GPU version of the baseline follows the same text and is compared with this
//! one pixel by pixel.
//!
//! The passes, each public so that the GPU tests can check them one at a time: the depth
//! pre-filter ([`levels`]), the packed depth edges ([`edges`]), the main pass ([`main_pass`],
//! whose 8-bit working term is [`raw`]) and the denoiser ([`denoise`]); [`reference`] chains
//! them. Every discrete decision (the rounding of sample offsets to whole pixels, the choice of
//! depth level, the point-sampled texel, the 8-bit quantisations, the noise index) is made exactly
//! as the GPU is to make it; the rest is evaluated in f64 from the f32 inputs and camera constants.

use crate::hdao::{CameraConstants, FovMode};
use crate::testkit::per_pixel;
use crate::testkit::scenes::Scene;
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI};

/// XeGTAO's RadiusMultiplier: the effect radius is the radius times this.
pub const RADIUS_MULTIPLIER: f64 = 1.457;
/// XeGTAO's FalloffRange: the fraction of the effect radius over which a sample's weight falls to 0.
pub const FALLOFF_RANGE: f64 = 0.615;
/// XeGTAO's SampleDistributionPower: the steps along a slice lie at ((step + noise) / STEPS)^this.
pub const SAMPLE_POWER: f64 = 2.0;
/// XeGTAO's FinalValuePower: the visibility is raised to this power.
pub const FINAL_POWER: f64 = 2.2;
/// XeGTAO's DepthMIPSamplingOffset: the depth level is log2(offset in pixels) minus this.
pub const MIP_OFFSET: f64 = 3.30;
/// Slices per pixel (the High preset).
pub const SLICES: usize = 3;
/// Steps per side of each slice (the High preset).
pub const STEPS: usize = 3;
/// Depth levels of the pre-filter (level 0 is full size).
pub const MIP_LEVELS: usize = 5;
/// Samples closer than this (pixels) to the centre are pushed out to it.
pub const TOO_CLOSE: f64 = 1.3;
/// The final denoiser pass's weight of the centre pixel (XeGTAO's DenoiseBlurBeta).
pub const BLUR_BETA: f64 = 1.2;
/// The 8-bit working term holds the visibility divided by this.
pub const TERM_SCALE: f64 = 1.5;
/// The main pass's visibility is at least this.
pub const MIN_VISIBILITY: f64 = 0.03;
/// The centre pixel's view z is multiplied by this (fp32 depths) before sampling.
pub const CENTRE_BIAS: f64 = 0.99999;
/// Side of the square tile of the Hilbert-curve noise index (level 6).
pub const HILBERT_SIZE: u32 = 64;
/// The pre-filter's effect radius is the main pass's times this.
pub const LEVEL_RADIUS_SCALE: f64 = 0.75;
/// The R2 sequence's step of the slice rotation noise.
pub const NOISE_SLICE_STEP: f64 = 0.7548776662466927;
/// The R2 sequence's step of the step offset noise.
pub const NOISE_SAMPLE_STEP: f64 = 0.5698402909980532;
/// The golden-ratio step that spreads the step offset over the slices and steps.
pub const STEP_NOISE_STEP: f64 = 0.618_033_988_749_894_9;
/// An edge is 1 until the neighbour's depth difference is this fraction of the centre's z ...
pub const EDGE_DEPTH_FRACTION: f64 = 0.011;
/// ... from which it falls linearly (1.25 − difference / (z · fraction)) to 0.
pub const EDGE_OFFSET: f64 = 1.25;
/// An edge is stored in 2 bits: round(edge · this) / 3.
pub const EDGE_PACK_SCALE: f64 = 2.9;
/// The denoiser's weight of a diagonal neighbour relative to the edges that lead to it.
pub const DIAGONAL_WEIGHT: f64 = 0.85 * 0.5;
/// The denoiser adds edginess to a pixel whose four edges sum to less than this.
pub const EDGINESS_THRESHOLD: f64 = 4.0 - 2.5;
/// The screen radius (pixels) under which the visibility is raised toward open.
pub const SMALL_RADIUS_PIXELS: f64 = 10.0;

/// sgn(x): 1 for x > 0, −1 for x < 0, 0 for 0 (and for NaN), unlike `f64::signum`.
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Rounds half away from zero: sgn(x) · floor(|x| + 0.5).
pub fn rnd(x: f64) -> f64 {
    sgn(x) * (x.abs() + 0.5).floor()
}

/// Clamps into [0, 1].
pub fn sat(x: f64) -> f64 {
    x.clamp(0.0, 1.0)
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

fn fract(x: f64) -> f64 {
    x - x.floor()
}

/// XeGTAO's polynomial arc cosine: (−0.156583·|x| + π/2)·√(1 − |x|), mirrored for x < 0.
pub fn fastacos(x: f64) -> f64 {
    let a = x.abs();
    let r = (-0.156583 * a + FRAC_PI_2) * (1.0 - a).sqrt();
    if x >= 0.0 {
        r
    } else {
        PI - r
    }
}

/// The index of cell (x, y) (taken modulo 64) along the level-6 Hilbert curve over the 64 × 64
/// tile, in 0..4096.
pub fn hilbert(x: u32, y: u32) -> u32 {
    let (mut px, mut py) = (x % HILBERT_SIZE, y % HILBERT_SIZE);
    let mut index = 0;
    let mut cur = HILBERT_SIZE / 2;
    while cur > 0 {
        let rx = u32::from(px & cur > 0);
        let ry = u32::from(py & cur > 0);
        index += cur * cur * ((3 * rx) ^ ry);
        if ry == 0 {
            if rx == 1 {
                px = HILBERT_SIZE - 1 - px;
                py = HILBERT_SIZE - 1 - py;
            }
            std::mem::swap(&mut px, &mut py);
        }
        cur /= 2;
    }
    index
}

/// Pixel (x, y)'s noise: (slice rotation, step offset), each in [0, 1), from the R2 sequence at
/// the pixel's Hilbert index.
pub fn noise(x: u32, y: u32) -> (f64, f64) {
    let i = hilbert(x, y) as f64;
    (fract(0.5 + i * NOISE_SLICE_STEP), fract(0.5 + i * NOISE_SAMPLE_STEP))
}

/// The linear falloff of an effect radius E: weight 1 up to E·(1 − FALLOFF_RANGE), 0 from E.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Falloff {
    pub mul: f64,
    pub add: f64,
}

impl Falloff {
    /// The falloff constants of effect radius `effect_radius`.
    pub fn new(effect_radius: f64) -> Self {
        let range = FALLOFF_RANGE * effect_radius;
        let from = effect_radius * (1.0 - FALLOFF_RANGE);
        Falloff { mul: -1.0 / range, add: from / range + 1.0 }
    }

    /// The weight of a sample at distance `dist`.
    pub fn weight(&self, dist: f64) -> f64 {
        sat(dist * self.mul + self.add)
    }
}

/// One depth level of the pre-filter: view z, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    pub width: usize,
    pub height: usize,
    pub z: Vec<f64>,
}

impl Level {
    /// The z of texel (x, y), coordinates clamped to the level.
    pub fn at(&self, x: i64, y: i64) -> f64 {
        let x = x.clamp(0, self.width as i64 - 1) as usize;
        let y = y.clamp(0, self.height as i64 - 1) as usize;
        self.z[y * self.width + x]
    }
}

/// The camera constants the baseline uses, in f64.
#[derive(Clone, Copy, Debug)]
struct Cam {
    q: f64,
    qn: f64,
    tan_h: f64,
    tan_v: f64,
}

impl Cam {
    fn of(scene: &Scene) -> Self {
        let c = CameraConstants::new(&scene.camera, FovMode::Exact);
        Cam { q: c.q as f64, qn: c.q_times_near as f64, tan_h: c.tan_half_fov_h as f64, tan_v: c.tan_half_fov_v as f64 }
    }

    fn view_z(&self, d: f32) -> f64 {
        self.qn / (self.q - d.min(1.0) as f64)
    }

    /// The view-space position at uv (u, v) (0 at the image's left and top edges) and view z `z`.
    fn viewpos(&self, u: f64, v: f64, z: f64) -> DVec3 {
        DVec3::new((2.0 * u - 1.0) * self.tan_h * z, (1.0 - 2.0 * v) * self.tan_v * z, z)
    }
}

/// The pre-filter's MIP_LEVELS depth levels of `scene` for radius `radius`: level 0 the view z of
/// every pixel, each next level half the size (rounded down, at least 1) with each texel the
/// falloff-weighted mean of the 2 × 2 texels below it, weighted by their distance from the
/// farthest of the four.
pub fn levels(scene: &Scene, radius: f32) -> Vec<Level> {
    let cam = Cam::of(scene);
    let (w, h) = (scene.width as usize, scene.height as usize);
    let falloff = Falloff::new(LEVEL_RADIUS_SCALE * radius as f64 * RADIUS_MULTIPLIER);
    let mut out = vec![Level { width: w, height: h, z: scene.depth.iter().map(|&d| cam.view_z(d)).collect() }];
    for _ in 1..MIP_LEVELS {
        let Some(prev) = out.last() else { break };
        let (lw, lh) = ((prev.width / 2).max(1), (prev.height / 2).max(1));
        let z = per_pixel(lw, lh, |x, y| {
            let (x, y) = (2 * x as i64, 2 * y as i64);
            let s = [prev.at(x, y), prev.at(x + 1, y), prev.at(x, y + 1), prev.at(x + 1, y + 1)];
            let m = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let wts = s.map(|z| falloff.weight(m - z));
            let sum: f64 = s.iter().zip(&wts).map(|(z, w)| z * w).sum();
            sum / wts.iter().sum::<f64>()
        });
        out.push(Level { width: lw, height: lh, z });
    }
    out
}

/// The packed depth edges of every pixel (left, right, top, bottom), each on {0, 1/3, 2/3, 1}:
/// 1 where the neighbour continues the pixel's surface, 0 across a depth discontinuity.
pub fn edges(z0: &Level) -> Vec<[f64; 4]> {
    per_pixel(z0.width, z0.height, |x, y| {
        let (x, y) = (x as i64, y as i64);
        let c = z0.at(x, y);
        let e = [z0.at(x - 1, y) - c, z0.at(x + 1, y) - c, z0.at(x, y - 1) - c, z0.at(x, y + 1) - c];
        let s_lr = (e[1] - e[0]) / 2.0;
        let s_tb = (e[3] - e[2]) / 2.0;
        let a = [e[0] + s_lr, e[1] - s_lr, e[2] + s_tb, e[3] - s_tb];
        let mut out = [0.0; 4];
        for k in 0..4 {
            let d = e[k].abs().min(a[k].abs());
            let v = sat(EDGE_OFFSET - d / (c * EDGE_DEPTH_FRACTION));
            out[k] = rnd(sat(v) * EDGE_PACK_SCALE) / 3.0;
        }
        out
    })
}

/// Quantises a value in [0, 1] (after clamping) to the 8-bit grid: round(v · 255) / 255.
fn quantise(v: f64) -> f64 {
    rnd(sat(v) * 255.0) / 255.0
}

/// The visibility of pixel (x, y) before the power, clamp and quantisation.
fn pixel_visibility(scene: &Scene, cam: &Cam, levels: &[Level], radius: f64, x: usize, y: usize) -> f64 {
    let (w, h) = (scene.width as f64, scene.height as f64);
    let z0 = &levels[0];
    let (u, v) = ((x as f64 + 0.5) / w, (y as f64 + 0.5) / h);
    let zc = z0.z[y * z0.width + x] * CENTRE_BIAS;
    let p = cam.viewpos(u, v, zc);
    let view = (-p).normalize();
    let nv = scene.normals[y * scene.width as usize + x];
    let nv = DVec3::new(nv[0] as f64, nv[1] as f64, nv[2] as f64);
    // A zero normal (sky): facing the camera, which keeps every slice's n at 0 whatever the
    // rounding (the spec leaves sky pixels free).
    let normal = if nv == DVec3::ZERO { view } else { nv.normalize() };
    let effect = radius * RADIUS_MULTIPLIER;
    let falloff = Falloff::new(effect);
    let pixel_size = zc * 2.0 * cam.tan_h / w;
    let ssr = effect / pixel_size;
    let mut vis = sat((SMALL_RADIUS_PIXELS - ssr) / 100.0) * 0.5;
    let min_s = TOO_CLOSE / ssr;
    let (noise_slice, noise_sample) = noise(x as u32, y as u32);
    for slice in 0..SLICES {
        let phi = (slice as f64 + noise_slice) / SLICES as f64 * PI;
        let (s, c) = phi.sin_cos();
        let omega = [c * ssr, -s * ssr];
        let dir = DVec3::new(c, s, 0.0);
        let ortho = dir - dir.dot(view) * view;
        let axis = ortho.cross(view).normalize();
        let pn = normal - axis * normal.dot(axis);
        let mut len = pn.length();
        let cos_n = sat(pn.dot(view) / len);
        let n = sgn(ortho.dot(pn)) * fastacos(cos_n);
        let low = [(n + FRAC_PI_2).cos(), (n - FRAC_PI_2).cos()];
        let mut hc = low;
        for step in 0..STEPS {
            let step_noise = fract(noise_sample + (slice + step * STEPS) as f64 * STEP_NOISE_STEP);
            let t = ((step as f64 + step_noise) / STEPS as f64).powf(SAMPLE_POWER) + min_s;
            let off = [t * omega[0], t * omega[1]];
            let off_len = (off[0] * off[0] + off[1] * off[1]).sqrt();
            let mip = ((off_len.log2() - MIP_OFFSET).clamp(0.0, (MIP_LEVELS - 1) as f64) + 0.5).floor() as usize;
            let level = &levels[mip];
            let off = [rnd(off[0]), rnd(off[1])];
            for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
                let (su, sv) = (u + sign * off[0] / w, v + sign * off[1] / h);
                let tx = (su * level.width as f64).floor().clamp(0.0, (level.width - 1) as f64) as usize;
                let ty = (sv * level.height as f64).floor().clamp(0.0, (level.height - 1) as f64) as usize;
                let zs = level.z[ty * level.width + tx];
                let d = cam.viewpos(su, sv, zs) - p;
                let dist = d.length();
                let shc = lerp(low[side], (d / dist).dot(view), falloff.weight(dist));
                hc[side] = hc[side].max(shc);
            }
        }
        len = lerp(len, 1.0, 0.05);
        let h0 = -fastacos(hc[1]);
        let h1 = fastacos(hc[0]);
        let sin_n = n.sin();
        let arc0 = (cos_n + 2.0 * h0 * sin_n - (2.0 * h0 - n).cos()) / 4.0;
        let arc1 = (cos_n + 2.0 * h1 * sin_n - (2.0 * h1 - n).cos()) / 4.0;
        vis += len * (arc0 + arc1);
    }
    vis / SLICES as f64
}

/// The main pass's 8-bit working term of every pixel (sky included), on the 1/255 grid: the
/// visibility (1 = open) divided by TERM_SCALE, from the depth `levels` of `scene` at `radius`.
pub fn main_pass(scene: &Scene, levels: &[Level], radius: f32) -> Vec<f64> {
    let cam = Cam::of(scene);
    per_pixel(scene.width as usize, scene.height as usize, |x, y| {
        let vis = pixel_visibility(scene, &cam, levels, radius as f64, x, y);
        let vis = vis.max(0.0).powf(FINAL_POWER).max(MIN_VISIBILITY);
        quantise(vis / TERM_SCALE)
    })
}

/// The denoiser's one (final) pass over the working term `raw` with the packed `edges` of a
/// `width` × `height` image: the AO on the 1/255 grid (1 = open).
pub fn denoise(width: usize, height: usize, edges: &[[f64; 4]], raw: &[f64]) -> Vec<f64> {
    per_pixel(width, height, |x, y| {
        let idx = |dx: i64, dy: i64| {
            let qx = (x as i64 + dx).clamp(0, width as i64 - 1) as usize;
            let qy = (y as i64 + dy).clamp(0, height as i64 - 1) as usize;
            qy * width + qx
        };
        let (l, r, t, b) = (0, 1, 2, 3);
        let mut c = edges[idx(0, 0)];
        let (el, er, et, eb) = (edges[idx(-1, 0)], edges[idx(1, 0)], edges[idx(0, -1)], edges[idx(0, 1)]);
        let edginess = sat(EDGINESS_THRESHOLD - c.iter().sum::<f64>()) / EDGINESS_THRESHOLD * 0.5;
        for e in &mut c {
            *e = sat(*e + edginess);
        }
        let w_tl = DIAGONAL_WEIGHT * (c[l] * el[t] + c[t] * et[l]);
        let w_tr = DIAGONAL_WEIGHT * (c[t] * et[r] + c[r] * er[t]);
        let w_bl = DIAGONAL_WEIGHT * (c[b] * eb[l] + c[l] * el[b]);
        let w_br = DIAGONAL_WEIGHT * (c[r] * er[b] + c[b] * eb[r]);
        let a = |dx: i64, dy: i64| raw[idx(dx, dy)];
        let sum = BLUR_BETA * a(0, 0)
            + c[l] * a(-1, 0)
            + c[r] * a(1, 0)
            + c[t] * a(0, -1)
            + c[b] * a(0, 1)
            + w_tl * a(-1, -1)
            + w_tr * a(1, -1)
            + w_bl * a(-1, 1)
            + w_br * a(1, 1);
        let weight = BLUR_BETA + c[l] + c[r] + c[t] + c[b] + w_tl + w_tr + w_bl + w_br;
        quantise(sum / weight * TERM_SCALE)
    })
}

/// An f64 value on the 1/255 grid as the f32 the GPU reads from an 8-bit UNORM texel.
fn to_unorm_f32(v: f64) -> f32 {
    (v * 255.0).round() as f32 / 255.0
}

/// The main pass's 8-bit working term (row-major, visibility / TERM_SCALE, on the 1/255 grid)
/// of `scene` at radius `radius`, before the denoiser.
pub fn raw(scene: &Scene, radius: f32) -> Vec<f32> {
    let lv = levels(scene, radius);
    main_pass(scene, &lv, radius).into_iter().map(to_unorm_f32).collect()
}

/// The baseline's final AO (row-major, 1 = open, on the 1/255 grid) of `scene` at radius
/// `radius`: the pre-filter, the main pass and one denoiser pass.
pub fn reference(scene: &Scene, radius: f32) -> Vec<f32> {
    let lv = levels(scene, radius);
    let e = edges(&lv[0]);
    let r = main_pass(scene, &lv, radius);
    denoise(scene.width as usize, scene.height as usize, &e, &r).into_iter().map(to_unorm_f32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::scenes::{render, SceneKind};

    #[test]
    fn hilbert_is_a_curve_over_the_tile() {
        assert_eq!(hilbert(0, 0), 0);
        let n = HILBERT_SIZE;
        let mut cell = vec![None; (n * n) as usize];
        for y in 0..n {
            for x in 0..n {
                let i = hilbert(x, y) as usize;
                assert!(i < cell.len(), "hilbert({x}, {y}) = {i}");
                assert!(cell[i].is_none(), "index {i} twice");
                cell[i] = Some((x as i64, y as i64));
            }
        }
        let cell: Vec<(i64, i64)> = cell.into_iter().map(|c| c.expect("every index hit")).collect();
        for k in 1..cell.len() {
            let (a, b) = (cell[k - 1], cell[k]);
            assert_eq!((a.0 - b.0).abs() + (a.1 - b.1).abs(), 1, "indices {} and {k}: {a:?} {b:?}", k - 1);
        }
        // Tiled with period 64.
        assert_eq!(hilbert(64 + 5, 128 + 9), hilbert(5, 9));
    }

    #[test]
    fn fastacos_is_close_to_acos() {
        assert_eq!(fastacos(1.0), 0.0);
        let mut worst: f64 = 0.0;
        for k in 0..=20_000 {
            let x = -1.0 + k as f64 / 10_000.0;
            worst = worst.max((fastacos(x) - x.acos()).abs());
        }
        eprintln!("fastacos: worst error {worst:.5} rad");
        assert!(worst < 0.01, "{worst}");
    }

    #[test]
    fn rounding_helpers() {
        assert_eq!(sgn(0.0), 0.0);
        assert_eq!(sgn(-0.0), 0.0);
        assert_eq!(sgn(-2.0), -1.0);
        assert_eq!(rnd(2.5), 3.0);
        assert_eq!(rnd(-2.5), -3.0);
        assert_eq!(rnd(-0.4), 0.0);
        let f = Falloff::new(1.0);
        assert_eq!(f.weight(0.0), 1.0);
        assert_eq!(f.weight(1.0 - FALLOFF_RANGE), 1.0);
        assert_eq!(f.weight(1.0), 0.0);
    }

    #[test]
    fn levels_halve_and_stay_within_their_texels() {
        let s = render(SceneKind::Corner, 101, 57);
        let lv = levels(&s, 0.5);
        let sizes: Vec<(usize, usize)> = lv.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(101, 57), (50, 28), (25, 14), (12, 7), (6, 3)]);
        for k in 1..lv.len() {
            let (a, b) = (&lv[k - 1], &lv[k]);
            for y in 0..b.height as i64 {
                for x in 0..b.width as i64 {
                    let s = [a.at(2 * x, 2 * y), a.at(2 * x + 1, 2 * y), a.at(2 * x, 2 * y + 1), a.at(2 * x + 1, 2 * y + 1)];
                    let lo = s.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    let z = b.at(x, y);
                    assert!(z >= lo * (1.0 - 1e-12) && z <= hi * (1.0 + 1e-12), "level {k} ({x}, {y}): {z} outside [{lo}, {hi}]");
                }
            }
        }
    }

    #[test]
    fn edges_are_packed_and_cut_at_the_sky() {
        let s = render(SceneKind::Corner, 160, 90);
        let lv = levels(&s, 0.5);
        let e = edges(&lv[0]);
        assert!(e.iter().flatten().all(|&v| [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].contains(&v)));
        let w = s.width as usize;
        let mut cut = 0;
        for (i, pair) in s.depth.windows(w + 1).enumerate() {
            if pair[w] < 1.0 && pair[0] == 1.0 {
                assert_eq!(e[i + w][2], 0.0, "pixel {}: top edge toward the sky", i + w);
                cut += 1;
            }
        }
        assert!(cut >= w, "{cut} pixels under the sky");
        // The flat wall is one surface: every edge open.
        let s = render(SceneKind::FlatWall, 160, 90);
        assert!(edges(&levels(&s, 0.5)[0]).iter().flatten().all(|&v| v == 1.0));
    }

    #[test]
    fn a_flat_wall_is_open() {
        const W: u32 = 160;
        const H: u32 = 90;
        let s = render(SceneKind::FlatWall, W, H);
        let ao = reference(&s, 0.5);
        assert!(ao.iter().all(|&v| (0.0..=1.0).contains(&v) && (v * 255.0).round() == v * 255.0), "off the 1/255 grid");
        // No sample rises above the plane's horizon, but three slices do not average an oblique
        // plane's open visibility to 1: away from the axis it dips (about 0.976 at 40 degrees,
        // 0.948 after the power), so the bound loosens with the angle between the view ray and
        // the wall's normal (40 degrees at this image's corners).
        let cam = Cam::of(&s);
        let mut min = [1.0f32; 3];
        for (i, &v) in ao.iter().enumerate() {
            let (x, y) = ((i % W as usize) as f64 + 0.5, (i / W as usize) as f64 + 0.5);
            let p = cam.viewpos(x / W as f64, y / H as f64, 1.0);
            let angle = p.truncate().length().atan().to_degrees();
            let k = if angle <= 15.0 { 0 } else if angle <= 35.0 { 1 } else { 2 };
            min[k] = min[k].min(v);
        }
        let all = min.iter().copied().fold(1.0f32, f32::min);
        eprintln!("flat wall: min {all:.4}; within 15 degrees of the axis {:.4}, 15 to 35 {:.4}, beyond {:.4}", min[0], min[1], min[2]);
        assert!(min[0] >= 0.99 && min[1] >= 0.95 && all >= 0.93, "flat wall mins {min:?}");
    }

    #[test]
    fn the_corner_floor_darkens_at_the_wall() {
        const W: u32 = 320;
        const H: u32 = 180;
        const R: f32 = 0.5;
        let s = render(SceneKind::Corner, W, H);
        let ao = reference(&s, R);
        let cam = Cam::of(&s);
        // The floor (normal +y) by its distance from the wall (z = 8).
        let floor: Vec<(usize, f64)> = (0..ao.len())
            .filter(|&i| s.depth[i] < 1.0 && s.normals[i][1] > 0.9)
            .map(|i| (i, 8.0 - cam.view_z(s.depth[i])))
            .collect();
        let mean_of = |sel: &dyn Fn(f64) -> bool| {
            let v: Vec<f32> = floor.iter().filter(|(_, d)| sel(*d)).map(|&(i, _)| ao[i]).collect();
            assert!(v.len() >= W as usize, "{} pixels", v.len());
            v.iter().sum::<f32>() / v.len() as f32
        };
        let effect = R as f64 * RADIUS_MULTIPLIER;
        let open = mean_of(&|d| d > 2.0 * effect && d < 4.0);
        let crease = mean_of(&|d| d < 0.4 * R as f64);
        eprintln!("corner floor: open {open:.4}, crease {crease:.4}");
        assert!(open >= 0.98, "open floor {open}");
        assert!(crease <= 0.85 && open - crease >= 0.15, "crease {crease} not darker than the floor {open}");
    }
}
