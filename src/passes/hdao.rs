//! The fused HDAO pass's push constants (`spirv/hdao.comp`: hardware depth, and normals, in;
//! the layer's AO as R8 out).

use crate::hdao::{CameraConstants, LayerParams, NormalDecode};

/// The push constants, laid out as `Push` in hdao.comp (std430 push-constant rules; a test
/// checks size and offsets against the SPIR-V).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HdaoPush {
    pub size: [u32; 2],
    pub rcp2_size: [f32; 2],
    pub q: f32,
    pub q_times_near: f32,
    pub tan_h: f32,
    pub tan_v: f32,
    pub reject_radius: f32,
    pub accept_radius: f32,
    pub recip_fade_out_dist: f32,
    pub linear_intensity: f32,
    pub normal_scale: f32,
    pub view_distance_fade: f32,
    pub view_distance_discard: f32,
    pub recip_fade_interval: f32,
    pub normal_decode: u32,
}

impl HdaoPush {
    pub fn new(width: u32, height: u32, cam: &CameraConstants, p: &LayerParams, decode: NormalDecode) -> Self {
        HdaoPush {
            size: [width, height],
            rcp2_size: [(2.0f64 / width as f64) as f32, (2.0f64 / height as f64) as f32],
            q: cam.q,
            q_times_near: cam.q_times_near,
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            reject_radius: p.reject_radius,
            accept_radius: p.accept_radius,
            recip_fade_out_dist: p.recip_fade_out_dist,
            linear_intensity: p.linear_intensity,
            normal_scale: p.normal_scale,
            view_distance_fade: p.view_distance_fade,
            view_distance_discard: p.view_distance_discard,
            recip_fade_interval: p.recip_fade_interval(),
            normal_decode: decode.index(),
        }
    }

    pub fn bytes(&self) -> &[u8] {
        // SAFETY: repr(C), plain old data of u32/f32 with no padding.
        unsafe { std::slice::from_raw_parts(self as *const Self as *const u8, std::mem::size_of::<Self>()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The push block's member offsets as glslang laid them out in hdao_comp.spv, against the
    /// Rust struct.
    #[test]
    fn push_layout_matches_spirv() {
        let spirv = crate::passes::layers::tests::push_offsets(crate::shaders::HDAO_COMP);
        let p = HdaoPush::default();
        let base = &p as *const _ as usize;
        let rust = [
            &p.size as *const _ as usize,
            &p.rcp2_size as *const _ as usize,
            &p.q as *const _ as usize,
            &p.q_times_near as *const _ as usize,
            &p.tan_h as *const _ as usize,
            &p.tan_v as *const _ as usize,
            &p.reject_radius as *const _ as usize,
            &p.accept_radius as *const _ as usize,
            &p.recip_fade_out_dist as *const _ as usize,
            &p.linear_intensity as *const _ as usize,
            &p.normal_scale as *const _ as usize,
            &p.view_distance_fade as *const _ as usize,
            &p.view_distance_discard as *const _ as usize,
            &p.recip_fade_interval as *const _ as usize,
            &p.normal_decode as *const _ as usize,
        ]
        .map(|a| (a - base) as u32);
        assert_eq!(spirv, rust.to_vec());
        assert_eq!(std::mem::size_of::<HdaoPush>(), 68);
    }
}
