//! The device side of the benchmark's baselines, the AO an engine programmer would use instead
//! of this library (the tutorial SSAO of [`ssao`](mod@crate::testkit::ssao), the XeGTAO-style
//! GTAO of [`xegtao`](mod@crate::testkit::xegtao)): their own embedded device (the one
//! `AMD_AO_DEVICE` picks, as the library's), the scene's depth and view-space normals uploaded
//! from host memory into two sampled images (set 0), an R32F output image, and a list of compute
//! steps recorded one after another with a barrier between them and a GPU timestamp after each.
//! Nothing here is part of the library.

use crate::error::{AoError, AoResult, VkResultExt};
use crate::passes::kernel::{Binding, Groups, Kernel, Res, SpecKey};
use crate::testkit::scenes::Scene;
use crate::vk::device::Gpu;
use crate::vk::pipeline;
use crate::vk::resources::{color_barrier, Buffer, HostBuffer, Image};
use ash::vk;

/// Indices into `Baseline::images` and `Baseline::host` that every baseline has.
pub const DEPTH: usize = 0;
pub const NORMALS: usize = 1;
pub const OUT: usize = 2;
const UPLOAD: usize = 0;
const READBACK: usize = 1;
/// Timestamps a frame can write: one before the first step and one after each.
const MAX_STEPS: u32 = 15;

/// One dispatch of a frame: which kernel, its own set (set 1), its push block and group count.
pub struct Step {
    pub kernel: usize,
    pub set: vk::DescriptorSet,
    pub push: Vec<u8>,
    pub groups: [u32; 2],
}

/// A baseline's device objects for one image size.
pub struct Baseline {
    pub gpu: Gpu,
    pub extent: vk::Extent2D,
    sampler: vk::Sampler,
    input_layout: vk::DescriptorSetLayout,
    input_pool: vk::DescriptorPool,
    input_set: vk::DescriptorSet,
    /// As far as made (Drop destroys what is here).
    kernels: Vec<Kernel>,
    /// [DEPTH, NORMALS, OUT, then what `add_image` made].
    pub images: Vec<Image>,
    /// [UPLOAD, READBACK, then what `add_host_buffer` made].
    pub host: Vec<HostBuffer>,
    /// What `add_buffer` made (device local).
    pub buffers: Vec<Buffer>,
    /// The frame, in order.
    pub steps: Vec<Step>,
    queries: vk::QueryPool,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

pub fn err(e: AoError) -> String {
    e.to_string()
}

impl Baseline {
    /// The device, the inputs, the output and the command objects for `width` × `height`; the
    /// kernels and their resources come with the `add_*` calls, the scene with [`Baseline::load`].
    pub fn new(width: u32, height: u32) -> AoResult<Baseline> {
        let gpu = Gpu::create_embedded()?;
        let mut b = Baseline {
            gpu,
            extent: vk::Extent2D { width, height },
            sampler: vk::Sampler::null(),
            input_layout: vk::DescriptorSetLayout::null(),
            input_pool: vk::DescriptorPool::null(),
            input_set: vk::DescriptorSet::null(),
            kernels: Vec::new(),
            images: Vec::new(),
            host: Vec::new(),
            buffers: Vec::new(),
            steps: Vec::new(),
            queries: vk::QueryPool::null(),
            pool: vk::CommandPool::null(),
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
        };
        // On failure, Drop destroys what was made (null handles are ignored).
        b.create()?;
        Ok(b)
    }

    fn create(&mut self) -> AoResult<()> {
        let gpu = &self.gpu;
        let d = &gpu.device;
        let clamp = vk::SamplerAddressMode::CLAMP_TO_EDGE;
        let info = vk::SamplerCreateInfo::default().address_mode_u(clamp).address_mode_v(clamp).address_mode_w(clamp);
        // SAFETY: valid create infos; everything is destroyed in Drop.
        self.sampler = unsafe { d.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        let binding = |b: u32| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
        };
        self.input_layout = pipeline::set_layout(gpu, &[binding(0), binding(1)])?;
        self.input_pool = pipeline::descriptor_pool(gpu, 1, &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 2)])?;
        let layouts = [self.input_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.input_pool).set_layouts(&layouts);
        // SAFETY: a pool with room for the set.
        self.input_set = unsafe { d.allocate_descriptor_sets(&alloc) }.vk("vkAllocateDescriptorSets")?[0];

        let e = self.extent;
        let texels = e.width as u64 * e.height as u64;
        let color = vk::ImageAspectFlags::COLOR;
        let input = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        self.images.push(Image::new(gpu, vk::Format::R32_SFLOAT, e, input, color)?);
        self.images.push(Image::new(gpu, vk::Format::R32G32B32A32_SFLOAT, e, input, color)?);
        self.images.push(Image::new(gpu, vk::Format::R32_SFLOAT, e, vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC, color)?);
        self.host.push(HostBuffer::new(gpu, texels * 20, vk::BufferUsageFlags::TRANSFER_SRC)?);
        self.host.push(HostBuffer::new(gpu, texels * 4, vk::BufferUsageFlags::TRANSFER_DST)?);

        let g = vk::ImageLayout::GENERAL;
        let infos = [self.images[DEPTH].view, self.images[NORMALS].view].map(|v| [vk::DescriptorImageInfo { sampler: self.sampler, image_view: v, image_layout: g }]);
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(b, i)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(self.input_set)
                    .dst_binding(b as u32)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(i)
            })
            .collect();
        // SAFETY: the set is new and unused.
        unsafe { d.update_descriptor_sets(&writes, &[]) };

        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2 * (MAX_STEPS + 1));
        // SAFETY: valid create infos.
        self.queries = unsafe { d.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create infos.
        self.pool = unsafe { d.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        let alloc = vk::CommandBufferAllocateInfo::default().command_pool(self.pool).level(vk::CommandBufferLevel::PRIMARY).command_buffer_count(1);
        // SAFETY: a live pool.
        self.cmd = unsafe { d.allocate_command_buffers(&alloc) }.vk("vkAllocateCommandBuffers")?[0];
        // SAFETY: a valid create info.
        self.fence = unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) }.vk("vkCreateFence")?;
        Ok(())
    }

    pub fn device_name(&self) -> String {
        self.gpu.device_name()
    }

    /// A compute kernel whose own set (set 1) has `bindings`, with its pipeline built; its index.
    pub fn add_kernel(&mut self, name: &'static str, spv: &[u8], bindings: &[Binding], push_size: u32) -> AoResult<usize> {
        let mut k = Kernel::new(&self.gpu, name, spv, self.input_layout, bindings, None, push_size)?;
        if let Err(e) = k.prepare(&self.gpu, &SpecKey::new()) {
            k.destroy(&self.gpu);
            return Err(e);
        }
        self.kernels.push(k);
        Ok(self.kernels.len() - 1)
    }

    /// An R32F storage image of the frame's size (GENERAL from `load` on); its index.
    pub fn add_image(&mut self) -> AoResult<usize> {
        let img = Image::new(&self.gpu, vk::Format::R32_SFLOAT, self.extent, vk::ImageUsageFlags::STORAGE, vk::ImageAspectFlags::COLOR)?;
        self.images.push(img);
        Ok(self.images.len() - 1)
    }

    /// A device-local storage buffer of `bytes`; its index.
    pub fn add_buffer(&mut self, bytes: u64) -> AoResult<usize> {
        self.buffers.push(Buffer::new(&self.gpu, bytes.max(4), vk::BufferUsageFlags::STORAGE_BUFFER)?);
        Ok(self.buffers.len() - 1)
    }

    /// A host-visible storage buffer holding `data`; its index.
    pub fn add_host_buffer(&mut self, data: &[u8]) -> AoResult<usize> {
        let b = HostBuffer::new(&self.gpu, data.len().max(4) as u64, vk::BufferUsageFlags::STORAGE_BUFFER)?;
        // SAFETY: mapped, coherent, at least data.len() bytes.
        unsafe { std::ptr::copy_nonoverlapping(data.as_ptr(), b.mapped, data.len()) };
        self.host.push(b);
        Ok(self.host.len() - 1)
    }

    /// Kernel `kernel`'s own set holding `res`.
    pub fn set(&self, kernel: usize, res: &[Res]) -> AoResult<vk::DescriptorSet> {
        self.kernels[kernel].own_set_with(&self.gpu, self.sampler, res)
    }

    /// Uploads `scene`'s depth and normals (raw signed, view space) and brings every image to
    /// GENERAL; the steps are the caller's.
    pub fn load(&mut self, scene: &Scene) -> Result<(), String> {
        if (scene.width, scene.height) != (self.extent.width, self.extent.height) {
            return Err(format!("baseline: scene {}x{}, runner {}x{}", scene.width, scene.height, self.extent.width, self.extent.height));
        }
        let n = scene.depth.len();
        // SAFETY: the buffer holds 5 floats a texel; the GPU is idle (every submit is waited for).
        unsafe {
            std::ptr::copy_nonoverlapping(scene.depth.as_ptr(), self.host[UPLOAD].mapped as *mut f32, n);
            std::ptr::copy_nonoverlapping(scene.normals.as_ptr() as *const f32, (self.host[UPLOAD].mapped as *mut f32).add(n), 4 * n);
        }
        self.record(|r, cmd| {
            let d = &r.gpu.device;
            let (ud, dst, g) = (vk::ImageLayout::UNDEFINED, vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::GENERAL);
            let none = vk::AccessFlags::empty();
            let pre: Vec<_> = r
                .images
                .iter()
                .enumerate()
                .map(|(i, img)| {
                    if i == DEPTH || i == NORMALS {
                        color_barrier(img.image, ud, dst, none, vk::AccessFlags::TRANSFER_WRITE)
                    } else {
                        color_barrier(img.image, ud, g, none, vk::AccessFlags::SHADER_WRITE)
                    }
                })
                .collect();
            let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
            let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(r.extent.into());
            let post = [
                color_barrier(r.images[DEPTH].image, dst, g, vk::AccessFlags::TRANSFER_WRITE, vk::AccessFlags::SHADER_READ),
                color_barrier(r.images[NORMALS].image, dst, g, vk::AccessFlags::TRANSFER_WRITE, vk::AccessFlags::SHADER_READ),
            ];
            // SAFETY: cmd is recording; the images and buffers are ours.
            unsafe {
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::COMPUTE_SHADER, vk::DependencyFlags::empty(), &[], &[], &pre);
                d.cmd_copy_buffer_to_image(cmd, r.host[UPLOAD].buffer, r.images[DEPTH].image, dst, &[region]);
                d.cmd_copy_buffer_to_image(cmd, r.host[UPLOAD].buffer, r.images[NORMALS].image, dst, &[region.buffer_offset(4 * n as u64)]);
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::COMPUTE_SHADER, vk::DependencyFlags::empty(), &[], &[], &post);
            }
            Ok(())
        })
        .map_err(err)
    }

    /// Records `what` into the command buffer, submits it and waits.
    fn record(&self, what: impl Fn(&Baseline, vk::CommandBuffer) -> AoResult<()>) -> AoResult<()> {
        let d = &self.gpu.device;
        let cmd = self.cmd;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the command buffer is not pending (every submit is waited for).
        unsafe { d.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
        what(self, cmd)?;
        let cmds = [cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        // SAFETY: recorded above; the fence is unsignalled.
        unsafe {
            d.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
            d.queue_submit(self.gpu.queue, &submit, self.fence).vk("vkQueueSubmit")?;
            d.wait_for_fences(&[self.fence], true, u64::MAX).vk("vkWaitForFences")?;
            d.reset_fences(&[self.fence]).vk("vkResetFences")
        }
    }

    /// A second timestamp right after timestamp `i`, into a spare query. On lavapipe a timestamp
    /// whose pipe context has a framebuffer bound (as after any draw on the device, by any
    /// context) is binned and taken only at the next flush, which is after the next dispatch;
    /// a BOTTOM_OF_PIPE timestamp flushes first, so this one makes timestamp `i` read the clock
    /// before the next step starts. Elsewhere it costs one query.
    ///
    /// # Safety
    /// `cmd` is recording outside a render pass; the spare queries were reset this frame.
    unsafe fn settle(&self, cmd: vk::CommandBuffer, i: u32) {
        self.gpu.device.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.queries, MAX_STEPS + 1 + i);
    }

    /// One frame of the steps (with the read-back of the output when `read`); returns the GPU
    /// time (ms, timestamps) from the frame's start to the end of each step.
    fn frame(&self, read: bool) -> AoResult<Vec<f64>> {
        let steps = self.steps.len() as u32;
        if steps == 0 || steps > MAX_STEPS {
            return Err(AoError::invalid_argument(format!("baseline: {steps} steps (1 to {MAX_STEPS})")));
        }
        self.record(|r, cmd| {
            let d = &r.gpu.device;
            let cs = vk::PipelineStageFlags::COMPUTE_SHADER;
            let all = vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE;
            let between = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::SHADER_WRITE).dst_access_mask(all)];
            let spec = SpecKey::new();
            // SAFETY: cmd is recording; the queries are reset before they are written.
            unsafe {
                d.cmd_reset_query_pool(cmd, r.queries, 0, 2 * (MAX_STEPS + 1));
                d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, r.queries, 0);
                r.settle(cmd, 0);
            }
            for (i, s) in r.steps.iter().enumerate() {
                r.kernels[s.kernel].dispatch(&r.gpu, cmd, &spec, r.input_set, s.set, None, &s.push, Groups::Direct(s.groups))?;
                // SAFETY: as above.
                unsafe {
                    d.cmd_pipeline_barrier(cmd, cs, cs, vk::DependencyFlags::empty(), &between, &[], &[]);
                    d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, r.queries, i as u32 + 1);
                    r.settle(cmd, i as u32 + 1);
                }
            }
            // SAFETY: as above.
            unsafe {
                // The next frame's passes, or the read-back, see this frame's writes.
                let (to, access) = if read { (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_READ) } else { (cs, all) };
                let m = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::SHADER_WRITE).dst_access_mask(access)];
                d.cmd_pipeline_barrier(cmd, cs, to, vk::DependencyFlags::empty(), &m, &[], &[]);
                if read {
                    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
                    let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(r.extent.into());
                    d.cmd_copy_image_to_buffer(cmd, r.images[OUT].image, vk::ImageLayout::GENERAL, r.host[READBACK].buffer, &[region]);
                    let m = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::TRANSFER_WRITE).dst_access_mask(vk::AccessFlags::HOST_READ)];
                    d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST, vk::DependencyFlags::empty(), &m, &[], &[]);
                }
            }
            Ok(())
        })?;
        let mut stamps = vec![0u64; steps as usize + 1];
        // SAFETY: the queries were written by the frame waited for above.
        unsafe { self.gpu.device.get_query_pool_results(self.queries, 0, &mut stamps, vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT) }
            .vk("vkGetQueryPoolResults")?;
        let mask = if self.gpu.timestamp_valid_bits >= 64 { u64::MAX } else { (1u64 << self.gpu.timestamp_valid_bits) - 1 };
        let period = self.gpu.props.limits.timestamp_period as f64 * 1e-6;
        Ok(stamps[1..].iter().map(|s| (s.wrapping_sub(stamps[0]) & mask) as f64 * period).collect())
    }

    /// One frame of the loaded scene: the output (row-major) and the GPU time of all steps (ms).
    pub fn render(&self) -> Result<(Vec<f32>, f64), String> {
        let ms = self.frame(true).map_err(err)?;
        let n = self.extent.width as usize * self.extent.height as usize;
        // SAFETY: mapped, coherent, n floats, written by the copy the frame waited for.
        let out = unsafe { std::slice::from_raw_parts(self.host[READBACK].mapped as *const f32, n) }.to_vec();
        Ok((out, ms.last().copied().unwrap_or(0.0)))
    }

    /// One frame without the read-back: the GPU time from the start to the end of each step (ms).
    pub fn time(&self) -> Result<Vec<f64>, String> {
        self.frame(false).map_err(err)
    }
}

impl Drop for Baseline {
    fn drop(&mut self) {
        let _ = self.gpu.wait_idle();
        let gpu = &self.gpu;
        for k in self.kernels.iter_mut() {
            k.destroy(gpu);
        }
        for img in self.images.iter_mut() {
            img.destroy(gpu);
        }
        for b in self.host.iter_mut() {
            b.destroy(gpu);
        }
        for b in self.buffers.iter_mut() {
            b.destroy(gpu);
        }
        let d = &gpu.device;
        // SAFETY: the device is idle; null handles are ignored.
        unsafe {
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.pool, None);
            d.destroy_query_pool(self.queries, None);
            d.destroy_descriptor_pool(self.input_pool, None);
            d.destroy_descriptor_set_layout(self.input_layout, None);
            d.destroy_sampler(self.sampler, None);
        }
    }
}
