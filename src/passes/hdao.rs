//! The AO pass's push constants: the fused kernel's (`spirv/hdao.comp`: hardware depth, and
//! normals, in; the layer's AO as R8 out) and the slice kernels' (`spirv/hdao_slices.comp`).
//! Both embed the same parameter groups of the layer, built once from its `LayerParams`.

use crate::hdao::{CameraConstants, LayerParams};
use crate::plan::LayerGeom;

/// AMD's `m_InputSizeRcp = 2.0f / m_InputSize`, in f32 (`m_InputSize` is a float).
fn rcp2(n: u32) -> f32 {
    2.0f32 / n as f32
}

crate::push_constants! {
    /// The layer's occlusion parameters, in the order both AO kernels' push blocks hold them.
    pub struct AoParams {
        pub reject_radius: f32,
        pub accept_radius: f32,
        pub recip_fade_out_dist: f32,
        pub linear_intensity: f32,
    }
}

crate::push_constants! {
    /// The layer's view-distance fade, as both AO kernels' push blocks hold it.
    pub struct DistanceFade {
        pub view_distance_fade: f32,
        pub view_distance_discard: f32,
        /// Discard − Fade (AMD's `m_FadeIntervalLength`), which the kernel divides by.
        pub fade_interval_length: f32,
    }
}

impl AoParams {
    pub fn of(p: &LayerParams) -> Self {
        AoParams {
            reject_radius: p.reject_radius,
            accept_radius: p.accept_radius,
            recip_fade_out_dist: p.recip_fade_out_dist,
            linear_intensity: p.linear_intensity,
        }
    }
}

impl DistanceFade {
    pub fn of(p: &LayerParams) -> Self {
        DistanceFade {
            view_distance_fade: p.view_distance_fade,
            view_distance_discard: p.view_distance_discard,
            fade_interval_length: p.fade_interval_length(),
        }
    }
}

crate::push_constants! {
    /// The push constants, laid out as `Push` in hdao.comp (std430 push-constant rules; a test
    /// checks size and offsets against the SPIR-V).
    pub struct HdaoPush {
        pub size: [u32; 2],
        pub rcp2_size: [f32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub tan_h: f32,
        pub tan_v: f32,
        pub params: AoParams,
        pub normal_scale: f32,
        pub fade: DistanceFade,
        pub normal_decode: u32,
        pub center_x: f32,
        pub center_y: f32,
    }
}

impl HdaoPush {
    pub fn new(width: u32, height: u32, cam: &CameraConstants, p: &LayerParams, normal_decode: u32) -> Self {
        HdaoPush {
            size: [width, height],
            rcp2_size: [rcp2(width), rcp2(height)],
            q: cam.q,
            q_times_near: cam.q_times_near,
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            params: AoParams::of(p),
            normal_scale: p.normal_scale,
            fade: DistanceFade::of(p),
            normal_decode,
            center_x: cam.center[0],
            center_y: cam.center[1],
        }
    }

    pub fn bytes(&self) -> &[u8] {
        crate::passes::kernel::push_bytes(self)
    }
}

crate::push_constants! {
    /// The slice kernels' push constants (`Push` in hdao_slices.comp).
    pub struct SlicePush {
        pub full_size: [u32; 2],
        pub scaled_size: [u32; 2],
        pub slice_size: [u32; 2],
        pub rcp2_scaled: [f32; 2],
        pub tan_h: f32,
        pub tan_v: f32,
        pub params: AoParams,
        pub fade: DistanceFade,
        pub q: f32,
        pub q_times_near: f32,
        pub normal_scale: f32,
        pub normal_decode: u32,
        pub center_x: f32,
        pub center_y: f32,
    }
}

impl SlicePush {
    pub fn new(g: &LayerGeom, cam: &CameraConstants, p: &LayerParams, normal_decode: u32) -> Self {
        SlicePush {
            full_size: [g.full.0, g.full.1],
            scaled_size: [g.scaled.0, g.scaled.1],
            slice_size: [g.slice.0, g.slice.1],
            rcp2_scaled: [rcp2(g.scaled.0), rcp2(g.scaled.1)],
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            params: AoParams::of(p),
            fade: DistanceFade::of(p),
            q: cam.q,
            q_times_near: cam.q_times_near,
            normal_scale: p.normal_scale,
            normal_decode,
            center_x: cam.center[0],
            center_y: cam.center[1],
        }
    }
}

/// The camera and layer `index`'s parameters in the units the layer's passes work in. FP32
/// perspective layers work in units of the near plane (`CameraConstants::in_near_units`), the
/// pre-process that writes a scaled layer's slices as much as the AO passes that linearise the
/// engine's depth themselves, so their positions are the same bits whatever the scene's unit;
/// the other precisions and orthographic projections in view units.
pub fn in_working_units(r: &Rec, index: usize) -> (CameraConstants, LayerParams) {
    let c = &r.s.config;
    if c.precision.fp32() && !c.ortho {
        (r.cam.in_near_units(c.reversed), r.s.layers[index].in_units(r.s.camera.near))
    } else {
        (r.cam, r.s.layers[index])
    }
}

/// One layer's push block for the AO kernels and the classification before them: the fused
/// kernel's over the full image, the slice kernels' over the layer's slices.
pub enum LayerPush {
    Fused(HdaoPush),
    Slices(SlicePush),
}

impl LayerPush {
    pub fn new(r: &Rec, index: usize, fused: bool, geom: &LayerGeom) -> Self {
        let c = &r.s.config;
        let (cam, p) = in_working_units(r, index);
        if fused {
            LayerPush::Fused(HdaoPush::new(c.width, c.height, &cam, &p, r.s.normal_decode_word()))
        } else {
            LayerPush::Slices(SlicePush::new(geom, &cam, &p, r.s.normal_decode_word()))
        }
    }

    pub fn bytes(&self) -> &[u8] {
        match self {
            LayerPush::Fused(push) => push.bytes(),
            LayerPush::Slices(push) => push_bytes(push),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::passes::kernel::tests::push_offsets;
    use std::mem::{offset_of, size_of};

    /// `base` plus the offsets of `ty`'s fields, in the order named.
    macro_rules! offsets {
        ($ty:ty, $base:expr; $($field:ident),+) => {
            [$($base + offset_of!($ty, $field)),+]
        };
    }

    /// The push blocks' member offsets as glslang laid them out, against the Rust structs
    /// (the embedded groups' fields at their place in the flat GLSL block).
    #[test]
    fn push_layout_matches_spirv() {
        let params =
            |base: usize| offsets!(AoParams, base; reject_radius, accept_radius, recip_fade_out_dist, linear_intensity);
        let fade =
            |base: usize| offsets!(DistanceFade, base; view_distance_fade, view_distance_discard, fade_interval_length);
        let mut fused = offsets!(HdaoPush, 0; size, rcp2_size, q, q_times_near, tan_h, tan_v).to_vec();
        fused.extend(params(offset_of!(HdaoPush, params)));
        fused.push(offset_of!(HdaoPush, normal_scale));
        fused.extend(fade(offset_of!(HdaoPush, fade)));
        fused.push(offset_of!(HdaoPush, normal_decode));
        fused.extend(offsets!(HdaoPush, 0; center_x, center_y));
        let fused: Vec<u32> = fused.into_iter().map(|o| o as u32).collect();
        assert_eq!(push_offsets(crate::shaders::HDAO_COMP), fused, "fused");
        assert_eq!(push_offsets(crate::shaders::HDAO_RANDOM_COMP), fused, "fused random");
        assert_eq!(size_of::<HdaoPush>(), 76);

        let mut slices = offsets!(SlicePush, 0; full_size, scaled_size, slice_size, rcp2_scaled, tan_h, tan_v).to_vec();
        slices.extend(params(offset_of!(SlicePush, params)));
        slices.extend(fade(offset_of!(SlicePush, fade)));
        slices.extend(offsets!(SlicePush, 0; q, q_times_near, normal_scale, normal_decode, center_x, center_y));
        let slices: Vec<u32> = slices.into_iter().map(|o| o as u32).collect();
        for (name, spv) in [
            ("slices", crate::shaders::HDAO_SLICES_COMP),
            ("slices random", crate::shaders::HDAO_SLICES_RANDOM_COMP),
            ("slices direct", crate::shaders::HDAO_SLICES_DIRECT_COMP),
        ] {
            assert_eq!(push_offsets(spv), slices, "{name}");
        }
        assert_eq!(size_of::<SlicePush>(), 92);
    }
}

// ---- The AO pass --------------------------------------------------------------------------

use super::classify::LayerDispatch;
use super::kernel::{push_bytes, Binding, Groups, KernelDesc};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::plan::KernelId;
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};

const HDAO: u32 = std::mem::size_of::<HdaoPush>() as u32;
const SLICE: u32 = std::mem::size_of::<SlicePush>() as u32;
use Binding::{Buffer as B, Sampled as S, Storage as W};

pub static KERNELS: &[KernelDesc] = &[
    KernelDesc { id: KernelId::Fused, name: "hdao", spv: crate::shaders::HDAO_COMP, bindings: &[W, B], random: false, push: HDAO },
    KernelDesc { id: KernelId::FusedRandom, name: "hdao random", spv: crate::shaders::HDAO_RANDOM_COMP, bindings: &[W, B], random: true, push: HDAO },
    KernelDesc { id: KernelId::Slices, name: "hdao slices", spv: crate::shaders::HDAO_SLICES_COMP, bindings: &[S, W, B], random: false, push: SLICE },
    KernelDesc { id: KernelId::SlicesRandom, name: "hdao slices random", spv: crate::shaders::HDAO_SLICES_RANDOM_COMP, bindings: &[S, W, B], random: true, push: SLICE },
    KernelDesc { id: KernelId::SlicesDirect, name: "hdao slices direct", spv: crate::shaders::HDAO_SLICES_DIRECT_COMP, bindings: &[W, B], random: false, push: SLICE },
    KernelDesc { id: KernelId::SlicesDirectRandom, name: "hdao slices direct random", spv: crate::shaders::HDAO_SLICES_DIRECT_RANDOM_COMP, bindings: &[W, B], random: true, push: SLICE },
];

/// The AO pass of every layer, over the tiles its classification listed.
pub struct Hdao {
    layers: Vec<LayerDispatch>,
}

impl Hdao {
    pub fn build(b: &Build) -> AoResult<Hdao> {
        let layers = LayerDispatch::all(b, |lp, lr| (lp.ao.clone(), lp.config.taps.is_random(), Groups::Indirect(lr.tiles)))?;
        Ok(Hdao { layers })
    }
}

impl Pass for Hdao {
    fn stage(&self) -> Stage {
        Stage::Ao
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        LayerDispatch::record_all(&self.layers, r, &Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE))
    }
}
