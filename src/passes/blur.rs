//! The blur (per layer before the combine, or once after it): flag the 16x16 blocks of the
//! input that are all 1, list the blocks whose neighbourhood is not (the others get 1 in the
//! scratch image), then the two directions over the listed blocks only.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{kernels, BlurTarget, KernelId, PipelineKey};
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

use Binding::{Buffer as B, Sampled as S, Storage as W};

const BLOCK: u32 = std::mem::size_of::<BlockPush>() as u32;

crate::push_constants! {
    pub struct BlockPush {
        pub size: [u32; 2],
        /// 16x16 blocks in x and y.
        pub blocks: [u32; 2],
    }
}

crate::push_constants! {
    pub struct BlurPush {
        pub size: [u32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub threshold: f32,
    }
}

pub static KERNELS: &[KernelDesc] = &[
    KernelDesc { id: KernelId::Blur, name: "blur", spv: crate::shaders::BLUR_COMP, bindings: &[S, W, B], random: false, push: std::mem::size_of::<BlurPush>() as u32 },
    KernelDesc { id: KernelId::BlurFlags, name: "blur flags", spv: crate::shaders::BLUR_FLAGS_COMP, bindings: &[S, B], random: false, push: BLOCK },
    KernelDesc { id: KernelId::BlurList, name: "blur list", spv: crate::shaders::BLUR_LIST_COMP, bindings: &[W, B], random: false, push: BLOCK },
];

/// One blur's sets: the block flags, the block list, the two directions.
struct One {
    threshold_layer: usize,
    horizontal: PipelineKey,
    vertical: PipelineKey,
    list: vk::Buffer,
    flags_set: vk::DescriptorSet,
    list_set: vk::DescriptorSet,
    h_set: vk::DescriptorSet,
    v_set: vk::DescriptorSet,
}

/// The blurs of one stage (the layers' own, or the combined one).
pub struct Blurs {
    stage: Stage,
    blurs: Vec<One>,
    flags: PipelineKey,
    lists: PipelineKey,
    blocks: (u32, u32),
}

impl Blurs {
    /// None when the plan has no blur in `stage` (LayerBlur or CombinedBlur).
    pub fn build(b: &Build, stage: Stage) -> AoResult<Option<Blurs>> {
        let (flags, lists) = (kernels::blur_flags(), kernels::blur_list());
        let Some(scratch) = b.res.scratch else { return Ok(None) };
        let mut blurs = Vec::new();
        for (i, bp) in b.plan.blurs.iter().enumerate() {
            let image = match (bp.target, stage) {
                (BlurTarget::Layer(l), Stage::LayerBlur) => b.res.layers.get(l).map(|l| l.full.view),
                (BlurTarget::Combined, Stage::CombinedBlur) => b.res.combined.map(|c| c.view),
                _ => continue,
            };
            let (Some(image), Some(&list)) = (image, b.res.blur_lists.get(i)) else { continue };
            let l = Res::Buffer(list);
            blurs.push(One {
                threshold_layer: bp.threshold_layer,
                horizontal: bp.horizontal.clone(),
                vertical: bp.vertical.clone(),
                list,
                flags_set: b.set(&flags, &[Res::View(image), l])?,
                list_set: b.set(&lists, &[Res::View(scratch.view), l])?,
                h_set: b.set(&bp.horizontal, &[Res::View(image), Res::View(scratch.view), l])?,
                v_set: b.set(&bp.vertical, &[Res::View(scratch.view), Res::View(image), l])?,
            });
        }
        Ok((!blurs.is_empty()).then_some(Blurs { stage, blurs, flags, lists, blocks: b.plan.blur_blocks }))
    }
}

impl Pass for Blurs {
    fn stage(&self) -> Stage {
        self.stage
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let (w, h) = (r.s.config.width, r.s.config.height);
        let (bx, by) = self.blocks;
        let blocks = BlockPush { size: [w, h], blocks: [bx, by] };
        let done = Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE);
        for b in &self.blurs {
            r.dispatch(&self.flags, b.flags_set, false, push_bytes(&blocks), [bx, by])?;
            r.barrier(&done);
            r.dispatch(&self.lists, b.list_set, false, push_bytes(&blocks), [bx.div_ceil(8), by.div_ceil(8)])?;
            r.barrier(&super::classify::list_written());
            let push = BlurPush { size: [w, h], q: r.cam.q, q_times_near: r.cam.q_times_near, threshold: r.s.thresholds[b.threshold_layer] };
            r.dispatch_indirect(&b.horizontal, b.h_set, false, push_bytes(&push), b.list)?;
            r.barrier(&done);
            r.dispatch_indirect(&b.vertical, b.v_set, false, push_bytes(&push), b.list)?;
            r.barrier(&done);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::passes::kernel::tests::push_offsets;
    use std::mem::{offset_of, size_of};

    #[test]
    fn push_blocks_match_the_shaders() {
        let blur: Vec<u32> = [offset_of!(BlurPush, size), offset_of!(BlurPush, q), offset_of!(BlurPush, q_times_near), offset_of!(BlurPush, threshold)]
            .map(|o| o as u32)
            .to_vec();
        assert_eq!(push_offsets(crate::shaders::BLUR_COMP), blur);
        assert_eq!(size_of::<BlurPush>(), 20);
        let block: Vec<u32> = [offset_of!(BlockPush, size), offset_of!(BlockPush, blocks)].map(|o| o as u32).to_vec();
        assert_eq!(push_offsets(crate::shaders::BLUR_FLAGS_COMP), block, "blur flags");
        assert_eq!(push_offsets(crate::shaders::BLUR_LIST_COMP), block, "blur list");
        assert_eq!(size_of::<BlockPush>(), 16);
    }
}
