//! The CPU reference of the GTAO pass, in f64, written from the method (docs/algorithm.md, GTAO)
//! and not from the shader: what `AO_TECHNIQUE_GTAO` must return for a depth (and normal)
//! image. The noise is the shader's bit for bit; everything else differs from the GPU only by
//! rounding (f64 here, f32 there, and the shader's polynomial acos), which the tests bound.

use crate::hdao::{Camera, FovMode, NormalDecode, NormalSpace};
use crate::settings::GtaoParams;
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI};

fn finite(a: DVec3) -> bool {
    a.is_finite()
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
    /// m_ProjectionCenter (NDC of the image's rows).
    pub center: [f32; 2],
}

/// The shader's noise as (slice rotation, step offset) in [0, 1): the slice rotation is R2's
/// dither (integer arithmetic, advanced by the golden ratio per frame), the step offset
/// interleaved gradient noise (Jimenez 2014) shifted per frame, in f32 operations the shader
/// performs in the same order, so both are the shader's bit for bit.
pub fn pixel_noise(x: u32, y: u32, frame: u32) -> (f64, f64) {
    let r = x.wrapping_mul(3_242_174_889).wrapping_add(y.wrapping_mul(2_447_445_414)).wrapping_add(frame.wrapping_mul(2_654_435_769));
    let fx = x as f32 + 5.588238 * (frame % 64) as f32;
    let fy = y as f32;
    let inner = fract32(0.06711056f32 * fx + 0.00583715f32 * fy);
    let ign = fract32(52.982_918f32 * inner);
    ((r >> 8) as f64 / 16_777_216.0, ign as f64)
}

/// GLSL's fract (x - floor x), with the shader's rounding: two separately rounded f32
/// operations where the shader writes a * b + c (no fused multiply-add: `precise` there).
fn fract32(v: f32) -> f32 {
    v - v.floor()
}

/// The depth pre-filter's levels (view z, +INF for sky): full size, then 1/2, 1/4, 1/8, each
/// texel the top-left of the 2x2 below it (level k holds the pixels (x, y) * 2^k).
pub const LEVELS: usize = 4;

struct Level {
    w: usize,
    h: usize,
    z: Vec<f64>,
}

impl Level {
    fn at(&self, x: i64, y: i64) -> f64 {
        self.z[y as usize * self.w + x as usize]
    }

    fn down(&self) -> Level {
        let (w, h) = (self.w.div_ceil(2).max(1), self.h.div_ceil(2).max(1));
        let z = (0..w * h).map(|k| self.at(2 * (k % w) as i64, 2 * (k / w) as i64)).collect();
        Level { w, h, z }
    }
}

struct View<'a> {
    i: &'a GtaoInput<'a>,
    tan_h: f64,
    tan_v: f64,
    levels: Vec<Level>,
}

impl View<'_> {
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

    /// The view-space position at full-size pixel coordinate (cx, cy) (texel centres at +0.5).
    fn position_at(&self, cx: f64, cy: f64, z: f64) -> DVec3 {
        let nx = cx * 2.0 / self.i.width as f64 - 1.0 - self.i.center[0] as f64;
        let ny = cy * 2.0 / self.i.height as f64 - 1.0 - self.i.center[1] as f64;
        if self.i.ortho {
            DVec3::new(nx * self.tan_h, -ny * self.tan_v, z)
        } else {
            DVec3::new(nx * z * self.tan_h, -ny * z * self.tan_v, z)
        }
    }

    fn inside(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && x < self.i.width as i64 && y < self.i.height as i64
    }

    /// Level `l`'s z of a texel, +INF outside the level or for sky.
    fn z_level(&self, l: usize, x: i64, y: i64) -> f64 {
        let lv = &self.levels[l];
        if x >= 0 && y >= 0 && (x as usize) < lv.w && (y as usize) < lv.h {
            lv.at(x, y)
        } else {
            f64::INFINITY
        }
    }

    /// The left, right, upper and lower neighbours' z on the grid of level `l` (the grid pixel
    /// (x, y) is the full-size pixel (x, y) * 2^l).
    fn neighbours(&self, l: usize, x: i64, y: i64) -> [f64; 4] {
        [self.z_level(l, x - 1, y), self.z_level(l, x + 1, y), self.z_level(l, x, y - 1), self.z_level(l, x, y + 1)]
    }

    /// Per axis the grid neighbour whose depth is closer to the pixel's; facing the camera (the
    /// view vector when no neighbour gives one). (x, y): the grid pixel of level `l`.
    fn depth_normal(&self, l: usize, x: i64, y: i64, p: DVec3, v: DVec3) -> DVec3 {
        let zn = self.neighbours(l, x, y);
        let nb = |k: usize, dx: i64, dy: i64| -> Option<DVec3> {
            zn[k].is_finite().then(|| self.position_at((((x + dx) << l) as f64) + 0.5, (((y + dy) << l) as f64) + 0.5, zn[k]))
        };
        let pick = |a: Option<DVec3>, b: Option<DVec3>| -> DVec3 {
            match (a, b) {
                (Some(a), Some(b)) if (a.z - p.z).abs() <= (b.z - p.z).abs() => p - a,
                (Some(a), None) => p - a,
                (_, Some(b)) => b - p,
                (None, None) => DVec3::ZERO,
            }
        };
        let dx = pick(nb(0, -1, 0), nb(1, 1, 0));
        let dy = pick(nb(2, 0, -1), nb(3, 0, 1));
        let n = dx.cross(dy);
        let l = n.length();
        if !(l > 0.0 && finite(n)) {
            return v;
        }
        let n = n / l;
        if n.dot(v) < 0.0 {
            -n
        } else {
            n
        }
    }

    /// A step's sample: the level its distance picks (0 below 16 pixels, one coarser per
    /// doubling), the texel of that level under the pixel, and the full-size pixel it holds.
    fn step_sample(&self, sx: i64, sy: i64, off: f64) -> (f64, f64, f64) {
        let level = if off < 16.0 {
            0
        } else if off < 32.0 {
            1
        } else if off < 64.0 {
            2
        } else {
            3
        };
        let (tx, ty) = (sx >> level, sy >> level);
        (((tx << level) as f64) + 0.5, ((ty << level) as f64) + 0.5, self.levels[level].at(tx, ty))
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

/// The AO of grid pixel (gx, gy) of level `l` (the full-size pixel (x, y) = (gx, gy) * 2^l),
/// before the distance fade.
fn pixel_ao(view: &View, l: usize, gx: i64, gy: i64, p: DVec3) -> f64 {
    let i = view.i;
    let g = &i.params;
    let (x, y) = (gx << l, gy << l);
    let v = if i.ortho { DVec3::new(0.0, 0.0, -1.0) } else { (-p).normalize() };
    let given = i.normals.and_then(|ns| {
        let t = ns[y as usize * i.width as usize + x as usize];
        let n = DVec3::from(i.normal_space.apply(i.decode.apply([t[0] as f64, t[1] as f64, t[2] as f64])));
        (n.length() > 1e-6 && finite(n)).then(|| n.normalize())
    });
    let n_px = given.unwrap_or_else(|| view.depth_normal(l, gx, gy, p, v));
    let mut sx = i.width as f64 * 0.5 / view.tan_h;
    let mut sy = i.height as f64 * 0.5 / view.tan_v;
    if !i.ortho {
        sx /= p.z;
        sy /= p.z;
    }
    let radius = g.radius as f64;
    if radius * sx.min(sy.abs()) < 1.0 {
        return 1.0;
    }
    let max_px = i.width.max(i.height) as f64;
    let thickness = g.thickness as f64;
    let (xi_slice, xi_step) = pixel_noise(gx as u32, gy as u32, g.frame);
    let (mut visible, mut open) = (0.0, 0.0);
    for k in 0..g.slices {
        let phi = (k as f64 + xi_slice) * PI / g.slices as f64;
        let dir = [phi.cos(), phi.sin()];
        let dv = [dir[0] / sx, -dir[1] / sy];
        let r_px = (radius / (dv[0] * dv[0] + dv[1] * dv[1]).sqrt()).min(max_px);
        let d = DVec3::new(dv[0], dv[1], 0.0).normalize();
        let along = d - v * d.dot(v);
        let axis = d.cross(v).normalize();
        let pn = n_px - axis * n_px.dot(axis);
        let len = pn.length();
        if len <= 1e-6 {
            continue;
        }
        let sign = if pn.dot(along) >= 0.0 { 1.0 } else { -1.0 };
        let n = sign * (pn.dot(v) / len).clamp(-1.0, 1.0).acos();
        let (lo, hi) = (n - FRAC_PI_2, n + FRAC_PI_2);
        let slice_open = cosine_arc(hi, n) - cosine_arc(lo, n);
        // The fraction of the half disc's cosine-weighted measure from lo to t: the bitmask's
        // sectors are equal in it.
        let unit = |t: f64| (cosine_arc(t.clamp(lo, hi), n) - cosine_arc(lo, n)) / slice_open;
        let mut horizon = [lo.cos(), hi.cos()]; // cosines, negative side then positive
        let mut occluded = [false; 32];
        for side in [-1i64, 1] {
            for j in 0..g.steps {
                let t = (j as f64 + xi_step) / g.steps as f64;
                let off = (t * r_px).max(1.0);
                let s = [
                    (x as f64 + 0.5 + side as f64 * off * dir[0]).floor() as i64,
                    (y as f64 + 0.5 + side as f64 * off * dir[1]).floor() as i64,
                ];
                if !view.inside(s[0], s[1]) {
                    break;
                }
                let (cx, cy, z) = view.step_sample(s[0], s[1], off);
                if !z.is_finite() {
                    continue;
                }
                let w = view.position_at(cx, cy, z) - p;
                let dist = w.length();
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
                let c = w.dot(v) / dist;
                if thickness > 0.0 {
                    if weight < 0.5 {
                        continue;
                    }
                    // The back face: the sample pushed away from the eye along the pixel's view
                    // direction by the thickness.
                    let wb = w - v * thickness;
                    let cb = wb.dot(v) / wb.length();
                    let tf = unit(side as f64 * c.clamp(-1.0, 1.0).acos());
                    let tb = unit(side as f64 * cb.clamp(-1.0, 1.0).acos());
                    let (u0, u1) = (tf.min(tb), tf.max(tb));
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
        let slice_visible = if thickness > 0.0 {
            slice_open * occluded.iter().filter(|&&o| !o).count() as f64 / 32.0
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

/// The denoiser's weight toward each neighbour (left, right, up, down): 1 while the neighbour
/// is on the pixel's surface (off by under 0.5 % of its z from the pixel and from the line
/// through the opposite neighbour), 0 from 1.5 %; 0 toward sky, outside the image and beyond
/// the discard distance.
fn edges(z: f64, zn: [f64; 4], discard: f64) -> [f64; 4] {
    let zn = zn.map(|n| if n > discard { f64::INFINITY } else { n });
    let d = zn.map(|n| n - z);
    let opposite = [1, 0, 3, 2];
    let mut e = [0.0; 4];
    for k in 0..4 {
        if zn[k].is_finite() {
            let dev = d[k].abs().min((d[k] + d[opposite[k]]).abs()) / z;
            e[k] = (1.5 - dev * 100.0).clamp(0.0, 1.0);
        }
    }
    e
}

/// Runs `f` on every pixel (signed coordinates), rows split among the machine's threads.
fn per_pixel(w: usize, h: usize, f: impl Fn(i64, i64) -> f64 + Sync) -> Vec<f64> {
    crate::testkit::per_pixel(w, h, |x, y| f(x as i64, y as i64))
}

/// The AO image GTAO writes (row-major, 1 = unoccluded), before the R8 quantisation: the
/// horizon pass, then m_DenoisePasses passes of the edge-aware 3x3 denoiser, on every pixel or
/// (m_GtaoResolution HALF) on the grid of pixels (2x, 2y), which level 1 holds, then the
/// depth-aware upsample.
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
    let (w, h) = (i.width as usize, i.height as usize);
    let mut view = View { i, tan_h, tan_v, levels: Vec::new() };
    let z: Vec<f64> = i.depth.iter().map(|&d| if view.is_sky(d) { f64::INFINITY } else { view.z(d) }).collect();
    view.levels.push(Level { w, h, z });
    for k in 1..LEVELS {
        let next = view.levels[k - 1].down();
        view.levels.push(next);
    }
    let discard = i.discard as f64;
    let fade = i.fade as f64;
    // The grid: level 0 (every pixel) or level 1 (HALF).
    let l = i.params.resolution.half(i.width, i.height) as usize;
    let (w, h) = (view.levels[l].w, view.levels[l].h);
    // Sky and pixels beyond the discard distance: 1, and no sample taken.
    let skipped = |x: i64, y: i64| {
        let z = view.levels[l].at(x, y);
        !z.is_finite() || z > discard
    };
    let mut ao = per_pixel(w, h, |x, y| {
        if skipped(x, y) {
            return 1.0;
        }
        let z = view.levels[l].at(x, y);
        let p = view.position_at(((x << l) as f64) + 0.5, ((y << l) as f64) + 0.5, z);
        let a = pixel_ao(&view, l, x, y, p);
        let t = ((z - fade) / (discard - fade)).clamp(0.0, 1.0);
        a + (1.0 - a) * t
    });
    let offsets = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)];
    for _ in 0..i.params.denoise {
        let src = ao.clone();
        ao = per_pixel(w, h, |x, y| {
            let at = |dx: i64, dy: i64| {
                let (qx, qy) = ((x + dx).clamp(0, w as i64 - 1), (y + dy).clamp(0, h as i64 - 1));
                src[qy as usize * w + qx as usize]
            };
            if skipped(x, y) {
                return at(0, 0);
            }
            let e = edges(view.levels[l].at(x, y), view.neighbours(l, x, y), discard);
            let (mut sum, mut wsum) = (at(0, 0), 1.0);
            for k in 0..4 {
                sum += e[k] * at(offsets[k].0, offsets[k].1);
                wsum += e[k];
            }
            for k in 0..4 {
                let (hz, vt) = (k & 1, 2 + (k >> 1));
                let wgt = 0.5 * e[hz] * e[vt];
                sum += wgt * at(offsets[hz].0 + offsets[vt].0, offsets[hz].1 + offsets[vt].1);
                wsum += wgt;
            }
            sum / wsum
        });
    }
    if l == 0 {
        return ao;
    }
    upsample(&view, &ao, discard)
}

/// The half-resolution grid's AO at every pixel: the bilinear weights of the grid pixels
/// around it (grid pixel (x, y) sits at full-size pixel (2x, 2y)), each divided by
/// (1e-3 + |its z - the pixel's z| / the pixel's z)²; sky and grid pixels beyond the discard
/// distance weigh nothing, and a pixel left with no weight (or itself skipped) is 1.
fn upsample(view: &View, grid: &[f64], discard: f64) -> Vec<f64> {
    let (full, half) = (&view.levels[0], &view.levels[1]);
    per_pixel(full.w, full.h, |x, y| {
        let z = full.at(x, y);
        if !z.is_finite() || z > discard {
            return 1.0;
        }
        let (mut sum, mut wsum) = (0.0, 0.0);
        for (ox, oy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let (gx, gy) = ((x >> 1) + ox, (y >> 1) + oy);
            let along = |o: i64, p: i64| if o == 1 { (p & 1) as f64 * 0.5 } else { 1.0 - (p & 1) as f64 * 0.5 };
            let wb = along(ox, x) * along(oy, y);
            let zg = view.z_level(1, gx, gy);
            if wb > 0.0 && zg.is_finite() && zg <= discard {
                let d = 1e-3 + (zg - z).abs() / z;
                let wgt = wb / (d * d);
                sum += wgt * grid[gy as usize * half.w + gx as usize];
                wsum += wgt;
            }
        }
        if wsum > 0.0 {
            sum / wsum
        } else {
            1.0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_arc_of_the_whole_hemisphere_is_one_facing_the_camera() {
        assert!((cosine_arc(FRAC_PI_2, 0.0) - cosine_arc(-FRAC_PI_2, 0.0) - 1.0).abs() < 1e-12);
        // Averaged over slices, len · (arc(n + π/2) − arc(n − π/2)) is 1 for any normal: the
        // projected-solid-angle normalisation that the ratio estimator leans on.
        let v = DVec3::new(0.0, 0.0, -1.0);
        let nrm = DVec3::new(0.4, -0.3, -0.8).normalize();
        let m = 4000;
        let mut sum = 0.0;
        for k in 0..m {
            let phi = (k as f64 + 0.5) * PI / m as f64;
            let d = DVec3::new(phi.cos(), phi.sin(), 0.0);
            let axis = d.cross(v).normalize();
            let pn = nrm - axis * nrm.dot(axis);
            let len = pn.length();
            let n = pn.dot(d).signum() * (pn.dot(v) / len).acos();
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
