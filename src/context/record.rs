//! AO_Render: the frame's checks, then the passes the last Resize built, in order, between the
//! timestamps of the 7 timed intervals (each inside a debug-utils label when it runs).

use super::{Context, TIMESTAMP_FRAMES, QUERIES_PER_FRAME};
use crate::error::{AoError, AoResult};
use crate::ffi::desc::AO_TIMINGS;
use crate::hdao::CameraConstants;
use crate::passes::output::target_transition;
use crate::passes::kernel::InputViews;
use crate::passes::{Frame, Rec};
use crate::settings::Settings;
use crate::vk::barrier::{Access, Barrier};
use crate::vk::device::Gpu;
use ash::vk;

/// The debug-utils label of each of the 7 stages between the timestamp points.
pub const STAGE_LABELS: [&std::ffi::CStr; 7] = [
    c"amd_ao pre-process",
    c"amd_ao AO",
    c"amd_ao upsample",
    c"amd_ao blur (per layer)",
    c"amd_ao combine",
    c"amd_ao blur (combined)",
    c"amd_ao output",
];

/// AO_TIMINGS from the 8 timestamp points of a frame (`ms(a, b)`: milliseconds from point a to
/// point b) and which of its 7 intervals ran (the others read 0).
pub(crate) fn timings_from(ran: [bool; 7], ms: impl Fn(usize, usize) -> f32) -> AO_TIMINGS {
    let stage = |i: usize| if ran[i] { ms(i, i + 1) } else { 0.0 };
    AO_TIMINGS {
        m_PreprocessMs: stage(0),
        m_AoPassMs: stage(1),
        m_UpsampleMs: stage(2),
        m_BlurMs: stage(3) + stage(5),
        m_CombineMs: stage(4),
        m_OutputPassMs: stage(6),
        m_TotalMs: ms(0, 7),
    }
}

/// The timestamp points and labels of one frame.
struct Stamps<'a> {
    gpu: &'a Gpu,
    cmd: vk::CommandBuffer,
    queries: vk::QueryPool,
    /// Null, or one spare query per timestamp point (CPU devices).
    settle: vk::QueryPool,
    slot: u32,
    ran: [bool; 7],
    labels: Option<&'a ash::ext::debug_utils::Device>,
    /// The names of the labels opened (tests read them).
    #[cfg(feature = "testkit")]
    opened: Vec<&'static str>,
    /// Profiling (host path only): at each point the command buffer is submitted and waited
    /// for and the CPU clock is read: per-pass times on llvmpipe, whose timestamps land late.
    #[cfg(feature = "testkit")]
    split: Option<vk::Fence>,
    #[cfg(feature = "testkit")]
    marks: Vec<(u32, std::time::Instant)>,
}

impl Stamps<'_> {
    fn label(&mut self, name: Option<&'static std::ffi::CStr>) {
        let Some(l) = self.labels else { return };
        match name {
            Some(n) => {
                let info = vk::DebugUtilsLabelEXT::default().label_name(n).color([0.35, 0.7, 0.35, 1.0]);
                // SAFETY: cmd is recording; the extension's commands were loaded for this instance.
                unsafe { l.cmd_begin_debug_utils_label(self.cmd, &info) };
                #[cfg(feature = "testkit")]
                self.opened.push(n.to_str().unwrap_or("amd_ao"));
            }
            // SAFETY: as above; a label is open.
            None => unsafe { l.cmd_end_debug_utils_label(self.cmd) },
        }
    }

    /// Timestamp point `i` (0..=7): closes the interval before it, opens the one after it.
    fn stamp(&mut self, i: usize) {
        if i > 0 && self.ran[i - 1] {
            self.label(None);
        }
        if i == 0 {
            self.label(Some(c"amd_ao"));
        }
        if self.queries != vk::QueryPool::null() {
            let stage = if i == 0 { vk::PipelineStageFlags::TOP_OF_PIPE } else { vk::PipelineStageFlags::BOTTOM_OF_PIPE };
            // SAFETY: cmd is recording outside a render pass; the query was reset this frame.
            unsafe { self.gpu.device.cmd_write_timestamp(self.cmd, stage, self.queries, self.slot + i as u32) };
            if self.settle != vk::QueryPool::null() {
                // lavapipe bins a timestamp once a framebuffer has been bound on its queue (by
                // any draw, of any context) and reads the clock only at the next flush, which
                // comes after the next pass: every interval would show the pass after it and
                // the total would miss the first. A BOTTOM_OF_PIPE timestamp flushes before it
                // is binned, so this spare one makes timestamp i read the clock here.
                // SAFETY: as above; the spare query was reset this frame.
                unsafe { self.gpu.device.cmd_write_timestamp(self.cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.settle, self.slot + i as u32) };
            }
        }
        #[cfg(feature = "testkit")]
        self.split_here(i);
        if i < STAGE_LABELS.len() && self.ran[i] {
            self.label(Some(STAGE_LABELS[i]));
        }
        if i == 7 {
            self.label(None);
        }
    }

    #[cfg(feature = "testkit")]
    fn split_here(&mut self, i: usize) {
        let Some(fence) = self.split else { return };
        let d = &self.gpu.device;
        let cmds = [self.cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the host path's own command buffer (RESET_COMMAND_BUFFER pool) and fence;
        // nothing else uses them meanwhile.
        let r = unsafe {
            d.end_command_buffer(self.cmd)
                .and_then(|_| d.queue_submit(self.gpu.queue, &submit, fence))
                .and_then(|_| d.wait_for_fences(&[fence], true, u64::MAX))
                .and_then(|_| d.reset_fences(&[fence]))
                .and_then(|_| d.begin_command_buffer(self.cmd, &begin))
        };
        if r.is_ok() {
            self.marks.push((i as u32, std::time::Instant::now()));
        }
    }
}

impl Context {
    /// Records one engine frame into `f.cmd` (AO_Render). On error nothing has been recorded.
    pub fn render(&mut self, s: &Settings, f: &Frame) -> AoResult<()> {
        self.verbose = s.verbose;
        self.poll_captures(false);
        self.record_frame(s, f, true)
    }

    /// Records a frame whose target is the host path's own image.
    pub(crate) fn render_host_frame(&mut self, s: &Settings, f: &Frame) -> AoResult<()> {
        self.record_frame(s, f, false)
    }

    fn record_frame(&mut self, s: &Settings, f: &Frame, engine: bool) -> AoResult<()> {
        self.check_frame(s, f, engine)?;
        if self.built.as_ref().is_some_and(|b| b.plan.is_empty()) {
            // Nothing to compute or draw; the engine's image still goes from Before to After
            // when the library was given it.
            let t = &f.target;
            if t.image != vk::Image::null() && t.before != t.after {
                let all = vk::PipelineStageFlags::ALL_COMMANDS;
                crate::vk::barrier::record(&self.gpu, f.cmd, &Barrier::image(
                    Access::new(all, vk::AccessFlags::MEMORY_WRITE),
                    Access::new(all, vk::AccessFlags::MEMORY_READ | vk::AccessFlags::MEMORY_WRITE),
                    target_transition(t.image, t.before, t.after),
                ));
            }
            self.log("every layer is off: no pass recorded");
            return Ok(());
        }
        let input = self.input_views(s, f);
        let (Some(kernels), Some(built)) = (self.kernels.as_ref(), self.built.as_ref()) else {
            return Err(AoError::resize_required("AO_Render before AO_Resize"));
        };
        let rec = Rec {
            gpu: &self.gpu,
            cmd: f.cmd,
            input,
            patterns: self.patterns.as_ref().map(|p| p.set),
            s,
            cam: s.camera_constants(),
            kernels,
            frame: f,
            output: &self.output,
            initialised: built.initialised,
        };
        #[cfg(feature = "testkit")]
        let split = self.profile_fence;
        #[cfg(not(feature = "testkit"))]
        let split: Option<()> = None;
        let ran = built.plan.stages_run();
        let mut stamps = Stamps {
            gpu: &self.gpu,
            cmd: f.cmd,
            queries: self.queries,
            settle: self.settle_queries,
            slot: (self.frames_recorded % TIMESTAMP_FRAMES as u64) as u32 * QUERIES_PER_FRAME,
            ran,
            // Not in the profiled split, which ends and restarts the command buffer.
            labels: if split.is_none() { self.gpu.labels.as_ref() } else { None },
            #[cfg(feature = "testkit")]
            opened: Vec::new(),
            #[cfg(feature = "testkit")]
            split,
            #[cfg(feature = "testkit")]
            marks: Vec::new(),
        };
        if stamps.queries != vk::QueryPool::null() {
            // SAFETY: cmd is recording outside a render pass (the caller's contract).
            unsafe { self.gpu.device.cmd_reset_query_pool(f.cmd, stamps.queries, stamps.slot, QUERIES_PER_FRAME) };
            if stamps.settle != vk::QueryPool::null() {
                // SAFETY: as above; the same slot of a pool of the same size.
                unsafe { self.gpu.device.cmd_reset_query_pool(f.cmd, stamps.settle, stamps.slot, QUERIES_PER_FRAME) };
            }
        }
        stamps.stamp(0);
        let mut at = 0;
        for pass in &built.passes {
            while at < pass.stage() as usize {
                at += 1;
                stamps.stamp(at);
            }
            pass.record(&rec)?;
        }
        while at < 7 {
            at += 1;
            stamps.stamp(at);
        }
        #[cfg(feature = "testkit")]
        {
            self.profile_marks = std::mem::take(&mut stamps.marks);
            self.last_labels = std::mem::take(&mut stamps.opened);
        }
        let capture_src = built.handles.final_view().map(|v| (v, built.plan.output_pow_layer.map(|i| s.layers[i].pow_intensity).unwrap_or(1.0)));
        if let Some(b) = self.built.as_mut() {
            b.initialised = true;
        }
        self.record_capture(s, f, input, capture_src);
        self.record_tile_count_copy(f.cmd, s);
        self.slot_stages[(self.frames_recorded % TIMESTAMP_FRAMES as u64) as usize] = ran;
        self.frames_recorded += 1;
        Ok(())
    }

    /// m_EnableCapture: copies this frame's depth, normals and output for the files. The frame
    /// is recorded by now, so a capture that cannot be made (no memory for its buffer, too many
    /// in flight) is logged and skipped, never an error of the frame.
    fn record_capture(&mut self, s: &Settings, f: &Frame, input: InputViews, src: Option<(vk::ImageView, f32)>) {
        let (Some(text), Some((view, pow))) = (self.capture_request.take().filter(|_| s.capture), src) else { return };
        if self.capture.is_none() {
            match crate::capture::Capture::new(&self.gpu, self.input_layout) {
                Ok(c) => self.capture = Some(c),
                Err(e) => crate::log::emit(&format!("AO_Render: capture skipped: {e}")),
            }
        }
        let push = crate::capture::CapturePush { size: [s.config.width, s.config.height], pow_intensity: pow, normals: s.config.normals as u32 };
        let depth = crate::capture::DepthModel {
            camera: CameraConstants::with_projection(&s.camera, s.fov_mode, s.config.reversed, s.config.ortho),
            reversed: s.config.reversed,
            ortho: s.config.ortho,
        };
        if let Some(c) = self.capture.as_mut() {
            if let Err(e) = c.record(&self.gpu, f.cmd, &input, self.sampler, view, push, text, depth) {
                crate::log::emit(&format!("AO_Render: capture skipped: {e}"));
            }
        }
    }

    /// Which timing intervals the last recorded frame ran.
    #[cfg(feature = "testkit")]
    pub(crate) fn last_frame_stages(&self) -> [bool; 7] {
        let last = self.frames_recorded.wrapping_sub(1) % TIMESTAMP_FRAMES as u64;
        self.slot_stages[last as usize]
    }
}
