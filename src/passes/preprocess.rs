//! The pre-process of each scaled layer: point decimation, linearisation, the normal
//! displacement and the de-interleave into the layer's F² slices.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::hdao::{CameraConstants, LayerParams};
use crate::plan::{KernelId, LayerGeom, PipelineKey};
use ash::vk;

const PUSH: u32 = std::mem::size_of::<PrePush>() as u32;
const W: Binding = Binding::Storage;

fn rcp2(n: u32) -> f32 {
    (2.0f64 / n as f64) as f32
}

crate::push_constants! {
    pub struct PrePush {
        pub full_size: [u32; 2],
        pub scaled_size: [u32; 2],
        pub slice_size: [u32; 2],
        pub rcp2_scaled: [f32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub tan_h: f32,
        pub tan_v: f32,
        pub normal_scale: f32,
        pub normal_decode: u32,
        pub center_x: f32,
        pub center_y: f32,
    }
}

impl PrePush {
    pub fn new(g: &LayerGeom, cam: &CameraConstants, p: &LayerParams, normal_decode: u32) -> Self {
        PrePush {
            full_size: [g.full.0, g.full.1],
            scaled_size: [g.scaled.0, g.scaled.1],
            slice_size: [g.slice.0, g.slice.1],
            rcp2_scaled: [rcp2(g.scaled.0), rcp2(g.scaled.1)],
            q: cam.q,
            q_times_near: cam.q_times_near,
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            normal_scale: p.normal_scale,
            normal_decode,
            center_x: cam.center[0],
            center_y: cam.center[1],
        }
    }
}

pub static KERNELS: &[KernelDesc] = &[
    KernelDesc { id: KernelId::Pre, name: "preprocess", spv: crate::shaders::PREPROCESS_COMP, bindings: &[W], random: false, push: PUSH },
    KernelDesc { id: KernelId::PreNormals, name: "preprocess normals", spv: crate::shaders::PREPROCESS_NORMALS_COMP, bindings: &[W], random: false, push: PUSH },
    KernelDesc { id: KernelId::PreFp32, name: "preprocess fp32", spv: crate::shaders::PREPROCESS_FP32_COMP, bindings: &[W], random: false, push: PUSH },
    KernelDesc { id: KernelId::PreNormalsFp32, name: "preprocess normals fp32", spv: crate::shaders::PREPROCESS_NORMALS_FP32_COMP, bindings: &[W], random: false, push: PUSH },
];

struct Layer {
    index: usize,
    geom: LayerGeom,
    key: PipelineKey,
    groups: [u32; 2],
    set: vk::DescriptorSet,
}

pub struct Preprocess {
    layers: Vec<Layer>,
}

impl Preprocess {
    /// None when no layer of the plan is scaled.
    pub fn build(b: &Build) -> AoResult<Option<Preprocess>> {
        let mut layers = Vec::new();
        for (lp, lr) in b.plan.layers.iter().zip(&b.res.layers) {
            let (Some((key, groups)), Some(pre)) = (&lp.pre, lr.pre) else { continue };
            let set = b.set(key, &[Res::View(pre.view)])?;
            layers.push(Layer { index: lp.index, geom: lp.geom, key: key.clone(), groups: *groups, set });
        }
        Ok((!layers.is_empty()).then_some(Preprocess { layers }))
    }
}

impl Pass for Preprocess {
    fn stage(&self) -> Stage {
        Stage::Preprocess
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        for l in &self.layers {
            let (cam, p) = super::hdao::in_working_units(r, l.index);
            let push = PrePush::new(&l.geom, &cam, &p, r.s.normal_decode_word());
            r.dispatch(&l.key, l.set, false, push_bytes(&push), l.groups)?;
        }
        Ok(())
    }
}

crate::passes::kernel::push_block_test!(
    each KERNELS,
    PrePush,
    64,
    [full_size, scaled_size, slice_size, rcp2_scaled, q, q_times_near, tan_h, tan_v, normal_scale, normal_decode, center_x, center_y]
);
