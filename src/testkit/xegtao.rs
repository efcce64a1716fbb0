//! An XeGTAO-style GTAO, the benchmark's stand-in for "the widely used GTAO implementation" an
//! engine programmer would pick instead of this library: Intel XeGTAO's algorithm at its High
//! preset (3 slices × 3 steps a side, one denoiser pass, fp32 depths) with its default constants
//! (Radius = the scene's R, RadiusMultiplier 1.457, FalloffRange 0.615, SampleDistributionPower
//! 2, FinalValuePower 2.2, DepthMIPSamplingOffset 3.30, five depth levels, the Hilbert-R2 noise
//! of frame 0). Written from its published algorithm, formulas and defaults, not from its code
//! (docs/quality.md); `benches/shaders/bench_xegtao.comp`, never embedded in the library, and
//! the same algorithm on the CPU in [`xegtao_ref`](mod@crate::testkit::xegtao_ref).
//!
//! A frame is seven dispatches on a [`Baseline`]: the five depth levels (one each), the main pass
//! (edges and the 8-bit working term) and the denoiser, each timed with GPU timestamps.

use crate::error::AoResult;
use crate::hdao::{CameraConstants, FovMode};
use crate::passes::kernel::{push_bytes, Binding, Res};
use crate::testkit::baseline::{err, Baseline, Step, OUT};
use crate::testkit::scenes::Scene;
use ash::vk;

const MAIN_SPV: &[u8] = include_bytes!("../../benches/shaders/bench_xegtao_comp.spv");
const PREFILTER_SPV: &[u8] = include_bytes!("../../benches/shaders/bench_xegtao_prefilter_comp.spv");
const DENOISE_SPV: &[u8] = include_bytes!("../../benches/shaders/bench_xegtao_denoise_comp.spv");

/// The depth levels (XeGTAO's MIP count).
pub const LEVELS: usize = 5;
/// The shaders' workgroup size (every pass).
const GROUP: u32 = 8;
/// The kernels' indices on the baseline.
const PREFILTER: usize = 0;
const MAIN: usize = 1;
const DENOISE: usize = 2;

crate::push_constants! {
    /// bench_xegtao.comp's push block (every pass).
    pub struct XeGtaoPush {
        pub size: [u32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub tan_h: f32,
        pub tan_v: f32,
        pub radius: f32,
        pub level: u32,
    }
}

/// The size of each depth level: halved (integer division, at least 1) from the image's.
pub fn level_sizes(width: u32, height: u32) -> [[u32; 2]; LEVELS] {
    let mut s = [[width, height]; LEVELS];
    for k in 1..LEVELS {
        s[k] = [(s[k - 1][0] / 2).max(1), (s[k - 1][1] / 2).max(1)];
    }
    s
}

/// The baseline's device objects for one image size.
pub struct XeGtaoRunner {
    base: Baseline,
    set: vk::DescriptorSet,
}

impl XeGtaoRunner {
    /// Everything for `width` × `height`; the scene comes with [`XeGtaoRunner::load`].
    pub fn new(width: u32, height: u32) -> Result<XeGtaoRunner, String> {
        Self::create(width, height).map_err(err)
    }

    fn create(width: u32, height: u32) -> AoResult<XeGtaoRunner> {
        let mut base = Baseline::new(width, height)?;
        let push = std::mem::size_of::<XeGtaoPush>() as u32;
        // Every pass has the same own set: levels, edges, working term, output.
        let bindings = [Binding::Buffer, Binding::Buffer, Binding::Buffer, Binding::Storage];
        let kernels = [
            base.add_kernel("xegtao prefilter", PREFILTER_SPV, &bindings, push)?,
            base.add_kernel("xegtao main", MAIN_SPV, &bindings, push)?,
            base.add_kernel("xegtao denoise", DENOISE_SPV, &bindings, push)?,
        ];
        debug_assert_eq!(kernels, [PREFILTER, MAIN, DENOISE]);
        let texels: u64 = level_sizes(width, height).iter().map(|s| s[0] as u64 * s[1] as u64).sum();
        let pixels = width as u64 * height as u64;
        let levels = base.add_buffer(4 * texels)?;
        let edges = base.add_buffer(4 * pixels)?;
        let raw = base.add_buffer(4 * pixels)?;
        let res = [
            Res::Buffer(base.buffers[levels].buffer),
            Res::Buffer(base.buffers[edges].buffer),
            Res::Buffer(base.buffers[raw].buffer),
            Res::View(base.images[OUT].view),
        ];
        // One set serves all three kernels: their own set layouts are identical.
        let set = base.set(MAIN, &res)?;
        Ok(XeGtaoRunner { base, set })
    }

    pub fn device_name(&self) -> String {
        self.base.device_name()
    }

    /// Uploads `scene`'s depth and normals (view space) and sets XeGTAO's Radius to `radius`
    /// (the ground truth's R) with the exact projection.
    pub fn load(&mut self, scene: &Scene, radius: f32) -> Result<(), String> {
        self.base.load(scene)?;
        let cam = CameraConstants::new(&scene.camera, FovMode::Exact);
        let push = |level: u32| {
            let p = XeGtaoPush {
                size: [scene.width, scene.height],
                q: cam.q,
                q_times_near: cam.q_times_near,
                tan_h: cam.tan_half_fov_h,
                tan_v: cam.tan_half_fov_v,
                radius,
                level,
            };
            push_bytes(&p).to_vec()
        };
        let groups = |s: [u32; 2]| [s[0].div_ceil(GROUP), s[1].div_ceil(GROUP)];
        let mut steps: Vec<Step> =
            level_sizes(scene.width, scene.height).iter().enumerate().map(|(k, &s)| Step { kernel: PREFILTER, set: self.set, push: push(k as u32), groups: groups(s) }).collect();
        let full = groups([scene.width, scene.height]);
        steps.push(Step { kernel: MAIN, set: self.set, push: push(0), groups: full });
        steps.push(Step { kernel: DENOISE, set: self.set, push: push(0), groups: full });
        self.base.steps = steps;
        Ok(())
    }

    /// One frame of the loaded scene: the AO (row-major, 1 = open, on XeGTAO's 8-bit grid) and
    /// the GPU time of all passes (ms).
    pub fn render(&mut self) -> Result<(Vec<f32>, f64), String> {
        self.base.render()
    }

    /// One frame without the read-back: the GPU time (ms) of the depth pre-filter, the main pass
    /// and the denoiser.
    pub fn time(&mut self) -> Result<[f64; 3], String> {
        let t = self.base.time()?;
        let (pre, main, all) = (t[LEVELS - 1], t[LEVELS], t[LEVELS + 1]);
        Ok([pre, main - pre, all - main])
    }
}
