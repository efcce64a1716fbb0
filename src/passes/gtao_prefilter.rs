//! GTAO's depth pre-filter (`spirv/gtao_viewz.comp`, `spirv/gtao_downsample.comp`): the
//! engine's depth as view z (+INF for sky) at full size, then three levels of 1/2, 1/4 and 1/8
//! that keep the nearest surface of each 2x2. The horizon pass reads one float a step, and its
//! far steps read a coarse level. Absent from an HDAO plan.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{gtao_level_offsets, gtao_level_size, kernels, PipelineKey, GTAO_Z_LEVELS};
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

crate::push_constants! {
    /// `Push` in gtao_viewz.comp.
    pub struct ViewZPush {
        pub size: [u32; 2],
        pub q: f32,
        pub q_times_near: f32,
    }
}

crate::push_constants! {
    /// `Push` in gtao_downsample.comp.
    pub struct DownPush {
        pub src_size: [u32; 2],
        pub dst_size: [u32; 2],
        pub src_offset: u32,
        pub dst_offset: u32,
    }
}

pub static KERNELS: &[KernelDesc] = &[
    KernelDesc {
        id: crate::plan::KernelId::GtaoViewZ,
        name: "gtao_viewz",
        spv: crate::shaders::GTAO_VIEWZ_COMP,
        bindings: &[Binding::Buffer],
        random: false,
        push: std::mem::size_of::<ViewZPush>() as u32,
    },
    KernelDesc {
        id: crate::plan::KernelId::GtaoDownsample,
        name: "gtao_downsample",
        spv: crate::shaders::GTAO_DOWNSAMPLE_COMP,
        bindings: &[Binding::Buffer],
        random: false,
        push: std::mem::size_of::<DownPush>() as u32,
    },
];

/// 8x8 threads a group.
fn groups((w, h): (u32, u32)) -> [u32; 2] {
    [w.div_ceil(8), h.div_ceil(8)]
}

pub struct Prefilter {
    viewz: PipelineKey,
    down: PipelineKey,
    size: (u32, u32),
    /// Level 0's set and the downsample's (both on the z buffer).
    sets: [vk::DescriptorSet; 2],
}

impl Prefilter {
    /// None for an HDAO plan.
    pub fn build(b: &Build) -> AoResult<Option<Prefilter>> {
        if !b.plan.gtao {
            return Ok(None);
        }
        let (Some(lp), Some(lr)) = (b.plan.layers.first(), b.res.layers.first()) else { return Ok(None) };
        let Some(g) = &lr.gtao else { return Ok(None) };
        let (viewz, down) = (kernels::gtao_viewz(lp), kernels::gtao_downsample());
        let sets = [b.set(&viewz, &[Res::Buffer(g.z)])?, b.set(&down, &[Res::Buffer(g.z)])?];
        Ok(Some(Prefilter { viewz, down, size: lp.geom.full, sets }))
    }
}

impl Pass for Prefilter {
    fn stage(&self) -> Stage {
        Stage::Preprocess
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let (w, h) = self.size;
        let push = ViewZPush { size: [w, h], q: r.cam.q, q_times_near: r.cam.q_times_near };
        r.dispatch(&self.viewz, self.sets[0], false, push_bytes(&push), groups(self.size))?;
        let (offsets, _) = gtao_level_offsets(w, h);
        for level in 1..GTAO_Z_LEVELS {
            r.barrier(&Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE));
            let src = gtao_level_size(w, h, level - 1);
            let dst = gtao_level_size(w, h, level);
            let (src_offset, dst_offset) = (offsets[level as usize - 1], offsets[level as usize]);
            let push = DownPush { src_size: [src.0, src.1], dst_size: [dst.0, dst.1], src_offset, dst_offset };
            r.dispatch(&self.down, self.sets[1], false, push_bytes(&push), groups(dst))?;
        }
        // `frame::Ready` makes the levels visible to the passes after it.
        Ok(())
    }
}

crate::passes::kernel::push_block_test!(crate::shaders::GTAO_VIEWZ_COMP, ViewZPush, 16, [size, q, q_times_near]);

#[cfg(test)]
mod down_push {
    crate::passes::kernel::push_block_test!(crate::shaders::GTAO_DOWNSAMPLE_COMP, super::DownPush, 24, [src_size, dst_size, src_offset, dst_offset]);
}
