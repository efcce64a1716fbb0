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
use crate::settings::Config;
use crate::vk::device::Gpu;
use crate::vk::pipeline;
use crate::vk::resources::{Buffer, Image};
use ash::vk;

pub use crate::passes::{Frame, Target};
pub use host::HostBuffers;
pub(crate) use host::HostPath;
#[cfg(feature = "testkit")]
pub use readback::Stages;
pub use input::{InputKey, MAX_INPUT_SETS};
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
}

fn handle(i: &Image) -> ImageHandle {
    ImageHandle { image: i.image, view: i.view }
}

impl LayerRes {
    fn handles(&self) -> LayerHandles {
        LayerHandles { pre: self.pre.as_ref().map(handle), scaled: self.scaled.as_ref().map(handle), full: handle(&self.full), tiles: self.tiles.buffer }
    }

    fn destroy(mut self, gpu: &Gpu) {
        self.pre.iter_mut().for_each(|i| i.destroy(gpu));
        self.scaled.iter_mut().for_each(|i| i.destroy(gpu));
        self.full.destroy(gpu);
        self.tiles.destroy(gpu);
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
    input_layout: vk::DescriptorSetLayout,
    input_pool: vk::DescriptorPool,
    input_sets: Vec<(InputKey, vk::DescriptorSet)>,
    pattern_layout: vk::DescriptorSetLayout,
    patterns: Option<patterns::Patterns>,
    kernels: Option<Kernels>,
    output: OutputPass,
    queries: vk::QueryPool,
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
            input_pool: vk::DescriptorPool::null(),
            input_sets: Vec::new(),
            pattern_layout: vk::DescriptorSetLayout::null(),
            patterns: None,
            kernels: None,
            output: OutputPass::empty(),
            queries: vk::QueryPool::null(),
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
        self.input_layout = pipeline::set_layout(gpu, &input)?;
        self.input_pool = pipeline::descriptor_pool(gpu, MAX_INPUT_SETS, &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 2)])?;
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
        if let Some(choice) = calibrate::choose(&self.gpu, kernels, self.sampler, self.input_layout, may_submit)? {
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

    /// Writes the captures whose frames the GPU has finished (`idle`: the device is idle, so
    /// a capture still pending was never submitted and is dropped).
    pub fn poll_captures(&mut self, idle: bool) {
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
                "m_RtvOutputFormat {format:?} is not one of {OUTPUT_FORMATS:?}"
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
                "{format:?} lacks {need:?} on {}",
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
        if let Some(b) = self.built.take() {
            b.destroy(&self.gpu);
        }
        if let Some(mut p) = self.patterns.take() {
            p.destroy(&self.gpu);
        }
        // SAFETY: the device is idle; null handles are ignored.
        unsafe { self.gpu.device.destroy_query_pool(self.queries, None) };
        self.output.destroy(&self.gpu);
        if let Some(mut k) = self.kernels.take() {
            k.destroy(&self.gpu);
        }
        // SAFETY: as above; nothing uses the layouts, pool and sampler any more.
        unsafe {
            self.gpu.device.destroy_descriptor_set_layout(self.pattern_layout, None);
            self.gpu.device.destroy_descriptor_pool(self.input_pool, None);
            self.gpu.device.destroy_descriptor_set_layout(self.input_layout, None);
            self.gpu.device.destroy_sampler(self.sampler, None);
        }
        // self.gpu drops last: destroys the embedded device and instance.
    }
}
