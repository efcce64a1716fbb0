//! A tutorial-style hemisphere SSAO, the baseline of the trade-off benchmark (what an engine
//! programmer writes from the common tutorials instead of using a library): 64 normal-oriented
//! samples of a hemisphere kernel scaled toward its centre, a 4×4 tiled rotation noise, the range
//! check, then a 4×4 box blur (`benches/shaders/bench_ssao.comp`, never embedded in the library).
//! It runs on a [`Baseline`] (its own embedded device, from host memory), and its two passes are
//! timed with GPU timestamps.

use crate::error::AoResult;
use crate::hdao::{CameraConstants, FovMode};
use crate::passes::kernel::{Binding, Res};
use crate::testkit::baseline::{err, Baseline, Step, OUT};
use crate::testkit::scenes::Scene;
use ash::vk;
use glam::DVec3;

const SSAO_SPV: &[u8] = include_bytes!("../../benches/shaders/bench_ssao_comp.spv");
const BLUR_SPV: &[u8] = include_bytes!("../../benches/shaders/bench_ssao_blur_comp.spv");

/// Samples of the hemisphere kernel and cells of the rotation noise (4×4).
pub const SAMPLES: usize = 64;
pub const NOISE: usize = 16;
/// The tutorial's bias relative to its radius (0.025 at a radius of 0.5).
pub const BIAS_PER_RADIUS: f32 = 0.05;
/// The shaders' workgroup size (both passes).
const GROUP: u32 = 8;
/// The kernels' indices on the baseline, and their steps' in a frame.
const SSAO: usize = 0;
const BLUR: usize = 1;

crate::push_constants! {
    /// bench_ssao.comp's push block (both passes).
    pub struct SsaoPush {
        pub size: [u32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub tan_h: f32,
        pub tan_v: f32,
        pub radius: f32,
        pub bias: f32,
    }
}

/// splitmix64 as uniform numbers in [0, 1): the kernel and the noise are the same every run.
struct Uniform(u64);

impl Uniform {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The tutorial's kernel: directions in the +z half of the cube, normalised, times a random
/// length, times a scale that grows with the index as lerp(0.1, 1, (i / 64)²) so that more
/// samples lie near the centre; then its noise: random xy rotation vectors (z = 0).
pub fn kernel() -> ([[f32; 4]; SAMPLES], [[f32; 4]; NOISE]) {
    let mut u = Uniform(0x55A0);
    let mut samples = [[0.0f32; 4]; SAMPLES];
    for (i, s) in samples.iter_mut().enumerate() {
        let v = [u.next() * 2.0 - 1.0, u.next() * 2.0 - 1.0, u.next()];
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-6);
        let t = i as f32 / SAMPLES as f32;
        let scale = u.next() * (0.1 + 0.9 * t * t);
        *s = [v[0] / len * scale, v[1] / len * scale, v[2] / len * scale, 0.0];
    }
    let mut noise = [[0.0f32; 4]; NOISE];
    for n in noise.iter_mut() {
        *n = [u.next() * 2.0 - 1.0, u.next() * 2.0 - 1.0, 0.0, 0.0];
    }
    (samples, noise)
}

/// The SSAO's device objects for one image size: its two kernels on a [`Baseline`].
pub struct SsaoRunner {
    base: Baseline,
    ssao_set: vk::DescriptorSet,
    blur_set: vk::DescriptorSet,
}

impl SsaoRunner {
    /// Everything for `width` × `height`; the scene comes with [`SsaoRunner::load`].
    pub fn new(width: u32, height: u32) -> Result<SsaoRunner, String> {
        Self::create(width, height).map_err(err)
    }

    fn create(width: u32, height: u32) -> AoResult<SsaoRunner> {
        let mut base = Baseline::new(width, height)?;
        let push = std::mem::size_of::<SsaoPush>() as u32;
        let ssao = base.add_kernel("ssao", SSAO_SPV, &[Binding::Storage, Binding::Buffer], push)?;
        let blur = base.add_kernel("ssao blur", BLUR_SPV, &[Binding::Storage, Binding::Storage], push)?;
        debug_assert_eq!((ssao, blur), (SSAO, BLUR));
        let (samples, noise) = kernel();
        let words: Vec<f32> = samples.iter().chain(noise.iter()).flatten().copied().collect();
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_ne_bytes()).collect();
        let kernel_buf = base.add_host_buffer(&bytes)?;
        let raw = base.add_image()?;
        let (raw, out) = (base.images[raw].view, base.images[OUT].view);
        let ssao_set = base.set(SSAO, &[Res::View(raw), Res::Buffer(base.host[kernel_buf].buffer)])?;
        let blur_set = base.set(BLUR, &[Res::View(raw), Res::View(out)])?;
        Ok(SsaoRunner { base, ssao_set, blur_set })
    }

    pub fn device_name(&self) -> String {
        self.base.device_name()
    }

    /// Uploads `scene`'s depth and normals (raw signed, view space) and sets the radius (the
    /// ground truth's R) with the exact projection; the bias is the tutorial's, relative to it.
    pub fn load(&mut self, scene: &Scene, radius: f32) -> Result<(), String> {
        self.base.load(scene)?;
        let cam = CameraConstants::new(&scene.camera, FovMode::Exact);
        let push = SsaoPush {
            size: [scene.width, scene.height],
            q: cam.q,
            q_times_near: cam.q_times_near,
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            radius,
            bias: BIAS_PER_RADIUS * radius,
        };
        let push = crate::passes::kernel::push_bytes(&push).to_vec();
        let groups = [scene.width.div_ceil(GROUP), scene.height.div_ceil(GROUP)];
        self.base.steps = vec![
            Step { kernel: SSAO, set: self.ssao_set, push: push.clone(), groups },
            Step { kernel: BLUR, set: self.blur_set, push, groups },
        ];
        Ok(())
    }

    /// One frame of the loaded scene: the blurred AO (row-major, 1 = open) and the GPU time of
    /// both passes (ms).
    pub fn render(&mut self) -> Result<(Vec<f32>, f64), String> {
        self.base.render()
    }

    /// One frame without the read-back: the GPU time of both passes and of the SSAO pass (ms).
    pub fn time(&mut self) -> Result<(f64, f64), String> {
        let t = self.base.time()?;
        Ok((t[BLUR], t[SSAO]))
    }
}

/// The two passes on the CPU in f64, written from the description above (not from the
/// shader): what the GPU output is compared with.
pub fn reference(scene: &Scene, radius: f32) -> Vec<f32> {
    let (w, h) = (scene.width as i64, scene.height as i64);
    let cam = CameraConstants::new(&scene.camera, FovMode::Exact);
    let (tan_h, tan_v) = (cam.tan_half_fov_h as f64, cam.tan_half_fov_v as f64);
    let z_of = |d: f32| cam.q_times_near as f64 / (cam.q as f64 - d.min(1.0) as f64);
    let depth = |x: i64, y: i64| scene.depth[(y * w + x) as usize];
    let (samples, noise) = kernel();
    let (r, bias) = (radius as f64, (BIAS_PER_RADIUS * radius) as f64);
    let mut raw = vec![1.0f64; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let d = depth(x, y);
            if !(d < 1.0) {
                continue;
            }
            let z = z_of(d);
            let ndc = [(x as f64 + 0.5) * 2.0 / w as f64 - 1.0, (y as f64 + 0.5) * 2.0 / h as f64 - 1.0];
            let p = DVec3::new(ndc[0] * tan_h * z, -ndc[1] * tan_v * z, z);
            let nv = scene.normals[(y * w + x) as usize];
            let n = DVec3::new(nv[0] as f64, nv[1] as f64, nv[2] as f64).normalize();
            let rv = noise[((x & 3) + 4 * (y & 3)) as usize];
            let rv = DVec3::new(rv[0] as f64, rv[1] as f64, 0.0);
            let t = (rv - n * rv.dot(n)).normalize();
            let b = n.cross(t);
            let mut occ = 0.0;
            for k in &samples {
                let s = p + (t * k[0] as f64 + b * k[1] as f64 + n * k[2] as f64) * r;
                if s.z <= 0.0 {
                    continue;
                }
                let sx = ((s.x / (s.z * tan_h) * 0.5 + 0.5) * w as f64).floor() as i64;
                let sy = ((-s.y / (s.z * tan_v) * 0.5 + 0.5) * h as f64).floor() as i64;
                if sx < 0 || sy < 0 || sx >= w || sy >= h {
                    continue;
                }
                let scene_z = z_of(depth(sx, sy));
                let e = (r / (p.z - scene_z).abs()).clamp(0.0, 1.0);
                let range = e * e * (3.0 - 2.0 * e);
                if scene_z <= s.z - bias {
                    occ += range;
                }
            }
            raw[(y * w + x) as usize] = 1.0 - occ / SAMPLES as f64;
        }
    }
    let mut out = vec![0.0f32; raw.len()];
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0.0;
            for dy in -2..2 {
                for dx in -2..2 {
                    sum += raw[((y + dy).clamp(0, h - 1) * w + (x + dx).clamp(0, w - 1)) as usize];
                }
            }
            out[(y * w + x) as usize] = (sum / 16.0) as f32;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kernel_is_a_hemisphere_denser_near_its_centre() {
        let (samples, noise) = kernel();
        assert!(samples.iter().all(|s| s[2] >= 0.0 && (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt() <= 1.0));
        let len = |s: &[f32; 4]| (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        // The scale lerp(0.1, 1, t²) times a length in [0, 1): the first quarter lies within 0.16.
        assert!(samples[..16].iter().all(|s| len(s) <= 0.1 + 0.9 / 16.0 + 1e-6));
        let mean = |r: &[[f32; 4]]| r.iter().map(len).sum::<f32>() / r.len() as f32;
        assert!(mean(&samples[..32]) < 0.5 * mean(&samples[32..]));
        assert!(noise.iter().all(|n| n[2] == 0.0 && n[0].abs() <= 1.0 && n[1].abs() <= 1.0));
        assert_eq!(kernel(), (samples, noise), "deterministic");
    }
}
