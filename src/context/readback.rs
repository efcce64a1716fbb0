//! Test hooks of the host path (the `testkit` feature): a frame profiled pass by pass, and
//! the intermediate images of the last frame read back.

use super::{Context, HostBuffers};
use crate::error::{AoError, AoResult, VkResultExt};
use crate::ffi::desc::AO_TIMINGS;
use crate::settings::Settings;
use crate::vk::resources::HostBuffer;
use ash::vk;

/// The library's intermediate images after the last frame, decoded to floats.
#[derive(Clone, Debug, Default)]
pub struct Stages {
    /// (kind, layer index (0 for Combined), texels: 4 floats each for Preprocessed, else 1).
    pub images: Vec<(crate::context::StageKind, usize, Vec<f32>)>,
    /// Per active layer: (layer index, tiles the classification listed, tiles in all); then
    /// per blur: (100 + its position in the plan, blocks listed, blocks in all).
    pub tiles: Vec<(usize, u32, u32)>,
}

impl Stages {
    pub fn get(&self, kind: crate::context::StageKind, layer: usize) -> Option<&[f32]> {
        self.images.iter().find(|(k, l, _)| *k == kind && *l == layer).map(|(_, _, v)| v.as_slice())
    }
}

impl Context {
    /// As `render_host`, but each pass is submitted and waited for on its own and timed with
    /// the CPU clock (the benchmark's per-pass table on llvmpipe; see `record_frame`).
    pub fn render_host_profiled(&mut self, s: &Settings, b: &mut HostBuffers) -> AoResult<AO_TIMINGS> {
        if self.host.is_none() || self.config() != Some(s.config) {
            self.render_host(s, b)?; // sizes everything first
        }
        let start = std::time::Instant::now();
        self.profile_fence = self.host.as_ref().map(|h| h.fence);
        self.profile_marks.clear();
        let r = self.render_host(s, b);
        self.profile_fence = None;
        r?;
        let marks = std::mem::take(&mut self.profile_marks);
        let at = |i: usize| marks.iter().find(|m| m.0 as usize == i).map(|m| m.1).unwrap_or(start);
        let ms = |a: usize, b: usize| at(b).saturating_duration_since(at(a)).as_secs_f32() * 1e3;
        Ok(crate::context::timings_from(self.last_frame_stages(), ms))
    }

    /// Copies every intermediate image of the last frame to host memory (the per-pass tests and
    /// offline tools use it; it waits for the device). Needs a queue, like the host path.
    pub fn read_stages(&mut self) -> AoResult<Stages> {
        if self.gpu.queue == vk::Queue::null() {
            return Err(AoError::invalid_pointer("reading the stages needs m_pQueue"));
        }
        let Some(hp) = self.host.as_ref() else {
            return Err(AoError::new(crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "run the host path first"));
        };
        let (cmd, fence) = (hp.cmd, hp.fence);
        let list = self.stage_images();
        let tile_list = self.stage_tiles();
        let d = self.gpu.device.clone();
        let mut buffers: Vec<HostBuffer> = Vec::new();
        let mut tile_buffers: Vec<HostBuffer> = Vec::new();
        let result = (|| -> AoResult<Stages> {
            // SAFETY: the command buffer and fence are the host path's, idle (waited on).
            unsafe {
                d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
                let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
                d.begin_command_buffer(cmd, &begin).vk("vkBeginCommandBuffer")?;
                let m = [vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                    .dst_access_mask(vk::AccessFlags::TRANSFER_READ)];
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::ALL_COMMANDS, vk::PipelineStageFlags::TRANSFER,
                    vk::DependencyFlags::empty(), &m, &[], &[]);
                for &(_, _, image, format, extent, layers) in &list {
                    let texel = match format {
                        vk::Format::R8_UNORM => 1,
                        vk::Format::R16_SFLOAT => 2,
                        vk::Format::R32_SFLOAT => 4,
                        vk::Format::R32G32B32A32_SFLOAT => 16,
                        _ => 8,
                    };
                    let size = extent.width as u64 * extent.height as u64 * layers as u64 * texel;
                    let buf = HostBuffer::new(&self.gpu, size, vk::BufferUsageFlags::TRANSFER_DST)?;
                    let region = super::host::color_copy(0, extent, layers);
                    d.cmd_copy_image_to_buffer(cmd, image, vk::ImageLayout::GENERAL, buf.buffer, &[region]);
                    buffers.push(buf);
                }
                for &(_, tiles, _) in &tile_list {
                    let buf = HostBuffer::new(&self.gpu, 16, vk::BufferUsageFlags::TRANSFER_DST)?;
                    d.cmd_copy_buffer(cmd, tiles, buf.buffer, &[vk::BufferCopy { src_offset: 0, dst_offset: 0, size: 16 }]);
                    tile_buffers.push(buf);
                }
                let m = [vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                    .dst_access_mask(vk::AccessFlags::HOST_READ)];
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST,
                    vk::DependencyFlags::empty(), &m, &[], &[]);
                d.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
                let cmds = [cmd];
                let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
                crate::vk::fault::guard("vkQueueSubmit", || d.queue_submit(self.gpu.queue, &submit, fence))?;
                let waited = d.wait_for_fences(&[fence], true, u64::MAX).vk("vkWaitForFences");
                d.reset_fences(&[fence]).vk("vkResetFences")?;
                waited?;
            }
            let mut stages = Stages::default();
            for (&(kind, layer, _, format, _, _), buf) in list.iter().zip(&buffers) {
                let n = buf.size as usize;
                // SAFETY: mapped, coherent, `size` bytes, written by the copy we waited for.
                let bytes = unsafe { std::slice::from_raw_parts(buf.mapped as *const u8, n) };
                let values: Vec<f32> = match format {
                    vk::Format::R8_UNORM => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
                    vk::Format::R16_SFLOAT => bytes
                        .chunks_exact(2)
                        .flat_map(|c| [crate::hdao::f16_bits_to_f32(u16::from_le_bytes([c[0], c[1]])), 0.0, 0.0, 0.0])
                        .collect(),
                    vk::Format::R32_SFLOAT => bytes
                        .chunks_exact(4)
                        .flat_map(|c| [f32::from_le_bytes([c[0], c[1], c[2], c[3]]), 0.0, 0.0, 0.0])
                        .collect(),
                    vk::Format::R32G32B32A32_SFLOAT => {
                        bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
                    }
                    _ => bytes.chunks_exact(2).map(|c| crate::hdao::f16_bits_to_f32(u16::from_le_bytes([c[0], c[1]]))).collect(),
                };
                stages.images.push((kind, layer, values));
            }
            for (&(layer, _, total), buf) in tile_list.iter().zip(&tile_buffers) {
                // SAFETY: mapped, coherent, 16 bytes, written by the copy we waited for.
                let listed = unsafe { *(buf.mapped as *const u32) };
                stages.tiles.push((layer, listed, total));
            }
            Ok(stages)
        })();
        for mut b in buffers.into_iter().chain(tile_buffers) {
            b.destroy(&self.gpu);
        }
        result
    }
}
