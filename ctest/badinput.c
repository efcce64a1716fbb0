/*
 * The bad-input table of amd_ao: every entry point given one bad value at a time, on a device
 * the program owns (Vulkan 1.3 instance with VK_LAYER_KHRONOS_validation and synchronization
 * validation, a messenger counting every message), the way an engine would pass it.
 *
 * Each row of CASES is {name, mutation, expected code, entry point}. The mutation edits a copy
 * of a valid desc (or swaps in a never-initialised, released or never-resized one, or asks for
 * a NULL desc / NULL buffer). For every row the program checks:
 *   - the code is the expected one (no crash: the process survives to the next row);
 *   - no validation message (the program's messenger and AO_GetValidationMessageCount());
 *   - for AO_Render, the command buffer stays usable: a barrier is recorded before and after
 *     the failing call, then it is ended, submitted and waited for, which must succeed without
 *     a validation message;
 *   - the context still renders as before: a good AO_Render after the row gives the same bytes
 *     as the baseline frame (compared byte for byte).
 * The baseline itself is checked against the host-memory path of the same context (within
 * 1.5/255) and must show occlusion at the depth step, so a broken render cannot pass.
 *
 * What is not in the table, because the library cannot detect it: views of the wrong aspect,
 * type (2D array, 3D), format, size or sample count (Vulkan has no query of a view's
 * properties from its handle; the README states these as the caller's contract), and a
 * command buffer that is not recording (Vulkan has no query of a command buffer's state;
 * recording into one is undefined behaviour).
 *
 *   ./badinput              run the table (one line per row, then "N passed, N failed"; the
 *                           check that the validation layer is there is a `# setup ok:` line,
 *                           not counted)
 *   ./badinput --markdown   print the table as markdown (case | entry point | code); no device
 *
 * Environment: AO_BADINPUT_TIMEOUT (seconds before the watchdog aborts; 0 = none; default 60).
 */
#define _POSIX_C_SOURCE 200112L /* alarm */

#include "AMD_AO.h"
#include "vkutil.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <vulkan/vulkan.h>

/* ---- Results ------------------------------------------------------------------------------ */

/* A Vulkan call of the badinput itself failed: nothing after it can be trusted. */
#if defined(__GNUC__)
__attribute__((noreturn))
#endif
static void fatal(const char *what, VkResult r) { vku_fatal("badinput", what, r); }

/* ---- Vulkan objects ----------------------------------------------------------------------- */

static VkuGpu g;

static void begin_cmd(void) { VK_OK(vku_begin(g.cmd)); }

/* Ends, submits and waits; the first failing VkResult. */
static VkResult submit_and_wait(void)
{
    return vku_submit_and_wait(g.device, g.queue, g.cmd, g.fence, VKU_FENCE_TIMEOUT_NS);
}

/* ---- The frame ---------------------------------------------------------------------------- */

/* Small and not a multiple of the 32x32 tile. */
#define W 40u
#define H 24u
#define TEXELS ((size_t)W * H)
#define NEAR_PLANE 0.1f
#define FAR_PLANE 1000.0f

static const VkAccessFlags ATTACHMENT_RW = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;

static struct {
    Image depth;  /* D32_SFLOAT, kept in DEPTH_STENCIL_READ_ONLY_OPTIMAL after the upload */
    Image normal; /* R32G32B32A32_SFLOAT, kept in SHADER_READ_ONLY_OPTIMAL */
    Image out;    /* R8G8B8A8_UNORM */
    Buffer readback;
    float depth_host[TEXELS];
    float normal_host[TEXELS * 4];
} t;

/* Hardware depth of view z for the Vulkan [0,1] projection (1 = far). */
static float hw_depth(float z) { return FAR_PLANE * (z - NEAR_PLANE) / (z * (FAR_PLANE - NEAR_PLANE)); }

/* A wall at z = 5 with its right half stepped forward to z = 3.5 (occlusion at the step); the
   top four rows are sky (depth 1). Normals face the camera, AMD's encoding (n + 0.5). */
static void scene_fill(void)
{
    uint32_t x, y;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            size_t i = (size_t)y * W + x;
            t.depth_host[i] = y < 4 ? 1.0f : hw_depth(x < W / 2 ? 5.0f : 3.5f);
            t.normal_host[i * 4 + 0] = 0.5f;
            t.normal_host[i * 4 + 1] = 0.5f;
            t.normal_host[i * 4 + 2] = 0.0f;
            t.normal_host[i * 4 + 3] = 1.0f;
        }
}

/* Creates the images and uploads depth and normals once; they stay in their read layouts. */
static void targets_create(void)
{
    Buffer up;
    vku_gpu_image(&g, &t.depth, VK_FORMAT_D32_SFLOAT, W, H,
                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                  VK_IMAGE_ASPECT_DEPTH_BIT);
    vku_gpu_image(&g, &t.normal, VK_FORMAT_R32G32B32A32_SFLOAT, W, H, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_image(&g, &t.out, VK_FORMAT_R8G8B8A8_UNORM, W, H, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_buffer(&g, &t.readback, TEXELS * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    vku_gpu_buffer(&g, &up, TEXELS * 20, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    memcpy(up.mapped, t.depth_host, TEXELS * 4);
    memcpy((char *)up.mapped + TEXELS * 4, t.normal_host, TEXELS * 16);
    begin_cmd();
    vku_image_barrier(g.cmd, t.depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                       VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_image_barrier(g.cmd, t.normal.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                       VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_copy_to_image(g.cmd, up.buffer, 0, t.depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, W, H);
    vku_copy_to_image(g.cmd, up.buffer, TEXELS * 4, t.normal.image, VK_IMAGE_ASPECT_COLOR_BIT, W, H);
    vku_image_barrier(g.cmd, t.depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                       VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
    vku_image_barrier(g.cmd, t.normal.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                       VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
    VK_OK(submit_and_wait());
    vku_buffer_destroy(g.device, &up);
}

static void targets_destroy(void)
{
    vku_image_destroy(g.device, &t.depth);
    vku_image_destroy(g.device, &t.normal);
    vku_image_destroy(g.device, &t.out);
    vku_buffer_destroy(g.device, &t.readback);
}

/* Points a desc at the frame's views, in the layouts they are in (what a good frame passes). */
static void set_frame(AO_DESC *d)
{
    d->m_pDeviceContext = g.cmd;
    d->m_pSrvDepth = t.depth.view;
    d->m_SrvDepthLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    d->m_NormalOption = AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV;
    d->m_pSrvNormal = t.normal.view;
    d->m_SrvNormalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    d->m_pRtvOutputAO = t.out.view;
    d->m_RtvOutputFormat = VK_FORMAT_R8G8B8A8_UNORM;
    d->m_pRtvOutputImage = VK_NULL_HANDLE;
    d->m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    d->m_SrvSize.x = W;
    d->m_SrvSize.y = H;
    d->m_Camera.m_Aspect = (float)W / (float)H;
    d->m_Camera.m_NearPlane = NEAR_PLANE;
    d->m_Camera.m_FarPlane = FAR_PLANE;
}

/* One good engine frame: output to COLOR_ATTACHMENT_OPTIMAL, AO_Render, copy out. */
static AO_RETURN_CODE good_frame(const AO_DESC *d, uint8_t *rgba)
{
    AO_RETURN_CODE code;
    VkResult r;
    begin_cmd();
    vku_image_barrier(g.cmd, t.out.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0,
                       ATTACHMENT_RW, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
    code = AO_Render(d);
    if (code == AO_RETURN_CODE_SUCCESS) {
        vku_image_barrier(g.cmd, t.out.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                           VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                           VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
        vku_copy_from_image(g.cmd, t.out.image, VK_IMAGE_ASPECT_COLOR_BIT, W, H, t.readback.buffer);
        vku_host_read_barrier(g.cmd, t.readback.buffer);
    }
    r = submit_and_wait();
    if (r != VK_SUCCESS) fatal("submit of a good frame", r);
    if (code == AO_RETURN_CODE_SUCCESS) memcpy(rgba, t.readback.mapped, TEXELS * 4);
    return code;
}

/* ---- The table ------------------------------------------------------------------------------ */

typedef enum {
    EP_GET_DEFAULT_DESC,
    EP_INITIALIZE,
    EP_RESIZE,
    EP_RENDER,
    EP_CHANGE_LOW_RESOLUTION,
    EP_RELEASE,
    EP_RENDER_HOST_MEMORY,
    EP_GET_TIMINGS,
    EP_GET_DEVICE_NAME
} Entry;

static const char *const ENTRY_NAMES[] = {"AO_GetDefaultDesc", "AO_Initialize",          "AO_Resize",
                                          "AO_Render",         "AO_ChangeLowResolution", "AO_Release",
                                          "AO_RenderHostMemory", "AO_GetTimings",        "AO_GetDeviceName"};

/* What a mutation may change besides the desc: the other arguments of the entry point. */
typedef struct {
    const float *depth, *normals;
    float *ao;
    AO_TIMINGS *timings;
    char *name;
    uint32_t name_size;
} Args;

/* The descs a mutation may start from instead of the live one. */
static struct {
    AO_DESC fresh;    /* defaults + the engine's handles, never initialised */
    AO_DESC released; /* initialised on the engine device, then released */
    AO_DESC unsized;  /* initialised with m_pQueue NULL, never resized */
    void *stale;      /* the m_pOpaque `released` had: what a copy made before the release holds */
} base;

/* Returns the desc to pass (NULL: pass a NULL desc). `d` is a copy of the live desc. */
typedef AO_DESC *(*Mutation)(AO_DESC *d, Args *a);

typedef struct {
    const char *name;
    Mutation mutate;
    AO_RETURN_CODE expected;
    Entry entry;
} Case;

#define MUT(fn, ...)                                                                                \
    static AO_DESC *fn(AO_DESC *d, Args *a)                                                         \
    {                                                                                               \
        (void)a;                                                                                    \
        __VA_ARGS__;                                                                                \
        return d;                                                                                   \
    }

static AO_DESC *null_desc(AO_DESC *d, Args *a)
{
    (void)d;
    (void)a;
    return NULL;
}

/* Lifecycle. */
MUT(use_fresh, *d = base.fresh)
MUT(use_released, *d = base.released)
MUT(use_unsized, *d = base.unsized)
MUT(unchanged, (void)d)
MUT(opaque_stale, d->m_pOpaque = base.stale)
MUT(opaque_garbage, memset(&d->m_pOpaque, 0xAB, sizeof d->m_pOpaque))
MUT(all_garbage, memset(d, 0xAB, sizeof *d))
MUT(fresh_no_instance, *d = base.fresh; d->m_pInstance = VK_NULL_HANDLE)
MUT(fresh_no_physical, *d = base.fresh; d->m_pPhysicalDevice = VK_NULL_HANDLE)
MUT(fresh_no_instance_physical, *d = base.fresh; d->m_pInstance = VK_NULL_HANDLE; d->m_pPhysicalDevice = VK_NULL_HANDLE)
/* Handles and pointers. */
MUT(no_cmd, d->m_pDeviceContext = VK_NULL_HANDLE)
MUT(no_depth, d->m_pSrvDepth = VK_NULL_HANDLE)
MUT(no_output, d->m_pRtvOutputAO = VK_NULL_HANDLE)
MUT(no_normal, d->m_pSrvNormal = VK_NULL_HANDLE)
MUT(no_image_before_ne_after, d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
MUT(host_no_depth, a->depth = NULL)
MUT(host_no_ao, a->ao = NULL)
MUT(host_no_normals, a->normals = NULL)
MUT(timings_null, a->timings = NULL)
MUT(name_null, a->name = NULL)
MUT(name_size_0, a->name_size = 0)
/* Layouts. */
MUT(depth_layout_undefined, d->m_SrvDepthLayout = VK_IMAGE_LAYOUT_UNDEFINED)
MUT(depth_layout_transfer_dst, d->m_SrvDepthLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL)
MUT(depth_layout_attachment, d->m_SrvDepthLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
MUT(depth_layout_raw, d->m_SrvDepthLayout = (VkImageLayout)0x7fffffff)
MUT(normal_layout_undefined, d->m_SrvNormalLayout = VK_IMAGE_LAYOUT_UNDEFINED)
MUT(normal_layout_color, d->m_SrvNormalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL)
MUT(normal_layout_raw, d->m_SrvNormalLayout = (VkImageLayout)0x7fffffff)
MUT(out_layout_transfer_dst, d->m_RtvOutputLayoutBefore = d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL)
MUT(out_layout_shader_read, d->m_RtvOutputLayoutBefore = d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
MUT(out_layout_undefined, d->m_RtvOutputLayoutBefore = d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_UNDEFINED)
MUT(out_layout_raw, d->m_RtvOutputLayoutBefore = d->m_RtvOutputLayoutAfter = (VkImageLayout)0x7fffffff)
MUT(img_after_undefined, d->m_pRtvOutputImage = t.out.image; d->m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_UNDEFINED;
    d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_UNDEFINED)
MUT(img_after_preinitialized, d->m_pRtvOutputImage = t.out.image; d->m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_UNDEFINED;
    d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_PREINITIALIZED)
MUT(img_after_depth, d->m_pRtvOutputImage = t.out.image; d->m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_UNDEFINED;
    d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
MUT(img_before_preinitialized, d->m_pRtvOutputImage = t.out.image; d->m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_PREINITIALIZED;
    d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
MUT(img_before_raw, d->m_pRtvOutputImage = t.out.image; d->m_RtvOutputLayoutBefore = (VkImageLayout)0x7fffffff;
    d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
/* Sizes. */
MUT(width_0, d->m_SrvSize.x = 0)
MUT(height_0, d->m_SrvSize.y = 0)
MUT(width_over, d->m_SrvSize.x = g.properties.limits.maxImageDimension2D + 1)
MUT(height_over, d->m_SrvSize.y = g.properties.limits.maxImageDimension2D + 1)
MUT(size_max_u32, d->m_SrvSize.x = 0xffffffffu; d->m_SrvSize.y = 0xffffffffu)
MUT(size_other, d->m_SrvSize.x = W + 1)
/* The images' extents, when the engine gives them, must be m_SrvSize (the size the passes use). */
MUT(depth_extent_half, d->m_SrvDepthExtent.x = W / 2; d->m_SrvDepthExtent.y = H / 2)
MUT(output_extent_half, d->m_RtvOutputExtent.x = W / 2; d->m_RtvOutputExtent.y = H / 2)
MUT(output_extent_wider, d->m_RtvOutputExtent.x = W + 1; d->m_RtvOutputExtent.y = H)
MUT(host_normal_floats_5, d->m_HostNormalFloats = 5)
/* Enums: one past the last, and a raw 0x7fffffff (and below NONE for the signed ones). */
MUT(normal_option_2, d->m_NormalOption = 2)
MUT(normal_option_raw, d->m_NormalOption = 0x7fffffff)
MUT(normal_decode_3, d->m_NormalDecode = 3)
MUT(normal_decode_raw, d->m_NormalDecode = 0x7fffffff)
MUT(fov_mode_2, d->m_FovMode = 2)
MUT(fov_mode_raw, d->m_FovMode = 0x7fffffff)
MUT(upsample_2, d->m_UpsampleMode = 2)
MUT(upsample_raw, d->m_UpsampleMode = 0x7fffffff)
MUT(channels_16, d->m_OutputChannelsFlag = 16)
MUT(channels_raw, d->m_OutputChannelsFlag = 0x7fffffff)
MUT(layer0_process_4, d->m_LayerProcess[0] = 4)
MUT(layer1_process_raw, d->m_LayerProcess[1] = 0x7fffffff)
MUT(layer2_process_m2, d->m_LayerProcess[2] = -2)
MUT(layer0_samples_4, d->m_SampleCount[0] = 4)
MUT(layer1_samples_raw, d->m_SampleCount[1] = 0x7fffffff)
MUT(layer2_samples_u32, d->m_SampleCount[2] = 0x80000000u)
MUT(layer0_taps_3, d->m_TapType[0] = 3)
MUT(layer1_taps_raw, d->m_TapType[1] = 0x7fffffff)
MUT(layer0_blur_4, d->m_BilateralBlurRadius[0] = 4)
MUT(layer1_blur_m2, d->m_BilateralBlurRadius[1] = -2)
MUT(layer2_blur_raw, d->m_BilateralBlurRadius[2] = 0x7fffffff)
MUT(format_r8g8, d->m_RtvOutputFormat = VK_FORMAT_R8G8_UNORM)
MUT(format_d32, d->m_RtvOutputFormat = VK_FORMAT_D32_SFLOAT)
MUT(format_raw, d->m_RtvOutputFormat = (VkFormat)0x7fffffff)
/* Camera. */
MUT(fov_nan, d->m_Camera.m_Fov = NAN)
MUT(fov_inf, d->m_Camera.m_Fov = INFINITY)
MUT(fov_0, d->m_Camera.m_Fov = 0.0f)
MUT(fov_neg, d->m_Camera.m_Fov = -0.5f)
MUT(fov_pi, d->m_Camera.m_Fov = 3.14159274f)
MUT(fov_amd_undefined, d->m_Camera.m_Fov = 2.0f; d->m_Camera.m_Aspect = 1.6f)
MUT(aspect_nan, d->m_Camera.m_Aspect = NAN)
MUT(aspect_0, d->m_Camera.m_Aspect = 0.0f)
MUT(aspect_neg, d->m_Camera.m_Aspect = -1.0f)
MUT(aspect_inf, d->m_Camera.m_Aspect = INFINITY)
MUT(near_nan, d->m_Camera.m_NearPlane = NAN)
MUT(near_0, d->m_Camera.m_NearPlane = 0.0f)
MUT(near_neg, d->m_Camera.m_NearPlane = -0.1f)
MUT(far_nan, d->m_Camera.m_FarPlane = NAN)
MUT(far_inf, d->m_Camera.m_FarPlane = -INFINITY)
MUT(far_neg, d->m_Camera.m_FarPlane = -1000.0f)
MUT(depth_convention_2, d->m_DepthConvention = 2)
MUT(projection_2, d->m_Projection = 2)
MUT(precision_3, d->m_WorkingPrecision = 3)
MUT(ortho_inf_far, d->m_Projection = AO_PROJECTION_ORTHOGRAPHIC; d->m_Camera.m_FarPlane = INFINITY)
MUT(near_eq_far, d->m_Camera.m_FarPlane = d->m_Camera.m_NearPlane)
MUT(near_gt_far, d->m_Camera.m_NearPlane = 10.0f; d->m_Camera.m_FarPlane = 5.0f)
/* Layer parameters (layers 1 and 2 are off but still validated). */
MUT(fade_eq_discard, d->m_ViewDistanceFade[0] = d->m_ViewDistanceDiscard[0])
MUT(fade_gt_discard, d->m_ViewDistanceFade[1] = 200.0f)
MUT(fade_neg, d->m_ViewDistanceFade[0] = -1.0f)
MUT(fade_nan, d->m_ViewDistanceFade[2] = NAN)
MUT(discard_0, d->m_ViewDistanceDiscard[0] = 0.0f; d->m_ViewDistanceFade[0] = 0.0f)
MUT(discard_inf, d->m_ViewDistanceDiscard[0] = INFINITY)
MUT(scale_0, d->m_MultiResLayerScale[0] = 0.0f)
MUT(scale_neg, d->m_MultiResLayerScale[1] = -0.5f)
MUT(scale_over_1, d->m_MultiResLayerScale[0] = 1.0001f)
MUT(scale_nan, d->m_MultiResLayerScale[2] = NAN)
MUT(scale_inf, d->m_MultiResLayerScale[1] = INFINITY)
MUT(reject_neg, d->m_RejectRadius[0] = -0.8f)
MUT(reject_0, d->m_RejectRadius[1] = 0.0f)
MUT(reject_nan, d->m_RejectRadius[0] = NAN)
MUT(accept_neg, d->m_AcceptRadius[0] = -0.003f)
MUT(accept_nan, d->m_AcceptRadius[2] = NAN)
MUT(recip_fade_0, d->m_RecipFadeOutDist[0] = 0.0f)
MUT(recip_fade_nan, d->m_RecipFadeOutDist[1] = NAN)
MUT(intensity_nan, d->m_LinearIntensity[0] = NAN)
MUT(intensity_neg, d->m_LinearIntensity[0] = -0.6f)
MUT(normal_scale_neg, d->m_NormalScale[0] = -0.1f)
MUT(normal_scale_nan, d->m_NormalScale[1] = NAN)
MUT(pow_0, d->m_PowIntensity[0] = 0.0f)
MUT(pow_nan, d->m_PowIntensity[2] = NAN)
MUT(threshold_neg, d->m_DepthUpsampleThreshold[0] = -0.05f)
MUT(threshold_nan, d->m_DepthUpsampleThreshold[1] = NAN)
/* Configuration changes an entry point refuses. */
MUT(layer1_on, d->m_LayerProcess[1] = AO_LAYER_PROCESS_DEINTERLEAVE_NONE)
MUT(samples_changed, d->m_SampleCount[0] = AO_SAMPLE_COUNT_MEDIUM)
MUT(normals_off, d->m_NormalOption = AO_NORMAL_OPTION_NONE)
MUT(format_changed, d->m_RtvOutputFormat = VK_FORMAT_R8_UNORM)
MUT(layer0_changed, d->m_LayerProcess[0] = AO_LAYER_PROCESS_DEINTERLEAVE_2)

#define IA AO_RETURN_CODE_INVALID_ARGUMENT
#define IP AO_RETURN_CODE_INVALID_POINTER

static const Case CASES[] = {
    /* NULL desc, every entry point that takes one. */
    {"NULL desc", null_desc, IP, EP_GET_DEFAULT_DESC},
    {"NULL desc", null_desc, IP, EP_INITIALIZE},
    {"NULL desc", null_desc, IP, EP_RESIZE},
    {"NULL desc", null_desc, IP, EP_RENDER},
    {"NULL desc", null_desc, IP, EP_CHANGE_LOW_RESOLUTION},
    {"NULL desc", null_desc, IP, EP_RELEASE},
    {"NULL desc", null_desc, IP, EP_RENDER_HOST_MEMORY},
    {"NULL desc", null_desc, IP, EP_GET_TIMINGS},
    {"NULL desc", null_desc, IP, EP_GET_DEVICE_NAME},
    /* NULL handles and buffers. */
    {"m_pDevice set, m_pInstance NULL", fresh_no_instance, AO_RETURN_CODE_INVALID_DEVICE, EP_INITIALIZE},
    {"m_pDevice set, m_pPhysicalDevice NULL", fresh_no_physical, AO_RETURN_CODE_INVALID_DEVICE, EP_INITIALIZE},
    {"m_pDevice set, m_pInstance and m_pPhysicalDevice NULL", fresh_no_instance_physical, AO_RETURN_CODE_INVALID_DEVICE,
     EP_INITIALIZE},
    {"m_pDeviceContext NULL", no_cmd, AO_RETURN_CODE_INVALID_DEVICE_CONTEXT, EP_RENDER},
    {"m_pSrvDepth NULL", no_depth, IP, EP_RENDER},
    {"m_pRtvOutputAO NULL", no_output, IP, EP_RENDER},
    {"m_pSrvNormal NULL with READ_FROM_NORMAL_SRV", no_normal, IP, EP_RENDER},
    {"m_pRtvOutputImage NULL with Before != After", no_image_before_ne_after, IA, EP_RENDER},
    {"m_pQueue NULL at AO_Initialize", use_unsized, IP, EP_RENDER_HOST_MEMORY},
    {"depth buffer NULL", host_no_depth, IP, EP_RENDER_HOST_MEMORY},
    {"ao_out buffer NULL", host_no_ao, IP, EP_RENDER_HOST_MEMORY},
    {"normals buffer NULL with READ_FROM_NORMAL_SRV", host_no_normals, IP, EP_RENDER_HOST_MEMORY},
    {"timings NULL", timings_null, IP, EP_GET_TIMINGS},
    {"name NULL", name_null, IP, EP_GET_DEVICE_NAME},
    {"name size 0", name_size_0, IA, EP_GET_DEVICE_NAME},
    /* Layouts. */
    {"m_SrvDepthLayout UNDEFINED", depth_layout_undefined, IA, EP_RENDER},
    {"m_SrvDepthLayout TRANSFER_DST_OPTIMAL", depth_layout_transfer_dst, IA, EP_RENDER},
    {"m_SrvDepthLayout DEPTH_STENCIL_ATTACHMENT_OPTIMAL", depth_layout_attachment, IA, EP_RENDER},
    {"m_SrvDepthLayout 0x7fffffff", depth_layout_raw, IA, EP_RENDER},
    {"m_SrvNormalLayout UNDEFINED", normal_layout_undefined, IA, EP_RENDER},
    {"m_SrvNormalLayout COLOR_ATTACHMENT_OPTIMAL", normal_layout_color, IA, EP_RENDER},
    {"m_SrvNormalLayout 0x7fffffff", normal_layout_raw, IA, EP_RENDER},
    {"no image, output layouts TRANSFER_DST_OPTIMAL", out_layout_transfer_dst, IA, EP_RENDER},
    {"no image, output layouts SHADER_READ_ONLY_OPTIMAL", out_layout_shader_read, IA, EP_RENDER},
    {"no image, output layouts UNDEFINED", out_layout_undefined, IA, EP_RENDER},
    {"no image, output layouts 0x7fffffff", out_layout_raw, IA, EP_RENDER},
    {"image, m_RtvOutputLayoutAfter UNDEFINED", img_after_undefined, IA, EP_RENDER},
    {"image, m_RtvOutputLayoutAfter PREINITIALIZED", img_after_preinitialized, IA, EP_RENDER},
    {"image, m_RtvOutputLayoutAfter DEPTH_STENCIL_ATTACHMENT_OPTIMAL", img_after_depth, IA, EP_RENDER},
    {"image, m_RtvOutputLayoutBefore PREINITIALIZED", img_before_preinitialized, IA, EP_RENDER},
    {"image, m_RtvOutputLayoutBefore 0x7fffffff", img_before_raw, IA, EP_RENDER},
    /* Sizes. */
    {"m_SrvSize.x 0", width_0, IA, EP_RESIZE},
    {"m_SrvSize.y 0", height_0, IA, EP_RESIZE},
    {"m_SrvSize.x 0", width_0, IA, EP_RENDER},
    {"m_SrvSize.x maxImageDimension2D + 1", width_over, IA, EP_RESIZE},
    {"m_SrvSize.y maxImageDimension2D + 1", height_over, IA, EP_RESIZE},
    {"m_SrvSize 0xffffffff x 0xffffffff", size_max_u32, IA, EP_RESIZE},
    {"m_SrvSize.x maxImageDimension2D + 1", width_over, IA, EP_CHANGE_LOW_RESOLUTION},
    {"m_SrvSize differs from the last Resize", size_other, AO_RETURN_CODE_RESIZE_REQUIRED, EP_RENDER},
    {"m_SrvSize differs from the last Resize", size_other, IA, EP_CHANGE_LOW_RESOLUTION},
    {"m_SrvDepthExtent half of m_SrvSize", depth_extent_half, IA, EP_RESIZE},
    {"m_SrvDepthExtent half of m_SrvSize", depth_extent_half, IA, EP_RENDER},
    {"m_RtvOutputExtent half of m_SrvSize", output_extent_half, IA, EP_RESIZE},
    {"m_RtvOutputExtent half of m_SrvSize", output_extent_half, IA, EP_RENDER},
    {"m_RtvOutputExtent one wider than m_SrvSize", output_extent_wider, IA, EP_RENDER},
    {"m_HostNormalFloats 5", host_normal_floats_5, IA, EP_RENDER_HOST_MEMORY},
    /* Enums. */
    {"m_NormalOption 2", normal_option_2, IA, EP_RENDER},
    {"m_NormalOption 0x7fffffff", normal_option_raw, IA, EP_RESIZE},
    {"m_NormalDecode 3", normal_decode_3, IA, EP_RENDER},
    {"m_NormalDecode 0x7fffffff", normal_decode_raw, IA, EP_RESIZE},
    {"m_FovMode 2", fov_mode_2, IA, EP_RENDER},
    {"m_FovMode 0x7fffffff", fov_mode_raw, IA, EP_RESIZE},
    {"m_UpsampleMode 2", upsample_2, IA, EP_RENDER},
    {"m_UpsampleMode 0x7fffffff", upsample_raw, IA, EP_CHANGE_LOW_RESOLUTION},
    {"m_OutputChannelsFlag 16", channels_16, IA, EP_RENDER},
    {"m_OutputChannelsFlag 0x7fffffff", channels_raw, IA, EP_RESIZE},
    {"m_LayerProcess[0] 4", layer0_process_4, IA, EP_RENDER},
    {"m_LayerProcess[1] 0x7fffffff", layer1_process_raw, IA, EP_CHANGE_LOW_RESOLUTION},
    {"m_LayerProcess[2] -2", layer2_process_m2, IA, EP_RESIZE},
    {"m_SampleCount[0] 4", layer0_samples_4, IA, EP_RENDER},
    {"m_SampleCount[1] 0x7fffffff", layer1_samples_raw, IA, EP_CHANGE_LOW_RESOLUTION},
    {"m_SampleCount[2] 0x80000000", layer2_samples_u32, IA, EP_RESIZE},
    {"m_TapType[0] 3", layer0_taps_3, IA, EP_RENDER},
    {"m_TapType[1] 0x7fffffff", layer1_taps_raw, IA, EP_RESIZE},
    {"m_BilateralBlurRadius[0] 4", layer0_blur_4, IA, EP_RENDER},
    {"m_BilateralBlurRadius[1] -2", layer1_blur_m2, IA, EP_CHANGE_LOW_RESOLUTION},
    {"m_BilateralBlurRadius[2] 0x7fffffff", layer2_blur_raw, IA, EP_RESIZE},
    {"m_RtvOutputFormat R8G8_UNORM", format_r8g8, AO_RETURN_CODE_UNSUPPORTED_FORMAT, EP_RESIZE},
    {"m_RtvOutputFormat D32_SFLOAT", format_d32, AO_RETURN_CODE_UNSUPPORTED_FORMAT, EP_RESIZE},
    {"m_RtvOutputFormat 0x7fffffff", format_raw, AO_RETURN_CODE_UNSUPPORTED_FORMAT, EP_RESIZE},
    {"m_RtvOutputFormat 0x7fffffff", format_raw, AO_RETURN_CODE_RESIZE_REQUIRED, EP_RENDER},
    /* Camera. */
    {"m_Fov NaN", fov_nan, IA, EP_RENDER},
    {"m_Fov +Inf", fov_inf, IA, EP_RENDER},
    {"m_Fov 0", fov_0, IA, EP_RENDER},
    {"m_Fov -0.5", fov_neg, IA, EP_RESIZE},
    {"m_Fov pi", fov_pi, IA, EP_RENDER},
    {"m_Fov 2, m_Aspect 1.6 with AO_FOV_MODE_AMD", fov_amd_undefined, IA, EP_RENDER},
    {"m_Aspect NaN", aspect_nan, IA, EP_RENDER},
    {"m_Aspect 0", aspect_0, IA, EP_RENDER},
    {"m_Aspect -1", aspect_neg, IA, EP_RESIZE},
    {"m_Aspect +Inf", aspect_inf, IA, EP_RENDER},
    {"m_NearPlane NaN", near_nan, IA, EP_RENDER},
    {"m_NearPlane 0", near_0, IA, EP_RENDER},
    {"m_NearPlane -0.1", near_neg, IA, EP_RENDER_HOST_MEMORY},
    {"m_FarPlane NaN", far_nan, IA, EP_RENDER},
    {"m_FarPlane -Inf", far_inf, IA, EP_RENDER},
    {"m_DepthConvention 2", depth_convention_2, IA, EP_RESIZE},
    {"m_Projection 2", projection_2, IA, EP_RESIZE},
    {"m_WorkingPrecision 3", precision_3, IA, EP_RESIZE},
    {"orthographic with m_FarPlane +Inf", ortho_inf_far, IA, EP_RESIZE},
    {"m_FarPlane -1000", far_neg, IA, EP_RESIZE},
    {"m_FarPlane == m_NearPlane", near_eq_far, IA, EP_RENDER},
    {"m_NearPlane 10 > m_FarPlane 5", near_gt_far, IA, EP_RENDER_HOST_MEMORY},
    /* Layer parameters. */
    {"m_ViewDistanceFade[0] == m_ViewDistanceDiscard[0]", fade_eq_discard, IA, EP_RENDER},
    {"m_ViewDistanceFade[1] 200 > discard 100", fade_gt_discard, IA, EP_RESIZE},
    {"m_ViewDistanceFade[0] -1", fade_neg, IA, EP_RENDER},
    {"m_ViewDistanceFade[2] NaN", fade_nan, IA, EP_RENDER},
    {"m_ViewDistanceDiscard[0] 0", discard_0, IA, EP_RENDER},
    {"m_ViewDistanceDiscard[0] +Inf", discard_inf, IA, EP_RENDER},
    {"m_MultiResLayerScale[0] 0", scale_0, IA, EP_RENDER},
    {"m_MultiResLayerScale[1] -0.5", scale_neg, IA, EP_CHANGE_LOW_RESOLUTION},
    {"m_MultiResLayerScale[0] 1.0001", scale_over_1, IA, EP_RESIZE},
    {"m_MultiResLayerScale[2] NaN", scale_nan, IA, EP_RENDER},
    {"m_MultiResLayerScale[1] +Inf", scale_inf, IA, EP_RESIZE},
    {"m_RejectRadius[0] -0.8", reject_neg, IA, EP_RENDER},
    {"m_RejectRadius[1] 0", reject_0, IA, EP_RENDER},
    {"m_RejectRadius[0] NaN", reject_nan, IA, EP_RESIZE},
    {"m_AcceptRadius[0] -0.003", accept_neg, IA, EP_RENDER},
    {"m_AcceptRadius[2] NaN", accept_nan, IA, EP_RENDER},
    {"m_RecipFadeOutDist[0] 0", recip_fade_0, IA, EP_RENDER},
    {"m_RecipFadeOutDist[1] NaN", recip_fade_nan, IA, EP_RENDER},
    {"m_LinearIntensity[0] NaN", intensity_nan, IA, EP_RENDER},
    {"m_LinearIntensity[0] -0.6", intensity_neg, IA, EP_RENDER_HOST_MEMORY},
    {"m_NormalScale[0] -0.1", normal_scale_neg, IA, EP_RENDER},
    {"m_NormalScale[1] NaN", normal_scale_nan, IA, EP_RENDER},
    {"m_PowIntensity[0] 0", pow_0, IA, EP_RENDER},
    {"m_PowIntensity[2] NaN", pow_nan, IA, EP_RENDER},
    {"m_DepthUpsampleThreshold[0] -0.05", threshold_neg, IA, EP_RENDER},
    {"m_DepthUpsampleThreshold[1] NaN", threshold_nan, IA, EP_CHANGE_LOW_RESOLUTION},
    /* Configuration changed since the last Resize. */
    {"layer 1 turned on without Resize", layer1_on, AO_RETURN_CODE_RESIZE_REQUIRED, EP_RENDER},
    {"m_SampleCount[0] changed without Resize", samples_changed, AO_RETURN_CODE_RESIZE_REQUIRED, EP_RENDER},
    {"m_NormalOption changed without Resize", normals_off, AO_RETURN_CODE_RESIZE_REQUIRED, EP_RENDER},
    {"m_RtvOutputFormat changed without Resize", format_changed, AO_RETURN_CODE_RESIZE_REQUIRED, EP_RENDER},
    {"layer 0 changed", layer0_changed, IA, EP_CHANGE_LOW_RESOLUTION},
    /* Lifecycle. */
    {"never initialised", use_fresh, AO_RETURN_CODE_NOT_INITIALIZED, EP_RENDER},
    {"never initialised", use_fresh, AO_RETURN_CODE_NOT_INITIALIZED, EP_RESIZE},
    {"never initialised", use_fresh, AO_RETURN_CODE_NOT_INITIALIZED, EP_CHANGE_LOW_RESOLUTION},
    {"never initialised", use_fresh, AO_RETURN_CODE_NOT_INITIALIZED, EP_RENDER_HOST_MEMORY},
    {"never initialised", use_fresh, AO_RETURN_CODE_NOT_INITIALIZED, EP_GET_TIMINGS},
    {"never initialised", use_fresh, AO_RETURN_CODE_SUCCESS, EP_RELEASE},
    {"after AO_Release", use_released, AO_RETURN_CODE_NOT_INITIALIZED, EP_RENDER},
    {"after AO_Release", use_released, AO_RETURN_CODE_NOT_INITIALIZED, EP_RESIZE},
    {"after AO_Release", use_released, AO_RETURN_CODE_NOT_INITIALIZED, EP_GET_DEVICE_NAME},
    {"after AO_Release (Release twice)", use_released, AO_RETURN_CODE_SUCCESS, EP_RELEASE},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_NOT_INITIALIZED, EP_RENDER},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_NOT_INITIALIZED, EP_RESIZE},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_NOT_INITIALIZED, EP_CHANGE_LOW_RESOLUTION},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_NOT_INITIALIZED, EP_RENDER_HOST_MEMORY},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_NOT_INITIALIZED, EP_GET_TIMINGS},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_NOT_INITIALIZED, EP_GET_DEVICE_NAME},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_SUCCESS, EP_RELEASE},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_SUCCESS, EP_INITIALIZE},
    {"m_pOpaque of a released desc", opaque_stale, AO_RETURN_CODE_SUCCESS, EP_GET_DEFAULT_DESC},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_NOT_INITIALIZED, EP_RENDER},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_NOT_INITIALIZED, EP_RESIZE},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_NOT_INITIALIZED, EP_CHANGE_LOW_RESOLUTION},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_NOT_INITIALIZED, EP_RENDER_HOST_MEMORY},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_NOT_INITIALIZED, EP_GET_TIMINGS},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_NOT_INITIALIZED, EP_GET_DEVICE_NAME},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_SUCCESS, EP_RELEASE},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_SUCCESS, EP_INITIALIZE},
    {"m_pOpaque garbage (0xAB…)", opaque_garbage, AO_RETURN_CODE_SUCCESS, EP_GET_DEFAULT_DESC},
    {"every byte 0xAB (uninitialised memory)", all_garbage, AO_RETURN_CODE_SUCCESS, EP_GET_DEFAULT_DESC},
    {"already initialised (Initialize twice)", unchanged, AO_RETURN_CODE_ALREADY_INITIALIZED, EP_INITIALIZE},
    {"holds a context", unchanged, AO_RETURN_CODE_ALREADY_INITIALIZED, EP_GET_DEFAULT_DESC},
    {"before any AO_Resize", use_unsized, AO_RETURN_CODE_RESIZE_REQUIRED, EP_RENDER},
    {"before any AO_Resize", use_unsized, AO_RETURN_CODE_RESIZE_REQUIRED, EP_CHANGE_LOW_RESOLUTION},
    {"before any frame", use_unsized, AO_RETURN_CODE_NOT_READY, EP_GET_TIMINGS},
    {"same size again (state unchanged)", unchanged, AO_RETURN_CODE_SUCCESS, EP_RESIZE},
};

#define CASE_COUNT (sizeof CASES / sizeof CASES[0])

static void print_markdown(void)
{
    size_t i;
    printf("| case | entry point | code |\n|---|---|---|\n");
    for (i = 0; i < CASE_COUNT; i++)
        printf("| %s | %s | %s |\n", CASES[i].name, ENTRY_NAMES[CASES[i].entry], vku_code_name(CASES[i].expected));
}

/* ---- Running a row ------------------------------------------------------------------------- */

static unsigned all_messages(void) { return vku_validation_messages + AO_GetValidationMessageCount(); }

static AO_RETURN_CODE call(const Case *c, AO_DESC *p, Args *a, VkResult *cmd_result)
{
    AO_RETURN_CODE code = AO_RETURN_CODE_FAIL;
    *cmd_result = VK_SUCCESS;
    switch (c->entry) {
    case EP_GET_DEFAULT_DESC: code = AO_GetDefaultDesc(p); break;
    case EP_INITIALIZE: code = AO_Initialize(p); break;
    case EP_RESIZE: code = AO_Resize(p); break;
    case EP_CHANGE_LOW_RESOLUTION: code = AO_ChangeLowResolution(p); break;
    case EP_RELEASE: code = AO_Release(p); break;
    case EP_RENDER_HOST_MEMORY: code = AO_RenderHostMemory(p, a->depth, a->normals, a->ao); break;
    case EP_GET_TIMINGS: code = AO_GetTimings(p, a->timings); break;
    case EP_GET_DEVICE_NAME: code = AO_GetDeviceName(p, a->name, a->name_size); break;
    case EP_RENDER:
        /* The engine's own commands around the failing call: the buffer must stay usable. */
        begin_cmd();
        vku_image_barrier(g.cmd, t.out.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0,
                           ATTACHMENT_RW, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
        code = AO_Render(p);
        vku_image_barrier(g.cmd, t.out.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                           VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                           VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
        *cmd_result = submit_and_wait();
        break;
    }
    return code;
}

static void run_case(size_t index, AO_DESC *live, const uint8_t *baseline, uint8_t *rgba, float *ao)
{
    const Case *c = &CASES[index];
    AO_DESC copy = *live, *p;
    AO_TIMINGS timings;
    char device_name[64];
    Args a;
    AO_RETURN_CODE code, after;
    VkResult cmd_result;
    unsigned before = all_messages();
    char name[200];
    char problems[400] = "";
    size_t n = 0;

    a.depth = t.depth_host;
    a.normals = t.normal_host;
    a.ao = ao;
    a.timings = &timings;
    a.name = device_name;
    a.name_size = sizeof device_name;
    p = c->mutate(&copy, &a);
    code = call(c, p, &a, &cmd_result);

    /* A bad Initialize that succeeded would hold a context of its own: release it. */
    if (c->entry == EP_INITIALIZE && p && code == AO_RETURN_CODE_SUCCESS && p->m_pOpaque && p->m_pOpaque != live->m_pOpaque)
        AO_Release(p);

    if (code != c->expected)
        n += (size_t)snprintf(problems + n, sizeof problems - n, " got %s (%u);", vku_code_name(code), (unsigned)code);
    if (cmd_result != VK_SUCCESS && n < sizeof problems)
        n += (size_t)snprintf(problems + n, sizeof problems - n, " ending/submitting the command buffer gave %d;",
                              (int)cmd_result);
    if (all_messages() != before && n < sizeof problems)
        n += (size_t)snprintf(problems + n, sizeof problems - n, " %u validation message(s);", all_messages() - before);

    /* The live context still renders what it rendered before. */
    before = all_messages();
    after = good_frame(live, rgba);
    if (after != AO_RETURN_CODE_SUCCESS && n < sizeof problems)
        n += (size_t)snprintf(problems + n, sizeof problems - n, " the good frame after it gave %s;", vku_code_name(after));
    else if (memcmp(rgba, baseline, TEXELS * 4) != 0 && n < sizeof problems) {
        size_t i, diff = 0;
        for (i = 0; i < TEXELS * 4; i++) diff += rgba[i] != baseline[i];
        n += (size_t)snprintf(problems + n, sizeof problems - n, " the good frame after it differs from the baseline in %zu bytes;",
                              diff);
    }
    if (all_messages() != before && n < sizeof problems)
        n += (size_t)snprintf(problems + n, sizeof problems - n, " %u validation message(s) in the good frame;",
                              all_messages() - before);

    snprintf(name, sizeof name, "%s: %s is %s", ENTRY_NAMES[c->entry], c->name, vku_code_name(c->expected));
    vku_report(n == 0, name, "%s", problems);
}

/* ---- Main ---------------------------------------------------------------------------------- */

static void engine_desc(AO_DESC *d)
{
    memset(d, 0, sizeof *d);
    if (AO_GetDefaultDesc(d) != AO_RETURN_CODE_SUCCESS) fatal("AO_GetDefaultDesc", VK_ERROR_UNKNOWN);
    /* One layer (AMD's sample's set-up): the configuration changes below turn layer 1 on. */
    d->m_LayerProcess[1] = d->m_LayerProcess[2] = AO_LAYER_PROCESS_NONE;
    vku_desc_set_device(d, &g, NULL);
    set_frame(d);
}

int main(int argc, char **argv)
{
    const char *timeout_env = getenv("AO_BADINPUT_TIMEOUT");
    unsigned timeout = timeout_env ? (unsigned)strtoul(timeout_env, NULL, 10) : 60u;
    static uint8_t baseline[TEXELS * 4], again[TEXELS * 4], rgba[TEXELS * 4];
    static float host[TEXELS], scratch[TEXELS];
    AO_DESC live;
    AO_RETURN_CODE code;
    size_t i, bad = 0, occluded = 0;

    if (argc == 2 && strcmp(argv[1], "--markdown") == 0) {
        print_markdown();
        return 0;
    }
    if (argc != 1) {
        fprintf(stderr, "usage: %s [--markdown]\n", argv[0]);
        return 2;
    }
    if (timeout) alarm(timeout);

    {
        VkuOptions o = vku_options("badinput");
        vku_gpu_create(&g, &o);
    }
    scene_fill();
    targets_create();

    engine_desc(&live);
    if (AO_Initialize(&live) != AO_RETURN_CODE_SUCCESS || AO_Resize(&live) != AO_RETURN_CODE_SUCCESS)
        fatal("AO_Initialize / AO_Resize of the live desc", VK_ERROR_UNKNOWN);
    engine_desc(&base.fresh);
    engine_desc(&base.released);
    /* unsized is made before released is freed, so its context cannot reuse the stale address. */
    engine_desc(&base.unsized);
    base.unsized.m_pQueue = VK_NULL_HANDLE;
    vku_report(AO_Initialize(&base.unsized) == AO_RETURN_CODE_SUCCESS, "set-up: a desc initialised without m_pQueue",
           "AO_Initialize failed");
    vku_report(AO_Initialize(&base.released) == AO_RETURN_CODE_SUCCESS && (base.stale = base.released.m_pOpaque) != NULL &&
                   AO_Release(&base.released) == AO_RETURN_CODE_SUCCESS && base.released.m_pOpaque == NULL,
           "set-up: a desc initialised and released", "Initialize / Release failed");

    /* The baseline: deterministic, equal to the host path, occluded at the step. */
    vku_report(good_frame(&live, baseline) == AO_RETURN_CODE_SUCCESS && good_frame(&live, again) == AO_RETURN_CODE_SUCCESS &&
               memcmp(baseline, again, sizeof baseline) == 0,
           "baseline: two good frames give the same bytes", "they differ or failed");
    /* The host path's code is part of the comparison: a failed call leaves nothing to compare. */
    code = AO_RenderHostMemory(&live, t.depth_host, t.normal_host, host);
    for (i = 0; i < TEXELS; i++) {
        if (!(fabs(baseline[i * 4] / 255.0 - host[i]) <= 1.5 / 255.0)) bad++;
        if (baseline[i * 4] < 250) occluded++;
    }
    vku_report(code == AO_RETURN_CODE_SUCCESS && bad == 0, "baseline: engine frame == host path within 1.5/255",
               "AO_RenderHostMemory gave %s; %zu of %zu pixels differ", vku_code_name(code), bad, TEXELS);
    vku_report(occluded > 0 && baseline[0] == 255, "baseline: sky is 255 and the step is occluded",
           "%zu pixels below 250, sky %u", occluded, (unsigned)baseline[0]);
    printf("# %zu rows; baseline: %zu of %zu pixels below 250/255\n", CASE_COUNT, occluded, TEXELS);

    for (i = 0; i < CASE_COUNT; i++) run_case(i, &live, baseline, rgba, scratch);

    vku_report(AO_Release(&base.unsized) == AO_RETURN_CODE_SUCCESS && AO_Release(&live) == AO_RETURN_CODE_SUCCESS,
           "release the contexts", "AO_Release failed");
    vku_report(all_messages() == 0, "no validation message in the whole run", "%u message(s)", all_messages());
    targets_destroy();
    vku_gpu_destroy(&g);
    vku_summary();
    return vku_failed ? 1 : 0;
}
