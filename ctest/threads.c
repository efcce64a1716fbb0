/*
 * Several amd_ao contexts on several threads at once, as the README's threading rule allows:
 * a context is used by one thread at a time, several contexts by several threads.
 *
 * (a) The embedded device: THREADS threads, each with its own context (m_pDevice NULL),
 *     run AO_Resize + AO_RenderHostMemory over the four scenes (64x48 ... 160x120, each a
 *     wall with a slot between two bars and sky above) in turn. The process has one embedded
 *     device, shared by every such context and kept here by a context of the main thread:
 *     every thread's m_pDevice must be that one, and the library synchronises its queue.
 *     Every result must equal, within 1/255, the same scene rendered beforehand by one
 *     context on the main thread alone.
 * (b) One engine device: the test creates the instance (validation layer with
 *     synchronization validation, a messenger counting messages) and a device with one queue.
 *     THREADS threads each have their own context on it (m_pDevice set), their own images,
 *     command pool, command buffer and fence, and record AO_Render into their own command
 *     buffer. The queue is externally synchronised (Vulkan), and AO_Resize and AO_Release use
 *     it (vkDeviceWaitIdle): those calls and every vkQueueSubmit hold one mutex; AO_Initialize,
 *     recording and the fence waits do not. Every frame must equal byte for byte the same job
 *     run on the main thread alone, which must match (a)'s host-memory result within 1.5/255.
 *
 * Pass conditions also: sky is exactly 1 (255), the slot is occluded (< 250/255), zero
 * validation messages on the test's instance and on the library's embedded ones
 * (AMD_AO_VALIDATION=1 is set here unless given).
 *
 * Output: one line per check (`ok   <name>` or `FAIL <name>: <detail>`), then
 * `N passed, N failed`; non-zero exit status on any failure. That the validation layer is
 * there is a set-up check (`# setup ok:`), not counted.
 * Environment: AO_THREADS_TIMEOUT (watchdog seconds, 0 = none, default 60), AO_THREADS_FRAMES
 * (frames per thread, default 3).
 */
#define _POSIX_C_SOURCE 200112L /* setenv, alarm */

#include "AMD_AO.h"
#include "vkutil.h"

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <vulkan/vulkan.h>

#define THREADS 4
#define SCENES 4

/* ---- Results (any thread) ------------------------------------------------------------------ */

/* Every result line and the validation messenger take this lock (vku_set_lock). */
static pthread_mutex_t g_report_lock = PTHREAD_MUTEX_INITIALIZER;
static void report_lock(void) { pthread_mutex_lock(&g_report_lock); }
static void report_unlock(void) { pthread_mutex_unlock(&g_report_lock); }

/* A Vulkan call of the test itself failed: nothing after it can be trusted. */
#if defined(__GNUC__)
__attribute__((noreturn))
#endif
static void fatal(const char *what, VkResult r) { vku_fatal("threads", what, r); }

/* ---- The scenes ---------------------------------------------------------------------------- */

#define NEAR_PLANE 0.1f
#define FAR_PLANE 1000.0f

static const uint32_t SIZES[SCENES][2] = {{64, 48}, {96, 72}, {128, 96}, {160, 120}};

typedef struct {
    uint32_t w, h;
    AO_CAMERA camera;
    float *depth;      /* hardware depth, row 0 at the top */
    uint8_t *sky;      /* 1 where depth is 1 */
    uint8_t *slot;     /* 1 on the wall in the slot between the bars */
} Scene;

static float hardware_depth(double z)
{
    const double q = (double)FAR_PLANE / ((double)FAR_PLANE - (double)NEAR_PLANE);
    return (float)(q * (1.0 - (double)NEAR_PLANE / z));
}

/* A wall at z 5, two bars at z 4.7 with a 6 px slot between them (placed per scene), sky in
   the top rows. The slot's wall pixels are valleys for taps longer than 3 px. */
static int scene_build(Scene *s, unsigned k)
{
    uint32_t x, y, w = SIZES[k][0], h = SIZES[k][1];
    uint32_t sky_rows = h / 6 + k, slot_x0 = w / 3 + 4 * k, slot_x1 = slot_x0 + 6;
    uint32_t bar_x0 = slot_x0 - w / 5, bar_x1 = slot_x1 + w / 5, bar_y0 = h / 3, bar_y1 = h - h / 8;
    memset(s, 0, sizeof *s);
    s->w = w;
    s->h = h;
    s->camera.m_Fov = 0.78539816f;
    s->camera.m_Aspect = (float)w / (float)h;
    s->camera.m_NearPlane = NEAR_PLANE;
    s->camera.m_FarPlane = FAR_PLANE;
    s->depth = calloc((size_t)w * h, sizeof *s->depth);
    s->sky = calloc((size_t)w * h, 1);
    s->slot = calloc((size_t)w * h, 1);
    if (!s->depth || !s->sky || !s->slot) return 0;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            int in_bars = y >= bar_y0 && y < bar_y1 && x >= bar_x0 && x < bar_x1;
            int in_slot = in_bars && x >= slot_x0 && x < slot_x1;
            if (y < sky_rows) {
                s->depth[i] = 1.0f;
                s->sky[i] = 1;
            } else if (in_bars && !in_slot) {
                s->depth[i] = hardware_depth(4.7);
            } else {
                s->depth[i] = hardware_depth(5.0);
                /* Away from the slot's ends, where the taps reach past the bars. */
                s->slot[i] = in_slot && y >= bar_y0 + 8 && y + 8 < bar_y1;
            }
        }
    return 1;
}

static void scene_free(Scene *s)
{
    free(s->depth);
    free(s->sky);
    free(s->slot);
    memset(s, 0, sizeof *s);
}

static Scene g_scenes[SCENES];
static float *g_host_ref[SCENES]; /* (a)'s single-threaded host-memory results */

/* The closed forms every reference must meet: sky exactly 1, the slot occluded. */
static void closed_form(const char *what, unsigned k, const float *ao)
{
    const Scene *s = &g_scenes[k];
    size_t i, n = (size_t)s->w * s->h, sky_bad = 0, slot = 0;
    float slot_min = 1.0f;
    char name[160];
    for (i = 0; i < n; i++) {
        if (s->sky[i] && ao[i] != 1.0f) sky_bad++;
        if (s->slot[i]) {
            slot++;
            if (ao[i] < slot_min) slot_min = ao[i];
        }
    }
    snprintf(name, sizeof name, "%s %ux%u: sky is exactly 1, the slot is occluded (< 250/255)", what, s->w, s->h);
    vku_report(sky_bad == 0 && slot > 0 && slot_min < 250.0f / 255.0f, name, "%zu sky pixels not 1; slot of %zu px, min %.4f", sky_bad,
               slot, (double)slot_min);
}

/* ---- (a) embedded devices ------------------------------------------------------------------ */

static unsigned g_frames = 3;

static void embedded_desc(AO_DESC *d)
{
    memset(d, 0, sizeof *d);
    AO_GetDefaultDesc(d);
    d->m_pDevice = VK_NULL_HANDLE;
    d->m_RtvOutputFormat = VK_FORMAT_UNDEFINED;
}

static void set_scene(AO_DESC *d, unsigned k)
{
    d->m_SrvSize.x = g_scenes[k].w;
    d->m_SrvSize.y = g_scenes[k].h;
    d->m_Camera = g_scenes[k].camera;
}

/* The reference: one context on the main thread renders every scene in turn. */
static int embedded_reference(void)
{
    AO_DESC d;
    unsigned k;
    int ok = 1;
    char name[160];
    embedded_desc(&d);
    if (!vku_expect_code("(a) reference: AO_Initialize (embedded)", AO_Initialize(&d), AO_RETURN_CODE_SUCCESS)) return 0;
    for (k = 0; k < SCENES && ok; k++) {
        set_scene(&d, k);
        g_host_ref[k] = calloc((size_t)g_scenes[k].w * g_scenes[k].h, sizeof(float));
        if (!g_host_ref[k]) fatal("calloc", VK_ERROR_OUT_OF_HOST_MEMORY);
        snprintf(name, sizeof name, "(a) reference %ux%u: AO_Resize + AO_RenderHostMemory", g_scenes[k].w, g_scenes[k].h);
        ok = AO_Resize(&d) == AO_RETURN_CODE_SUCCESS &&
             AO_RenderHostMemory(&d, g_scenes[k].depth, NULL, g_host_ref[k]) == AO_RETURN_CODE_SUCCESS;
        vku_report(ok, name, "a call failed");
        if (ok) closed_form("(a) reference", k, g_host_ref[k]);
    }
    vku_expect_code("(a) reference: AO_Release", AO_Release(&d), AO_RETURN_CODE_SUCCESS);
    return ok;
}

typedef struct {
    unsigned index;
    unsigned frames_ok;
    double max_delta;
    VkDevice device; /* the device AO_Initialize wrote into the thread's desc */
} EmbeddedJob;

/* One thread of (a): its own context, every scene in turn starting at its own. */
static void *embedded_thread(void *arg)
{
    EmbeddedJob *job = arg;
    AO_DESC d;
    unsigned f;
    float *ao = calloc((size_t)SIZES[SCENES - 1][0] * SIZES[SCENES - 1][1], sizeof *ao);
    char name[160];
    if (!ao) fatal("calloc", VK_ERROR_OUT_OF_HOST_MEMORY);
    embedded_desc(&d);
    snprintf(name, sizeof name, "(a) thread %u: AO_Initialize (embedded)", job->index);
    if (vku_expect_code(name, AO_Initialize(&d), AO_RETURN_CODE_SUCCESS)) {
        job->device = d.m_pDevice;
        for (f = 0; f < g_frames + 1; f++) {
            unsigned k = (job->index + f) % SCENES;
            size_t i, n = (size_t)g_scenes[k].w * g_scenes[k].h, bad = 0;
            AO_RETURN_CODE code;
            set_scene(&d, k);
            code = AO_Resize(&d);
            if (code == AO_RETURN_CODE_SUCCESS) code = AO_RenderHostMemory(&d, g_scenes[k].depth, NULL, ao);
            if (code != AO_RETURN_CODE_SUCCESS) {
                snprintf(name, sizeof name, "(a) thread %u frame %u %ux%u: AO_Resize + AO_RenderHostMemory", job->index, f,
                         g_scenes[k].w, g_scenes[k].h);
                vku_expect_code(name, code, AO_RETURN_CODE_SUCCESS);
                break;
            }
            for (i = 0; i < n; i++) {
                double delta = fabs((double)ao[i] - (double)g_host_ref[k][i]);
                if (!(delta <= 1.0 / 255.0)) bad++;
                if (delta > job->max_delta) job->max_delta = delta;
            }
            if (bad) {
                snprintf(name, sizeof name, "(a) thread %u frame %u %ux%u == single-threaded", job->index, f, g_scenes[k].w,
                         g_scenes[k].h);
                vku_report(0, name, "%zu of %zu pixels differ by more than 1/255", bad, n);
            } else {
                job->frames_ok++;
            }
        }
        snprintf(name, sizeof name, "(a) thread %u: AO_Release", job->index);
        vku_expect_code(name, AO_Release(&d), AO_RETURN_CODE_SUCCESS);
    }
    free(ao);
    return NULL;
}

static void embedded_threads(void)
{
    pthread_t threads[THREADS];
    EmbeddedJob jobs[THREADS];
    unsigned t, frames_ok = 0, shared = 0;
    double max_delta = 0.0;
    char name[160];
    AO_DESC keeper; /* holds the embedded device while the threads run */
    embedded_desc(&keeper);
    if (!vku_expect_code("(a) main thread: AO_Initialize (embedded)", AO_Initialize(&keeper), AO_RETURN_CODE_SUCCESS)) return;
    for (t = 0; t < THREADS; t++) {
        memset(&jobs[t], 0, sizeof jobs[t]);
        jobs[t].index = t;
        if (pthread_create(&threads[t], NULL, embedded_thread, &jobs[t]) != 0) fatal("pthread_create", VK_ERROR_UNKNOWN);
    }
    for (t = 0; t < THREADS; t++) {
        pthread_join(threads[t], NULL);
        frames_ok += jobs[t].frames_ok;
        if (jobs[t].max_delta > max_delta) max_delta = jobs[t].max_delta;
        if (jobs[t].device == keeper.m_pDevice) shared++;
    }
    snprintf(name, sizeof name, "(a) every thread's context is on the one embedded device");
    vku_report(shared == THREADS && keeper.m_pDevice != VK_NULL_HANDLE, name, "%u of %u threads share it", shared, THREADS);
    vku_expect_code("(a) main thread: AO_Release", AO_Release(&keeper), AO_RETURN_CODE_SUCCESS);
    snprintf(name, sizeof name, "(a) %u threads x %u frames, each == single-threaded within 1/255", THREADS, g_frames + 1);
    vku_report(frames_ok == THREADS * (g_frames + 1), name, "%u of %u frames matched", frames_ok, THREADS * (g_frames + 1));
    printf("# (a) largest difference from the single-threaded results: %.3g\n", max_delta);
}

/* ---- (b) one engine device ----------------------------------------------------------------- */

static VkuGpu g;
/* The queue, and the library calls that use it (AO_Resize, AO_Release: vkDeviceWaitIdle). */
static pthread_mutex_t g_queue_lock = PTHREAD_MUTEX_INITIALIZER;

static void create_gpu(void)
{
    VkuOptions o = vku_options("threads");
    vku_gpu_create(&g, &o);
}

/* What one engine thread owns. */
typedef struct {
    unsigned index; /* the scene */
    unsigned frames;
    const uint8_t *expect; /* NULL: the single-threaded run, which fills `result` */
    uint8_t *result;
    unsigned frames_ok;
    VkCommandPool pool;
    VkCommandBuffer cmd;
    VkFence fence;
    Image depth, out;
    Buffer upload, readback;
    AO_DESC desc;
} EngineJob;

static void record_frame(EngineJob *j)
{
    const Scene *s = &g_scenes[j->index];
    const VkImageAspectFlags depth_aspect = VK_IMAGE_ASPECT_DEPTH_BIT, color = VK_IMAGE_ASPECT_COLOR_BIT;

    VK_OK(vku_begin(j->cmd));

    /* Depth: the previous frame's compute reads are done (its fence); upload. */
    vku_image_barrier(j->cmd, j->depth.image, depth_aspect, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                      VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_copy_to_image(j->cmd, j->upload.buffer, 0, j->depth.image, depth_aspect, s->w, s->h);
    vku_image_barrier(j->cmd, j->depth.image, depth_aspect, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
    /* Output: the previous frame's copy out is done (its fence). */
    vku_image_barrier(j->cmd, j->out.image, color, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0,
                      VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);

    j->desc.m_pDeviceContext = j->cmd;
    j->desc.m_pSrvDepth = j->depth.view;
    j->desc.m_SrvDepthLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    j->desc.m_pRtvOutputAO = j->out.view;
    j->desc.m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    j->desc.m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    if (AO_Render(&j->desc) != AO_RETURN_CODE_SUCCESS) {
        char name[160];
        snprintf(name, sizeof name, "(b) thread %u: AO_Render", j->index);
        vku_report(0, name, "not SUCCESS");
    }

    vku_image_barrier(j->cmd, j->out.image, color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_copy_from_image(j->cmd, j->out.image, color, s->w, s->h, j->readback.buffer);
    vku_host_read_barrier(j->cmd, j->readback.buffer);
    VK_OK(vkEndCommandBuffer(j->cmd));
}

static AO_RETURN_CODE locked(AO_RETURN_CODE (*call)(const AO_DESC *), const AO_DESC *d)
{
    AO_RETURN_CODE code;
    pthread_mutex_lock(&g_queue_lock);
    code = call(d);
    pthread_mutex_unlock(&g_queue_lock);
    return code;
}

static void *engine_thread(void *arg)
{
    EngineJob *j = arg;
    const Scene *s = &g_scenes[j->index];
    size_t texels = (size_t)s->w * s->h;
    unsigned f;
    char name[160];
    const char *phase = j->expect ? "threaded" : "single-threaded";

    VK_OK(vku_command_pool(g.device, g.family, &j->pool));
    VK_OK(vku_command_buffer(g.device, j->pool, &j->cmd));
    VK_OK(vku_fence(g.device, &j->fence));
    vku_gpu_image(&g, &j->depth, VK_FORMAT_D32_SFLOAT, s->w, s->h,
                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                  VK_IMAGE_ASPECT_DEPTH_BIT);
    vku_gpu_image(&g, &j->out, VK_FORMAT_R8G8B8A8_UNORM, s->w, s->h,
                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_buffer(&g, &j->upload, texels * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    vku_gpu_buffer(&g, &j->readback, texels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    memcpy(j->upload.mapped, s->depth, texels * 4);

    memset(&j->desc, 0, sizeof j->desc);
    AO_GetDefaultDesc(&j->desc);
    vku_desc_set_device(&j->desc, &g, NULL);
    j->desc.m_RtvOutputFormat = VK_FORMAT_R8G8B8A8_UNORM;
    j->desc.m_SrvSize.x = s->w;
    j->desc.m_SrvSize.y = s->h;
    j->desc.m_Camera = s->camera;

    /* AO_Initialize creates objects only; AO_Resize waits for the device (its queue). */
    snprintf(name, sizeof name, "(b) %s %ux%u: AO_Initialize", phase, s->w, s->h);
    if (vku_expect_code(name, AO_Initialize(&j->desc), AO_RETURN_CODE_SUCCESS)) {
        snprintf(name, sizeof name, "(b) %s %ux%u: AO_Resize", phase, s->w, s->h);
        if (vku_expect_code(name, locked(AO_Resize, &j->desc), AO_RETURN_CODE_SUCCESS)) {
            for (f = 0; f < j->frames; f++) {
                VkResult r;
                record_frame(j);
                pthread_mutex_lock(&g_queue_lock);
                r = vku_submit(g.queue, j->cmd, j->fence);
                pthread_mutex_unlock(&g_queue_lock);
                VK_OK(r);
                VK_OK(vku_wait_reset(g.device, j->fence, VKU_FENCE_TIMEOUT_NS));
                if (!j->expect) {
                    memcpy(j->result, j->readback.mapped, texels * 4);
                    j->frames_ok++;
                } else if (memcmp(j->expect, j->readback.mapped, texels * 4) == 0) {
                    j->frames_ok++;
                } else {
                    snprintf(name, sizeof name, "(b) thread %u frame %u %ux%u == single-threaded, byte for byte", j->index, f,
                             s->w, s->h);
                    vku_report(0, name, "the RGBA8 results differ");
                }
            }
        }
        /* AO_Release waits for the device. */
        snprintf(name, sizeof name, "(b) %s %ux%u: AO_Release", phase, s->w, s->h);
        pthread_mutex_lock(&g_queue_lock);
        vku_expect_code(name, AO_Release(&j->desc), AO_RETURN_CODE_SUCCESS);
        pthread_mutex_unlock(&g_queue_lock);
    }
    vku_buffer_destroy(g.device, &j->readback);
    vku_buffer_destroy(g.device, &j->upload);
    vku_image_destroy(g.device, &j->out);
    vku_image_destroy(g.device, &j->depth);
    vkDestroyFence(g.device, j->fence, NULL);
    vkDestroyCommandPool(g.device, j->pool, NULL);
    return NULL;
}

static void engine_tests(void)
{
    static EngineJob jobs[THREADS];
    uint8_t *single[THREADS];
    pthread_t threads[THREADS];
    unsigned t, frames_ok = 0;
    char name[160];

    create_gpu();

    /* Each job alone on the main thread first: the reference. */
    for (t = 0; t < THREADS; t++) {
        const Scene *s = &g_scenes[t];
        size_t i, texels = (size_t)s->w * s->h, bad = 0, channels = 0;
        single[t] = calloc(texels, 4);
        if (!single[t]) fatal("calloc", VK_ERROR_OUT_OF_HOST_MEMORY);
        memset(&jobs[t], 0, sizeof jobs[t]);
        jobs[t].index = t;
        jobs[t].frames = 1;
        jobs[t].result = single[t];
        engine_thread(&jobs[t]);
        for (i = 0; i < texels; i++) {
            const uint8_t *p = single[t] + i * 4;
            if (!(fabs(p[0] / 255.0 - (double)g_host_ref[t][i]) <= 1.5 / 255.0)) bad++;
            if (p[1] != p[0] || p[2] != p[0] || p[3] != p[0]) channels++;
        }
        snprintf(name, sizeof name, "(b) single-threaded %ux%u engine frame == (a)'s host-memory result within 1.5/255", s->w,
                 s->h);
        vku_report(jobs[t].frames_ok == 1 && bad == 0 && channels == 0, name, "%u frames, %zu pixels differ, %zu unequal channels",
                   jobs[t].frames_ok, bad, channels);
    }

    for (t = 0; t < THREADS; t++) {
        memset(&jobs[t], 0, sizeof jobs[t]);
        jobs[t].index = t;
        jobs[t].frames = g_frames;
        jobs[t].expect = single[t];
        if (pthread_create(&threads[t], NULL, engine_thread, &jobs[t]) != 0) fatal("pthread_create", VK_ERROR_UNKNOWN);
    }
    for (t = 0; t < THREADS; t++) {
        pthread_join(threads[t], NULL);
        frames_ok += jobs[t].frames_ok;
        free(single[t]);
    }
    snprintf(name, sizeof name, "(b) %u threads x %u frames on one device and queue, each == single-threaded", THREADS, g_frames);
    vku_report(frames_ok == THREADS * g_frames, name, "%u of %u frames matched", frames_ok, THREADS * g_frames);

    /* The layer reports objects the library leaked on this device at vkDestroyDevice. */
    vku_gpu_destroy(&g);
}

int main(void)
{
    const char *timeout_env = getenv("AO_THREADS_TIMEOUT");
    const char *frames_env = getenv("AO_THREADS_FRAMES");
    unsigned timeout = timeout_env ? (unsigned)strtoul(timeout_env, NULL, 10) : 60u;
    unsigned k;

    vku_set_lock(report_lock, report_unlock);
    /* The watchdog: a deadlock must end the run; SIGALRM's default action does. */
    if (timeout) alarm(timeout);
    if (frames_env && strtoul(frames_env, NULL, 10) > 0) g_frames = (unsigned)strtoul(frames_env, NULL, 10);
    if (!getenv("AMD_AO_VALIDATION")) setenv("AMD_AO_VALIDATION", "1", 1);

    for (k = 0; k < SCENES; k++)
        if (!scene_build(&g_scenes[k], k)) fatal("scene allocation", VK_ERROR_OUT_OF_HOST_MEMORY);

    if (embedded_reference()) {
        embedded_threads();
        engine_tests();
    }
    if (strcmp(getenv("AMD_AO_VALIDATION"), "1") == 0)
        vku_report(AO_GetValidationMessageCount() == 0, "zero validation messages on the embedded devices",
                   "%u message(s) (printed above by the library)", AO_GetValidationMessageCount());
    vku_expect_no_validation_messages(&g, "zero validation messages on the test's device");

    for (k = 0; k < SCENES; k++) {
        scene_free(&g_scenes[k]);
        free(g_host_ref[k]);
    }
    vku_summary();
    return vku_failed == 0 ? 0 : 1;
}
