//! The CPU reference of the GTAO pass, in f64, written from the method (docs/algorithm.md, GTAO)
//! and not from the shader: what `AO_TECHNIQUE_GTAO` must return for a depth (and normal)
//! image. The noise is integer arithmetic, so it is the shader's bit for bit; everything else
//! differs from the GPU only by rounding (f64 here, f32 there), which the tests bound.

use crate::hdao::{Camera, FovMode, NormalDecode, NormalSpace};
use crate::settings::GtaoParams;
use std::f64::consts::{FRAC_PI_2, PI};

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
fn unit(a: V3) -> V3 {
    scale(a, 1.0 / norm(a))
}
fn finite(a: V3) -> bool {
    a.iter().all(|v| v.is_finite())
}

/// What the reference needs of a frame.
#[derive(Clone, Copy, Debug)]
pub struct GtaoInput<'a> {
    pub width: u32,
    pub height: u32,
    /// Hardware depth as the engine gives it.
    pub depth: &'a [f32],
    /// The normal texels as the engine gives them (None: reconstructed from depth).
    pub normals: Option<&'a [[f32; 4]]>,
    pub decode: NormalDecode,
    /// m_NormalSpace: right-handed normals have their decoded z negated.
    pub normal_space: NormalSpace,
    pub camera: Camera,
    pub fov_mode: FovMode,
    pub reversed: bool,
    pub ortho: bool,
    pub params: GtaoParams,
    /// Layer 0's m_ViewDistanceFade and m_ViewDistanceDiscard.
    pub fade: f32,
    pub discard: f32,
}

/// The shader's noise (R2 dither advanced by the golden ratio per frame, and a hash), as
/// (slice rotation, step offset) in [0, 1).
pub fn pixel_noise(x: u32, y: u32, frame: u32) -> (f64, f64) {
    fn hash(mut v: u32) -> u32 {
        v ^= v >> 16;
        v = v.wrapping_mul(0x7feb_352d);
        v ^= v >> 15;
        v = v.wrapping_mul(0x846c_a68b);
        v ^= v >> 16;
        v
    }
    let r = x.wrapping_mul(3_242_174_889).wrapping_add(y.wrapping_mul(2_447_445_414)).wrapping_add(frame.wrapping_mul(2_654_435_769));
    let s = hash(x ^ hash(y ^ hash(frame)));
    let f = |u: u32| (u >> 8) as f64 / 16_777_216.0;
    (f(r), f(s))
}

struct View<'a> {
    i: &'a GtaoInput<'a>,
    tan_h: f64,
    tan_v: f64,
}

impl View<'_> {
    fn raw(&self, x: i64, y: i64) -> f32 {
        self.i.depth[y as usize * self.i.width as usize + x as usize]
    }

    fn is_sky(&self, d: f32) -> bool {
        if self.i.reversed {
            d.is_nan() || d <= 0.0
        } else {
            d.is_nan() || d >= 1.0
        }
    }

    /// View z of a hardware depth (clamped into [0, 1]; NaN is the far plane).
    fn z(&self, d: f32) -> f64 {
        let d = if d.is_nan() {
            if self.i.reversed { 0.0 } else { 1.0 }
        } else {
            (d as f64).clamp(0.0, 1.0)
        };
        let (n, f) = (self.i.camera.near as f64, self.i.camera.far as f64);
        match (self.i.ortho, self.i.reversed) {
            (true, false) => n + d * (f - n),
            (true, true) => f - d * (f - n),
            (false, rev) if f.is_infinite() => n / if rev { d } else { 1.0 - d },
            (false, false) => n * f / (f - d * (f - n)),
            (false, true) => n * f / (n + d * (f - n)),
        }
    }

    fn position(&self, x: i64, y: i64) -> V3 {
        let z = self.z(self.raw(x, y));
        let nx = (x as f64 + 0.5) * 2.0 / self.i.width as f64 - 1.0;
        let ny = (y as f64 + 0.5) * 2.0 / self.i.height as f64 - 1.0;
        if self.i.ortho {
            [nx * self.tan_h, -ny * self.tan_v, z]
        } else {
            [nx * z * self.tan_h, -ny * z * self.tan_v, z]
        }
    }

    fn inside(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && x < self.i.width as i64 && y < self.i.height as i64
    }

    /// Per axis the neighbour whose depth is closer to the pixel's; facing the camera.
    fn depth_normal(&self, x: i64, y: i64, p: V3, v: V3) -> V3 {
        let nb = |dx: i64, dy: i64| -> Option<V3> {
            if !self.inside(x + dx, y + dy) {
                return None;
            }
            let q = self.position(x + dx, y + dy);
            finite(q).then_some(q)
        };
        let pick = |a: Option<V3>, b: Option<V3>| -> V3 {
            match (a, b) {
                (Some(a), Some(b)) if (a[2] - p[2]).abs() <= (b[2] - p[2]).abs() => sub(p, a),
                (Some(a), None) => sub(p, a),
                (_, Some(b)) => sub(b, p),
                (None, None) => [0.0; 3],
            }
        };
        let dx = pick(nb(-1, 0), nb(1, 0));
        let dy = pick(nb(0, -1), nb(0, 1));
        let n = cross(dx, dy);
        let l = norm(n);
        if l > 0.0 && finite(n) {
            scale(n, 1.0 / l)
        } else {
            scale(v, -1.0)
        }
    }
}

/// ∫ from 0 to t of cos(θ − n)·|sin θ| dθ (signed: negative for t < 0).
fn cosine_arc(t: f64, n: f64) -> f64 {
    let g = 0.25 * (2.0 * t * n.sin() + n.cos() - (2.0 * t - n).cos());
    if t >= 0.0 {
        g
    } else {
        -g
    }
}

/// The AO of pixel (x, y), before the distance fade.
fn pixel_ao(view: &View, x: i64, y: i64, p: V3) -> f64 {
    let i = view.i;
    let g = &i.params;
    let v = if i.ortho { [0.0, 0.0, -1.0] } else { unit(scale(p, -1.0)) };
    let given = i.normals.and_then(|ns| {
        let t = ns[y as usize * i.width as usize + x as usize];
        let n = i.normal_space.apply(i.decode.apply([t[0] as f64, t[1] as f64, t[2] as f64]));
        (norm(n) > 1e-6 && finite(n)).then(|| unit(n))
    });
    let n_px = given.unwrap_or_else(|| view.depth_normal(x, y, p, v));
    let mut sx = i.width as f64 * 0.5 / view.tan_h;
    let mut sy = i.height as f64 * 0.5 / view.tan_v;
    if !i.ortho {
        sx /= p[2];
        sy /= p[2];
    }
    let radius = g.radius as f64;
    if radius * sx.min(sy) < 1.0 {
        return 1.0;
    }
    let max_px = i.width.max(i.height) as f64;
    let (xi_slice, xi_step) = pixel_noise(x as u32, y as u32, g.frame);
    let (mut visible, mut open) = (0.0, 0.0);
    for k in 0..g.slices {
        let phi = (k as f64 + xi_slice) * PI / g.slices as f64;
        let dir = [phi.cos(), phi.sin()];
        let dv = [dir[0] / sx, -dir[1] / sy];
        let r_px = (radius / (dv[0] * dv[0] + dv[1] * dv[1]).sqrt()).min(max_px);
        let d = unit([dv[0], dv[1], 0.0]);
        let along = sub(d, scale(v, dot(d, v)));
        let axis = unit(cross(d, v));
        let pn = sub(n_px, scale(axis, dot(n_px, axis)));
        let len = norm(pn);
        if len <= 1e-6 {
            continue;
        }
        let n = dot(pn, along).signum() * (dot(pn, v) / len).clamp(-1.0, 1.0).acos();
        let n = if dot(pn, along) == 0.0 { 0.0 } else { n };
        let (lo, hi) = (n - FRAC_PI_2, n + FRAC_PI_2);
        let mut horizon = [lo.cos(), hi.cos()]; // cosines, negative side then positive
        let mut occluded = [false; 32];
        for side in [-1i64, 1] {
            for j in 0..g.steps {
                let t = (j as f64 + xi_step) / g.steps as f64;
                let off = (t * t * r_px).max(1.0);
                let s = [
                    (x as f64 + 0.5 + side as f64 * off * dir[0]).floor() as i64,
                    (y as f64 + 0.5 + side as f64 * off * dir[1]).floor() as i64,
                ];
                if !view.inside(s[0], s[1]) {
                    break;
                }
                let raw = view.raw(s[0], s[1]);
                if view.is_sky(raw) {
                    continue;
                }
                let sp = view.position(s[0], s[1]);
                let w = sub(sp, p);
                let dist = norm(w);
                if dist.is_nan() || dist <= 0.0 || !finite(w) {
                    continue;
                }
                let falloff = g.falloff as f64;
                let weight = if falloff > 0.0 {
                    ((radius - dist) / (falloff * radius)).clamp(0.0, 1.0)
                } else if dist < radius {
                    1.0
                } else {
                    0.0
                };
                let c = dot(w, v) / dist;
                if g.thickness > 0.0 {
                    if weight < 0.5 {
                        continue;
                    }
                    let ray = if i.ortho { [0.0, 0.0, 1.0] } else { unit(sp) };
                    let wb = sub(add(sp, scale(ray, g.thickness as f64)), p);
                    let cb = dot(wb, v) / norm(wb);
                    let tf = side as f64 * c.clamp(-1.0, 1.0).acos();
                    let tb = side as f64 * cb.clamp(-1.0, 1.0).acos();
                    let u0 = ((tf.min(tb) - lo) / PI).clamp(0.0, 1.0);
                    let u1 = ((tf.max(tb) - lo) / PI).clamp(0.0, 1.0);
                    for (b, o) in occluded.iter_mut().enumerate() {
                        let centre = (b as f64 + 0.5) / 32.0;
                        if centre >= u0 && centre <= u1 {
                            *o = true;
                        }
                    }
                } else {
                    let low = if side < 0 { lo.cos() } else { hi.cos() };
                    let h = low + (c - low) * weight;
                    let k = (side > 0) as usize;
                    horizon[k] = horizon[k].max(h);
                }
            }
        }
        let slice_open = cosine_arc(hi, n) - cosine_arc(lo, n);
        let slice_visible = if g.thickness > 0.0 {
            (0..32)
                .filter(|&b| !occluded[b])
                .map(|b| {
                    let a = lo + b as f64 * PI / 32.0;
                    cosine_arc(a + PI / 32.0, n) - cosine_arc(a, n)
                })
                .sum()
        } else {
            let h0 = (-horizon[0].clamp(-1.0, 1.0).acos()).clamp(lo, hi);
            let h1 = horizon[1].clamp(-1.0, 1.0).acos().clamp(lo, hi);
            (cosine_arc(h1, n) - cosine_arc(h0, n)).max(0.0)
        };
        visible += len * slice_visible;
        open += len * slice_open;
    }
    let vis = if open > 0.0 { (visible / open).clamp(0.0, 1.0) } else { 1.0 };
    (1.0 - g.intensity as f64 * (1.0 - vis)).clamp(0.0, 1.0).powf(g.power as f64)
}

/// The AO image GTAO writes (row-major, 1 = unoccluded), before the R8 quantisation.
pub fn gtao(i: &GtaoInput) -> Vec<f64> {
    let c = &i.camera;
    let (tan_h, tan_v) = if i.ortho {
        (c.fov as f64 * 0.5 * c.aspect as f64, c.fov as f64 * 0.5)
    } else {
        let tan_v = (c.fov as f64 * 0.5).tan();
        let tan_h = match i.fov_mode {
            FovMode::Amd => (c.fov as f64 * 0.5 * c.aspect as f64).tan(),
            FovMode::Exact => c.aspect as f64 * tan_v,
        };
        (tan_h, tan_v)
    };
    let view = View { i, tan_h, tan_v };
    let (w, h) = (i.width as usize, i.height as usize);
    let mut out = vec![1.0f64; w * h];
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).max(1);
    let rows = h.div_ceil(threads).max(1);
    std::thread::scope(|sc| {
        for (band, chunk) in out.chunks_mut(rows * w).enumerate() {
            let view = &view;
            sc.spawn(move || {
                for (k, o) in chunk.iter_mut().enumerate() {
                    let (x, y) = ((k % w) as i64, (band * rows + k / w) as i64);
                    let raw = view.raw(x, y);
                    let p = view.position(x, y);
                    if view.is_sky(raw) || p[2] > view.i.discard as f64 {
                        continue;
                    }
                    let ao = pixel_ao(view, x, y, p);
                    let fade_len = view.i.discard as f64 - view.i.fade as f64;
                    let t = ((p[2] - view.i.fade as f64) / fade_len).clamp(0.0, 1.0);
                    *o = ao + (1.0 - ao) * t;
                }
            });
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_arc_of_the_whole_hemisphere_is_one_facing_the_camera() {
        assert!((cosine_arc(FRAC_PI_2, 0.0) - cosine_arc(-FRAC_PI_2, 0.0) - 1.0).abs() < 1e-12);
        // Averaged over slices, len · (arc(n + π/2) − arc(n − π/2)) is 1 for any normal: the
        // projected-solid-angle normalisation that the ratio estimator leans on.
        let v = [0.0, 0.0, -1.0];
        let nrm = unit([0.4, -0.3, -0.8]);
        let m = 4000;
        let mut sum = 0.0;
        for k in 0..m {
            let phi = (k as f64 + 0.5) * PI / m as f64;
            let d = [phi.cos(), phi.sin(), 0.0];
            let axis = unit(cross(d, v));
            let pn = sub(nrm, scale(axis, dot(nrm, axis)));
            let len = norm(pn);
            let n = dot(pn, d).signum() * (dot(pn, v) / len).acos();
            sum += len * (cosine_arc(n + FRAC_PI_2, n) - cosine_arc(n - FRAC_PI_2, n));
        }
        assert!((sum / m as f64 - 1.0).abs() < 1e-4, "{}", sum / m as f64);
    }

    #[test]
    fn noise_depends_on_the_frame_only_when_asked() {
        assert_eq!(pixel_noise(3, 7, 0), pixel_noise(3, 7, 0));
        assert_ne!(pixel_noise(3, 7, 0), pixel_noise(3, 7, 1));
        let (a, b) = pixel_noise(100, 200, 5);
        assert!((0.0..1.0).contains(&a) && (0.0..1.0).contains(&b));
    }
}
