//! Pipeline barriers from small descriptions: what the previous use of a resource did (stage
//! and access) and what the next one does, with an optional image layout transition. Passes
//! say which dependency they need; this module records it.

use super::device::Gpu;
use ash::vk;

/// One side of a dependency: the pipeline stages and the memory accesses made there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Access {
    pub stage: vk::PipelineStageFlags,
    pub access: vk::AccessFlags,
}

impl Access {
    pub const fn new(stage: vk::PipelineStageFlags, access: vk::AccessFlags) -> Access {
        Access { stage, access }
    }
}

/// An image's layout change (the whole colour image: mip 0, the given layers).
#[derive(Clone, Copy, Debug)]
pub struct Transition {
    pub image: vk::Image,
    pub old: vk::ImageLayout,
    pub new: vk::ImageLayout,
    pub range: vk::ImageSubresourceRange,
}

/// Everything recorded before that made `prev` happens before `next`; with `image`, the
/// accesses apply to that image and its layout changes, otherwise to all memory.
#[derive(Clone, Copy, Debug)]
pub struct Barrier {
    pub prev: Access,
    pub next: Access,
    pub image: Option<Transition>,
}

impl Barrier {
    pub const fn memory(prev: Access, next: Access) -> Barrier {
        Barrier { prev, next, image: None }
    }

    pub const fn image(prev: Access, next: Access, t: Transition) -> Barrier {
        Barrier { prev, next, image: Some(t) }
    }
}

/// Compute shaders wrote.
pub const COMPUTE_WRITE: Access = Access::new(vk::PipelineStageFlags::COMPUTE_SHADER, vk::AccessFlags::SHADER_WRITE);
/// Compute shaders read and write.
pub const COMPUTE_READ_WRITE: Access = Access::new(
    vk::PipelineStageFlags::COMPUTE_SHADER,
    vk::AccessFlags::from_raw(vk::AccessFlags::SHADER_READ.as_raw() | vk::AccessFlags::SHADER_WRITE.as_raw()),
);

fn memory_barrier(b: &Barrier) -> vk::MemoryBarrier<'static> {
    vk::MemoryBarrier::default().src_access_mask(b.prev.access).dst_access_mask(b.next.access)
}

fn image_barrier(b: &Barrier, t: &Transition) -> vk::ImageMemoryBarrier<'static> {
    vk::ImageMemoryBarrier::default()
        .old_layout(t.old)
        .new_layout(t.new)
        .src_access_mask(b.prev.access)
        .dst_access_mask(b.next.access)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(t.image)
        .subresource_range(t.range)
}

fn pipeline_barrier(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    src: vk::PipelineStageFlags,
    dst: vk::PipelineStageFlags,
    memory: &[vk::MemoryBarrier],
    images: &[vk::ImageMemoryBarrier],
) {
    // SAFETY: cmd is recording outside a render pass (the callers' contract); the images are
    // live handles the library created or was given for this frame.
    unsafe { gpu.device.cmd_pipeline_barrier(cmd, src, dst, vk::DependencyFlags::empty(), memory, &[], images) };
}

/// Records one barrier.
pub fn record(gpu: &Gpu, cmd: vk::CommandBuffer, b: &Barrier) {
    // Every frame records a dozen of these: no allocation.
    match &b.image {
        None => pipeline_barrier(gpu, cmd, b.prev.stage, b.next.stage, &[memory_barrier(b)], &[]),
        Some(t) => pipeline_barrier(gpu, cmd, b.prev.stage, b.next.stage, &[], &[image_barrier(b, t)]),
    }
}

/// Records several barriers as one vkCmdPipelineBarrier (their stages joined).
pub fn record_all(gpu: &Gpu, cmd: vk::CommandBuffer, bs: &[Barrier]) {
    let src = bs.iter().fold(vk::PipelineStageFlags::empty(), |s, b| s | b.prev.stage);
    let dst = bs.iter().fold(vk::PipelineStageFlags::empty(), |s, b| s | b.next.stage);
    let memory: Vec<vk::MemoryBarrier> = bs.iter().filter(|b| b.image.is_none()).map(memory_barrier).collect();
    let images: Vec<vk::ImageMemoryBarrier> = bs.iter().filter_map(|b| b.image.as_ref().map(|t| image_barrier(b, t))).collect();
    pipeline_barrier(gpu, cmd, src, dst, &memory, &images);
}
