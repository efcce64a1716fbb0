//! Which compute kernel each step of a plan runs, with which specialization constants: the
//! only place a kernel is chosen. Pipelines are keyed by the pair ([`PipelineKey`]).

use super::{LayerPlan, Plan};
use crate::settings::{TapKind, UpsampleMode};

/// Specialization constants, as (id, value) pairs.
pub type SpecKey = Vec<(u32, u32)>;

/// The library's compute kernels (one SPIR-V module each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum KernelId {
    /// The fused AO pass (scale 1, no de-interleave), fixed or random taps.
    Fused,
    FusedRandom,
    /// The pre-process: depth only or with normals, fp16 (AMD's) or fp32 slices.
    Pre,
    PreNormals,
    PreFp32,
    PreNormalsFp32,
    /// The AO pass over pre-processed slices.
    Slices,
    SlicesRandom,
    /// The AO pass over the engine's images, de-interleaved at scale 1.
    SlicesDirect,
    SlicesDirectRandom,
    /// The tile classification of each AO kind.
    Classify,
    ClassifySlices,
    ClassifyDirect,
    Upsample,
    Combine,
    Blur,
    BlurFlags,
    BlurList,
    /// The GTAO horizon pass (m_Technique GTAO).
    Gtao,
    /// GTAO's depth pre-filter: view z from the engine's depth, then each coarser level.
    GtaoViewZ,
    /// GTAO's edge-aware denoiser.
    GtaoDenoise,
    /// GTAO's depth-aware upsample from the half-resolution grid.
    GtaoUpsample,
}

impl KernelId {
    pub const COUNT: usize = 22;
    pub const ALL: [KernelId; KernelId::COUNT] = [
        KernelId::Fused,
        KernelId::FusedRandom,
        KernelId::Pre,
        KernelId::PreNormals,
        KernelId::PreFp32,
        KernelId::PreNormalsFp32,
        KernelId::Slices,
        KernelId::SlicesRandom,
        KernelId::SlicesDirect,
        KernelId::SlicesDirectRandom,
        KernelId::Classify,
        KernelId::ClassifySlices,
        KernelId::ClassifyDirect,
        KernelId::Upsample,
        KernelId::Combine,
        KernelId::Blur,
        KernelId::BlurFlags,
        KernelId::BlurList,
        KernelId::Gtao,
        KernelId::GtaoViewZ,
        KernelId::GtaoDenoise,
        KernelId::GtaoUpsample,
    ];

    pub fn index(self) -> usize {
        self as usize
    }
}

/// One pipeline: a kernel and its specialization.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PipelineKey {
    pub kernel: KernelId,
    pub spec: SpecKey,
}

impl PipelineKey {
    pub fn new(kernel: KernelId, spec: SpecKey) -> PipelineKey {
        PipelineKey { kernel, spec }
    }
}

/// The layer's source texels need the decimation formula (else they are the pixels themselves).
fn scaled(l: &LayerPlan) -> bool {
    l.geom.scaled != l.geom.full
}

/// Reversed depth and the orthographic projection are specialization constants 10 and 11 of
/// every pass that reads depth (absent for the standard convention, so its pipelines keep
/// their keys).
fn with_depth_spec(mut k: SpecKey, (reversed, ortho): (bool, bool)) -> SpecKey {
    if reversed {
        k.push((10, 1));
    }
    if ortho {
        k.push((11, 1));
    }
    k
}

fn depth(l: &LayerPlan) -> (bool, bool) {
    (l.reversed, l.ortho)
}

/// AOFX 2.0's fp16 view z is specialization constant 13 of the passes that linearise depth
/// into positions themselves (the fused and direct AO passes and their classifications); the
/// pre-processed slices are fp16 in AMD's precision already. Absent in the other precisions, so
/// their pipelines keep their keys.
fn with_fp16_z(mut k: SpecKey, l: &LayerPlan) -> SpecKey {
    if l.fp16_z && !l.preprocess {
        k.push((13, 1));
    }
    k
}

/// The AO pass of a layer: fused, over the engine's images de-interleaved (direct), or over
/// pre-processed slices; each with fixed or random taps.
pub fn ao(l: &LayerPlan, normals: bool) -> PipelineKey {
    let random = l.config.taps.is_random();
    let kernel = match (l.fused, l.direct(), random) {
        (true, _, false) => KernelId::Fused,
        (true, _, true) => KernelId::FusedRandom,
        (false, true, false) => KernelId::SlicesDirect,
        (false, true, true) => KernelId::SlicesDirectRandom,
        (false, false, false) => KernelId::Slices,
        (false, false, true) => KernelId::SlicesRandom,
    };
    let tap_source = (l.config.taps == TapKind::RandomSrv) as u32;
    let mut k = vec![(0, l.config.valleys as u32), (1, normals as u32), (2, tap_source)];
    if !l.fused {
        k.push((3, l.config.factor));
        k.push((4, scaled(l) as u32));
    }
    if l.fp32 {
        k.push((12, 1));
    }
    PipelineKey::new(kernel, with_depth_spec(with_fp16_z(k, l), depth(l)))
}

/// The tile classification of a layer (the AO kernel's kind, built with -DCLASSIFY). It reads
/// what the AO pass's early-out reads: the normal option, and for slices the factor and
/// whether the source texel needs the division.
pub fn classify(l: &LayerPlan, normals: bool) -> PipelineKey {
    let kernel = if l.fused {
        KernelId::Classify
    } else if l.direct() {
        KernelId::ClassifyDirect
    } else {
        KernelId::ClassifySlices
    };
    let mut k = vec![(1, normals as u32)];
    if !l.fused {
        k.push((3, l.config.factor));
        k.push((4, scaled(l) as u32));
    }
    PipelineKey::new(kernel, with_depth_spec(with_fp16_z(k, l), depth(l)))
}

/// The pre-process of a scaled layer: depth only or with normals, fp16 or fp32 slices.
pub fn preprocess(l: &LayerPlan, normals: bool) -> PipelineKey {
    let kernel = match (normals, l.fp32) {
        (false, false) => KernelId::Pre,
        (true, false) => KernelId::PreNormals,
        (false, true) => KernelId::PreFp32,
        (true, true) => KernelId::PreNormalsFp32,
    };
    PipelineKey::new(kernel, with_depth_spec(vec![(0, l.config.factor), (1, scaled(l) as u32)], depth(l)))
}

pub fn upsample(mode: UpsampleMode, depth: (bool, bool)) -> PipelineKey {
    PipelineKey::new(KernelId::Upsample, with_depth_spec(vec![(0, (mode == UpsampleMode::Bilateral) as u32)], depth))
}

/// One direction of a blur of `radius`.
pub fn blur(radius: u32, horizontal: bool, depth: (bool, bool)) -> PipelineKey {
    PipelineKey::new(KernelId::Blur, with_depth_spec(vec![(0, radius), (1, horizontal as u32)], depth))
}

pub fn blur_flags() -> PipelineKey {
    PipelineKey::new(KernelId::BlurFlags, vec![])
}

pub fn blur_list() -> PipelineKey {
    PipelineKey::new(KernelId::BlurList, vec![])
}

/// The combine of the active layers (`mask`: bit i for layer i).
pub fn combine(mask: u32) -> PipelineKey {
    PipelineKey::new(KernelId::Combine, vec![(0, mask)])
}

/// The GTAO pass: the normal option, the depth conventions and the half-resolution grid are
/// its specializations.
pub fn gtao(l: &LayerPlan, normals: bool, half: bool) -> PipelineKey {
    let mut k = with_depth_spec(vec![(1, normals as u32)], depth(l));
    k.extend(half_grid(half));
    PipelineKey::new(KernelId::Gtao, k)
}

/// The horizon pass `classic` (a key from [`gtao`]) with the visibility bitmask
/// (specialization constant 2): the plan builds both, and each frame picks one by its
/// m_Thickness, a per-frame value (see BITMASK in spirv/gtao.comp).
pub fn gtao_bitmask(classic: &PipelineKey) -> PipelineKey {
    let mut spec = classic.spec.clone();
    spec.push((2, 1));
    PipelineKey::new(KernelId::Gtao, spec)
}

/// The half-resolution grid (m_GtaoResolution HALF) of the horizon pass and the denoiser:
/// specialization constant 14, and 16x16 threads a group (15 and 16: a group is one 32x32 tile
/// of the full image either way). Absent at full resolution, so those keys are unchanged.
fn half_grid(half: bool) -> SpecKey {
    if half {
        vec![(14, 1), (15, 16), (16, 16)]
    } else {
        Vec::new()
    }
}

/// GTAO's depth pre-filter (level 0 linearises: the depth conventions are its
/// specializations; it writes every level) and its denoiser.
pub fn gtao_viewz(l: &LayerPlan) -> PipelineKey {
    PipelineKey::new(KernelId::GtaoViewZ, with_depth_spec(vec![], depth(l)))
}


pub fn gtao_denoise(half: bool) -> PipelineKey {
    PipelineKey::new(KernelId::GtaoDenoise, half_grid(half))
}

pub fn gtao_upsample() -> PipelineKey {
    PipelineKey::new(KernelId::GtaoUpsample, vec![])
}

/// Where HDAO's AO passes read their taps' texel values (specialization constant 14,
/// TILE_READS in spirv/hdao_tile.glsl): the same bits either way, only the speed differs by
/// device (`context::calibrate` chooses at AO_Initialize; AMD_AO_KERNEL forces one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TapReads {
    /// From the group's shared tile (AMD's design).
    Tile,
    /// Each tap fetches and rebuilds its texels itself (no shared memory, no barrier).
    Direct,
}

impl TapReads {
    pub fn name(self) -> &'static str {
        match self {
            TapReads::Tile => "tile",
            TapReads::Direct => "direct",
        }
    }
}

/// Gives the plan's HDAO AO passes the context's tap reads: TILE_READS false is (14, 0) in
/// their keys; the tile keeps the keys without it (the pipelines of every earlier plan).
pub fn set_tap_reads(plan: &mut Plan, reads: TapReads) {
    if reads == TapReads::Direct && !plan.config.gtao {
        for l in &mut plan.layers {
            l.ao.spec.push((14, 0));
        }
    }
}
