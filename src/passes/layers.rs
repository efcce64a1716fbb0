//! Push constants of the multi-layer passes (pre-process, AO over slices, upsample, combine,
//! blur), laid out as the `Push` blocks of their shaders; a test checks each size and the
//! offsets against the SPIR-V.

use crate::hdao::{CameraConstants, LayerParams, NormalDecode};
use crate::plan::LayerGeom;

fn rcp2(n: u32) -> f32 {
    (2.0f64 / n as f64) as f32
}

#[repr(C)]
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

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlicePush {
    pub full_size: [u32; 2],
    pub scaled_size: [u32; 2],
    pub slice_size: [u32; 2],
    pub rcp2_scaled: [f32; 2],
    pub tan_h: f32,
    pub tan_v: f32,
    pub reject_radius: f32,
    pub accept_radius: f32,
    pub recip_fade_out_dist: f32,
    pub linear_intensity: f32,
    pub view_distance_fade: f32,
    pub view_distance_discard: f32,
    pub recip_fade_interval: f32,
    pub q: f32,
    pub q_times_near: f32,
    pub normal_scale: f32,
    pub normal_decode: u32,
}

impl SlicePush {
    pub fn new(g: &LayerGeom, cam: &CameraConstants, p: &LayerParams, decode: NormalDecode) -> Self {
        SlicePush {
            full_size: [g.full.0, g.full.1],
            scaled_size: [g.scaled.0, g.scaled.1],
            slice_size: [g.slice.0, g.slice.1],
            rcp2_scaled: [rcp2(g.scaled.0), rcp2(g.scaled.1)],
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            reject_radius: p.reject_radius,
            accept_radius: p.accept_radius,
            recip_fade_out_dist: p.recip_fade_out_dist,
            linear_intensity: p.linear_intensity,
            view_distance_fade: p.view_distance_fade,
            view_distance_discard: p.view_distance_discard,
            recip_fade_interval: p.recip_fade_interval(),
            q: cam.q,
            q_times_near: cam.q_times_near,
            normal_scale: p.normal_scale,
            normal_decode: decode.index(),
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpsamplePush {
    pub full_size: [u32; 2],
    pub scaled_size: [u32; 2],
    pub q: f32,
    pub q_times_near: f32,
    pub threshold: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CombinePush {
    pub size: [u32; 2],
    pub pad: [u32; 2],
    pub pow_intensity: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BlockPush {
    pub size: [u32; 2],
    /// 16x16 blocks in x and y.
    pub blocks: [u32; 2],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BlurPush {
    pub size: [u32; 2],
    pub q: f32,
    pub q_times_near: f32,
    pub threshold: f32,
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Member offsets of the block named "Push" in a SPIR-V module.
    pub(crate) fn push_offsets(spv: &[u8]) -> Vec<u32> {
        let words: Vec<u32> =
            spv.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        let mut i = 5;
        let mut push_id = None;
        let mut offsets = std::collections::BTreeMap::new();
        while i < words.len() {
            let op = words[i] & 0xffff;
            let len = (words[i] >> 16) as usize;
            if op == 5 {
                let bytes: Vec<u8> = words[i + 2..i + len].iter().flat_map(|w| w.to_le_bytes()).collect();
                let name: String = bytes.iter().take_while(|&&b| b != 0).map(|&b| b as char).collect();
                if name == "Push" {
                    push_id = Some(words[i + 1]);
                }
            }
            if op == 72 && words[i + 3] == 35 {
                offsets.entry(words[i + 1]).or_insert_with(Vec::new).push((words[i + 2], words[i + 4]));
            }
            i += len.max(1);
        }
        let mut got = offsets.remove(&push_id.expect("a Push block")).expect("its offsets");
        got.sort();
        got.into_iter().map(|(_, o)| o).collect()
    }

    /// Offsets of consecutive repr(C) fields made of 4-byte scalars and arrays.
    fn rust_offsets(sizes: &[usize]) -> Vec<u32> {
        let mut off = 0;
        sizes
            .iter()
            .map(|s| {
                let o = off;
                off += s;
                o as u32
            })
            .collect()
    }

    #[test]
    fn push_blocks_match_the_shaders() {
        use crate::shaders::*;
        let cases: [(&str, &[u8], Vec<usize>, usize); 8] = [
            ("preprocess", PREPROCESS_COMP, vec![8, 8, 8, 8, 4, 4, 4, 4, 4, 4], std::mem::size_of::<PrePush>()),
            ("preprocess normals", PREPROCESS_NORMALS_COMP, vec![8, 8, 8, 8, 4, 4, 4, 4, 4, 4], std::mem::size_of::<PrePush>()),
            ("slices", HDAO_SLICES_COMP, vec![8, 8, 8, 8, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4], std::mem::size_of::<SlicePush>()),
            ("upsample", UPSAMPLE_COMP, vec![8, 8, 4, 4, 4], std::mem::size_of::<UpsamplePush>()),
            ("blur", BLUR_COMP, vec![8, 4, 4, 4], std::mem::size_of::<BlurPush>()),
            ("combine", COMBINE_COMP, vec![8, 8, 16], std::mem::size_of::<CombinePush>()),
            ("blur flags", BLUR_FLAGS_COMP, vec![8, 8], std::mem::size_of::<BlockPush>()),
            ("blur list", BLUR_LIST_COMP, vec![8, 8], std::mem::size_of::<BlockPush>()),
        ];
        for (name, spv, sizes, rust_size) in cases {
            let mut expected = rust_offsets(&sizes);
            if name == "combine" {
                expected = vec![0, 16]; // uvec2 size, then vec4 at its 16-byte alignment
            }
            assert_eq!(push_offsets(spv), expected, "{name}");
            assert_eq!(rust_size, sizes.iter().sum::<usize>(), "{name} size");
        }
        let mut fused = rust_offsets(&[8, 8, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4]);
        fused.truncate(15);
        assert_eq!(push_offsets(HDAO_RANDOM_COMP), fused, "fused random");
        assert_eq!(push_offsets(HDAO_SLICES_RANDOM_COMP), push_offsets(HDAO_SLICES_COMP), "slices random");
    }
}
