//! Push constants of the multi-layer passes (pre-process, AO over slices, upsample, combine,
//! blur), laid out as the `Push` blocks of their shaders; a test checks each size and the
//! offsets against the SPIR-V.

use crate::hdao::{CameraConstants, LayerParams, NormalDecode};
use crate::plan::LayerGeom;

fn rcp2(n: u32) -> f32 {
    (2.0f64 / n as f64) as f32
}

crate::push_constants! {
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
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
    }
}

impl PrePush {
    pub fn new(g: &LayerGeom, cam: &CameraConstants, p: &LayerParams, decode: NormalDecode) -> Self {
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
            normal_decode: decode.index(),
        }
    }
}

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

crate::push_constants! {
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct CombinePush {
        pub size: [u32; 2],
        pub pad: [u32; 2],
        pub pow_intensity: [f32; 4],
    }
}

crate::push_constants! {
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct BlockPush {
        pub size: [u32; 2],
        /// 16x16 blocks in x and y.
        pub blocks: [u32; 2],
    }
}

crate::push_constants! {
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct BlurPush {
        pub size: [u32; 2],
        pub q: f32,
        pub q_times_near: f32,
        pub threshold: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::passes::kernel::tests::push_offsets;
    use std::mem::{offset_of, size_of};

    /// Each shader's push block against the Rust struct's field offsets and size.
    #[test]
    fn push_blocks_match_the_shaders() {
        use crate::shaders::*;
        let pre = vec![
            offset_of!(PrePush, full_size),
            offset_of!(PrePush, scaled_size),
            offset_of!(PrePush, slice_size),
            offset_of!(PrePush, rcp2_scaled),
            offset_of!(PrePush, q),
            offset_of!(PrePush, q_times_near),
            offset_of!(PrePush, tan_h),
            offset_of!(PrePush, tan_v),
            offset_of!(PrePush, normal_scale),
            offset_of!(PrePush, normal_decode),
        ];
        let upsample = vec![
            offset_of!(UpsamplePush, full_size),
            offset_of!(UpsamplePush, scaled_size),
            offset_of!(UpsamplePush, q),
            offset_of!(UpsamplePush, q_times_near),
            offset_of!(UpsamplePush, threshold),
        ];
        let blur = vec![
            offset_of!(BlurPush, size),
            offset_of!(BlurPush, q),
            offset_of!(BlurPush, q_times_near),
            offset_of!(BlurPush, threshold),
        ];
        // The GLSL block has no member for `pad`: its vec4 sits at its 16-byte alignment.
        let combine = vec![offset_of!(CombinePush, size), offset_of!(CombinePush, pow_intensity)];
        let block = vec![offset_of!(BlockPush, size), offset_of!(BlockPush, blocks)];
        let cases: [(&str, &[u8], &Vec<usize>, usize, usize); 8] = [
            ("preprocess", PREPROCESS_COMP, &pre, size_of::<PrePush>(), 56),
            ("preprocess normals", PREPROCESS_NORMALS_COMP, &pre, size_of::<PrePush>(), 56),
            ("preprocess fp32", PREPROCESS_FP32_COMP, &pre, size_of::<PrePush>(), 56),
            ("upsample", UPSAMPLE_COMP, &upsample, size_of::<UpsamplePush>(), 28),
            ("blur", BLUR_COMP, &blur, size_of::<BlurPush>(), 20),
            ("combine", COMBINE_COMP, &combine, size_of::<CombinePush>(), 32),
            ("blur flags", BLUR_FLAGS_COMP, &block, size_of::<BlockPush>(), 16),
            ("blur list", BLUR_LIST_COMP, &block, size_of::<BlockPush>(), 16),
        ];
        for (name, spv, rust, size, glsl_size) in cases {
            let rust: Vec<u32> = rust.iter().map(|&o| o as u32).collect();
            assert_eq!(push_offsets(spv), rust, "{name}");
            assert_eq!(size, glsl_size, "{name} size");
        }
    }
}
