//! The passes of a frame, one module each: the frame's start and its clears (`frame`), the
//! pre-process, the tile classification, the AO pass (`hdao`), the upsample, the blur, the
//! combine and the graphics output pass. Each declares its kernels (built once at
//! Initialize), builds its descriptor sets from the plan at Resize, and records itself. The
//! context keeps the list a Resize built and records it in order: a pass that is not in the
//! plan is not in the list.

pub mod blur;
pub mod classify;
pub mod combine;
pub mod frame;
pub mod gtao;
pub mod gtao_denoise;
pub mod gtao_prefilter;
pub mod gtao_upsample;
pub mod hdao;
pub mod kernel;
pub mod output;
pub mod preprocess;
pub mod upsample;

use crate::error::AoResult;
use crate::hdao::CameraConstants;
use crate::plan::{PipelineKey, Plan};
use crate::settings::Settings;
use crate::vk::device::Gpu;
use ash::vk;
use kernel::{Groups, InputViews, KernelDesc, Kernels, Res};
use output::{OutputKey, OutputPass};

/// The engine's image that receives the AO.
#[derive(Clone, Copy, Debug)]
pub struct Target {
    pub view: vk::ImageView,
    /// NULL: the image is already in `before` (== `after`), an attachment layout.
    pub image: vk::Image,
    pub before: vk::ImageLayout,
    pub after: vk::ImageLayout,
    pub key: OutputKey,
}

/// What one AO_Render reads and writes, besides the Settings.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub cmd: vk::CommandBuffer,
    pub depth: vk::ImageView,
    pub depth_layout: vk::ImageLayout,
    pub normal: vk::ImageView,
    pub normal_layout: vk::ImageLayout,
    pub target: Target,
}

/// An image the passes use: its handle and view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageHandle {
    pub image: vk::Image,
    pub view: vk::ImageView,
}

/// One active layer's images and tile buffer (plan order).
#[derive(Clone, Copy, Debug)]
pub struct LayerHandles {
    /// Pre-processed slices (a scaled layer).
    pub pre: Option<ImageHandle>,
    /// The AO at the scaled size (scale < 1).
    pub scaled: Option<ImageHandle>,
    /// The AO at full size.
    pub full: ImageHandle,
    /// The classification's indirect arguments, tile list and flags, and the tiled draw's
    /// arguments.
    pub tiles: vk::Buffer,
    /// A GTAO layer's own images.
    pub gtao: Option<GtaoHandles>,
}

/// GTAO's buffers (storage buffers, one entry a pixel, row-major: llvmpipe reads them far
/// faster than images): the depth pre-filter's levels (floats, full size then halved,
/// `plan::gtao_level_offsets`), the denoiser's edges (4 x unorm8 a pixel) and its two AO
/// buffers (floats; the horizon pass writes the first, the denoiser alternates, and its last
/// pass writes the layer's full AO image, which the output reads).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GtaoHandles {
    pub z: vk::Buffer,
    pub edges: vk::Buffer,
    pub ao: [vk::Buffer; 2],
}

impl LayerHandles {
    /// The image the AO pass writes: the scaled one, or the full one at scale 1.
    pub fn ao_target(&self) -> ImageHandle {
        self.scaled.unwrap_or(self.full)
    }
}

/// The images and buffers of a plan, as the passes see them (the context owns them).
#[derive(Clone, Debug, Default)]
pub struct Handles {
    pub layers: Vec<LayerHandles>,
    pub combined: Option<ImageHandle>,
    /// The blurs' horizontal pass target.
    pub scratch: Option<ImageHandle>,
    /// One block buffer per blur of the plan, in `Plan::blurs` order.
    pub blur_lists: Vec<vk::Buffer>,
}

impl Handles {
    /// The image the output pass reads.
    pub fn final_view(&self) -> Option<vk::ImageView> {
        self.combined.map(|c| c.view).or(self.layers.first().map(|l| l.full.view))
    }
}

/// What a pass builds its sets with at Resize.
pub struct Build<'a> {
    pub gpu: &'a Gpu,
    pub kernels: &'a Kernels,
    /// The new state's pool (freed with it).
    pub pool: vk::DescriptorPool,
    pub sampler: vk::Sampler,
    pub plan: &'a Plan,
    pub res: &'a Handles,
}

impl Build<'_> {
    /// A set of `key`'s kernel with `res` bound in order.
    pub fn set(&self, key: &PipelineKey, res: &[Res]) -> AoResult<vk::DescriptorSet> {
        self.kernels.get(key.kernel).set_in(self.gpu, self.pool, self.sampler, res)
    }
}

/// A GTAO plan's one layer: its plan, its images and GTAO's buffers; None for an HDAO plan
/// (which builds none of GTAO's passes).
pub fn gtao_layer<'a>(b: &Build<'a>) -> Option<(&'a crate::plan::LayerPlan, &'a LayerHandles, &'a GtaoHandles)> {
    if !b.plan.gtao {
        return None;
    }
    let (lp, lr) = (b.plan.layers.first()?, b.res.layers.first()?);
    Some((lp, lr, lr.gtao.as_ref()?))
}

/// What a pass records a frame with.
pub struct Rec<'a> {
    pub gpu: &'a Gpu,
    pub cmd: vk::CommandBuffer,
    /// Set 0: the engine's depth and normal views, pushed with each dispatch.
    pub input: InputViews,
    /// Set 2 of the random-tap kernels.
    pub patterns: Option<vk::DescriptorSet>,
    pub s: &'a Settings,
    pub cam: CameraConstants,
    pub kernels: &'a Kernels,
    pub frame: &'a Frame,
    pub output: &'a OutputPass,
    /// The library's images have left UNDEFINED (a frame was recorded since they were made).
    pub initialised: bool,
}

impl Rec<'_> {
    pub fn dispatch(&self, key: &PipelineKey, set: vk::DescriptorSet, patterns: bool, push: &[u8], groups: [u32; 2]) -> AoResult<()> {
        self.dispatch_groups(key, set, patterns, push, Groups::Direct(groups))
    }

    pub fn dispatch_indirect(&self, key: &PipelineKey, set: vk::DescriptorSet, patterns: bool, push: &[u8], args: vk::Buffer) -> AoResult<()> {
        self.dispatch_groups(key, set, patterns, push, Groups::Indirect(args))
    }

    pub fn dispatch_groups(&self, key: &PipelineKey, set: vk::DescriptorSet, patterns: bool, push: &[u8], groups: Groups) -> AoResult<()> {
        let pat = if patterns { self.patterns } else { None };
        self.kernels.get(key.kernel).dispatch(self.gpu, self.cmd, &key.spec, self.input, set, pat, push, groups)
    }

    pub fn barrier(&self, b: &crate::vk::barrier::Barrier) {
        crate::vk::barrier::record(self.gpu, self.cmd, b);
    }
}

/// The timed intervals of a frame; a pass records inside one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    Preprocess = 0,
    Ao = 1,
    Upsample = 2,
    LayerBlur = 3,
    Combine = 4,
    CombinedBlur = 5,
    Output = 6,
}

/// One pass of the frame, as a Resize built it.
pub trait Pass {
    fn stage(&self) -> Stage;
    fn record(&self, r: &Rec) -> AoResult<()>;
}

/// Every kernel the passes declare.
pub fn kernel_descs() -> Vec<&'static KernelDesc> {
    [preprocess::KERNELS, classify::KERNELS, hdao::KERNELS, upsample::KERNELS, blur::KERNELS, combine::KERNELS, gtao::KERNELS, gtao_prefilter::KERNELS, gtao_denoise::KERNELS, gtao_upsample::KERNELS]
        .into_iter()
        .flatten()
        .collect()
}

/// The frame's passes for a plan, in recording order (only those the plan runs).
pub fn build(b: &Build) -> AoResult<Vec<Box<dyn Pass>>> {
    let mut v: Vec<Box<dyn Pass>> = vec![Box::new(frame::Start::new(b))];
    if let Some(p) = preprocess::Preprocess::build(b)? {
        v.push(Box::new(p));
    }
    v.push(Box::new(frame::Ready));
    // GTAO's pre-filter classifies the tiles too.
    match gtao_prefilter::Prefilter::build(b)? {
        Some(p) => v.push(Box::new(p)),
        None => v.push(Box::new(classify::Classify::build(b)?)),
    }
    match gtao::Gtao::build(b)? {
        Some(p) => v.push(Box::new(p)),
        None => v.push(Box::new(hdao::Hdao::build(b)?)),
    }
    if let Some(p) = gtao_denoise::Denoise::build(b)? {
        v.push(Box::new(p));
    }
    if let Some(p) = gtao_upsample::Upsample::build(b)? {
        v.push(Box::new(p));
    }
    if let Some(p) = upsample::Upsample::build(b)? {
        v.push(Box::new(p));
    }
    if let Some(p) = blur::Blurs::build(b, Stage::LayerBlur)? {
        v.push(Box::new(p));
    }
    if let Some(p) = combine::Combine::build(b)? {
        v.push(Box::new(p));
    }
    if let Some(p) = blur::Blurs::build(b, Stage::CombinedBlur)? {
        v.push(Box::new(p));
    }
    v.push(Box::new(output::Draw::new(b)));
    Ok(v)
}
