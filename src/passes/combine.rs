//! The combine of the active layers: each layer's AO to its pow, the minimum of them.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{KernelId, PipelineKey};
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

use Binding::{Sampled as S, Storage as W};

crate::push_constants! {
    pub struct CombinePush {
        pub size: [u32; 2],
        pub pad: [u32; 2],
        pub pow_intensity: [f32; 4],
    }
}

pub static KERNELS: &[KernelDesc] = &[KernelDesc {
    id: KernelId::Combine,
    name: "combine",
    spv: crate::shaders::COMBINE_COMP,
    bindings: &[S, S, S, W],
    random: false,
    push: std::mem::size_of::<CombinePush>() as u32,
}];

pub struct Combine {
    key: PipelineKey,
    /// The active layers' indices.
    layers: Vec<usize>,
    set: vk::DescriptorSet,
}

impl Combine {
    /// None when the plan has no combine.
    pub fn build(b: &Build) -> AoResult<Option<Combine>> {
        let (Some(key), Some(combined)) = (&b.plan.combine_key, b.res.combined) else { return Ok(None) };
        // Layer i's binding reads layer i, or (when it is off; its pow is 1 and the shader
        // skips it by the mask) the first active layer.
        let view = |i: usize| {
            b.plan
                .layers
                .iter()
                .zip(&b.res.layers)
                .find(|(lp, _)| lp.index == i)
                .map(|(_, lr)| lr)
                .or(b.res.layers.first())
                .map(|l| l.full.view)
                .unwrap_or(combined.view)
        };
        let set = b.set(key, &[Res::View(view(0)), Res::View(view(1)), Res::View(view(2)), Res::View(combined.view)])?;
        Ok(Some(Combine { key: key.clone(), layers: b.plan.layers.iter().map(|l| l.index).collect(), set }))
    }
}

impl Pass for Combine {
    fn stage(&self) -> Stage {
        Stage::Combine
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let (w, h) = (r.s.config.width, r.s.config.height);
        let mut pow = [1.0f32; 4];
        for &i in &self.layers {
            pow[i] = r.s.layers[i].pow_intensity;
        }
        let push = CombinePush { size: [w, h], pad: [0, 0], pow_intensity: pow };
        r.dispatch(&self.key, self.set, false, push_bytes(&push), [w.div_ceil(16), h.div_ceil(16)])?;
        r.barrier(&Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE));
        Ok(())
    }
}

// The GLSL block has no member for `pad`: its vec4 sits at its 16-byte alignment.
crate::passes::kernel::push_block_test!(crate::shaders::COMBINE_COMP, CombinePush, 32, [size, pow_intensity]);
