//! A tutorial-style hemisphere SSAO, the baseline of the trade-off benchmark (what an engine
//! programmer writes from the common tutorials instead of using a library): 64 normal-oriented
//! samples of a hemisphere kernel scaled toward its centre, a 4×4 tiled rotation noise, the range
//! check, then a 4×4 box blur (`benches/shaders/bench_ssao.comp`, never embedded in the library).
//! It runs on its own embedded device (the one `AMD_AO_DEVICE` picks, as the library's), from
//! host memory, and its two passes are timed with GPU timestamps.

use crate::error::{AoError, AoResult, VkResultExt};
use crate::hdao::{CameraConstants, FovMode};
use crate::passes::kernel::{Binding, Groups, Kernel, Res, SpecKey};
use crate::testkit::scenes::Scene;
use crate::vk::device::Gpu;
use crate::vk::pipeline;
use crate::vk::resources::{color_barrier, HostBuffer, Image};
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
/// Indices into `SsaoRunner::kernels`, `images`, `buffers`.
const SSAO: usize = 0;
const BLUR: usize = 1;
const DEPTH: usize = 0;
const NORMALS: usize = 1;
const RAW: usize = 2;
const OUT: usize = 3;
const KERNEL_BUF: usize = 0;
const UPLOAD: usize = 1;
const READBACK: usize = 2;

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

/// The SSAO's device objects for one image size.
pub struct SsaoRunner {
    gpu: Gpu,
    extent: vk::Extent2D,
    sampler: vk::Sampler,
    input_layout: vk::DescriptorSetLayout,
    input_pool: vk::DescriptorPool,
    input_set: vk::DescriptorSet,
    /// [SSAO, BLUR], as far as made (Drop destroys what is here).
    kernels: Vec<Kernel>,
    ssao_set: vk::DescriptorSet,
    blur_set: vk::DescriptorSet,
    /// [DEPTH, NORMALS, RAW, OUT].
    images: Vec<Image>,
    /// [KERNEL_BUF, UPLOAD, READBACK].
    buffers: Vec<HostBuffer>,
    queries: vk::QueryPool,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    push: SsaoPush,
}

fn err(e: AoError) -> String {
    e.to_string()
}

impl SsaoRunner {
    /// Everything for `width` × `height`; the scene comes with [`SsaoRunner::load`].
    pub fn new(width: u32, height: u32) -> Result<SsaoRunner, String> {
        let gpu = Gpu::create_embedded().map_err(err)?;
        let mut r = SsaoRunner {
            gpu,
            extent: vk::Extent2D { width, height },
            sampler: vk::Sampler::null(),
            input_layout: vk::DescriptorSetLayout::null(),
            input_pool: vk::DescriptorPool::null(),
            input_set: vk::DescriptorSet::null(),
            ssao_set: vk::DescriptorSet::null(),
            blur_set: vk::DescriptorSet::null(),
            kernels: Vec::new(),
            images: Vec::new(),
            buffers: Vec::new(),
            queries: vk::QueryPool::null(),
            pool: vk::CommandPool::null(),
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            push: SsaoPush::default(),
        };
        // On failure, Drop destroys what was made (null handles are ignored).
        r.create().map_err(err)?;
        Ok(r)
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
        let push = std::mem::size_of::<SsaoPush>() as u32;
        self.kernels.push(Kernel::new(gpu, "ssao", SSAO_SPV, self.input_layout, &[Binding::Storage, Binding::Buffer], None, push)?);
        self.kernels.push(Kernel::new(gpu, "ssao blur", BLUR_SPV, self.input_layout, &[Binding::Storage, Binding::Storage], None, push)?);
        for k in self.kernels.iter_mut() {
            k.prepare(gpu, &SpecKey::new())?;
        }

        let (samples, noise) = kernel();
        let words: Vec<[f32; 4]> = samples.iter().chain(noise.iter()).copied().collect();
        self.buffers.push(HostBuffer::new(gpu, (words.len() * 16) as u64, vk::BufferUsageFlags::STORAGE_BUFFER)?);
        // SAFETY: mapped, coherent, sized for `words`.
        unsafe { std::ptr::copy_nonoverlapping(words.as_ptr() as *const u8, self.buffers[KERNEL_BUF].mapped, words.len() * 16) };

        let e = self.extent;
        let texels = e.width as u64 * e.height as u64;
        let color = vk::ImageAspectFlags::COLOR;
        let input = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        self.images.push(Image::new(gpu, vk::Format::R32_SFLOAT, e, input, color)?);
        self.images.push(Image::new(gpu, vk::Format::R32G32B32A32_SFLOAT, e, input, color)?);
        self.images.push(Image::new(gpu, vk::Format::R32_SFLOAT, e, vk::ImageUsageFlags::STORAGE, color)?);
        self.images.push(Image::new(gpu, vk::Format::R32_SFLOAT, e, vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC, color)?);
        self.buffers.push(HostBuffer::new(gpu, texels * 20, vk::BufferUsageFlags::TRANSFER_SRC)?);
        self.buffers.push(HostBuffer::new(gpu, texels * 4, vk::BufferUsageFlags::TRANSFER_DST)?);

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
        let (raw, out) = (self.images[RAW].view, self.images[OUT].view);
        self.ssao_set = self.kernels[SSAO].own_set_with(gpu, self.sampler, &[Res::View(raw), Res::Buffer(self.buffers[KERNEL_BUF].buffer)])?;
        self.blur_set = self.kernels[BLUR].own_set(gpu, self.sampler, &[raw, out])?;

        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(3);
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

    /// Uploads `scene`'s depth and normals (raw signed, view space) and sets the radius (the
    /// ground truth's R) with the exact projection; the bias is the tutorial's, relative to it.
    pub fn load(&mut self, scene: &Scene, radius: f32) -> Result<(), String> {
        if (scene.width, scene.height) != (self.extent.width, self.extent.height) {
            return Err(format!("ssao: scene {}x{}, runner {}x{}", scene.width, scene.height, self.extent.width, self.extent.height));
        }
        let cam = CameraConstants::new(&scene.camera, FovMode::Exact);
        self.push = SsaoPush {
            size: [scene.width, scene.height],
            q: cam.q,
            q_times_near: cam.q_times_near,
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            radius,
            bias: BIAS_PER_RADIUS * radius,
        };
        let n = scene.depth.len();
        // SAFETY: the buffer holds 5 floats a texel; the GPU is idle (every submit is waited for).
        unsafe {
            std::ptr::copy_nonoverlapping(scene.depth.as_ptr(), self.buffers[UPLOAD].mapped as *mut f32, n);
            std::ptr::copy_nonoverlapping(scene.normals.as_ptr() as *const f32, (self.buffers[UPLOAD].mapped as *mut f32).add(n), 4 * n);
        }
        self.record(|r, cmd| {
            let d = &r.gpu.device;
            let (ud, dst, g) = (vk::ImageLayout::UNDEFINED, vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::GENERAL);
            let none = vk::AccessFlags::empty();
            let pre = [
                color_barrier(r.images[DEPTH].image, ud, dst, none, vk::AccessFlags::TRANSFER_WRITE),
                color_barrier(r.images[NORMALS].image, ud, dst, none, vk::AccessFlags::TRANSFER_WRITE),
                color_barrier(r.images[RAW].image, ud, g, none, vk::AccessFlags::SHADER_WRITE),
                color_barrier(r.images[OUT].image, ud, g, none, vk::AccessFlags::SHADER_WRITE),
            ];
            let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
            let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(r.extent.into());
            let post = [
                color_barrier(r.images[DEPTH].image, dst, g, vk::AccessFlags::TRANSFER_WRITE, vk::AccessFlags::SHADER_READ),
                color_barrier(r.images[NORMALS].image, dst, g, vk::AccessFlags::TRANSFER_WRITE, vk::AccessFlags::SHADER_READ),
            ];
            // SAFETY: cmd is recording; the images and buffers are ours.
            unsafe {
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::COMPUTE_SHADER, vk::DependencyFlags::empty(), &[], &[], &pre);
                d.cmd_copy_buffer_to_image(cmd, r.buffers[UPLOAD].buffer, r.images[DEPTH].image, dst, &[region]);
                d.cmd_copy_buffer_to_image(cmd, r.buffers[UPLOAD].buffer, r.images[NORMALS].image, dst, &[region.buffer_offset(4 * n as u64)]);
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::COMPUTE_SHADER, vk::DependencyFlags::empty(), &[], &[], &post);
            }
            Ok(())
        })
        .map_err(err)
    }

    /// Records `what` into the command buffer, submits it and waits.
    fn record(&self, what: impl Fn(&SsaoRunner, vk::CommandBuffer) -> AoResult<()>) -> AoResult<()> {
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

    /// One frame of both passes (with the read-back of the output when `read`); returns the GPU
    /// time of the passes (ms, timestamps) and of the SSAO pass alone.
    fn frame(&mut self, read: bool) -> AoResult<(f64, f64)> {
        let groups = Groups::Direct([self.extent.width.div_ceil(GROUP), self.extent.height.div_ceil(GROUP)]);
        let push = crate::passes::kernel::push_bytes(&self.push).to_vec();
        self.record(|r, cmd| {
            let d = &r.gpu.device;
            let cs = vk::PipelineStageFlags::COMPUTE_SHADER;
            let all = vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE;
            let between = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::SHADER_WRITE).dst_access_mask(all)];
            let spec = SpecKey::new();
            // SAFETY: cmd is recording; the queries are reset before they are written.
            unsafe {
                d.cmd_reset_query_pool(cmd, r.queries, 0, 3);
                d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, r.queries, 0);
            }
            r.kernels[SSAO].dispatch(&r.gpu, cmd, &spec, r.input_set, r.ssao_set, None, &push, groups)?;
            // SAFETY: as above.
            unsafe {
                d.cmd_pipeline_barrier(cmd, cs, cs, vk::DependencyFlags::empty(), &between, &[], &[]);
                d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, r.queries, 1);
            }
            r.kernels[BLUR].dispatch(&r.gpu, cmd, &spec, r.input_set, r.blur_set, None, &push, groups)?;
            // SAFETY: as above.
            unsafe {
                d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, r.queries, 2);
                // The next frame's passes, or the read-back, see this frame's writes.
                let (to, access) = if read { (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_READ) } else { (cs, all) };
                let m = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::SHADER_WRITE).dst_access_mask(access)];
                d.cmd_pipeline_barrier(cmd, cs, to, vk::DependencyFlags::empty(), &m, &[], &[]);
                if read {
                    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
                    let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(r.extent.into());
                    d.cmd_copy_image_to_buffer(cmd, r.images[OUT].image, vk::ImageLayout::GENERAL, r.buffers[READBACK].buffer, &[region]);
                    let m = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::TRANSFER_WRITE).dst_access_mask(vk::AccessFlags::HOST_READ)];
                    d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST, vk::DependencyFlags::empty(), &m, &[], &[]);
                }
            }
            Ok(())
        })?;
        let mut stamps = [0u64; 3];
        // SAFETY: the three queries were written by the frame waited for above.
        unsafe { self.gpu.device.get_query_pool_results(self.queries, 0, &mut stamps, vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT) }
            .vk("vkGetQueryPoolResults")?;
        let mask = if self.gpu.timestamp_valid_bits >= 64 { u64::MAX } else { (1u64 << self.gpu.timestamp_valid_bits) - 1 };
        let period = self.gpu.props.limits.timestamp_period as f64 * 1e-6;
        let ms = |a: usize, b: usize| (stamps[b].wrapping_sub(stamps[a]) & mask) as f64 * period;
        Ok((ms(0, 2), ms(0, 1)))
    }

    /// One frame of the loaded scene: the blurred AO (row-major, 1 = open) and the GPU time of
    /// both passes (ms).
    pub fn render(&mut self) -> Result<(Vec<f32>, f64), String> {
        let (ms, _) = self.frame(true).map_err(err)?;
        let n = self.extent.width as usize * self.extent.height as usize;
        // SAFETY: mapped, coherent, n floats, written by the copy the frame waited for.
        let ao = unsafe { std::slice::from_raw_parts(self.buffers[READBACK].mapped as *const f32, n) }.to_vec();
        Ok((ao, ms))
    }

    /// One frame without the read-back: the GPU time of both passes and of the SSAO pass (ms).
    pub fn time(&mut self) -> Result<(f64, f64), String> {
        self.frame(false).map_err(err)
    }
}

impl Drop for SsaoRunner {
    fn drop(&mut self) {
        let _ = self.gpu.wait_idle();
        let gpu = &self.gpu;
        for k in self.kernels.iter_mut() {
            k.destroy(gpu);
        }
        for img in self.images.iter_mut() {
            img.destroy(gpu);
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
