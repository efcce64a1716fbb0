//! The host-memory path: hardware depth (and normals) from caller memory, through the same
//! passes as AO_Render, AO back to caller memory. Used by the demo, tests and offline tools.

use super::{Context, Frame, Target};
use crate::error::{AoError, AoResult, VkResultExt};
use crate::ffi::desc::AO_TIMINGS;
use crate::passes::output::{BlendKey, OutputKey};
use crate::settings::Settings;
use crate::vk::device::Gpu;
use crate::passes::output::target_transition;
use crate::vk::barrier::{Access, Barrier};
use crate::vk::resources::{HostBuffer, Image};
use ash::vk;


/// Input depth is a R32_SFLOAT colour image (exact floats, NaN included), normals RGBA32F,
/// output R32_SFLOAT with the R channel written.
const DEPTH_FORMAT: vk::Format = vk::Format::R32_SFLOAT;
const NORMAL_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
const OUT_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

pub struct HostPath {
    extent: vk::Extent2D,
    depth: Image,
    normal: Image,
    out: Image,
    upload: HostBuffer,
    download: HostBuffer,
    pool: vk::CommandPool,
    pub(super) cmd: vk::CommandBuffer,
    pub(super) fence: vk::Fence,
}

impl HostPath {
    pub fn output_key(&self) -> OutputKey {
        OutputKey { format: OUT_FORMAT, blend: BlendKey::mask(1) }
    }

    fn new(gpu: &Gpu, extent: vk::Extent2D) -> AoResult<HostPath> {
        let texels = extent.width as u64 * extent.height as u64;
        let sampled = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let color = vk::ImageAspectFlags::COLOR;
        // Each step owns what it made until the struct exists; on failure, undo in reverse.
        let mut depth = Image::new(gpu, DEPTH_FORMAT, extent, sampled, color)?;
        let mut normal = match Image::new(gpu, NORMAL_FORMAT, extent, sampled, color) {
            Ok(i) => i,
            Err(e) => {
                depth.destroy(gpu);
                return Err(e);
            }
        };
        let out_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let mut out = match Image::new(gpu, OUT_FORMAT, extent, out_usage, color) {
            Ok(i) => i,
            Err(e) => {
                normal.destroy(gpu);
                depth.destroy(gpu);
                return Err(e);
            }
        };
        let mut upload = match HostBuffer::new(gpu, texels * 20 + 16, vk::BufferUsageFlags::TRANSFER_SRC) {
            Ok(b) => b,
            Err(e) => {
                out.destroy(gpu);
                normal.destroy(gpu);
                depth.destroy(gpu);
                return Err(e);
            }
        };
        let mut download = match HostBuffer::new(gpu, texels * 4, vk::BufferUsageFlags::TRANSFER_DST) {
            Ok(b) => b,
            Err(e) => {
                upload.destroy(gpu);
                out.destroy(gpu);
                normal.destroy(gpu);
                depth.destroy(gpu);
                return Err(e);
            }
        };
        let made = (|| -> AoResult<(vk::CommandPool, vk::CommandBuffer, vk::Fence)> {
            let info = vk::CommandPoolCreateInfo::default()
                .queue_family_index(gpu.queue_family)
                .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
            let d = &gpu.device;
            // SAFETY: a valid create info; destroyed in `destroy` or below.
            let pool = crate::vk::fault::guard("vkCreateCommandPool", || unsafe { d.create_command_pool(&info, None) })?;
            // SAFETY: the pool is unused; its buffers go with it.
            let drop_pool = || unsafe { d.destroy_command_pool(pool, None) };
            let alloc = vk::CommandBufferAllocateInfo::default()
                .command_pool(pool)
                .level(vk::CommandBufferLevel::PRIMARY)
                .command_buffer_count(1);
            // SAFETY: a valid allocate info from the live pool.
            let cmd = match crate::vk::fault::guard("vkAllocateCommandBuffers", || unsafe { d.allocate_command_buffers(&alloc) }) {
                Ok(c) => c[0],
                Err(e) => {
                    drop_pool();
                    return Err(e);
                }
            };
            // SAFETY: a valid create info; destroyed in `destroy`.
            let fence = match crate::vk::fault::guard("vkCreateFence", || unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) }) {
                Ok(f) => f,
                Err(e) => {
                    drop_pool();
                    return Err(e);
                }
            };
            Ok((pool, cmd, fence))
        })();
        match made {
            Ok((pool, cmd, fence)) => Ok(HostPath { extent, depth, normal, out, upload, download, pool, cmd, fence }),
            Err(e) => {
                download.destroy(gpu);
                upload.destroy(gpu);
                out.destroy(gpu);
                normal.destroy(gpu);
                depth.destroy(gpu);
                Err(e)
            }
        }
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        // SAFETY: the fence was waited on after every submit; device idle at Release.
        unsafe {
            gpu.device.destroy_fence(self.fence, None);
            gpu.device.destroy_command_pool(self.pool, None);
        }
        self.download.destroy(gpu);
        self.upload.destroy(gpu);
        self.out.destroy(gpu);
        self.normal.destroy(gpu);
        self.depth.destroy(gpu);
    }
}

/// A copy of a whole colour image (mip 0, `layers` layers, tightly packed) to or from a buffer
/// at `offset`.
pub(super) fn color_copy(offset: u64, extent: vk::Extent2D, layers: u32) -> vk::BufferImageCopy {
    vk::BufferImageCopy {
        buffer_offset: offset,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: layers,
        },
        image_offset: vk::Offset3D::default(),
        image_extent: vk::Extent3D { width: extent.width, height: extent.height, depth: 1 },
    }
}

/// The caller's memory of one host-memory frame: `depth` and `out` hold width×height floats,
/// `normals` (when the Config reads them) width×height×m_HostNormalFloats (3 or 4).
pub struct HostBuffers<'a> {
    pub depth: &'a [f32],
    pub normals: Option<&'a [f32]>,
    pub out: &'a mut [f32],
}

impl Context {
    /// Runs one frame from host memory (`b`). Resizes the context first when the Config changed
    /// (waits for idle).
    pub fn render_host(&mut self, s: &Settings, b: &mut HostBuffers) -> AoResult<AO_TIMINGS> {
        let (depth, normals, out) = (b.depth, b.normals, &mut *b.out);
        self.set_verbose(s.verbose);
        if self.gpu.queue == vk::Queue::null() {
            return Err(AoError::invalid_pointer("the host-memory path needs m_pQueue (and m_QueueFamilyIndex)"));
        }
        let (w, h) = (s.config.width, s.config.height);
        let texels = w as usize * h as usize;
        let floats = s.host_normal_floats;
        if depth.len() < texels || out.len() < texels || normals.is_some_and(|n| n.len() < texels * floats) {
            return Err(AoError::invalid_argument("host buffers are smaller than m_SrvSize"));
        }
        if s.config.normals != normals.is_some() {
            return Err(AoError::invalid_pointer(
                "normals must be given exactly when m_NormalOption is AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV",
            ));
        }
        if self.config() != Some(s.config) {
            let engine = self.engine_output();
            self.resize(s, engine)?;
        }
        if self.plan().is_some_and(|p| p.is_empty()) {
            out[..texels].fill(1.0); // every layer off: no occlusion (AO_Render records nothing)
            return Ok(AO_TIMINGS::default());
        }
        let extent = vk::Extent2D { width: w, height: h };
        if self.host.as_ref().is_some_and(|hp| hp.extent != extent) {
            self.gpu.wait_idle()?;
            if let Some(mut old) = self.host.take() {
                old.destroy(&self.gpu);
            }
        }
        if self.host.is_none() {
            self.host = Some(HostPath::new(&self.gpu, extent)?);
        }
        let key = self.host.as_ref().map(|hp| hp.output_key()).ok_or_else(|| AoError::new(
            crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "host path missing"))?;
        self.prepare_output(key)?;
        let Some(hp) = self.host.as_ref() else { unreachable!() };
        let (cmd, fence, hd, hn, ho, up, down) =
            (hp.cmd, hp.fence, hp.depth.image, hp.normal.image, hp.out.image, hp.upload.buffer, hp.download.buffer);
        let (depth_view, normal_view, out_view) = (hp.depth.view, hp.normal.view, hp.out.view);

        // Normals follow the depth, aligned to their 16-byte texel.
        let normal_offset = (texels * 4).next_multiple_of(16);
        // SAFETY: the upload buffer is mapped, coherent and large enough (texels * 20 + 16 bytes);
        // the previous submit was waited on.
        unsafe {
            std::ptr::copy_nonoverlapping(depth.as_ptr(), hp.upload.mapped as *mut f32, texels);
            let dst = hp.upload.mapped.add(normal_offset) as *mut f32;
            match normals {
                Some(n) if floats == 4 => std::ptr::copy_nonoverlapping(n.as_ptr(), dst, texels * 4),
                // The image is RGBA32F (three-channel formats are rarely sampleable): widened
                // here, the fourth float unused by every pass.
                Some(n) => {
                    let wide = std::slice::from_raw_parts_mut(dst, texels * 4);
                    for (w, n) in wide.chunks_exact_mut(4).zip(n.chunks_exact(3)) {
                        w[..3].copy_from_slice(n);
                        w[3] = 0.0;
                    }
                }
                None => {}
            }
        }
        let d = self.gpu.device.clone();
        let region = |offset: u64| color_copy(offset, extent, 1);
        let frame = Frame {
            cmd,
            depth: depth_view,
            depth_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            normal: normal_view,
            normal_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            target: Target {
                view: out_view,
                image: ho,
                before: vk::ImageLayout::UNDEFINED,
                after: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                key,
            },
        };
        // SAFETY: the command buffer is ours and idle (fence waited).
        unsafe {
            d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            d.begin_command_buffer(cmd, &begin).vk("vkBeginCommandBuffer")?;
        }
        // The inputs: UNDEFINED -> transfer destination, the upload, then shader reads.
        let (dst, ro) = (vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        let inputs: Vec<vk::Image> = std::iter::once(hd).chain(normals.map(|_| hn)).collect();
        let write = Access::new(vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);
        let pre: Vec<Barrier> = inputs
            .iter()
            .map(|&i| Barrier::image(Access::new(vk::PipelineStageFlags::TOP_OF_PIPE, vk::AccessFlags::empty()), write,
                target_transition(i, vk::ImageLayout::UNDEFINED, dst)))
            .collect();
        crate::vk::barrier::record_all(&self.gpu, cmd, &pre);
        // SAFETY: the command buffer is recording; the upload buffer holds both inputs.
        unsafe {
            d.cmd_copy_buffer_to_image(cmd, up, hd, dst, &[region(0)]);
            if normals.is_some() {
                d.cmd_copy_buffer_to_image(cmd, up, hn, dst, &[region(normal_offset as u64)]);
            }
        }
        let read = Access::new(vk::PipelineStageFlags::COMPUTE_SHADER, vk::AccessFlags::SHADER_READ);
        let post: Vec<Barrier> = inputs.iter().map(|&i| Barrier::image(write, read, target_transition(i, dst, ro))).collect();
        crate::vk::barrier::record_all(&self.gpu, cmd, &post);
        if let Err(e) = self.render_host_frame(s, &frame) {
            // SAFETY: end the half-recorded buffer so it can be reset next time.
            unsafe {
                let _ = d.end_command_buffer(cmd);
            }
            self.forget_frame();
            return Err(e);
        }
        // A frame that is recorded but not run must not count as having moved the library's
        // images out of UNDEFINED.
        let submitted = self.submit_host_frame(&d, cmd, fence, ho, down, region(0), out, texels);
        if submitted.is_err() {
            self.forget_frame();
        }
        submitted?;
        self.poll_captures(false); // the fence was waited: a capture of this frame is complete
        self.timings().or_else(|e| if e.code == crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_UNSUPPORTED_DEVICE {
            Ok(AO_TIMINGS::default())
        } else {
            Err(e)
        })
    }

    /// Copies the host path's output to its download buffer, submits, waits, reads back.
    #[allow(clippy::too_many_arguments)]
    fn submit_host_frame(
        &self,
        d: &ash::Device,
        cmd: vk::CommandBuffer,
        fence: vk::Fence,
        ho: vk::Image,
        down: vk::Buffer,
        region: vk::BufferImageCopy,
        out: &mut [f32],
        texels: usize,
    ) -> AoResult<()> {
        let to_host = vk::BufferMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(down)
            .offset(0)
            .size(vk::WHOLE_SIZE);
        // SAFETY: the host path's command buffer is recording; its output image is in
        // TRANSFER_SRC (the output pass's After layout) and the download buffer holds it.
        unsafe {
            d.cmd_copy_image_to_buffer(cmd, ho, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, down, &[region]);
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(), &[], &[to_host], &[]);
            d.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
        }
        let cmds = [cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        // The fence is the host path's, unsignalled; Gpu::submit synchronises the queue.
        self.gpu.submit(&submit, fence)?;
        // SAFETY: the fence was just submitted with the buffer.
        let waited = unsafe { d.wait_for_fences(&[fence], true, u64::MAX) }.vk("vkWaitForFences");
        // SAFETY: the fence is signalled or its submit failed; nothing waits on it.
        unsafe { d.reset_fences(&[fence]) }.vk("vkResetFences")?;
        waited?;
        let Some(hp) = self.host.as_ref() else {
            return Err(AoError::new(crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "no host path"));
        };
        // SAFETY: the download buffer is mapped, coherent and holds `texels` floats the copy we
        // waited for wrote; `out` holds at least `texels` (checked by render_host).
        unsafe { std::ptr::copy_nonoverlapping(hp.download.mapped as *const f32, out.as_mut_ptr(), texels) };
        Ok(())
    }
}

impl Context {
    /// The CPU cost of recording a frame (what AO_Render does, without any GPU work or wait):
    /// records `n` frames of the host path's images into its command buffer, one at a time,
    /// each timed alone (seconds), and never submits them (the next frame starts its images
    /// from UNDEFINED again). Run the host path once first.
    pub fn bench_record(&mut self, s: &Settings, n: usize) -> AoResult<Vec<f64>> {
        let Some(hp) = self.host.as_ref() else {
            return Err(AoError::new(crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "run the host path first"));
        };
        let frame = Frame {
            cmd: hp.cmd,
            depth: hp.depth.view,
            depth_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            normal: hp.normal.view,
            normal_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            target: Target {
                view: hp.out.view,
                image: hp.out.image,
                before: vk::ImageLayout::UNDEFINED,
                after: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                key: hp.output_key(),
            },
        };
        let d = self.gpu.device.clone();
        let mut times = Vec::with_capacity(n);
        for _ in 0..n {
            // SAFETY: the host path's own command buffer, idle (its last submit was waited on).
            unsafe {
                d.reset_command_buffer(frame.cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
                let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
                d.begin_command_buffer(frame.cmd, &begin).vk("vkBeginCommandBuffer")?;
            }
            let t = std::time::Instant::now();
            let r = self.render_host_frame(s, &frame);
            times.push(t.elapsed().as_secs_f64());
            // SAFETY: as above.
            unsafe {
                let _ = d.end_command_buffer(frame.cmd);
            }
            self.forget_frame();
            r?;
        }
        Ok(times)
    }
}
