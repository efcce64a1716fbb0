//! GTAO's upsample (`spirv/gtao_upsample.comp`, m_GtaoResolution HALF): per full-size pixel of
//! the listed tiles, the depth-aware mean of its nearest half-resolution grid pixels, from the
//! AO buffer the last denoiser pass (or, with none, the horizon pass) wrote, into the layer's
//! AO image, which the output reads. Absent from a full-resolution GTAO plan and from HDAO's.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{gtao_grid, kernels, GtaoLevels, PipelineKey};
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

crate::push_constants! {
    /// `Push` in gtao_upsample.comp.
    pub struct UpsamplePush {
        pub size: [u32; 2],
        pub grid: [u32; 2],
        pub grid_offset: u32,
        pub view_distance_discard: f32,
    }
}

pub static KERNELS: &[KernelDesc] = &[KernelDesc {
    id: crate::plan::KernelId::GtaoUpsample,
    name: "gtao_upsample",
    spv: crate::shaders::GTAO_UPSAMPLE_COMP,
    bindings: &[Binding::Storage, Binding::Buffer, Binding::Buffer, Binding::Buffer],
    random: false,
    push: std::mem::size_of::<UpsamplePush>() as u32,
}];

pub struct Upsample {
    key: PipelineKey,
    tiles: vk::Buffer,
    size: (u32, u32),
    /// The half-resolution grid's size and where it (pre-filter level 1) starts in the z buffer.
    grid: (u32, u32),
    grid_offset: u32,
    /// Reading the first AO buffer, and the second (the denoiser's passes alternate).
    sets: [vk::DescriptorSet; 2],
}

impl Upsample {
    /// None unless the plan is GTAO at half resolution.
    pub fn build(b: &Build) -> AoResult<Option<Upsample>> {
        let Some((lp, lr, g)) = super::gtao_layer(b).filter(|_| b.plan.gtao_half) else { return Ok(None) };
        let key = kernels::gtao_upsample();
        let set = |src: vk::Buffer| b.set(&key, &[Res::View(lr.full.view), Res::Buffer(lr.tiles), Res::Buffer(src), Res::Buffer(g.z)]);
        let sets = [set(g.ao[0])?, set(g.ao[1])?];
        let (w, h) = lp.geom.full;
        Ok(Some(Upsample { key, tiles: lr.tiles, size: (w, h), grid: gtao_grid(w, h, true), grid_offset: GtaoLevels::new(w, h).offset[1], sets }))
    }
}

impl Pass for Upsample {
    /// After the denoiser, which times as the layer's blur: the frame's timed intervals only
    /// move forward, so the upsample is in the same one (m_BlurMs).
    fn stage(&self) -> Stage {
        Stage::LayerBlur
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let push = UpsamplePush {
            size: [self.size.0, self.size.1],
            grid: [self.grid.0, self.grid.1],
            grid_offset: self.grid_offset,
            view_distance_discard: r.s.layers[0].view_distance_discard,
        };
        // The horizon pass writes buffer 0 and each denoiser pass the other one.
        let set = self.sets[(r.s.gtao.denoise % 2) as usize];
        r.dispatch_indirect(&self.key, set, false, push_bytes(&push), self.tiles)?;
        r.barrier(&Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE));
        Ok(())
    }
}

crate::passes::kernel::push_block_test!(crate::shaders::GTAO_UPSAMPLE_COMP, UpsamplePush, 24, [size, grid, grid_offset, view_distance_discard]);
