//! Error metrics of an AO image against the ground truth, over non-sky pixels.
//!
//! With e_i = ao_i − gt_i over the set V of non-sky pixels (|V| = n):
//! * RMSE = √(Σ e_i² / n); PSNR = 10·log10(1 / MSE) dB (peak 1; +∞ when MSE = 0);
//! * mean signed error = Σ e_i / n (negative: the AO is darker than the truth);
//! * max abs error = max |e_i|;
//! * edge RMSE = RMSE over the depth-edge pixels E ⊂ V ([`depth_edges`]);
//! * SSIM (Wang et al. 2004) with an 11 × 11 Gaussian window (σ = 1.5), C1 = 0.01², C2 = 0.03²,
//!   window weights restricted to V and renormalised (so sky and the image border do not
//!   enter the local means), averaged over V;
//! * Pearson correlation of ao and gt over V.
//!
//! A NaN in the AO image counts as an error of 1 (and max abs = +∞).

use super::trace::pixel_ray;
use super::GroundTruth;
use std::fmt;

/// Relative depth jump that makes a pixel a depth edge (see [`depth_edges`]).
pub const EDGE_THRESHOLD: f64 = 0.05;

/// The metrics of one comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorReport {
    /// Non-sky pixels compared.
    pub count: usize,
    pub rmse: f64,
    pub psnr: f64,
    pub mean_signed: f64,
    pub max_abs: f64,
    /// Depth-edge pixels and the RMSE over them (0 when there are none).
    pub edge_count: usize,
    pub edge_rmse: f64,
    pub ssim: f64,
    pub correlation: f64,
}

impl fmt::Display for ErrorReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "RMSE {:.4} PSNR {:.2} dB bias {:+.4} max {:.3} edge RMSE {:.4} ({} px) SSIM {:.4} r {:.3}",
            self.rmse,
            self.psnr,
            self.mean_signed,
            self.max_abs,
            self.edge_rmse,
            self.edge_count,
            self.ssim,
            self.correlation
        )
    }
}

/// Depth-edge pixels: a non-sky pixel c is an edge if one of its 8 neighbours j (inside the
/// image) is sky, or if c's tangent plane (its position P and normal n) predicts a view depth
/// at j's pixel ray r_j, z* = r_j.z · (P·n)/(r_j·n), that is off from j's depth by more than
/// `threshold` · z_c (or the plane faces away from r_j). Planes give z* = z_j exactly, creases
/// only second-order differences, occlusion boundaries the full jump, on both sides.
pub fn depth_edges(gt: &GroundTruth, threshold: f64) -> Vec<bool> {
    let (w, h) = (gt.width as i64, gt.height as i64);
    let sky = |i: usize| gt.depth[i] == 1.0;
    let mut out = vec![false; gt.depth.len()];
    for y in 0..h {
        for x in 0..w {
            let c = (y * w + x) as usize;
            if sky(c) {
                continue;
            }
            let p = gt.positions[c];
            let nn = gt.normals[c];
            let pn = p[0] as f64 * nn[0] as f64 + p[1] as f64 * nn[1] as f64 + p[2] as f64 * nn[2] as f64;
            let zc = p[2] as f64;
            'n: for dy in -1..=1 {
                for dx in -1..=1 {
                    let (xx, yy) = (x + dx, y + dy);
                    if (dx, dy) == (0, 0) || xx < 0 || yy < 0 || xx >= w || yy >= h {
                        continue;
                    }
                    let j = (yy * w + xx) as usize;
                    if sky(j) {
                        out[c] = true;
                        break 'n;
                    }
                    let r = pixel_ray(&gt.camera, gt.width, gt.height, xx as u32, yy as u32);
                    let rn = r.x * nn[0] as f64 + r.y * nn[1] as f64 + r.z * nn[2] as f64;
                    let zj = gt.positions[j][2] as f64;
                    if rn >= 0.0 || (r.z * pn / rn - zj).abs() > threshold * zc {
                        out[c] = true;
                        break 'n;
                    }
                }
            }
        }
    }
    out
}

/// The 11-tap Gaussian (σ = 1.5), normalised.
fn gauss() -> [f64; 11] {
    let mut g = [0.0; 11];
    for (i, v) in g.iter_mut().enumerate() {
        let x = i as f64 - 5.0;
        *v = (-x * x / (2.0 * 1.5 * 1.5)).exp();
    }
    let s: f64 = g.iter().sum();
    g.map(|v| v / s)
}

/// Separable masked Gaussian blur (zero outside the image).
fn blur(v: &[f64], w: usize, h: usize) -> Vec<f64> {
    let rows = blur_1d(v, w, h, (1, 0));
    blur_1d(&rows, w, h, (0, 1))
}

/// One pass of [`blur`] along `step` ((1, 0): rows, (0, 1): columns).
fn blur_1d(v: &[f64], w: usize, h: usize, step: (i64, i64)) -> Vec<f64> {
    let g = gauss();
    let mut out = vec![0.0; v.len()];
    for y in 0..h {
        for x in 0..w {
            let mut s = 0.0;
            for (k, gk) in g.iter().enumerate() {
                let (xx, yy) = (x as i64 + step.0 * (k as i64 - 5), y as i64 + step.1 * (k as i64 - 5));
                if (0..w as i64).contains(&xx) && (0..h as i64).contains(&yy) {
                    s += gk * v[yy as usize * w + xx as usize];
                }
            }
            out[y * w + x] = s;
        }
    }
    out
}

/// Mean SSIM over the pixels where `valid` holds (see the module doc); 1 for no pixels.
pub fn ssim(a: &[f32], b: &[f32], valid: &[bool], width: u32, height: u32) -> f64 {
    const C1: f64 = 0.01 * 0.01;
    const C2: f64 = 0.03 * 0.03;
    let (w, h) = (width as usize, height as usize);
    assert!(a.len() == w * h && b.len() == w * h && valid.len() == w * h);
    let m: Vec<f64> = valid.iter().map(|&v| v as u8 as f64).collect();
    let val = |x: f32| if x.is_nan() { 0.0 } else { x as f64 };
    let prod = |f: &dyn Fn(usize) -> f64| blur(&(0..w * h).map(|i| m[i] * f(i)).collect::<Vec<_>>(), w, h);
    let wsum = blur(&m, w, h);
    let sa = prod(&|i| val(a[i]));
    let sb = prod(&|i| val(b[i]));
    let saa = prod(&|i| val(a[i]) * val(a[i]));
    let sbb = prod(&|i| val(b[i]) * val(b[i]));
    let sab = prod(&|i| val(a[i]) * val(b[i]));
    let (mut total, mut n) = (0.0, 0usize);
    for i in 0..w * h {
        if !valid[i] {
            continue;
        }
        let ws = wsum[i];
        let (ma, mb) = (sa[i] / ws, sb[i] / ws);
        let va = (saa[i] / ws - ma * ma).max(0.0);
        let vb = (sbb[i] / ws - mb * mb).max(0.0);
        let cov = sab[i] / ws - ma * mb;
        total += ((2.0 * ma * mb + C1) * (2.0 * cov + C2)) / ((ma * ma + mb * mb + C1) * (va + vb + C2));
        n += 1;
    }
    if n == 0 {
        1.0
    } else {
        total / n as f64
    }
}

/// Every metric of `ao` against `reference` over `valid`, the edge RMSE over `edges`.
pub fn compare(ao: &[f32], reference: &[f32], valid: &[bool], edges: &[bool], width: u32, height: u32) -> ErrorReport {
    let n = width as usize * height as usize;
    assert!(
        ao.len() == n && reference.len() == n && valid.len() == n && edges.len() == n,
        "image sizes differ"
    );
    let (mut se, mut sum, mut max, mut count) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    let (mut ese, mut ecount) = (0.0f64, 0usize);
    let (mut sa, mut sb, mut saa, mut sbb, mut sab) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        if !valid[i] {
            continue;
        }
        let (a, b) = (ao[i] as f64, reference[i] as f64);
        let e = if a.is_nan() { 1.0 } else { a - b };
        max = max.max(if a.is_nan() { f64::INFINITY } else { e.abs() });
        se += e * e;
        sum += e;
        count += 1;
        if edges[i] {
            ese += e * e;
            ecount += 1;
        }
        let a = if a.is_nan() { 0.0 } else { a };
        sa += a;
        sb += b;
        saa += a * a;
        sbb += b * b;
        sab += a * b;
    }
    let c = count.max(1) as f64;
    let mse = se / c;
    let cov = sab / c - (sa / c) * (sb / c);
    let (va, vb) = (saa / c - (sa / c).powi(2), sbb / c - (sb / c).powi(2));
    ErrorReport {
        count,
        rmse: mse.sqrt(),
        psnr: if mse == 0.0 { f64::INFINITY } else { -10.0 * mse.log10() },
        mean_signed: sum / c,
        max_abs: max,
        edge_count: ecount,
        edge_rmse: if ecount == 0 { 0.0 } else { (ese / ecount as f64).sqrt() },
        ssim: ssim(ao, reference, valid, width, height),
        correlation: if va > 0.0 && vb > 0.0 {
            cov / (va * vb).sqrt()
        } else {
            0.0
        },
    }
}
