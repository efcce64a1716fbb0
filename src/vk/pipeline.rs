//! Shader modules, layouts and pipelines.

use super::device::Gpu;
use crate::error::{AoError, AoResult};
use ash::vk;

pub fn shader_module(gpu: &Gpu, spv: &[u8]) -> AoResult<vk::ShaderModule> {
    let words = ash::util::read_spv(&mut std::io::Cursor::new(spv))
        .map_err(|e| AoError::new(crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL, format!("bad SPIR-V: {e}")))?;
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: valid SPIR-V (spirv-val checked); destroyed by the caller.
    crate::vk::fault::guard("vkCreateShaderModule", || unsafe { gpu.device.create_shader_module(&info, None) })
}

pub fn set_layout(gpu: &Gpu, bindings: &[vk::DescriptorSetLayoutBinding]) -> AoResult<vk::DescriptorSetLayout> {
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(bindings);
    // SAFETY: valid create info.
    crate::vk::fault::guard("vkCreateDescriptorSetLayout", || unsafe { gpu.device.create_descriptor_set_layout(&info, None) })
}

/// A set layout whose descriptors are pushed into the command buffer with each use
/// (VK_KHR_push_descriptor) instead of allocated: for views that may change every frame.
pub fn push_set_layout(gpu: &Gpu, bindings: &[vk::DescriptorSetLayoutBinding]) -> AoResult<vk::DescriptorSetLayout> {
    let info = vk::DescriptorSetLayoutCreateInfo::default()
        .flags(vk::DescriptorSetLayoutCreateFlags::PUSH_DESCRIPTOR_KHR)
        .bindings(bindings);
    // SAFETY: valid create info; check_support made sure the device has the extension.
    crate::vk::fault::guard("vkCreateDescriptorSetLayout", || unsafe { gpu.device.create_descriptor_set_layout(&info, None) })
}

/// Pushes `writes` as set `set` of `layout` (a push-descriptor set layout) into `cmd`.
pub fn push_descriptors(gpu: &Gpu, cmd: vk::CommandBuffer, layout: vk::PipelineLayout, set: u32, writes: &[vk::WriteDescriptorSet]) -> AoResult<()> {
    let Some(push) = gpu.push_descriptor else {
        return Err(AoError::unsupported_device("VK_KHR_push_descriptor is not enabled on the device"));
    };
    // SAFETY: cmd is recording (the caller's contract); the writes' views and samplers are live
    // for as long as the command buffer may run (the engine's views: the README's lifetime rule).
    unsafe { push(cmd, vk::PipelineBindPoint::COMPUTE, layout, set, writes.len() as u32, writes.as_ptr()) };
    Ok(())
}

pub fn pipeline_layout(
    gpu: &Gpu,
    set_layout: vk::DescriptorSetLayout,
    stages: vk::ShaderStageFlags,
    push_size: u32,
) -> AoResult<vk::PipelineLayout> {
    let sets = [set_layout];
    let ranges = [vk::PushConstantRange { stage_flags: stages, offset: 0, size: push_size }];
    let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&sets).push_constant_ranges(&ranges);
    // SAFETY: valid create info.
    crate::vk::fault::guard("vkCreatePipelineLayout", || unsafe { gpu.device.create_pipeline_layout(&info, None) })
}

/// Specialization data: (constant id, u32 value) pairs.
pub struct Specialization {
    entries: Vec<vk::SpecializationMapEntry>,
    data: Vec<u8>,
}

impl Specialization {
    pub fn new(values: &[(u32, u32)]) -> Self {
        let mut entries = Vec::new();
        let mut data = Vec::new();
        for (i, &(id, v)) in values.iter().enumerate() {
            entries.push(vk::SpecializationMapEntry { constant_id: id, offset: (i * 4) as u32, size: 4 });
            data.extend_from_slice(&v.to_ne_bytes());
        }
        Specialization { entries, data }
    }
    pub fn info(&self) -> vk::SpecializationInfo<'_> {
        vk::SpecializationInfo::default().map_entries(&self.entries).data(&self.data)
    }
}

pub fn compute_pipeline(
    gpu: &Gpu,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
    spec: &Specialization,
) -> AoResult<vk::Pipeline> {
    let spec_info = spec.info();
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module)
        .name(c"main")
        .specialization_info(&spec_info);
    let info = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout)];
    // SAFETY: valid create info.
    crate::vk::fault::guard("vkCreateComputePipelines", || unsafe {
        gpu.device.create_compute_pipelines(gpu.pipeline_cache, &info, None).map_err(|(_, r)| r)
    })
    .and_then(|p| p.first().copied().ok_or_else(|| AoError::vulkan("vkCreateComputePipelines", vk::Result::ERROR_UNKNOWN)))
}

/// What a graphics pipeline reads as vertex input.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum VertexInput {
    /// Nothing: the full-screen triangle from `gl_VertexIndex`.
    None,
    /// One per-instance uint (location 0, a 4-byte step from vertex buffer binding 0): the tiled
    /// output pass, one instance a listed tile.
    PerInstanceTile,
}

/// A graphics pipeline for dynamic rendering into one colour attachment.
pub fn graphics_pipeline(
    gpu: &Gpu,
    layout: vk::PipelineLayout,
    vert: vk::ShaderModule,
    frag: vk::ShaderModule,
    format: vk::Format,
    blend: vk::PipelineColorBlendAttachmentState,
    input: VertexInput,
) -> AoResult<vk::Pipeline> {
    let stages = [
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vert).name(c"main"),
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::FRAGMENT).module(frag).name(c"main"),
    ];
    let bindings = [vk::VertexInputBindingDescription { binding: 0, stride: 4, input_rate: vk::VertexInputRate::INSTANCE }];
    let attributes = [vk::VertexInputAttributeDescription { location: 0, binding: 0, format: vk::Format::R32_UINT, offset: 0 }];
    let vertex_input = if input == VertexInput::PerInstanceTile {
        vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes)
    } else {
        vk::PipelineVertexInputStateCreateInfo::default()
    };
    let input_assembly =
        vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::NONE)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let attachments = [blend];
    let color_blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
    let dynamic = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic_state = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic);
    let formats = [format];
    let mut rendering = vk::PipelineRenderingCreateInfo::default().color_attachment_formats(&formats);
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .color_blend_state(&color_blend)
        .dynamic_state(&dynamic_state)
        .layout(layout)
        .push_next(&mut rendering)];
    // SAFETY: valid create info.
    crate::vk::fault::guard("vkCreateGraphicsPipelines", || unsafe {
        gpu.device.create_graphics_pipelines(gpu.pipeline_cache, &info, None).map_err(|(_, r)| r)
    })
    .and_then(|p| p.first().copied().ok_or_else(|| AoError::vulkan("vkCreateGraphicsPipelines", vk::Result::ERROR_UNKNOWN)))
}

/// A descriptor pool of `max_sets` sets holding `per_set` descriptors of each type per set
/// (types with 0 are left out).
pub fn descriptor_pool(gpu: &Gpu, max_sets: u32, per_set: &[(vk::DescriptorType, u32)]) -> AoResult<vk::DescriptorPool> {
    let sizes: Vec<vk::DescriptorPoolSize> = per_set
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|&(ty, n)| vk::DescriptorPoolSize { ty, descriptor_count: n * max_sets })
        .collect();
    let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets).pool_sizes(&sizes);
    // SAFETY: a valid create info; the caller destroys the pool.
    crate::vk::fault::guard("vkCreateDescriptorPool", || unsafe { gpu.device.create_descriptor_pool(&info, None) })
}
