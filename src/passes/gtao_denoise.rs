//! GTAO's edge-aware spatial denoiser (`spirv/gtao_denoise.comp`): m_DenoisePasses passes (read
//! per frame, 0..=3) over the listed tiles, alternating between GTAO's two AO buffers; the last
//! writes the layer's full AO image, which the output reads. Absent from an HDAO plan.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{kernels, PipelineKey};
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

crate::push_constants! {
    /// `Push` in gtao_denoise.comp.
    pub struct DenoisePush {
        pub size: [u32; 2],
        pub last: u32,
    }
}

pub static KERNELS: &[KernelDesc] = &[KernelDesc {
    id: crate::plan::KernelId::GtaoDenoise,
    name: "gtao_denoise",
    spv: crate::shaders::GTAO_DENOISE_COMP,
    bindings: &[Binding::Storage, Binding::Buffer, Binding::Buffer, Binding::Buffer, Binding::Buffer],
    random: false,
    push: std::mem::size_of::<DenoisePush>() as u32,
}];

pub struct Denoise {
    key: PipelineKey,
    tiles: vk::Buffer,
    /// The grid: the full size, or level 1's (m_GtaoResolution HALF).
    size: (u32, u32),
    /// HALF: every pass writes a buffer (the upsample writes the image).
    half: bool,
    /// Reading the first AO buffer (writing the second, or the image), and the reverse.
    sets: [vk::DescriptorSet; 2],
}

impl Denoise {
    /// None for an HDAO plan.
    pub fn build(b: &Build) -> AoResult<Option<Denoise>> {
        let Some((lp, lr, g)) = super::gtao_layer(b) else { return Ok(None) };
        let half = b.plan.gtao_half;
        let key = kernels::gtao_denoise(half);
        let (w, h) = lp.geom.full;
        let size = crate::plan::gtao_grid(w, h, half);
        let set = |src: vk::Buffer, dst: vk::Buffer| {
            b.set(&key, &[Res::View(lr.full.view), Res::Buffer(lr.tiles), Res::Buffer(src), Res::Buffer(dst), Res::Buffer(g.edges)])
        };
        let sets = [set(g.ao[0], g.ao[1])?, set(g.ao[1], g.ao[0])?];
        Ok(Some(Denoise { key, tiles: lr.tiles, size, half, sets }))
    }
}

impl Pass for Denoise {
    fn stage(&self) -> Stage {
        Stage::LayerBlur
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let n = r.s.gtao.denoise;
        for i in 1..=n {
            // Pass 1 reads the horizon pass's buffer; each writes the other; the last the image.
            let push = DenoisePush { size: [self.size.0, self.size.1], last: (i == n && !self.half) as u32 };
            let set = self.sets[((i - 1) % 2) as usize];
            r.dispatch_indirect(&self.key, set, false, push_bytes(&push), self.tiles)?;
            r.barrier(&Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE));
        }
        Ok(())
    }
}

crate::passes::kernel::push_block_test!(crate::shaders::GTAO_DENOISE_COMP, DenoisePush, 12, [size, last]);
