//! Images and buffers with their own memory (one allocation each: the library owns a handful).

use super::device::Gpu;
use crate::error::{AoResult, VkResultExt};
use ash::vk;

/// Memory for an object just created (`req` its requirements), bound with `bind`. On failure
/// the memory is freed and `destroy` destroys the object, so the caller has nothing to undo.
fn allocate_bound(
    gpu: &Gpu,
    req: vk::MemoryRequirements,
    props: vk::MemoryPropertyFlags,
    bind: impl FnOnce(vk::DeviceMemory) -> AoResult<()>,
    destroy: impl FnOnce(),
) -> AoResult<vk::DeviceMemory> {
    let memory = match gpu.allocate(req, props) {
        Ok(m) => m,
        Err(e) => {
            destroy();
            return Err(e);
        }
    };
    if let Err(e) = bind(memory) {
        destroy();
        gpu.free(memory, req.size);
        return Err(e);
    }
    Ok(memory)
}

/// A buffer of `size` bytes with memory of `props` bound to it.
fn bound_buffer(
    gpu: &Gpu,
    size: u64,
    usage: vk::BufferUsageFlags,
    props: vk::MemoryPropertyFlags,
) -> AoResult<(vk::Buffer, vk::DeviceMemory, vk::MemoryRequirements)> {
    let d = &gpu.device;
    let info = vk::BufferCreateInfo::default().size(size.max(4)).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
    // SAFETY: a valid create info; the buffer is destroyed on the error path below or by the
    // caller's `destroy`.
    let buffer = crate::vk::fault::guard("vkCreateBuffer", || unsafe { d.create_buffer(&info, None) })?;
    // SAFETY: a live buffer.
    let req = unsafe { d.get_buffer_memory_requirements(buffer) };
    let memory = allocate_bound(
        gpu,
        req,
        props,
        // SAFETY: fresh memory of the buffer's requirements, bound once.
        |m| unsafe { d.bind_buffer_memory(buffer, m, 0) }.vk("vkBindBufferMemory"),
        // SAFETY: the buffer is unused.
        || unsafe { d.destroy_buffer(buffer, None) },
    )?;
    Ok((buffer, memory, req))
}

/// A 2D image, its memory and one view.
pub struct Image {
    pub image: vk::Image,
    pub memory: vk::DeviceMemory,
    /// Bytes of `memory` (counted in `Gpu::allocated`).
    pub bytes: u64,
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub layers: u32,
}

impl Image {
    pub fn new(
        gpu: &Gpu,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> AoResult<Image> {
        Self::with_layers(gpu, format, extent, 0, usage, aspect)
    }

    /// `layers` 0: a plain 2D image and view; n >= 1: n array layers with a 2D_ARRAY view.
    pub fn with_layers(
        gpu: &Gpu,
        format: vk::Format,
        extent: vk::Extent2D,
        layers: u32,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> AoResult<Image> {
        let d = &gpu.device;
        let info = image_info(format, extent, layers.max(1), usage);
        // SAFETY: a valid create info; the image is destroyed on the error paths below or in
        // `destroy`.
        let image = crate::vk::fault::guard("vkCreateImage", || unsafe { d.create_image(&info, None) })?;
        // SAFETY: a live image.
        let req = unsafe { d.get_image_memory_requirements(image) };
        let memory = allocate_bound(
            gpu,
            req,
            vk::MemoryPropertyFlags::DEVICE_LOCAL,
            // SAFETY: fresh memory of the image's requirements, bound once.
            |m| unsafe { d.bind_image_memory(image, m, 0) }.vk("vkBindImageMemory"),
            // SAFETY: the image is unused.
            || unsafe { d.destroy_image(image, None) },
        )?;
        let mut range = subresource(aspect);
        range.layer_count = layers.max(1);
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(if layers == 0 { vk::ImageViewType::TYPE_2D } else { vk::ImageViewType::TYPE_2D_ARRAY })
            .format(format)
            .subresource_range(range);
        // SAFETY: a valid create info over the live, bound image.
        let view = match crate::vk::fault::guard("vkCreateImageView", || unsafe { d.create_image_view(&view_info, None) }) {
            Ok(v) => v,
            Err(e) => {
                // SAFETY: the image and its memory are unused.
                unsafe { d.destroy_image(image, None) };
                gpu.free(memory, req.size);
                return Err(e);
            }
        };
        Ok(Image { image, memory, bytes: req.size, view, format, extent, layers: layers.max(1) })
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        // SAFETY: the GPU is idle with respect to this image (callers wait first).
        unsafe {
            gpu.device.destroy_image_view(self.view, None);
            gpu.device.destroy_image(self.image, None);
            gpu.free(self.memory, self.bytes);
        }
        self.view = vk::ImageView::null();
        self.image = vk::Image::null();
        self.memory = vk::DeviceMemory::null();
    }
}

/// The write of binding `binding` of `set`, of type `ty`; the caller adds the one descriptor
/// (`.image_info`, `.buffer_info` or `.texel_buffer_view`).
pub fn descriptor_write<'a>(set: vk::DescriptorSet, binding: u32, ty: vk::DescriptorType) -> vk::WriteDescriptorSet<'a> {
    vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(ty)
}

/// A single-mip, optimally tiled, exclusive 2D image starting UNDEFINED: the only kind the
/// library and its test engine create.
pub fn image_info(
    format: vk::Format,
    extent: vk::Extent2D,
    layers: u32,
    usage: vk::ImageUsageFlags,
) -> vk::ImageCreateInfo<'static> {
    vk::ImageCreateInfo::default()
        .image_type(vk::ImageType::TYPE_2D)
        .format(format)
        .extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })
        .mip_levels(1)
        .array_layers(layers)
        .samples(vk::SampleCountFlags::TYPE_1)
        .tiling(vk::ImageTiling::OPTIMAL)
        .usage(usage)
        .sharing_mode(vk::SharingMode::EXCLUSIVE)
        .initial_layout(vk::ImageLayout::UNDEFINED)
}

/// A colour-image barrier on mip 0 / layer 0, with no queue-family transfer (for tools that
/// record their own copies; the library's passes use `vk::barrier`).
pub fn color_barrier(
    image: vk::Image,
    old: vk::ImageLayout,
    new: vk::ImageLayout,
    src: vk::AccessFlags,
    dst: vk::AccessFlags,
) -> vk::ImageMemoryBarrier<'static> {
    image_barrier(image, vk::ImageAspectFlags::COLOR, old, new, src, dst)
}

/// As [`color_barrier`], on the `aspect` of the image.
pub fn image_barrier(
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    old: vk::ImageLayout,
    new: vk::ImageLayout,
    src: vk::AccessFlags,
    dst: vk::AccessFlags,
) -> vk::ImageMemoryBarrier<'static> {
    vk::ImageMemoryBarrier::default()
        .old_layout(old)
        .new_layout(new)
        .src_access_mask(src)
        .dst_access_mask(dst)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(subresource(aspect))
}

pub fn subresource(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange { aspect_mask: aspect, base_mip_level: 0, level_count: 1, base_array_layer: 0, layer_count: 1 }
}

/// Every layer of a colour image.
pub fn all_layers() -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: vk::REMAINING_ARRAY_LAYERS,
    }
}

/// A device-local buffer and its memory.
pub struct Buffer {
    pub buffer: vk::Buffer,
    pub memory: vk::DeviceMemory,
    /// Bytes of `memory` (counted in `Gpu::allocated`).
    pub bytes: u64,
    pub size: u64,
}

impl Buffer {
    pub fn new(gpu: &Gpu, size: u64, usage: vk::BufferUsageFlags) -> AoResult<Buffer> {
        let (buffer, memory, req) = bound_buffer(gpu, size, usage, vk::MemoryPropertyFlags::DEVICE_LOCAL)?;
        Ok(Buffer { buffer, memory, bytes: req.size, size })
    }

    /// The GPU must be done with the buffer (device idle).
    pub fn destroy(&mut self, gpu: &Gpu) {
        free_buffer(gpu, &mut self.buffer, &mut self.memory, self.bytes);
    }
}

/// A host-visible, coherent buffer, persistently mapped.
pub struct HostBuffer {
    pub buffer: vk::Buffer,
    pub memory: vk::DeviceMemory,
    /// Bytes of `memory` (counted in `Gpu::allocated`).
    pub bytes: u64,
    pub mapped: *mut u8,
    pub size: u64,
}

impl HostBuffer {
    pub fn new(gpu: &Gpu, size: u64, usage: vk::BufferUsageFlags) -> AoResult<HostBuffer> {
        let want = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
        let (buffer, memory, req) = bound_buffer(gpu, size, usage, want)?;
        let d = &gpu.device;
        // SAFETY: host-visible memory, mapped once, unmapped when it is freed.
        let mapped = match unsafe { d.map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty()) }.vk("vkMapMemory") {
            Ok(p) => p as *mut u8,
            Err(e) => {
                // SAFETY: the buffer and its memory are unused.
                unsafe { d.destroy_buffer(buffer, None) };
                gpu.free(memory, req.size);
                return Err(e);
            }
        };
        Ok(HostBuffer { buffer, memory, bytes: req.size, mapped, size })
    }

    /// The GPU must be done with the buffer (callers wait on their fence first).
    pub fn destroy(&mut self, gpu: &Gpu) {
        free_buffer(gpu, &mut self.buffer, &mut self.memory, self.bytes);
        self.mapped = std::ptr::null_mut();
    }
}

/// Destroys a buffer, frees its memory (freeing unmaps it) and nulls both handles. The caller
/// guarantees the GPU is done with it.
fn free_buffer(gpu: &Gpu, buffer: &mut vk::Buffer, memory: &mut vk::DeviceMemory, bytes: u64) {
    // SAFETY: the caller's guarantee above; null handles are ignored.
    unsafe {
        gpu.device.destroy_buffer(*buffer, None);
        gpu.free(*memory, bytes);
    }
    *buffer = vk::Buffer::null();
    *memory = vk::DeviceMemory::null();
}
