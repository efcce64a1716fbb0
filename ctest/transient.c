/*
 * Transient views, as a render-graph engine makes them: every frame a new depth view and a new
 * normal view are created, used by AO_Render and destroyed once that frame's fence has
 * signalled; every 7th frame the depth image itself is new (uploaded in the frame's command
 * buffer; the old one is destroyed once the last frame that read it is done). 500 frames, 3
 * in flight, no AO_Resize after the first. Run twice: with VK_LAYER_KHRONOS_validation and
 * without it (without the layer the driver's raw handles are used, and a destroyed view's
 * handle value comes back for a new one, so a descriptor kept per view would read a stale
 * view).
 *
 * Checks, each pass: every AO_Render succeeds; every frame's AO is the first frame's, byte for
 * byte (the same scene each frame); the first frame is occluded at the steps and 255 in the
 * sky; AO_GetMemoryUsage is the same after every frame from the 4th on; no validation message
 * (with the layer; the library's own count too). First, a device without
 * VK_KHR_push_descriptor must get UNSUPPORTED_DEVICE from AO_Initialize. Prints the median and 90th percentile of
 * AO_Render's time (its recording into the engine's command buffer while earlier frames run),
 * the calling thread's CPU time and the wall time (which includes the time lavapipe's threads,
 * running the frames in flight on the same cores, take the CPU away), and the device.
 *
 * Output: one line per check, then `N passed, N failed`; non-zero exit status on any failure.
 * Environment: AO_TRANSIENT_TIMEOUT (watchdog seconds, 0 = none, default 120),
 * AO_TRANSIENT_FRAMES (default 500), AO_TRANSIENT_VALIDATION (1: only the pass with the layer, 0:
 * only the one without; unset: both).
 */
#define _POSIX_C_SOURCE 200112L /* alarm, clock_gettime */

#include "AMD_AO.h"
#include "vkutil.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <vulkan/vulkan.h>

#define W 160u
#define H 120u
#define TEXELS ((size_t)W * H)
#define IN_FLIGHT 3
#define NEW_DEPTH_EVERY 7
#define NEAR_PLANE 0.1f
#define FAR_PLANE 100.0f

static void fatal(const char *what, VkResult r) { vku_fatal("transient", what, r); }

static VkuGpu g;

/* One depth image and the last frame that reads it. */
typedef struct {
    Image img;
    int last_frame;
} Depth;

/* What one frame slot holds until its fence has signalled. */
typedef struct {
    VkCommandBuffer cmd;
    VkFence fence;
    int frame; /* -1: never submitted */
    VkImageView depth_view, normal_view;
    Image out; /* R8G8B8A8_UNORM */
    Buffer readback;
} Slot;

/* Hardware depth of view z for the Vulkan [0,1] projection (1 = far). */
static float hw_depth(float z) { return FAR_PLANE * (z - NEAR_PLANE) / (z * (FAR_PLANE - NEAR_PLANE)); }

/* Three vertical bands stepping towards the camera (z = 6, 4.5, 3) below 6 rows of sky; the
   normals face the camera (AMD's encoding, n + 0.5). */
static void scene_fill(float *depth, float *normal)
{
    uint32_t x, y;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            size_t i = (size_t)y * W + x;
            depth[i] = y < 6 ? 1.0f : hw_depth(6.0f - 1.5f * (float)(x * 3 / W));
            normal[i * 4 + 0] = 0.5f;
            normal[i * 4 + 1] = 0.5f;
            normal[i * 4 + 2] = 0.0f;
            normal[i * 4 + 3] = 1.0f;
        }
}

static VkImageView view_of(VkImage image, VkFormat format, VkImageAspectFlags aspect)
{
    VkImageViewCreateInfo info;
    VkImageView v;
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
    info.image = image;
    info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    info.format = format;
    info.subresourceRange.aspectMask = aspect;
    info.subresourceRange.levelCount = 1;
    info.subresourceRange.layerCount = 1;
    VK_OK(vkCreateImageView(g.device, &info, NULL, &v));
    return v;
}

/* Records the upload of `staging` (at `offset`) into `image`, left in SHADER_READ_ONLY_OPTIMAL
   for the library's compute reads. */
static void record_upload(VkCommandBuffer cmd, VkBuffer staging, VkDeviceSize offset, VkImage image)
{
    const VkImageAspectFlags c = VK_IMAGE_ASPECT_COLOR_BIT;
    vku_image_barrier(cmd, image, c, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                      VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_copy_to_image(cmd, staging, offset, image, c, W, H);
    vku_image_barrier(cmd, image, c, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                      VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
}

static void new_depth(Depth *d)
{
    vku_gpu_image(&g, &d->img, VK_FORMAT_R32_SFLOAT, W, H, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    d->last_frame = -1;
}

static double us(const struct timespec *a, const struct timespec *b)
{
    return (double)(b->tv_sec - a->tv_sec) * 1e6 + (double)(b->tv_nsec - a->tv_nsec) * 1e-3;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One pass of `frames` frames on a device with or without the validation layer. */
static void run_pass(int validation, int frames)
{
    static float depth_host[TEXELS], normal_host[TEXELS * 4];
    static uint8_t first[TEXELS * 4];
    const char *name = validation ? "with the validation layer" : "without the validation layer";
    Depth depths[2]; /* the current one and the one being retired */
    int current = 0, have_first = 0, f, s, render_failures = 0, mismatches = 0, first_mismatch = -1;
    int memory_changes = 0;
    uint64_t memory = 0, bytes = 0;
    double *times = calloc((size_t)frames, sizeof *times), *cpu = calloc((size_t)frames, sizeof *cpu);
    unsigned messages_before = vku_validation_messages, library_before = AO_GetValidationMessageCount();
    Slot slots[IN_FLIGHT];
    Image normal;
    Buffer staging;
    AO_DESC desc;
    AO_RETURN_CODE code;
    VkuOptions o = vku_options("transient");

    if (!times || !cpu) fatal("calloc (times)", VK_ERROR_OUT_OF_HOST_MEMORY);
    o.validation = validation;
    vku_gpu_create(&g, &o);
    scene_fill(depth_host, normal_host);
    vku_gpu_buffer(&g, &staging, TEXELS * 20, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    memcpy(staging.mapped, depth_host, TEXELS * 4);
    memcpy((char *)staging.mapped + TEXELS * 4, normal_host, TEXELS * 16);
    vku_gpu_image(&g, &normal, VK_FORMAT_R32G32B32A32_SFLOAT, W, H, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    memset(depths, 0, sizeof depths);
    for (s = 0; s < IN_FLIGHT; s++) {
        Slot *sl = &slots[s];
        memset(sl, 0, sizeof *sl);
        sl->frame = -1;
        VK_OK(vku_command_buffer(g.device, g.pool, &sl->cmd));
        VK_OK(vku_fence(g.device, &sl->fence));
        vku_gpu_image(&g, &sl->out, VK_FORMAT_R8G8B8A8_UNORM, W, H,
                      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
        vku_gpu_buffer(&g, &sl->readback, TEXELS * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    }

    memset(&desc, 0, sizeof desc);
    if (AO_GetDefaultDesc(&desc) != AO_RETURN_CODE_SUCCESS) fatal("AO_GetDefaultDesc", VK_ERROR_UNKNOWN);
    desc.m_LayerProcess[1] = desc.m_LayerProcess[2] = AO_LAYER_PROCESS_NONE;
    vku_desc_set_device(&desc, &g, "AO_TRANSIENT_VERBOSE");
    desc.m_NormalOption = AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV;
    desc.m_RtvOutputFormat = VK_FORMAT_R8G8B8A8_UNORM;
    desc.m_SrvSize.x = W;
    desc.m_SrvSize.y = H;
    desc.m_Camera.m_Aspect = (float)W / (float)H;
    desc.m_Camera.m_NearPlane = NEAR_PLANE;
    desc.m_Camera.m_FarPlane = FAR_PLANE;
    code = AO_Initialize(&desc);
    if (code == AO_RETURN_CODE_SUCCESS) code = AO_Resize(&desc);
    vku_report(code == AO_RETURN_CODE_SUCCESS, "AO_Initialize and AO_Resize", "%s (%s)", vku_code_name(code), name);
    if (code != AO_RETURN_CODE_SUCCESS) fatal("the set-up", VK_ERROR_UNKNOWN);

    for (f = 0; f < frames + IN_FLIGHT; f++) {
        Slot *sl = &slots[f % IN_FLIGHT];
        struct timespec t0, t1, c0, c1;
        if (sl->frame >= 0) {
            /* The slot's last frame is done: check its AO, free its views (and a depth image
               no frame reads any more). */
            VK_OK(vku_wait_reset(g.device, sl->fence, VKU_FENCE_TIMEOUT_NS));
            if (!have_first) {
                memcpy(first, sl->readback.mapped, sizeof first);
                have_first = 1;
            } else if (memcmp(first, sl->readback.mapped, sizeof first) != 0) {
                if (first_mismatch < 0) first_mismatch = sl->frame;
                mismatches++;
            }
            vkDestroyImageView(g.device, sl->depth_view, NULL);
            vkDestroyImageView(g.device, sl->normal_view, NULL);
            if (depths[1 - current].img.image && depths[1 - current].last_frame <= sl->frame) {
                vku_image_destroy(g.device, &depths[1 - current].img);
                memset(&depths[1 - current], 0, sizeof depths[1 - current]);
            }
            if (AO_GetMemoryUsage(&desc, &bytes) != AO_RETURN_CODE_SUCCESS) fatal("AO_GetMemoryUsage", VK_ERROR_UNKNOWN);
            if (sl->frame == IN_FLIGHT) memory = bytes;
            else if (sl->frame > IN_FLIGHT && bytes != memory) memory_changes++;
            sl->frame = -1;
        }
        if (f >= frames) continue;

        VK_OK(vku_begin(sl->cmd));
        if (f % NEW_DEPTH_EVERY == 0) {
            /* The previous depth image is retired (frames in flight still read it); the one
               retired before must be gone by now (every frame older than 3 is done). */
            if (depths[1 - current].img.image) fatal("a retired depth image is still alive", VK_ERROR_UNKNOWN);
            if (f > 0) current = 1 - current;
            new_depth(&depths[current]);
            record_upload(sl->cmd, staging.buffer, 0, depths[current].img.image);
        }
        if (f == 0) record_upload(sl->cmd, staging.buffer, TEXELS * 4, normal.image);
        depths[current].last_frame = f;
        sl->depth_view = view_of(depths[current].img.image, VK_FORMAT_R32_SFLOAT, VK_IMAGE_ASPECT_COLOR_BIT);
        sl->normal_view = view_of(normal.image, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_ASPECT_COLOR_BIT);

        desc.m_pDeviceContext = sl->cmd;
        desc.m_pSrvDepth = sl->depth_view;
        desc.m_SrvDepthLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        desc.m_pSrvNormal = sl->normal_view;
        desc.m_SrvNormalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        desc.m_pRtvOutputAO = sl->out.view;
        desc.m_pRtvOutputImage = sl->out.image;
        desc.m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_UNDEFINED;
        desc.m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
        code = AO_Render(&desc);
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        times[f] = us(&t0, &t1);
        cpu[f] = us(&c0, &c1);
        if (code != AO_RETURN_CODE_SUCCESS) {
            if (render_failures++ == 0) printf("# frame %d: AO_Render returned %s\n", f, vku_code_name(code));
        } else {
            vku_copy_from_image(sl->cmd, sl->out.image, VK_IMAGE_ASPECT_COLOR_BIT, W, H, sl->readback.buffer);
            vku_host_read_barrier(sl->cmd, sl->readback.buffer);
        }
        VK_OK(vkEndCommandBuffer(sl->cmd));
        VK_OK(vku_submit(g.queue, sl->cmd, sl->fence));
        sl->frame = f;
    }

    vku_report(render_failures == 0, "every AO_Render succeeds", "%d of %d failed (%s)", render_failures, frames, name);
    {
        size_t i, occluded = 0;
        for (i = 0; i < TEXELS; i++)
            if (first[i * 4] < 250) occluded++;
        vku_report(have_first && first[0] == 255 && occluded > TEXELS / 200, "the first frame: sky 255, the steps occluded",
                   "sky %u, %zu of %zu pixels below 250 (%s)", (unsigned)first[0], occluded, TEXELS, name);
    }
    vku_report(mismatches == 0, "every frame's AO is the first frame's, byte for byte",
               "%d frames differ, the first at frame %d (%s)", mismatches, first_mismatch, name);
    vku_report(memory_changes == 0 && memory > 0, "AO_GetMemoryUsage is flat after the first frames",
               "%d changes from %llu bytes (%s)", memory_changes, (unsigned long long)memory, name);
    qsort(times, (size_t)frames, sizeof *times, cmp_double);
    qsort(cpu, (size_t)frames, sizeof *cpu, cmp_double);
    printf("# %s: AO_Render over %d frames (%ux%u, one layer, normals, %d in flight; device: %s): the calling thread's "
           "CPU time median %.1f us, p90 %.1f us; wall time median %.1f us, p90 %.1f us\n",
           name, frames, W, H, IN_FLIGHT, g.properties.deviceName, cpu[frames / 2], cpu[frames * 9 / 10], times[frames / 2],
           times[frames * 9 / 10]);
    free(times);
    free(cpu);

    vku_report(AO_Release(&desc) == AO_RETURN_CODE_SUCCESS, "AO_Release", "failed (%s)", name);
    for (s = 0; s < IN_FLIGHT; s++) {
        vku_image_destroy(g.device, &slots[s].out);
        vku_buffer_destroy(g.device, &slots[s].readback);
        vkDestroyFence(g.device, slots[s].fence, NULL);
    }
    for (s = 0; s < 2; s++)
        if (depths[s].img.image) vku_image_destroy(g.device, &depths[s].img);
    vku_image_destroy(g.device, &normal);
    vku_buffer_destroy(g.device, &staging);
    vku_gpu_destroy(&g);
    vku_report(AO_GetValidationMessageCount() == library_before, "no validation message on the library's side",
               "%u (%s)", AO_GetValidationMessageCount() - library_before, name);
    if (validation) {
        unsigned n = vku_validation_messages - messages_before;
        vku_report(n == 0, "no validation message", "%u message(s), printed above (%s)", n, name);
    }
}

/* A device without VK_KHR_push_descriptor (through the validation layer, whose
   vkGetDeviceProcAddr must not hand out the command either) is refused at AO_Initialize. */
static void refused_without_the_extension(void)
{
    AO_DESC desc;
    AO_RETURN_CODE code;
    VkuOptions o = vku_options("transient");
    o.no_push_descriptor = 1;
    vku_gpu_create(&g, &o);
    memset(&desc, 0, sizeof desc);
    if (AO_GetDefaultDesc(&desc) != AO_RETURN_CODE_SUCCESS) fatal("AO_GetDefaultDesc", VK_ERROR_UNKNOWN);
    vku_desc_set_device(&desc, &g, "AO_TRANSIENT_VERBOSE");
    code = AO_Initialize(&desc);
    vku_expect_code("a device without VK_KHR_push_descriptor: AO_Initialize", code, AO_RETURN_CODE_UNSUPPORTED_DEVICE);
    if (code == AO_RETURN_CODE_SUCCESS) AO_Release(&desc);
    vku_gpu_destroy(&g);
}

int main(void)
{
    const char *timeout_env = getenv("AO_TRANSIENT_TIMEOUT"), *frames_env = getenv("AO_TRANSIENT_FRAMES");
    const char *only = getenv("AO_TRANSIENT_VALIDATION");
    unsigned timeout = timeout_env ? (unsigned)strtoul(timeout_env, NULL, 10) : 120u;
    int frames = frames_env ? atoi(frames_env) : 500;
    if (frames < 2 * IN_FLIGHT) frames = 2 * IN_FLIGHT;
    if (timeout) alarm(timeout);
    refused_without_the_extension();
    if (!only || strcmp(only, "1") == 0) run_pass(1, frames);
    if (!only || strcmp(only, "0") == 0) run_pass(0, frames);
    vku_summary();
    return vku_failed ? 1 : 0;
}
