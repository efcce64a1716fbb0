//! Tile classification: per layer, the 32x32 tiles with a pixel to compute are listed (with the
//! AO pass's indirect group count); the others keep the clear's 1.

use super::hdao::{HdaoPush, LayerPush, SlicePush};
use super::kernel::{Binding, Groups, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{KernelId, LayerGeom, LayerPlan, PipelineKey};
use crate::vk::barrier::{Access, Barrier, COMPUTE_WRITE};
use ash::vk;

const HDAO: u32 = std::mem::size_of::<HdaoPush>() as u32;
const SLICE: u32 = std::mem::size_of::<SlicePush>() as u32;
use Binding::{Buffer as B, Sampled as S, Storage as W};

pub static KERNELS: &[KernelDesc] = &[
    KernelDesc { id: KernelId::Classify, name: "hdao classify", spv: crate::shaders::HDAO_CLASSIFY_COMP, bindings: &[W, B], random: false, push: HDAO },
    KernelDesc { id: KernelId::ClassifySlices, name: "hdao slices classify", spv: crate::shaders::HDAO_SLICES_CLASSIFY_COMP, bindings: &[S, W, B], random: false, push: SLICE },
    KernelDesc { id: KernelId::ClassifyDirect, name: "hdao slices direct classify", spv: crate::shaders::HDAO_SLICES_DIRECT_CLASSIFY_COMP, bindings: &[W, B], random: false, push: SLICE },
];

/// The resources of a layer's classification and AO pass (the same bindings).
pub(crate) fn layer_resources(fused: bool, l: &super::LayerHandles) -> Vec<Res> {
    let tiles = Res::Buffer(l.tiles);
    match (fused, l.pre) {
        (true, _) => vec![Res::View(l.full.view), tiles],
        (false, None) => vec![Res::View(l.ao_target().view), tiles],
        (false, Some(pre)) => vec![Res::View(pre.view), Res::View(l.ao_target().view), tiles],
    }
}

/// One layer's dispatch of its classification or its AO kernel: both read the layer's
/// resources and the same push block (`LayerPush`), over `groups`.
pub(crate) struct LayerDispatch {
    index: usize,
    fused: bool,
    geom: LayerGeom,
    key: PipelineKey,
    patterns: bool,
    groups: Groups,
    set: vk::DescriptorSet,
}

impl LayerDispatch {
    /// Every active layer's dispatch of the kernel `pick` chooses, with its patterns flag and
    /// group count.
    pub(crate) fn all(
        b: &Build,
        pick: impl Fn(&LayerPlan, &super::LayerHandles) -> (PipelineKey, bool, Groups),
    ) -> AoResult<Vec<LayerDispatch>> {
        let mut layers = Vec::new();
        for (lp, lr) in b.plan.layers.iter().zip(&b.res.layers) {
            let (key, patterns, groups) = pick(lp, lr);
            let set = b.set(&key, &layer_resources(lp.fused, lr))?;
            layers.push(LayerDispatch { index: lp.index, fused: lp.fused, geom: lp.geom, key, patterns, groups, set });
        }
        Ok(layers)
    }

    pub(crate) fn record(&self, r: &Rec) -> AoResult<()> {
        let push = LayerPush::new(r, self.index, self.fused, &self.geom);
        r.dispatch_groups(&self.key, self.set, self.patterns, push.bytes(), self.groups)
    }

    /// Every layer's dispatch, then `after` (the barrier before what reads their output).
    pub(crate) fn record_all(layers: &[LayerDispatch], r: &Rec, after: &Barrier) -> AoResult<()> {
        for l in layers {
            l.record(r)?;
        }
        r.barrier(after);
        Ok(())
    }
}

pub struct Classify {
    layers: Vec<LayerDispatch>,
}

impl Classify {
    pub fn build(b: &Build) -> AoResult<Classify> {
        let layers = LayerDispatch::all(b, |lp, _| (lp.classify.0.clone(), false, Groups::Direct(lp.classify.1)))?;
        Ok(Classify { layers })
    }
}

impl Pass for Classify {
    fn stage(&self) -> Stage {
        Stage::Ao
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        LayerDispatch::record_all(&self.layers, r, &list_written())
    }
}

/// A list a compute pass wrote, before the indirect dispatch and the shaders that read it.
pub fn list_written() -> Barrier {
    type A = vk::AccessFlags;
    let next = Access::new(
        vk::PipelineStageFlags::DRAW_INDIRECT | vk::PipelineStageFlags::COMPUTE_SHADER,
        A::INDIRECT_COMMAND_READ | A::SHADER_READ | A::SHADER_WRITE,
    );
    Barrier::memory(COMPUTE_WRITE, next)
}

/// Bytes of one frame's slot in the tile-count read-back: the tile count of each of up to 3
/// layers, then the frame's marker.
pub const COUNT_SLOT_BYTES: u64 = 16;

/// Copies each layer's tile count (the first word of its tile buffer: the AO pass's group count)
/// to `dst` at `offset`, then writes `marker` after them, so the host can tell, without waiting,
/// that the slot holds this frame's counts (read lazily at a later call, see the context).
pub fn record_count_copy(gpu: &crate::vk::device::Gpu, cmd: vk::CommandBuffer, tiles: &[vk::Buffer], dst: vk::Buffer, offset: u64, marker: u32) {
    type A = vk::AccessFlags;
    let transfer = vk::PipelineStageFlags::TRANSFER;
    crate::vk::barrier::record(gpu, cmd, &Barrier::memory(COMPUTE_WRITE, Access::new(transfer, A::TRANSFER_READ)));
    // SAFETY: cmd is recording outside a render pass; the buffers are live, the regions in range
    // (three layers at most, COUNT_SLOT_BYTES a slot).
    unsafe {
        for (i, &t) in tiles.iter().take(3).enumerate() {
            let region = vk::BufferCopy { src_offset: 0, dst_offset: offset + 4 * i as u64, size: 4 };
            gpu.device.cmd_copy_buffer(cmd, t, dst, &[region]);
        }
        gpu.device.cmd_fill_buffer(cmd, dst, offset + 12, 4, marker);
    }
    // For the host's read, and before the next frame's reset of the tile buffers (and this
    // slot's next copy) overwrite what was read or written here.
    let next = Access::new(transfer | vk::PipelineStageFlags::HOST, A::HOST_READ | A::TRANSFER_WRITE);
    crate::vk::barrier::record(gpu, cmd, &Barrier::memory(Access::new(transfer, A::TRANSFER_WRITE), next));
}
