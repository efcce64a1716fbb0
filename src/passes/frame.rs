//! The start of every frame: the library's images leave UNDEFINED (first frame after a
//! Resize) or wait for the previous frame's use; the tile lists and the blurs' block lists are
//! reset; the AO passes' targets are cleared to 1 (the tiles the classification leaves out are
//! never written). `Ready` makes all of it, and the pre-process's slices, visible to the
//! classification.

use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::vk::barrier::{Access, Barrier, Transition, COMPUTE_READ_WRITE};
use crate::vk::resources::all_layers;
use ash::vk;

/// An empty tile list: 0 groups in x (the classification counts them), 1 in y and z.
const TILE_ARGS_EMPTY: [u8; 16] = {
    let mut b = [0u8; 16];
    b[4] = 1;
    b[8] = 1;
    b
};

/// The draw arguments before the classification counts the instances.
const TILE_DRAW_EMPTY: [u8; 16] = [6, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];

type Stages = vk::PipelineStageFlags;
type A = vk::AccessFlags;

/// Compute and transfer, the frame's first users of the library's images.
const FRAME_FIRST_USE: Access = Access::new(
    Stages::from_raw(Stages::COMPUTE_SHADER.as_raw() | Stages::TRANSFER.as_raw()),
    A::from_raw(A::SHADER_WRITE.as_raw() | A::SHADER_READ.as_raw() | A::TRANSFER_WRITE.as_raw()),
);

struct LayerTiles {
    buffer: vk::Buffer,
    tiles: u64,
    draw_offset: u64,
    /// The AO pass's target, cleared to 1.
    target: vk::Image,
}

pub struct Start {
    images: Vec<vk::Image>,
    layers: Vec<LayerTiles>,
    blur_lists: Vec<vk::Buffer>,
    blocks: u64,
}

impl Start {
    pub fn new(b: &Build) -> Start {
        let mut images = Vec::new();
        for l in &b.res.layers {
            images.extend(l.pre.map(|i| i.image));
            images.extend(l.scaled.map(|i| i.image));
            images.push(l.full.image);
        }
        images.extend(b.res.combined.map(|i| i.image));
        images.extend(b.res.scratch.map(|i| i.image));
        let layers = b
            .plan
            .layers
            .iter()
            .zip(&b.res.layers)
            .map(|(lp, lr)| LayerTiles {
                buffer: lr.tiles,
                tiles: lp.tile_count(),
                draw_offset: lp.tile_draw_offset(),
                target: lr.ao_target().image,
            })
            .collect();
        let (bx, by) = b.plan.blur_blocks;
        Start { images, layers, blur_lists: b.res.blur_lists.clone(), blocks: bx as u64 * by as u64 }
    }
}

impl Pass for Start {
    fn stage(&self) -> Stage {
        Stage::Preprocess
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        if !r.initialised {
            let prev = Access::new(Stages::TOP_OF_PIPE, A::empty());
            let barriers: Vec<Barrier> = self
                .images
                .iter()
                .map(|&image| {
                    let t = Transition { image, old: vk::ImageLayout::UNDEFINED, new: vk::ImageLayout::GENERAL, range: all_layers() };
                    Barrier::image(prev, FRAME_FIRST_USE, t)
                })
                .collect();
            crate::vk::barrier::record_all(r.gpu, r.cmd, &barriers);
        } else {
            // The previous frame's reads and writes (compute, and the output pass's fragment
            // read) finish before this frame writes the images.
            let prev = Access::new(Stages::COMPUTE_SHADER | Stages::FRAGMENT_SHADER, A::SHADER_READ | A::SHADER_WRITE);
            r.barrier(&Barrier::memory(prev, FRAME_FIRST_USE));
        }
        // The tile lists start empty: the previous frame's indirect and shader reads of them
        // finish first; the classification appends to them.
        let prev = Access::new(
            Stages::COMPUTE_SHADER | Stages::DRAW_INDIRECT | Stages::VERTEX_INPUT,
            A::INDIRECT_COMMAND_READ | A::SHADER_READ | A::SHADER_WRITE | A::VERTEX_ATTRIBUTE_READ,
        );
        r.barrier(&Barrier::memory(prev, Access::new(Stages::TRANSFER, A::TRANSFER_WRITE)));
        let d = &r.gpu.device;
        let one = vk::ClearColorValue { float32: [1.0; 4] };
        let range = [crate::vk::resources::subresource(vk::ImageAspectFlags::COLOR)];
        for l in &self.layers {
            // SAFETY: cmd is recording outside a render pass; the buffers and images are the
            // plan's, sized for these writes, and in GENERAL.
            unsafe {
                d.cmd_update_buffer(r.cmd, l.buffer, 0, &TILE_ARGS_EMPTY);
                d.cmd_fill_buffer(r.cmd, l.buffer, 16 + 4 * l.tiles, 4 * l.tiles, 0);
                d.cmd_update_buffer(r.cmd, l.buffer, l.draw_offset, &TILE_DRAW_EMPTY);
                d.cmd_clear_color_image(r.cmd, l.target, vk::ImageLayout::GENERAL, &one, &range);
            }
        }
        // Each blur's block flags start at 1 ("all one"); blur_flags clears them.
        for &b in &self.blur_lists {
            // SAFETY: as above; the block buffer holds 16 + 8 bytes per block.
            unsafe {
                d.cmd_update_buffer(r.cmd, b, 0, &TILE_ARGS_EMPTY);
                d.cmd_fill_buffer(r.cmd, b, 16 + 4 * self.blocks, 4 * self.blocks, 1);
            }
        }
        Ok(())
    }
}

/// The cleared lists and the pre-processed slices, before the classification reads them.
pub struct Ready;

impl Pass for Ready {
    fn stage(&self) -> Stage {
        Stage::Preprocess
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let prev = Access::new(Stages::TRANSFER | Stages::COMPUTE_SHADER, A::TRANSFER_WRITE | A::SHADER_WRITE);
        r.barrier(&Barrier::memory(prev, COMPUTE_READ_WRITE));
        Ok(())
    }
}
