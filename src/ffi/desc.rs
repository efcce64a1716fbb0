//! The C-visible types: `AO_DESC`, its enums and return codes, exactly as `include/AMD_AO.h`
//! shows them (cbindgen generates the header from this file).
//!
//! Enum-typed fields are plain integers here (`AO_*_RAW` aliases, shown in the header under the
//! enum's name): C may store any value in them, and converting an out-of-range integer into a
//! Rust enum would be undefined behaviour. `settings.rs` converts and rejects.
#![allow(non_camel_case_types, non_snake_case)]

use ash::vk;
use std::os::raw::{c_char, c_void};

/// Vulkan handle and struct types under the names `<vulkan/vulkan.h>` gives them. The header
/// includes vulkan.h, so cbindgen must not emit these (cbindgen.toml excludes them).
pub type VkInstance = vk::Instance;
pub type VkPhysicalDevice = vk::PhysicalDevice;
pub type VkDevice = vk::Device;
pub type VkQueue = vk::Queue;
pub type VkCommandBuffer = vk::CommandBuffer;
pub type VkImage = vk::Image;
pub type VkImageView = vk::ImageView;
pub type VkImageLayout = vk::ImageLayout;
pub type VkFormat = vk::Format;
pub type VkPipelineCache = vk::PipelineCache;
pub type VkPipelineColorBlendAttachmentState = vk::PipelineColorBlendAttachmentState;
pub type PFN_vkGetInstanceProcAddr = Option<vk::PFN_vkGetInstanceProcAddr>;

/// Number of layers in the per-layer arrays (AMD's `m_MultiResLayerCount`).
pub const AO_LAYER_COUNT: usize = 3;

/// Library version, returned by `AO_GetVersion`.
pub const AO_VERSION_MAJOR: u32 = 0;
pub const AO_VERSION_MINOR: u32 = 1;
pub const AO_VERSION_PATCH: u32 = 0;

/// Return code of every entry point. 0..6 keep AMD's numbers (6 is AMD's D3D11_CALL_FAILED
/// slot); the codes after them are fixed and never renumbered.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_RETURN_CODE {
    AO_RETURN_CODE_SUCCESS = 0,
    /// An internal error (a caught panic, an unexpected state).
    AO_RETURN_CODE_FAIL = 1,
    /// The Vulkan device (or instance / physical device that must come with it) is unusable.
    AO_RETURN_CODE_INVALID_DEVICE = 2,
    /// `m_pDeviceContext` (the command buffer) is NULL where one is needed.
    AO_RETURN_CODE_INVALID_DEVICE_CONTEXT = 3,
    /// A value field is out of range (size, camera, enum value, radius, ...).
    AO_RETURN_CODE_INVALID_ARGUMENT = 4,
    /// A required pointer or handle is NULL.
    AO_RETURN_CODE_INVALID_POINTER = 5,
    /// A Vulkan call failed with an error not covered by a more specific code.
    AO_RETURN_CODE_VULKAN_CALL_FAILED = 6,
    /// The desc has no context: `AO_Initialize` was not called, failed, or `AO_Release` ran.
    AO_RETURN_CODE_NOT_INITIALIZED = 7,
    /// `AO_Initialize` on a desc that already holds a context.
    AO_RETURN_CODE_ALREADY_INITIALIZED = 8,
    /// The device lacks a limit or feature the kernel needs (1024 invocations, 32 KiB shared
    /// memory, Vulkan 1.3 dynamic rendering, storage R8 images).
    AO_RETURN_CODE_UNSUPPORTED_DEVICE = 9,
    /// The output (or input) format is not supported for the use asked of it.
    AO_RETURN_CODE_UNSUPPORTED_FORMAT = 10,
    /// Host memory ran out (VK_ERROR_OUT_OF_HOST_MEMORY).
    AO_RETURN_CODE_OUT_OF_HOST_MEMORY = 11,
    /// Device memory ran out (VK_ERROR_OUT_OF_DEVICE_MEMORY).
    AO_RETURN_CODE_OUT_OF_DEVICE_MEMORY = 12,
    /// The device was lost (VK_ERROR_DEVICE_LOST); release the context.
    AO_RETURN_CODE_DEVICE_LOST = 13,
    /// The desc asks for something this version does not build. Reserved: no call of this
    /// version returns it (m_EnableCapture, which did, is built).
    AO_RETURN_CODE_NOT_IMPLEMENTED = 14,
    /// `AO_Render` with a size or configuration that differs from the last `AO_Resize` (or with
    /// no `AO_Resize` yet). Call `AO_Resize` first; nothing is recorded.
    AO_RETURN_CODE_RESIZE_REQUIRED = 15,
    /// No timings are available yet (see `AO_GetTimings`).
    AO_RETURN_CODE_NOT_READY = 16,
}

/// The engine's log function (`AO_SetLogCallback`): one NUL-terminated line without the
/// newline (`amd_ao: AO_Resize: ...`), and the user pointer given with it. It is called on the
/// thread that makes the library call, so with several contexts on several threads it may be
/// called from several threads at once; the line is valid only during the call.
pub type AO_LOG_CALLBACK = Option<unsafe extern "C" fn(line: *const c_char, user: *mut c_void)>;

/// Per-layer process (AMD's AOFX_LAYER_PROCESS): on with a de-interleave factor, or off.
/// NONE is -1 here (AMD: 0xFFFFFFFF, the same bits) because ISO C limits enumerators to int.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_LAYER_PROCESS {
    AO_LAYER_PROCESS_DEINTERLEAVE_NONE = 0,
    AO_LAYER_PROCESS_DEINTERLEAVE_2 = 1,
    AO_LAYER_PROCESS_DEINTERLEAVE_4 = 2,
    AO_LAYER_PROCESS_DEINTERLEAVE_8 = 3,
    AO_LAYER_PROCESS_NONE = -1,
}

/// Valley pairs per pixel: LOW 8, MEDIUM 16, HIGH 24, ULTRA 32.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_SAMPLE_COUNT {
    AO_SAMPLE_COUNT_LOW = 0,
    AO_SAMPLE_COUNT_MEDIUM = 1,
    AO_SAMPLE_COUNT_HIGH = 2,
    AO_SAMPLE_COUNT_ULTRA = 3,
}

/// Tap pattern.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_TAP_TYPE {
    AO_TAP_TYPE_FIXED = 0,
    AO_TAP_TYPE_RANDOM_CB = 1,
    AO_TAP_TYPE_RANDOM_SRV = 2,
}

/// Depth only, or depth plus the normal image `m_pSrvNormal`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_NORMAL_OPTION {
    AO_NORMAL_OPTION_NONE = 0,
    AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV = 1,
}

/// How a normal texel n (view space, x right, y up, z forward) becomes a direction.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_NORMAL_DECODE {
    /// AMD's form: n - 0.5 (no * 2). The default, for output identical to AMD's.
    AO_NORMAL_DECODE_AMD = 0,
    /// Normals stored as n * 0.5 + 0.5: decoded as n * 2 - 1.
    AO_NORMAL_DECODE_UNORM = 1,
    /// Normals stored raw in [-1, 1]: used as they are.
    AO_NORMAL_DECODE_SIGNED = 2,
}

/// How the horizontal half-FOV tangent is computed.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_FOV_MODE {
    /// AMD's form: tan(m_Fov * 0.5 * m_Aspect). The default, for output identical to AMD's.
    AO_FOV_MODE_AMD = 0,
    /// The exact form: m_Aspect * tan(m_Fov * 0.5).
    AO_FOV_MODE_EXACT = 1,
}

/// Named parameter sets for AO_ApplyPreset. AMD_DEFAULT is AO_GetDefaultDesc's (AMD's values);
/// LOW..ULTRA are 8/16/24/32 valleys with layer 0's radii, fade, intensity and power tuned
/// against ray-traced ground truth (examples/tune.rs, docs/tradeoff/tune.md), and the exact FOV.
/// A preset sets layer 0 only and leaves m_LayerProcess and m_Technique as they are; LOW..ULTRA
/// were tuned with layer 0 alone (turn layers 1 and 2 off, see m_LayerProcess, for the tuned
/// result). GTAO_LOW..GTAO_ULTRA set m_Technique to GTAO with slice and step counts, denoiser
/// passes, m_GtaoResolution and a thickness chosen on the time-vs-accuracy front of a tuner run
/// at 1920x1080 (examples/tune.rs --gtao, docs/tradeoff/tune_gtao.md: LOW 1x4, MEDIUM 2x12 and
/// HIGH 2x16 at half resolution, ULTRA 2x16 at full); m_Thickness is set relative to the desc's m_WorldRadius, so set
/// the radius first (or call AO_ScaleLengths after, which scales both); m_WorldRadius,
/// m_FrameIndex and every HDAO field stay as they are, and the falloff, intensity and power
/// return to AO_GetDefaultDesc's.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_PRESET {
    AO_PRESET_AMD_DEFAULT = 0,
    AO_PRESET_LOW = 1,
    AO_PRESET_MEDIUM = 2,
    AO_PRESET_HIGH = 3,
    AO_PRESET_ULTRA = 4,
    AO_PRESET_GTAO_LOW = 5,
    AO_PRESET_GTAO_MEDIUM = 6,
    AO_PRESET_GTAO_HIGH = 7,
    AO_PRESET_GTAO_ULTRA = 8,
}

/// The working precision of the AO passes' positions (m_WorkingPrecision).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_WORKING_PRECISION {
    /// AMD's: the shared tile holds xy as an fp16 pair and z as fp32; pre-processed slices are
    /// R16F / RGBA16F. Far from the camera the fp16 step of xy outgrows the accept radius.
    AO_WORKING_PRECISION_AMD_FP16 = 0,
    /// fp32: the tile holds z in fp32 and xy is rebuilt per tap from the tap's pixel (with
    /// normals, plus the displacement's fp16 deviation from that rebuild, bounded by the normal
    /// scale); pre-processed slices are R32F / RGBA32F.
    AO_WORKING_PRECISION_FP32 = 1,
    /// AOFX 2.0's: view z rounded to fp16 where AOFX 2.0 stores it (its pre-process writes
    /// R16F / RGBA16F for every layer, scale 1 included), in every path: the fused and
    /// de-interleaved scale-1 passes round z (depth only: before xy is rebuilt from it; with
    /// normals: the displaced x, y and z) while filling their tile, with no extra pass, and the
    /// pre-processed slices are AMD_FP16's. Otherwise AMD_FP16. It reproduces AOFX 2.0's output
    /// for an engine moving from it; AMD_FP16 keeps z in fp32 in the tile, as the HDAO design
    /// stores it.
    AO_WORKING_PRECISION_AOFX2_FP16 = 2,
}

/// The camera's projection.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_PROJECTION {
    /// Perspective (AMD's): m_Fov is the vertical field of view in radians.
    AO_PROJECTION_PERSPECTIVE = 0,
    /// Orthographic: m_Fov is the view volume's full height in view-space units (its width is
    /// m_Fov * m_Aspect); depth is linear between the near and far planes.
    AO_PROJECTION_ORTHOGRAPHIC = 1,
}

/// Which end of the hardware depth range is the near plane.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_DEPTH_CONVENTION {
    /// 0 at the near plane, 1 at the far plane (D3D's and AMD's convention; the default).
    AO_DEPTH_CONVENTION_STANDARD = 0,
    /// Reversed-Z: 1 at the near plane, 0 at the far plane (sky). With an infinite far plane
    /// (m_FarPlane = +INFINITY) depth is near / z.
    AO_DEPTH_CONVENTION_REVERSED = 1,
}

/// How layers with m_MultiResLayerScale < 1 are brought to full resolution.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_UPSAMPLE_MODE {
    /// AMD's point upsample (the default, faithful; it flickers under motion).
    AO_UPSAMPLE_MODE_POINT = 0,
    /// Depth-aware bilateral over the 2x2 bilinear footprint: a scaled texel counts only if its
    /// view depth is within m_DepthUpsampleThreshold of the pixel's.
    AO_UPSAMPLE_MODE_BILATERAL = 1,
}

/// Bilateral blur radius (NONE = -1 is off).
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_BILATERAL_BLUR_RADIUS {
    AO_BILATERAL_BLUR_RADIUS_NONE = -1,
    AO_BILATERAL_BLUR_RADIUS_2 = 0,
    AO_BILATERAL_BLUR_RADIUS_4 = 1,
    AO_BILATERAL_BLUR_RADIUS_8 = 2,
    AO_BILATERAL_BLUR_RADIUS_16 = 3,
}

/// Output channel bits of `m_OutputChannelsFlag` (the same bits as VkColorComponentFlags).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_OUTPUT_CHANNEL {
    AO_OUTPUT_CHANNEL_R = 1,
    AO_OUTPUT_CHANNEL_G = 2,
    AO_OUTPUT_CHANNEL_B = 4,
    AO_OUTPUT_CHANNEL_A = 8,
}

/// The AO technique (m_Technique).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_TECHNIQUE {
    /// AMD's HDAO (valley detection over the layers). The default; every HDAO field applies.
    AO_TECHNIQUE_HDAO = 0,
    /// Horizon-based AO (GTAO, Jimenez et al. 2016) with an optional visibility bitmask
    /// (Therrien et al. 2023): one full-resolution pass that estimates cosine-weighted
    /// visibility within `m_WorldRadius`. It reads the GTAO fields after m_Technique and, of
    /// HDAO's, only layer 0's m_ViewDistanceFade and m_ViewDistanceDiscard; the layers, blur
    /// and upsample are off.
    AO_TECHNIQUE_GTAO = 1,
}

/// The view space the normals of `m_pSrvNormal` are given in (m_NormalSpace). x is right and y
/// up in both; they differ in where the camera looks.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_NORMAL_SPACE {
    /// Left-handed, +z forward (into the screen): AMD's and D3D's view space. The default.
    AO_NORMAL_SPACE_LEFT_HANDED_Z_FORWARD = 0,
    /// Right-handed, -z forward (the camera looks down -z): the view space of glm, GL and most
    /// Vulkan engines. The library negates the decoded z.
    AO_NORMAL_SPACE_RIGHT_HANDED_Z_BACKWARD = 1,
}

/// The grid GTAO's horizon pass runs on (m_GtaoResolution).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_GTAO_RESOLUTION {
    /// Every pixel.
    AO_GTAO_RESOLUTION_FULL = 0,
    /// The pixels (2x, 2y), a quarter of them (the original GTAO's choice): the horizon pass and
    /// the denoiser run on that grid, and a depth-aware upsample brings the AO to every pixel.
    AO_GTAO_RESOLUTION_HALF = 1,
    /// HALF from 480x270 pixels (129,600) up, FULL below. The default. Measured on the
    /// real-mesh scenes: HALF costs 0.16 dB at 1280x720 and 0.47 dB at 640x360, where FULL
    /// takes 2.7x HALF's GPU time and more than the XeGTAO-style High's (1.36x at 640x360).
    AO_GTAO_RESOLUTION_AUTO = 2,
}

/// How the rows of the depth, normal and output images map to view-space y (m_ImageYDirection).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_IMAGE_Y {
    /// Row 0 is the top of the view (view-space +y points to row 0): D3D's, and Vulkan's with a
    /// y-flipped projection (the Vulkan-style matrix) or a negative-height viewport. The default.
    AO_IMAGE_Y_TOP_DOWN = 0,
    /// Row 0 is the bottom of the view: GL's window origin, or Vulkan rasterising a GL- or
    /// D3D-style matrix (NDC +y up) through a positive-height viewport.
    AO_IMAGE_Y_BOTTOM_UP = 1,
}

/// How AO_SetProjection reads its 16 floats: the order, plus optionally GL's clip z.
/// The matrix is the one that maps a column vector, clip = P * v.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AO_MATRIX_LAYOUT {
    /// m[4 * column + row]: glm's and GL's order. DirectXMath's XMFLOAT4X4 (a row-vector
    /// matrix, v * P, stored row by row) holds the same 16 floats: pass it as COLUMN_MAJOR.
    AO_MATRIX_LAYOUT_COLUMN_MAJOR = 0,
    /// m[4 * row + column]: P written row by row (a float[4][4] in maths order, or
    /// DirectXMath's matrix after XMMatrixTranspose).
    AO_MATRIX_LAYOUT_ROW_MAJOR = 1,
    /// Added to either: clip z is in [-1, 1] (GL; glm without GLM_FORCE_DEPTH_ZERO_TO_ONE) and
    /// the depth buffer holds (z_ndc + 1) / 2. Without it clip z is in [0, 1] (Vulkan, D3D).
    AO_MATRIX_LAYOUT_CLIP_Z_MINUS_ONE_TO_ONE = 2,
}

// Field types: the integer the C side stores, under the enum's name in the header.
pub type AO_TECHNIQUE_RAW = u32;
pub type AO_LAYER_PROCESS_RAW = i32;
pub type AO_SAMPLE_COUNT_RAW = u32;
pub type AO_TAP_TYPE_RAW = u32;
pub type AO_NORMAL_OPTION_RAW = u32;
pub type AO_NORMAL_DECODE_RAW = u32;
pub type AO_FOV_MODE_RAW = u32;
pub type AO_DEPTH_CONVENTION_RAW = u32;
pub type AO_PROJECTION_RAW = u32;
pub type AO_WORKING_PRECISION_RAW = u32;
pub type AO_UPSAMPLE_MODE_RAW = u32;
pub type AO_BILATERAL_BLUR_RADIUS_RAW = i32;
pub type AO_NORMAL_SPACE_RAW = u32;
pub type AO_IMAGE_Y_RAW = u32;
pub type AO_GTAO_RESOLUTION_RAW = u32;

/// Width and height in pixels.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AO_UINT2 {
    pub x: u32,
    pub y: u32,
}

/// Two floats.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AO_FLOAT2 {
    pub x: f32,
    pub y: f32,
}

/// The camera fields AMD's kernel reads.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AO_CAMERA {
    /// Vertical field of view in radians, in (0, pi).
    pub m_Fov: f32,
    /// Width / height, > 0.
    pub m_Aspect: f32,
    /// Distance of the near plane, > 0 (view units).
    pub m_NearPlane: f32,
    /// Distance of the far plane, finite and > m_NearPlane.
    pub m_FarPlane: f32,
}

/// Per-pass GPU times of one frame, in milliseconds (from timestamp queries); a pass the
/// frame did not need reads 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AO_TIMINGS {
    /// Pre-process (downscale, linearise, de-interleave) of every layer that needs one; GTAO:
    /// its depth pre-filter and tile classification.
    pub m_PreprocessMs: f32,
    /// The HDAO passes of every active layer (shared-memory tile, valley test, with the tile
    /// classification before them), or GTAO's horizon pass.
    pub m_AoPassMs: f32,
    /// Upsample of the scaled layers.
    pub m_UpsampleMs: f32,
    /// Bilateral blur (per layer and / or after the combine), both directions; GTAO: its
    /// denoiser's passes and, at half resolution, the upsample after them.
    pub m_BlurMs: f32,
    /// Combine (pow per layer, minimum).
    pub m_CombineMs: f32,
    /// The output pass (channel mask or blend into the engine's image).
    pub m_OutputPassMs: f32,
    /// Everything AO_Render recorded, first timestamp to last.
    pub m_TotalMs: f32,
}

/// Everything the library needs, in AMD's shape. Fill it with `AO_GetDefaultDesc`, set the
/// Vulkan objects, then call `AO_Initialize`. The desc must not be copied while it holds a
/// context (`m_pOpaque`): the copy would share it.
#[repr(C)]
pub struct AO_DESC {
    /// The engine's instance, or NULL: with `m_pDevice` NULL the context is on the library's
    /// own instance and device (the embedded device, one per process, shared by every context
    /// that asks for it). Required with `m_pDevice`.
    pub m_pInstance: VkInstance,
    /// The physical device of `m_pDevice` (required with it: limits and formats are queried).
    pub m_pPhysicalDevice: VkPhysicalDevice,
    /// The engine's VkDevice, or NULL for the embedded device. It must have been created with
    /// Vulkan 1.3, the `dynamicRendering` feature and the `VK_KHR_push_descriptor` extension
    /// enabled (AO_Initialize: UNSUPPORTED_DEVICE without the extension).
    pub m_pDevice: VkDevice,
    /// A queue of `m_pDevice`, used only by the host-memory path (`AO_RenderHostMemory`);
    /// may be NULL otherwise. Filled in by `AO_Initialize` for the embedded device.
    pub m_pQueue: VkQueue,
    /// The family of `m_pQueue` (compute capable). Filled in for the embedded device.
    pub m_QueueFamilyIndex: u32,
    /// Optional: the engine's vkGetInstanceProcAddr, for engines that load Vulkan themselves.
    /// NULL: the library loads libvulkan.so.1.
    pub m_pfnGetInstanceProcAddr: PFN_vkGetInstanceProcAddr,
    /// Optional (with m_pDevice): the engine's VkPipelineCache, used for every pipeline the
    /// library creates (at AO_Initialize and AO_Resize; AO_Render creates none). It must
    /// outlive the context; the library only adds to it. NULL: no cache.
    pub m_pPipelineCache: VkPipelineCache,
    /// The command buffer `AO_Render` records into, in the recording state, outside a render
    /// pass (AMD's device context). Not needed by Initialize, Resize or Release.
    pub m_pDeviceContext: VkCommandBuffer,
    /// Hardware depth (standard [0,1] Vulkan depth, 1 = far), a 2D view with the DEPTH aspect
    /// only (or a colour view of a R32_SFLOAT image), single sample, SAMPLED usage,
    /// `m_SrvSize` texels.
    pub m_pSrvDepth: VkImageView,
    /// The layout the depth image is in while the commands execute: DEPTH_STENCIL_READ_ONLY_
    /// OPTIMAL, DEPTH_READ_ONLY_OPTIMAL, SHADER_READ_ONLY_OPTIMAL, READ_ONLY_OPTIMAL or GENERAL
    /// (the DEPTH_* layouts need DEPTH_STENCIL_ATTACHMENT usage, a Vulkan rule).
    pub m_SrvDepthLayout: VkImageLayout,
    /// View-space normals (x right, y up, z forward unless `m_NormalSpace` says -z; see
    /// `m_NormalDecode`), a 2D float-format
    /// view of `m_SrvSize` texels with SAMPLED usage. Used with
    /// `AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV` only.
    pub m_pSrvNormal: VkImageView,
    /// Layout of the normal image: SHADER_READ_ONLY_OPTIMAL, READ_ONLY_OPTIMAL or GENERAL.
    pub m_SrvNormalLayout: VkImageLayout,
    /// The engine's colour image that receives the AO (AMD's RTV): a 2D view, one mip, one
    /// layer, COLOR_ATTACHMENT usage, `m_SrvSize` texels, format `m_RtvOutputFormat`.
    pub m_pRtvOutputAO: VkImageView,
    /// The format of `m_pRtvOutputAO`: R8_UNORM, R8G8B8A8_UNORM, B8G8R8A8_UNORM, R16_SFLOAT,
    /// R16G16B16A16_SFLOAT or R32_SFLOAT (others: UNSUPPORTED_FORMAT at Resize).
    pub m_RtvOutputFormat: VkFormat,
    /// Optional: the image of `m_pRtvOutputAO`. With it, AO_Render transitions the image from
    /// `m_RtvOutputLayoutBefore` to COLOR_ATTACHMENT_OPTIMAL and then to
    /// `m_RtvOutputLayoutAfter` (mip 0, layer 0, colour aspect). Without it (NULL), both
    /// layouts must be the same attachment layout (COLOR_ATTACHMENT_OPTIMAL, ATTACHMENT_OPTIMAL
    /// or GENERAL) and the image must be in it.
    pub m_pRtvOutputImage: VkImage,
    pub m_RtvOutputLayoutBefore: VkImageLayout,
    pub m_RtvOutputLayoutAfter: VkImageLayout,
    /// Optional colour-blend state for the output (AMD's m_pOutputBS), e.g. to multiply the AO
    /// into the target. NULL: no blending, write mask from `m_OutputChannelsFlag`. Read at
    /// Resize (the output pipeline is built then); AO_Render checks it has not changed.
    pub m_pOutputBlendState: *const VkPipelineColorBlendAttachmentState,
    /// Input and output size in pixels (AMD's m_SrvSize), 1..=the device's 2D image limit.
    pub m_SrvSize: AO_UINT2,
    pub m_Camera: AO_CAMERA,
    /// AO_NORMAL_OPTION.
    pub m_NormalOption: AO_NORMAL_OPTION_RAW,
    /// AO_NORMAL_DECODE (default AMD's n - 0.5).
    pub m_NormalDecode: AO_NORMAL_DECODE_RAW,
    /// AO_FOV_MODE (default AMD's tan(fov * 0.5 * aspect)).
    pub m_FovMode: AO_FOV_MODE_RAW,
    /// Standard (0 near, 1 far) or reversed (1 near, 0 far) depth. m_Camera.m_FarPlane may be
    /// +INFINITY for an infinite projection with either.
    pub m_DepthConvention: AO_DEPTH_CONVENTION_RAW,
    /// Perspective or orthographic (then m_Camera.m_Fov is the view height, not an angle).
    pub m_Projection: AO_PROJECTION_RAW,
    /// AMD's fp16 positions (default), fp32, or AOFX 2.0's fp16 z (AO_WORKING_PRECISION).
    pub m_WorkingPrecision: AO_WORKING_PRECISION_RAW,
    /// AO_UPSAMPLE_MODE for scaled layers (default AMD's point upsample).
    pub m_UpsampleMode: AO_UPSAMPLE_MODE_RAW,
    /// Channels written: R=1 G=2 B=4 A=8; 0 means all four (AMD: a NULL blend state, D3D's
    /// default of writing every channel). Values above 15 are INVALID_ARGUMENT.
    pub m_OutputChannelsFlag: u32,
    /// One line per decision and per rejected input, on stderr or to AO_SetLogCallback's
    /// callback.
    pub m_EnableVerboseLogging: bool,
    /// Capture this frame (AMD's DebugSerialize): AO_Render copies the depth, normals and
    /// output in the frame's command buffer; the next call on the context writes them with
    /// every desc field to `$AMD_AO_CAPTURE_DIR/capture_NNNN/` (default `amd_ao_capture`).
    /// AO_RenderHostMemory writes them before it returns. `examples/replay.rs` re-runs one.
    pub m_EnableCapture: bool,

    /// Per layer (AOFX's arrays of 3): off (NONE), or on with a de-interleave factor 1/2/4/8.
    /// Default (AMD's AOFX_Desc constructor): all three on without de-interleave, at scales 1,
    /// 0.5 and 0.25. AMD's sample application runs layer 0 alone:
    /// `m_LayerProcess[1] = m_LayerProcess[2] = AO_LAYER_PROCESS_NONE;`.
    pub m_LayerProcess: [AO_LAYER_PROCESS_RAW; AO_LAYER_COUNT],
    /// AO_SAMPLE_COUNT: 8, 16, 24 or 32 valley pairs.
    pub m_SampleCount: [AO_SAMPLE_COUNT_RAW; AO_LAYER_COUNT],
    /// AO_TAP_TYPE: FIXED, or AMD's random patterns from a storage buffer (RANDOM_CB) or a
    /// texel buffer (RANDOM_SRV); both random kinds give the same taps.
    pub m_TapType: [AO_TAP_TYPE_RAW; AO_LAYER_COUNT],
    /// Upper limit of a tap's depth difference (view units), > 0. Default 0.8.
    pub m_RejectRadius: [f32; AO_LAYER_COUNT],
    /// Minimum depth difference for a tap to count (view units), >= 0. Default 0.003.
    pub m_AcceptRadius: [f32; AO_LAYER_COUNT],
    /// Slope of the fade toward the reject radius (1 / view units), > 0. Default 6.
    pub m_RecipFadeOutDist: [f32; AO_LAYER_COUNT],
    /// Multiplier on the averaged occlusion, >= 0. Default 0.6.
    pub m_LinearIntensity: [f32; AO_LAYER_COUNT],
    /// Displacement along the normal (view units), >= 0, normal option only. Default 0.1.
    pub m_NormalScale: [f32; AO_LAYER_COUNT],
    /// View z beyond which AO is 1 with no taps, > 0. Default 100.
    pub m_ViewDistanceDiscard: [f32; AO_LAYER_COUNT],
    /// View z where the fade to 1 starts, >= 0 and < discard. Default 99.
    pub m_ViewDistanceFade: [f32; AO_LAYER_COUNT],
    /// Exponent applied to the layer's AO, > 0. Default 1.
    pub m_PowIntensity: [f32; AO_LAYER_COUNT],
    /// AO_BILATERAL_BLUR_RADIUS. Per layer when the active layers' radii differ, else once
    /// after the combine (AMD's rule).
    pub m_BilateralBlurRadius: [AO_BILATERAL_BLUR_RADIUS_RAW; AO_LAYER_COUNT],
    /// Input scale in (0, 1]: the layer works on a point-downscaled depth. Default 1, 0.5, 0.25.
    pub m_MultiResLayerScale: [f32; AO_LAYER_COUNT],
    /// The blur's (and the bilateral upsample's) depth-difference cutoff (view units), >= 0.
    /// Default 0.05.
    pub m_DepthUpsampleThreshold: [f32; AO_LAYER_COUNT],

    /// AO_TECHNIQUE: HDAO (default) or GTAO (a change needs AO_Resize). The fields below are
    /// GTAO's, read per frame (no Resize needed); HDAO ignores them, unvalidated.
    pub m_Technique: AO_TECHNIQUE_RAW,
    /// GTAO: the AO radius in the scene (view units), finite and > 0: geometry farther than this
    /// from a pixel does not occlude it (the radius ray-traced AO is defined with). Default 0.8.
    pub m_WorldRadius: f32,
    /// GTAO: the assumed thickness of every surface behind its front face (view units), finite
    /// and >= 0. > 0: the visibility bitmask (32 sectors a slice; a sample occludes the sectors
    /// between its front face and its front face pushed back by this along the view ray), so
    /// thin objects occlude only what they cover; 0: the classic horizons (every surface is
    /// infinitely thick). Default 0: measured best on real meshes (24.1 against 22.3 dB mean
    /// PSNR with 0.25 on six of them at 1280x720); thin occluders in front of a background
    /// (railings, fences: 23.4 against 14.5 dB) want a thickness near their depth.
    pub m_Thickness: f32,
    /// GTAO: screen-space directions (slices) per pixel, 1..=16. Default 2 (the denoiser
    /// averages neighbours' rotations: 2 measured within 0.1 dB of 4).
    pub m_SliceCount: u32,
    /// GTAO: depth samples on each side of each slice, 1..=32. Default 8.
    pub m_StepsPerSlice: u32,
    /// GTAO: the fraction of `m_WorldRadius` over which a sample's weight falls linearly to 0
    /// (at the radius), in [0, 1]. With the bitmask a sample counts while its weight is >= 0.5
    /// (the bitmask is binary). Default 0 (the ground truth is binary within the radius).
    pub m_FalloffRange: f32,
    /// GTAO: the AO is 1 - m_GtaoIntensity * (1 - visibility), clamped to [0, 1], finite and
    /// >= 0. Default 1 (the estimate as it is).
    pub m_GtaoIntensity: f32,
    /// GTAO: exponent applied after the intensity, finite and > 0. Default 1.
    pub m_GtaoPower: f32,
    /// GTAO: the frame's index into the per-pixel noise (slice rotation, step offset), any value:
    /// 0 = the same noise every frame; an engine that accumulates frames (TAA) counts it up.
    pub m_FrameIndex: u32,
    /// GTAO: passes of the edge-aware spatial denoiser after the horizon pass, 0..=3 (read per
    /// frame): each averages a pixel's 3x3 neighbours on its own surface (depth edges stop
    /// it), which the per-pixel slice rotation makes a mean over more directions. Default 2.
    pub m_DenoisePasses: u32,

    /// Optional: the extent of the image behind `m_pSrvDepth` as the engine created it (mip 0;
    /// Vulkan cannot query it from a view or image handle). {0, 0}: not given, not checked.
    /// Given, every call that reads the size (AO_Resize, AO_Render, ...) refuses one that is not
    /// `m_SrvSize` with INVALID_ARGUMENT: the AO of a smaller depth would read clamped texels.
    pub m_SrvDepthExtent: AO_UINT2,
    /// Optional: the extent of the image behind `m_pRtvOutputAO` (`m_pRtvOutputImage`), mip 0.
    /// {0, 0}: not given, not checked. Given, one that is not `m_SrvSize` is INVALID_ARGUMENT:
    /// the output pass would render outside the image (undefined behaviour, a crash in the
    /// submit on some drivers).
    pub m_RtvOutputExtent: AO_UINT2,
    /// AO_RenderHostMemory: floats per pixel in its `normals` buffer, 4 (x, y, z, unused; the
    /// default) or 3 (x, y, z); 0 reads as 4. Others: INVALID_ARGUMENT. AO_Render ignores it.
    pub m_HostNormalFloats: u32,

    /// AO_NORMAL_SPACE of the normal image: left-handed +z forward (default, AMD's) or
    /// right-handed -z forward (GL / Vulkan engines). Both techniques; read per frame.
    pub m_NormalSpace: AO_NORMAL_SPACE_RAW,
    /// AO_IMAGE_Y: whether row 0 of the images is the top (default) or the bottom of the view;
    /// read per frame. Positions are exact either way; HDAO's tap pattern is fixed in image
    /// space, so a BOTTOM_UP frame is the AO of the same scene with a mirrored pattern, not the
    /// bit-wise mirror of the TOP_DOWN frame (GTAO's noise, likewise, follows the rows).
    pub m_ImageYDirection: AO_IMAGE_Y_RAW,
    /// Where the view axis (view-space x = y = 0) meets the image, in NDC of the image's rows:
    /// x from -1 (the left edge) to 1 (the right edge), y from -1 (row 0) to 1 (the last row).
    /// {0, 0} (default): a centred frustum. An off-centre one (an asymmetric VR eye, a tile of a
    /// larger view, TAA jitter) moves it; `AO_SetProjection` fills it from the matrix. Finite,
    /// within [-4, 4]; both techniques, read per frame.
    pub m_ProjectionCenter: AO_FLOAT2,
    /// GTAO: AO_GTAO_RESOLUTION, the grid the horizon pass and the denoiser run on: FULL, every
    /// pixel; HALF, the pixels (2x, 2y) with a depth-aware upsample after the denoiser (at
    /// 1920x1080, 0.38x FULL's GPU time); AUTO (default), HALF from 480x270 pixels up.
    /// Unlike the GTAO fields above, a change that changes the grid needs AO_Resize (AO_Render
    /// returns RESIZE_REQUIRED until then).
    pub m_GtaoResolution: AO_GTAO_RESOLUTION_RAW,

    /// The library's context: set by AO_Initialize, cleared by AO_Release. Never touch it. Every
    /// call checks it against the live contexts: one that is not live (a released desc, a copy
    /// of one, uninitialised memory) gets NOT_INITIALIZED, and AO_GetDefaultDesc overwrites it.
    /// This catches stale and garbage pointers, not a context released on one thread while
    /// another thread uses it (the threading rule forbids that).
    pub m_pOpaque: *mut c_void,
}
