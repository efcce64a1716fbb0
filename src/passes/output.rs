//! The output pass (`spirv/output.vert` + `output.frag`): the layer's AO, to the power
//! m_PowIntensity, drawn into the engine's image with dynamic rendering under the channel mask
//! or the engine's blend state. Tiled (`output_tiles.vert`, for one fused full-resolution layer
//! when every channel is written without blending): the render pass clears the image to 1 and
//! one instance a listed tile draws the rest (`vkCmdDrawIndirect`; the classification counts
//! the instances), so the output of sky and far tiles costs a clear.

use crate::error::AoResult;
use crate::vk::barrier::{Access, Barrier, Transition};
use crate::vk::device::Gpu;
use crate::vk::pipeline;
use crate::vk::resources::descriptor_write;
use ash::vk;

/// The blend state as plain integers, so pipelines can be keyed and compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BlendKey([i32; 8]);

impl BlendKey {
    /// No blending, write mask = channel mask.
    pub fn mask(mask: u32) -> Self {
        BlendKey([0, 0, 0, 0, 0, 0, 0, mask as i32])
    }
    pub fn from_state(s: &vk::PipelineColorBlendAttachmentState) -> Self {
        BlendKey([
            s.blend_enable as i32,
            s.src_color_blend_factor.as_raw(),
            s.dst_color_blend_factor.as_raw(),
            s.color_blend_op.as_raw(),
            s.src_alpha_blend_factor.as_raw(),
            s.dst_alpha_blend_factor.as_raw(),
            s.alpha_blend_op.as_raw(),
            s.color_write_mask.as_raw() as i32,
        ])
    }
    pub fn blends(&self) -> bool {
        self.0[0] != 0
    }
    pub fn write_mask(&self) -> u32 {
        self.0[7] as u32
    }
    pub fn state(&self) -> vk::PipelineColorBlendAttachmentState {
        let b = &self.0;
        vk::PipelineColorBlendAttachmentState {
            blend_enable: if b[0] != 0 { vk::TRUE } else { vk::FALSE },
            src_color_blend_factor: vk::BlendFactor::from_raw(b[1]),
            dst_color_blend_factor: vk::BlendFactor::from_raw(b[2]),
            color_blend_op: vk::BlendOp::from_raw(b[3]),
            src_alpha_blend_factor: vk::BlendFactor::from_raw(b[4]),
            dst_alpha_blend_factor: vk::BlendFactor::from_raw(b[5]),
            alpha_blend_op: vk::BlendOp::from_raw(b[6]),
            color_write_mask: vk::ColorComponentFlags::from_raw(b[7] as u32),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutputKey {
    pub format: vk::Format,
    pub blend: BlendKey,
}

impl OutputKey {
    /// The engine's blend state when given, else no blending under the channel mask.
    pub fn new(format: vk::Format, blend: Option<BlendKey>, mask: u32) -> Self {
        OutputKey { format, blend: blend.unwrap_or(BlendKey::mask(mask)) }
    }
}

impl OutputKey {
    /// Whether a clear to 1 plus the listed tiles gives the same image as the full-screen draw:
    /// no blending, and every channel of the format written.
    pub fn tileable(&self) -> bool {
        let channels = match self.format {
            vk::Format::R8_UNORM | vk::Format::R16_SFLOAT | vk::Format::R32_SFLOAT => 0x1,
            _ => 0xF,
        };
        !self.blend.blends() && self.blend.write_mask() & channels == channels
    }
}

crate::push_constants! {
    /// The push constants of both vertex shaders and the fragment shader.
    pub struct OutputPush {
        pub pow_intensity: f32,
        pub width: u32,
        pub height: u32,
    }
}

/// The listed tiles of a fused layer: its tile buffer, the offset of the list (read as a
/// per-instance vertex attribute) and of the draw arguments the classification counts.
#[derive(Clone, Copy, Debug)]
pub struct TileDraw {
    pub buffer: vk::Buffer,
    pub list_offset: u64,
    pub args_offset: u64,
}

/// The formats the output pass supports (others: UNSUPPORTED_FORMAT at Resize).
pub const OUTPUT_FORMATS: [vk::Format; 6] = [
    vk::Format::R8_UNORM,
    vk::Format::R8G8B8A8_UNORM,
    vk::Format::B8G8R8A8_UNORM,
    vk::Format::R16_SFLOAT,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R32_SFLOAT,
];

pub struct OutputPass {
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    vert: vk::ShaderModule,
    tiles_vert: vk::ShaderModule,
    frag: vk::ShaderModule,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    /// Per key: the full-screen pipeline and, for a tileable key, the tiled one (else null).
    pipelines: Vec<(OutputKey, vk::Pipeline, vk::Pipeline)>,
}

impl OutputPass {
    /// Holds nothing (destroying it does nothing).
    pub fn empty() -> OutputPass {
        OutputPass {
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            vert: vk::ShaderModule::null(),
            tiles_vert: vk::ShaderModule::null(),
            frag: vk::ShaderModule::null(),
            pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
            pipelines: Vec::new(),
        }
    }

    pub fn pipeline_count(&self) -> usize {
        self.pipelines.iter().map(|(_, _, t)| 1 + (*t != vk::Pipeline::null()) as usize).sum()
    }

    pub fn new(gpu: &Gpu) -> AoResult<OutputPass> {
        let mut pass = Self::empty();
        if let Err(e) = pass.create(gpu) {
            pass.destroy(gpu);
            return Err(e);
        }
        Ok(pass)
    }

    fn create(&mut self, gpu: &Gpu) -> AoResult<()> {
        let fs = vk::ShaderStageFlags::FRAGMENT;
        let vs = vk::ShaderStageFlags::VERTEX;
        let bindings = [vk::DescriptorSetLayoutBinding::default()
            .binding(0)
            .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
            .descriptor_count(1)
            .stage_flags(fs)];
        self.set_layout = pipeline::set_layout(gpu, &bindings)?;
        self.layout = pipeline::pipeline_layout(gpu, self.set_layout, vs | fs, std::mem::size_of::<OutputPush>() as u32)?;
        self.vert = pipeline::shader_module(gpu, crate::shaders::OUTPUT_VERT)?;
        self.tiles_vert = pipeline::shader_module(gpu, crate::shaders::OUTPUT_TILES_VERT)?;
        self.frag = pipeline::shader_module(gpu, crate::shaders::OUTPUT_FRAG)?;
        let sizes = [vk::DescriptorPoolSize { ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER, descriptor_count: 1 }];
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: valid create infos.
        unsafe {
            self.pool = crate::vk::fault::guard("vkCreateDescriptorPool", || gpu.device.create_descriptor_pool(&info, None))?;
            let layouts = [self.set_layout];
            let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.pool).set_layouts(&layouts);
            self.set = crate::vk::fault::guard("vkAllocateDescriptorSets", || gpu.device.allocate_descriptor_sets(&alloc))?[0];
        }
        Ok(())
    }

    /// Points the set at the (new) AO image. Resize calls it with the device idle.
    pub fn bind_ao(&self, gpu: &Gpu, sampler: vk::Sampler, ao_view: vk::ImageView) {
        let info = [vk::DescriptorImageInfo { sampler, image_view: ao_view, image_layout: vk::ImageLayout::GENERAL }];
        let writes = [descriptor_write(self.set, 0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER).image_info(&info)];
        // SAFETY: the set is not in use (device idle).
        unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
    }

    pub fn has(&self, key: &OutputKey) -> bool {
        self.pipelines.iter().any(|(k, _, _)| k == key)
    }

    /// Builds the pipeline for `key` and, with `tiled` and a tileable key, the tiled one, unless
    /// they exist. Returns whether any was created.
    pub fn prepare(&mut self, gpu: &Gpu, key: OutputKey, tiled: bool) -> AoResult<bool> {
        let tiled = tiled && key.tileable();
        // The full-screen triangle reads no vertex input; the tiled draw reads its tile from a
        // per-instance attribute. Both share the layout and the fragment shader.
        let build = |gpu: &Gpu, tiled: bool| {
            let (vert, input) = if tiled {
                (self.tiles_vert, pipeline::VertexInput::PerInstanceTile)
            } else {
                (self.vert, pipeline::VertexInput::None)
            };
            pipeline::graphics_pipeline(gpu, self.layout, vert, self.frag, key.format, key.blend.state(), input)
        };
        if let Some(i) = self.pipelines.iter().position(|(k, _, _)| *k == key) {
            if !tiled || self.pipelines[i].2 != vk::Pipeline::null() {
                return Ok(false);
            }
            let t = build(gpu, true)?;
            self.pipelines[i].2 = t;
            return Ok(true);
        }
        let p = build(gpu, false)?;
        let t = if tiled {
            match build(gpu, true) {
                Ok(t) => t,
                Err(e) => {
                    // SAFETY: just created, never used.
                    unsafe { gpu.device.destroy_pipeline(p, None) };
                    return Err(e);
                }
            }
        } else {
            vk::Pipeline::null()
        };
        self.pipelines.push((key, p, t));
        Ok(true)
    }

    /// Records the draw. The caller checked that the pipelines for `key` exist. With `tiles`
    /// (one fused layer) and a tileable key, the image is cleared to 1 and only the listed
    /// tiles are drawn.
    #[allow(clippy::too_many_arguments)]
    pub fn record(&self, gpu: &Gpu, cmd: vk::CommandBuffer, key: &OutputKey, target: vk::ImageView,
                  layout: vk::ImageLayout, extent: vk::Extent2D, pow_intensity: f32, tiles: Option<TileDraw>) {
        let Some(&(_, full, tiled)) = self.pipelines.iter().find(|(k, _, _)| k == key) else { return };
        let tiles = tiles.filter(|_| tiled != vk::Pipeline::null());
        let d = &gpu.device;
        let one = vk::ClearValue { color: vk::ClearColorValue { float32: [1.0; 4] } };
        let attachments = [vk::RenderingAttachmentInfo::default()
            .image_view(target)
            .image_layout(layout)
            .load_op(if tiles.is_some() { vk::AttachmentLoadOp::CLEAR } else { vk::AttachmentLoadOp::LOAD })
            .clear_value(one)
            .store_op(vk::AttachmentStoreOp::STORE)];
        let area = vk::Rect2D { offset: vk::Offset2D { x: 0, y: 0 }, extent };
        let rendering = vk::RenderingInfo::default().render_area(area).layer_count(1).color_attachments(&attachments);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let push = OutputPush { pow_intensity, width: extent.width, height: extent.height };
        let push_bytes = crate::passes::kernel::push_bytes(&push);
        // SAFETY: cmd is recording outside a render pass (caller's contract).
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, if tiles.is_some() { tiled } else { full });
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout, 0, &[self.set], &[]);
            d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT, 0, push_bytes);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_set_scissor(cmd, 0, &[area]);
            match tiles {
                Some(t) => {
                    d.cmd_bind_vertex_buffers(cmd, 0, &[t.buffer], &[t.list_offset]);
                    d.cmd_draw_indirect(cmd, t.buffer, t.args_offset, 1, 16);
                }
                None => d.cmd_draw(cmd, 3, 1, 0, 0),
            }
            d.cmd_end_rendering(cmd);
        }
    }

    /// Destroys the pipelines that `keep` does not name, and the tiled ones unless `tiled`
    /// (Resize, device idle).
    pub fn retain(&mut self, gpu: &Gpu, keep: &[OutputKey], tiled: bool) {
        self.pipelines.retain_mut(|(k, p, t)| {
            let kept = keep.contains(k);
            if !kept || !tiled {
                // SAFETY: device idle; a null handle is ignored.
                unsafe { gpu.device.destroy_pipeline(*t, None) };
                *t = vk::Pipeline::null();
            }
            if !kept {
                // SAFETY: device idle.
                unsafe { gpu.device.destroy_pipeline(*p, None) };
            }
            kept
        });
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        self.retain(gpu, &[], false);
        // SAFETY: device idle; null handles are ignored.
        unsafe {
            gpu.device.destroy_descriptor_pool(self.pool, None);
            gpu.device.destroy_shader_module(self.vert, None);
            gpu.device.destroy_shader_module(self.tiles_vert, None);
            gpu.device.destroy_shader_module(self.frag, None);
            gpu.device.destroy_pipeline_layout(self.layout, None);
            gpu.device.destroy_descriptor_set_layout(self.set_layout, None);
        }
        self.pool = vk::DescriptorPool::null();
        self.vert = vk::ShaderModule::null();
        self.tiles_vert = vk::ShaderModule::null();
        self.frag = vk::ShaderModule::null();
        self.layout = vk::PipelineLayout::null();
        self.set_layout = vk::DescriptorSetLayout::null();
        self.set = vk::DescriptorSet::null();
    }
}

/// The output pass of a frame: the compute results before the fragment (and tiled vertex)
/// reads, the engine image's transitions around the draw, and the draw.
pub struct Draw {
    tiles: Option<TileDraw>,
    pow_layer: Option<usize>,
}

impl Draw {
    pub fn new(b: &super::Build) -> Draw {
        let tiles = b
            .plan
            .tiled_output
            .then(|| b.plan.layers.first().zip(b.res.layers.first()))
            .flatten()
            .map(|(lp, lr)| TileDraw { buffer: lr.tiles, list_offset: 16, args_offset: lp.tile_draw_offset() });
        Draw { tiles, pow_layer: b.plan.output_pow_layer }
    }
}

/// The engine image's whole colour subresource (mip 0, layer 0) from `old` to `new`.
pub fn target_transition(image: vk::Image, old: vk::ImageLayout, new: vk::ImageLayout) -> Transition {
    Transition { image, old, new, range: crate::vk::resources::subresource(vk::ImageAspectFlags::COLOR) }
}

impl super::Pass for Draw {
    fn stage(&self) -> super::Stage {
        super::Stage::Output
    }

    fn record(&self, r: &super::Rec) -> AoResult<()> {
        type S = vk::PipelineStageFlags;
        type A = vk::AccessFlags;
        let t = &r.frame.target;
        let engine_image = t.image != vk::Image::null();
        // The tiled output reads the tile list as a vertex buffer (its indirect read is covered
        // by the barrier after the classification).
        let results = Barrier::memory(
            Access::new(S::COMPUTE_SHADER, A::SHADER_WRITE),
            Access::new(S::FRAGMENT_SHADER | S::VERTEX_INPUT, A::SHADER_READ | A::VERTEX_ATTRIBUTE_READ),
        );
        if engine_image {
            // The engine's earlier use of its image: wait for all of it (see the README).
            let target = Barrier::image(
                Access::new(S::ALL_COMMANDS, A::MEMORY_WRITE),
                Access::new(S::COLOR_ATTACHMENT_OUTPUT, A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE),
                target_transition(t.image, t.before, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
            );
            crate::vk::barrier::record_all(r.gpu, r.cmd, &[results, target]);
        } else {
            r.barrier(&results);
        }
        let layout = if engine_image { vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL } else { t.before };
        let pow = self.pow_layer.map(|i| r.s.layers[i].pow_intensity).unwrap_or(1.0);
        let extent = vk::Extent2D { width: r.s.config.width, height: r.s.config.height };
        r.output.record(r.gpu, r.cmd, &t.key, t.view, layout, extent, pow, self.tiles);
        if engine_image {
            r.barrier(&Barrier::image(
                Access::new(S::COLOR_ATTACHMENT_OUTPUT, A::COLOR_ATTACHMENT_WRITE),
                Access::new(S::ALL_COMMANDS, A::MEMORY_READ | A::MEMORY_WRITE),
                target_transition(t.image, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL, t.after),
            ));
        }
        Ok(())
    }
}
