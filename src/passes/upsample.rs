//! The upsample of each scaled layer's AO to full size (point or bilateral).

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{KernelId, PipelineKey};
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

crate::push_constants! {
    pub struct UpsamplePush {
        pub full_size: [u32; 2],
        pub scaled_size: [u32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub threshold: f32,
    }
}

pub static KERNELS: &[KernelDesc] = &[KernelDesc {
    id: KernelId::Upsample,
    name: "upsample",
    spv: crate::shaders::UPSAMPLE_COMP,
    bindings: &[Binding::Sampled, Binding::Storage],
    random: false,
    push: std::mem::size_of::<UpsamplePush>() as u32,
}];

struct Layer {
    index: usize,
    scaled: (u32, u32),
    set: vk::DescriptorSet,
}

pub struct Upsample {
    key: PipelineKey,
    layers: Vec<Layer>,
}

impl Upsample {
    /// None when no layer of the plan is scaled.
    pub fn build(b: &Build) -> AoResult<Option<Upsample>> {
        let Some(key) = &b.plan.upsample else { return Ok(None) };
        let mut layers = Vec::new();
        for (lp, lr) in b.plan.layers.iter().zip(&b.res.layers) {
            let (true, Some(scaled)) = (lp.upsample, lr.scaled) else { continue };
            let set = b.set(key, &[Res::View(scaled.view), Res::View(lr.full.view)])?;
            layers.push(Layer { index: lp.index, scaled: lp.geom.scaled, set });
        }
        Ok(Some(Upsample { key: key.clone(), layers }))
    }
}

impl Pass for Upsample {
    fn stage(&self) -> Stage {
        Stage::Upsample
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let (w, h) = (r.s.config.width, r.s.config.height);
        for l in &self.layers {
            let push = UpsamplePush {
                full_size: [w, h],
                scaled_size: [l.scaled.0, l.scaled.1],
                q: r.cam.q,
                q_times_near: r.cam.q_times_near,
                threshold: r.s.thresholds[l.index],
            };
            r.dispatch(&self.key, l.set, false, push_bytes(&push), [w.div_ceil(16), h.div_ceil(16)])?;
        }
        r.barrier(&Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE));
        Ok(())
    }
}

crate::passes::kernel::push_block_test!(
    crate::shaders::UPSAMPLE_COMP,
    UpsamplePush,
    28,
    [full_size, scaled_size, q, q_times_near, threshold]
);
