//! The library's context: owns the Vulkan side. Initialize creates what does not depend on the
//! size (kernels: layouts and modules, no pipelines); Resize turns the Settings' Config into a
//! Plan and builds what it needs (pipelines, images, descriptor sets), keeping what is
//! unchanged; Render records the Plan.

use crate::error::{AoError, AoResult, VkResultExt};
use crate::ffi::desc::{AO_RETURN_CODE, AO_TIMINGS};
use crate::hdao::CameraConstants;
use crate::passes::hdao::{HdaoPush, SlicePush};
use crate::passes::kernel::{push_bytes, Binding, Kernel, Res, SpecKey};
use crate::passes::layers::{BlockPush, BlurPush, CombinePush, PrePush, UpsamplePush};
use crate::passes::output::{BlendKey, OutputKey, OutputPass, TileDraw, OUTPUT_FORMATS};
use crate::plan::{LayerGeom, LayerPlan, Plan};
use crate::settings::{Config, Settings, TapKind, UpsampleMode};
use crate::vk::device::Gpu;
use crate::vk::pipeline;
use crate::vk::resources::{all_layers, color_barrier, Buffer, HostBuffer, Image};
use ash::vk;

/// Timestamp slots (frames) kept for AO_GetTimings.
const TIMESTAMP_FRAMES: u32 = 8;
/// start, after pre-process, AO, upsample, layer blurs, combine, combined blur, output.
const QUERIES_PER_FRAME: u32 = 8;
/// Descriptor sets of the engine's inputs cached until the next Resize.
pub const MAX_INPUT_SETS: u32 = 64;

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

/// Which depth and normal views (in which layouts) an input set was written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputKey {
    pub depth: vk::ImageView,
    pub depth_layout: vk::ImageLayout,
    pub normal: vk::ImageView,
    pub normal_layout: vk::ImageLayout,
}

/// Which intermediate an image holds (see `Context::read_stages`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageKind {
    /// A layer's pre-processed slices: [z, x, y, z'] per texel (depth only: [z, 0, 0, 0]),
    /// slice-major (slice · slice_w · slice_h + y · slice_w + x).
    Preprocessed,
    /// A layer's AO at its scaled size.
    Scaled,
    /// A layer's AO at full size (after its own blur, if any).
    Full,
    /// The combined AO (after the combined blur, if any).
    Combined,
    /// The last blur's horizontal pass.
    BlurScratch,
}

/// What identifies a layer's images: equal keys keep the images across a Resize.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct LayerKey {
    geom: LayerGeom,
    fused: bool,
    preprocess: bool,
    normals: bool,
    /// fp32 slices (m_WorkingPrecision FP32).
    fp32: bool,
}

/// One active layer's images and descriptor sets.
struct LayerRes {
    index: usize,
    key: LayerKey,
    /// Pre-processed slices (2D array, F² layers; R16F or RGBA16F), for a scaled layer.
    pre: Option<Image>,
    /// The AO at the scaled size (scale < 1).
    scaled: Option<Image>,
    /// The AO at full size (the AO pass writes here at scale 1; the upsample otherwise).
    full: Image,
    /// The tile classification's output: the AO pass's indirect arguments and tile list.
    tiles: Buffer,
    sets: LayerSets,
}

#[derive(Default, Clone, Copy)]
struct LayerSets {
    pre: vk::DescriptorSet,
    classify: vk::DescriptorSet,
    ao: vk::DescriptorSet,
    upsample: vk::DescriptorSet,
    blur: BlurSets,
}

/// One blur's sets: the block flags, the block list, the two directions.
#[derive(Default, Clone, Copy)]
struct BlurSets {
    flags: vk::DescriptorSet,
    list: vk::DescriptorSet,
    h: vk::DescriptorSet,
    v: vk::DescriptorSet,
    /// Index into `Built::blur_lists`.
    buffer: usize,
}

/// The random patterns (set 2): a storage buffer of ivec2 and an R8G8_SINT texel buffer.
struct Patterns {
    ivec2: HostBuffer,
    bytes: HostBuffer,
    view: vk::BufferView,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
}

impl Patterns {
    fn new(gpu: &Gpu, layout: vk::DescriptorSetLayout) -> AoResult<Patterns> {
        let ivec2 = crate::patterns::random_patterns_ivec2();
        let bytes = crate::patterns::random_patterns_i8();
        let mut a = HostBuffer::new(gpu, (ivec2.len() * 8) as u64, vk::BufferUsageFlags::STORAGE_BUFFER)?;
        let mut b = match HostBuffer::new(gpu, (bytes.len() * 2) as u64, vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER) {
            Ok(b) => b,
            Err(e) => {
                a.destroy(gpu);
                return Err(e);
            }
        };
        // SAFETY: both buffers are mapped, coherent and exactly that large.
        unsafe {
            std::ptr::copy_nonoverlapping(ivec2.as_ptr() as *const u8, a.mapped, ivec2.len() * 8);
            std::ptr::copy_nonoverlapping(bytes.as_ptr() as *const u8, b.mapped, bytes.len() * 2);
        }
        let made = (|| -> AoResult<(vk::BufferView, vk::DescriptorPool, vk::DescriptorSet)> {
            let vi = vk::BufferViewCreateInfo::default().buffer(b.buffer).format(vk::Format::R8G8_SINT).range(vk::WHOLE_SIZE);
            // SAFETY: valid create infos; destroyed in `destroy` or below.
            unsafe {
                let view = crate::vk::fault::guard("vkCreateBufferView", || gpu.device.create_buffer_view(&vi, None))?;
                let sizes = [
                    vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 1 },
                    vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_TEXEL_BUFFER, descriptor_count: 1 },
                ];
                let pi = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
                let pool = match crate::vk::fault::guard("vkCreateDescriptorPool", || gpu.device.create_descriptor_pool(&pi, None)) {
                    Ok(p) => p,
                    Err(e) => {
                        gpu.device.destroy_buffer_view(view, None);
                        return Err(e);
                    }
                };
                let layouts = [layout];
                let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&layouts);
                let set = match crate::vk::fault::guard("vkAllocateDescriptorSets", || gpu.device.allocate_descriptor_sets(&alloc)) {
                    Ok(s) => s[0],
                    Err(e) => {
                        gpu.device.destroy_descriptor_pool(pool, None);
                        gpu.device.destroy_buffer_view(view, None);
                        return Err(e);
                    }
                };
                let binfo = [vk::DescriptorBufferInfo { buffer: a.buffer, offset: 0, range: vk::WHOLE_SIZE }];
                let views = [view];
                let writes = [
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(0)
                        .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                        .buffer_info(&binfo),
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(1)
                        .descriptor_type(vk::DescriptorType::UNIFORM_TEXEL_BUFFER)
                        .texel_buffer_view(&views),
                ];
                gpu.device.update_descriptor_sets(&writes, &[]);
                Ok((view, pool, set))
            }
        })();
        match made {
            Ok((view, pool, set)) => Ok(Patterns { ivec2: a, bytes: b, view, pool, set }),
            Err(e) => {
                b.destroy(gpu);
                a.destroy(gpu);
                Err(e)
            }
        }
    }

    fn destroy(&mut self, gpu: &Gpu) {
        // SAFETY: device idle.
        unsafe {
            gpu.device.destroy_descriptor_pool(self.pool, None);
            gpu.device.destroy_buffer_view(self.view, None);
        }
        self.bytes.destroy(gpu);
        self.ivec2.destroy(gpu);
    }
}

/// What Resize built for a Plan.
struct Built {
    plan: Plan,
    layers: Vec<LayerRes>,
    combined: Option<Image>,
    scratch: Option<Image>,
    combine_set: vk::DescriptorSet,
    combined_blur_sets: BlurSets,
    /// One block buffer per blur of the plan (the layers' own, in plan order, then the
    /// combined one): indirect arguments, block list, block flags.
    blur_lists: Vec<Buffer>,
    /// False until the first recorded frame has moved the images out of UNDEFINED.
    initialised: bool,
    /// The engine's output pipeline built at Resize (None for a host-only desc).
    engine_output: Option<OutputKey>,
}

impl LayerRes {
    fn destroy(mut self, gpu: &Gpu) {
        self.pre.iter_mut().for_each(|i| i.destroy(gpu));
        self.scaled.iter_mut().for_each(|i| i.destroy(gpu));
        self.full.destroy(gpu);
        self.tiles.destroy(gpu);
    }
}

impl Built {
    /// Destroys its images (the device is idle).
    fn destroy(self, gpu: &Gpu) {
        for l in self.layers {
            l.destroy(gpu);
        }
        for mut i in self.combined.into_iter().chain(self.scratch) {
            i.destroy(gpu);
        }
        for mut b in self.blur_lists {
            b.destroy(gpu);
        }
    }

    /// The image the output pass reads.
    fn final_view(&self) -> Option<vk::ImageView> {
        if let Some(c) = &self.combined {
            return Some(c.view);
        }
        self.layers.first().map(|l| l.full.view)
    }

    fn images(&self) -> Vec<vk::Image> {
        let mut v = Vec::new();
        for l in &self.layers {
            v.extend(l.pre.as_ref().map(|i| i.image));
            v.extend(l.scaled.as_ref().map(|i| i.image));
            v.push(l.full.image);
        }
        v.extend(self.combined.as_ref().map(|i| i.image));
        v.extend(self.scratch.as_ref().map(|i| i.image));
        v
    }
}

/// Images a Resize made before it swaps them in.
struct FreshImages {
    layers: Vec<Option<(Option<Image>, Option<Image>, Image, Buffer)>>,
    combined: Option<Image>,
    scratch: Option<Image>,
    blur_lists: Vec<Buffer>,
}

impl FreshImages {
    fn destroy(self, gpu: &Gpu) {
        for (pre, scaled, full, mut tiles) in self.layers.into_iter().flatten() {
            for mut i in pre.into_iter().chain(scaled).chain(Some(full)) {
                i.destroy(gpu);
            }
            tiles.destroy(gpu);
        }
        for mut i in self.combined.into_iter().chain(self.scratch) {
            i.destroy(gpu);
        }
        for mut b in self.blur_lists {
            b.destroy(gpu);
        }
    }
}

/// What one Resize did, for logs and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResizeReport {
    pub images_created: usize,
    pub images_kept: usize,
    pub pipelines_created: usize,
}

struct Kernels {
    fused: Kernel,
    fused_random: Kernel,
    pre: Kernel,
    pre_normals: Kernel,
    slices: Kernel,
    slices_random: Kernel,
    upsample: Kernel,
    combine: Kernel,
    blur: Kernel,
    slices_direct: Kernel,
    slices_direct_random: Kernel,
    classify: Kernel,
    classify_slices: Kernel,
    classify_direct: Kernel,
    blur_flags: Kernel,
    blur_list: Kernel,
    pre_fp32: Kernel,
    pre_normals_fp32: Kernel,
}

/// The debug-utils label of each of the 7 stages between the timestamp points.
pub const STAGE_LABELS: [&std::ffi::CStr; 7] = [
    c"amd_ao pre-process",
    c"amd_ao AO",
    c"amd_ao upsample",
    c"amd_ao blur (per layer)",
    c"amd_ao combine",
    c"amd_ao blur (combined)",
    c"amd_ao output",
];

/// The compute kernels; `prepare_pipelines` indexes its keep-lists in `all_mut` order.
const KERNEL_COUNT: usize = 18;

impl Kernels {
    fn all_mut(&mut self) -> [&mut Kernel; KERNEL_COUNT] {
        [
            &mut self.fused,
            &mut self.fused_random,
            &mut self.pre,
            &mut self.pre_normals,
            &mut self.slices,
            &mut self.slices_random,
            &mut self.upsample,
            &mut self.combine,
            &mut self.blur,
            &mut self.slices_direct,
            &mut self.slices_direct_random,
            &mut self.classify,
            &mut self.classify_slices,
            &mut self.classify_direct,
            &mut self.blur_flags,
            &mut self.blur_list,
            &mut self.pre_fp32,
            &mut self.pre_normals_fp32,
        ]
    }
}

pub struct Context {
    pub(crate) gpu: Gpu,
    sampler: vk::Sampler,
    input_layout: vk::DescriptorSetLayout,
    input_pool: vk::DescriptorPool,
    input_sets: Vec<(InputKey, vk::DescriptorSet)>,
    pattern_layout: vk::DescriptorSetLayout,
    patterns: Option<Patterns>,
    kernels: Option<Kernels>,
    output: OutputPass,
    queries: vk::QueryPool,
    frames_recorded: u64,
    /// Per timestamp slot: which of the 7 intervals (pre, AO, upsample, layer blur, combine,
    /// combined blur, output) that frame ran; the others read 0 in AO_GetTimings.
    slot_stages: [[bool; 7]; TIMESTAMP_FRAMES as usize],
    sized: Option<Built>,
    pub(crate) host: Option<crate::host::HostPath>,
    /// Set by the host path's profiling run: split the frame at each timestamp (see record).
    pub(crate) profile_fence: Option<vk::Fence>,
    pub(crate) profile_marks: Vec<(u32, std::time::Instant)>,
    /// Verbose logging: the last Settings given (AO_Initialize: the desc's flag).
    verbose: bool,
    /// The debug-utils labels the last recorded frame opened, in order (tests read them).
    pub last_labels: Vec<&'static str>,
    /// m_EnableCapture: the capture pass and the captures in flight (made at the first one).
    pub capture: Option<crate::capture::Capture>,
    /// The desc text of the frame about to be recorded with m_EnableCapture (set by the
    /// entry point, taken by record_frame).
    pub capture_request: Option<String>,
}

const DEPTH_LAYOUTS: [vk::ImageLayout; 5] = [
    vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL,
    vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL,
    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    vk::ImageLayout::READ_ONLY_OPTIMAL,
    vk::ImageLayout::GENERAL,
];
const NORMAL_LAYOUTS: [vk::ImageLayout; 3] =
    [vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, vk::ImageLayout::READ_ONLY_OPTIMAL, vk::ImageLayout::GENERAL];
const ATTACHMENT_LAYOUTS: [vk::ImageLayout; 3] =
    [vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL, vk::ImageLayout::ATTACHMENT_OPTIMAL, vk::ImageLayout::GENERAL];

fn valid_after_layout(l: vk::ImageLayout) -> bool {
    [
        vk::ImageLayout::GENERAL,
        vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        vk::ImageLayout::ATTACHMENT_OPTIMAL,
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        vk::ImageLayout::READ_ONLY_OPTIMAL,
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        vk::ImageLayout::PRESENT_SRC_KHR,
    ]
    .contains(&l)
}

fn tap_source(t: TapKind) -> u32 {
    (t == TapKind::RandomSrv) as u32
}

/// The AO-pass kernel of a layer: fused, over the engine's images de-interleaved (direct), or
/// over pre-processed slices; each with fixed or random taps.
fn ao_kernel<'a>(k: &'a Kernels, l: &LayerPlan) -> &'a Kernel {
    let random = l.config.taps.is_random();
    match (l.fused, l.direct(), random) {
        (true, _, false) => &k.fused,
        (true, _, true) => &k.fused_random,
        (false, true, false) => &k.slices_direct,
        (false, true, true) => &k.slices_direct_random,
        (false, false, false) => &k.slices,
        (false, false, true) => &k.slices_random,
    }
}

/// The pre-process kernel: depth only or with normals, fp16 (AMD's) or fp32 slices.
fn pre_kernel(k: &Kernels, normals: bool, fp32: bool) -> &Kernel {
    match (normals, fp32) {
        (false, false) => &k.pre,
        (true, false) => &k.pre_normals,
        (false, true) => &k.pre_fp32,
        (true, true) => &k.pre_normals_fp32,
    }
}

/// The pre-processed slices' format.
fn slice_format(normals: bool, fp32: bool) -> vk::Format {
    match (normals, fp32) {
        (false, false) => vk::Format::R16_SFLOAT,
        (true, false) => vk::Format::R16G16B16A16_SFLOAT,
        (false, true) => vk::Format::R32_SFLOAT,
        (true, true) => vk::Format::R32G32B32A32_SFLOAT,
    }
}

/// The tile-classification kernel of a layer (the AO kernel's kind, built with -DCLASSIFY).
fn classify_kernel<'a>(k: &'a Kernels, l: &LayerPlan) -> &'a Kernel {
    if l.fused {
        &k.classify
    } else if l.direct() {
        &k.classify_direct
    } else {
        &k.classify_slices
    }
}

/// The classification reads what the AO pass's early-out reads: the normal option, and for
/// slices the factor and whether the source texel needs the division.
fn classify_spec(l: &LayerPlan, normals: bool) -> SpecKey {
    let mut k = vec![(1, normals as u32)];
    if !l.fused {
        k.push((3, l.config.factor));
        k.push((4, scaled(l) as u32));
    }
    with_depth_spec(k, (l.reversed, l.ortho))
}

fn ao_spec(l: &LayerPlan, normals: bool) -> SpecKey {
    let mut k = vec![(0, l.config.valleys as u32), (1, normals as u32), (2, tap_source(l.config.taps))];
    if !l.fused {
        k.push((3, l.config.factor));
        k.push((4, scaled(l) as u32));
    }
    if l.fp32 {
        k.push((12, 1));
    }
    with_depth_spec(k, (l.reversed, l.ortho))
}

/// AO_TIMINGS from the 8 timestamp points of a frame (`ms(a, b)`: milliseconds from point a to
/// point b) and which of its 7 intervals ran (the others read 0).
pub(crate) fn timings_from(ran: [bool; 7], ms: impl Fn(usize, usize) -> f32) -> AO_TIMINGS {
    let stage = |i: usize| if ran[i] { ms(i, i + 1) } else { 0.0 };
    AO_TIMINGS {
        m_PreprocessMs: stage(0),
        m_AoPassMs: stage(1),
        m_UpsampleMs: stage(2),
        m_BlurMs: stage(3) + stage(5),
        m_CombineMs: stage(4),
        m_OutputPassMs: stage(6),
        m_TotalMs: ms(0, 7),
    }
}

/// The layer's source texels need the decimation formula (else they are the pixels themselves).
fn scaled(l: &LayerPlan) -> bool {
    l.geom.scaled != l.geom.full
}

/// Reversed depth is specialization constant 10 of every pass that reads depth (absent for
/// the standard convention, so its pipelines keep their keys).
fn with_depth_spec(mut k: SpecKey, (reversed, ortho): (bool, bool)) -> SpecKey {
    if reversed {
        k.push((10, 1));
    }
    if ortho {
        k.push((11, 1));
    }
    k
}

fn pre_spec(l: &LayerPlan) -> SpecKey {
    with_depth_spec(vec![(0, l.config.factor), (1, scaled(l) as u32)], (l.reversed, l.ortho))
}

fn blur_spec(radius: u32, horizontal: bool, depth: (bool, bool)) -> SpecKey {
    with_depth_spec(vec![(0, radius), (1, horizontal as u32)], depth)
}

fn upsample_spec(plan: &Plan) -> SpecKey {
    with_depth_spec(vec![(0, (plan.upsample_mode == UpsampleMode::Bilateral) as u32)], (plan.config.reversed, plan.config.ortho))
}

fn active_mask(plan: &Plan) -> u32 {
    plan.layers.iter().map(|l| 1u32 << l.index).sum()
}

/// 32x32 tiles of a layer's AO pass: (x, y, slices) for the fused kernel (1 slice) or the
/// slices of a de-interleaved one.
fn tile_grid(l: &LayerPlan) -> (u32, u32, u32) {
    let g = &l.geom;
    if l.fused {
        (g.full.0.div_ceil(32), g.full.1.div_ceil(32), 1)
    } else {
        (g.slice.0.div_ceil(32), g.slice.1.div_ceil(32), g.factor * g.factor)
    }
}

/// The sets of one blur of `image` through `scratch` with block buffer `list`.
fn blur_sets(
    k: &Kernels,
    gpu: &Gpu,
    sampler: vk::Sampler,
    image: vk::ImageView,
    scratch: vk::ImageView,
    list: vk::Buffer,
    buffer: usize,
) -> AoResult<BlurSets> {
    let b = Res::Buffer(list);
    Ok(BlurSets {
        flags: k.blur_flags.own_set_with(gpu, sampler, &[Res::View(image), b])?,
        list: k.blur_list.own_set_with(gpu, sampler, &[Res::View(scratch), b])?,
        h: k.blur.own_set_with(gpu, sampler, &[Res::View(image), Res::View(scratch), b])?,
        v: k.blur.own_set_with(gpu, sampler, &[Res::View(scratch), Res::View(image), b])?,
        buffer,
    })
}

/// 16x16 blocks of a full-size blur.
fn blur_blocks(w: u32, h: u32) -> (u32, u32) {
    (w.div_ceil(16), h.div_ceil(16))
}

/// An empty tile list: 0 groups in x (the classification counts them), 1 in y and z.
const TILE_ARGS_EMPTY: [u8; 16] = {
    let mut b = [0u8; 16];
    b[4] = 1;
    b[8] = 1;
    b
};

/// The tiles of a layer's classification (its group count).
fn tile_count(l: &LayerPlan) -> u64 {
    let (x, y, s) = tile_grid(l);
    x as u64 * y as u64 * s as u64
}

/// The indirect arguments (4 u32), one list entry per tile, one flag per tile (zeroed every
/// frame: the classification appends a tile when it sets the tile's flag first), then the
/// tiled output pass's vkCmdDrawIndirect arguments (6 vertices, one instance a listed tile).
fn tile_buffer_size(l: &LayerPlan) -> u64 {
    tile_draw_offset(l) + 16
}

fn tile_draw_offset(l: &LayerPlan) -> u64 {
    16 + 8 * tile_count(l)
}

/// The draw arguments before the classification counts the instances.
const TILE_DRAW_EMPTY: [u8; 16] = [6, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];

/// The output pass can draw only the listed tiles (over a clear to 1) when it reads the AO of
/// one fused layer as that layer's AO pass wrote it: no combine, no blur, no upsample.
fn tiled_output(plan: &Plan) -> bool {
    matches!(plan.layers.as_slice(), [l] if l.fused && !l.upsample && l.own_blur.is_none())
        && !plan.combine
        && plan.combined_blur.is_none()
}

fn r8_image(gpu: &Gpu, w: u32, h: u32) -> AoResult<Image> {
    Image::new(
        gpu,
        vk::Format::R8_UNORM,
        vk::Extent2D { width: w, height: h },
        // TRANSFER_SRC: `read_stages` copies them out for the per-pass tests; TRANSFER_DST: the AO
        // pass's target is cleared to 1 every frame (the tiles the classification leaves out).
        vk::ImageUsageFlags::STORAGE
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC
            | vk::ImageUsageFlags::TRANSFER_DST,
        vk::ImageAspectFlags::COLOR,
    )
}

impl Context {
    pub fn new(gpu: Gpu, verbose: bool) -> AoResult<Context> {
        gpu.check_support()?;
        let mut ctx = Context {
            gpu,
            sampler: vk::Sampler::null(),
            input_layout: vk::DescriptorSetLayout::null(),
            input_pool: vk::DescriptorPool::null(),
            input_sets: Vec::new(),
            pattern_layout: vk::DescriptorSetLayout::null(),
            patterns: None,
            kernels: None,
            output: OutputPass::empty(),
            queries: vk::QueryPool::null(),
            frames_recorded: 0,
            slot_stages: [[false; 7]; TIMESTAMP_FRAMES as usize],
            sized: None,
            host: None,
            profile_fence: None,
            profile_marks: Vec::new(),
            verbose,
            last_labels: Vec::new(),
            capture: None,
            capture_request: None,
        };
        // On failure Drop destroys whatever was made (null handles are ignored).
        ctx.create()?;
        ctx.log(&format!(
            "initialised on {} ({} device, timestamps {})",
            ctx.gpu.device_name(),
            if ctx.gpu.is_owned() { "embedded" } else { "engine" },
            if ctx.queries != vk::QueryPool::null() { "on" } else { "off" }
        ));
        Ok(ctx)
    }

    fn create(&mut self) -> AoResult<()> {
        let gpu = &self.gpu;
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        // SAFETY: valid create infos; Drop destroys them.
        self.sampler = crate::vk::fault::guard("vkCreateSampler", || unsafe { gpu.device.create_sampler(&sampler_info, None) })?;
        let cs = vk::ShaderStageFlags::COMPUTE;
        let input = [0, 1].map(|b| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(cs)
        });
        self.input_layout = pipeline::set_layout(gpu, &input)?;
        let sizes = [vk::DescriptorPoolSize {
            ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            descriptor_count: 2 * MAX_INPUT_SETS,
        }];
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(MAX_INPUT_SETS).pool_sizes(&sizes);
        self.input_pool = crate::vk::fault::guard("vkCreateDescriptorPool", || unsafe { gpu.device.create_descriptor_pool(&info, None) })?;
        let patterns = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(1)
                .stage_flags(cs),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_TEXEL_BUFFER)
                .descriptor_count(1)
                .stage_flags(cs),
        ];
        self.pattern_layout = pipeline::set_layout(gpu, &patterns)?;
        use crate::shaders::*;
        use Binding::{Buffer as B, Sampled as S, Storage as W};
        let (il, pl) = (self.input_layout, self.pattern_layout);
        let hdao = std::mem::size_of::<HdaoPush>() as u32;
        let slice = std::mem::size_of::<SlicePush>() as u32;
        let pre = std::mem::size_of::<PrePush>() as u32;
        // Built one after the other; on failure the ones made so far are destroyed.
        let mut made: Vec<Kernel> = Vec::new();
        let specs: [(&'static str, &[u8], &[Binding], bool, u32); KERNEL_COUNT] = [
            ("hdao", HDAO_COMP, &[W, B], false, hdao),
            ("hdao random", HDAO_RANDOM_COMP, &[W, B], true, hdao),
            ("preprocess", PREPROCESS_COMP, &[W], false, pre),
            ("preprocess normals", PREPROCESS_NORMALS_COMP, &[W], false, pre),
            ("hdao slices", HDAO_SLICES_COMP, &[S, W, B], false, slice),
            ("hdao slices random", HDAO_SLICES_RANDOM_COMP, &[S, W, B], true, slice),
            ("upsample", UPSAMPLE_COMP, &[S, W], false, std::mem::size_of::<UpsamplePush>() as u32),
            ("combine", COMBINE_COMP, &[S, S, S, W], false, std::mem::size_of::<CombinePush>() as u32),
            ("blur", BLUR_COMP, &[S, W, B], false, std::mem::size_of::<BlurPush>() as u32),
            ("hdao slices direct", HDAO_SLICES_DIRECT_COMP, &[W, B], false, slice),
            ("hdao slices direct random", HDAO_SLICES_DIRECT_RANDOM_COMP, &[W, B], true, slice),
            ("hdao classify", HDAO_CLASSIFY_COMP, &[W, B], false, hdao),
            ("hdao slices classify", HDAO_SLICES_CLASSIFY_COMP, &[S, W, B], false, slice),
            ("hdao slices direct classify", HDAO_SLICES_DIRECT_CLASSIFY_COMP, &[W, B], false, slice),
            ("blur flags", BLUR_FLAGS_COMP, &[S, B], false, std::mem::size_of::<BlockPush>() as u32),
            ("blur list", BLUR_LIST_COMP, &[W, B], false, std::mem::size_of::<BlockPush>() as u32),
            ("preprocess fp32", PREPROCESS_FP32_COMP, &[W], false, pre),
            ("preprocess normals fp32", PREPROCESS_NORMALS_FP32_COMP, &[W], false, pre),
        ];
        for (name, spv, bindings, random, push) in specs {
            match Kernel::new(gpu, name, spv, il, bindings, random.then_some(pl), push) {
                Ok(k) => made.push(k),
                Err(e) => {
                    for mut k in made {
                        k.destroy(gpu);
                    }
                    return Err(e);
                }
            }
        }
        let mut it = made.into_iter();
        let mut next = || it.next().ok_or_else(|| AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "kernel list"));
        self.kernels = Some(Kernels {
            fused: next()?,
            fused_random: next()?,
            pre: next()?,
            pre_normals: next()?,
            slices: next()?,
            slices_random: next()?,
            upsample: next()?,
            combine: next()?,
            blur: next()?,
            slices_direct: next()?,
            slices_direct_random: next()?,
            classify: next()?,
            classify_slices: next()?,
            classify_direct: next()?,
            blur_flags: next()?,
            blur_list: next()?,
            pre_fp32: next()?,
            pre_normals_fp32: next()?,
        });
        self.output = OutputPass::new(gpu)?;
        if gpu.timestamp_valid_bits > 0 {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::TIMESTAMP)
                .query_count(TIMESTAMP_FRAMES * QUERIES_PER_FRAME);
            // SAFETY: valid create info. A failure only disables timings.
            self.queries = unsafe { gpu.device.create_query_pool(&info, None) }.unwrap_or(vk::QueryPool::null());
        }
        Ok(())
    }

    pub(crate) fn set_verbose(&mut self, verbose: bool) {
        self.verbose = verbose;
    }

    pub fn log(&self, msg: &str) {
        if self.verbose {
            crate::log::emit(msg);
        }
    }

    /// The last recorded frame did not run (a failed submit): the next frame moves the
    /// library's images out of UNDEFINED again (harmless if they had left it).
    pub(crate) fn forget_frame(&mut self) {
        if let Some(sz) = self.sized.as_mut() {
            sz.initialised = false;
        }
    }

    /// Writes the captures whose frames the GPU has finished (`idle`: the device is idle, so
    /// a capture still pending was never submitted and is dropped).
    pub fn poll_captures(&mut self, idle: bool) {
        let lines = match self.capture.as_mut() {
            Some(c) if c.pending() > 0 => c.poll(&self.gpu, idle),
            _ => return,
        };
        for l in lines {
            // A capture is asked for explicitly: its outcome is logged even without verbose.
            crate::log::emit(&l);
        }
    }

    /// Device memory the context holds, in bytes (AO_GetMemoryUsage).
    pub fn memory_usage(&self) -> u64 {
        self.gpu.allocated.load(std::sync::atomic::Ordering::SeqCst)
    }

    /// Whether AO_Render labels its passes (VK_EXT_debug_utils is enabled on the instance).
    pub fn debug_labels(&self) -> bool {
        self.gpu.labels.is_some()
    }

    pub fn device_name(&self) -> String {
        self.gpu.device_name()
    }

    pub fn config(&self) -> Option<Config> {
        self.sized.as_ref().map(|s| s.plan.config)
    }

    pub fn plan(&self) -> Option<&Plan> {
        self.sized.as_ref().map(|s| &s.plan)
    }

    /// The images of active layer `index` (pre-processed, scaled, full), for tests that check
    /// which resources a Resize or AO_ChangeLowResolution kept.
    pub fn layer_images(&self, index: usize) -> Option<[vk::Image; 3]> {
        let l = self.sized.as_ref()?.layers.iter().find(|l| l.index == index)?;
        let h = |i: &Option<Image>| i.as_ref().map(|i| i.image).unwrap_or(vk::Image::null());
        Some([h(&l.pre), h(&l.scaled), l.full.image])
    }

    /// Every internal image with what it holds, in plan order (for `read_stages`).
    pub(crate) fn stage_images(&self) -> Vec<(StageKind, usize, vk::Image, vk::Format, vk::Extent2D, u32)> {
        let mut v = Vec::new();
        let Some(sz) = &self.sized else { return v };
        for l in &sz.layers {
            if let Some(p) = &l.pre {
                v.push((StageKind::Preprocessed, l.index, p.image, p.format, p.extent, p.layers));
            }
            if let Some(p) = &l.scaled {
                v.push((StageKind::Scaled, l.index, p.image, p.format, p.extent, 1));
            }
            v.push((StageKind::Full, l.index, l.full.image, l.full.format, l.full.extent, 1));
        }
        if let Some(c) = &sz.combined {
            v.push((StageKind::Combined, 0, c.image, c.format, c.extent, 1));
        }
        if let Some(c) = &sz.scratch {
            v.push((StageKind::BlurScratch, 0, c.image, c.format, c.extent, 1));
        }
        v
    }

    /// Every active layer's tile buffer with its tile count, then every blur's block buffer
    /// (index 100 + its position) with its block count (for `read_stages`).
    pub(crate) fn stage_tiles(&self) -> Vec<(usize, vk::Buffer, u32)> {
        let Some(sz) = &self.sized else { return Vec::new() };
        let mut v: Vec<(usize, vk::Buffer, u32)> = sz
            .plan
            .layers
            .iter()
            .zip(&sz.layers)
            .map(|(lp, lr)| {
                let (x, y, s) = tile_grid(lp);
                (lr.index, lr.tiles.buffer, x * y * s)
            })
            .collect();
        let (bx, by) = blur_blocks(sz.plan.config.width, sz.plan.config.height);
        v.extend(sz.blur_lists.iter().enumerate().map(|(i, b)| (100 + i, b.buffer, bx * by)));
        v
    }

    /// The AO-pass pipeline of active layer `index` (tests check which survive a change).
    pub fn ao_pipeline(&self, index: usize) -> Option<vk::Pipeline> {
        let sz = self.sized.as_ref()?;
        let k = self.kernels.as_ref()?;
        let l = sz.plan.layers.iter().find(|l| l.index == index)?;
        ao_kernel(k, l).pipeline(&ao_spec(l, sz.plan.config.normals))
    }

    /// AO_ChangeLowResolution: layers 1 and 2 (and the upsample mode) from `config`, the rest
    /// as the last Resize built it; only what changed is re-created.
    pub fn change_low_resolution(&mut self, s: &Settings) -> AoResult<ResizeReport> {
        self.verbose = s.verbose;
        let config = s.config;
        let Some(current) = self.config() else {
            return Err(AoError::resize_required("AO_ChangeLowResolution before AO_Resize"));
        };
        if (config.width, config.height, config.normals, config.layers[0])
            != (current.width, current.height, current.normals, current.layers[0])
        {
            return Err(AoError::invalid_argument(
                "AO_ChangeLowResolution changes layers 1 and 2 only, but m_SrvSize, the normal option or layer 0 differ from the last AO_Resize: call AO_Resize",
            ));
        }
        let engine = self.engine_output();
        self.resize_config(config, engine)
    }

    /// Every pipeline the context holds (compute kernels and output pass).
    pub fn pipeline_count(&mut self) -> usize {
        let n: usize = self.kernels.as_mut().map(|k| k.all_mut().iter().map(|k| k.pipeline_count()).sum()).unwrap_or(0);
        n + self.output.pipeline_count()
    }

    /// The output key for an engine format and blend state, checked against the device.
    pub fn output_key(&self, format: vk::Format, blend: Option<BlendKey>, mask: u32) -> AoResult<OutputKey> {
        if !OUTPUT_FORMATS.contains(&format) {
            return Err(AoError::unsupported_format(format!(
                "m_RtvOutputFormat {format:?} is not one of {OUTPUT_FORMATS:?}"
            )));
        }
        let key = OutputKey::new(format, blend, mask);
        let features = self.gpu.format_features(format);
        let mut need = vk::FormatFeatureFlags::COLOR_ATTACHMENT;
        if key.blend.blends() {
            need |= vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND;
        }
        if !features.contains(need) {
            return Err(AoError::unsupported_format(format!(
                "{format:?} lacks {need:?} on {}",
                self.gpu.device_name()
            )));
        }
        Ok(key)
    }

    fn check_plan_support(&self, plan: &Plan) -> AoResult<()> {
        let max = self.gpu.props.limits.max_image_dimension2_d;
        let (w, h) = (plan.config.width, plan.config.height);
        if w > max || h > max {
            return Err(AoError::invalid_argument(format!(
                "m_SrvSize {w}x{h} exceeds the device's maxImageDimension2D {max}"
            )));
        }
        if plan.layers.iter().any(|l| l.config.taps == TapKind::RandomSrv) {
            // SAFETY: live physical device.
            let f = unsafe {
                self.gpu.instance.get_physical_device_format_properties(self.gpu.physical, vk::Format::R8G8_SINT)
            };
            if !f.buffer_features.contains(vk::FormatFeatureFlags::UNIFORM_TEXEL_BUFFER) {
                return Err(AoError::unsupported_device("AO_TAP_TYPE_RANDOM_SRV needs R8G8_SINT uniform texel buffers"));
            }
        }
        let pre_format = slice_format(plan.config.normals, plan.config.fp32);
        if plan.layers.iter().any(|l| l.preprocess)
            && !self.gpu.format_features(pre_format).contains(vk::FormatFeatureFlags::STORAGE_IMAGE)
        {
            return Err(AoError::unsupported_device(format!("{pre_format:?} storage images are needed for the pre-process")));
        }
        Ok(())
    }

    /// Builds what `config` and the engine output need; keeps what is unchanged (a layer whose
    /// size, factor and normal option are the same keeps its images; pipelines are cached by
    /// specialization). Waits for the device to be idle. On failure the context keeps what it had.
    pub fn resize(&mut self, s: &Settings, engine_output: Option<OutputKey>) -> AoResult<ResizeReport> {
        self.verbose = s.verbose;
        self.resize_config(s.config, engine_output)
    }

    pub(crate) fn resize_config(&mut self, config: Config, engine_output: Option<OutputKey>) -> AoResult<ResizeReport> {
        let plan = Plan::new(&config);
        self.check_plan_support(&plan)?;
        self.gpu.wait_idle()?;
        self.poll_captures(true);
        let mut report = ResizeReport::default();

        // 1. Pipelines for the plan (new ones are added; the unused are dropped at the end).
        let keep = self.prepare_pipelines(&plan, engine_output, &mut report)?;

        // 2. New images for what changed, and the patterns, before touching the old state.
        let fresh = self.create_images(&plan)?;
        let patterns = if plan.random_taps() && self.patterns.is_none() {
            match Patterns::new(&self.gpu, self.pattern_layout) {
                Ok(p) => Some(p),
                Err(e) => {
                    fresh.destroy(&self.gpu);
                    return Err(e);
                }
            }
        } else {
            None
        };

        // 3. Nothing can fail from here but the descriptor writes: assemble, moving the kept
        // images over and destroying the rest (the device is idle).
        if let Some(p) = patterns {
            self.patterns = Some(p);
        } else if !plan.random_taps() {
            if let Some(mut p) = self.patterns.take() {
                p.destroy(&self.gpu);
            }
        }
        let (mut old_layers, mut old_combined, mut old_scratch) = match self.sized.take() {
            Some(o) => {
                for mut b in o.blur_lists {
                    b.destroy(&self.gpu);
                }
                (o.layers, o.combined, o.scratch)
            }
            None => (Vec::new(), None, None),
        };
        let mut layers = Vec::new();
        let fresh_blur_lists = fresh.blur_lists;
        for (l, f) in plan.layers.iter().zip(fresh.layers) {
            let key = LayerKey { geom: l.geom, fused: l.fused, preprocess: l.preprocess, normals: plan.config.normals, fp32: plan.config.fp32 };
            let (pre, scaled, full, tiles) = match f {
                Some(t) => {
                    report.images_created += 1 + t.0.is_some() as usize + t.1.is_some() as usize;
                    t
                }
                None => {
                    let pos = old_layers.iter().position(|o| o.index == l.index && o.key == key);
                    let Some(pos) = pos else { unreachable!("create_images made every layer it did not find") };
                    let o = old_layers.remove(pos);
                    report.images_kept += 1 + o.pre.is_some() as usize + o.scaled.is_some() as usize;
                    (o.pre, o.scaled, o.full, o.tiles)
                }
            };
            layers.push(LayerRes { index: l.index, key, pre, scaled, full, tiles, sets: LayerSets::default() });
        }
        let mut pick = |new: Option<Image>, old: &mut Option<Image>, needed: bool| -> Option<Image> {
            if !needed {
                return None;
            }
            match new {
                Some(i) => {
                    report.images_created += 1;
                    Some(i)
                }
                None => {
                    report.images_kept += 1;
                    old.take()
                }
            }
        };
        let combined = pick(fresh.combined, &mut old_combined, plan.combine);
        let scratch = pick(fresh.scratch, &mut old_scratch, plan.any_blur());
        for l in old_layers {
            l.destroy(&self.gpu);
        }
        old_combined.iter_mut().for_each(|i| i.destroy(&self.gpu));
        old_scratch.iter_mut().for_each(|i| i.destroy(&self.gpu));

        self.sized = Some(Built {
            plan,
            layers,
            combined,
            scratch,
            combine_set: vk::DescriptorSet::null(),
            combined_blur_sets: BlurSets::default(),
            blur_lists: fresh_blur_lists,
            initialised: false,
            engine_output,
        });
        self.retain_pipelines(&keep);
        if let Err(e) = self.write_sets() {
            // Without its descriptor sets the plan cannot be recorded: drop it, so AO_Render
            // answers RESIZE_REQUIRED instead of binding null sets.
            if let Some(sz) = self.sized.take() {
                sz.destroy(&self.gpu);
            }
            return Err(e);
        }
        if self.verbose {
            for line in self.sized.as_ref().map(|s| s.plan.describe()).unwrap_or_default() {
                self.log(&format!("AO_Resize {}x{}: {line}", config.width, config.height));
            }
        }
        let held = self.pipeline_count();
        self.log(&format!(
            "AO_Resize {}x{}: {} image(s) created, {} kept, {} pipeline(s) created, {held} held",
            config.width, config.height, report.images_created, report.images_kept, report.pipelines_created
        ));
        Ok(report)
    }

    /// Prepares every pipeline the plan needs; returns the keep-lists per kernel.
    fn prepare_pipelines(
        &mut self,
        plan: &Plan,
        engine_output: Option<OutputKey>,
        report: &mut ResizeReport,
    ) -> AoResult<Vec<Vec<SpecKey>>> {
        let Some(k) = self.kernels.as_mut() else {
            return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "no kernels"));
        };
        let gpu = &self.gpu;
        let normals = plan.config.normals;
        let mut keep: Vec<Vec<SpecKey>> = vec![Vec::new(); KERNEL_COUNT];
        let mut add = |idx: usize, kernel: &mut Kernel, spec: SpecKey, report: &mut ResizeReport| -> AoResult<()> {
            if kernel.prepare(gpu, &spec)? {
                report.pipelines_created += 1;
            }
            keep[idx].push(spec);
            Ok(())
        };
        for l in &plan.layers {
            let random = l.config.taps.is_random();
            let (ci, ck) = if l.fused {
                (11, &mut k.classify)
            } else if l.direct() {
                (13, &mut k.classify_direct)
            } else {
                (12, &mut k.classify_slices)
            };
            add(ci, ck, classify_spec(l, normals), report)?;
            if l.fused {
                let (i, kern) = if random { (1, &mut k.fused_random) } else { (0, &mut k.fused) };
                add(i, kern, ao_spec(l, normals), report)?;
            } else if l.direct() {
                let (i, kern) = if random { (10, &mut k.slices_direct_random) } else { (9, &mut k.slices_direct) };
                add(i, kern, ao_spec(l, normals), report)?;
            } else {
                let (i, kern) = match (normals, plan.config.fp32) {
                    (true, false) => (3, &mut k.pre_normals),
                    (false, false) => (2, &mut k.pre),
                    (false, true) => (16, &mut k.pre_fp32),
                    (true, true) => (17, &mut k.pre_normals_fp32),
                };
                add(i, kern, pre_spec(l), report)?;
                let (i, kern) = if random { (5, &mut k.slices_random) } else { (4, &mut k.slices) };
                add(i, kern, ao_spec(l, normals), report)?;
            }
            if l.upsample {
                add(6, &mut k.upsample, upsample_spec(plan), report)?;
            }
            if let Some(r) = l.own_blur {
                add(8, &mut k.blur, blur_spec(r, true, (plan.config.reversed, plan.config.ortho)), report)?;
                add(8, &mut k.blur, blur_spec(r, false, (plan.config.reversed, plan.config.ortho)), report)?;
                add(14, &mut k.blur_flags, vec![], report)?;
                add(15, &mut k.blur_list, vec![], report)?;
            }
        }
        if plan.combine {
            add(7, &mut k.combine, vec![(0, active_mask(plan))], report)?;
        }
        if let Some((r, _)) = plan.combined_blur {
            add(8, &mut k.blur, blur_spec(r, true, (plan.config.reversed, plan.config.ortho)), report)?;
            add(8, &mut k.blur, blur_spec(r, false, (plan.config.reversed, plan.config.ortho)), report)?;
            add(14, &mut k.blur_flags, vec![], report)?;
            add(15, &mut k.blur_list, vec![], report)?;
        }
        let tiled = tiled_output(plan);
        if let Some(key) = engine_output {
            if self.output.prepare(&self.gpu, key, tiled)? {
                report.pipelines_created += 1;
            }
        }
        // The host path's output, once it has been used: its tiled pipeline too, here rather
        // than at its next frame.
        if let Some(key) = self.host.as_ref().map(|h| h.output_key()).filter(|k| self.output.has(k)) {
            if self.output.prepare(&self.gpu, key, tiled)? {
                report.pipelines_created += 1;
            }
        }
        Ok(keep)
    }

    fn retain_pipelines(&mut self, keep: &[Vec<SpecKey>]) {
        if let Some(k) = self.kernels.as_mut() {
            for (kernel, keep) in k.all_mut().into_iter().zip(keep) {
                kernel.retain(&self.gpu, keep);
            }
        }
        let mut outputs: Vec<OutputKey> = self.sized.as_ref().and_then(|s| s.engine_output).into_iter().collect();
        if let Some(h) = &self.host {
            outputs.push(h.output_key());
        }
        let tiled = self.sized.as_ref().is_some_and(|s| tiled_output(&s.plan));
        self.output.retain(&self.gpu, &outputs, tiled);
    }

    /// Creates the images the plan needs that the current state cannot lend: per layer (None
    /// where the layer's key is unchanged), the combined image and the blur scratch.
    fn create_images(&self, plan: &Plan) -> AoResult<FreshImages> {
        let gpu = &self.gpu;
        let (w, h) = (plan.config.width, plan.config.height);
        let old = self.sized.as_ref();
        let mut fresh = FreshImages { layers: Vec::new(), combined: None, scratch: None, blur_lists: Vec::new() };
        let result = (|| -> AoResult<()> {
            for l in &plan.layers {
                let key = LayerKey { geom: l.geom, fused: l.fused, preprocess: l.preprocess, normals: plan.config.normals, fp32: plan.config.fp32 };
                if old.is_some_and(|o| o.layers.iter().any(|o| o.index == l.index && o.key == key)) {
                    fresh.layers.push(None);
                    continue;
                }
                let mut slot = (None, None, None, None);
                let made = (|| -> AoResult<()> {
                    if l.preprocess {
                        let format =
                            slice_format(plan.config.normals, plan.config.fp32);
                        slot.0 = Some(Image::with_layers(
                            gpu,
                            format,
                            vk::Extent2D { width: l.geom.slice.0, height: l.geom.slice.1 },
                            l.geom.factor * l.geom.factor,
                            vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC,
                            vk::ImageAspectFlags::COLOR,
                        )?);
                    }
                    if l.upsample {
                        slot.1 = Some(r8_image(gpu, l.geom.scaled.0, l.geom.scaled.1)?);
                    }
                    slot.2 = Some(r8_image(gpu, w, h)?);
                    // TRANSFER_SRC: `read_stages` copies the tile count out for the tests.
                    // VERTEX_BUFFER: the tiled output pass reads the list per instance.
                    let usage = vk::BufferUsageFlags::STORAGE_BUFFER
                        | vk::BufferUsageFlags::INDIRECT_BUFFER
                        | vk::BufferUsageFlags::VERTEX_BUFFER
                        | vk::BufferUsageFlags::TRANSFER_DST
                        | vk::BufferUsageFlags::TRANSFER_SRC;
                    slot.3 = Some(Buffer::new(gpu, tile_buffer_size(l), usage)?);
                    Ok(())
                })();
                match (made, slot) {
                    (Ok(()), (pre, scaled, Some(full), Some(tiles))) => fresh.layers.push(Some((pre, scaled, full, tiles))),
                    (r, (pre, scaled, full, tiles)) => {
                        for mut i in pre.into_iter().chain(scaled).chain(full) {
                            i.destroy(gpu);
                        }
                        if let Some(mut b) = tiles {
                            b.destroy(gpu);
                        }
                        return Err(r.err().unwrap_or_else(|| AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "image")));
                    }
                }
            }
            let reusable = |i: Option<&Image>| i.is_some_and(|i| i.extent.width == w && i.extent.height == h);
            if plan.combine && !reusable(old.and_then(|o| o.combined.as_ref())) {
                fresh.combined = Some(r8_image(gpu, w, h)?);
            }
            if plan.any_blur() && !reusable(old.and_then(|o| o.scratch.as_ref())) {
                fresh.scratch = Some(r8_image(gpu, w, h)?);
            }
            // Each blur's block buffer (made anew at every Resize: a few KiB).
            let blurs = plan.layers.iter().filter(|l| l.own_blur.is_some()).count() + plan.combined_blur.is_some() as usize;
            let (bx, by) = blur_blocks(w, h);
            for _ in 0..blurs {
                let usage = vk::BufferUsageFlags::STORAGE_BUFFER
                    | vk::BufferUsageFlags::INDIRECT_BUFFER
                    | vk::BufferUsageFlags::TRANSFER_DST
                    | vk::BufferUsageFlags::TRANSFER_SRC; // read_stages copies the count out
                fresh.blur_lists.push(Buffer::new(gpu, 16 + 8 * bx as u64 * by as u64, usage)?);
            }
            Ok(())
        })();
        match result {
            Ok(()) => Ok(fresh),
            Err(e) => {
                fresh.destroy(gpu);
                Err(e)
            }
        }
    }

    /// (Re)writes every set-1 descriptor set of the plan and the output set. Device idle.
    fn write_sets(&mut self) -> AoResult<()> {
        self.input_sets.clear();
        // SAFETY: no input set is in use (device idle).
        unsafe { self.gpu.device.reset_descriptor_pool(self.input_pool, vk::DescriptorPoolResetFlags::empty()) }
            .vk("vkResetDescriptorPool")?;
        let (Some(k), Some(s)) = (self.kernels.as_mut(), self.sized.as_mut()) else {
            return Ok(());
        };
        let gpu = &self.gpu;
        for kernel in k.all_mut() {
            kernel.reset_sets(gpu)?;
        }
        let sampler = self.sampler;
        let normals = s.plan.config.normals;
        let mut next_blur = 0;
        for (lp, lr) in s.plan.layers.iter().zip(s.layers.iter_mut()) {
            let target = lr.scaled.as_ref().map(|i| i.view).unwrap_or(lr.full.view);
            let random = lp.config.taps.is_random();
            let tiles = Res::Buffer(lr.tiles.buffer);
            if lp.fused {
                let kern = if random { &k.fused_random } else { &k.fused };
                let res = [Res::View(lr.full.view), tiles];
                lr.sets.ao = kern.own_set_with(gpu, sampler, &res)?;
                lr.sets.classify = k.classify.own_set_with(gpu, sampler, &res)?;
            } else if lp.direct() {
                let kern = if random { &k.slices_direct_random } else { &k.slices_direct };
                let res = [Res::View(target), tiles];
                lr.sets.ao = kern.own_set_with(gpu, sampler, &res)?;
                lr.sets.classify = k.classify_direct.own_set_with(gpu, sampler, &res)?;
            } else if let Some(pre) = &lr.pre {
                let kp = pre_kernel(k, normals, s.plan.config.fp32);
                lr.sets.pre = kp.own_set(gpu, sampler, &[pre.view])?;
                let ks = if random { &k.slices_random } else { &k.slices };
                let res = [Res::View(pre.view), Res::View(target), tiles];
                lr.sets.ao = ks.own_set_with(gpu, sampler, &res)?;
                lr.sets.classify = k.classify_slices.own_set_with(gpu, sampler, &res)?;
            }
            if let Some(scaled) = &lr.scaled {
                lr.sets.upsample = k.upsample.own_set(gpu, sampler, &[scaled.view, lr.full.view])?;
            }
            if let (Some(_), Some(scratch)) = (lp.own_blur, &s.scratch) {
                let list = s.blur_lists.get(next_blur).map(|b| b.buffer).unwrap_or_default();
                lr.sets.blur = blur_sets(k, gpu, sampler, lr.full.view, scratch.view, list, next_blur)?;
                next_blur += 1;
            }
        }
        if let Some(c) = &s.combined {
            let view = |i: usize| {
                s.layers.iter().find(|l| l.index == i).or(s.layers.first()).map(|l| l.full.view).unwrap_or(c.view)
            };
            s.combine_set = k.combine.own_set(gpu, sampler, &[view(0), view(1), view(2), c.view])?;
            if let (Some(_), Some(scratch)) = (s.plan.combined_blur, &s.scratch) {
                let list = s.blur_lists.get(next_blur).map(|b| b.buffer).unwrap_or_default();
                s.combined_blur_sets = blur_sets(k, gpu, sampler, c.view, scratch.view, list, next_blur)?;
            }
        }
        if let Some(v) = s.final_view() {
            self.output.bind_ao(gpu, sampler, v);
        }
        Ok(())
    }

    /// Makes sure the output pipeline for `key` exists (the host path's own target).
    pub fn prepare_output(&mut self, key: OutputKey) -> AoResult<()> {
        let tiled = self.sized.as_ref().is_some_and(|s| tiled_output(&s.plan));
        self.output.prepare(&self.gpu, key, tiled).map(|_| ())
    }

    pub fn engine_output(&self) -> Option<OutputKey> {
        self.sized.as_ref().and_then(|s| s.engine_output)
    }

    /// Checks everything about the frame before anything is recorded. An engine frame must use
    /// the output AO_Resize built; the host path brings its own (built by `prepare_output`).
    fn check_frame(&self, s: &Settings, f: &Frame, engine: bool) -> AoResult<()> {
        let Some(sized) = &self.sized else {
            return Err(AoError::resize_required("AO_Render before AO_Resize"));
        };
        if sized.plan.config != s.config {
            return Err(AoError::resize_required(format!(
                "the desc asks for {:?} but AO_Resize built {:?}; call AO_Resize",
                s.config, sized.plan.config
            )));
        }
        // With every layer off nothing is drawn (AMD returns at once), so no output pipeline is
        // needed; the layouts are still checked since the image is still transitioned.
        if !sized.plan.is_empty()
            && ((engine && sized.engine_output != Some(f.target.key)) || !self.output.has(&f.target.key))
        {
            return Err(AoError::resize_required(format!(
                "output format / channel mask / blend state {:?} changed since AO_Resize; call AO_Resize",
                f.target.key
            )));
        }
        if !DEPTH_LAYOUTS.contains(&f.depth_layout) {
            return Err(AoError::invalid_argument(format!(
                "m_SrvDepthLayout {:?} is not one of {DEPTH_LAYOUTS:?}",
                f.depth_layout
            )));
        }
        if s.config.normals && !NORMAL_LAYOUTS.contains(&f.normal_layout) {
            return Err(AoError::invalid_argument(format!(
                "m_SrvNormalLayout {:?} is not one of {NORMAL_LAYOUTS:?}",
                f.normal_layout
            )));
        }
        let t = &f.target;
        if t.image == vk::Image::null() {
            if t.before != t.after || !ATTACHMENT_LAYOUTS.contains(&t.before) {
                return Err(AoError::invalid_argument(format!(
                    "without m_pRtvOutputImage the output layouts must be one attachment layout of {ATTACHMENT_LAYOUTS:?} (got {:?} -> {:?})",
                    t.before, t.after
                )));
            }
        } else if !(t.before == vk::ImageLayout::UNDEFINED || valid_after_layout(t.before)) || !valid_after_layout(t.after) {
            return Err(AoError::invalid_argument(format!(
                "m_RtvOutputLayoutBefore/After {:?} -> {:?} are not usable layouts",
                t.before, t.after
            )));
        }
        Ok(())
    }

    /// The input set for these views, written on first use.
    fn input_set(&mut self, key: InputKey) -> AoResult<vk::DescriptorSet> {
        if let Some(&(_, s)) = self.input_sets.iter().find(|(k, _)| *k == key) {
            return Ok(s);
        }
        if self.input_sets.len() as u32 >= MAX_INPUT_SETS {
            return Err(AoError::invalid_argument(format!(
                "more than {MAX_INPUT_SETS} distinct depth/normal views since the last AO_Resize; call AO_Resize"
            )));
        }
        let layouts = [self.input_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.input_pool).set_layouts(&layouts);
        // SAFETY: the pool has room (counted above).
        let set = crate::vk::fault::guard("vkAllocateDescriptorSets", || unsafe { self.gpu.device.allocate_descriptor_sets(&alloc) })?[0];
        let depth = [vk::DescriptorImageInfo { sampler: self.sampler, image_view: key.depth, image_layout: key.depth_layout }];
        let normal =
            [vk::DescriptorImageInfo { sampler: self.sampler, image_view: key.normal, image_layout: key.normal_layout }];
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
        ];
        // SAFETY: the set is new, not in use.
        unsafe { self.gpu.device.update_descriptor_sets(&writes, &[]) };
        self.input_sets.push((key, set));
        Ok(set)
    }

    /// Records one engine frame into `f.cmd` (AO_Render). On error nothing has been recorded.
    pub fn render(&mut self, s: &Settings, f: &Frame) -> AoResult<()> {
        self.verbose = s.verbose;
        self.poll_captures(false);
        self.record_frame(s, f, true)
    }

    /// Records a frame whose target is the host path's own image.
    pub(crate) fn render_host_frame(&mut self, s: &Settings, f: &Frame) -> AoResult<()> {
        self.record_frame(s, f, false)
    }

    fn record_frame(&mut self, s: &Settings, f: &Frame, engine: bool) -> AoResult<()> {
        self.check_frame(s, f, engine)?;
        if self.sized.as_ref().is_some_and(|z| z.plan.is_empty()) {
            // Nothing to compute or draw; the engine's image still goes from Before to After
            // when the library was given it.
            let t = &f.target;
            if t.image != vk::Image::null() && t.before != t.after {
                let b = color_barrier(
                    t.image,
                    t.before,
                    t.after,
                    vk::AccessFlags::MEMORY_WRITE,
                    vk::AccessFlags::MEMORY_READ | vk::AccessFlags::MEMORY_WRITE,
                );
                // SAFETY: cmd is recording outside a render pass (the caller's contract).
                unsafe {
                    self.gpu.device.cmd_pipeline_barrier(
                        f.cmd,
                        vk::PipelineStageFlags::ALL_COMMANDS,
                        vk::PipelineStageFlags::ALL_COMMANDS,
                        vk::DependencyFlags::empty(),
                        &[],
                        &[],
                        &[b],
                    )
                };
            }
            self.log("every layer is off: no pass recorded");
            return Ok(());
        }
        let (normal, normal_layout) =
            if s.config.normals { (f.normal, f.normal_layout) } else { (f.depth, f.depth_layout) };
        let input = self.input_set(InputKey { depth: f.depth, depth_layout: f.depth_layout, normal, normal_layout })?;
        let (Some(k), Some(sz)) = (self.kernels.as_ref(), self.sized.as_mut()) else {
            return Err(AoError::resize_required("AO_Render before AO_Resize"));
        };
        let gpu = &self.gpu;
        let d = &gpu.device;
        let cmd = f.cmd;
        let cam = CameraConstants::with_projection(&s.camera, s.fov_mode, s.config.reversed, s.config.ortho);
        let patterns = self.patterns.as_ref().map(|p| p.set);
        let (w, h) = (s.config.width, s.config.height);
        let groups = |n: u32, g: u32| n.div_ceil(g);
        let slot = (self.frames_recorded % TIMESTAMP_FRAMES as u64) as u32 * QUERIES_PER_FRAME;
        let queries = self.queries;
        // Profiling (host path only): at each timestamp point the command buffer is submitted and
        // waited for, and the CPU clock is read: per-pass times on llvmpipe, whose timestamps
        // land late (it writes them when it reaches them, not when earlier work completes).
        let split = self.profile_fence;
        let queue = self.gpu.queue;
        let marks = std::cell::RefCell::new(Vec::<(u32, std::time::Instant)>::new());
        // Which of the 7 stages between the 8 timestamp points run (the others read 0).
        let ran = {
            let plan = &sz.plan;
            [
                plan.layers.iter().any(|l| l.preprocess),
                true,
                plan.layers.iter().any(|l| l.upsample),
                plan.layers.iter().any(|l| l.own_blur.is_some()),
                plan.combine,
                plan.combined_blur.is_some(),
                true,
            ]
        };
        // VK_EXT_debug_utils labels around each stage that runs, inside one "amd_ao" label (not
        // in the profiled split, which ends and restarts the command buffer between stages).
        let labels = if split.is_none() { gpu.labels.as_ref() } else { None };
        let recorded_labels = std::cell::RefCell::new(Vec::<&'static str>::new());
        let label = |name: Option<&'static std::ffi::CStr>| {
            if let Some(l) = labels {
                // SAFETY: cmd is recording; the extension's commands were loaded for this instance.
                unsafe {
                    match name {
                        Some(n) => {
                            let info = vk::DebugUtilsLabelEXT::default().label_name(n).color([0.35, 0.7, 0.35, 1.0]);
                            l.cmd_begin_debug_utils_label(cmd, &info);
                            recorded_labels.borrow_mut().push(n.to_str().unwrap_or("amd_ao"));
                        }
                        None => l.cmd_end_debug_utils_label(cmd),
                    }
                }
            }
        };
        let stamp = |i: u32, stage: vk::PipelineStageFlags| {
            let i_us = i as usize;
            if i_us > 0 && ran[i_us - 1] {
                label(None);
            }
            if i == 0 {
                label(Some(c"amd_ao"));
            }
            if queries != vk::QueryPool::null() {
                // SAFETY: cmd is recording outside a render pass; the query was reset below.
                unsafe { d.cmd_write_timestamp(cmd, stage, queries, slot + i) };
            }
            if let Some(fence) = split {
                // SAFETY: the host path's own command buffer (RESET_COMMAND_BUFFER pool) and
                // fence; nothing else uses them meanwhile.
                let cmds = [cmd];
                let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
                let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
                let r = unsafe {
                    d.end_command_buffer(cmd)
                        .and_then(|_| d.queue_submit(queue, &submit, fence))
                        .and_then(|_| d.wait_for_fences(&[fence], true, u64::MAX))
                        .and_then(|_| d.reset_fences(&[fence]))
                        .and_then(|_| d.begin_command_buffer(cmd, &begin))
                };
                if r.is_ok() {
                    marks.borrow_mut().push((i, std::time::Instant::now()));
                }
            }
            if i_us < STAGE_LABELS.len() && ran[i_us] {
                label(Some(STAGE_LABELS[i_us]));
            }
            if i == 7 {
                label(None);
            }
        };
        let compute_barrier = || {
            let m = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE)];
            // SAFETY: cmd is recording outside a render pass.
            unsafe {
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::DependencyFlags::empty(),
                    &m,
                    &[],
                    &[],
                )
            };
        };
        let cstage = vk::PipelineStageFlags::COMPUTE_SHADER;
        // A list a compute pass wrote, before the indirect dispatch and the shaders that read it.
        let indirect_barrier = || {
            let m = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::INDIRECT_COMMAND_READ | vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE)];
            // SAFETY: cmd is recording outside a render pass.
            unsafe {
                d.cmd_pipeline_barrier(cmd, cstage, vk::PipelineStageFlags::DRAW_INDIRECT | cstage, vk::DependencyFlags::empty(), &m, &[], &[]);
            }
        };
        // SAFETY (every unsafe block below): cmd is in the recording state outside a render
        // pass (the caller's contract, README); every handle was checked or created by us.
        unsafe {
            if queries != vk::QueryPool::null() {
                d.cmd_reset_query_pool(cmd, queries, slot, QUERIES_PER_FRAME);
            }
        }
        stamp(0, vk::PipelineStageFlags::TOP_OF_PIPE);
        // The library's images: new ones leave UNDEFINED; otherwise the previous frame's reads
        // and writes (compute, and the output pass's fragment read) finish before this frame
        // writes them.
        unsafe {
            if !sz.initialised {
                let barriers: Vec<_> = sz
                    .images()
                    .into_iter()
                    .map(|img| {
                        let mut b = color_barrier(
                            img,
                            vk::ImageLayout::UNDEFINED,
                            vk::ImageLayout::GENERAL,
                            vk::AccessFlags::empty(),
                            vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::SHADER_READ | vk::AccessFlags::TRANSFER_WRITE,
                        );
                        b.subresource_range = all_layers();
                        b
                    })
                    .collect();
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, cstage | vk::PipelineStageFlags::TRANSFER,
                    vk::DependencyFlags::empty(), &[], &[], &barriers);
                sz.initialised = true;
            } else {
                let m = [vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE)
                    .dst_access_mask(vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::SHADER_READ | vk::AccessFlags::TRANSFER_WRITE)];
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::FRAGMENT_SHADER,
                    cstage | vk::PipelineStageFlags::TRANSFER,
                    vk::DependencyFlags::empty(),
                    &m,
                    &[],
                    &[],
                );
            }
        }
        // The tile lists start empty: the previous frame's indirect and shader reads of them
        // finish first; the classification below appends to them.
        let plan = &sz.plan;
        let m = [vk::MemoryBarrier::default()
            .src_access_mask(
                vk::AccessFlags::INDIRECT_COMMAND_READ
                    | vk::AccessFlags::SHADER_READ
                    | vk::AccessFlags::SHADER_WRITE
                    | vk::AccessFlags::VERTEX_ATTRIBUTE_READ,
            )
            .dst_access_mask(vk::AccessFlags::TRANSFER_WRITE)];
        // SAFETY: cmd is recording outside a render pass; the tile buffers are ours.
        unsafe {
            d.cmd_pipeline_barrier(cmd, cstage | vk::PipelineStageFlags::DRAW_INDIRECT | vk::PipelineStageFlags::VERTEX_INPUT, vk::PipelineStageFlags::TRANSFER,
                vk::DependencyFlags::empty(), &m, &[], &[]);
            // The AO pass's target starts at 1 (no occlusion): the tiles the classification
            // leaves out are never written.
            let one = vk::ClearColorValue { float32: [1.0; 4] };
            let range = [vk::ImageSubresourceRange {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                base_mip_level: 0,
                level_count: 1,
                base_array_layer: 0,
                layer_count: 1,
            }];
            for (lp, lr) in plan.layers.iter().zip(&sz.layers) {
                d.cmd_update_buffer(cmd, lr.tiles.buffer, 0, &TILE_ARGS_EMPTY);
                let n = tile_count(lp);
                d.cmd_fill_buffer(cmd, lr.tiles.buffer, 16 + 4 * n, 4 * n, 0);
                d.cmd_update_buffer(cmd, lr.tiles.buffer, tile_draw_offset(lp), &TILE_DRAW_EMPTY);
                let target = lr.scaled.as_ref().unwrap_or(&lr.full);
                d.cmd_clear_color_image(cmd, target.image, vk::ImageLayout::GENERAL, &one, &range);
            }
            // Each blur's block flags start at 1 ("all one"); blur_flags clears them.
            let (bx, by) = blur_blocks(w, h);
            let blocks = bx as u64 * by as u64;
            for b in &sz.blur_lists {
                d.cmd_update_buffer(cmd, b.buffer, 0, &TILE_ARGS_EMPTY);
                d.cmd_fill_buffer(cmd, b.buffer, 16 + 4 * blocks, 4 * blocks, 1);
            }
        }
        // Pre-process of every layer that needs one.
        for (lp, lr) in plan.layers.iter().zip(&sz.layers) {
            if !lp.preprocess {
                continue;
            }
            let push = PrePush::new(&lp.geom, &cam, &s.layers[lp.index], s.decode);
            let kern = pre_kernel(k, plan.config.normals, plan.config.fp32);
            let g = &lp.geom;
            let spec = pre_spec(lp);
            kern.dispatch(gpu, cmd, &spec, input, lr.sets.pre, None, push_bytes(&push),
                [groups(g.slice.0 * g.factor, 32), groups(g.slice.1 * g.factor, 32)])?;
        }
        // The cleared lists and the pre-processed slices, before the classification reads them.
        let m = [vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE | vk::AccessFlags::SHADER_WRITE)
            .dst_access_mask(vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE)];
        // SAFETY: as above.
        unsafe {
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER | cstage, cstage, vk::DependencyFlags::empty(), &m, &[], &[]);
        }
        stamp(1, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
        // Tile classification: tiles with no pixel to compute are left out of the list the AO
        // pass is dispatched over (they keep the clear's 1).
        for (lp, lr) in plan.layers.iter().zip(&sz.layers) {
            let p = &s.layers[lp.index];
            let spec = classify_spec(lp, plan.config.normals);
            let (tx, ty, slices) = tile_grid(lp);
            if lp.fused {
                let push = HdaoPush::new(w, h, &cam, p, s.decode);
                k.classify.dispatch(gpu, cmd, &spec, input, lr.sets.classify, None, push.bytes(), [tx, ty])?;
            } else {
                let push = SlicePush::new(&lp.geom, &cam, p, s.decode);
                classify_kernel(k, lp).dispatch(gpu, cmd, &spec, input, lr.sets.classify, None, push_bytes(&push), [tx * slices, ty])?;
            }
        }
        indirect_barrier();
        // The AO passes, over the listed tiles.
        for (lp, lr) in plan.layers.iter().zip(&sz.layers) {
            let p = &s.layers[lp.index];
            let random = lp.config.taps.is_random();
            let spec = ao_spec(lp, plan.config.normals);
            let pat = if random { patterns } else { None };
            if lp.fused {
                let push = HdaoPush::new(w, h, &cam, p, s.decode);
                let kern = if random { &k.fused_random } else { &k.fused };
                kern.dispatch_indirect(gpu, cmd, &spec, input, lr.sets.ao, pat, push.bytes(), lr.tiles.buffer)?;
            } else {
                let push = SlicePush::new(&lp.geom, &cam, p, s.decode);
                ao_kernel(k, lp).dispatch_indirect(gpu, cmd, &spec, input, lr.sets.ao, pat, push_bytes(&push), lr.tiles.buffer)?;
            }
        }
        compute_barrier();
        stamp(2, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
        // Upsample of the scaled layers.
        let mut any = false;
        for (lp, lr) in plan.layers.iter().zip(&sz.layers) {
            if !lp.upsample {
                continue;
            }
            let push = UpsamplePush {
                full_size: [w, h],
                scaled_size: [lp.geom.scaled.0, lp.geom.scaled.1],
                q: cam.q,
                q_times_near: cam.q_times_near,
                threshold: s.thresholds[lp.index],
            };
            let spec = upsample_spec(plan);
            k.upsample.dispatch(gpu, cmd, &spec, input, lr.sets.upsample, None, push_bytes(&push), [groups(w, 16), groups(h, 16)])?;
            any = true;
        }
        if any {
            compute_barrier();
        }
        stamp(3, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
        // A blur: flag the 16x16 blocks of the input that are all 1, list the blocks whose
        // neighbourhood is not (the others get 1 in the scratch image), then the two
        // directions over the listed blocks only.
        let blur = |radius: u32, threshold: f32, sets: BlurSets| -> AoResult<()> {
            let Some(list) = sz.blur_lists.get(sets.buffer).map(|b| b.buffer) else { return Ok(()) };
            let (bx, by) = blur_blocks(w, h);
            let blocks = BlockPush { size: [w, h], blocks: [bx, by] };
            k.blur_flags.dispatch(gpu, cmd, &vec![], input, sets.flags, None, push_bytes(&blocks), [bx, by])?;
            compute_barrier();
            k.blur_list.dispatch(gpu, cmd, &vec![], input, sets.list, None, push_bytes(&blocks), [groups(bx, 8), groups(by, 8)])?;
            indirect_barrier();
            let push = BlurPush { size: [w, h], q: cam.q, q_times_near: cam.q_times_near, threshold };
            k.blur.dispatch_indirect(gpu, cmd, &blur_spec(radius, true, (plan.config.reversed, plan.config.ortho)), input, sets.h, None, push_bytes(&push), list)?;
            compute_barrier();
            k.blur.dispatch_indirect(gpu, cmd, &blur_spec(radius, false, (plan.config.reversed, plan.config.ortho)), input, sets.v, None, push_bytes(&push), list)?;
            compute_barrier();
            Ok(())
        };
        for (lp, lr) in plan.layers.iter().zip(&sz.layers) {
            if let Some(r) = lp.own_blur {
                blur(r, s.thresholds[lp.index], lr.sets.blur)?;
            }
        }
        stamp(4, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
        if plan.combine {
            let mut pow = [1.0f32; 4];
            for lp in &plan.layers {
                pow[lp.index] = s.layers[lp.index].pow_intensity;
            }
            let push = CombinePush { size: [w, h], pad: [0, 0], pow_intensity: pow };
            k.combine.dispatch(gpu, cmd, &vec![(0, active_mask(plan))], input, sz.combine_set, None, push_bytes(&push),
                [groups(w, 16), groups(h, 16)])?;
            compute_barrier();
        }
        stamp(5, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
        if let Some((r, threshold_layer)) = plan.combined_blur {
            blur(r, s.thresholds[threshold_layer], sz.combined_blur_sets)?;
        }
        stamp(6, vk::PipelineStageFlags::BOTTOM_OF_PIPE);

        // The output pass: compute writes -> fragment reads, and the engine image's transition.
        let t = &f.target;
        unsafe {
            let m = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::SHADER_READ | vk::AccessFlags::VERTEX_ATTRIBUTE_READ)];
            let mut barriers = Vec::new();
            // The tiled output reads the tile list as a vertex buffer (its indirect read is
            // covered by the barrier after the classification).
            let mut dst_stage = vk::PipelineStageFlags::FRAGMENT_SHADER | vk::PipelineStageFlags::VERTEX_INPUT;
            let mut src_stage = cstage;
            if t.image != vk::Image::null() {
                // The engine's earlier use of its image: wait for all of it (see the README).
                barriers.push(color_barrier(
                    t.image,
                    t.before,
                    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                    vk::AccessFlags::MEMORY_WRITE,
                    vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
                ));
                src_stage |= vk::PipelineStageFlags::ALL_COMMANDS;
                dst_stage |= vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT;
            }
            d.cmd_pipeline_barrier(cmd, src_stage, dst_stage, vk::DependencyFlags::empty(), &m, &[], &barriers);
            let layout = if t.image != vk::Image::null() { vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL } else { t.before };
            let pow = plan.output_pow_layer.map(|i| s.layers[i].pow_intensity).unwrap_or(1.0);
            let tiles = tiled_output(plan)
                .then(|| plan.layers.first().zip(sz.layers.first()))
                .flatten()
                .map(|(lp, lr)| TileDraw { buffer: lr.tiles.buffer, list_offset: 16, args_offset: tile_draw_offset(lp) });
            self.output.record(gpu, cmd, &t.key, t.view, layout, vk::Extent2D { width: w, height: h }, pow, tiles);
            if t.image != vk::Image::null() {
                let after = color_barrier(
                    t.image,
                    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                    t.after,
                    vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
                    vk::AccessFlags::MEMORY_READ | vk::AccessFlags::MEMORY_WRITE,
                );
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
                    vk::PipelineStageFlags::ALL_COMMANDS,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &[after],
                );
            }
        }
        stamp(7, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
        // m_EnableCapture: copy this frame's depth, normals and output for the files.
        let capture_src = sz.final_view().map(|v| (v, plan.output_pow_layer.map(|i| s.layers[i].pow_intensity).unwrap_or(1.0)));
        self.profile_marks = marks.into_inner();
        // The frame is recorded by now, so a capture that cannot be made (no memory for its
        // buffer, too many in flight) is logged and skipped, never an error of the frame.
        if let (Some(text), Some((view, pow))) = (self.capture_request.take().filter(|_| s.capture), capture_src) {
            if self.capture.is_none() {
                match crate::capture::Capture::new(&self.gpu, self.input_layout) {
                    Ok(c) => self.capture = Some(c),
                    Err(e) => crate::log::emit(&format!("AO_Render: capture skipped: {e}")),
                }
            }
            let push = crate::capture::CapturePush { size: [w, h], pow_intensity: pow, normals: s.config.normals as u32 };
            let depth = crate::capture::DepthModel {
                camera: CameraConstants::with_projection(&s.camera, s.fov_mode, s.config.reversed, s.config.ortho),
                reversed: s.config.reversed,
                ortho: s.config.ortho,
            };
            if let Some(c) = self.capture.as_mut() {
                if let Err(e) = c.record(&self.gpu, cmd, input, self.sampler, view, push, text, depth) {
                    crate::log::emit(&format!("AO_Render: capture skipped: {e}"));
                }
            }
        }
        self.last_labels = recorded_labels.into_inner();
        self.slot_stages[(self.frames_recorded % TIMESTAMP_FRAMES as u64) as usize] = ran;
        self.frames_recorded += 1;
        Ok(())
    }

    /// Which timing intervals the last recorded frame ran.
    pub(crate) fn last_frame_stages(&self) -> [bool; 7] {
        let last = self.frames_recorded.wrapping_sub(1) % TIMESTAMP_FRAMES as u64;
        self.slot_stages[last as usize]
    }

    /// The newest frame whose timestamps are available, without waiting.
    pub fn timings(&self) -> AoResult<AO_TIMINGS> {
        if self.queries == vk::QueryPool::null() {
            return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_UNSUPPORTED_DEVICE, "the queue family has no timestamp support"));
        }
        let period = self.gpu.props.limits.timestamp_period as f64;
        let bits = self.gpu.timestamp_valid_bits;
        let mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
        let recorded = self.frames_recorded.min(TIMESTAMP_FRAMES as u64);
        for back in 1..=recorded {
            let frame = self.frames_recorded - back;
            let slot = (frame % TIMESTAMP_FRAMES as u64) as u32 * QUERIES_PER_FRAME;
            let mut data = [[0u64; 2]; QUERIES_PER_FRAME as usize];
            // SAFETY: the slot was reset and written by a recorded frame; no wait flag.
            let r = unsafe {
                self.gpu.device.get_query_pool_results(
                    self.queries,
                    slot,
                    &mut data,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WITH_AVAILABILITY,
                )
            };
            match r {
                Ok(()) | Err(vk::Result::NOT_READY) => {}
                Err(e) => return Err(AoError::vulkan("vkGetQueryPoolResults", e)),
            }
            if data.iter().all(|q| q[1] != 0) {
                let t: Vec<u64> = data.iter().map(|q| q[0]).collect();
                let ran = self.slot_stages[(frame % TIMESTAMP_FRAMES as u64) as usize];
                let ms = |a: usize, b: usize| ((t[b].wrapping_sub(t[a]) & mask) as f64 * period * 1e-6) as f32;
                return Ok(timings_from(ran, ms));
            }
        }
        Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_NOT_READY, "no frame's timestamps are available yet"))
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // Explicit teardown in reverse creation order, after the GPU is done.
        let _ = self.gpu.wait_idle();
        self.poll_captures(true);
        if let Some(mut c) = self.capture.take() {
            c.destroy(&self.gpu);
        }
        if let Some(mut h) = self.host.take() {
            h.destroy(&self.gpu);
        }
        if let Some(s) = self.sized.take() {
            s.destroy(&self.gpu);
        }
        if let Some(mut p) = self.patterns.take() {
            p.destroy(&self.gpu);
        }
        // SAFETY: the device is idle; null handles are ignored.
        unsafe { self.gpu.device.destroy_query_pool(self.queries, None) };
        self.output.destroy(&self.gpu);
        if let Some(mut k) = self.kernels.take() {
            for kernel in k.all_mut() {
                kernel.destroy(&self.gpu);
            }
        }
        unsafe {
            self.gpu.device.destroy_descriptor_set_layout(self.pattern_layout, None);
            self.gpu.device.destroy_descriptor_pool(self.input_pool, None);
            self.gpu.device.destroy_descriptor_set_layout(self.input_layout, None);
            self.gpu.device.destroy_sampler(self.sampler, None);
        }
        // self.gpu drops last: destroys the embedded device and instance.
    }
}
