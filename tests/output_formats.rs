//! The engine path on the library's embedded device: the test acts as an engine, creates its
//! own depth and output images on the device AO_Initialize made, records AO_Render into its own
//! command buffers for every supported m_RtvOutputFormat, reads the images back and compares
//! every written channel with AO_RenderHostMemory on the same depth. Also: formats refused at
//! Resize, the channel mask, the blend state (and RESIZE_REQUIRED when it changes), and two
//! frames in flight. Validation (with synchronisation validation) is on in every test.
//!
//! Tolerance against the host result (R32_SFLOAT written by the same output pass): 1/255 plus
//! the target format's own rounding: 0.5/255 for UNORM8, one fp16 ulp (|v| * 2^-10: Vulkan lets
//! the conversion to a 16-bit float attachment round toward zero, and lavapipe does) for
//! SFLOAT16, |v| * f32::EPSILON for SFLOAT32. Blended results: 2/255.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::hdao::f16_bits_to_f32;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use ash::vk;
use std::sync::{Mutex, MutexGuard};
use std::time::Instant;

type Rc = AO_RETURN_CODE;

const W: u32 = 160;
const H: u32 = 90;
const N: usize = (W * H) as usize;
const VALLEYS: usize = 16;

/// One test at a time: the validation env var, one lavapipe device on few cores.
static GPU: Mutex<()> = Mutex::new(());

fn gpu_lock() -> MutexGuard<'static, ()> {
    GPU.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

const FORMATS: [vk::Format; 6] = [
    vk::Format::R8_UNORM,
    vk::Format::R8G8B8A8_UNORM,
    vk::Format::B8G8R8A8_UNORM,
    vk::Format::R16_SFLOAT,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R32_SFLOAT,
];

fn expect_code(got: Rc, want: Rc, what: &str) {
    assert_eq!(got, want, "{what}: returned {} but {} was expected", code_name(got), code_name(want));
}

// ---------------------------------------------------------------------------------------------
// The "engine": its own objects on the embedded device, destroyed before the HostRunner drops.
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy)]
struct Img {
    image: vk::Image,
    memory: vk::DeviceMemory,
    view: vk::ImageView,
    format: vk::Format,
    aspect: vk::ImageAspectFlags,
}

#[derive(Clone, Copy)]
struct Buf {
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    ptr: *mut u8,
    size: usize,
}

struct Engine {
    _entry: ash::Entry,
    _instance: ash::Instance,
    device: ash::Device,
    queue: vk::Queue,
    memory: vk::PhysicalDeviceMemoryProperties,
    pool: vk::CommandPool,
    images: Vec<Img>,
    buffers: Vec<Buf>,
}

impl Engine {
    /// Loads the embedded instance and device that AO_Initialize wrote into `desc`.
    fn new(desc: &AO_DESC) -> Engine {
        assert!(
            desc.m_pInstance != vk::Instance::null()
                && desc.m_pPhysicalDevice != vk::PhysicalDevice::null()
                && desc.m_pDevice != vk::Device::null()
                && desc.m_pQueue != vk::Queue::null(),
            "AO_Initialize with m_pDevice NULL must write the embedded instance / physical device / device / queue \
             into the desc (got {:?} {:?} {:?} {:?})",
            desc.m_pInstance,
            desc.m_pPhysicalDevice,
            desc.m_pDevice,
            desc.m_pQueue
        );
        // SAFETY: loading libvulkan; the handles are live (the context holds them).
        let entry = unsafe { ash::Entry::load() }.expect("cannot load libvulkan.so.1");
        let instance = unsafe { ash::Instance::load(entry.static_fn(), desc.m_pInstance) };
        let device = unsafe { ash::Device::load(instance.fp_v1_0(), desc.m_pDevice) };
        let memory = unsafe { instance.get_physical_device_memory_properties(desc.m_pPhysicalDevice) };
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(desc.m_QueueFamilyIndex)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let pool = unsafe { device.create_command_pool(&info, None) }.expect("vkCreateCommandPool");
        Engine { _entry: entry, _instance: instance, device, queue: desc.m_pQueue, memory, pool, images: vec![], buffers: vec![] }
    }

    fn memory_type(&self, bits: u32, want: vk::MemoryPropertyFlags) -> u32 {
        (0..self.memory.memory_type_count)
            .find(|&i| bits & (1 << i) != 0 && self.memory.memory_types[i as usize].property_flags.contains(want))
            .unwrap_or_else(|| panic!("no memory type with {want:?} in {bits:#b}"))
    }

    /// A W x H image of `format` with its own memory and a 2D view of `aspect`.
    fn image(&mut self, format: vk::Format, usage: vk::ImageUsageFlags, aspect: vk::ImageAspectFlags) -> Img {
        let d = &self.device;
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D { width: W, height: H, depth: 1 })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create infos; destroyed in Drop.
        unsafe {
            let image = d.create_image(&info, None).unwrap_or_else(|e| panic!("vkCreateImage {format:?}: {e}"));
            let req = d.get_image_memory_requirements(image);
            let alloc = vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(self.memory_type(req.memory_type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL));
            let memory = d.allocate_memory(&alloc, None).expect("vkAllocateMemory (image)");
            d.bind_image_memory(image, memory, 0).expect("vkBindImageMemory");
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(format)
                .subresource_range(range(aspect));
            let view = d.create_image_view(&view_info, None).expect("vkCreateImageView");
            let img = Img { image, memory, view, format, aspect };
            self.images.push(img);
            img
        }
    }

    /// An output image: colour attachment, cleared / copied by the test.
    fn output(&mut self, format: vk::Format) -> Img {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::TRANSFER_SRC
            | vk::ImageUsageFlags::TRANSFER_DST;
        self.image(format, usage, vk::ImageAspectFlags::COLOR)
    }

    /// A host-visible, coherent, mapped buffer.
    fn buffer(&mut self, size: usize, usage: vk::BufferUsageFlags) -> Buf {
        let d = &self.device;
        let info = vk::BufferCreateInfo::default().size(size as u64).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create infos; destroyed in Drop.
        unsafe {
            let buffer = d.create_buffer(&info, None).expect("vkCreateBuffer");
            let req = d.get_buffer_memory_requirements(buffer);
            let want = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let alloc = vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(self.memory_type(req.memory_type_bits, want));
            let memory = d.allocate_memory(&alloc, None).expect("vkAllocateMemory (buffer)");
            d.bind_buffer_memory(buffer, memory, 0).expect("vkBindBufferMemory");
            let ptr = d.map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty()).expect("vkMapMemory") as *mut u8;
            let buf = Buf { buffer, memory, ptr, size };
            self.buffers.push(buf);
            buf
        }
    }

    fn bytes(&self, buf: &Buf) -> Vec<u8> {
        // SAFETY: mapped, coherent, `size` bytes; the writing submission was waited on.
        unsafe { std::slice::from_raw_parts(buf.ptr, buf.size) }.to_vec()
    }

    /// A new primary command buffer in the recording state.
    fn begin(&self) -> vk::CommandBuffer {
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: valid infos; freed in submit_wait (or with the pool).
        unsafe {
            let cmd = self.device.allocate_command_buffers(&alloc).expect("vkAllocateCommandBuffers")[0];
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            self.device.begin_command_buffer(cmd, &begin).expect("vkBeginCommandBuffer");
            cmd
        }
    }

    /// Ends every command buffer, submits each with its own vkQueueSubmit and fence (all
    /// before waiting: frames in flight), waits for all fences, then frees fences and buffers.
    fn submit_wait(&self, cmds: &[vk::CommandBuffer]) {
        let d = &self.device;
        // SAFETY: the command buffers are ours and recorded; the queue is used by this thread only.
        unsafe {
            let mut fences = Vec::new();
            for &cmd in cmds {
                d.end_command_buffer(cmd).expect("vkEndCommandBuffer");
                let fence = d.create_fence(&vk::FenceCreateInfo::default(), None).expect("vkCreateFence");
                let list = [cmd];
                let submit = [vk::SubmitInfo::default().command_buffers(&list)];
                d.queue_submit(self.queue, &submit, fence).expect("vkQueueSubmit");
                fences.push(fence);
            }
            let waited = d.wait_for_fences(&fences, true, 60_000_000_000);
            for f in &fences {
                d.destroy_fence(*f, None);
            }
            waited.expect("vkWaitForFences (60 s)");
            d.free_command_buffers(self.pool, cmds);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn barrier(
        &self,
        cmd: vk::CommandBuffer,
        img: &Img,
        old: vk::ImageLayout,
        new: vk::ImageLayout,
        src_stage: vk::PipelineStageFlags,
        src_access: vk::AccessFlags,
        dst_stage: vk::PipelineStageFlags,
        dst_access: vk::AccessFlags,
    ) {
        let b = vk::ImageMemoryBarrier::default()
            .old_layout(old)
            .new_layout(new)
            .src_access_mask(src_access)
            .dst_access_mask(dst_access)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(img.image)
            .subresource_range(range(img.aspect));
        // SAFETY: cmd is recording outside a render pass.
        unsafe { self.device.cmd_pipeline_barrier(cmd, src_stage, dst_stage, vk::DependencyFlags::empty(), &[], &[], &[b]) };
    }

    /// A depth image (R32_SFLOAT colour or D32_SFLOAT depth) holding `depth`, left in
    /// SHADER_READ_ONLY_OPTIMAL for the compute pass.
    fn depth_image(&mut self, format: vk::Format, depth: &[f32]) -> Img {
        assert_eq!(depth.len(), N, "depth size");
        let aspect = if format == vk::Format::D32_SFLOAT { vk::ImageAspectFlags::DEPTH } else { vk::ImageAspectFlags::COLOR };
        let img = self.image(format, vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST, aspect);
        let staging = self.buffer(N * 4, vk::BufferUsageFlags::TRANSFER_SRC);
        // SAFETY: the mapping holds N floats.
        unsafe { std::ptr::copy_nonoverlapping(depth.as_ptr(), staging.ptr as *mut f32, N) };
        let cmd = self.begin();
        let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
        self.barrier(cmd, &img, vk::ImageLayout::UNDEFINED, dst, vk::PipelineStageFlags::TOP_OF_PIPE,
            vk::AccessFlags::empty(), vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);
        let region = copy_region(aspect);
        // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL.
        unsafe { self.device.cmd_copy_buffer_to_image(cmd, staging.buffer, img.image, dst, &[region]) };
        self.barrier(cmd, &img, dst, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_WRITE, vk::PipelineStageFlags::COMPUTE_SHADER, vk::AccessFlags::SHADER_READ);
        self.submit_wait(&[cmd]);
        img
    }

    /// Moves `img` from `old` to TRANSFER_DST_OPTIMAL and clears it to `rgba` (logical RGBA).
    fn clear(&self, cmd: vk::CommandBuffer, img: &Img, old: vk::ImageLayout, rgba: [f32; 4]) {
        let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
        self.barrier(cmd, img, old, dst, vk::PipelineStageFlags::ALL_COMMANDS, vk::AccessFlags::MEMORY_WRITE,
            vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);
        let value = vk::ClearColorValue { float32: rgba };
        // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL with TRANSFER_DST usage.
        unsafe { self.device.cmd_clear_color_image(cmd, img.image, dst, &value, &[range(img.aspect)]) };
    }

    /// Records a copy of `img` (in TRANSFER_SRC_OPTIMAL, where AO_Render leaves it) into a new
    /// host buffer, made visible to the host.
    fn readback(&mut self, cmd: vk::CommandBuffer, img: &Img) -> Buf {
        let buf = self.buffer(N * texel_bytes(img.format), vk::BufferUsageFlags::TRANSFER_DST);
        let to_host = vk::BufferMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(buf.buffer)
            .offset(0)
            .size(vk::WHOLE_SIZE);
        // SAFETY: recording outside a render pass.
        unsafe {
            self.device.cmd_copy_image_to_buffer(cmd, img.image, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, buf.buffer,
                &[copy_region(img.aspect)]);
            self.device.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(), &[], &[to_host], &[]);
        }
        buf
    }
}

impl Drop for Engine {
    fn drop(&mut self) {
        // SAFETY: the device is idle after the wait; everything below was created by us.
        unsafe {
            let _ = self.device.device_wait_idle();
            for img in self.images.drain(..) {
                self.device.destroy_image_view(img.view, None);
                self.device.destroy_image(img.image, None);
                self.device.free_memory(img.memory, None);
            }
            for buf in self.buffers.drain(..) {
                self.device.destroy_buffer(buf.buffer, None);
                self.device.free_memory(buf.memory, None);
            }
            self.device.destroy_command_pool(self.pool, None);
        }
    }
}

fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange { aspect_mask: aspect, base_mip_level: 0, level_count: 1, base_array_layer: 0, layer_count: 1 }
}

fn copy_region(aspect: vk::ImageAspectFlags) -> vk::BufferImageCopy {
    vk::BufferImageCopy {
        buffer_offset: 0,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers { aspect_mask: aspect, mip_level: 0, base_array_layer: 0, layer_count: 1 },
        image_offset: vk::Offset3D::default(),
        image_extent: vk::Extent3D { width: W, height: H, depth: 1 },
    }
}

// ---------------------------------------------------------------------------------------------
// Formats: texel sizes, decoding, tolerances.
// ---------------------------------------------------------------------------------------------

fn texel_bytes(format: vk::Format) -> usize {
    match format {
        vk::Format::R8_UNORM => 1,
        vk::Format::R16_SFLOAT => 2,
        vk::Format::R8G8B8A8_UNORM | vk::Format::B8G8R8A8_UNORM | vk::Format::R32_SFLOAT => 4,
        vk::Format::R16G16B16A16_SFLOAT => 8,
        f => panic!("no texel size for {f:?}"),
    }
}

/// The logical channels (R, G, B, A) the format stores.
fn channel_count(format: vk::Format) -> usize {
    match format {
        vk::Format::R8G8B8A8_UNORM | vk::Format::B8G8R8A8_UNORM | vk::Format::R16G16B16A16_SFLOAT => 4,
        _ => 1,
    }
}

/// Texels as logical RGBA floats (channels the format lacks are NaN). BGRA8 is stored B, G, R, A.
fn decode(format: vk::Format, bytes: &[u8]) -> Vec<[f32; 4]> {
    assert_eq!(bytes.len(), N * texel_bytes(format), "{format:?}: readback size");
    let un = |b: u8| b as f32 / 255.0;
    let half = |i: usize| f16_bits_to_f32(u16::from_ne_bytes([bytes[i], bytes[i + 1]]));
    let full = |i: usize| f32::from_ne_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let nan = f32::NAN;
    (0..N)
        .map(|p| match format {
            vk::Format::R8_UNORM => [un(bytes[p]), nan, nan, nan],
            vk::Format::R8G8B8A8_UNORM => {
                let o = p * 4;
                [un(bytes[o]), un(bytes[o + 1]), un(bytes[o + 2]), un(bytes[o + 3])]
            }
            vk::Format::B8G8R8A8_UNORM => {
                let o = p * 4;
                [un(bytes[o + 2]), un(bytes[o + 1]), un(bytes[o]), un(bytes[o + 3])]
            }
            vk::Format::R16_SFLOAT => [half(p * 2), nan, nan, nan],
            vk::Format::R16G16B16A16_SFLOAT => {
                let o = p * 8;
                [half(o), half(o + 2), half(o + 4), half(o + 6)]
            }
            vk::Format::R32_SFLOAT => [full(p * 4), nan, nan, nan],
            f => panic!("no decoder for {f:?}"),
        })
        .collect()
}

/// UNORM8 texels as logical RGBA bytes.
fn rgba8(format: vk::Format, bytes: &[u8]) -> Vec<[u8; 4]> {
    assert_eq!(bytes.len(), N * 4, "{format:?}: readback size");
    bytes
        .chunks_exact(4)
        .map(|t| match format {
            vk::Format::R8G8B8A8_UNORM => [t[0], t[1], t[2], t[3]],
            vk::Format::B8G8R8A8_UNORM => [t[2], t[1], t[0], t[3]],
            f => panic!("{f:?} is not an 8-bit RGBA format"),
        })
        .collect()
}

/// The format's own rounding of a value v in [0, 1].
fn format_rounding(format: vk::Format, v: f32) -> f32 {
    match format {
        vk::Format::R8_UNORM | vk::Format::R8G8B8A8_UNORM | vk::Format::B8G8R8A8_UNORM => 0.5 / 255.0,
        vk::Format::R16_SFLOAT | vk::Format::R16G16B16A16_SFLOAT => v.abs() / 1024.0,
        _ => v.abs() * f32::EPSILON,
    }
}

fn tolerance(format: vk::Format, v: f32) -> f32 {
    1.0 / 255.0 + format_rounding(format, v)
}

/// Compares channel `c` of every texel in `channels` with `want(pixel)`; returns the largest
/// |delta|. Panics naming the first texel outside `tol(want)` and how many there are.
fn compare(
    what: &str,
    got: &[[f32; 4]],
    channels: &[usize],
    want: impl Fn(usize) -> f32,
    tol: impl Fn(f32) -> f32,
) -> f32 {
    let names = ["R", "G", "B", "A"];
    let mut worst = 0.0f32;
    let mut bad = 0usize;
    let mut first = None;
    for (p, texel) in got.iter().enumerate() {
        let w = want(p);
        for &c in channels {
            let g = texel[c];
            let delta = (g - w).abs();
            if !(delta <= tol(w)) {
                bad += 1;
                first.get_or_insert((p, c, g, w));
            }
            if delta.is_finite() {
                worst = worst.max(delta);
            } else {
                worst = f32::INFINITY;
            }
        }
    }
    if let Some((p, c, g, w)) = first {
        panic!(
            "{what}: {bad} of {} channel values differ from the expected value beyond the tolerance; first at \
             pixel ({}, {}) channel {}: got {g} want {w} (|delta| {} > tol {})",
            got.len() * channels.len(),
            p % W as usize,
            p / W as usize,
            names[c],
            (g - w).abs(),
            tol(w)
        );
    }
    worst
}

// ---------------------------------------------------------------------------------------------
// Fixture: the Room scene, a validated embedded context and its host-memory AO.
// ---------------------------------------------------------------------------------------------

fn host_ao(runner: &mut HostRunner, scene: &Scene) -> Vec<f32> {
    let (ao, _) = runner.run(scene, &RunConfig::new(VALLEYS, None)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ao.len(), N, "host AO size");
    assert!(ao.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)), "host AO of {:?} leaves [0, 1]", scene.kind);
    let min = ao.iter().cloned().fold(f32::INFINITY, f32::min);
    let max = ao.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
    let occluded = ao.iter().filter(|&&v| v < 0.95).count();
    assert!(
        max - min > 0.1 && occluded > N / 100,
        "host AO of {:?} is nearly flat (min {min}, max {max}, {occluded} texels < 0.95): the comparisons would prove little",
        scene.kind
    );
    ao
}

/// Points the desc's per-frame fields at the engine's command buffer and images.
fn point(desc: &mut AO_DESC, cmd: vk::CommandBuffer, depth: &Img, out: &Img, before: vk::ImageLayout) {
    desc.m_pDeviceContext = cmd;
    desc.m_pSrvDepth = depth.view;
    desc.m_SrvDepthLayout = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
    desc.m_pRtvOutputAO = out.view;
    desc.m_pRtvOutputImage = out.image;
    desc.m_RtvOutputLayoutBefore = before;
    desc.m_RtvOutputLayoutAfter = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
}

/// Resize for `format` (SUCCESS expected).
fn resize(desc: &AO_DESC, what: &str) {
    expect_code(AO_Resize(desc), Rc::AO_RETURN_CODE_SUCCESS, &format!("AO_Resize ({what})"));
}

/// One frame: optional clear (from `old`), AO_Render (SUCCESS expected), readback, wait.
fn render_frame(
    eng: &mut Engine,
    desc: &mut AO_DESC,
    depth: &Img,
    out: &Img,
    old: vk::ImageLayout,
    clear: Option<[f32; 4]>,
    what: &str,
) -> Vec<u8> {
    let cmd = eng.begin();
    let before = match clear {
        Some(c) => {
            eng.clear(cmd, out, old, c);
            vk::ImageLayout::TRANSFER_DST_OPTIMAL
        }
        None => old,
    };
    point(desc, cmd, depth, out, before);
    let rc = AO_Render(desc);
    if rc != Rc::AO_RETURN_CODE_SUCCESS {
        eng.submit_wait(&[cmd]);
        panic!("AO_Render ({what}) returned {}", code_name(rc));
    }
    let buf = eng.readback(cmd, out);
    eng.submit_wait(&[cmd]);
    eng.bytes(&buf)
}

/// AO_Render that must return `want` and record nothing: the command buffer then holds only
/// a copy of `out` (in TRANSFER_SRC_OPTIMAL since the last frame), which must equal `previous`.
fn render_refused(eng: &mut Engine, desc: &mut AO_DESC, depth: &Img, out: &Img, previous: &[u8], want: Rc, what: &str) {
    let count = AO_GetValidationMessageCount();
    let cmd = eng.begin();
    point(desc, cmd, depth, out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
    let rc = AO_Render(desc);
    let buf = eng.readback(cmd, out);
    eng.submit_wait(&[cmd]);
    expect_code(rc, want, &format!("AO_Render ({what})"));
    assert_eq!(
        AO_GetValidationMessageCount(),
        count,
        "AO_Render ({what}) returned {} but the command buffer it was given drew validation messages at submit",
        code_name(rc)
    );
    assert!(eng.bytes(&buf) == previous, "AO_Render ({what}) returned {} but changed the output image", code_name(rc));
}

fn finish(start: Instant, validation_before: u32, name: &str) {
    let after = AO_GetValidationMessageCount();
    eprintln!("{name}: {:.2} s, validation messages {after}", start.elapsed().as_secs_f64());
    assert_eq!(after, validation_before, "{name}: {} validation message(s) during the test", after - validation_before);
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

/// Every supported format, output image from UNDEFINED and from a cleared TRANSFER_DST_OPTIMAL,
/// matches the host-memory AO in every channel it has.
#[test]
fn every_output_format_matches_host_memory() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let scene = scenes::render(SceneKind::Room, W, H);
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    let ao = host_ao(&mut runner, &scene);
    {
        let mut eng = Engine::new(&runner.desc);
        let depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
        let desc = &mut runner.desc;
        for format in FORMATS {
            desc.m_RtvOutputFormat = format;
            resize(desc, &format!("{format:?}"));
            let out = eng.output(format);
            let channels: Vec<usize> = (0..channel_count(format)).collect();
            // A sentinel the AO cannot take (AO >= 1 - m_LinearIntensity = 0.4 here; floats: < 0).
            let sentinel = if format_rounding(format, 1.0) > 1e-3 { 3.0 / 255.0 } else { -3.0 };
            let cases = [
                ("from UNDEFINED", vk::ImageLayout::UNDEFINED, None),
                ("from a cleared TRANSFER_DST_OPTIMAL", vk::ImageLayout::TRANSFER_SRC_OPTIMAL, Some([sentinel; 4])),
            ];
            for (case, old, clear) in cases {
                let what = format!("{format:?} {case}");
                let bytes = render_frame(&mut eng, desc, &depth, &out, old, clear, &what);
                let texels = decode(format, &bytes);
                let worst = compare(&what, &texels, &channels, |p| ao[p], |v| tolerance(format, v));
                eprintln!("  {what}: {} channel(s), max |engine - host| = {worst:.3e}", channels.len());
            }
        }
    }
    finish(start, validation_before, "every_output_format_matches_host_memory");
}

/// A D32_SFLOAT depth image (depth-aspect view) gives the same AO as the host path's R32_SFLOAT.
#[test]
fn d32_depth_view_matches_host_memory() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let scene = scenes::render(SceneKind::Room, W, H);
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    let ao = host_ao(&mut runner, &scene);
    {
        let mut eng = Engine::new(&runner.desc);
        let depth = eng.depth_image(vk::Format::D32_SFLOAT, &scene.depth);
        let desc = &mut runner.desc;
        let format = vk::Format::R32_SFLOAT;
        desc.m_RtvOutputFormat = format;
        resize(desc, "R32_SFLOAT");
        let out = eng.output(format);
        let bytes = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "D32 depth");
        let worst = compare("D32_SFLOAT depth -> R32_SFLOAT", &decode(format, &bytes), &[0], |p| ao[p], |v| tolerance(format, v));
        eprintln!("  D32_SFLOAT depth: max |engine - host| = {worst:.3e}");
    }
    finish(start, validation_before, "d32_depth_view_matches_host_memory");
}

/// R8G8_UNORM, R32G32B32A32_UINT and D32_SFLOAT are refused at Resize; the context keeps its
/// previous output (Render with the old format works without a new Resize) and renders
/// correctly after a Resize back.
#[test]
fn unsupported_formats_are_refused_at_resize() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let scene = scenes::render(SceneKind::Room, W, H);
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    let ao = host_ao(&mut runner, &scene);
    {
        let mut eng = Engine::new(&runner.desc);
        let depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
        let desc = &mut runner.desc;
        let good = vk::Format::R8G8B8A8_UNORM;
        let all = [0, 1, 2, 3];
        desc.m_RtvOutputFormat = good;
        resize(desc, "R8G8B8A8_UNORM");
        let out = eng.output(good);
        let bytes = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "before the refused formats");
        compare("RGBA8 before the refused formats", &decode(good, &bytes), &all, |p| ao[p], |v| tolerance(good, v));

        for bad in [vk::Format::R8G8_UNORM, vk::Format::R32G32B32A32_UINT, vk::Format::D32_SFLOAT] {
            desc.m_RtvOutputFormat = bad;
            expect_code(AO_Resize(desc), Rc::AO_RETURN_CODE_UNSUPPORTED_FORMAT, &format!("AO_Resize with m_RtvOutputFormat {bad:?}"));
            // Render with the refused format is refused too and records nothing (the views
            // are the RGBA8 ones: the library must refuse on the format before it uses them).
            let cmd = eng.begin();
            point(desc, cmd, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
            let rc = AO_Render(desc);
            eng.submit_wait(&[cmd]);
            assert!(
                rc == Rc::AO_RETURN_CODE_UNSUPPORTED_FORMAT || rc == Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
                "AO_Render with the refused m_RtvOutputFormat {bad:?} returned {} (UNSUPPORTED_FORMAT or RESIZE_REQUIRED expected)",
                code_name(rc)
            );
        }

        // "On failure the context keeps what it had": the RGBA8 output still renders, no Resize.
        desc.m_RtvOutputFormat = good;
        let bytes = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            Some([0.0; 4]), "RGBA8 after the refused Resizes, no new Resize");
        compare("RGBA8 after the refused Resizes (no Resize)", &decode(good, &bytes), &all, |p| ao[p], |v| tolerance(good, v));

        // And after a Resize back.
        resize(desc, "back to R8G8B8A8_UNORM");
        let bytes = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            Some([0.0; 4]), "RGBA8 after the Resize back");
        let worst = compare("RGBA8 after the Resize back", &decode(good, &bytes), &all, |p| ao[p], |v| tolerance(good, v));
        eprintln!("  RGBA8 after the Resize back: max |engine - host| = {worst:.3e}");

        // A supported format that this Resize did not build: RESIZE_REQUIRED, nothing recorded.
        desc.m_RtvOutputFormat = vk::Format::B8G8R8A8_UNORM;
        render_refused(&mut eng, desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "m_RtvOutputFormat changed from R8G8B8A8_UNORM to B8G8R8A8_UNORM without Resize");
        desc.m_RtvOutputFormat = good;
    }
    finish(start, validation_before, "unsupported_formats_are_refused_at_resize");
}

/// m_OutputChannelsFlag: G only leaves R, B, A as cleared; 0 writes all four (AMD's meaning,
/// the same configuration as 0xF); R only on BGRA8 writes the logical R (memory byte 2).
#[test]
fn channel_mask_writes_only_the_masked_channels() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let scene = scenes::render(SceneKind::Room, W, H);
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    let ao = host_ao(&mut runner, &scene);
    {
        let mut eng = Engine::new(&runner.desc);
        let depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
        let desc = &mut runner.desc;
        let clear_bytes = [10u8, 20, 30, 40];
        let clear = clear_bytes.map(|b| b as f32 / 255.0);
        let names = ["R", "G", "B", "A"];

        for (format, mask) in [
            (vk::Format::R8G8B8A8_UNORM, 2u32),
            (vk::Format::R8G8B8A8_UNORM, 0),
            (vk::Format::B8G8R8A8_UNORM, 1),
            (vk::Format::B8G8R8A8_UNORM, 0b1010),
        ] {
            desc.m_RtvOutputFormat = format;
            desc.m_OutputChannelsFlag = mask;
            resize(desc, &format!("{format:?} mask {mask:#x}"));
            let out = eng.output(format);
            let what = format!("{format:?} mask {mask:#x}");
            let bytes = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::UNDEFINED, Some(clear), &what);
            let written: Vec<usize> = (0..4).filter(|c| mask == 0 || mask & (1 << c) != 0).collect();
            let kept: Vec<usize> = (0..4).filter(|c| !written.contains(c)).collect();
            for (p, t) in rgba8(format, &bytes).iter().enumerate() {
                for &c in &kept {
                    assert_eq!(
                        t[c], clear_bytes[c],
                        "{what}: channel {} outside the mask changed at pixel ({}, {}): {} instead of the cleared {}",
                        names[c], p % W as usize, p / W as usize, t[c], clear_bytes[c]
                    );
                }
            }
            let worst = compare(&what, &decode(format, &bytes), &written, |p| ao[p], |v| tolerance(format, v));
            eprintln!("  {what}: written {:?}, kept {:?} exactly, max |engine - host| = {worst:.3e}",
                written.iter().map(|&c| names[c]).collect::<Vec<_>>(), kept.iter().map(|&c| names[c]).collect::<Vec<_>>());

            if mask == 0 {
                // 0 and 0xF are the same configuration: no Resize needed between them.
                desc.m_OutputChannelsFlag = 0xF;
                let bytes15 = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    Some(clear), &format!("{format:?} mask 0xF after a Resize with mask 0"));
                assert!(bytes15 == bytes, "{format:?}: mask 0xF after a Resize with mask 0 wrote something else than mask 0");
            }
        }
        desc.m_OutputChannelsFlag = 0xF;
    }
    finish(start, validation_before, "channel_mask_writes_only_the_masked_channels");
}

/// A multiplying blend state: each channel == clear * AO. Changing the state's content (through
/// the same pointer), its write mask, dropping it, or changing the channel mask without a
/// blend state, all without Resize: RESIZE_REQUIRED with nothing recorded. The same content at
/// another address is the same configuration.
#[test]
fn blend_state_multiplies_and_is_checked_at_render() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let scene = scenes::render(SceneKind::Room, W, H);
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    let ao = host_ao(&mut runner, &scene);
    let multiply = vk::PipelineColorBlendAttachmentState {
        blend_enable: vk::TRUE,
        src_color_blend_factor: vk::BlendFactor::DST_COLOR,
        dst_color_blend_factor: vk::BlendFactor::ZERO,
        color_blend_op: vk::BlendOp::ADD,
        src_alpha_blend_factor: vk::BlendFactor::DST_COLOR,
        dst_alpha_blend_factor: vk::BlendFactor::ZERO,
        alpha_blend_op: vk::BlendOp::ADD,
        color_write_mask: vk::ColorComponentFlags::RGBA,
    };
    // The library reads the state through the desc's pointer: keep it at a fixed address and
    // change it only through that pointer.
    let mut owned = Box::new(multiply);
    let blend: *mut vk::PipelineColorBlendAttachmentState = &mut *owned;
    {
        let mut eng = Engine::new(&runner.desc);
        let depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
        let desc = &mut runner.desc;
        let format = vk::Format::R8G8B8A8_UNORM;
        let clear_bytes = [200u8, 100, 50, 255];
        let clear = clear_bytes.map(|b| b as f32 / 255.0);
        desc.m_RtvOutputFormat = format;
        desc.m_pOutputBlendState = blend;
        resize(desc, "RGBA8 with the multiply blend state");
        let out = eng.output(format);
        let bytes = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::UNDEFINED, Some(clear), "multiply blend");
        let texels = decode(format, &bytes);
        let mut worst = 0.0f32;
        for c in 0..4 {
            let what = format!("multiply blend into ({}, {}, {}, {})/255", clear_bytes[0], clear_bytes[1], clear_bytes[2], clear_bytes[3]);
            worst = worst.max(compare(&what, &texels, &[c], |p| clear[c] * ao[p], |_| 2.0 / 255.0));
        }
        eprintln!("  multiply blend: max |engine - clear * host| = {worst:.3e}");

        // Changed content through the same pointer: RESIZE_REQUIRED, nothing recorded.
        unsafe { (*blend).dst_color_blend_factor = vk::BlendFactor::ONE };
        render_refused(&mut eng, desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state's dst colour factor changed to ONE without Resize");
        unsafe { *blend = multiply };
        unsafe { (*blend).color_write_mask = vk::ColorComponentFlags::R };
        render_refused(&mut eng, desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state's write mask changed to R without Resize");
        unsafe { *blend = multiply };
        desc.m_pOutputBlendState = std::ptr::null();
        render_refused(&mut eng, desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state pointer set to NULL without Resize");

        // The same content at another address renders (the state is compared, not the pointer).
        let copy = multiply;
        desc.m_pOutputBlendState = &copy;
        let again = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, Some(clear),
            "the same blend state at another address");
        assert!(again == bytes, "the same blend state at another address wrote something else");

        // No blend state: changing the channel mask without Resize is refused too.
        desc.m_pOutputBlendState = std::ptr::null();
        desc.m_OutputChannelsFlag = 0xF;
        resize(desc, "RGBA8 without blend state, mask 0xF");
        let plain = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, Some(clear), "RGBA8 mask 0xF");
        compare("RGBA8 mask 0xF after the blend state", &decode(format, &plain), &[0, 1, 2, 3], |p| ao[p], |v| tolerance(format, v));
        desc.m_OutputChannelsFlag = 2;
        render_refused(&mut eng, desc, &depth, &out, &plain, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "m_OutputChannelsFlag changed from 0xF to G without Resize");
        // A blend state appearing without Resize is refused as well.
        desc.m_OutputChannelsFlag = 0xF;
        desc.m_pOutputBlendState = blend;
        render_refused(&mut eng, desc, &depth, &out, &plain, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state set without Resize");
        desc.m_pOutputBlendState = std::ptr::null();
    }
    drop(owned);
    finish(start, validation_before, "blend_state_multiplies_and_is_checked_at_render");
}

/// Two frames in flight: AO_Render recorded into two command buffers (different depth images:
/// Room and Stairs, different output images), both submitted before either is waited on. Each
/// output must hold its own scene's AO (the library's AO image is shared between them).
#[test]
fn two_frames_in_flight() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let room = scenes::render(SceneKind::Room, W, H);
    let stairs = scenes::render(SceneKind::Stairs, W, H);
    assert_eq!(room.camera, stairs.camera, "both scenes must share the camera (one desc)");
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    let ao_room = host_ao(&mut runner, &room);
    let ao_stairs = host_ao(&mut runner, &stairs);
    let differing = ao_room.iter().zip(&ao_stairs).filter(|(a, b)| (*a - *b).abs() > 4.0 / 255.0).count();
    assert!(differing > N / 10, "Room and Stairs AO differ in only {differing} texels: a mix-up would go unnoticed");
    {
        let mut eng = Engine::new(&runner.desc);
        let depth_room = eng.depth_image(vk::Format::R32_SFLOAT, &room.depth);
        let depth_stairs = eng.depth_image(vk::Format::R32_SFLOAT, &stairs.depth);
        let desc = &mut runner.desc;
        let format = vk::Format::R8G8B8A8_UNORM;
        desc.m_RtvOutputFormat = format;
        resize(desc, "RGBA8");
        let frames = [("Room", &depth_room, &ao_room), ("Stairs", &depth_stairs, &ao_stairs)];
        for round in 0..2 {
            let mut cmds = Vec::new();
            let mut reads = Vec::new();
            for (name, depth, _) in frames {
                let out = eng.output(format);
                let cmd = eng.begin();
                point(desc, cmd, depth, &out, vk::ImageLayout::UNDEFINED);
                expect_code(AO_Render(desc), Rc::AO_RETURN_CODE_SUCCESS, &format!("AO_Render ({name}, round {round})"));
                reads.push(eng.readback(cmd, &out));
                cmds.push(cmd);
            }
            eng.submit_wait(&cmds);
            for ((name, _, ao), buf) in frames.iter().zip(&reads) {
                let what = format!("frame in flight {name}, round {round}");
                let worst = compare(&what, &decode(format, &eng.bytes(buf)), &[0, 1, 2, 3], |p| ao[p], |v| tolerance(format, v));
                eprintln!("  {what}: max |engine - host| = {worst:.3e}");
            }
        }
    }
    finish(start, validation_before, "two_frames_in_flight");
}

/// AO_Render returns RESIZE_REQUIRED when the output format or mask differs from the last
/// AO_Resize, even when the host-memory path has built a pipeline for that configuration.
#[test]
fn host_paths_output_configuration_still_needs_resize() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let scene = scenes::render(SceneKind::Room, W, H);
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    let _ao = host_ao(&mut runner, &scene);
    {
        let mut eng = Engine::new(&runner.desc);
        let depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
        let desc = &mut runner.desc;
        let format = vk::Format::R32_SFLOAT;
        desc.m_RtvOutputFormat = format;
        desc.m_OutputChannelsFlag = 1;
        resize(desc, "R32_SFLOAT mask R");
        let out = eng.output(format);
        let bytes = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "R32_SFLOAT mask R");
        desc.m_RtvOutputFormat = vk::Format::R8G8B8A8_UNORM;
        desc.m_OutputChannelsFlag = 0xF;
        resize(desc, "R8G8B8A8_UNORM mask 0xF");
        desc.m_RtvOutputFormat = format;
        desc.m_OutputChannelsFlag = 1;
        render_refused(&mut eng, desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "R32_SFLOAT mask R after AO_Resize built R8G8B8A8_UNORM mask 0xF");
        desc.m_OutputChannelsFlag = 0xF;
    }
    finish(start, validation_before, "host_paths_output_configuration_still_needs_resize");
}

/// m_EnableCapture on the engine path: the frame's depth and output are copied in its own
/// command buffer, AO_Render does not wait, and the next call on the context writes the files.
/// The captured AO is the engine image's R32 values bit for bit, the captured depth the
/// engine's, and the capture replays through the host path to the same AO.
#[test]
fn capture_of_an_engine_frame_replays_exactly() {
    let _gpu = gpu_lock();
    let start = Instant::now();
    let scene = scenes::render(SceneKind::Room, W, H);
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let validation_before = AO_GetValidationMessageCount();
    host_ao(&mut runner, &scene); // configures the desc for the scene
    let root = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("capture-engine-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::env::set_var(amd_ao::capture::ENV_CAPTURE_DIR, &root);
    {
        let mut eng = Engine::new(&runner.desc);
        let depth = eng.depth_image(vk::Format::D32_SFLOAT, &scene.depth);
        let desc = &mut runner.desc;
        let format = vk::Format::R32_SFLOAT;
        desc.m_RtvOutputFormat = format;
        resize(desc, "R32_SFLOAT");
        let out = eng.output(format);
        desc.m_EnableCapture = true;
        let captured = render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "captured frame");
        assert!(!root.join("capture_0000").exists(), "AO_Render itself writes no file");
        desc.m_EnableCapture = false;
        render_frame(&mut eng, desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, None, "next frame");
        let dir = root.join("capture_0000");
        let c = amd_ao::testkit::replay::load(&dir).unwrap_or_else(|e| panic!("{e}"));
        assert!(!root.join("capture_0001").exists(), "only the flagged frame is captured");
        let engine: Vec<f32> = decode(format, &captured).iter().map(|t| t[0]).collect();
        assert_eq!(c.ao.len(), N);
        assert!(c.ao.iter().zip(&engine).all(|(a, b)| a.to_bits() == b.to_bits()), "captured AO = the engine image's values");
        assert!(c.depth.iter().zip(&scene.depth).all(|(a, b)| a.to_bits() == b.to_bits()), "captured depth = the engine's");
        for f in ["desc.txt", "depth.png", "ao.png"] {
            assert!(dir.join(f).is_file(), "{f}");
        }
        let r = amd_ao::testkit::replay::replay(&dir).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.max_abs, 0.0, "replay through the host path: {r:?}");
    }
    std::env::remove_var(amd_ao::capture::ENV_CAPTURE_DIR);
    finish(start, validation_before, "capture_of_an_engine_frame_replays_exactly");
}
