//! The engine path as a test plays the engine: its own Vulkan objects on a device (the one
//! AO_Initialize made, or one the engine creates and hands the library), its own command
//! buffers, depth and output images, the desc's per-frame fields pointed at them, AO_Render
//! recorded, submitted and the output read back.
//!
//! Test code: a Vulkan failure here is a failed test, so it panics with the call's name.
//! Everything it creates is destroyed in `Drop`, before the device when the engine owns it;
//! drop the engine before the context that owns an embedded device is released.

use crate::ffi::api::{AO_GetReturnCodeString, AO_GetValidationMessageCount, AO_Render};
use crate::ffi::desc::{AO_DESC, AO_RETURN_CODE};
use crate::testkit::runner::{HostRunner, RunConfig};
use crate::testkit::scenes::{self, Scene, SceneKind};
use ash::vk;
use std::sync::{Mutex, MutexGuard};

/// One GPU test at a time in a test binary: the validation env var and one lavapipe device on
/// few cores are shared.
static GPU: Mutex<()> = Mutex::new(());

/// The GPU lock (a test that panicked while holding it does not stop the others).
pub fn gpu_lock() -> MutexGuard<'static, ()> {
    GPU.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The host-path tests' set-up: the GPU lock and a host runner with validation on.
pub fn validated_runner() -> (MutexGuard<'static, ()>, HostRunner) {
    let lock = gpu_lock();
    (lock, HostRunner::new(true).expect("init"))
}

/// As [`validated_runner`], with `kind` rendered at `width` × `height` and run once with
/// `valleys` taps (so that the context is sized and configured).
pub fn rendered(kind: SceneKind, width: u32, height: u32, valleys: usize) -> (MutexGuard<'static, ()>, HostRunner, Scene) {
    let (lock, mut runner) = validated_runner();
    let scene = scenes::render(kind, width, height);
    runner.run(&scene, &RunConfig::new(valleys, None)).expect("the first render");
    (lock, runner, scene)
}

/// An image with its own memory and a 2D view of `aspect`.
#[derive(Clone, Copy, Debug)]
pub struct Img {
    pub image: vk::Image,
    pub memory: vk::DeviceMemory,
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub aspect: vk::ImageAspectFlags,
}

/// A host-visible, coherent buffer, mapped for its whole life.
#[derive(Clone, Copy, Debug)]
pub struct Buf {
    pub buffer: vk::Buffer,
    pub memory: vk::DeviceMemory,
    pub ptr: *mut u8,
    pub size: usize,
}

/// The code's name, from the C entry point an engine would use.
pub fn code_name(rc: AO_RETURN_CODE) -> String {
    let name = AO_GetReturnCodeString(rc as u32);
    assert!(!name.is_null(), "AO_GetReturnCodeString returned NULL");
    // SAFETY: a static NUL-terminated string (the header's promise), checked non-NULL.
    unsafe { std::ffi::CStr::from_ptr(name) }.to_string_lossy().into_owned()
}

/// Bytes per texel of the formats the engine tests use.
pub fn texel_bytes(format: vk::Format) -> usize {
    match format {
        vk::Format::R8_UNORM => 1,
        vk::Format::R16_SFLOAT => 2,
        vk::Format::R8G8B8A8_UNORM | vk::Format::B8G8R8A8_UNORM | vk::Format::R32_SFLOAT | vk::Format::D32_SFLOAT => 4,
        vk::Format::R16G16B16A16_SFLOAT => 8,
        f => panic!("no texel size for {f:?}"),
    }
}

pub fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange { aspect_mask: aspect, base_mip_level: 0, level_count: 1, base_array_layer: 0, layer_count: 1 }
}

/// The engine: device, queue, a command pool and what it created on them, all of one size.
pub struct Engine {
    entry: ash::Entry,
    instance: ash::Instance,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub family: u32,
    pub width: u32,
    pub height: u32,
    memory: vk::PhysicalDeviceMemoryProperties,
    pool: vk::CommandPool,
    images: Vec<Img>,
    buffers: Vec<Buf>,
    /// The instance and device were created here (destroyed in Drop), not by AO_Initialize.
    owned: bool,
}

impl Engine {
    /// On the embedded instance and device that AO_Initialize (m_pDevice NULL) wrote into `desc`.
    pub fn attach(desc: &AO_DESC, width: u32, height: u32) -> Engine {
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
        let (physical, queue, family) = (desc.m_pPhysicalDevice, desc.m_pQueue, desc.m_QueueFamilyIndex);
        Engine::with(entry, instance, physical, device, queue, family, width, height, false)
    }

    /// Creates the engine's own Vulkan 1.3 instance and device (queue family 0, dynamic
    /// rendering, extended storage-image formats and VK_KHR_push_descriptor, what the library
    /// needs), on the ICD of `VK_ICD_FILENAMES` (lavapipe when unset).
    /// [`give_to`](Self::give_to) hands it to a desc.
    pub fn create(width: u32, height: u32) -> Engine {
        Engine::create_with(width, height, true)
    }

    /// As [`create`](Self::create); `push_descriptor` false leaves VK_KHR_push_descriptor off
    /// (a device AO_Initialize must refuse).
    pub fn create_with(width: u32, height: u32, push_descriptor: bool) -> Engine {
        if std::env::var_os("VK_ICD_FILENAMES").is_none() {
            std::env::set_var("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json");
        }
        // SAFETY: plain instance and device creation; destroyed in Drop.
        unsafe {
            let entry = ash::Entry::load().expect("cannot load libvulkan.so.1");
            let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
            let instance = entry.create_instance(&vk::InstanceCreateInfo::default().application_info(&app), None).expect("vkCreateInstance");
            let physical = instance.enumerate_physical_devices().expect("vkEnumeratePhysicalDevices")[0];
            let prio = [1.0f32];
            let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(0).queue_priorities(&prio)];
            let mut f13 = vk::PhysicalDeviceVulkan13Features::default().dynamic_rendering(true);
            let features = vk::PhysicalDeviceFeatures::default().shader_storage_image_extended_formats(true);
            let extensions = [ash::khr::push_descriptor::NAME.as_ptr()];
            let info = vk::DeviceCreateInfo::default()
                .queue_create_infos(&queues)
                .enabled_features(&features)
                .enabled_extension_names(if push_descriptor { &extensions } else { &[] })
                .push_next(&mut f13);
            let device = instance.create_device(physical, &info, None).expect("vkCreateDevice");
            let queue = device.get_device_queue(0, 0);
            Engine::with(entry, instance, physical, device, queue, 0, width, height, true)
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn with(
        entry: ash::Entry,
        instance: ash::Instance,
        physical: vk::PhysicalDevice,
        device: ash::Device,
        queue: vk::Queue,
        family: u32,
        width: u32,
        height: u32,
        owned: bool,
    ) -> Engine {
        // SAFETY: live instance and device.
        let memory = unsafe { instance.get_physical_device_memory_properties(physical) };
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(family).flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let pool = unsafe { device.create_command_pool(&info, None) }.expect("vkCreateCommandPool");
        Engine { entry, instance, physical, device, queue, family, width, height, memory, pool, images: vec![], buffers: vec![], owned }
    }

    pub fn entry(&self) -> &ash::Entry {
        &self.entry
    }

    pub fn instance(&self) -> &ash::Instance {
        &self.instance
    }

    /// Writes this engine's instance, physical device, device, queue and family into `desc`
    /// (for AO_Initialize on the engine's device).
    pub fn give_to(&self, desc: &mut AO_DESC) {
        desc.m_pInstance = self.instance.handle();
        desc.m_pPhysicalDevice = self.physical;
        desc.m_pDevice = self.device.handle();
        desc.m_pQueue = self.queue;
        desc.m_QueueFamilyIndex = self.family;
    }

    /// Texels of one image.
    pub fn texels(&self) -> usize {
        (self.width * self.height) as usize
    }

    fn memory_type(&self, bits: u32, want: vk::MemoryPropertyFlags) -> u32 {
        (0..self.memory.memory_type_count)
            .find(|&i| bits & (1 << i) != 0 && self.memory.memory_types[i as usize].property_flags.contains(want))
            .unwrap_or_else(|| panic!("no memory type with {want:?} in {bits:#b}"))
    }

    /// A width × height image of `format` with its own memory and a 2D view of `aspect`.
    pub fn image(&mut self, format: vk::Format, usage: vk::ImageUsageFlags, aspect: vk::ImageAspectFlags) -> Img {
        let d = &self.device;
        let extent = vk::Extent2D { width: self.width, height: self.height };
        let info = crate::vk::resources::image_info(format, extent, 1, usage);
        // SAFETY: valid create infos; destroyed in Drop.
        unsafe {
            let image = d.create_image(&info, None).unwrap_or_else(|e| panic!("vkCreateImage {format:?}: {e}"));
            let req = d.get_image_memory_requirements(image);
            let alloc = vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(self.memory_type(req.memory_type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL));
            let memory = d.allocate_memory(&alloc, None).expect("vkAllocateMemory (image)");
            d.bind_image_memory(image, memory, 0).expect("vkBindImageMemory");
            let mut img = Img { image, memory, view: vk::ImageView::null(), format, aspect };
            img.view = self.view(&img);
            self.images.push(img);
            img
        }
    }

    /// Another 2D view of `img` (an engine's transient view); the caller destroys it with
    /// [`destroy_view`](Self::destroy_view) once no submitted frame uses it.
    pub fn view(&self, img: &Img) -> vk::ImageView {
        let info = vk::ImageViewCreateInfo::default()
            .image(img.image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(img.format)
            .subresource_range(range(img.aspect));
        // SAFETY: a valid create info on a live image of this device.
        unsafe { self.device.create_image_view(&info, None) }.expect("vkCreateImageView")
    }

    /// Destroys a view from [`view`](Self::view).
    pub fn destroy_view(&self, view: vk::ImageView) {
        // SAFETY: the caller's view, used by no pending submission (submit_wait waited).
        unsafe { self.device.destroy_image_view(view, None) };
    }

    /// An output image: colour attachment, cleared and copied by the test.
    pub fn output(&mut self, format: vk::Format) -> Img {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST;
        self.image(format, usage, vk::ImageAspectFlags::COLOR)
    }

    /// A host-visible, coherent, mapped buffer.
    pub fn buffer(&mut self, size: usize, usage: vk::BufferUsageFlags) -> Buf {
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

    /// The buffer's bytes; call after the submission that wrote them was waited on.
    pub fn bytes(&self, buf: &Buf) -> Vec<u8> {
        assert!(self.buffers.iter().any(|b| b.buffer == buf.buffer), "not this engine's buffer");
        // SAFETY: one of ours (so still mapped, coherent, `size` bytes); the writer was waited on.
        unsafe { std::slice::from_raw_parts(buf.ptr, buf.size) }.to_vec()
    }

    /// A new primary command buffer in the recording state.
    pub fn begin(&self) -> vk::CommandBuffer {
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
    pub fn submit_wait(&self, cmds: &[vk::CommandBuffer]) {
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

    /// One image layout transition with its access scopes.
    #[allow(clippy::too_many_arguments)]
    pub fn barrier(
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
        let b = crate::vk::resources::image_barrier(img.image, img.aspect, old, new, src_access, dst_access);
        // SAFETY: cmd is recording outside a render pass.
        unsafe { self.device.cmd_pipeline_barrier(cmd, src_stage, dst_stage, vk::DependencyFlags::empty(), &[], &[], &[b]) };
    }

    fn copy_region(&self, aspect: vk::ImageAspectFlags) -> vk::BufferImageCopy {
        vk::BufferImageCopy {
            buffer_offset: 0,
            buffer_row_length: 0,
            buffer_image_height: 0,
            image_subresource: vk::ImageSubresourceLayers { aspect_mask: aspect, mip_level: 0, base_array_layer: 0, layer_count: 1 },
            image_offset: vk::Offset3D::default(),
            image_extent: vk::Extent3D { width: self.width, height: self.height, depth: 1 },
        }
    }

    /// A depth image (R32_SFLOAT colour or D32_SFLOAT depth) holding `depth`, left in
    /// SHADER_READ_ONLY_OPTIMAL for the compute pass.
    pub fn depth_image(&mut self, format: vk::Format, depth: &[f32]) -> Img {
        let n = self.texels();
        assert_eq!(depth.len(), n, "depth size");
        let aspect = if format == vk::Format::D32_SFLOAT { vk::ImageAspectFlags::DEPTH } else { vk::ImageAspectFlags::COLOR };
        let img = self.image(format, vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST, aspect);
        let staging = self.buffer(n * 4, vk::BufferUsageFlags::TRANSFER_SRC);
        // SAFETY: the mapping holds n floats.
        unsafe { std::ptr::copy_nonoverlapping(depth.as_ptr(), staging.ptr as *mut f32, n) };
        let cmd = self.begin();
        let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
        self.barrier(cmd, &img, vk::ImageLayout::UNDEFINED, dst, vk::PipelineStageFlags::TOP_OF_PIPE,
            vk::AccessFlags::empty(), vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);
        let region = self.copy_region(aspect);
        // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL.
        unsafe { self.device.cmd_copy_buffer_to_image(cmd, staging.buffer, img.image, dst, &[region]) };
        self.barrier(cmd, &img, dst, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_WRITE, vk::PipelineStageFlags::COMPUTE_SHADER, vk::AccessFlags::SHADER_READ);
        self.submit_wait(&[cmd]);
        img
    }

    /// Moves `img` from `old` to TRANSFER_DST_OPTIMAL and clears it to `rgba` (logical RGBA).
    pub fn clear(&self, cmd: vk::CommandBuffer, img: &Img, old: vk::ImageLayout, rgba: [f32; 4]) {
        let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
        self.barrier(cmd, img, old, dst, vk::PipelineStageFlags::ALL_COMMANDS, vk::AccessFlags::MEMORY_WRITE,
            vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);
        let value = vk::ClearColorValue { float32: rgba };
        // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL with TRANSFER_DST usage.
        unsafe { self.device.cmd_clear_color_image(cmd, img.image, dst, &value, &[range(img.aspect)]) };
    }

    /// Records a copy of `img` (in TRANSFER_SRC_OPTIMAL, where AO_Render leaves it) into a new
    /// host buffer, made visible to the host.
    pub fn readback(&mut self, cmd: vk::CommandBuffer, img: &Img) -> Buf {
        let buf = self.buffer(self.texels() * texel_bytes(img.format), vk::BufferUsageFlags::TRANSFER_DST);
        let to_host = vk::BufferMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(buf.buffer)
            .offset(0)
            .size(vk::WHOLE_SIZE);
        let region = self.copy_region(img.aspect);
        // SAFETY: recording outside a render pass.
        unsafe {
            self.device.cmd_copy_image_to_buffer(cmd, img.image, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, buf.buffer, &[region]);
            self.device.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(), &[], &[to_host], &[]);
        }
        buf
    }

    /// One frame: an optional clear (from `old`), AO_Render (SUCCESS expected), the readback,
    /// submitted and waited on; the output's bytes.
    #[allow(clippy::too_many_arguments)]
    pub fn render_frame(
        &mut self,
        desc: &mut AO_DESC,
        depth: &Img,
        out: &Img,
        old: vk::ImageLayout,
        clear: Option<[f32; 4]>,
        what: &str,
    ) -> Vec<u8> {
        let cmd = self.begin();
        let before = match clear {
            Some(c) => {
                self.clear(cmd, out, old, c);
                vk::ImageLayout::TRANSFER_DST_OPTIMAL
            }
            None => old,
        };
        point(desc, cmd, depth, out, before);
        let rc = AO_Render(desc);
        if rc != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
            self.submit_wait(&[cmd]);
            panic!("AO_Render ({what}) returned {}", code_name(rc));
        }
        let buf = self.readback(cmd, out);
        self.submit_wait(&[cmd]);
        self.bytes(&buf)
    }

    /// AO_Render that must return `want` and record nothing: the command buffer then holds
    /// only a copy of `out` (in TRANSFER_SRC_OPTIMAL since the last frame), which must equal
    /// `previous`, and its submission draws no validation message.
    #[allow(clippy::too_many_arguments)]
    pub fn render_refused(
        &mut self,
        desc: &mut AO_DESC,
        depth: &Img,
        out: &Img,
        previous: &[u8],
        want: AO_RETURN_CODE,
        what: &str,
    ) {
        let count = AO_GetValidationMessageCount();
        let cmd = self.begin();
        point(desc, cmd, depth, out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
        let rc = AO_Render(desc);
        let buf = self.readback(cmd, out);
        self.submit_wait(&[cmd]);
        assert_eq!(rc, want, "AO_Render ({what}): returned {} but {} was expected", code_name(rc), code_name(want));
        assert_eq!(
            AO_GetValidationMessageCount(),
            count,
            "AO_Render ({what}) returned {} but the command buffer it was given drew validation messages at submit",
            code_name(rc)
        );
        assert!(self.bytes(&buf) == previous, "AO_Render ({what}) returned {} but changed the output image", code_name(rc));
    }
}

/// Points the desc's per-frame fields at the engine's command buffer and images (depth read in
/// SHADER_READ_ONLY_OPTIMAL, the output left in TRANSFER_SRC_OPTIMAL for the readback).
pub fn point(desc: &mut AO_DESC, cmd: vk::CommandBuffer, depth: &Img, out: &Img, before: vk::ImageLayout) {
    desc.m_pDeviceContext = cmd;
    desc.m_pSrvDepth = depth.view;
    desc.m_SrvDepthLayout = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
    desc.m_pRtvOutputAO = out.view;
    desc.m_pRtvOutputImage = out.image;
    desc.m_RtvOutputLayoutBefore = before;
    desc.m_RtvOutputLayoutAfter = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
}

impl Drop for Engine {
    fn drop(&mut self) {
        // SAFETY: the device is idle after the wait; everything below was created here.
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
            if self.owned {
                self.device.destroy_device(None);
                self.instance.destroy_instance(None);
            }
        }
    }
}
