//! GTAO's depth pre-filter and tile classification (`spirv/gtao_viewz.comp`): one pass writes
//! the engine's depth as view z (+INF for sky) at full size and, by point decimation, the levels
//! of 1/2, 1/4 and 1/8 (level k holds the full-size pixels (x, y) * 2^k), and lists the tiles
//! the horizon pass runs on (HDAO's classification pass is not in a GTAO plan: this one reads
//! the depth once for both). The horizon pass reads one float a step, and its far steps read a
//! coarse level. Absent from an HDAO plan.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{classify::list_written, Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{kernels, GtaoLevels, PipelineKey};
use ash::vk;

crate::push_constants! {
    /// `Push` in gtao_viewz.comp.
    pub struct ViewZPush {
        pub size: [u32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub level_offset: [u32; 4],
        pub level_width: [u32; 4],
        pub view_distance_discard: f32,
    }
}

pub static KERNELS: &[KernelDesc] = &[KernelDesc {
    id: crate::plan::KernelId::GtaoViewZ,
    name: "gtao_viewz",
    spv: crate::shaders::GTAO_VIEWZ_COMP,
    bindings: &[Binding::Buffer, Binding::Buffer],
    random: false,
    push: std::mem::size_of::<ViewZPush>() as u32,
}];

pub struct Prefilter {
    viewz: PipelineKey,
    size: (u32, u32),
    set: vk::DescriptorSet,
    /// One group a 32x32 tile.
    tiles: [u32; 2],
    levels: GtaoLevels,
}

impl Prefilter {
    /// None for an HDAO plan.
    pub fn build(b: &Build) -> AoResult<Option<Prefilter>> {
        let Some((lp, lr, g)) = super::gtao_layer(b) else { return Ok(None) };
        let viewz = kernels::gtao_viewz(lp);
        let set = b.set(&viewz, &[Res::Buffer(g.z), Res::Buffer(lr.tiles)])?;
        let (w, h) = lp.geom.full;
        Ok(Some(Prefilter {
            viewz,
            size: (w, h),
            set,
            tiles: lp.classify.1,
            levels: GtaoLevels::new(w, h),
        }))
    }
}

impl Pass for Prefilter {
    fn stage(&self) -> Stage {
        Stage::Preprocess
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let (w, h) = self.size;
        let push = ViewZPush {
            size: [w, h],
            q: r.cam.q,
            q_times_near: r.cam.q_times_near,
            level_offset: self.levels.offset,
            level_width: self.levels.width,
            view_distance_discard: r.s.layers[0].view_distance_discard,
        };
        // After `frame::Ready` (the cleared tile list); the levels and the list before the
        // horizon pass's indirect dispatch and reads.
        r.dispatch(&self.viewz, self.set, false, push_bytes(&push), self.tiles)?;
        r.barrier(&list_written());
        Ok(())
    }
}

crate::passes::kernel::push_block_test!(crate::shaders::GTAO_VIEWZ_COMP, ViewZPush, 52, [size, q, q_times_near, level_offset, level_width, view_distance_discard]);
