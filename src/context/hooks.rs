//! Test hooks (the `testkit` feature only): which images and pipelines a Resize kept, and
//! what the read-back of the intermediate images copies.

use super::{Context, StageKind};
use ash::vk;

impl Context {
    /// The images of active layer `index` (pre-processed, scaled, full), for tests that check
    /// which resources a Resize or AO_ChangeLowResolution kept.
    pub fn layer_images(&self, index: usize) -> Option<[vk::Image; 3]> {
        let b = self.built.as_ref()?;
        let l = b.plan.layers.iter().zip(&b.layers).find(|(lp, _)| lp.index == index)?.1;
        let h = |i: &Option<crate::vk::resources::Image>| i.as_ref().map(|i| i.image).unwrap_or(vk::Image::null());
        Some([h(&l.pre), h(&l.scaled), l.full.image])
    }

    /// The AO-pass pipeline of active layer `index` (tests check which survive a change).
    pub fn ao_pipeline(&self, index: usize) -> Option<vk::Pipeline> {
        let b = self.built.as_ref()?;
        let l = b.plan.layers.iter().find(|l| l.index == index)?;
        self.kernels.as_ref()?.pipeline(&l.ao)
    }

    /// Every pipeline the context holds (compute kernels and output pass).
    pub fn pipeline_count(&mut self) -> usize {
        self.held_pipelines()
    }

    /// Destroys every compute pipeline while the plan stays (the device is idle): the next
    /// frame must fail with a code instead of recording a frame of 1.
    pub fn drop_compute_pipelines(&mut self) {
        let _ = self.gpu.wait_idle();
        if let Some(k) = self.kernels.as_mut() {
            k.retain(&self.gpu, &[]);
        }
    }

    /// Every internal image with what it holds, in plan order (for `read_stages`).
    pub(crate) fn stage_images(&self) -> Vec<(StageKind, usize, vk::Image, vk::Format, vk::Extent2D, u32)> {
        let mut v = Vec::new();
        let Some(b) = &self.built else { return v };
        for (lp, l) in b.plan.layers.iter().zip(&b.layers) {
            if let Some(p) = &l.pre {
                v.push((StageKind::Preprocessed, lp.index, p.image, p.format, p.extent, p.layers));
            }
            if let Some(p) = &l.scaled {
                v.push((StageKind::Scaled, lp.index, p.image, p.format, p.extent, 1));
            }
            v.push((StageKind::Full, lp.index, l.full.image, l.full.format, l.full.extent, 1));
        }
        if let Some(c) = &b.combined {
            v.push((StageKind::Combined, 0, c.image, c.format, c.extent, 1));
        }
        if let Some(c) = &b.scratch {
            v.push((StageKind::BlurScratch, 0, c.image, c.format, c.extent, 1));
        }
        v
    }

    /// Every active layer's tile buffer with its tile count, then every blur's block buffer
    /// (index 100 + its position) with its block count (for `read_stages`).
    pub(crate) fn stage_tiles(&self) -> Vec<(usize, vk::Buffer, u32)> {
        let Some(b) = &self.built else { return Vec::new() };
        let mut v: Vec<(usize, vk::Buffer, u32)> =
            b.plan.layers.iter().zip(&b.layers).map(|(lp, lr)| (lp.index, lr.tiles.buffer, lp.tile_count() as u32)).collect();
        let (bx, by) = b.plan.blur_blocks;
        v.extend(b.blur_lists.iter().enumerate().map(|(i, l)| (100 + i, l.buffer, bx * by)));
        v
    }
}
