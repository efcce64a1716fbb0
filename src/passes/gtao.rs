//! The GTAO pass (`spirv/gtao.comp`, m_Technique GTAO): per pixel (or, m_GtaoResolution HALF,
//! per pixel of the half-resolution grid) of the tiles the pre-filter listed, the horizon search
//! (or the visibility bitmask) within the world radius, intensity and power, into the layer's R8
//! AO image that the output pass reads, or into the buffer the denoiser or the upsample reads.
//! It takes the place of the HDAO pass in a GTAO plan and is absent from an HDAO one.

use super::kernel::{push_bytes, Binding, KernelDesc, Res};
use super::{Build, Pass, Rec, Stage};
use crate::error::AoResult;
use crate::hdao::{CameraConstants, LayerParams};
use crate::plan::{kernels, GtaoLevels, KernelId, PipelineKey};
use crate::settings::GtaoParams;
use crate::vk::barrier::{Barrier, COMPUTE_READ_WRITE, COMPUTE_WRITE};
use ash::vk;

crate::push_constants! {
    /// `Push` in gtao.comp (a test checks the offsets against the SPIR-V).
    pub struct GtaoPush {
        pub size: [u32; 2],
        pub rcp2_size: [f32; 2],
        pub tan_h: f32,
        pub tan_v: f32,
        pub radius: f32,
        pub thickness: f32,
        pub falloff: f32,
        pub intensity: f32,
        pub power: f32,
        pub view_distance_fade: f32,
        pub view_distance_discard: f32,
        pub fade_interval_length: f32,
        pub max_radius_px: f32,
        pub slices: u32,
        pub steps: u32,
        pub frame: u32,
        pub normal_decode: u32,
        /// 1: the denoiser runs (the pass writes the edges); 2: the AO goes to the buffer.
        pub flags: u32,
        pub level_offset: [u32; 4],
        pub level_width: [u32; 4],
        pub center_x: f32,
        pub center_y: f32,
    }
}

/// The largest screen radius a slice searches, in pixels: the image's larger side (a radius
/// that covers more than that is off screen on at least one side anyway).
pub fn max_radius_px(width: u32, height: u32) -> f32 {
    width.max(height) as f32
}

impl GtaoPush {
    /// `half`: m_GtaoResolution HALF (the grid is pre-filter level 1); `levels`: where the
    /// pre-filter's levels are (computed at Resize).
    pub fn new(width: u32, height: u32, cam: &CameraConstants, g: &GtaoParams, fade: &LayerParams, normal_decode: u32, half: bool, levels: &GtaoLevels) -> Self {
        GtaoPush {
            size: [width, height],
            rcp2_size: [(2.0f64 / width as f64) as f32, (2.0f64 / height as f64) as f32],
            tan_h: cam.tan_half_fov_h,
            tan_v: cam.tan_half_fov_v,
            radius: g.radius,
            thickness: g.thickness,
            falloff: g.falloff,
            intensity: g.intensity,
            power: g.power,
            view_distance_fade: fade.view_distance_fade,
            view_distance_discard: fade.view_distance_discard,
            fade_interval_length: fade.fade_interval_length(),
            max_radius_px: max_radius_px(width, height),
            slices: g.slices,
            steps: g.steps,
            frame: g.frame,
            normal_decode,
            flags: (g.denoise > 0) as u32 | ((g.denoise > 0 || half) as u32) << 1,
            level_offset: levels.offset,
            level_width: levels.width,
            center_x: cam.center[0],
            center_y: cam.center[1],
        }
    }
}

const PUSH: u32 = std::mem::size_of::<GtaoPush>() as u32;

pub static KERNELS: &[KernelDesc] = &[KernelDesc {
    id: KernelId::Gtao,
    name: "gtao",
    spv: crate::shaders::GTAO_COMP,
    bindings: &[
        Binding::Storage,
        Binding::Buffer,
        Binding::Buffer,
        Binding::Buffer,
        Binding::Buffer,
    ],
    random: false,
    push: PUSH,
}];

/// The GTAO pass of a GTAO plan (its one layer), over the listed tiles: into the layer's full
/// AO image, or with the denoiser on into its first buffer (with the edges).
pub struct Gtao {
    /// The classic horizons (m_Thickness 0) and the visibility bitmask: both built, one a frame.
    key: PipelineKey,
    bitmask: PipelineKey,
    tiles: vk::Buffer,
    set: vk::DescriptorSet,
    levels: GtaoLevels,
}

impl Gtao {
    /// None for an HDAO plan.
    pub fn build(b: &Build) -> AoResult<Option<Gtao>> {
        let Some((lp, lr, g)) = super::gtao_layer(b) else { return Ok(None) };
        let res = [Res::View(lr.full.view), Res::Buffer(lr.tiles), Res::Buffer(g.ao[0]), Res::Buffer(g.z), Res::Buffer(g.edges)];
        let (w, h) = lp.geom.full;
        Ok(Some(Gtao { key: lp.ao.clone(), bitmask: kernels::gtao_bitmask(&lp.ao), tiles: lr.tiles, set: b.set(&lp.ao, &res)?, levels: GtaoLevels::new(w, h) }))
    }
}

impl Pass for Gtao {
    fn stage(&self) -> Stage {
        Stage::Ao
    }

    fn record(&self, r: &Rec) -> AoResult<()> {
        let (w, h) = (r.s.config.width, r.s.config.height);
        let push = GtaoPush::new(w, h, &r.cam, &r.s.gtao, &r.s.layers[0], r.s.normal_decode_word(), r.s.config.gtao_half, &self.levels);
        let key = if r.s.gtao.thickness > 0.0 { &self.bitmask } else { &self.key };
        r.dispatch_indirect(key, self.set, false, push_bytes(&push), self.tiles)?;
        r.barrier(&Barrier::memory(COMPUTE_WRITE, COMPUTE_READ_WRITE));
        Ok(())
    }
}

crate::passes::kernel::push_block_test!(
    crate::shaders::GTAO_COMP,
    GtaoPush,
    120,
    [
        size,
        rcp2_size,
        tan_h,
        tan_v,
        radius,
        thickness,
        falloff,
        intensity,
        power,
        view_distance_fade,
        view_distance_discard,
        fade_interval_length,
        max_radius_px,
        slices,
        steps,
        frame,
        normal_decode,
        flags,
        level_offset,
        level_width,
        center_x,
        center_y,
    ]
);
