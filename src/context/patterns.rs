//! The random patterns of the random-tap kernels (set 2): a storage buffer of ivec2 and an
//! R8G8_SINT texel buffer, made when a plan first uses random taps.

use crate::error::AoResult;
use crate::vk::device::Gpu;
use crate::vk::fault::guard;
use crate::vk::resources::{descriptor_write, HostBuffer};
use ash::vk;

pub(super) struct Patterns {
    ivec2: HostBuffer,
    bytes: HostBuffer,
    view: vk::BufferView,
    pool: vk::DescriptorPool,
    pub set: vk::DescriptorSet,
}

/// A host buffer holding `data`.
fn filled<T: Copy>(gpu: &Gpu, data: &[T], usage: vk::BufferUsageFlags) -> AoResult<HostBuffer> {
    let bytes = std::mem::size_of_val(data);
    let b = HostBuffer::new(gpu, bytes as u64, usage)?;
    // SAFETY: the buffer is mapped, coherent and at least `bytes` long; `data` is plain
    // integers (the pattern tables), all initialised.
    unsafe { std::ptr::copy_nonoverlapping(data.as_ptr() as *const u8, b.mapped, bytes) };
    Ok(b)
}

impl Patterns {
    pub(super) fn new(gpu: &Gpu, layout: vk::DescriptorSetLayout) -> AoResult<Patterns> {
        let mut ivec2 = filled(gpu, &crate::patterns::random_patterns_ivec2(), vk::BufferUsageFlags::STORAGE_BUFFER)?;
        let bytes = match filled(gpu, &crate::patterns::random_patterns_i8(), vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER) {
            Ok(b) => b,
            Err(e) => {
                ivec2.destroy(gpu);
                return Err(e);
            }
        };
        let mut p = Patterns { ivec2, bytes, view: vk::BufferView::null(), pool: vk::DescriptorPool::null(), set: vk::DescriptorSet::null() };
        if let Err(e) = p.create(gpu, layout) {
            p.destroy(gpu);
            return Err(e);
        }
        Ok(p)
    }

    fn create(&mut self, gpu: &Gpu, layout: vk::DescriptorSetLayout) -> AoResult<()> {
        let d = &gpu.device;
        let vi = vk::BufferViewCreateInfo::default().buffer(self.bytes.buffer).format(vk::Format::R8G8_SINT).range(vk::WHOLE_SIZE);
        // SAFETY: a valid create info over a live buffer; destroyed in `destroy`.
        self.view = guard("vkCreateBufferView", || unsafe { d.create_buffer_view(&vi, None) })?;
        let per_set = [(vk::DescriptorType::STORAGE_BUFFER, 1), (vk::DescriptorType::UNIFORM_TEXEL_BUFFER, 1)];
        self.pool = crate::vk::pipeline::descriptor_pool(gpu, 1, &per_set)?;
        let layouts = [layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.pool).set_layouts(&layouts);
        // SAFETY: a valid allocate info; the pool has room for the one set.
        self.set = guard("vkAllocateDescriptorSets", || unsafe { d.allocate_descriptor_sets(&alloc) })?[0];
        let binfo = [vk::DescriptorBufferInfo { buffer: self.ivec2.buffer, offset: 0, range: vk::WHOLE_SIZE }];
        let views = [self.view];
        let writes = [
            descriptor_write(self.set, 0, vk::DescriptorType::STORAGE_BUFFER).buffer_info(&binfo),
            descriptor_write(self.set, 1, vk::DescriptorType::UNIFORM_TEXEL_BUFFER).texel_buffer_view(&views),
        ];
        // SAFETY: the set is new and not in use; the buffer and view are live.
        unsafe { d.update_descriptor_sets(&writes, &[]) };
        Ok(())
    }

    pub(super) fn destroy(&mut self, gpu: &Gpu) {
        // SAFETY: the device is idle; null handles are ignored.
        unsafe {
            gpu.device.destroy_descriptor_pool(self.pool, None);
            gpu.device.destroy_buffer_view(self.view, None);
        }
        self.pool = vk::DescriptorPool::null();
        self.view = vk::BufferView::null();
        self.bytes.destroy(gpu);
        self.ivec2.destroy(gpu);
    }
}
