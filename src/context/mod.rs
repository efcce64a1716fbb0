//! The library's context: owns the Vulkan side. Initialize creates what does not depend on the
//! size (the kernels: layouts and modules, no pipelines; the output pass); Resize turns the
//! Settings' Config into a Plan and builds what differs from the last one beside it
//! (`resize`); Render records the passes the Resize built (`record`).

pub mod calibrate;
mod host;
mod input;
mod patterns;
mod record;
mod resize;
#[cfg(feature = "testkit")]
mod hooks;
#[cfg(feature = "testkit")]
mod readback;

use crate::error::{AoError, AoResult};
use crate::ffi::desc::AO_RETURN_CODE;
use crate::passes::kernel::Kernels;
use crate::passes::output::{BlendKey, OutputKey, OutputPass, OUTPUT_FORMATS};
use crate::passes::{Handles, ImageHandle, LayerHandles, Pass};
use crate::plan::Plan;
use crate::settings::{Config, Settings};
use crate::vk::device::Gpu;
use crate::vk::pipeline;
use crate::vk::resources::{Buffer, HostBuffer, Image};
use ash::vk;

pub use crate::passes::{Frame, Target};
pub use host::HostBuffers;
pub(crate) use host::HostPath;
#[cfg(feature = "testkit")]
pub use readback::Stages;
pub use record::STAGE_LABELS;
pub(crate) use record::timings_from;
pub use resize::ResizeReport;

/// Timestamp slots (frames) kept for AO_GetTimings.
const TIMESTAMP_FRAMES: u32 = 8;
/// start, after pre-process, AO, upsample, layer blurs, combine, combined blur, output.
const QUERIES_PER_FRAME: u32 = 8;

/// Which intermediate an image holds (see `Context::read_stages`).
#[cfg(feature = "testkit")]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageKind {
    /// A layer's pre-processed slices: [z, x, y, z'] per texel (depth only: [z, 0, 0, 0]),
    /// slice-major (slice · slice_w · slice_h + y · slice_w + x).
    Preprocessed,
    /// A layer's AO at its scaled size.
    Scaled,
    /// A layer's AO at full size (after its own blur, if any).
    Full,
    /// The combined AO (after the combined blur, if any).
    Combined,
    /// The last blur's horizontal pass.
    BlurScratch,
}

/// One active layer's images and tile buffer.
struct LayerRes {
    /// Pre-processed slices (2D array, F² layers), for a scaled layer.
    pre: Option<Image>,
    /// The AO at the scaled size (scale < 1).
    scaled: Option<Image>,
    /// The AO at full size (the AO pass writes here at scale 1; the upsample otherwise).
    full: Image,
    /// The tile classification's output: the AO pass's indirect arguments and tile list.
    tiles: Buffer,
    /// GTAO's own images and buffer (None for HDAO).
    gtao: Option<GtaoRes>,
}

/// GTAO's buffers: the depth pre-filter levels, the denoiser's edges and its two AO buffers.
struct GtaoRes {
    z: Buffer,
    edges: Buffer,
    ao: [Buffer; 2],
}

impl GtaoRes {
    fn destroy(self, gpu: &Gpu) {
        for mut b in [self.z, self.edges].into_iter().chain(self.ao) {
            b.destroy(gpu);
        }
    }
}

fn handle(i: &Image) -> ImageHandle {
    ImageHandle { image: i.image, view: i.view }
}

impl LayerRes {
    fn handles(&self) -> LayerHandles {
        let gtao =
            self.gtao.as_ref().map(|g| crate::passes::GtaoHandles { z: g.z.buffer, edges: g.edges.buffer, ao: g.ao.each_ref().map(|b| b.buffer) });
        LayerHandles {
            pre: self.pre.as_ref().map(handle),
            scaled: self.scaled.as_ref().map(handle),
            full: handle(&self.full),
            tiles: self.tiles.buffer,
            gtao,
        }
    }

    fn destroy(mut self, gpu: &Gpu) {
        self.pre.iter_mut().for_each(|i| i.destroy(gpu));
        self.scaled.iter_mut().for_each(|i| i.destroy(gpu));
        self.full.destroy(gpu);
        self.tiles.destroy(gpu);
        if let Some(g) = self.gtao {
            g.destroy(gpu);
        }
    }
}

/// What a Resize built for a Plan: its images, its descriptor sets (one pool) and its passes.
struct Built {
    plan: Plan,
    layers: Vec<LayerRes>,
    combined: Option<Image>,
    scratch: Option<Image>,
    /// One block buffer per blur of the plan, in `Plan::blurs` order.
    blur_lists: Vec<Buffer>,
    /// Every descriptor set of the passes.
    pool: vk::DescriptorPool,
    passes: Vec<Box<dyn Pass>>,
    /// The plan's pipelines (a frame checks they exist before it records anything).
    pipelines: Vec<crate::plan::PipelineKey>,
    /// `Kernels::generation` when all of `pipelines` were last known to exist.
    checked: u64,
    handles: Handles,
    /// False until the first recorded frame has moved the images out of UNDEFINED.
    initialised: bool,
    /// The engine's output pipeline built at Resize (None for a host-only desc).
    engine_output: Option<OutputKey>,
}

impl Built {
    /// Destroys its images and sets (the device is idle).
    fn destroy(self, gpu: &Gpu) {
        for l in self.layers {
            l.destroy(gpu);
        }
        for mut i in self.combined.into_iter().chain(self.scratch) {
            i.destroy(gpu);
        }
        for mut b in self.blur_lists {
            b.destroy(gpu);
        }
        // SAFETY: the device is idle; no set of the pool is in use. Null is ignored.
        unsafe { gpu.device.destroy_descriptor_pool(self.pool, None) };
    }
}

pub struct Context {
    pub(crate) gpu: Gpu,
    sampler: vk::Sampler,
    /// Set 0 of every kernel: the engine's views, pushed with each dispatch.
    input_layout: vk::DescriptorSetLayout,
    pattern_layout: vk::DescriptorSetLayout,
    patterns: Option<patterns::Patterns>,
    kernels: Option<Kernels>,
    output: OutputPass,
    queries: vk::QueryPool,
    /// On a CPU device (lavapipe), one spare query per timestamp (`record::Stamps::stamp`);
    /// null elsewhere.
    settle_queries: vk::QueryPool,
    frames_recorded: u64,
    /// Per timestamp slot: which of the 7 intervals (pre, AO, upsample, layer blur, combine,
    /// combined blur, output) that frame ran; the others read 0 in AO_GetTimings.
    slot_stages: [[bool; 7]; TIMESTAMP_FRAMES as usize],
    built: Option<Built>,
    pub(crate) host: Option<HostPath>,
    /// Set by the host path's profiling run: split the frame at each timestamp (see record).
    #[cfg(feature = "testkit")]
    pub(crate) profile_fence: Option<vk::Fence>,
    #[cfg(feature = "testkit")]
    pub(crate) profile_marks: Vec<(u32, std::time::Instant)>,
    /// Verbose logging: the last Settings given (AO_Initialize: the desc's flag).
    verbose: bool,
    /// The debug-utils labels the last recorded frame opened, in order (tests read them).
    #[cfg(feature = "testkit")]
    pub last_labels: Vec<&'static str>,
    /// m_EnableCapture: the capture pass and the captures in flight (made at the first one).
    pub capture: Option<crate::capture::Capture>,
    /// The desc text of the frame about to be recorded with m_EnableCapture (set by the
    /// entry point, taken by record_frame).
    pub capture_request: Option<String>,
    /// Each timestamp slot's frame's tile counts (`classify::record_count_copy`), read lazily
    /// once that frame's timestamps are available (only with timestamps and verbose logging).
    tile_counts: Option<HostBuffer>,
    /// Per slot: the discard distance of the frame whose counts it holds (None: not copied).
    count_slots: [Option<f32>; TIMESTAMP_FRAMES as usize],
    /// Frames before this one have had their tile counts looked at (or can no longer be).
    counts_checked: u64,
    /// Where the AO passes' taps read (`calibrate`), and how it was chosen (None until then:
    /// an engine device's context chooses at its first Resize).
    pub tap_reads: crate::plan::kernels::TapReads,
    pub tap_choice: Option<calibrate::Choice>,
}

impl Context {
    pub fn new(gpu: Gpu, verbose: bool) -> AoResult<Context> {
        gpu.check_support()?;
        let mut ctx = Context {
            gpu,
            sampler: vk::Sampler::null(),
            input_layout: vk::DescriptorSetLayout::null(),
            pattern_layout: vk::DescriptorSetLayout::null(),
            patterns: None,
            kernels: None,
            output: OutputPass::empty(),
            queries: vk::QueryPool::null(),
            settle_queries: vk::QueryPool::null(),
            frames_recorded: 0,
            slot_stages: [[false; 7]; TIMESTAMP_FRAMES as usize],
            built: None,
            host: None,
            #[cfg(feature = "testkit")]
            profile_fence: None,
            #[cfg(feature = "testkit")]
            profile_marks: Vec::new(),
            verbose,
            #[cfg(feature = "testkit")]
            last_labels: Vec::new(),
            capture: None,
            capture_request: None,
            tile_counts: None,
            count_slots: [None; TIMESTAMP_FRAMES as usize],
            counts_checked: 0,
            tap_reads: crate::plan::kernels::TapReads::Tile,
            tap_choice: None,
        };
        // On failure Drop destroys whatever was made (null handles are ignored).
        ctx.create()?;
        // The embedded device's queue is the library's: calibrate now. An engine's queue is
        // the engine's to synchronise, and AO_Initialize does not use it (README, threading):
        // its context calibrates at its first AO_Resize, which waits for the device anyway.
        let owned = ctx.gpu.is_owned();
        ctx.settle_tap_reads(owned)?;
        ctx.log(&format!(
            "initialised on {} ({} device, timestamps {})",
            ctx.gpu.device_name(),
            if ctx.gpu.is_owned() { "embedded" } else { "engine" },
            if ctx.queries != vk::QueryPool::null() { "on" } else { "off" }
        ));
        Ok(ctx)
    }

    fn create(&mut self) -> AoResult<()> {
        let gpu = &self.gpu;
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        // SAFETY: a valid create info; Drop destroys it.
        self.sampler = crate::vk::fault::guard("vkCreateSampler", || unsafe { gpu.device.create_sampler(&sampler_info, None) })?;
        let cs = vk::ShaderStageFlags::COMPUTE;
        let binding = |b: u32, ty: vk::DescriptorType| {
            vk::DescriptorSetLayoutBinding::default().binding(b).descriptor_type(ty).descriptor_count(1).stage_flags(cs)
        };
        let input = [0, 1].map(|b| binding(b, vk::DescriptorType::COMBINED_IMAGE_SAMPLER));
        self.input_layout = pipeline::push_set_layout(gpu, &input)?;
        let patterns = [binding(0, vk::DescriptorType::STORAGE_BUFFER), binding(1, vk::DescriptorType::UNIFORM_TEXEL_BUFFER)];
        self.pattern_layout = pipeline::set_layout(gpu, &patterns)?;
        self.kernels = Some(Kernels::new(gpu, &crate::passes::kernel_descs(), self.input_layout, self.pattern_layout)?);
        self.output = OutputPass::new(gpu)?;
        if gpu.timestamp_valid_bits > 0 {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::TIMESTAMP)
                .query_count(TIMESTAMP_FRAMES * QUERIES_PER_FRAME);
            // SAFETY: a valid create info. A failure only disables timings.
            self.queries = unsafe { gpu.device.create_query_pool(&info, None) }.unwrap_or(vk::QueryPool::null());
            if self.queries != vk::QueryPool::null() && gpu.props.device_type == vk::PhysicalDeviceType::CPU {
                // SAFETY: as above. A failure leaves lavapipe's per-pass times late by a pass.
                self.settle_queries = unsafe { gpu.device.create_query_pool(&info, None) }.unwrap_or(vk::QueryPool::null());
            }
        }
        if self.queries != vk::QueryPool::null() {
            let bytes = TIMESTAMP_FRAMES as u64 * crate::passes::classify::COUNT_SLOT_BYTES;
            // A failure only loses the all-skipped diagnostic.
            if let Ok(b) = HostBuffer::new(gpu, bytes, vk::BufferUsageFlags::TRANSFER_DST) {
                // SAFETY: mapped, `bytes` long, not in use: no marker matches a frame yet.
                unsafe { std::ptr::write_bytes(b.mapped, 0, bytes as usize) };
                self.tile_counts = Some(b);
            }
        }
        Ok(())
    }

    /// Chooses the AO passes' tap reads (`calibrate`) unless chosen; `may_submit`: whether
    /// the calibration may use the queue now. Logs the choice with verbose logging.
    pub(crate) fn settle_tap_reads(&mut self, may_submit: bool) -> AoResult<()> {
        if self.tap_choice.is_some() {
            return Ok(());
        }
        let Some(kernels) = self.kernels.as_mut() else {
            return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "no kernels"));
        };
        if let Some(choice) = calibrate::choose(&self.gpu, kernels, self.sampler, may_submit)? {
            self.tap_reads = choice.reads();
            self.tap_choice = Some(choice);
            self.log(&choice.describe());
        }
        Ok(())
    }

    pub(crate) fn set_verbose(&mut self, verbose: bool) {
        self.verbose = verbose;
    }

    pub fn log(&self, msg: &str) {
        if self.verbose {
            crate::log::emit(msg);
        }
    }

    /// The last recorded frame did not run (a failed submit): the next frame moves the
    /// library's images out of UNDEFINED again (harmless if they had left it).
    pub(crate) fn forget_frame(&mut self) {
        if let Some(b) = self.built.as_mut() {
            b.initialised = false;
        }
    }

    /// With verbose logging: records the copy of this frame's tile counts into its slot (the
    /// frame about to be counted as `frames_recorded`), for `poll_tile_counts`.
    pub(super) fn record_tile_count_copy(&mut self, cmd: vk::CommandBuffer, s: &Settings) {
        let slot = (self.frames_recorded % TIMESTAMP_FRAMES as u64) as usize;
        self.count_slots[slot] = None;
        let (Some(counts), Some(built), true) = (self.tile_counts.as_ref(), self.built.as_ref(), self.verbose) else { return };
        let Some(first) = built.plan.layers.first() else { return };
        let tiles: Vec<vk::Buffer> = built.layers.iter().map(|l| l.tiles.buffer).collect();
        let offset = slot as u64 * crate::passes::classify::COUNT_SLOT_BYTES;
        let marker = (self.frames_recorded as u32).wrapping_add(1);
        crate::passes::classify::record_count_copy(&self.gpu, cmd, &tiles, counts.buffer, offset, marker);
        self.count_slots[slot] = Some(s.layers[first.index].view_distance_discard);
    }

    /// Logs one line for each finished frame whose classification skipped every tile, looking
    /// only at frames the GPU is known to have finished (their last timestamp is available and
    /// their slot holds their marker): never waits.
    fn poll_tile_counts(&mut self) {
        let Some(counts) = self.tile_counts.as_ref() else { return };
        while self.counts_checked < self.frames_recorded {
            let frame = self.counts_checked;
            let slot = (frame % TIMESTAMP_FRAMES as u64) as usize;
            if self.frames_recorded - frame > TIMESTAMP_FRAMES as u64 {
                self.counts_checked += 1; // its slot has been reused: too late to look
                continue;
            }
            let mut last = [[0u64; 2]; 1];
            let query = slot as u32 * QUERIES_PER_FRAME + QUERIES_PER_FRAME - 1;
            // SAFETY: a query of the pool; no wait flag.
            let r = unsafe {
                self.gpu.device.get_query_pool_results(
                    self.queries,
                    query,
                    &mut last,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WITH_AVAILABILITY,
                )
            };
            // SAFETY: the slot is in the mapped buffer; the frame's last timestamp is past (its
            // copy is done) when the marker matches.
            let words = unsafe { std::ptr::read_volatile(counts.mapped.add(slot * 16) as *const [u32; 4]) };
            let done = matches!(r, Ok(()) | Err(vk::Result::NOT_READY)) && last[0][1] != 0;
            if !done || words[3] != (frame as u32).wrapping_add(1) {
                // Not finished yet (a later call looks again), or never submitted (given up
                // once its slot is reused).
                return;
            }
            self.counts_checked += 1;
            let Some(discard) = self.count_slots[slot] else { continue };
            let layers = self.built.as_ref().map(|b| b.plan.layers.len()).unwrap_or(1).min(3);
            if words[..layers].iter().all(|&n| n == 0) {
                self.log(&format!(
                    "AO_Render: frame {frame}: every pixel is beyond m_ViewDistanceDiscard ({discard} view units) or sky: \
                     the AO is 1 everywhere; scale the view distances (AO_ScaleLengths) to the scene's units"
                ));
            }
        }
    }

    /// Writes the captures whose frames the GPU has finished (`idle`: the device is idle, so
    /// a capture still pending was never submitted and is dropped).
    pub fn poll_captures(&mut self, idle: bool) {
        self.poll_tile_counts();
        let lines = match self.capture.as_mut() {
            Some(c) if c.pending() > 0 => c.poll(&self.gpu, idle),
            _ => return,
        };
        for l in lines {
            // A capture is asked for explicitly: its outcome is logged even without verbose.
            crate::log::emit(&l);
        }
    }

    /// Device memory the context holds, in bytes (AO_GetMemoryUsage).
    pub fn memory_usage(&self) -> u64 {
        self.gpu.allocated.load(std::sync::atomic::Ordering::SeqCst)
    }

    /// Whether AO_Render labels its passes (VK_EXT_debug_utils is enabled on the instance).
    pub fn debug_labels(&self) -> bool {
        self.gpu.labels.is_some()
    }

    pub fn device_name(&self) -> String {
        self.gpu.device_name()
    }

    pub fn config(&self) -> Option<Config> {
        self.built.as_ref().map(|b| b.plan.config)
    }

    pub fn plan(&self) -> Option<&Plan> {
        self.built.as_ref().map(|b| &b.plan)
    }

    pub fn engine_output(&self) -> Option<OutputKey> {
        self.built.as_ref().and_then(|b| b.engine_output)
    }

    /// Pipelines held (compute kernels and output pass), for the Resize log line.
    fn held_pipelines(&self) -> usize {
        self.kernels.as_ref().map(|k| k.pipeline_count()).unwrap_or(0) + self.output.pipeline_count()
    }

    /// The output key for an engine format and blend state, checked against the device.
    pub fn output_key(&self, format: vk::Format, blend: Option<BlendKey>, mask: u32) -> AoResult<OutputKey> {
        if !OUTPUT_FORMATS.contains(&format) {
            return Err(AoError::unsupported_format(format!(
                "m_RtvOutputFormat {} is not one of the output formats ({})",
                crate::error::vk_name(format),
                crate::error::vk_names(&OUTPUT_FORMATS)
            )));
        }
        let key = OutputKey::new(format, blend, mask);
        let features = self.gpu.format_features(format);
        let mut need = vk::FormatFeatureFlags::COLOR_ATTACHMENT;
        if key.blend.blends() {
            need |= vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND;
        }
        if !features.contains(need) {
            return Err(AoError::unsupported_format(format!(
                "m_RtvOutputFormat {} lacks {} on {}",
                crate::error::vk_name(format),
                crate::error::format_feature_words(need),
                self.gpu.device_name()
            )));
        }
        Ok(key)
    }

    /// Makes sure the output pipeline for `key` exists (the host path's own target).
    pub fn prepare_output(&mut self, key: OutputKey) -> AoResult<()> {
        let tiled = self.built.as_ref().is_some_and(|b| b.plan.tiled_output);
        self.output.prepare(&self.gpu, key, tiled).map(|_| ())
    }

    /// The newest frame whose timestamps are available, without waiting.
    pub fn timings(&self) -> AoResult<crate::ffi::desc::AO_TIMINGS> {
        if self.queries == vk::QueryPool::null() {
            return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_UNSUPPORTED_DEVICE, "the queue family has no timestamp support"));
        }
        let period = self.gpu.props.limits.timestamp_period as f64;
        let bits = self.gpu.timestamp_valid_bits;
        let mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
        let recorded = self.frames_recorded.min(TIMESTAMP_FRAMES as u64);
        for back in 1..=recorded {
            let frame = self.frames_recorded - back;
            let slot = (frame % TIMESTAMP_FRAMES as u64) as u32 * QUERIES_PER_FRAME;
            let mut data = [[0u64; 2]; QUERIES_PER_FRAME as usize];
            // SAFETY: the slot was reset and written by a recorded frame; no wait flag.
            let r = unsafe {
                self.gpu.device.get_query_pool_results(
                    self.queries,
                    slot,
                    &mut data,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WITH_AVAILABILITY,
                )
            };
            match r {
                Ok(()) | Err(vk::Result::NOT_READY) => {}
                Err(e) => return Err(AoError::vulkan("vkGetQueryPoolResults", e)),
            }
            if data.iter().all(|q| q[1] != 0) {
                let t: Vec<u64> = data.iter().map(|q| q[0]).collect();
                let ran = self.slot_stages[(frame % TIMESTAMP_FRAMES as u64) as usize];
                let ms = |a: usize, b: usize| ((t[b].wrapping_sub(t[a]) & mask) as f64 * period * 1e-6) as f32;
                return Ok(timings_from(ran, ms));
            }
        }
        Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_NOT_READY, "no frame's timestamps are available yet"))
    }
}

/// What differs between the Config AO_Resize built and the one a frame asks for, named by the
/// desc fields that make it (the RESIZE_REQUIRED line).
pub(crate) fn config_changes(built: &Config, asked: &Config) -> String {
    let mut v = Vec::new();
    if (built.width, built.height) != (asked.width, asked.height) {
        v.push(format!("m_SrvSize changed from {}x{} to {}x{}", built.width, built.height, asked.width, asked.height));
    }
    let on = |b: bool, yes: &str, no: &str| if b { yes.to_string() } else { no.to_string() };
    if built.normals != asked.normals {
        let n = |b| on(b, "READ_FROM_NORMAL_SRV", "NONE");
        v.push(format!("m_NormalOption changed from {} to {}", n(built.normals), n(asked.normals)));
    }
    if built.gtao != asked.gtao {
        let t = |b| on(b, "GTAO", "HDAO");
        v.push(format!("m_Technique changed from {} to {}", t(built.gtao), t(asked.gtao)));
    }
    if built.gtao_half != asked.gtao_half {
        let t = |b| on(b, "the half-resolution grid", "every pixel");
        v.push(format!("m_GtaoResolution changed GTAO's grid from {} to {}", t(built.gtao_half), t(asked.gtao_half)));
    }
    if built.reversed != asked.reversed {
        let t = |b| on(b, "REVERSED", "STANDARD");
        v.push(format!("m_DepthConvention changed from {} to {}", t(built.reversed), t(asked.reversed)));
    }
    if built.ortho != asked.ortho {
        let t = |b| on(b, "ORTHOGRAPHIC", "PERSPECTIVE");
        v.push(format!("m_Projection changed from {} to {}", t(built.ortho), t(asked.ortho)));
    }
    if built.precision != asked.precision {
        let p = |p: crate::settings::WorkingPrecision| match p {
            crate::settings::WorkingPrecision::AmdFp16 => "AMD_FP16",
            crate::settings::WorkingPrecision::Fp32 => "FP32",
            crate::settings::WorkingPrecision::Aofx2Fp16 => "AOFX2_FP16",
        };
        v.push(format!("m_WorkingPrecision changed from {} to {}", p(built.precision), p(asked.precision)));
    }
    if built.upsample != asked.upsample {
        let u = |m| if m == crate::settings::UpsampleMode::Point { "POINT" } else { "BILATERAL" };
        v.push(format!("m_UpsampleMode changed from {} to {}", u(built.upsample), u(asked.upsample)));
    }
    for (i, (b, a)) in built.layers.iter().zip(&asked.layers).enumerate() {
        match (b, a) {
            (Some(_), None) => v.push(format!("m_LayerProcess[{i}] turned the layer off")),
            (None, Some(_)) => v.push(format!("m_LayerProcess[{i}] turned the layer on")),
            (Some(b), Some(a)) if b != a => {
                let mut f = Vec::new();
                if b.factor != a.factor {
                    f.push(format!("m_LayerProcess[{i}] changed from de-interleave {} to {}", b.factor, a.factor));
                }
                if b.scale != a.scale {
                    f.push(format!("m_MultiResLayerScale[{i}] changed from {} to {}", b.scale, a.scale));
                }
                if b.valleys != a.valleys {
                    f.push(format!("m_SampleCount[{i}] changed from {} to {} valleys", b.valleys, a.valleys));
                }
                if b.taps != a.taps {
                    let t = |t: crate::settings::TapKind| match t {
                        crate::settings::TapKind::Fixed => "FIXED",
                        crate::settings::TapKind::RandomCb => "RANDOM_CB",
                        crate::settings::TapKind::RandomSrv => "RANDOM_SRV",
                    };
                    f.push(format!("m_TapType[{i}] changed from {} to {}", t(b.taps), t(a.taps)));
                }
                if b.blur != a.blur {
                    let r = |r: Option<u32>| r.map(|r| r.to_string()).unwrap_or_else(|| "NONE".into());
                    f.push(format!("m_BilateralBlurRadius[{i}] changed from {} to {}", r(b.blur), r(a.blur)));
                }
                v.extend(f);
            }
            _ => {}
        }
    }
    if v.is_empty() {
        v.push("the configuration changed".into());
    }
    format!("{}; call AO_Resize", v.join("; "))
}

/// What differs between the output AO_Resize built (None: none, m_RtvOutputFormat was
/// UNDEFINED) and the one a frame asks for, in desc fields.
pub(crate) fn output_changes(built: Option<OutputKey>, asked: OutputKey) -> String {
    let Some(b) = built else {
        return format!(
            "AO_Resize built no output pass (m_RtvOutputFormat was UNDEFINED) but the frame draws into a {} image; call AO_Resize",
            crate::error::vk_name(asked.format)
        );
    };
    let mut v = Vec::new();
    if b.format != asked.format {
        v.push(format!("m_RtvOutputFormat changed from {} to {}", crate::error::vk_name(b.format), crate::error::vk_name(asked.format)));
    }
    if b.blend.blends() != asked.blend.blends() {
        let g = |k: &BlendKey| if k.blends() { "a blending state" } else { "no blending" };
        v.push(format!("m_pOutputBlendState changed from {} to {}", g(&b.blend), g(&asked.blend)));
    } else if b.blend.write_mask() != asked.blend.write_mask() {
        v.push(format!(
            "the channels written (m_OutputChannelsFlag or the blend state's colorWriteMask) changed from {} to {}",
            b.blend.write_mask(),
            asked.blend.write_mask()
        ));
    } else if b.blend != asked.blend {
        v.push("m_pOutputBlendState's factors or operations changed".into());
    }
    if v.is_empty() {
        v.push("the output pass for this format is not built".into());
    }
    format!("{}; call AO_Resize", v.join("; "))
}

impl Drop for Context {
    fn drop(&mut self) {
        // Explicit teardown in reverse creation order, after the GPU is done.
        let _ = self.gpu.wait_idle();
        self.poll_captures(true);
        if let Some(mut c) = self.capture.take() {
            c.destroy(&self.gpu);
        }
        if let Some(mut h) = self.host.take() {
            h.destroy(&self.gpu);
        }
        if let Some(mut c) = self.tile_counts.take() {
            c.destroy(&self.gpu);
        }
        if let Some(b) = self.built.take() {
            b.destroy(&self.gpu);
        }
        if let Some(mut p) = self.patterns.take() {
            p.destroy(&self.gpu);
        }
        // SAFETY: the device is idle; null handles are ignored.
        unsafe {
            self.gpu.device.destroy_query_pool(self.queries, None);
            self.gpu.device.destroy_query_pool(self.settle_queries, None);
        }
        self.output.destroy(&self.gpu);
        if let Some(mut k) = self.kernels.take() {
            k.destroy(&self.gpu);
        }
        // SAFETY: as above; nothing uses the layouts, pool and sampler any more.
        unsafe {
            self.gpu.device.destroy_descriptor_set_layout(self.pattern_layout, None);
            self.gpu.device.destroy_descriptor_set_layout(self.input_layout, None);
            self.gpu.device.destroy_sampler(self.sampler, None);
        }
        // self.gpu drops last: destroys the embedded device and instance.
    }
}
