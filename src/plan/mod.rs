//! Config → Plan: which passes run, with which kernels and specializations, on which images,
//! at what size, over how many groups. Pure data, built without a GPU, so "a layer that is
//! off costs nothing", AMD's blur rule and what a Resize rebuilds ([`diff`]) are unit-tested
//! here.

pub mod diff;
pub mod kernels;

pub use kernels::{KernelId, PipelineKey, SpecKey};

use crate::settings::{Config, LayerConfig, UpsampleMode};
use ash::vk;

/// A layer's sizes (`hdao-reference.md` §1.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerGeom {
    pub full: (u32, u32),
    /// max(1, floor(full × scale)), the multiply in f32 as AMD does.
    pub scaled: (u32, u32),
    pub factor: u32,
    /// ceil(scaled / factor) per axis; factor² slices.
    pub slice: (u32, u32),
}

pub fn layer_geometry(full: (u32, u32), scale: f32, factor: u32) -> LayerGeom {
    let s = |n: u32| ((n as f32 * scale).floor() as u32).clamp(1, n);
    let scaled = (s(full.0), s(full.1));
    LayerGeom { full, scaled, factor, slice: (scaled.0.div_ceil(factor), scaled.1.div_ceil(factor)) }
}

/// Point decimation: the full-resolution texel under scaled pixel `p`'s centre,
/// min(floor((2p + 1) · full / (2 · scaled)), full − 1) (the shaders use the same integers).
pub fn source_texel(p: u32, scaled: u32, full: u32) -> u32 {
    (((2 * p as u64 + 1) * full as u64) / (2 * scaled as u64)).min(full as u64 - 1) as u32
}

/// What identifies a layer's images: equal keys keep the images across a Resize.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerImages {
    pub geom: LayerGeom,
    pub fused: bool,
    pub preprocess: bool,
    pub normals: bool,
    /// fp32 slices (m_WorkingPrecision FP32).
    pub fp32: bool,
    /// GTAO's images: the depth pre-filter's levels, the denoiser's edges and its second AO
    /// image.
    pub gtao: bool,
}

/// What a blur runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlurTarget {
    /// An active layer's full-size AO, before the combine (plan index of the layer).
    Layer(usize),
    /// The combined AO.
    Combined,
}

/// One blur: flag the 16x16 blocks, list them, then its two directions over the list.
#[derive(Clone, Debug, PartialEq)]
pub struct BlurPlan {
    pub target: BlurTarget,
    pub radius: u32,
    /// The layer whose threshold the blur uses.
    pub threshold_layer: usize,
    pub horizontal: PipelineKey,
    pub vertical: PipelineKey,
}

/// What runs for one active layer.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerPlan {
    pub index: usize,
    pub config: LayerConfig,
    pub geom: LayerGeom,
    /// Scale 1 without de-interleave: the AO pass linearises while filling its tile (AMD's v1.0
    /// kernel), no pre-process pass. Otherwise the AO pass runs over the F² slices.
    pub fused: bool,
    /// Scale < 1: a pre-process pass (point decimation, linearisation, normal displacement,
    /// de-interleave) writes the slices the AO pass reads. At scale 1 with de-interleaving the
    /// AO pass reads the engine's depth (and normals) at the slice texels itself and linearises
    /// in fp32 while filling its tile, as the fused kernel does: no pre-process pass, no slice
    /// image, no fp16 rounding of z ([`LayerPlan::direct`]).
    pub preprocess: bool,
    /// An upsample pass to full resolution (scale < 1).
    pub upsample: bool,
    /// This layer is blurred on its own before the combine (radius, threshold layer = itself).
    pub own_blur: Option<u32>,
    /// Reversed depth (the plan's m_DepthConvention; a specialization of its passes).
    pub reversed: bool,
    /// Orthographic projection (m_Projection; a specialization of its passes).
    pub ortho: bool,
    /// fp32 working precision (m_WorkingPrecision).
    pub fp32: bool,
    /// View z rounded to fp16 where AOFX 2.0 stores it (m_WorkingPrecision AOFX2_FP16): a
    /// specialization of the fused and direct AO passes and their classifications; the
    /// pre-processed slices are fp16 already.
    pub fp16_z: bool,
    /// The key of its images (what a Resize compares).
    pub images: LayerImages,
    /// The pre-processed slices' format (a scaled layer).
    pub slice_format: Option<vk::Format>,
    /// The pre-process pipeline and its groups (32x32 texels of the de-interleaved image).
    pub pre: Option<(PipelineKey, [u32; 2])>,
    /// The tile classification and its groups (one per tile).
    pub classify: (PipelineKey, [u32; 2]),
    /// The AO pass (dispatched over the tiles the classification listed).
    pub ao: PipelineKey,
    /// 32x32 tiles of the AO pass: (x, y, slices); the fused kernel has 1 slice.
    pub tile_grid: (u32, u32, u32),
}

impl LayerPlan {
    /// De-interleaved at scale 1: the slice AO pass reads the engine's images directly.
    pub fn direct(&self) -> bool {
        !self.fused && !self.preprocess
    }

    /// The tiles of the layer's classification (its group count).
    pub fn tile_count(&self) -> u64 {
        let (x, y, s) = self.tile_grid;
        x as u64 * y as u64 * s as u64
    }

    /// Where the tiled output pass's vkCmdDrawIndirect arguments sit in the tile buffer.
    pub fn tile_draw_offset(&self) -> u64 {
        16 + 8 * self.tile_count()
    }

    /// The tile buffer: the indirect arguments (4 u32), one list entry per tile, one flag per
    /// tile (zeroed every frame: the classification appends a tile when it sets the tile's flag
    /// first), then the tiled output's draw arguments (6 vertices, one instance a listed tile).
    pub fn tile_buffer_size(&self) -> u64 {
        self.tile_draw_offset() + 16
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

/// 32x32 tiles of a layer's AO pass.
fn tile_grid(fused: bool, g: &LayerGeom) -> (u32, u32, u32) {
    if fused {
        (g.full.0.div_ceil(32), g.full.1.div_ceil(32), 1)
    } else {
        (g.slice.0.div_ceil(32), g.slice.1.div_ceil(32), g.factor * g.factor)
    }
}

/// The whole frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub config: Config,
    pub layers: Vec<LayerPlan>,
    /// The combine pass (pow per layer, min) runs: more than one layer, or a blur follows.
    pub combine: bool,
    /// One blur of the combined image: (radius, index of the layer whose threshold it uses).
    pub combined_blur: Option<(u32, usize)>,
    /// The output pass applies this layer's pow (no combine ran); None: pow 1.
    pub output_pow_layer: Option<usize>,
    pub upsample_mode: UpsampleMode,
    /// The upsample pipeline (any layer upsamples).
    pub upsample: Option<PipelineKey>,
    /// The blurs in recording order: the layers' own, then the combined one. Blur i uses
    /// block buffer i.
    pub blurs: Vec<BlurPlan>,
    /// The combine pipeline.
    pub combine_key: Option<PipelineKey>,
    /// 16x16 blocks of a full-size blur.
    pub blur_blocks: (u32, u32),
    /// The output pass draws only the listed tiles (over a clear to 1): it reads the AO of one
    /// fused layer as that layer's AO pass wrote it (no combine, no blur, no upsample).
    pub tiled_output: bool,
    /// m_Technique GTAO: the one layer is the horizon pass (its AO pass is `kernels::gtao`, its
    /// classification depth only), whose output already holds intensity and power.
    pub gtao: bool,
    /// m_GtaoResolution HALF: the horizon pass and the denoiser on the half-resolution grid,
    /// then GTAO's upsample (`kernels::gtao_upsample`) writes the layer's AO image.
    pub gtao_half: bool,
}

impl Plan {
    pub fn new(config: &Config) -> Plan {
        let full = (config.width, config.height);
        // GTAO is one full-resolution layer: it shares HDAO's fused layer's images, tile
        // classification and tiled output, and HDAO's layers are not built.
        let active: Vec<(usize, LayerConfig)> = if config.gtao {
            vec![(0, LayerConfig { factor: 1, scale: 1.0, valleys: 8, taps: crate::settings::TapKind::Fixed, blur: None })]
        } else {
            config.active().map(|(i, l)| (i, *l)).collect()
        };
        // AMD's separateBlur (§3.3, its bug 4 fixed): blur each layer on its own when any two
        // active layers have different radii; otherwise blur once after the combine, with the
        // common radius and the first active layer's threshold.
        let separate = active.iter().any(|a| a.1.blur != active[0].1.blur);
        let normals = config.normals;
        let layers: Vec<LayerPlan> = active
            .iter()
            .map(|&(index, c)| {
                let geom = layer_geometry(full, c.scale, c.factor);
                let fused = c.scale == 1.0 && c.factor == 1;
                let preprocess = c.scale < 1.0;
                let mut l = LayerPlan {
                    index,
                    config: c,
                    geom,
                    fused,
                    preprocess,
                    upsample: geom.scaled != full,
                    own_blur: if separate { c.blur } else { None },
                    reversed: config.reversed,
                    ortho: config.ortho,
                    fp32: config.precision.fp32(),
                    fp16_z: config.precision.fp16_z(),
                    images: LayerImages { geom, fused, preprocess, normals, fp32: config.precision.fp32(), gtao: config.gtao },
                    slice_format: preprocess.then(|| slice_format(normals, config.precision.fp32())),
                    pre: None,
                    classify: (PipelineKey::new(KernelId::Classify, Vec::new()), [0, 0]),
                    ao: PipelineKey::new(KernelId::Fused, Vec::new()),
                    tile_grid: tile_grid(fused, &geom),
                };
                let (tx, ty, slices) = l.tile_grid;
                l.pre = preprocess.then(|| {
                    let groups = [(geom.slice.0 * geom.factor).div_ceil(32), (geom.slice.1 * geom.factor).div_ceil(32)];
                    (kernels::preprocess(&l, normals), groups)
                });
                // GTAO's early-out tests the undisplaced depth: so does its classification.
                let classify_normals = normals && !config.gtao;
                l.classify = (kernels::classify(&l, classify_normals), if fused { [tx, ty] } else { [tx * slices, ty] });
                l.ao = if config.gtao { kernels::gtao(&l, normals, config.gtao_half) } else { kernels::ao(&l, normals) };
                l
            })
            .collect();
        let combined_blur = if separate { None } else { active.first().and_then(|a| a.1.blur.map(|r| (r, a.0))) };
        let any_blur = combined_blur.is_some() || layers.iter().any(|l| l.own_blur.is_some());
        let combine = layers.len() > 1 || any_blur;
        let output_pow_layer = if combine || config.gtao { None } else { layers.first().map(|l| l.index) };
        let depth = (config.reversed, config.ortho);
        let blur = |target, radius, threshold_layer| BlurPlan {
            target,
            radius,
            threshold_layer,
            horizontal: kernels::blur(radius, true, depth),
            vertical: kernels::blur(radius, false, depth),
        };
        let mut blurs: Vec<BlurPlan> = layers
            .iter()
            .enumerate()
            .filter_map(|(i, l)| l.own_blur.map(|r| blur(BlurTarget::Layer(i), r, l.index)))
            .collect();
        blurs.extend(combined_blur.map(|(r, t)| blur(BlurTarget::Combined, r, t)));
        let mask = layers.iter().map(|l| 1u32 << l.index).sum();
        let tiled_output = matches!(layers.as_slice(), [l] if l.fused && !l.upsample && l.own_blur.is_none())
            && !combine
            && combined_blur.is_none();
        Plan {
            config: *config,
            upsample: layers.iter().any(|l| l.upsample).then(|| kernels::upsample(config.upsample, depth)),
            combine_key: combine.then(|| kernels::combine(mask)),
            blur_blocks: (config.width.div_ceil(16), config.height.div_ceil(16)),
            layers,
            combine,
            combined_blur,
            output_pow_layer,
            upsample_mode: config.upsample,
            blurs,
            tiled_output,
            gtao: config.gtao,
            gtao_half: config.gtao && config.gtao_half,
        }
    }

    /// Every pipeline the plan records, each once, in the order the frame first uses it.
    pub fn pipelines(&self) -> Vec<PipelineKey> {
        let mut v: Vec<PipelineKey> = Vec::new();
        let mut add = |k: &PipelineKey| {
            if !v.contains(k) {
                v.push(k.clone());
            }
        };
        for l in &self.layers {
            // GTAO's pre-filter is its classification.
            if !self.gtao {
                add(&l.classify.0);
            }
            if let Some((k, _)) = &l.pre {
                add(k);
            }
            add(&l.ao);
            if self.gtao {
                add(&kernels::gtao_bitmask(&l.ao));
                add(&kernels::gtao_viewz(l));
                add(&kernels::gtao_denoise(self.gtao_half));
                if self.gtao_half {
                    add(&kernels::gtao_upsample());
                }
            }
        }
        if let Some(k) = &self.upsample {
            add(k);
        }
        for b in &self.blurs {
            add(&b.horizontal);
            add(&b.vertical);
            add(&kernels::blur_flags());
            add(&kernels::blur_list());
        }
        if let Some(k) = &self.combine_key {
            add(k);
        }
        v
    }

    /// Which of the frame's 7 timed intervals (pre-process, AO, upsample, layer blurs, combine,
    /// combined blur, output) the plan runs.
    pub fn stages_run(&self) -> [bool; 7] {
        [
            self.gtao || self.layers.iter().any(|l| l.preprocess),
            true,
            self.upsample.is_some(),
            // GTAO's denoiser (and, at half resolution, its upsample after it) times as the
            // layer's blur.
            self.gtao || self.layers.iter().any(|l| l.own_blur.is_some()),
            self.combine,
            self.combined_blur.is_some(),
            true,
        ]
    }

    /// Bytes of a blur's block buffer: indirect arguments, block list, block flags.
    pub fn blur_list_size(&self) -> u64 {
        16 + 8 * self.blur_blocks.0 as u64 * self.blur_blocks.1 as u64
    }

    pub fn is_empty(&self) -> bool {
        self.layers.is_empty()
    }

    pub fn any_blur(&self) -> bool {
        self.combined_blur.is_some() || self.layers.iter().any(|l| l.own_blur.is_some())
    }

    pub fn random_taps(&self) -> bool {
        self.layers.iter().any(|l| l.config.taps.is_random())
    }

    /// The plan's decisions, one line each (verbose logging at AO_Resize).
    pub fn describe(&self) -> Vec<String> {
        let mut v = Vec::new();
        if self.layers.is_empty() {
            v.push("plan: every layer is off: AO_Render records nothing but the output of 1".into());
            return v;
        }
        if self.gtao {
            v.push(if self.gtao_half {
                "plan: GTAO at half resolution: the depth pre-filter (view z, 4 levels, the tile classification), the horizon pass on the pixels (2x, 2y) of the classified tiles, m_DenoisePasses denoiser passes on that grid, the depth-aware upsample, then the output".into()
            } else {
                "plan: GTAO: the depth pre-filter (view z, 4 levels, the tile classification), the horizon pass over the classified tiles, m_DenoisePasses denoiser passes, then the output".into()
            });
            v.push(format!("plan: {} dispatch(es) and the output draw per frame", self.dispatch_count()));
            return v;
        }
        for l in &self.layers {
            let c = &l.config;
            let how = if l.fused {
                "fused AO pass (linearised in the tile fill, no pre-process)".to_string()
            } else if l.direct() {
                format!("de-interleaved {f}x{f}: AO over {n} slices read from the engine's depth (no pre-process)", f = c.factor, n = c.factor * c.factor)
            } else {
                format!(
                    "pre-process to {}x{} in {} slice(s) of {}x{}, then AO over the slices",
                    l.geom.scaled.0, l.geom.scaled.1, c.factor * c.factor, l.geom.slice.0, l.geom.slice.1
                )
            };
            let up = if !l.upsample {
                ""
            } else if self.upsample_mode == crate::settings::UpsampleMode::Point {
                ", point upsample"
            } else {
                ", bilateral upsample"
            };
            let blur = l.own_blur.map(|r| format!(", its own blur of radius {r}")).unwrap_or_default();
            let taps = match c.taps {
                crate::settings::TapKind::Fixed => "fixed",
                crate::settings::TapKind::RandomCb => "random (storage buffer)",
                crate::settings::TapKind::RandomSrv => "random (texel buffer)",
            };
            v.push(format!("plan: layer {}: scale {}, {} valleys, {taps} taps: {how}{up}{blur}", l.index, c.scale, c.valleys));
        }
        v.push(match (self.combine, self.combined_blur) {
            (true, Some((r, t))) => format!("plan: combine (pow, min) of {} layer(s), then one blur of radius {r} with layer {t}'s threshold", self.layers.len()),
            (true, None) => format!("plan: combine (pow, min) of {} layer(s)", self.layers.len()),
            (false, _) => format!("plan: no combine; the output pass applies layer {}'s pow", self.output_pow_layer.unwrap_or(0)),
        });
        v.push(format!("plan: {} dispatch(es) and the output draw per frame", self.dispatch_count()));
        v
    }

    /// Dispatches AO_Render records for this plan (the tests count them): per layer the
    /// pre-process (scaled layers), the tile classification and the AO pass (indirect), the
    /// upsample and its own blur; then the combine and the combined blur. A blur is 4: the
    /// block flags, the block list, and its two directions (indirect).
    pub fn dispatch_count(&self) -> usize {
        let per_layer: usize = self
            .layers
            .iter()
            .map(|l| l.preprocess as usize + 2 + l.upsample as usize + 4 * l.own_blur.is_some() as usize)
            .sum();
        // GTAO: its pre-filter is its classification (one pass writes every level and the tile
        // list), plus the half-resolution upsample (its denoiser's passes are per frame, not
        // counted).
        let prefilter = if self.gtao { self.gtao_half as usize } else { 0 };
        per_layer + prefilter + self.combine as usize + 4 * self.combined_blur.is_some() as usize
    }
}

/// GTAO's depth pre-filter levels: full size, 1/2, 1/4, 1/8 (the horizon pass reads 3 coarser
/// ones as its steps leave the pixel; gtao.comp binds exactly these).
pub const GTAO_Z_LEVELS: u32 = 4;

/// The size of pre-filter level `level` of a width x height image.
pub fn gtao_level_size(width: u32, height: u32, level: u32) -> (u32, u32) {
    (width.div_ceil(1 << level).max(1), height.div_ceil(1 << level).max(1))
}

/// Where each pre-filter level starts in GTAO's z buffer (in floats; the levels follow each
/// other, row-major), and the floats of all of them.
pub fn gtao_level_offsets(width: u32, height: u32) -> ([u32; GTAO_Z_LEVELS as usize], u32) {
    let mut offsets = [0; GTAO_Z_LEVELS as usize];
    let mut at = 0;
    for (level, o) in offsets.iter_mut().enumerate() {
        *o = at;
        let (w, h) = gtao_level_size(width, height, level as u32);
        at += w * h;
    }
    (offsets, at)
}

/// Where each pre-filter level starts in GTAO's z buffer and its row width, in floats: what
/// every GTAO pass that reads or writes the levels is given (fixed by the size at Resize).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GtaoLevels {
    pub offset: [u32; GTAO_Z_LEVELS as usize],
    pub width: [u32; GTAO_Z_LEVELS as usize],
}

impl GtaoLevels {
    pub fn new(width: u32, height: u32) -> GtaoLevels {
        GtaoLevels { offset: gtao_level_offsets(width, height).0, width: [0, 1, 2, 3].map(|l| gtao_level_size(width, height, l).0) }
    }
}

/// The pixels GTAO's horizon pass and denoiser compute: every one, or (m_GtaoResolution HALF)
/// the grid of pixels (2x, 2y), which is pre-filter level 1.
pub fn gtao_grid(width: u32, height: u32, half: bool) -> (u32, u32) {
    if half {
        gtao_level_size(width, height, 1)
    } else {
        (width, height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::{TapKind, WorkingPrecision};

    fn layer(factor: u32, scale: f32, blur: Option<u32>) -> Option<LayerConfig> {
        Some(LayerConfig { factor, scale, valleys: 16, taps: TapKind::Fixed, blur })
    }

    fn config(layers: [Option<LayerConfig>; 3]) -> Config {
        Config { width: 1920, height: 1080, normals: false, layers, upsample: UpsampleMode::Point, reversed: false, ortho: false, precision: WorkingPrecision::AmdFp16, gtao: false, gtao_half: false }
    }

    #[test]
    fn geometry() {
        let g = layer_geometry((1920, 1080), 0.12, 1);
        assert_eq!(g.scaled, (230, 129)); // floor(230.4), floor(129.6)
        let g = layer_geometry((333, 197), 1.0, 8);
        assert_eq!((g.scaled, g.slice), ((333, 197), (42, 25)));
        let g = layer_geometry((3, 3), 0.01, 2);
        assert_eq!((g.scaled, g.slice), ((1, 1), (1, 1)));
        assert_eq!(source_texel(0, 230, 1920), 4);
        assert_eq!(source_texel(229, 230, 1920), 1915);
        assert_eq!(source_texel(5, 5, 5), 4); // padding clamps
        for p in 0..333 {
            assert_eq!(source_texel(p, 333, 333), p, "scale 1 is the identity");
        }
    }

    #[test]
    fn single_full_resolution_layer_is_one_fused_pass_plus_output() {
        let p = Plan::new(&config([layer(1, 1.0, None), None, None]));
        assert_eq!(p.layers.len(), 1);
        assert!(p.layers[0].fused && !p.layers[0].upsample);
        assert!(!p.combine && p.combined_blur.is_none());
        assert_eq!(p.output_pow_layer, Some(0));
        assert_eq!(p.dispatch_count(), 2, "classification and AO");
    }

    #[test]
    fn amd_setups() {
        // v1.0 multi-res {1, 0.25, 0.12}: one fused + two pre-processed scaled layers, combine.
        let p = Plan::new(&config([layer(1, 1.0, None), layer(1, 0.25, None), layer(1, 0.12, None)]));
        assert_eq!(p.layers.iter().map(|l| l.fused).collect::<Vec<_>>(), [true, false, false]);
        assert_eq!(p.layers.iter().map(|l| l.preprocess).collect::<Vec<_>>(), [false, true, true]);
        assert_eq!(p.layers.iter().map(|l| l.upsample).collect::<Vec<_>>(), [false, true, true]);
        assert!(p.combine && p.output_pow_layer.is_none());
        assert_eq!(p.dispatch_count(), 2 + 4 + 4 + 1);
        // v2.0 {full, 8x8 de-interleaved}: the 8x8 layer at scale 1 reads the engine's depth
        // in its slice AO pass (direct), no pre-process pass.
        let p = Plan::new(&config([layer(1, 1.0, None), layer(8, 1.0, None), None]));
        assert_eq!(p.layers.iter().map(|l| (l.fused, l.upsample)).collect::<Vec<_>>(), [(true, false), (false, false)]);
        assert_eq!(p.layers.iter().map(|l| (l.preprocess, l.direct())).collect::<Vec<_>>(), [(false, false), (false, true)]);
        assert_eq!(p.dispatch_count(), 2 + 2 + 1);
        // De-interleaved and scaled: pre-process, slice AO, upsample.
        let p = Plan::new(&config([layer(4, 0.5, None), None, None]));
        assert!(p.layers[0].preprocess && !p.layers[0].direct() && p.layers[0].upsample);
        assert_eq!(p.dispatch_count(), 4);
    }

    #[test]
    fn aofx2_precision_specializes_only_the_passes_that_linearise_into_positions() {
        let layers = [layer(1, 1.0, None), layer(4, 1.0, None), layer(2, 0.5, None)];
        let amd = Plan::new(&config(layers));
        let aofx2 = Plan::new(&Config { precision: WorkingPrecision::Aofx2Fp16, ..config(layers) });
        let has13 = |k: &PipelineKey| k.spec.contains(&(13, 1));
        assert!(amd.pipelines().iter().all(|k| !has13(k)), "mode 0 keeps its keys");
        // Fused and direct: the AO pass and its classification round z; the pre-processed layer
        // is AMD's (its slices are fp16 already), same pipelines, same slice format.
        assert_eq!(aofx2.layers.iter().map(|l| (has13(&l.ao), has13(&l.classify.0))).collect::<Vec<_>>(),
                   [(true, true), (true, true), (false, false)]);
        let (a, b) = (&aofx2.layers[2], &amd.layers[2]);
        assert_eq!((&a.pre, &a.classify, &a.ao, &a.images), (&b.pre, &b.classify, &b.ao, &b.images));
        assert_eq!(aofx2.layers[2].slice_format, Some(vk::Format::R16_SFLOAT));
    }

    #[test]
    fn blur_rule() {
        // Same radius everywhere: once after the combine, even for one layer.
        let p = Plan::new(&config([layer(1, 1.0, Some(4)), None, None]));
        assert_eq!(p.combined_blur, Some((4, 0)));
        assert!(p.combine && p.output_pow_layer.is_none());
        assert_eq!(p.dispatch_count(), 2 + 1 + 4);
        // Layer 0 off: the first active layer's threshold, never layer 0's (AMD's bug 4).
        let p = Plan::new(&config([None, layer(2, 1.0, Some(8)), layer(1, 0.5, Some(8))]));
        assert_eq!(p.combined_blur, Some((8, 1)));
        // Different radii: each layer with a radius on its own, no combined blur.
        let p = Plan::new(&config([layer(1, 1.0, Some(2)), layer(1, 0.5, None), layer(4, 1.0, Some(16))]));
        assert_eq!(p.combined_blur, None);
        assert_eq!(p.layers.iter().map(|l| l.own_blur).collect::<Vec<_>>(), [Some(2), None, Some(16)]);
        assert_eq!(p.dispatch_count(), (2 + 4) + (3 + 1) + (2 + 4) + 1);
        // Radius NONE everywhere: no blur pass at all.
        let p = Plan::new(&config([layer(1, 1.0, None), layer(1, 0.5, None), None]));
        assert!(!p.any_blur());
    }

    #[test]
    fn gtao_is_one_pass_and_builds_nothing_of_hdao() {
        let mut c = config([layer(1, 0.5, Some(4)), layer(2, 1.0, None), None]);
        c.gtao = true;
        c.normals = true;
        let p = Plan::new(&c);
        assert!(p.gtao && p.layers.len() == 1 && p.layers[0].fused && p.tiled_output);
        assert_eq!(p.dispatch_count(), 2, "the pre-filter (which classifies) and GTAO");
        assert!(p.layers[0].images.gtao, "GTAO's buffers belong to its layer");
        assert_eq!(p.output_pow_layer, None, "GTAO applies its own power");
        let kinds: Vec<KernelId> = p.pipelines().iter().map(|k| k.kernel).collect();
        // The horizon pass twice: the classic horizons and the bitmask (a frame's m_Thickness
        // picks one), specialization constant 2 the only difference.
        assert_eq!(kinds, [KernelId::Gtao, KernelId::Gtao, KernelId::GtaoViewZ, KernelId::GtaoDenoise]);
        let (classic, bitmask) = (&p.pipelines()[0], &p.pipelines()[1]);
        assert!(!classic.spec.iter().any(|s| s.0 == 2) && bitmask.spec.contains(&(2, 1)));
        assert_eq!(bitmask.spec.iter().filter(|s| s.0 != 2).collect::<Vec<_>>(), classic.spec.iter().collect::<Vec<_>>());
        assert!(!p.gtao_half && !p.stages_run()[2] && p.stages_run()[3], "full resolution: the denoiser times as the blur");
        // Half resolution: the horizon pass and the denoiser on the grid (their specialization
        // and 16x16 groups), then the upsample, timed with the denoiser (the frame's intervals
        // only move forward, and the denoiser's is after the upsample stage's).
        let half = Plan::new(&Config { gtao_half: true, ..c });
        assert!(half.gtao_half && half.tiled_output && !half.stages_run()[2] && half.stages_run()[3]);
        assert_eq!(half.dispatch_count(), 2 + 1, "and the upsample");
        let keys = half.pipelines();
        let kinds: Vec<KernelId> = keys.iter().map(|k| k.kernel).collect();
        assert_eq!(kinds, [KernelId::Gtao, KernelId::Gtao, KernelId::GtaoViewZ, KernelId::GtaoDenoise, KernelId::GtaoUpsample]);
        assert!(keys[0].spec.ends_with(&[(14, 1), (15, 16), (16, 16)]) && keys[3].spec == [(14, 1), (15, 16), (16, 16)]);
        assert!(p.pipelines().iter().all(|k| !k.spec.iter().any(|s| s.0 >= 14)), "full resolution keeps its keys");
        // HDAO's plan never holds a GTAO kernel or buffer: a technique that is off costs nothing.
        c.gtao = false;
        let h = Plan::new(&c);
        let gtao_kernels = [KernelId::Gtao, KernelId::GtaoViewZ, KernelId::GtaoDenoise, KernelId::GtaoUpsample];
        assert!(!Plan::new(&Config { gtao_half: true, ..c }).gtao_half, "HDAO takes no GTAO grid");
        assert!(!h.pipelines().iter().any(|k| gtao_kernels.contains(&k.kernel)));
        assert!(h.layers.iter().all(|l| !l.images.gtao));
    }

    #[test]
    fn all_layers_off_is_empty() {
        let p = Plan::new(&config([None, None, None]));
        assert!(p.is_empty() && !p.combine && p.dispatch_count() == 0);
    }
}
