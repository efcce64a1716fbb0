//! The upsample of each scaled layer's AO to full size (point or bilateral).

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{KernelId, PipelineKey};
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

crate::push_constants! {
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::passes::kernel::tests::push_offsets;
    use std::mem::{offset_of, size_of};

    #[test]
    fn push_block_matches_the_shader() {
        let rust: Vec<u32> = [
            offset_of!(UpsamplePush, full_size),
            offset_of!(UpsamplePush, scaled_size),
            offset_of!(UpsamplePush, q),
            offset_of!(UpsamplePush, q_times_near),
            offset_of!(UpsamplePush, threshold),
        ]
        .map(|o| o as u32)
        .to_vec();
        assert_eq!(push_offsets(crate::shaders::UPSAMPLE_COMP), rust);
        assert_eq!(size_of::<UpsamplePush>(), 28);
    }
}
