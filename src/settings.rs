//! The desc's value fields, validated into plain Rust (`Settings`), and the one source of
//! defaults (`default_desc`). Everything after this module trusts its input.

use crate::error::{AoError, AoResult};
use crate::ffi::desc::*;
use crate::hdao::{Camera, CameraConstants, FovMode, LayerParams, NormalDecode, NormalSpace};
use ash::vk;

/// AMD's AOFX_Desc constructor's defaults (`hdao-reference.md` §1.3), all three layers on, so
/// an engine that fills a default desc gets what AMD's DLL gave it (AMD's sample application
/// then turns layers 1 and 2 off; quirk 15: the README gives the line). One decision of ours,
/// documented in the README: AMD's constructor leaves the camera unset; here it is AMD's sample
/// camera (FOV pi/4, near 0.1, far 1000; aspect 16/9), so a default desc renders.
pub fn default_desc() -> AO_DESC {
    AO_DESC {
        m_pInstance: vk::Instance::null(),
        m_pPhysicalDevice: vk::PhysicalDevice::null(),
        m_pDevice: vk::Device::null(),
        m_pQueue: vk::Queue::null(),
        m_QueueFamilyIndex: 0,
        m_pfnGetInstanceProcAddr: None,
        m_pPipelineCache: vk::PipelineCache::null(),
        m_pDeviceContext: vk::CommandBuffer::null(),
        m_pSrvDepth: vk::ImageView::null(),
        m_SrvDepthLayout: vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL,
        m_pSrvNormal: vk::ImageView::null(),
        m_SrvNormalLayout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        m_pRtvOutputAO: vk::ImageView::null(),
        m_RtvOutputFormat: vk::Format::R8G8B8A8_UNORM,
        m_pRtvOutputImage: vk::Image::null(),
        m_RtvOutputLayoutBefore: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        m_RtvOutputLayoutAfter: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        m_pOutputBlendState: std::ptr::null(),
        m_SrvSize: AO_UINT2 { x: 0, y: 0 },
        m_Camera: AO_CAMERA {
            m_Fov: std::f32::consts::FRAC_PI_4,
            m_Aspect: 16.0 / 9.0,
            m_NearPlane: 0.1,
            m_FarPlane: 1000.0,
        },
        m_NormalOption: AO_NORMAL_OPTION::AO_NORMAL_OPTION_NONE as u32,
        m_NormalDecode: AO_NORMAL_DECODE::AO_NORMAL_DECODE_AMD as u32,
        m_FovMode: AO_FOV_MODE::AO_FOV_MODE_AMD as u32,
        m_DepthConvention: AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_STANDARD as u32,
        m_Projection: AO_PROJECTION::AO_PROJECTION_PERSPECTIVE as u32,
        m_WorkingPrecision: AO_WORKING_PRECISION::AO_WORKING_PRECISION_AMD_FP16 as u32,
        m_UpsampleMode: AO_UPSAMPLE_MODE::AO_UPSAMPLE_MODE_POINT as u32,
        m_OutputChannelsFlag: 0xF,
        m_EnableVerboseLogging: false,
        m_EnableCapture: false,
        m_LayerProcess: [AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_NONE as i32; 3],
        m_SampleCount: [AO_SAMPLE_COUNT::AO_SAMPLE_COUNT_LOW as u32; 3],
        m_TapType: [AO_TAP_TYPE::AO_TAP_TYPE_FIXED as u32; 3],
        m_RejectRadius: [0.8; 3],
        m_AcceptRadius: [0.003; 3],
        m_RecipFadeOutDist: [6.0; 3],
        m_LinearIntensity: [0.6; 3],
        m_NormalScale: [0.1; 3],
        m_ViewDistanceDiscard: [100.0; 3],
        m_ViewDistanceFade: [99.0; 3],
        m_PowIntensity: [1.0; 3],
        m_BilateralBlurRadius: [AO_BILATERAL_BLUR_RADIUS::AO_BILATERAL_BLUR_RADIUS_NONE as i32; 3],
        m_MultiResLayerScale: [1.0, 0.5, 0.25],
        m_DepthUpsampleThreshold: [0.05; 3],
        m_Technique: AO_TECHNIQUE::AO_TECHNIQUE_HDAO as u32,
        m_WorldRadius: 0.8,
        m_Thickness: 0.0,
        m_SliceCount: 2,
        m_StepsPerSlice: 8,
        m_FalloffRange: 0.0,
        m_GtaoIntensity: 1.0,
        m_GtaoPower: 1.0,
        m_FrameIndex: 0,
        m_DenoisePasses: 2,
        m_SrvDepthExtent: AO_UINT2 { x: 0, y: 0 },
        m_RtvOutputExtent: AO_UINT2 { x: 0, y: 0 },
        m_HostNormalFloats: 4,
        m_NormalSpace: AO_NORMAL_SPACE::AO_NORMAL_SPACE_LEFT_HANDED_Z_FORWARD as u32,
        m_ImageYDirection: AO_IMAGE_Y::AO_IMAGE_Y_TOP_DOWN as u32,
        m_ProjectionCenter: AO_FLOAT2 { x: 0.0, y: 0.0 },
        m_GtaoResolution: AO_GTAO_RESOLUTION::AO_GTAO_RESOLUTION_AUTO as u32,
        m_pOpaque: std::ptr::null_mut(),
    }
}

/// The f32 fields in view units, by name as the desc's text form (`serialize.rs`) writes them
/// (a `[]` suffix: every layer). `m_Camera.m_Fov` is one of them only for an orthographic
/// projection (there it is the view height); every other f32 field is a ratio, an angle, an
/// exponent or a count. tests/projection.rs checks this list against the header's fields.
pub const LENGTH_FIELDS: &[&str] = &[
    "m_Camera.m_NearPlane",
    "m_Camera.m_FarPlane",
    "m_RejectRadius[]",
    "m_AcceptRadius[]",
    "m_NormalScale[]",
    "m_ViewDistanceDiscard[]",
    "m_ViewDistanceFade[]",
    "m_DepthUpsampleThreshold[]",
    "m_WorldRadius",
    "m_Thickness",
];

/// The f32 fields in 1 / view units.
pub const RECIPROCAL_LENGTH_FIELDS: &[&str] = &["m_RecipFadeOutDist[]"];

/// AO_ScaleLengths: every view-unit field of both techniques times `factor`, the reciprocal
/// ones divided by it. All or nothing: a factor that is not finite and > 0, or one that would
/// take a finite field to an infinity or a non-zero one to zero, changes nothing.
pub fn scale_lengths(d: &mut AO_DESC, factor: f32) -> AoResult<()> {
    if !(factor.is_finite() && factor > 0.0) {
        return Err(AoError::invalid_argument(format!("the factor must be finite and > 0 (got {factor})")));
    }
    let ortho = d.m_Projection == AO_PROJECTION::AO_PROJECTION_ORTHOGRAPHIC as u32;
    // Multiply (up) or divide (down): a division by the factor rounds once, as the engine's
    // own value in the new unit would.
    let (up, down) = (false, true);
    let AO_DESC {
        m_Camera: c,
        m_RejectRadius,
        m_AcceptRadius,
        m_NormalScale,
        m_ViewDistanceDiscard,
        m_ViewDistanceFade,
        m_DepthUpsampleThreshold,
        m_RecipFadeOutDist,
        m_WorldRadius,
        m_Thickness,
        ..
    } = d;
    let mut fields: Vec<(&str, &mut f32, bool)> = vec![
        ("m_Camera.m_NearPlane", &mut c.m_NearPlane, up),
        ("m_Camera.m_FarPlane", &mut c.m_FarPlane, up), // +INFINITY stays infinite
        ("m_WorldRadius", m_WorldRadius, up),
        ("m_Thickness", m_Thickness, up),
    ];
    if ortho {
        fields.push(("m_Camera.m_Fov", &mut c.m_Fov, up));
    }
    let layered: [(&str, &mut [f32; AO_LAYER_COUNT], bool); 7] = [
        ("m_RejectRadius", m_RejectRadius, up),
        ("m_AcceptRadius", m_AcceptRadius, up),
        ("m_NormalScale", m_NormalScale, up),
        ("m_ViewDistanceDiscard", m_ViewDistanceDiscard, up),
        ("m_ViewDistanceFade", m_ViewDistanceFade, up),
        ("m_DepthUpsampleThreshold", m_DepthUpsampleThreshold, up),
        ("m_RecipFadeOutDist", m_RecipFadeOutDist, down),
    ];
    for (name, values, by) in layered {
        fields.extend(values.iter_mut().map(|v| (name, v, by)));
    }
    // Checked before anything is written.
    let scaled = |v: f32, divide: bool| if divide { v / factor } else { v * factor };
    for (name, v, divide) in &fields {
        let x = scaled(**v, *divide);
        if (v.is_finite() && !x.is_finite()) || (**v != 0.0 && x == 0.0) {
            return Err(AoError::invalid_argument(format!("the factor {factor} takes {name} ({v}) out of f32's range")));
        }
    }
    for (_, v, divide) in fields {
        *v = scaled(*v, divide);
    }
    Ok(())
}

/// Layer 0's kernel parameters at the defaults above, with `valleys` pairs (the calibration's
/// frame and the benchmarks' and tests' baseline).
pub fn default_layer_params(valleys: usize) -> LayerParams {
    let d = default_desc();
    LayerParams {
        valleys,
        reject_radius: d.m_RejectRadius[0],
        accept_radius: d.m_AcceptRadius[0],
        recip_fade_out_dist: d.m_RecipFadeOutDist[0],
        linear_intensity: d.m_LinearIntensity[0],
        normal_scale: d.m_NormalScale[0],
        view_distance_fade: d.m_ViewDistanceFade[0],
        view_distance_discard: d.m_ViewDistanceDiscard[0],
        pow_intensity: d.m_PowIntensity[0],
    }
}

/// Tap pattern of a layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TapKind {
    Fixed,
    /// AMD's RANDOM_CB: the pattern in a storage buffer (32 KiB of int4 exceeds the guaranteed
    /// uniform range, so not a uniform buffer).
    RandomCb,
    /// AMD's RANDOM_SRV: the pattern in an R8G8_SINT texel buffer.
    RandomSrv,
}

impl TapKind {
    pub fn is_random(self) -> bool {
        self != TapKind::Fixed
    }
}

/// How scaled layers reach full resolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpsampleMode {
    /// AMD's point upsample (faithful, the default).
    Point,
    /// Depth-aware bilateral over the 2x2 bilinear footprint (m_DepthUpsampleThreshold).
    Bilateral,
}

/// The AO passes' working precision (m_WorkingPrecision).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkingPrecision {
    /// AMD's: fp16 xy and fp32 z in the tile; fp16 pre-processed slices.
    AmdFp16,
    /// fp32 z, xy rebuilt per tap; fp32 slices.
    Fp32,
    /// AOFX 2.0's: AmdFp16 with view z rounded to fp16 in every path.
    Aofx2Fp16,
}

impl WorkingPrecision {
    /// fp32 tiles and slices.
    pub fn fp32(self) -> bool {
        self == WorkingPrecision::Fp32
    }

    /// View z (and with normals the displaced position) rounded to fp16 where AOFX 2.0 stores it.
    pub fn fp16_z(self) -> bool {
        self == WorkingPrecision::Aofx2Fp16
    }
}

/// What AO_Resize builds for one active layer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerConfig {
    /// De-interleave factor 1, 2, 4 or 8.
    pub factor: u32,
    pub scale: f32,
    pub valleys: usize,
    pub taps: TapKind,
    /// Bilateral blur radius 2, 4, 8 or 16; None = off.
    pub blur: Option<u32>,
}

/// What AO_Resize builds: a change in any of these needs a new Resize.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    pub width: u32,
    pub height: u32,
    pub normals: bool,
    pub layers: [Option<LayerConfig>; AO_LAYER_COUNT],
    pub upsample: UpsampleMode,
    /// Reversed depth (m_DepthConvention): a specialization of every pass that reads depth.
    pub reversed: bool,
    /// Orthographic projection (m_Projection): also a specialization of those passes.
    pub ortho: bool,
    /// m_WorkingPrecision: a specialization of the AO passes (and the slices' format).
    pub precision: WorkingPrecision,
    /// m_Technique GTAO: the plan is the horizon pass instead of HDAO's layers.
    pub gtao: bool,
    /// m_GtaoResolution HALF (GTAO only): the horizon pass and the denoiser on the grid of
    /// pixels (2x, 2y), then an upsample.
    pub gtao_half: bool,
}

impl Config {
    pub fn active(&self) -> impl Iterator<Item = (usize, &LayerConfig)> {
        self.layers.iter().enumerate().filter_map(|(i, l)| l.as_ref().map(|l| (i, l)))
    }
}

/// The per-frame values, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub config: Config,
    pub camera: Camera,
    pub fov_mode: FovMode,
    pub decode: NormalDecode,
    /// m_NormalSpace: a right-handed normal's z is negated after the decode.
    pub normal_space: NormalSpace,
    /// m_ImageYDirection BOTTOM_UP: row 0 is the bottom of the view.
    pub rows_bottom_up: bool,
    /// m_ProjectionCenter: where the view axis meets the image (NDC of its rows).
    pub center: [f32; 2],
    /// Colour write mask, 1..=15 (0 in the desc became 15).
    pub channel_mask: u32,
    /// Kernel parameters per layer (meaningful for the active ones).
    pub layers: [LayerParams; AO_LAYER_COUNT],
    /// m_DepthUpsampleThreshold per layer: the blur's (and the bilateral upsample's) cutoff.
    pub thresholds: [f32; AO_LAYER_COUNT],
    pub verbose: bool,
    /// m_EnableCapture: this frame's inputs and output are written to files (src/capture.rs).
    pub capture: bool,
    /// GTAO's per-frame values (validated and used with m_Technique GTAO only; HDAO ignores
    /// the fields, so a desc that predates them keeps working: all zero then).
    pub gtao: GtaoParams,
    /// m_HostNormalFloats: 3 or 4 floats a pixel in the host path's normals.
    pub host_normal_floats: usize,
}

/// m_GtaoResolution AUTO is HALF from this many pixels (480x270) up: from there on the default
/// at full resolution costs more GPU time than the XeGTAO-style High of the benchmarks (1.07x at
/// 480x270, 1.36x at 640x360 on llvmpipe) and at half resolution about half of it
/// (docs/quality.md, GTAO). Below, the grid would be too coarse for its thin features.
pub const GTAO_AUTO_HALF_PIXELS: u64 = 480 * 270;

/// GTAO's desc fields, validated (`AO_DESC` documents each).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GtaoParams {
    pub radius: f32,
    pub thickness: f32,
    pub slices: u32,
    pub steps: u32,
    pub falloff: f32,
    pub intensity: f32,
    pub power: f32,
    pub frame: u32,
    /// Denoiser passes, 0..=3.
    pub denoise: u32,
    /// m_GtaoResolution (a Resize-time value: `Config::gtao_half` is what the plan uses).
    pub resolution: GtaoResolution,
}

/// m_GtaoResolution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GtaoResolution {
    Full,
    Half,
    /// Half from `GTAO_AUTO_HALF_PIXELS` up.
    #[default]
    Auto,
}

impl GtaoResolution {
    pub const ALL: [GtaoResolution; 3] = [GtaoResolution::Full, GtaoResolution::Half, GtaoResolution::Auto];

    /// The half-resolution grid at this size.
    pub fn half(self, width: u32, height: u32) -> bool {
        match self {
            GtaoResolution::Full => false,
            GtaoResolution::Half => true,
            GtaoResolution::Auto => width as u64 * height as u64 >= GTAO_AUTO_HALF_PIXELS,
        }
    }

    /// The desc's value (AO_GTAO_RESOLUTION).
    pub fn raw(self) -> u32 {
        self as u32
    }
}

impl GtaoParams {
    pub fn from_desc(desc: &AO_DESC) -> AoResult<GtaoParams> {
        let slices = desc.m_SliceCount;
        if !(1..=16).contains(&slices) {
            return Err(AoError::invalid_argument(format!("m_SliceCount {slices} must be in 1..=16")));
        }
        let steps = desc.m_StepsPerSlice;
        if !(1..=32).contains(&steps) {
            return Err(AoError::invalid_argument(format!("m_StepsPerSlice {steps} must be in 1..=32")));
        }
        let denoise = desc.m_DenoisePasses;
        if denoise > 3 {
            return Err(AoError::invalid_argument(format!("m_DenoisePasses {denoise} must be in 0..=3")));
        }
        let falloff = non_negative("m_FalloffRange", desc.m_FalloffRange)?;
        if falloff > 1.0 {
            return Err(AoError::invalid_argument(format!("m_FalloffRange {falloff} must be in [0, 1]")));
        }
        Ok(GtaoParams {
            radius: positive("m_WorldRadius", desc.m_WorldRadius)?,
            thickness: non_negative("m_Thickness", desc.m_Thickness)?,
            slices,
            steps,
            falloff,
            intensity: non_negative("m_GtaoIntensity", desc.m_GtaoIntensity)?,
            power: positive("m_GtaoPower", desc.m_GtaoPower)?,
            frame: desc.m_FrameIndex,
            denoise,
            resolution: choose("m_GtaoResolution", "AO_GTAO_RESOLUTION", desc.m_GtaoResolution, &GtaoResolution::ALL)?,
        })
    }
}

/// A field of one layer's array, named only when a message needs it: `layer` runs every frame,
/// and formatting its ten names each time was a fifth of AO_Render's CPU time.
struct Indexed(&'static str, usize);

impl std::fmt::Display for Indexed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}[{}]", self.0, self.1)
    }
}

fn finite(name: impl std::fmt::Display, v: f32) -> AoResult<f32> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(AoError::invalid_argument(format!("{name} is not finite ({v})")))
    }
}

/// The value an enum field `v` of the C struct stands for: `options[v]`, the options in the C
/// enum `kind`'s order.
fn choose<T: Copy>(field: &str, kind: &str, v: u32, options: &[T]) -> AoResult<T> {
    usize::try_from(v)
        .ok()
        .and_then(|i| options.get(i).copied())
        .ok_or_else(|| AoError::invalid_argument(format!("{field} {v} is not an {kind}")))
}

fn positive(name: impl std::fmt::Display, v: f32) -> AoResult<f32> {
    finite(&name, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(AoError::invalid_argument(format!("{name} must be > 0 (got {v})")))
    }
}

fn non_negative(name: impl std::fmt::Display, v: f32) -> AoResult<f32> {
    finite(&name, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(AoError::invalid_argument(format!("{name} must be >= 0 (got {v})")))
    }
}

/// Validates layer `i`: its config (None when off) and its parameters.
fn layer(desc: &AO_DESC, i: usize) -> AoResult<(Option<LayerConfig>, LayerParams, f32)> {
    let factor = match desc.m_LayerProcess[i] {
        -1 => None,
        f @ 0..=3 => Some(1u32 << f),
        v => return Err(AoError::invalid_argument(format!("m_LayerProcess[{i}] {v:#x} is not an AO_LAYER_PROCESS"))),
    };
    let valleys = match desc.m_SampleCount[i] {
        v @ 0..=3 => crate::hdao::valley_count(v),
        v => return Err(AoError::invalid_argument(format!("m_SampleCount[{i}] {v} is not an AO_SAMPLE_COUNT"))),
    };
    let taps = match desc.m_TapType[i] {
        0 => TapKind::Fixed,
        1 => TapKind::RandomCb,
        2 => TapKind::RandomSrv,
        v => return Err(AoError::invalid_argument(format!("m_TapType[{i}] {v} is not an AO_TAP_TYPE"))),
    };
    let blur = match desc.m_BilateralBlurRadius[i] {
        -1 => None,
        r @ 0..=3 => Some(2u32 << r),
        v => {
            return Err(AoError::invalid_argument(format!(
                "m_BilateralBlurRadius[{i}] {v} is not an AO_BILATERAL_BLUR_RADIUS"
            )))
        }
    };
    let scale = positive(Indexed("m_MultiResLayerScale", i), desc.m_MultiResLayerScale[i])?;
    if scale > 1.0 {
        return Err(AoError::invalid_argument(format!("m_MultiResLayerScale[{i}] {scale} must be in (0, 1]")));
    }
    let threshold = non_negative(Indexed("m_DepthUpsampleThreshold", i), desc.m_DepthUpsampleThreshold[i])?;
    let discard = positive(Indexed("m_ViewDistanceDiscard", i), desc.m_ViewDistanceDiscard[i])?;
    let fade = non_negative(Indexed("m_ViewDistanceFade", i), desc.m_ViewDistanceFade[i])?;
    if fade >= discard {
        return Err(AoError::invalid_argument(format!(
            "m_ViewDistanceFade[{i}] ({fade}) must be < m_ViewDistanceDiscard[{i}] ({discard})"
        )));
    }
    let params = LayerParams {
        valleys,
        reject_radius: positive(Indexed("m_RejectRadius", i), desc.m_RejectRadius[i])?,
        accept_radius: non_negative(Indexed("m_AcceptRadius", i), desc.m_AcceptRadius[i])?,
        recip_fade_out_dist: positive(Indexed("m_RecipFadeOutDist", i), desc.m_RecipFadeOutDist[i])?,
        linear_intensity: non_negative(Indexed("m_LinearIntensity", i), desc.m_LinearIntensity[i])?,
        normal_scale: non_negative(Indexed("m_NormalScale", i), desc.m_NormalScale[i])?,
        view_distance_fade: fade,
        view_distance_discard: discard,
        pow_intensity: positive(Indexed("m_PowIntensity", i), desc.m_PowIntensity[i])?,
    };
    let config = factor.map(|factor| LayerConfig { factor, scale, valleys, taps, blur });
    Ok((config, params, threshold))
}

/// The extents the engine gave for its images (m_SrvDepthExtent, m_RtvOutputExtent) must be
/// m_SrvSize: the passes are sized from m_SrvSize alone.
fn check_extents(desc: &AO_DESC) -> AoResult<()> {
    let size = desc.m_SrvSize;
    for (name, e) in [("m_SrvDepthExtent", desc.m_SrvDepthExtent), ("m_RtvOutputExtent", desc.m_RtvOutputExtent)] {
        if (e.x, e.y) != (0, 0) && (e.x, e.y) != (size.x, size.y) {
            return Err(AoError::invalid_argument(format!(
                "{name} is {}x{} but m_SrvSize is {}x{}: the images must be m_SrvSize (or leave {name} 0x0 to skip the check)",
                e.x, e.y, size.x, size.y
            )));
        }
    }
    Ok(())
}

impl Settings {
    /// Validates every value field of the desc (no handles). Errors name the field. The
    /// parameters of a layer that is off are validated too (AO_ChangeLowResolution may turn it
    /// on with them).
    pub fn from_desc(desc: &AO_DESC) -> AoResult<Settings> {
        let (w, h) = (desc.m_SrvSize.x, desc.m_SrvSize.y);
        if w == 0 || h == 0 {
            return Err(AoError::invalid_argument(format!("m_SrvSize is {w}x{h}; both must be > 0")));
        }
        check_extents(desc)?;
        let host_normal_floats = match desc.m_HostNormalFloats {
            0 | 4 => 4,
            3 => 3,
            v => return Err(AoError::invalid_argument(format!("m_HostNormalFloats is {v}; it must be 3 or 4 (0 reads as 4)"))),
        };

        let cam = &desc.m_Camera;
        let precision = match desc.m_WorkingPrecision {
            0 => WorkingPrecision::AmdFp16,
            1 => WorkingPrecision::Fp32,
            2 => WorkingPrecision::Aofx2Fp16,
            v => return Err(AoError::invalid_argument(format!("m_WorkingPrecision {v} is not an AO_WORKING_PRECISION"))),
        };
        let ortho = match desc.m_Projection {
            0 => false,
            1 => true,
            v => return Err(AoError::invalid_argument(format!("m_Projection {v} is not an AO_PROJECTION"))),
        };
        let fov = positive("m_Camera.m_Fov", cam.m_Fov)?;
        if !ortho && fov >= std::f32::consts::PI {
            return Err(AoError::invalid_argument(format!("m_Camera.m_Fov is {fov} rad; must be < pi")));
        }
        let aspect = positive("m_Camera.m_Aspect", cam.m_Aspect)?;
        let near = positive("m_Camera.m_NearPlane", cam.m_NearPlane)?;
        // +INFINITY: an infinite projection (Q = 1); not for an orthographic one.
        let far = if cam.m_FarPlane == f32::INFINITY && !ortho {
            f32::INFINITY
        } else {
            positive("m_Camera.m_FarPlane", cam.m_FarPlane)?
        };
        if far <= near {
            return Err(AoError::invalid_argument(format!(
                "m_Camera.m_FarPlane ({far}) must be > m_NearPlane ({near})"
            )));
        }
        let reversed = choose("m_DepthConvention", "AO_DEPTH_CONVENTION", desc.m_DepthConvention, &[false, true])?;
        let fov_mode = choose("m_FovMode", "AO_FOV_MODE", desc.m_FovMode, &[FovMode::Amd, FovMode::Exact])?;
        if !ortho && fov_mode == FovMode::Amd && fov * 0.5 * aspect >= std::f32::consts::FRAC_PI_2 {
            return Err(AoError::invalid_argument(format!(
                "AMD's tan(m_Fov * 0.5 * m_Aspect) is undefined for fov {fov} and aspect {aspect}; use AO_FOV_MODE_EXACT"
            )));
        }

        let normals = choose("m_NormalOption", "AO_NORMAL_OPTION", desc.m_NormalOption, &[false, true])?;
        let decode = choose(
            "m_NormalDecode",
            "AO_NORMAL_DECODE",
            desc.m_NormalDecode,
            &[NormalDecode::Amd, NormalDecode::Unorm, NormalDecode::Signed],
        )?;
        let normal_space = choose(
            "m_NormalSpace",
            "AO_NORMAL_SPACE",
            desc.m_NormalSpace,
            &[NormalSpace::LeftHanded, NormalSpace::RightHanded],
        )?;
        let rows_bottom_up = choose("m_ImageYDirection", "AO_IMAGE_Y", desc.m_ImageYDirection, &[false, true])?;
        let c = desc.m_ProjectionCenter;
        if !(c.x.is_finite() && c.y.is_finite() && c.x.abs() <= 4.0 && c.y.abs() <= 4.0) {
            return Err(AoError::invalid_argument(format!(
                "m_ProjectionCenter ({}, {}) must be finite and within [-4, 4] (NDC of the image)",
                c.x, c.y
            )));
        }
        let upsample = choose(
            "m_UpsampleMode",
            "AO_UPSAMPLE_MODE",
            desc.m_UpsampleMode,
            &[UpsampleMode::Point, UpsampleMode::Bilateral],
        )?;
        let channel_mask = match desc.m_OutputChannelsFlag {
            0 => 0xF,
            m @ 1..=15 => m,
            m => {
                return Err(AoError::invalid_argument(format!(
                    "m_OutputChannelsFlag {m:#x} has bits above R|G|B|A (0xF)"
                )))
            }
        };
        let gtao = choose("m_Technique", "AO_TECHNIQUE", desc.m_Technique, &[false, true])?;
        let gtao_params = if gtao { GtaoParams::from_desc(desc)? } else { GtaoParams::default() };
        let gtao_half = gtao && gtao_params.resolution.half(w, h);
        let mut layers = [None; AO_LAYER_COUNT];
        let mut params = [crate::hdao::LayerParams {
            valleys: 8,
            reject_radius: 0.0,
            accept_radius: 0.0,
            recip_fade_out_dist: 0.0,
            linear_intensity: 0.0,
            normal_scale: 0.0,
            view_distance_fade: 0.0,
            view_distance_discard: 0.0,
            pow_intensity: 1.0,
        }; AO_LAYER_COUNT];
        let mut thresholds = [0.0; AO_LAYER_COUNT];
        for i in 0..AO_LAYER_COUNT {
            let (c, p, t) = layer(desc, i)?;
            layers[i] = c;
            params[i] = p;
            thresholds[i] = t;
        }
        Ok(Settings {
            config: Config { width: w, height: h, normals, layers, upsample, reversed, ortho, precision, gtao, gtao_half },
            camera: Camera { fov, aspect, near, far },
            fov_mode,
            decode,
            normal_space,
            rows_bottom_up,
            center: [c.x, c.y],
            channel_mask,
            layers: params,
            thresholds,
            verbose: desc.m_EnableVerboseLogging,
            capture: desc.m_EnableCapture,
            gtao: gtao_params,
            host_normal_floats,
        })
    }
}

impl Settings {
    /// The camera constants every pass that reads depth receives.
    pub fn camera_constants(&self) -> CameraConstants {
        CameraConstants::with_projection(&self.camera, self.fov_mode, self.config.reversed, self.config.ortho)
            .with_rows_bottom_up(self.rows_bottom_up)
            .with_center(self.center)
    }

    /// The shaders' `normal_decode` word: the decode and the normal space's z flip.
    pub fn normal_decode_word(&self) -> u32 {
        self.normal_space.decode_word(self.decode)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sized() -> AO_DESC {
        let mut d = default_desc();
        d.m_SrvSize = AO_UINT2 { x: 64, y: 32 };
        d
    }

    #[test]
    fn default_desc_validates() {
        let s = Settings::from_desc(&sized()).expect("defaults are valid");
        let l0 = s.config.layers[0].expect("layer 0 on");
        assert_eq!((l0.valleys, l0.factor, l0.scale, l0.taps, l0.blur), (8, 1, 1.0, TapKind::Fixed, None));
        // AMD's constructor: all three layers, at scales 1, 0.5 and 0.25, none de-interleaved.
        let scales = s.config.layers.map(|l| l.map(|l| (l.factor, l.scale)));
        assert_eq!(scales, [Some((1, 1.0)), Some((1, 0.5)), Some((1, 0.25))]);
        assert!(!s.config.normals);
        assert_eq!(s.channel_mask, 0xF);
        assert_eq!(s.layers[0].reject_radius, 0.8);
        assert!(!s.config.gtao, "HDAO is the default technique");
        let mut d = sized();
        d.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_GTAO as u32;
        d.m_FrameIndex = u32::MAX;
        let s = Settings::from_desc(&d).expect("GTAO defaults are valid");
        assert!(s.config.gtao && s.gtao.frame == u32::MAX);
        // m_GtaoResolution AUTO (the default): half resolution from 480x270 pixels up.
        assert_eq!(s.gtao.resolution, GtaoResolution::Auto);
        for (size, res, half) in [
            ((480, 270), GtaoResolution::Auto, true),
            ((479, 270), GtaoResolution::Auto, false),
            ((360, 360), GtaoResolution::Auto, true),
            ((320, 180), GtaoResolution::Auto, false),
            ((1280, 720), GtaoResolution::Auto, true),
            ((64, 32), GtaoResolution::Half, true),
            ((3840, 2160), GtaoResolution::Full, false),
        ] {
            d.m_SrvSize = AO_UINT2 { x: size.0, y: size.1 };
            d.m_GtaoResolution = res.raw();
            assert_eq!(Settings::from_desc(&d).map(|s| s.config.gtao_half).ok(), Some(half), "{size:?} {res:?}");
        }
        d.m_GtaoResolution = 3;
        assert!(Settings::from_desc(&d).is_err(), "m_GtaoResolution 3");
        // HDAO plans never take GTAO's grid.
        d.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_HDAO as u32;
        d.m_GtaoResolution = GtaoResolution::Half.raw();
        assert_eq!(Settings::from_desc(&d).map(|s| s.config.gtao_half).ok(), Some(false));
        // HDAO ignores GTAO's fields, even out of range.
        let mut d = sized();
        d.m_SliceCount = 0;
        d.m_WorldRadius = f32::NAN;
        assert!(Settings::from_desc(&d).is_ok(), "an HDAO desc with GTAO fields out of range");
    }

    #[test]
    fn working_precisions_map_to_their_modes() {
        for (v, p) in [(0, WorkingPrecision::AmdFp16), (1, WorkingPrecision::Fp32), (2, WorkingPrecision::Aofx2Fp16)] {
            let mut d = sized();
            d.m_WorkingPrecision = v;
            let s = Settings::from_desc(&d).expect("a working precision");
            assert_eq!(s.config.precision, p, "m_WorkingPrecision {v}");
        }
    }

    #[test]
    fn rejects_bad_values() {
        use AO_RETURN_CODE::*;
        let cases: Vec<(&str, Box<dyn Fn(&mut AO_DESC)>, AO_RETURN_CODE)> = vec![
            ("zero width", Box::new(|d| d.m_SrvSize.x = 0), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("nan fov", Box::new(|d| d.m_Camera.m_Fov = f32::NAN), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("far<near", Box::new(|d| d.m_Camera.m_FarPlane = 0.05), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("-inf far", Box::new(|d| d.m_Camera.m_FarPlane = f32::NEG_INFINITY), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("depth convention 2", Box::new(|d| d.m_DepthConvention = 2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("projection 2", Box::new(|d| d.m_Projection = 2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("precision 3", Box::new(|d| d.m_WorkingPrecision = 3), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("ortho inf far", Box::new(|d| { d.m_Projection = 1; d.m_Camera.m_FarPlane = f32::INFINITY }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("neg aspect", Box::new(|d| d.m_Camera.m_Aspect = -1.0), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("sample 4", Box::new(|d| d.m_SampleCount[0] = 4), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("normal 2", Box::new(|d| d.m_NormalOption = 2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("decode 3", Box::new(|d| d.m_NormalDecode = 3), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("mask 16", Box::new(|d| d.m_OutputChannelsFlag = 16), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("fade>=discard", Box::new(|d| d.m_ViewDistanceFade[0] = 100.0), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("reject nan", Box::new(|d| d.m_RejectRadius[0] = f32::NAN), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("accept<0", Box::new(|d| d.m_AcceptRadius[0] = -0.1), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("pow 0", Box::new(|d| d.m_PowIntensity[0] = 0.0), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("scale 1.5", Box::new(|d| d.m_MultiResLayerScale[0] = 1.5), AO_RETURN_CODE_INVALID_ARGUMENT),
            
            ("layer1 scale 0", Box::new(|d| d.m_MultiResLayerScale[1] = 0.0), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("layer2 sample 9", Box::new(|d| d.m_SampleCount[2] = 9), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("layer0 junk", Box::new(|d| d.m_LayerProcess[0] = 7), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("upsample 2", Box::new(|d| d.m_UpsampleMode = 2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("tap 3", Box::new(|d| d.m_TapType[0] = 3), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("layer1 fade>=discard", Box::new(|d| d.m_ViewDistanceFade[1] = 200.0), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("blur -2", Box::new(|d| d.m_BilateralBlurRadius[0] = -2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("normal space 2", Box::new(|d| d.m_NormalSpace = 2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("image y 2", Box::new(|d| d.m_ImageYDirection = 2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("center nan", Box::new(|d| d.m_ProjectionCenter.x = f32::NAN), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("center 5", Box::new(|d| d.m_ProjectionCenter.y = -5.0), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("technique 2", Box::new(|d| d.m_Technique = 2), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("world radius 0", Box::new(|d| { d.m_Technique = 1; d.m_WorldRadius = 0.0 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("world radius inf", Box::new(|d| { d.m_Technique = 1; d.m_WorldRadius = f32::INFINITY }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("thickness < 0", Box::new(|d| { d.m_Technique = 1; d.m_Thickness = -0.1 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("thickness nan", Box::new(|d| { d.m_Technique = 1; d.m_Thickness = f32::NAN }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("slices 0", Box::new(|d| { d.m_Technique = 1; d.m_SliceCount = 0 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("slices 17", Box::new(|d| { d.m_Technique = 1; d.m_SliceCount = 17 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("steps 0", Box::new(|d| { d.m_Technique = 1; d.m_StepsPerSlice = 0 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("steps 33", Box::new(|d| { d.m_Technique = 1; d.m_StepsPerSlice = 33 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("falloff 1.5", Box::new(|d| { d.m_Technique = 1; d.m_FalloffRange = 1.5 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("falloff < 0", Box::new(|d| { d.m_Technique = 1; d.m_FalloffRange = -0.5 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("gtao intensity < 0", Box::new(|d| { d.m_Technique = 1; d.m_GtaoIntensity = -1.0 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("gtao power 0", Box::new(|d| { d.m_Technique = 1; d.m_GtaoPower = 0.0 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("gtao power nan", Box::new(|d| { d.m_Technique = 1; d.m_GtaoPower = f32::NAN }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("denoise 4", Box::new(|d| { d.m_Technique = 1; d.m_DenoisePasses = 4 }), AO_RETURN_CODE_INVALID_ARGUMENT),
            ("amd fov too wide", Box::new(|d| { d.m_Camera.m_Fov = 2.0; d.m_Camera.m_Aspect = 2.0 }), AO_RETURN_CODE_INVALID_ARGUMENT),
        ];
        for (name, edit, code) in cases {
            let mut d = sized();
            edit(&mut d);
            let err = Settings::from_desc(&d).expect_err(name);
            assert_eq!(err.code, code, "{name}: {}", err.reason);
        }
    }
}
