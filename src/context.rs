//! The library's context: owns the Vulkan side. Initialize creates what does not depend on the
//! size; Resize builds what the Settings' Config needs (and only what changed); Render records.

use crate::error::{AoError, AoResult, VkResultExt};
use crate::ffi::desc::AO_TIMINGS;
use crate::hdao::CameraConstants;
use crate::passes::hdao::{HdaoPass, HdaoPush, InputKey};
use crate::passes::output::{BlendKey, OutputKey, OutputPass, OUTPUT_FORMATS};
use crate::settings::{Config, Settings};
use crate::vk::device::Gpu;
use crate::vk::resources::{color_barrier, Image};
use ash::vk;

/// Timestamp slots (frames) kept for AO_GetTimings; 3 queries each.
const TIMESTAMP_FRAMES: u32 = 8;
const QUERIES_PER_FRAME: u32 = 3;

/// The engine's image that receives the AO.
#[derive(Clone, Copy, Debug)]
pub struct Target {
    pub view: vk::ImageView,
    /// NULL: the image is already in `before` (== `after`), an attachment layout.
    pub image: vk::Image,
    pub before: vk::ImageLayout,
    pub after: vk::ImageLayout,
    pub key: OutputKey,
}

/// What one AO_Render reads and writes, besides the Settings.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub cmd: vk::CommandBuffer,
    pub depth: vk::ImageView,
    pub depth_layout: vk::ImageLayout,
    pub normal: vk::ImageView,
    pub normal_layout: vk::ImageLayout,
    pub target: Target,
}

/// What Resize built for a Config.
struct Sized {
    config: Config,
    /// The layer's AO (R8_UNORM, GENERAL layout once initialised).
    ao: Image,
    /// False until the first recorded frame has moved `ao` out of UNDEFINED.
    ao_initialised: bool,
    /// The engine's output pipeline built at Resize (None for a host-only desc).
    engine_output: Option<OutputKey>,
}

/// What one Resize did, for logs and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResizeReport {
    pub ao_image_created: bool,
    pub hdao_pipeline_created: bool,
    pub output_pipeline_created: bool,
}

pub struct Context {
    pub(crate) gpu: Gpu,
    sampler: vk::Sampler,
    hdao: HdaoPass,
    output: OutputPass,
    queries: vk::QueryPool,
    frames_recorded: u64,
    sized: Option<Sized>,
    pub(crate) host: Option<crate::host::HostPath>,
    pub verbose: bool,
}

const DEPTH_LAYOUTS: [vk::ImageLayout; 5] = [
    vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL,
    vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL,
    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    vk::ImageLayout::READ_ONLY_OPTIMAL,
    vk::ImageLayout::GENERAL,
];
const NORMAL_LAYOUTS: [vk::ImageLayout; 3] =
    [vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, vk::ImageLayout::READ_ONLY_OPTIMAL, vk::ImageLayout::GENERAL];
const ATTACHMENT_LAYOUTS: [vk::ImageLayout; 3] =
    [vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL, vk::ImageLayout::ATTACHMENT_OPTIMAL, vk::ImageLayout::GENERAL];

fn valid_after_layout(l: vk::ImageLayout) -> bool {
    [
        vk::ImageLayout::GENERAL,
        vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        vk::ImageLayout::ATTACHMENT_OPTIMAL,
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        vk::ImageLayout::READ_ONLY_OPTIMAL,
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        vk::ImageLayout::PRESENT_SRC_KHR,
    ]
    .contains(&l)
}

impl Context {
    pub fn new(gpu: Gpu, verbose: bool) -> AoResult<Context> {
        gpu.check_support()?;
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        // SAFETY: valid create info; destroyed in Drop (or below on failure).
        let sampler = unsafe { gpu.device.create_sampler(&sampler_info, None) }.vk("vkCreateSampler")?;
        let mut hdao = match HdaoPass::new(&gpu) {
            Ok(p) => p,
            Err(e) => {
                unsafe { gpu.device.destroy_sampler(sampler, None) };
                return Err(e);
            }
        };
        let output = match OutputPass::new(&gpu) {
            Ok(p) => p,
            Err(e) => {
                hdao.destroy(&gpu);
                unsafe { gpu.device.destroy_sampler(sampler, None) };
                return Err(e);
            }
        };
        let queries = if gpu.timestamp_valid_bits > 0 {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::TIMESTAMP)
                .query_count(TIMESTAMP_FRAMES * QUERIES_PER_FRAME);
            // SAFETY: valid create info. A failure only disables timings.
            unsafe { gpu.device.create_query_pool(&info, None) }.unwrap_or(vk::QueryPool::null())
        } else {
            vk::QueryPool::null()
        };
        let ctx = Context {
            gpu,
            sampler,
            hdao,
            output,
            queries,
            frames_recorded: 0,
            sized: None,
            host: None,
            verbose,
        };
        ctx.log(&format!(
            "initialised on {} ({} device, timestamps {})",
            ctx.gpu.device_name(),
            if ctx.gpu.is_owned() { "embedded" } else { "engine" },
            if ctx.queries != vk::QueryPool::null() { "on" } else { "off" }
        ));
        Ok(ctx)
    }

    pub fn log(&self, msg: &str) {
        if self.verbose {
            eprintln!("amd_ao: {msg}");
        }
    }

    pub fn device_name(&self) -> String {
        self.gpu.device_name()
    }

    pub fn config(&self) -> Option<Config> {
        self.sized.as_ref().map(|s| s.config)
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

    /// Builds what `config` and the engine output need; keeps what is unchanged.
    pub fn resize(&mut self, config: Config, engine_output: Option<OutputKey>) -> AoResult<ResizeReport> {
        let max = self.gpu.props.limits.max_image_dimension2_d;
        if config.width > max || config.height > max {
            return Err(AoError::invalid_argument(format!(
                "m_SrvSize {}x{} exceeds the device's maxImageDimension2D {max}",
                config.width, config.height
            )));
        }
        self.gpu.wait_idle()?;
        let mut report = ResizeReport::default();
        let extent = vk::Extent2D { width: config.width, height: config.height };
        let same_size = self.sized.as_ref().is_some_and(|s| s.ao.extent == extent);
        // Build new objects before touching the old ones, so a failure leaves the context as it was.
        let new_ao = if same_size {
            None
        } else {
            Some(Image::new(
                &self.gpu,
                vk::Format::R8_UNORM,
                extent,
                vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED,
                vk::ImageAspectFlags::COLOR,
            )?)
        };
        let built = self.hdao.prepare(&self.gpu, &config).and_then(|h| {
            let o = match engine_output {
                Some(k) => self.output.prepare(&self.gpu, k)?,
                None => false,
            };
            Ok((h, o))
        });
        let (hdao_created, output_created) = match built {
            Ok(b) => b,
            Err(e) => {
                if let Some(mut img) = new_ao {
                    img.destroy(&self.gpu);
                }
                return Err(e);
            }
        };
        report.hdao_pipeline_created = hdao_created;
        report.output_pipeline_created = output_created;
        let mut keep: Vec<OutputKey> = engine_output.into_iter().collect();
        if let Some(h) = &self.host {
            keep.push(h.output_key());
        }
        self.output.retain(&self.gpu, &keep);
        self.hdao.reset_sets(&self.gpu)?;
        match (new_ao, self.sized.as_mut()) {
            (Some(img), Some(s)) => {
                s.ao.destroy(&self.gpu);
                s.ao = img;
                s.ao_initialised = false;
                s.config = config;
                s.engine_output = engine_output;
                report.ao_image_created = true;
            }
            (Some(img), None) => {
                self.sized = Some(Sized { config, ao: img, ao_initialised: false, engine_output });
                report.ao_image_created = true;
            }
            (None, Some(s)) => {
                s.config = config;
                s.engine_output = engine_output;
            }
            (None, None) => unreachable!("same_size implies sized"),
        }
        if let Some(s) = &self.sized {
            self.output.bind_ao(&self.gpu, self.sampler, s.ao.view);
        }
        self.log(&format!(
            "resize {}x{}, {} valleys, normals {}: {report:?}",
            config.width, config.height, config.valleys, config.normals
        ));
        Ok(report)
    }

    /// Makes sure the output pipeline for `key` exists (the host path's own target).
    pub fn prepare_output(&mut self, key: OutputKey) -> AoResult<()> {
        self.output.prepare(&self.gpu, key).map(|_| ())
    }

    pub fn engine_output(&self) -> Option<OutputKey> {
        self.sized.as_ref().and_then(|s| s.engine_output)
    }

    /// Checks everything about the frame before anything is recorded. An engine frame must use
    /// the output AO_Resize built; the host path brings its own (built by `prepare_output`).
    fn check_frame(&self, s: &Settings, f: &Frame, engine: bool) -> AoResult<()> {
        let Some(sized) = &self.sized else {
            return Err(AoError::resize_required("AO_Render before AO_Resize"));
        };
        if sized.config != s.config {
            return Err(AoError::resize_required(format!(
                "the desc asks for {:?} but AO_Resize built {:?}; call AO_Resize",
                s.config, sized.config
            )));
        }
        if (engine && sized.engine_output != Some(f.target.key)) || !self.output.has(&f.target.key) {
            return Err(AoError::resize_required(format!(
                "output format / channel mask / blend state {:?} changed since AO_Resize; call AO_Resize",
                f.target.key
            )));
        }
        if !DEPTH_LAYOUTS.contains(&f.depth_layout) {
            return Err(AoError::invalid_argument(format!(
                "m_SrvDepthLayout {:?} is not one of {DEPTH_LAYOUTS:?}",
                f.depth_layout
            )));
        }
        if s.config.normals && !NORMAL_LAYOUTS.contains(&f.normal_layout) {
            return Err(AoError::invalid_argument(format!(
                "m_SrvNormalLayout {:?} is not one of {NORMAL_LAYOUTS:?}",
                f.normal_layout
            )));
        }
        let t = &f.target;
        if t.image == vk::Image::null() {
            if t.before != t.after || !ATTACHMENT_LAYOUTS.contains(&t.before) {
                return Err(AoError::invalid_argument(format!(
                    "without m_pRtvOutputImage the output layouts must be one attachment layout of {ATTACHMENT_LAYOUTS:?} (got {:?} -> {:?})",
                    t.before, t.after
                )));
            }
        } else if !(t.before == vk::ImageLayout::UNDEFINED || valid_after_layout(t.before)) || !valid_after_layout(t.after) {
            return Err(AoError::invalid_argument(format!(
                "m_RtvOutputLayoutBefore/After {:?} -> {:?} are not usable layouts",
                t.before, t.after
            )));
        }
        Ok(())
    }

    /// Records one engine frame into `f.cmd` (AO_Render). On error nothing has been recorded.
    pub fn render(&mut self, s: &Settings, f: &Frame) -> AoResult<()> {
        self.record_frame(s, f, true)
    }

    /// Records a frame whose target is the host path's own image.
    pub(crate) fn render_host_frame(&mut self, s: &Settings, f: &Frame) -> AoResult<()> {
        self.record_frame(s, f, false)
    }

    fn record_frame(&mut self, s: &Settings, f: &Frame, engine: bool) -> AoResult<()> {
        self.check_frame(s, f, engine)?;
        let (normal, normal_layout) =
            if s.config.normals { (f.normal, f.normal_layout) } else { (f.depth, f.depth_layout) };
        let key = InputKey { depth: f.depth, depth_layout: f.depth_layout, normal, normal_layout };
        let Some(sized) = self.sized.as_mut() else {
            return Err(AoError::resize_required("AO_Render before AO_Resize"));
        };
        let set = self.hdao.set_for(&self.gpu, key, self.sampler, sized.ao.view)?;

        let cam = CameraConstants::new(&s.camera, s.fov_mode);
        let push = HdaoPush::new(s.config.width, s.config.height, &cam, &s.layer, s.decode);
        let extent = sized.ao.extent;
        let d = &self.gpu.device;
        let cmd = f.cmd;
        let slot = (self.frames_recorded % TIMESTAMP_FRAMES as u64) as u32 * QUERIES_PER_FRAME;
        let timed = self.queries != vk::QueryPool::null();
        // SAFETY: cmd is in the recording state outside a render pass (the caller's contract,
        // README); every handle was checked or created by us.
        unsafe {
            if timed {
                d.cmd_reset_query_pool(cmd, self.queries, slot, QUERIES_PER_FRAME);
                d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, self.queries, slot);
            }
            // The AO image: last frame's output pass read it (or it is new) -> compute writes.
            let (old, src_stage, src_access) = if sized.ao_initialised {
                (vk::ImageLayout::GENERAL, vk::PipelineStageFlags::FRAGMENT_SHADER, vk::AccessFlags::SHADER_READ)
            } else {
                (vk::ImageLayout::UNDEFINED, vk::PipelineStageFlags::TOP_OF_PIPE, vk::AccessFlags::empty())
            };
            let to_write =
                color_barrier(sized.ao.image, old, vk::ImageLayout::GENERAL, src_access, vk::AccessFlags::SHADER_WRITE);
            d.cmd_pipeline_barrier(
                cmd,
                src_stage,
                vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                &[to_write],
            );
            sized.ao_initialised = true;

            self.hdao.record(&self.gpu, cmd, set, &push);
            if timed {
                d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::COMPUTE_SHADER, self.queries, slot + 1);
            }

            let general = vk::ImageLayout::GENERAL;
            let to_read =
                color_barrier(sized.ao.image, general, general, vk::AccessFlags::SHADER_WRITE, vk::AccessFlags::SHADER_READ);
            let t = &f.target;
            let mut barriers = vec![to_read];
            let mut dst_stage = vk::PipelineStageFlags::FRAGMENT_SHADER;
            let mut src_stage = vk::PipelineStageFlags::COMPUTE_SHADER;
            if t.image != vk::Image::null() {
                // The engine's earlier use of its image: wait for all of it (see the README).
                barriers.push(color_barrier(
                    t.image,
                    t.before,
                    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                    vk::AccessFlags::MEMORY_WRITE,
                    vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
                ));
                src_stage |= vk::PipelineStageFlags::ALL_COMMANDS;
                dst_stage |= vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT;
            }
            d.cmd_pipeline_barrier(cmd, src_stage, dst_stage, vk::DependencyFlags::empty(), &[], &[], &barriers);

            let layout = if t.image != vk::Image::null() { vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL } else { t.before };
            self.output.record(&self.gpu, cmd, &t.key, t.view, layout, extent, s.layer.pow_intensity);

            if t.image != vk::Image::null() {
                let after = color_barrier(
                    t.image,
                    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                    t.after,
                    vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
                    vk::AccessFlags::MEMORY_READ | vk::AccessFlags::MEMORY_WRITE,
                );
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
                    vk::PipelineStageFlags::ALL_COMMANDS,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &[after],
                );
            }
            if timed {
                d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.queries, slot + 2);
            }
        }
        self.frames_recorded += 1;
        Ok(())
    }

    /// The newest frame whose timestamps are available, without waiting.
    pub fn timings(&self) -> AoResult<AO_TIMINGS> {
        if self.queries == vk::QueryPool::null() {
            return Err(AoError::new(
                crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_UNSUPPORTED_DEVICE,
                "the queue family has no timestamp support",
            ));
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
                let ms = |a: u64, b: u64| ((b.wrapping_sub(a) & mask) as f64 * period * 1e-6) as f32;
                let t = [data[0][0], data[1][0], data[2][0]];
                return Ok(AO_TIMINGS {
                    m_AoPassMs: ms(t[0], t[1]),
                    m_OutputPassMs: ms(t[1], t[2]),
                    m_TotalMs: ms(t[0], t[2]),
                });
            }
        }
        Err(AoError::new(
            crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_NOT_READY,
            "no frame's timestamps are available yet",
        ))
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // Explicit teardown in reverse creation order, after the GPU is done.
        let _ = self.gpu.wait_idle();
        if let Some(mut h) = self.host.take() {
            h.destroy(&self.gpu);
        }
        if let Some(mut s) = self.sized.take() {
            s.ao.destroy(&self.gpu);
        }
        // SAFETY: the device is idle; null handles are ignored.
        unsafe {
            self.gpu.device.destroy_query_pool(self.queries, None);
        }
        self.output.destroy(&self.gpu);
        self.hdao.destroy(&self.gpu);
        unsafe { self.gpu.device.destroy_sampler(self.sampler, None) };
        // self.gpu drops last: destroys the embedded device and instance.
    }
}
