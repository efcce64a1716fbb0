//! A deterministic fuzzer over the value fields of `AO_DESC` (everything but the handles and
//! `m_pOutputBlendState`), shared by `tests/fuzz.rs` (a bounded run) and `examples/fuzz.rs`
//! (long runs).
//!
//! Each iteration starts from `AO_GetDefaultDesc` with a valid size and moves one to six
//! fields (any layer's array element) towards edge values: NaN, ±Inf, ±0, denormals,
//! `f32::MAX`, tiny, negative, huge floats; enum raws in range, one past, below NONE,
//! `i32::MAX`/`u32::MAX`; sizes 0, 1, small, huge. Then, on one of two paths:
//!
//! - **validation only** (most iterations): the Rust validation the C entry points run,
//!   `Settings::from_desc` (desc → Settings / Config), followed by `Plan::new` on the Config
//!   (what `AO_Resize` builds from it, pure CPU), inside `catch_unwind`; a panic counts as
//!   `AO_RETURN_CODE_FAIL`.
//! - **the C ABI** (every `full_every`-th iteration): `AO_Resize` with the mutated desc on an
//!   embedded device (`m_pDevice` NULL at `AO_Initialize`). A valid size above 64×64 is
//!   replaced by a small one first on this path (a 16384² Resize would allocate gigabytes on
//!   lavapipe); invalid sizes are kept. When the Resize succeeds, on one in `render_every` of
//!   those, `AO_RenderHostMemory` on a random depth buffer (0, 1, just below 1, NaN, ±Inf,
//!   negative, > 1, uniform values, mixed per pixel) and, with the normal option, random unit
//!   normals; every output pixel must be finite and in [0, 1].
//!
//! Every code must be one of the defined `AO_RETURN_CODE` values, and none may be
//! `AO_RETURN_CODE_FAIL` (a caught panic); violations are collected in `Report::problems`
//! (the loop itself never panics on them).

use crate::ffi::api::{
    AO_GetDefaultDesc, AO_Initialize, AO_Release, AO_RenderHostMemory, AO_Resize,
};
use crate::ffi::desc::*;
use crate::plan::Plan;
use crate::settings::Settings;
use ash::vk;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Number of AO_RETURN_CODE values (0..=16).
pub const CODE_COUNT: usize = 17;

/// SplitMix64: small, deterministic, good enough to pick mutations.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: u32) -> u32 {
        ((self.next_u32() as u64 * n as u64) >> 32) as u32
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 / (1u32 << 24) as f32
    }
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len() as u32) as usize]
    }
}

/// Float edge values, and values near the field's default.
fn edge_f32(rng: &mut Rng, default: f32) -> f32 {
    const EDGES: [f32; 20] = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.0,
        -0.0,
        1.0e-45, // the smallest denormal
        -1.0e-45,
        1.1754942e-38, // the largest denormal
        f32::MIN_POSITIVE,
        f32::MAX,
        f32::MIN,
        f32::EPSILON,
        1.0e-30,
        -1.0,
        1.0,
        0.5,
        1.0e30,
        std::f32::consts::PI,
        std::f32::consts::FRAC_PI_2,
        -1.0e30,
    ];
    match rng.below(4) {
        0 | 1 => rng.pick(&EDGES),
        // Near the default: scaled by [0, 4), maybe negated.
        2 => default * rng.unit() * 4.0 * if rng.below(4) == 0 { -1.0 } else { 1.0 },
        // Bit patterns: any float, NaN payloads included.
        _ => f32::from_bits(rng.next_u32()),
    }
}

/// Signed enum raws: NONE (-1), in range, one past, below NONE, extremes, anything.
fn edge_i32(rng: &mut Rng, last: i32) -> i32 {
    match rng.below(6) {
        0..=2 => rng.below(last as u32 + 2) as i32 - 1, // -1..=last
        3 => rng.pick(&[last + 1, -2, i32::MAX, i32::MIN, 0x7fff_ffff]),
        4 => last + 1 + rng.below(8) as i32,
        _ => rng.next_u32() as i32,
    }
}

/// Unsigned enum raws: in range, one past, extremes, anything.
fn edge_u32(rng: &mut Rng, last: u32) -> u32 {
    match rng.below(6) {
        0..=2 => rng.below(last + 1),
        3 => rng.pick(&[last + 1, u32::MAX, 0x7fff_ffff, 0x8000_0000]),
        4 => last + 1 + rng.below(8),
        _ => rng.next_u32(),
    }
}

fn edge_size(rng: &mut Rng) -> u32 {
    match rng.below(8) {
        0 => 0,
        1 => 1,
        2 | 3 => 1 + rng.below(64),
        4 => 1 + rng.below(4096),
        5 => rng.pick(&[
            16383,
            16384,
            16385,
            32768,
            65536,
            1 << 31,
            u32::MAX - 1,
            u32::MAX,
        ]),
        6 => 2 + rng.below(8) * 8,
        _ => rng.next_u32(),
    }
}

/// How many mutable fields `mutate` chooses from.
const FIELDS: u32 = 24;

/// Moves one to six value fields of `d` towards edge values.
pub fn mutate(d: &mut AO_DESC, rng: &mut Rng) {
    let def = crate::settings::default_desc();
    let n = 1 + rng.below(6);
    for _ in 0..n {
        let l = rng.below(AO_LAYER_COUNT as u32) as usize;
        match rng.below(FIELDS) {
            0 => d.m_SrvSize.x = edge_size(rng),
            1 => d.m_SrvSize.y = edge_size(rng),
            2 => match rng.below(4) {
                0 => d.m_Camera.m_Fov = edge_f32(rng, def.m_Camera.m_Fov),
                1 => d.m_Camera.m_Aspect = edge_f32(rng, def.m_Camera.m_Aspect),
                2 => d.m_Camera.m_NearPlane = edge_f32(rng, def.m_Camera.m_NearPlane),
                _ => d.m_Camera.m_FarPlane = edge_f32(rng, def.m_Camera.m_FarPlane),
            },
            3 => match rng.below(5) {
                0 => d.m_NormalOption = edge_u32(rng, 1),
                1 => d.m_NormalDecode = edge_u32(rng, 2),
                2 => d.m_FovMode = edge_u32(rng, 1),
                3 => d.m_UpsampleMode = edge_u32(rng, 1),
                _ => d.m_OutputChannelsFlag = edge_u32(rng, 15),
            },
            4 => {
                d.m_RtvOutputFormat = match rng.below(4) {
                    0 => vk::Format::UNDEFINED,
                    1 => rng.pick(&crate::passes::output::OUTPUT_FORMATS),
                    2 => rng.pick(&[
                        vk::Format::R8G8_UNORM,
                        vk::Format::D32_SFLOAT,
                        vk::Format::BC1_RGB_UNORM_BLOCK,
                    ]),
                    _ => vk::Format::from_raw(rng.next_u32() as i32),
                }
            }
            5 => d.m_EnableCapture = rng.below(8) == 0,
            6 => d.m_LayerProcess[l] = edge_i32(rng, 3),
            7 => d.m_SampleCount[l] = edge_u32(rng, 3),
            8 => d.m_TapType[l] = edge_u32(rng, 2),
            9 => d.m_RejectRadius[l] = edge_f32(rng, def.m_RejectRadius[l]),
            10 => d.m_AcceptRadius[l] = edge_f32(rng, def.m_AcceptRadius[l]),
            11 => d.m_RecipFadeOutDist[l] = edge_f32(rng, def.m_RecipFadeOutDist[l]),
            12 => d.m_LinearIntensity[l] = edge_f32(rng, def.m_LinearIntensity[l]),
            13 => d.m_NormalScale[l] = edge_f32(rng, def.m_NormalScale[l]),
            14 => d.m_ViewDistanceDiscard[l] = edge_f32(rng, def.m_ViewDistanceDiscard[l]),
            15 => d.m_ViewDistanceFade[l] = edge_f32(rng, def.m_ViewDistanceFade[l]),
            16 => d.m_PowIntensity[l] = edge_f32(rng, def.m_PowIntensity[l]),
            17 => d.m_BilateralBlurRadius[l] = edge_i32(rng, 3),
            18 => d.m_MultiResLayerScale[l] = edge_f32(rng, def.m_MultiResLayerScale[l]),
            // GTAO: the technique and its grid, its lengths and factors, its counts.
            20 => match rng.below(2) {
                0 => d.m_Technique = edge_u32(rng, 1),
                _ => d.m_GtaoResolution = edge_u32(rng, 2),
            },
            21 => match rng.below(5) {
                0 => d.m_WorldRadius = edge_f32(rng, def.m_WorldRadius),
                1 => d.m_Thickness = edge_f32(rng, 0.25),
                2 => d.m_FalloffRange = edge_f32(rng, 0.5),
                3 => d.m_GtaoIntensity = edge_f32(rng, def.m_GtaoIntensity),
                _ => d.m_GtaoPower = edge_f32(rng, def.m_GtaoPower),
            },
            22 => match rng.below(4) {
                0 => d.m_SliceCount = edge_u32(rng, 16),
                1 => d.m_StepsPerSlice = edge_u32(rng, 32),
                2 => d.m_DenoisePasses = edge_u32(rng, 3),
                _ => d.m_FrameIndex = rng.next_u32(),
            },
            19 => d.m_DepthUpsampleThreshold[l] = edge_f32(rng, def.m_DepthUpsampleThreshold[l]),
            _ => d.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_GTAO as u32,
        }
    }
}

/// A depth value for the host path: an edge (the planes, just below far, NaN and infinities,
/// out of range, denormal, grazing far) or a plausible one.
fn edge_depth(rng: &mut Rng) -> f32 {
    match rng.below(10) {
        0 => 0.0,
        1 => 1.0,
        2 => 0.99999994, // just below 1
        3 => rng.pick(&[f32::NAN, f32::INFINITY, f32::NEG_INFINITY]),
        4 => rng.pick(&[-0.5, -0.0, -f32::MAX, 1.5, 2.0, f32::MAX, 1.0e-45]),
        5 => 1.0 - rng.unit() * 1.0e-3,
        _ => rng.unit(),
    }
}

/// What a run saw.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub iterations: u64,
    /// Codes per AO_RETURN_CODE value, over both paths.
    pub counts: [u64; CODE_COUNT],
    /// Iterations that went through the C ABI (AO_Resize).
    pub abi_calls: u64,
    /// AO_RenderHostMemory calls, and those that returned SUCCESS.
    pub renders: u64,
    pub renders_ok: u64,
    /// Violations: a code outside AO_RETURN_CODE, FAIL (a caught panic), or an output pixel
    /// that is not finite or not in [0, 1]. At most 20 are kept, `problem_count` counts all.
    pub problems: Vec<String>,
    pub problem_count: u64,
}

impl Report {
    fn count(&mut self, code: AO_RETURN_CODE, what: impl FnOnce() -> String) {
        let c = code as u32 as usize;
        if c < CODE_COUNT {
            self.counts[c] += 1;
        }
        if c >= CODE_COUNT || code == AO_RETURN_CODE::AO_RETURN_CODE_FAIL {
            self.problem(what());
        }
    }
    fn problem(&mut self, s: String) {
        self.problem_count += 1;
        if self.problems.len() < 20 {
            self.problems.push(s);
        }
    }
}

/// How a run is shaped.
#[derive(Clone, Copy, Debug)]
pub struct FuzzConfig {
    pub iterations: u64,
    pub seed: u64,
    /// Every n-th iteration goes through AO_Resize (the C ABI); the others through
    /// Settings::from_desc + Plan::new.
    pub full_every: u64,
    /// One in n successful AO_Resize calls is followed by an AO_RenderHostMemory.
    pub render_every: u32,
    /// Largest size rendered (both dimensions).
    pub max_render: u32,
}

impl FuzzConfig {
    pub fn new(iterations: u64, seed: u64) -> FuzzConfig {
        FuzzConfig {
            iterations,
            seed,
            full_every: 50,
            render_every: 2,
            max_render: 64,
        }
    }
}

/// The validation path alone: the code AO_Resize's validation gives for `d` (before it touches
/// the device), with a panic turned into FAIL.
pub fn validate(d: &AO_DESC) -> AO_RETURN_CODE {
    let r = catch_unwind(AssertUnwindSafe(|| {
        Settings::from_desc(d).map(|s| Plan::new(&s.config).layers.len())
    }));
    match r {
        Ok(Ok(_)) => AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS,
        Ok(Err(e)) => e.code,
        Err(_) => AO_RETURN_CODE::AO_RETURN_CODE_FAIL,
    }
}

fn describe(d: &AO_DESC) -> String {
    format!(
        "size {}x{} cam {:?}/{:?}/{:?}/{:?} normal {} decode {} fov {} up {} mask {} fmt {:?} capture {} layers {:?} samples {:?} taps {:?} reject {:?} accept {:?} recip {:?} lin {:?} nscale {:?} discard {:?} fade {:?} pow {:?} blur {:?} scale {:?} thr {:?}",
        d.m_SrvSize.x,
        d.m_SrvSize.y,
        d.m_Camera.m_Fov,
        d.m_Camera.m_Aspect,
        d.m_Camera.m_NearPlane,
        d.m_Camera.m_FarPlane,
        d.m_NormalOption,
        d.m_NormalDecode,
        d.m_FovMode,
        d.m_UpsampleMode,
        d.m_OutputChannelsFlag,
        d.m_RtvOutputFormat,
        d.m_EnableCapture,
        d.m_LayerProcess,
        d.m_SampleCount,
        d.m_TapType,
        d.m_RejectRadius,
        d.m_AcceptRadius,
        d.m_RecipFadeOutDist,
        d.m_LinearIntensity,
        d.m_NormalScale,
        d.m_ViewDistanceDiscard,
        d.m_ViewDistanceFade,
        d.m_PowIntensity,
        d.m_BilateralBlurRadius,
        d.m_MultiResLayerScale,
        d.m_DepthUpsampleThreshold,
    )
}

/// Runs the fuzzer on an embedded device of its own (initialised and released here). Err only
/// when the device cannot be set up.
pub fn run(cfg: &FuzzConfig) -> Result<Report, String> {
    let mut base = crate::settings::default_desc();
    if AO_GetDefaultDesc(&mut base) != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
        return Err("AO_GetDefaultDesc failed".into());
    }
    base.m_pDevice = vk::Device::null();
    let code = AO_Initialize(&mut base);
    if code != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
        return Err(format!(
            "AO_Initialize on the embedded device: {}",
            crate::ffi::api::code_name(code)
        ));
    }
    let mut rng = Rng::new(cfg.seed);
    let mut report = Report::default();
    let mut depth = Vec::new();
    let mut normals = Vec::new();
    let mut ao = Vec::new();
    for i in 0..cfg.iterations {
        // The handles and the context of `base` in a fresh desc: the entry points called with
        // it only read it (AO_Release is called on `base` alone).
        let mut d = crate::settings::default_desc();
        d.m_pInstance = base.m_pInstance;
        d.m_pPhysicalDevice = base.m_pPhysicalDevice;
        d.m_pDevice = base.m_pDevice;
        d.m_pQueue = base.m_pQueue;
        d.m_QueueFamilyIndex = base.m_QueueFamilyIndex;
        d.m_pOpaque = base.m_pOpaque;
        d.m_SrvSize = AO_UINT2 {
            x: 1 + rng.below(48),
            y: 1 + rng.below(48),
        };
        mutate(&mut d, &mut rng);
        report.iterations += 1;
        if cfg.full_every == 0 || i % cfg.full_every != 0 {
            let code = validate(&d);
            report.count(code, || {
                format!("iteration {i} (validation): {code:?} for {}", describe(&d))
            });
            continue;
        }
        // The C ABI path. Large valid sizes would allocate large images: keep them small.
        let (w, h) = (d.m_SrvSize.x, d.m_SrvSize.y);
        if w > 0 && h > 0 && w <= 16384 && h <= 16384 && (w > cfg.max_render || h > cfg.max_render)
        {
            d.m_SrvSize = AO_UINT2 {
                x: 1 + w % cfg.max_render,
                y: 1 + h % cfg.max_render,
            };
        }
        report.abi_calls += 1;
        let code = AO_Resize(&d);
        report.count(code, || {
            format!("iteration {i} (AO_Resize): {code:?} for {}", describe(&d))
        });
        if code != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS || rng.below(cfg.render_every.max(1)) != 0
        {
            continue;
        }
        let (w, h) = (d.m_SrvSize.x as usize, d.m_SrvSize.y as usize);
        if w as u32 > cfg.max_render || h as u32 > cfg.max_render {
            continue;
        }
        let texels = w * h;
        depth.clear();
        depth.extend((0..texels).map(|_| edge_depth(&mut rng)));
        let with_normals =
            d.m_NormalOption == AO_NORMAL_OPTION::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV as u32;
        normals.clear();
        if with_normals {
            for _ in 0..texels {
                let (x, y, z) = (
                    rng.unit() * 2.0 - 1.0,
                    rng.unit() * 2.0 - 1.0,
                    rng.unit() * 2.0 - 1.0,
                );
                let len = (x * x + y * y + z * z).sqrt().max(1e-3);
                normals.extend_from_slice(&[x / len, y / len, z / len, 1.0]);
            }
        }
        ao.clear();
        ao.resize(texels, -7.0);
        report.renders += 1;
        let np = if with_normals {
            normals.as_ptr()
        } else {
            std::ptr::null()
        };
        // m_EnableCapture writes files (src/capture.rs; tested on its own): not from the fuzzer.
        d.m_EnableCapture = false;
        let code = AO_RenderHostMemory(&d, depth.as_ptr(), np, ao.as_mut_ptr());
        report.count(code, || {
            format!(
                "iteration {i} (AO_RenderHostMemory): {code:?} for {}",
                describe(&d)
            )
        });
        if code == AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
            report.renders_ok += 1;
            if let Some((p, v)) = ao
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && (0.0..=1.0).contains(*v)))
            {
                report.problem(format!(
                    "iteration {i}: AO_RenderHostMemory wrote {v} at pixel {p} (depth there {}) for {}",
                    depth[p],
                    describe(&d)
                ));
            }
        }
    }
    let code = AO_Release(&mut base);
    if code != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
        report.problem(format!("AO_Release: {code:?}"));
    }
    Ok(report)
}

/// The counts as lines `AO_RETURN_CODE_X: n` (codes seen only).
pub fn format_counts(r: &Report) -> String {
    let mut s = String::new();
    for (c, &n) in r.counts.iter().enumerate() {
        if n > 0 {
            // SAFETY: AO_GetReturnCodeString returns a static NUL-terminated string for any value.
            let name = unsafe {
                std::ffi::CStr::from_ptr(crate::ffi::api::AO_GetReturnCodeString(c as u32))
            };
            s.push_str(&format!("{}: {n}\n", name.to_string_lossy()));
        }
    }
    s
}
