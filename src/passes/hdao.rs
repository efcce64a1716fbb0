//! The HDAO pass (`spirv/hdao.comp`): hardware depth (and normals) in, the layer's AO (R8) out.

use crate::error::{AoError, AoResult, VkResultExt};
use crate::hdao::{CameraConstants, LayerParams, NormalDecode, GROUP_DIM};
use crate::settings::Config;
use crate::vk::device::Gpu;
use crate::vk::pipeline::{self, Specialization};
use ash::vk;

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

/// Which depth and normal views (in which layouts) a descriptor set was written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputKey {
    pub depth: vk::ImageView,
    pub depth_layout: vk::ImageLayout,
    pub normal: vk::ImageView,
    pub normal_layout: vk::ImageLayout,
}

/// Descriptor sets cached per input views until the next Resize (see the README: views are
/// never rewritten while a frame in flight may use them).
pub const MAX_INPUT_SETS: u32 = 64;

pub struct HdaoPass {
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
    pool: vk::DescriptorPool,
    sets: Vec<(InputKey, vk::DescriptorSet)>,
    pipeline: vk::Pipeline,
    pipeline_key: Option<(usize, bool)>,
}

impl HdaoPass {
    fn empty() -> HdaoPass {
        HdaoPass {
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            module: vk::ShaderModule::null(),
            pool: vk::DescriptorPool::null(),
            sets: Vec::new(),
            pipeline: vk::Pipeline::null(),
            pipeline_key: None,
        }
    }

    pub fn new(gpu: &Gpu) -> AoResult<HdaoPass> {
        let mut pass = Self::empty();
        if let Err(e) = pass.create(gpu) {
            pass.destroy(gpu);
            return Err(e);
        }
        Ok(pass)
    }

    fn create(&mut self, gpu: &Gpu) -> AoResult<()> {
        let cs = vk::ShaderStageFlags::COMPUTE;
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(cs),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(cs),
            vk::DescriptorSetLayoutBinding::default()
                .binding(2)
                .descriptor_type(vk::DescriptorType::STORAGE_IMAGE)
                .descriptor_count(1)
                .stage_flags(cs),
        ];
        self.set_layout = pipeline::set_layout(gpu, &bindings)?;
        self.layout = pipeline::pipeline_layout(gpu, self.set_layout, cs, std::mem::size_of::<HdaoPush>() as u32)?;
        self.module = pipeline::shader_module(gpu, crate::shaders::HDAO_COMP)?;
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER, descriptor_count: 2 * MAX_INPUT_SETS },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_IMAGE, descriptor_count: MAX_INPUT_SETS },
        ];
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(MAX_INPUT_SETS).pool_sizes(&sizes);
        // SAFETY: valid create info.
        self.pool = unsafe { gpu.device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
        Ok(())
    }

    /// Builds the pipeline for this config's permutation unless it is already built.
    /// Returns whether a new pipeline was created.
    pub fn prepare(&mut self, gpu: &Gpu, config: &Config) -> AoResult<bool> {
        let key = (config.valleys, config.normals);
        if self.pipeline_key == Some(key) {
            return Ok(false);
        }
        let spec = Specialization::new(&[(0, config.valleys as u32), (1, config.normals as u32)]);
        let p = pipeline::compute_pipeline(gpu, self.layout, self.module, &spec)?;
        if self.pipeline != vk::Pipeline::null() {
            // SAFETY: Resize waited for the device to be idle.
            unsafe { gpu.device.destroy_pipeline(self.pipeline, None) };
        }
        self.pipeline = p;
        self.pipeline_key = Some(key);
        Ok(true)
    }

    pub fn pipeline(&self) -> vk::Pipeline {
        self.pipeline
    }

    /// Drops every cached set (Resize, after the device is idle).
    pub fn reset_sets(&mut self, gpu: &Gpu) -> AoResult<()> {
        self.sets.clear();
        // SAFETY: no set of the pool is in use (device idle).
        unsafe { gpu.device.reset_descriptor_pool(self.pool, vk::DescriptorPoolResetFlags::empty()) }
            .vk("vkResetDescriptorPool")
    }

    /// The set for these inputs, written on first use.
    pub fn set_for(
        &mut self,
        gpu: &Gpu,
        key: InputKey,
        sampler: vk::Sampler,
        ao_view: vk::ImageView,
    ) -> AoResult<vk::DescriptorSet> {
        if let Some(&(_, s)) = self.sets.iter().find(|(k, _)| *k == key) {
            return Ok(s);
        }
        if self.sets.len() as u32 >= MAX_INPUT_SETS {
            return Err(AoError::invalid_argument(format!(
                "more than {MAX_INPUT_SETS} distinct depth/normal views since the last AO_Resize; call AO_Resize"
            )));
        }
        let layouts = [self.set_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.pool).set_layouts(&layouts);
        // SAFETY: the pool has room (counted above).
        let set = unsafe { gpu.device.allocate_descriptor_sets(&alloc) }.vk("vkAllocateDescriptorSets")?[0];
        let depth = [vk::DescriptorImageInfo { sampler, image_view: key.depth, image_layout: key.depth_layout }];
        let normal = [vk::DescriptorImageInfo { sampler, image_view: key.normal, image_layout: key.normal_layout }];
        let ao = [vk::DescriptorImageInfo {
            sampler: vk::Sampler::null(),
            image_view: ao_view,
            image_layout: vk::ImageLayout::GENERAL,
        }];
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .image_info(&depth),
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .image_info(&normal),
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(2)
                .descriptor_type(vk::DescriptorType::STORAGE_IMAGE)
                .image_info(&ao),
        ];
        // SAFETY: the set is new, not in use.
        unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
        self.sets.push((key, set));
        Ok(set)
    }

    pub fn record(&self, gpu: &Gpu, cmd: vk::CommandBuffer, set: vk::DescriptorSet, push: &HdaoPush) {
        let d = &gpu.device;
        let groups = |n: u32| n.div_ceil(GROUP_DIM);
        // SAFETY: cmd is recording (caller's contract); every object is live.
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout, 0, &[set], &[]);
            d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::COMPUTE, 0, push.bytes());
            d.cmd_dispatch(cmd, groups(push.size[0]), groups(push.size[1]), 1);
        }
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        // SAFETY: device idle; null handles are ignored by vkDestroy*.
        unsafe {
            gpu.device.destroy_pipeline(self.pipeline, None);
            gpu.device.destroy_descriptor_pool(self.pool, None);
            gpu.device.destroy_shader_module(self.module, None);
            gpu.device.destroy_pipeline_layout(self.layout, None);
            gpu.device.destroy_descriptor_set_layout(self.set_layout, None);
        }
        *self = Self::empty();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The push block's member offsets as glslang laid them out in hdao_comp.spv
    /// (OpMemberDecorate ... Offset), against the Rust struct.
    #[test]
    fn push_layout_matches_spirv() {
        let words: Vec<u32> = crate::shaders::HDAO_COMP
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        // Find the struct id named "Push" (OpName = 5), then its member offsets
        // (OpMemberDecorate = 72, decoration Offset = 35).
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
        let id = push_id.expect("Push block in hdao_comp.spv");
        let mut got = offsets.remove(&id).expect("offsets of Push");
        got.sort();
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
        let spirv: Vec<u32> = got.iter().map(|&(_, off)| off).collect();
        assert_eq!(spirv, rust.to_vec());
        assert_eq!(std::mem::size_of::<HdaoPush>(), 68);
    }
}
