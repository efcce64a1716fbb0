//! Tile classification: per layer, the 32x32 tiles with a pixel to compute are listed (with the
//! AO pass's indirect group count); the others keep the clear's 1.

use super::hdao::{HdaoPush, LayerPush, SlicePush};
use super::kernel::{Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::{KernelId, LayerGeom, PipelineKey};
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

struct Layer {
    index: usize,
    fused: bool,
    geom: LayerGeom,
    key: PipelineKey,
    groups: [u32; 2],
    set: vk::DescriptorSet,
}

pub struct Classify {
    layers: Vec<Layer>,
}

impl Classify {
    pub fn build(b: &Build) -> AoResult<Classify> {
        let mut layers = Vec::new();
        for (lp, lr) in b.plan.layers.iter().zip(&b.res.layers) {
            let (key, groups) = &lp.classify;
            let set = b.set(key, &layer_resources(lp.fused, lr))?;
            layers.push(Layer { index: lp.index, fused: lp.fused, geom: lp.geom, key: key.clone(), groups: *groups, set });
        }
        Ok(Classify { layers })
    }
}

impl Pass for Classify {
    fn stage(&self) -> Stage {
        Stage::Ao
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        for l in &self.layers {
            let push = LayerPush::new(r, l.index, l.fused, &l.geom);
            r.dispatch(&l.key, l.set, false, push.bytes(), l.groups)?;
        }
        r.barrier(&list_written());
        Ok(())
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
