/*
 * The C test of amd_ao, written the way an engine uses the library: the harness owns a Vulkan
 * 1.3 instance (with the Khronos validation layer and a messenger that counts every message),
 * a device, the depth / normal / output images and the command buffer; it hands them to the
 * library through AO_DESC, records AO_Render into its own command buffer between its own
 * barriers, submits, and reads the output back. The result is checked against the library's
 * host-memory path (on this device and on an embedded one), against closed forms of the scene
 * (sky and a flat wall are unoccluded, the crease at a box is occluded), and every bad input
 * is checked for its documented code.
 *
 * The whole pipeline goes through the engine path too: AMD's v1.0 (three layers at scales 1,
 * 0.25, 0.12, one blur after the combine) and v2.0 (full plus 8x8 de-interleaved, a blur per
 * layer) set-ups, depth only and with normals, against the host path and against layer 0 alone
 * (more layers only darken), and AO_ChangeLowResolution without AO_Resize (the point and the
 * bilateral upsample), on a second scene with a slot between two pillars that the long taps of
 * those layers see as a valley; RANDOM_CB against RANDOM_SRV and FIXED taps; the bad layer
 * values; and every layer off.
 *
 * Output: one line per check of the library (`ok   <name>` or `FAIL <name>: <detail>`), then one
 * closing line `N passed, N failed` that counts those. What checks the machine rather than the
 * library (the validation layer is there) prints `# setup ok: <name>` and is not counted, or
 * `FAIL setup <name>: ...`, counted as a failure. The exit status is non-zero on any failure,
 * and any validation message is a failure.
 *
 * The harness's instance runs the validation layer with synchronization validation, so the
 * library's barriers are checked against the harness's own.
 *
 * Environment: AO_HARNESS_TIMEOUT (seconds before the watchdog aborts the run; 0 = none;
 * default 60), AO_HARNESS_VERBOSE=1 (the library's verbose logging), AMD_AO_VALIDATION (set to
 * 1 here unless given: validation of the embedded device the library creates),
 * AO_HARNESS_NO_VALIDATION=1 (no layer on the harness's instance: the driver's raw handles,
 * which lavapipe reuses after a destroy, unlike the layer's wrapped ones).
 */
#define _POSIX_C_SOURCE 200112L /* setenv, alarm */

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

/* ---- Results ----------------------------------------------------------------------------- */

/* A Vulkan call of the harness itself failed: nothing after it can be trusted. */
#if defined(__GNUC__)
__attribute__((noreturn))
#endif
static void fatal(const char *what, VkResult r) { vku_fatal("harness", what, r); }


/* ---- The harness's Vulkan objects ---------------------------------------------------------- */

static VkuGpu g;

/* How long a submit may take: VKU_FENCE_TIMEOUT_NS, or without limit when the watchdog is off
 * (AO_HARNESS_TIMEOUT=0, as under Valgrind, where lavapipe runs many times slower). */
static uint64_t g_fence_timeout_ns = VKU_FENCE_TIMEOUT_NS;

static void create_gpu(void)
{
    VkuOptions o = vku_options("harness");
    o.validation = !vku_env_flag("AO_HARNESS_NO_VALIDATION");
    if (!o.validation) printf("# AO_HARNESS_NO_VALIDATION=1: running without the validation layer\n");
    vku_gpu_create(&g, &o);
}

static void begin_cmd(void) { VK_OK(vku_begin(g.cmd)); }

static void submit_and_wait(void) { VK_OK(vku_submit_and_wait(g.device, g.queue, g.cmd, g.fence, g_fence_timeout_ns)); }

/* ---- The scene ------------------------------------------------------------------------------ */

#define PI_F 3.14159265358979323846f
#define NEAR_PLANE 0.1f
#define FAR_PLANE 1000.0f
#define WALL_Z 5.0
/* The wall ends at this height: above it is sky (hardware depth exactly 1). */
#define WALL_TOP 1.45
/* An axis-aligned box standing against the wall, right of and below the view axis, so that its
   left and top faces are visible and the wall between the box and the view axis is a valley. */
static const double BOX_LO[3] = {0.35, -1.3, 4.4};
static const double BOX_HI[3] = {1.4, -0.25, 5.0};
/* The multi-layer scene: instead of the box, two pillars mirrored across the view axis, from
   below the view to y = 1, with a slot 0.7 view units (about 30 px) wide between them. The
   slot's centre is unoccluded for taps a few pixels long, but a valley for the long taps of a
   scaled or de-interleaved layer (the one-box scene has no concavity that wide: there a
   de-interleaved 8x8 layer finds no valley from depth alone and reads 1 everywhere). */
static const double PILLARS_LO[2][3] = {{0.35, -2.5, 4.4}, {-1.4, -2.5, 4.4}};
static const double PILLARS_HI[2][3] = {{1.4, 1.0, 5.0}, {-0.35, 1.0, 5.0}};

enum { SURF_SKY = 0, SURF_WALL = 1, SURF_BOX = 2 };

typedef struct {
    uint32_t w, h;
    AO_CAMERA camera;
    float *depth;           /* w*h hardware depth, row 0 at the top */
    float *normals;         /* w*h*4 view-space normals (x right, y up, z forward), raw signed */
    unsigned char *surface; /* w*h SURF_* */
} Scene;

/* Entry of a ray from the origin into the box: t and the face's normal, or 0 if it misses. */
static int box_entry(const double lo[3], const double hi[3], const double dir[3], double *t_out, double normal[3])
{
    double t_in = -1e300, t_out_max = 1e300;
    int axis_in = -1, a;
    for (a = 0; a < 3; a++) {
        double t0, t1;
        if (dir[a] == 0.0) {
            if (0.0 < lo[a] || 0.0 > hi[a]) return 0;
            continue;
        }
        t0 = lo[a] / dir[a];
        t1 = hi[a] / dir[a];
        if (t0 > t1) {
            double s = t0;
            t0 = t1;
            t1 = s;
        }
        if (t0 > t_in) {
            t_in = t0;
            axis_in = a;
        }
        if (t1 < t_out_max) t_out_max = t1;
    }
    if (axis_in < 0 || t_in > t_out_max || t_in <= 0.0) return 0;
    normal[0] = normal[1] = normal[2] = 0.0;
    normal[axis_in] = dir[axis_in] > 0.0 ? -1.0 : 1.0;
    *t_out = t_in;
    return 1;
}

/* The wall with the box, or with `pillars` the wall with the two pillars. */
static int scene_build(Scene *s, uint32_t w, uint32_t h, int pillars)
{
    uint32_t px, py;
    const double fov = (double)(PI_F / 4.0f);
    const double aspect = (double)w / (double)h;
    const double tan_v = tan(fov * 0.5);
    const double q = (double)FAR_PLANE / ((double)FAR_PLANE - (double)NEAR_PLANE);

    memset(s, 0, sizeof *s);
    s->w = w;
    s->h = h;
    s->camera.m_Fov = PI_F / 4.0f;
    s->camera.m_Aspect = (float)w / (float)h;
    s->camera.m_NearPlane = NEAR_PLANE;
    s->camera.m_FarPlane = FAR_PLANE;
    s->depth = calloc((size_t)w * h, sizeof *s->depth);
    s->normals = calloc((size_t)w * h * 4, sizeof *s->normals);
    s->surface = calloc((size_t)w * h, 1);
    if (!s->depth || !s->normals || !s->surface) return 0;

    for (py = 0; py < h; py++) {
        for (px = 0; px < w; px++) {
            size_t i = (size_t)py * w + px;
            double ndc_x = (px + 0.5) * 2.0 / w - 1.0;
            double ndc_y = (py + 0.5) * 2.0 / h - 1.0;
            double dir[3], n[3] = {0.0, 0.0, -1.0}, t = 0.0, z;
            int hit = 0;
            dir[0] = ndc_x * aspect * tan_v;
            dir[1] = -ndc_y * tan_v;
            dir[2] = 1.0;
            if (!pillars) {
                if (box_entry(BOX_LO, BOX_HI, dir, &t, n)) hit = SURF_BOX;
            } else {
                int b;
                for (b = 0; b < 2; b++) {
                    double tb, nb[3];
                    if (box_entry(PILLARS_LO[b], PILLARS_HI[b], dir, &tb, nb) && (!hit || tb < t)) {
                        hit = SURF_BOX;
                        t = tb;
                        memcpy(n, nb, sizeof nb);
                    }
                }
            }
            if (!hit && WALL_Z * dir[1] <= WALL_TOP) {
                hit = SURF_WALL;
                t = WALL_Z;
                n[0] = 0.0;
                n[1] = 0.0;
                n[2] = -1.0;
            }
            s->surface[i] = (unsigned char)hit;
            if (!hit) {
                s->depth[i] = 1.0f;
                continue; /* sky: normal stays 0 */
            }
            z = t * dir[2];
            s->depth[i] = (float)(q * (1.0 - (double)NEAR_PLANE / z));
            s->normals[i * 4 + 0] = (float)n[0];
            s->normals[i * 4 + 1] = (float)n[1];
            s->normals[i * 4 + 2] = (float)n[2];
            s->normals[i * 4 + 3] = 0.0f;
        }
    }
    return 1;
}

static void scene_free(Scene *s)
{
    free(s->depth);
    free(s->normals);
    free(s->surface);
    memset(s, 0, sizeof *s);
}

/* ---- Per-size images ------------------------------------------------------------------------ */

#define OUTPUT_FORMAT VK_FORMAT_R8G8B8A8_UNORM
#define NORMAL_FORMAT VK_FORMAT_R32G32B32A32_SFLOAT

typedef struct {
    uint32_t w, h;
    Image depth;  /* D32_SFLOAT, DEPTH-aspect view */
    Image normal; /* RGBA32F */
    Image out;    /* R8G8B8A8_UNORM */
    Buffer depth_upload, normal_upload, readback;
} Targets;

/* The engine's depth buffer: an attachment it renders into, sampled by the library. */
static void depth_create(Image *img, uint32_t w, uint32_t h)
{
    vku_gpu_image(&g, img, VK_FORMAT_D32_SFLOAT, w, h,
                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                  VK_IMAGE_ASPECT_DEPTH_BIT);
}

static void targets_create(Targets *t, const Scene *s)
{
    size_t texels = (size_t)s->w * s->h;
    memset(t, 0, sizeof *t);
    t->w = s->w;
    t->h = s->h;
    depth_create(&t->depth, t->w, t->h);
    vku_gpu_image(&g, &t->normal, NORMAL_FORMAT, t->w, t->h, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_image(&g, &t->out, OUTPUT_FORMAT, t->w, t->h,
                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_buffer(&g, &t->depth_upload, texels * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    vku_gpu_buffer(&g, &t->normal_upload, texels * 16, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    vku_gpu_buffer(&g, &t->readback, texels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    memcpy(t->depth_upload.mapped, s->depth, texels * 4);
    memcpy(t->normal_upload.mapped, s->normals, texels * 16);
}

static void targets_destroy(Targets *t)
{
    vku_image_destroy(g.device, &t->depth);
    vku_image_destroy(g.device, &t->normal);
    vku_image_destroy(g.device, &t->out);
    vku_buffer_destroy(g.device, &t->depth_upload);
    vku_buffer_destroy(g.device, &t->normal_upload);
    vku_buffer_destroy(g.device, &t->readback);
}

/* ---- One engine frame ------------------------------------------------------------------------ */

/* The clear colour of the channel-mask test: exact in UNORM8. */
static const uint8_t CLEAR_RGBA[4] = {51, 102, 153, 204};

typedef struct {
    int clear;               /* clear the output to CLEAR_RGBA with vkCmdClearColorImage first */
    int library_transitions; /* give the library the VkImage (m_pRtvOutputImage) */
    VkImageLayout before;    /* with library_transitions: UNDEFINED, or TRANSFER_DST_OPTIMAL after the clear */
    int normals;             /* upload the normal image (the desc's normal option is the caller's) */
    VkImageLayout depth_layout; /* 0: DEPTH_STENCIL_READ_ONLY_OPTIMAL */
    VkImageLayout out_layout;   /* without library_transitions; 0: COLOR_ATTACHMENT_OPTIMAL */
    int twice;                  /* two AO_Render calls in the one command buffer, same target */
} FrameOptions;

/*
 * Records one frame as an engine would: upload the depth (and normals), put the output image
 * where the library expects it, AO_Render, then copy the output to the readback buffer. Submits
 * and waits whether AO_Render succeeded or not. On success, copies the RGBA8 result to `rgba`.
 */
static AO_RETURN_CODE engine_frame(AO_DESC *desc, const Targets *t, const FrameOptions *o, uint8_t *rgba)
{
    AO_RETURN_CODE code;
    const VkImageAspectFlags color = VK_IMAGE_ASPECT_COLOR_BIT;
    const VkImageLayout depth_layout = o->depth_layout ? o->depth_layout : VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    const VkImageLayout out_layout = o->out_layout ? o->out_layout : VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    const VkAccessFlags attachment_rw = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;

    begin_cmd();

    /* Depth: last frame's compute reads are done (fence); discard and upload. */
    vku_image_barrier(g.cmd, t->depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_copy_to_image(g.cmd, t->depth_upload.buffer, 0, t->depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, t->w, t->h);
    vku_image_barrier(g.cmd, t->depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, depth_layout,
                      VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);

    if (o->normals) {
        vku_image_barrier(g.cmd, t->normal.image, color, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                          VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
        vku_copy_to_image(g.cmd, t->normal_upload.buffer, 0, t->normal.image, color, t->w, t->h);
        vku_image_barrier(g.cmd, t->normal.image, color, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                          VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
    }

    /* Output: last frame's copy out is done (fence). */
    if (o->clear) {
        VkClearColorValue value;
        VkImageSubresourceRange range;
        memset(&range, 0, sizeof range);
        range.aspectMask = color;
        range.levelCount = 1;
        range.layerCount = 1;
        value.float32[0] = CLEAR_RGBA[0] / 255.0f;
        value.float32[1] = CLEAR_RGBA[1] / 255.0f;
        value.float32[2] = CLEAR_RGBA[2] / 255.0f;
        value.float32[3] = CLEAR_RGBA[3] / 255.0f;
        vku_image_barrier(g.cmd, t->out.image, color, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                          VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
        vkCmdClearColorImage(g.cmd, t->out.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &value, 1, &range);
        if (!o->library_transitions)
            vku_image_barrier(g.cmd, t->out.image, color, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, out_layout, VK_ACCESS_TRANSFER_WRITE_BIT,
                              attachment_rw, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
    } else if (!o->library_transitions) {
        vku_image_barrier(g.cmd, t->out.image, color, VK_IMAGE_LAYOUT_UNDEFINED, out_layout, 0, attachment_rw,
                          VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
    }

    desc->m_pDeviceContext = g.cmd;
    desc->m_pSrvDepth = t->depth.view;
    desc->m_SrvDepthLayout = depth_layout;
    desc->m_pRtvOutputAO = t->out.view;
    desc->m_RtvOutputFormat = OUTPUT_FORMAT;
    if (o->library_transitions) {
        desc->m_pRtvOutputImage = t->out.image;
        desc->m_RtvOutputLayoutBefore = o->before;
        desc->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    } else {
        desc->m_pRtvOutputImage = VK_NULL_HANDLE;
        desc->m_RtvOutputLayoutBefore = out_layout;
        desc->m_RtvOutputLayoutAfter = out_layout;
    }

    code = AO_Render(desc);
    if (code == AO_RETURN_CODE_SUCCESS && o->twice && !o->library_transitions) {
        /* A second view of the same frame: the engine orders the two output passes. */
        vku_image_barrier(g.cmd, t->out.image, color, out_layout, out_layout, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, attachment_rw,
                          VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
        code = AO_Render(desc);
    }

    if (code == AO_RETURN_CODE_SUCCESS) {
        if (!o->library_transitions)
            vku_image_barrier(g.cmd, t->out.image, color, out_layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                              VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                              VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
        /* With library_transitions the library's closing barrier made it TRANSFER_SRC_OPTIMAL. */
        vku_copy_from_image(g.cmd, t->out.image, color, t->w, t->h, t->readback.buffer);
        vku_host_read_barrier(g.cmd, t->readback.buffer);
    }
    submit_and_wait();
    if (code == AO_RETURN_CODE_SUCCESS) memcpy(rgba, t->readback.mapped, (size_t)t->w * t->h * 4);
    return code;
}

/*
 * A Render that must fail with `want`: the command buffer is begun, handed to AO_Render, then
 * ended and submitted with nothing else in it, so anything the library recorded by mistake
 * reaches the device (and the validation layer).
 */
static void expect_render_fails(const char *name, const AO_DESC *desc, AO_RETURN_CODE want)
{
    AO_RETURN_CODE code;
    unsigned messages = vku_validation_messages;
    begin_cmd();
    code = AO_Render(desc);
    submit_and_wait();
    if (code != want)
        vku_report(0, name, "got %s (%u), expected %s", vku_code_name(code), (unsigned)code, vku_code_name(want));
    else
        vku_report(vku_validation_messages == messages, name, "%u validation message(s) from the empty command buffer",
               vku_validation_messages - messages);
}

/* ---- Capture --------------------------------------------------------------------------------- */

/* Reads `n` floats from `dir/name`; 1 when the file holds exactly that many. */
static int read_floats(const char *dir, const char *name, float *out, size_t n)
{
    char path[512];
    FILE *f;
    size_t got;
    int extra;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "rb");
    if (!f) return 0;
    got = fread(out, sizeof *out, n, f);
    extra = fgetc(f);
    fclose(f);
    return got == n && extra == EOF;
}

/* m_EnableCapture through the engine path: the flagged frame is copied in the engine's command
 * buffer, and the next AO_Render writes the files (AO_Render never waits). The captured AO is
 * the RGBA8 frame's value before the 8-bit store (within 0.5/255), the captured depth the
 * engine's. */
static void capture_test(const char *size, AO_DESC *d, const Targets *t, const Scene *s, const FrameOptions *o)
{
    char root[128], dir[192], name[256];
    size_t i, n = (size_t)s->w * s->h, bad_ao = 0, bad_depth = 0;
    int have;
    uint8_t *rgba = calloc(n, 4), *second = calloc(n, 4);
    float *ao = calloc(n, sizeof *ao), *depth = calloc(n, sizeof *depth);
    if (!rgba || !second || !ao || !depth) fatal("capture allocation", VK_ERROR_OUT_OF_HOST_MEMORY);
    snprintf(root, sizeof root, "build/captures-%ld", (long)getpid());
    snprintf(dir, sizeof dir, "%s/capture_0000", root);
    setenv("AMD_AO_CAPTURE_DIR", root, 1);
    d->m_EnableCapture = true;
    snprintf(name, sizeof name, "%s AO_Render with m_EnableCapture", size);
    if (vku_expect_code(name, engine_frame(d, t, o, rgba), AO_RETURN_CODE_SUCCESS)) {
        d->m_EnableCapture = false;
        snprintf(name, sizeof name, "%s the next AO_Render writes the capture", size);
        vku_expect_code(name, engine_frame(d, t, o, second), AO_RETURN_CODE_SUCCESS);
        snprintf(name, sizeof name, "%s capture files (ao.f32, depth.f32) of the right size", size);
        have = read_floats(dir, "ao.f32", ao, n) && read_floats(dir, "depth.f32", depth, n);
        vku_report(have, name, "missing or short in %s", dir);
        if (have) {
            for (i = 0; i < n; i++) {
                if (!(fabs(ao[i] * 255.0 - rgba[i * 4]) <= 0.5 + 1e-3)) bad_ao++;
                if (memcmp(&depth[i], &s->depth[i], sizeof depth[i]) != 0) bad_depth++;
            }
            snprintf(name, sizeof name, "%s captured AO is the frame's output, captured depth the engine's", size);
            vku_report(bad_ao == 0 && bad_depth == 0, name, "%zu AO and %zu depth texels differ", bad_ao, bad_depth);
        }
    }
    d->m_EnableCapture = false;
    unsetenv("AMD_AO_CAPTURE_DIR");
    free(rgba);
    free(second);
    free(ao);
    free(depth);
}

/* ---- Comparisons ----------------------------------------------------------------------------- */

/* Engine R8 (as value / 255) against the host float AO: |delta| <= 1.5 / 255 everywhere. */
static void compare_with_host(const char *name, const uint8_t *rgba, const float *host, uint32_t w, uint32_t h)
{
    size_t i, n = (size_t)w * h, bad = 0, worst = 0;
    double max_delta = 0.0;
    for (i = 0; i < n; i++) {
        double d = fabs(rgba[i * 4] / 255.0 - (double)host[i]);
        if (!(d <= 1.5 / 255.0)) bad++;
        if (!(d <= max_delta)) {
            max_delta = d;
            worst = i;
        }
    }
    vku_report(bad == 0, name, "%zu of %zu pixels differ by more than 1.5/255; worst at (%zu,%zu): engine %u/255, host %.6f",
           bad, n, worst % w, worst / w, (unsigned)rgba[worst * 4], (double)host[worst]);
}

/* Two RGBA8 results, channel by channel. */
static void compare_rgba(const char *name, const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h)
{
    size_t i, n = (size_t)w * h * 4, bad = 0, first = 0;
    for (i = 0; i < n; i++)
        if (a[i] != b[i]) {
            if (!bad) first = i;
            bad++;
        }
    vku_report(bad == 0, name, "%zu of %zu channel values differ; first at (%zu,%zu) channel %zu: %u vs %u", bad, n,
           (first / 4) % w, (first / 4) / w, first % 4, (unsigned)a[first], (unsigned)b[first]);
}

/* ---- The tests -------------------------------------------------------------------------------- */

/* Chebyshev distance (px) that must separate a "plain wall" pixel from any other surface and the border. */
#define CLEAR_MARGIN 16

/* A frame set up another way that must give the first frame's bytes: the names of its two
   checks (after the size) and its options. */
typedef struct {
    const char *render, *same;
    FrameOptions o;
} Variant;

/* The other depth layouts the header lists (DEPTH_READ_ONLY_OPTIMAL would need the
   separateDepthStencilLayouts feature), the output in GENERAL (the other attachment layout an
   engine may keep it in), two AO_Render calls in one command buffer (two views of a frame). */
static const Variant LAYOUT_VARIANTS[] = {
    {"AO_Render with depth in SHADER_READ_ONLY_OPTIMAL", "depth in SHADER_READ_ONLY_OPTIMAL == DEPTH_STENCIL_READ_ONLY_OPTIMAL",
     {.depth_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}},
    {"AO_Render with depth in GENERAL", "depth in GENERAL == DEPTH_STENCIL_READ_ONLY_OPTIMAL",
     {.depth_layout = VK_IMAGE_LAYOUT_GENERAL}},
    {"AO_Render with the output in GENERAL", "output in GENERAL == COLOR_ATTACHMENT_OPTIMAL", {.out_layout = VK_IMAGE_LAYOUT_GENERAL}},
    {"two AO_Render calls in one command buffer", "two calls in one command buffer == one", {.twice = 1}},
};

/* The library transitions the output image (m_pRtvOutputImage), from UNDEFINED and from a
   clear's TRANSFER_DST_OPTIMAL, to TRANSFER_SRC_OPTIMAL. */
static const Variant IMAGE_VARIANTS[] = {
    {"AO_Render with m_pRtvOutputImage, UNDEFINED -> TRANSFER_SRC", "m_pRtvOutputImage (from UNDEFINED) == engine barriers",
     {.library_transitions = 1, .before = VK_IMAGE_LAYOUT_UNDEFINED}},
    {"AO_Render with m_pRtvOutputImage, cleared TRANSFER_DST -> TRANSFER_SRC",
     "m_pRtvOutputImage (from TRANSFER_DST) == engine barriers",
     {.clear = 1, .library_transitions = 1, .before = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL}},
};

/* One more engine frame, which must succeed and give `want` byte for byte: the names are the
   two checks' after the size. */
static void frame_matches(const char *size, const char *render, const char *same, AO_DESC *d, const Targets *t,
                          const FrameOptions *o, uint8_t *scratch, const uint8_t *want)
{
    char name[300];
    memset(scratch, 0, (size_t)t->w * t->h * 4);
    snprintf(name, sizeof name, "%s %s", size, render);
    if (vku_expect_code(name, engine_frame(d, t, o, scratch), AO_RETURN_CODE_SUCCESS)) {
        snprintf(name, sizeof name, "%s %s", size, same);
        compare_rgba(name, scratch, want, t->w, t->h);
    }
}

static void frames_match(const char *size, const Variant *v, size_t n, AO_DESC *d, const Targets *t, uint8_t *scratch,
                         const uint8_t *want)
{
    size_t i;
    for (i = 0; i < n; i++) frame_matches(size, v[i].render, v[i].same, d, t, &v[i].o, scratch, want);
}

static void closed_form_checks(const char *size, const Scene *s, const uint8_t *rgba)
{
    char name[160];
    uint32_t w = s->w, h = s->h, x, y;
    size_t sky = 0, sky_bad = 0, wall = 0, wall_bad = 0, crease = 0, crease_occluded = 0, first_bad = 0;
    unsigned min_wall = 255, min_crease = 255;
    /* Summed-area table of "not wall", to ask whether a square around a pixel is all wall. */
    uint32_t *sat = calloc((size_t)(w + 1) * (h + 1), sizeof *sat);
    if (!sat) fatal("calloc", VK_ERROR_OUT_OF_HOST_MEMORY);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            sat[(size_t)(y + 1) * (w + 1) + x + 1] = (s->surface[(size_t)y * w + x] != SURF_WALL) +
                                                     sat[(size_t)y * (w + 1) + x + 1] + sat[(size_t)(y + 1) * (w + 1) + x] -
                                                     sat[(size_t)y * (w + 1) + x];

    for (y = 0; y < h; y++) {
        for (x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            const uint8_t *p = rgba + i * 4;
            if (s->surface[i] == SURF_SKY) {
                sky++;
                if (!(p[0] == 255 && p[1] == 255 && p[2] == 255 && p[3] == 255)) {
                    if (!sky_bad) first_bad = i;
                    sky_bad++;
                }
            } else if (s->surface[i] == SURF_WALL) {
                /* Distance to the box: does a square of radius 10 around it hold a box pixel? */
                uint32_t x0 = x >= 10 ? x - 10 : 0, y0 = y >= 10 ? y - 10 : 0;
                uint32_t x1 = x + 10 < w ? x + 11 : w, y1 = y + 10 < h ? y + 11 : h, bx, by;
                int near_box = 0;
                for (by = y0; by < y1 && !near_box; by++)
                    for (bx = x0; bx < x1; bx++)
                        if (s->surface[(size_t)by * w + bx] == SURF_BOX) {
                            near_box = 1;
                            break;
                        }
                if (near_box) {
                    crease++;
                    if (p[0] < 250) crease_occluded++;
                    if (p[0] < min_crease) min_crease = p[0];
                }
                if (x >= CLEAR_MARGIN && y >= CLEAR_MARGIN && x + CLEAR_MARGIN < w && y + CLEAR_MARGIN < h) {
                    size_t xa = x - CLEAR_MARGIN, ya = y - CLEAR_MARGIN, xb = x + CLEAR_MARGIN + 1, yb = y + CLEAR_MARGIN + 1;
                    uint32_t others = sat[yb * (w + 1) + xb] - sat[ya * (w + 1) + xb] - sat[yb * (w + 1) + xa] +
                                      sat[ya * (w + 1) + xa];
                    if (others == 0) {
                        wall++;
                        if (p[0] < min_wall) min_wall = p[0];
                        if (p[0] < 254) wall_bad++;
                    }
                }
            }
        }
    }
    free(sat);

    snprintf(name, sizeof name, "%s closed form: every sky pixel is 255 in RGBA", size);
    vku_report(sky > 0 && sky_bad == 0, name, "%zu sky pixels, %zu not (255,255,255,255); first at (%zu,%zu) = (%u,%u,%u,%u)",
           sky, sky_bad, first_bad % w, first_bad / w, (unsigned)rgba[first_bad * 4], (unsigned)rgba[first_bad * 4 + 1],
           (unsigned)rgba[first_bad * 4 + 2], (unsigned)rgba[first_bad * 4 + 3]);
    snprintf(name, sizeof name, "%s closed form: flat wall %d px from any edge is >= 254", size, CLEAR_MARGIN);
    vku_report(wall > 1000 && wall_bad == 0, name, "%zu such wall pixels, %zu below 254 (min %u)", wall, wall_bad, min_wall);
    snprintf(name, sizeof name, "%s crease: wall pixels next to the box are occluded (< 250)", size);
    vku_report(crease_occluded > 0, name, "none of %zu wall pixels within 10 px of the box is below 250 (min %u)", crease,
           min_crease);
    printf("# %s: %zu sky, %zu clear wall (min %u), %zu of %zu crease pixels < 250 (min %u)\n", size, sky, wall, min_wall,
           crease_occluded, crease, min_crease);
}

static void channels_equal(const char *size, const uint8_t *rgba, uint32_t w, uint32_t h)
{
    char name[160];
    size_t i, n = (size_t)w * h, bad = 0;
    for (i = 0; i < n; i++)
        if (rgba[i * 4] != rgba[i * 4 + 1] || rgba[i * 4] != rgba[i * 4 + 2] || rgba[i * 4] != rgba[i * 4 + 3]) bad++;
    snprintf(name, sizeof name, "%s mask 8|4|2|1 writes the AO to R, G, B and A", size);
    vku_report(bad == 0, name, "%zu pixels with unequal channels", bad);
}

static void mask_checks(const char *size, const uint8_t *masked, const uint8_t *full, uint32_t w, uint32_t h)
{
    char name[160];
    size_t i, n = (size_t)w * h, kept_bad = 0, ao_bad = 0, first_k = 0, first_a = 0;
    for (i = 0; i < n; i++) {
        const uint8_t *p = masked + i * 4;
        if (p[1] != CLEAR_RGBA[1] || p[2] != CLEAR_RGBA[2]) {
            if (!kept_bad) first_k = i;
            kept_bad++;
        }
        if (p[0] != full[i * 4] || p[3] != full[i * 4]) {
            if (!ao_bad) first_a = i;
            ao_bad++;
        }
    }
    snprintf(name, sizeof name, "%s mask R|A keeps the cleared G and B (102, 153)", size);
    vku_report(kept_bad == 0, name, "%zu pixels changed; first at (%zu,%zu): G %u B %u", kept_bad, first_k % w, first_k / w,
           (unsigned)masked[first_k * 4 + 1], (unsigned)masked[first_k * 4 + 2]);
    snprintf(name, sizeof name, "%s mask R|A writes the AO to R and A", size);
    vku_report(ao_bad == 0, name, "%zu pixels differ; first at (%zu,%zu): R %u A %u, AO %u", ao_bad, first_a % w, first_a / w,
           (unsigned)masked[first_a * 4], (unsigned)masked[first_a * 4 + 3], (unsigned)full[first_a * 4]);
}

/* The tests that need no device: the code strings, the version, NULL descs, uninitialised descs. */
static void api_without_device(void)
{
    AO_DESC d;
    uint32_t major = 99, minor = 99, patch = 99;
    const char *s;

    s = AO_GetReturnCodeString(6);
    vku_report(s && strcmp(s, "AO_RETURN_CODE_VULKAN_CALL_FAILED") == 0, "AO_GetReturnCodeString(6)", "got \"%s\"", s ? s : "(null)");
    s = AO_GetReturnCodeString(999);
    vku_report(s && strcmp(s, "AO_RETURN_CODE_UNKNOWN") == 0, "AO_GetReturnCodeString(999)", "got \"%s\"", s ? s : "(null)");
    s = AO_GetReturnCodeString(AO_RETURN_CODE_RESIZE_REQUIRED);
    vku_report(s && strcmp(s, "AO_RETURN_CODE_RESIZE_REQUIRED") == 0, "AO_GetReturnCodeString(15)", "got \"%s\"", s ? s : "(null)");

    vku_expect_code("AO_GetVersion(NULL, ...) is INVALID_POINTER", AO_GetVersion(NULL, &minor, &patch), AO_RETURN_CODE_INVALID_POINTER);
    if (vku_expect_code("AO_GetVersion", AO_GetVersion(&major, &minor, &patch), AO_RETURN_CODE_SUCCESS))
        vku_report(major == AO_VERSION_MAJOR && minor == AO_VERSION_MINOR && patch == AO_VERSION_PATCH,
               "AO_GetVersion matches AO_VERSION_*", "library %u.%u.%u, header %u.%u.%u", major, minor, patch,
               (unsigned)AO_VERSION_MAJOR, (unsigned)AO_VERSION_MINOR, (unsigned)AO_VERSION_PATCH);

    vku_expect_code("AO_GetDefaultDesc(NULL) is INVALID_POINTER", AO_GetDefaultDesc(NULL), AO_RETURN_CODE_INVALID_POINTER);
    vku_expect_code("AO_Initialize(NULL) is INVALID_POINTER", AO_Initialize(NULL), AO_RETURN_CODE_INVALID_POINTER);
    vku_expect_code("AO_Resize(NULL) is INVALID_POINTER", AO_Resize(NULL), AO_RETURN_CODE_INVALID_POINTER);
    vku_expect_code("AO_Render(NULL) is INVALID_POINTER", AO_Render(NULL), AO_RETURN_CODE_INVALID_POINTER);
    vku_expect_code("AO_Release(NULL) is INVALID_POINTER", AO_Release(NULL), AO_RETURN_CODE_INVALID_POINTER);

    memset(&d, 0, sizeof d);
    vku_expect_code("AO_GetDefaultDesc", AO_GetDefaultDesc(&d), AO_RETURN_CODE_SUCCESS);
    vku_report(d.m_pOpaque == NULL && d.m_SampleCount[0] == AO_SAMPLE_COUNT_LOW && d.m_LayerProcess[0] == AO_LAYER_PROCESS_DEINTERLEAVE_NONE &&
               d.m_LayerProcess[1] == AO_LAYER_PROCESS_DEINTERLEAVE_NONE && d.m_LayerProcess[2] == AO_LAYER_PROCESS_DEINTERLEAVE_NONE &&
               d.m_MultiResLayerScale[1] == 0.5f && d.m_MultiResLayerScale[2] == 0.25f &&
               d.m_OutputChannelsFlag == 0xF && d.m_PowIntensity[0] == 1.0f,
           "AO_GetDefaultDesc defaults (opaque NULL, AMD's three layers at 1, 0.5, 0.25, mask 0xF)", "unexpected defaults");
    vku_expect_code("AO_Render on a default desc never initialised is NOT_INITIALIZED", AO_Render(&d), AO_RETURN_CODE_NOT_INITIALIZED);
    d.m_SrvSize.x = 64;
    d.m_SrvSize.y = 32;
    vku_expect_code("AO_Resize before AO_Initialize is NOT_INITIALIZED", AO_Resize(&d), AO_RETURN_CODE_NOT_INITIALIZED);
    vku_expect_code("AO_Release on a desc never initialised is SUCCESS", AO_Release(&d), AO_RETURN_CODE_SUCCESS);
}

static void set_size(AO_DESC *d, const Scene *s)
{
    d->m_SrvSize.x = s->w;
    d->m_SrvSize.y = s->h;
    d->m_Camera = s->camera;
}

/* The frame fields engine_frame sets for its default options: a copy that fails is refused
   for the one field it changed. */
static void set_frame_fields(AO_DESC *d, const Targets *t)
{
    d->m_pDeviceContext = g.cmd;
    d->m_pSrvDepth = t->depth.view;
    d->m_SrvDepthLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    d->m_pRtvOutputAO = t->out.view;
    d->m_pRtvOutputImage = VK_NULL_HANDLE;
    d->m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    d->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
}

/* A change (`change`) that needs a Resize: AO_Render refuses until AO_Resize (`resize`); whether
   the Resize succeeded. */
static int change_needs_resize(const char *size, const char *change, const char *resize, AO_DESC *d)
{
    char name[300];
    snprintf(name, sizeof name, "%s Render after %s without Resize is RESIZE_REQUIRED", size, change);
    expect_render_fails(name, d, AO_RETURN_CODE_RESIZE_REQUIRED);
    snprintf(name, sizeof name, "%s AO_Resize %s", size, resize);
    return vku_expect_code(name, AO_Resize(d), AO_RETURN_CODE_SUCCESS);
}

/* AO_Render of a copy b of the valid desc d, with EDIT (one or more assignments to b) applied,
   must fail with CODE. */
#define EXPECT_EDIT_FAILS(EDIT, NAME, CODE)  \
    do {                                     \
        b = *d;                              \
        EDIT;                                \
        expect_render_fails(NAME, &b, CODE); \
    } while (0)

/* Bad inputs to AO_Render on an initialised, resized engine desc; each restores the desc. */
static void bad_render_inputs(AO_DESC *d, const Targets *t)
{
    AO_DESC b;
    /* A valid frame's desc (what engine_frame sets), edited one field at a time in a copy.
       The header forbids copying a desc that holds a context because both copies would own
       it; these copies are only read by AO_Render and never initialised or released. */
    set_frame_fields(d, t);

    EXPECT_EDIT_FAILS(b.m_pDeviceContext = VK_NULL_HANDLE,
                      "Render with m_pDeviceContext NULL is INVALID_DEVICE_CONTEXT",
                      AO_RETURN_CODE_INVALID_DEVICE_CONTEXT);
    EXPECT_EDIT_FAILS(b.m_pSrvDepth = VK_NULL_HANDLE, "Render with m_pSrvDepth NULL is INVALID_POINTER",
                      AO_RETURN_CODE_INVALID_POINTER);
    EXPECT_EDIT_FAILS(b.m_pRtvOutputAO = VK_NULL_HANDLE, "Render with m_pRtvOutputAO NULL is INVALID_POINTER",
                      AO_RETURN_CODE_INVALID_POINTER);
    EXPECT_EDIT_FAILS(b.m_SampleCount[0] = 7, "Render with m_SampleCount[0] = 7 is INVALID_ARGUMENT",
                      AO_RETURN_CODE_INVALID_ARGUMENT);
    /* Layer 1 is built now: turning it on is a configuration change like any other. */
    EXPECT_EDIT_FAILS(b.m_LayerProcess[1] = AO_LAYER_PROCESS_DEINTERLEAVE_NONE,
                      "Render after turning layer 1 on without Resize is RESIZE_REQUIRED",
                      AO_RETURN_CODE_RESIZE_REQUIRED);
    EXPECT_EDIT_FAILS(b.m_OutputChannelsFlag = 16, "Render with m_OutputChannelsFlag = 16 is INVALID_ARGUMENT",
                      AO_RETURN_CODE_INVALID_ARGUMENT);
    EXPECT_EDIT_FAILS(b.m_Camera.m_FarPlane = b.m_Camera.m_NearPlane,
                      "Render with m_FarPlane == m_NearPlane is INVALID_ARGUMENT", AO_RETURN_CODE_INVALID_ARGUMENT);
    EXPECT_EDIT_FAILS(b.m_SrvDepthLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      "Render with m_SrvDepthLayout TRANSFER_DST is INVALID_ARGUMENT", AO_RETURN_CODE_INVALID_ARGUMENT);
    EXPECT_EDIT_FAILS(b.m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      "Render without m_pRtvOutputImage and Before != After is INVALID_ARGUMENT",
                      AO_RETURN_CODE_INVALID_ARGUMENT);
    EXPECT_EDIT_FAILS(b.m_pRtvOutputImage = t->out.image;
                      b.m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_UNDEFINED;
                      b.m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_UNDEFINED,
                      "Render with m_pRtvOutputImage and m_RtvOutputLayoutAfter UNDEFINED is INVALID_ARGUMENT",
                      AO_RETURN_CODE_INVALID_ARGUMENT);
    EXPECT_EDIT_FAILS(b.m_NormalOption = AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV;
                      b.m_pSrvNormal = VK_NULL_HANDLE,
                      "Render with the normal option and m_pSrvNormal NULL is INVALID_POINTER",
                      AO_RETURN_CODE_INVALID_POINTER);
    EXPECT_EDIT_FAILS(b.m_SampleCount[0] = AO_SAMPLE_COUNT_MEDIUM,
                      "Render after changing m_SampleCount without Resize is RESIZE_REQUIRED",
                      AO_RETURN_CODE_RESIZE_REQUIRED);
    EXPECT_EDIT_FAILS(b.m_RtvOutputFormat = VK_FORMAT_R8_UNORM,
                      "Render after changing m_RtvOutputFormat without Resize is RESIZE_REQUIRED",
                      AO_RETURN_CODE_RESIZE_REQUIRED);
    /* A format the output pass does not support at all: AO_Render's doc lists RESIZE_REQUIRED
       for a changed output format (UNSUPPORTED_FORMAT is AO_Resize's code, not AO_Render's). */
    EXPECT_EDIT_FAILS(b.m_RtvOutputFormat = VK_FORMAT_R8G8_UNORM,
                      "Render after changing m_RtvOutputFormat to R8G8_UNORM without Resize is RESIZE_REQUIRED",
                      AO_RETURN_CODE_RESIZE_REQUIRED);
    EXPECT_EDIT_FAILS(b.m_RtvOutputFormat = VK_FORMAT_UNDEFINED,
                      "Render after changing m_RtvOutputFormat to UNDEFINED without Resize is RESIZE_REQUIRED",
                      AO_RETURN_CODE_RESIZE_REQUIRED);
    /* The host-memory path (run before this) built an R32_SFLOAT / mask R output of its own:
       that pipeline must not stand in for the engine's AO_Resize. */
    EXPECT_EDIT_FAILS(b.m_RtvOutputFormat = VK_FORMAT_R32_SFLOAT;
                      b.m_OutputChannelsFlag = AO_OUTPUT_CHANNEL_R,
                      "Render with the host path's output (R32_SFLOAT, mask R) without Resize is RESIZE_REQUIRED",
                      AO_RETURN_CODE_RESIZE_REQUIRED);

    vku_expect_code("AO_ChangeLowResolution with layers 1-2 off is SUCCESS", AO_ChangeLowResolution(d), AO_RETURN_CODE_SUCCESS);
    /* Turning layer 2 on through AO_ChangeLowResolution rebuilds the context for it: the old
       desc (layer 2 off) then needs a change back before it renders again. */
    b = *d;
    b.m_LayerProcess[2] = AO_LAYER_PROCESS_DEINTERLEAVE_2;
    vku_expect_code("AO_ChangeLowResolution with layer 2 on (DEINTERLEAVE_2)", AO_ChangeLowResolution(&b), AO_RETURN_CODE_SUCCESS);
    expect_render_fails("Render with layer 2 off after AO_ChangeLowResolution turned it on is RESIZE_REQUIRED", d,
                        AO_RETURN_CODE_RESIZE_REQUIRED);
    vku_expect_code("AO_ChangeLowResolution back to layer 2 off", AO_ChangeLowResolution(d), AO_RETURN_CODE_SUCCESS);
}
#undef EXPECT_EDIT_FAILS

static void host_memory_bad_inputs(const AO_DESC *d, const Scene *s, float *out)
{
    vku_expect_code("AO_RenderHostMemory with depth NULL is INVALID_POINTER", AO_RenderHostMemory(d, NULL, NULL, out),
                AO_RETURN_CODE_INVALID_POINTER);
    vku_expect_code("AO_RenderHostMemory with ao_out NULL is INVALID_POINTER", AO_RenderHostMemory(d, s->depth, NULL, NULL),
                AO_RETURN_CODE_INVALID_POINTER);
}

/* ---- Multi-layer, blur, random taps, AO_ChangeLowResolution ----------------------------------- */

/* Layer 0 alone at full resolution (the default set-up), with `blur0` on it; fixed taps. */
static void layers_single(AO_DESC *d, AO_BILATERAL_BLUR_RADIUS blur0)
{
    static const float default_scale[AO_LAYER_COUNT] = {1.0f, 0.5f, 0.25f};
    int i;
    for (i = 0; i < AO_LAYER_COUNT; i++) {
        d->m_LayerProcess[i] = i == 0 ? AO_LAYER_PROCESS_DEINTERLEAVE_NONE : AO_LAYER_PROCESS_NONE;
        d->m_MultiResLayerScale[i] = default_scale[i];
        d->m_BilateralBlurRadius[i] = i == 0 ? blur0 : AO_BILATERAL_BLUR_RADIUS_NONE;
        d->m_TapType[i] = AO_TAP_TYPE_FIXED;
    }
    d->m_UpsampleMode = AO_UPSAMPLE_MODE_POINT;
}

/* AMD's v1.0 multi-resolution set-up: three layers without de-interleave at scales 1, 0.25 and
   0.12, each with `blur` (the same radius everywhere: one blur after the combine). */
static void layers_v1(AO_DESC *d, AO_BILATERAL_BLUR_RADIUS blur)
{
    static const float scale[AO_LAYER_COUNT] = {1.0f, 0.25f, 0.12f};
    int i;
    layers_single(d, blur);
    for (i = 0; i < AO_LAYER_COUNT; i++) {
        d->m_LayerProcess[i] = AO_LAYER_PROCESS_DEINTERLEAVE_NONE;
        d->m_MultiResLayerScale[i] = scale[i];
        d->m_BilateralBlurRadius[i] = blur;
    }
}

/* AMD's v2.0 set-up: layer 0 at full resolution, layer 1 de-interleaved 8x8 at scale 1, layer 2
   off; radii `blur0` and `blur1` (different radii: each layer is blurred on its own). */
static void layers_v2(AO_DESC *d, AO_BILATERAL_BLUR_RADIUS blur0, AO_BILATERAL_BLUR_RADIUS blur1)
{
    layers_single(d, blur0);
    d->m_LayerProcess[1] = AO_LAYER_PROCESS_DEINTERLEAVE_8;
    d->m_MultiResLayerScale[1] = 1.0f;
    d->m_BilateralBlurRadius[1] = blur1;
}

static void set_normals(AO_DESC *d, const Targets *t, int on)
{
    d->m_NormalOption = on ? AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV : AO_NORMAL_OPTION_NONE;
    d->m_NormalDecode = AO_NORMAL_DECODE_SIGNED;
    d->m_pSrvNormal = on ? t->normal.view : VK_NULL_HANDLE;
    d->m_SrvNormalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
}

/*
 * AO_Resize, one engine frame into `rgba` and, with `host`, AO_RenderHostMemory on the same desc
 * and depth compared with it. `what` names the set-up in the test names. Returns 1 when the
 * engine frame succeeded (and the host comparison, if any, was run).
 */
static int resize_and_render(const char *what, AO_DESC *d, const Scene *s, const Targets *t, int normals, uint8_t *rgba,
                             float *host)
{
    char name[400];
    FrameOptions opt;
    memset(&opt, 0, sizeof opt);
    opt.normals = normals;
    snprintf(name, sizeof name, "%s: AO_Resize", what);
    if (!vku_expect_code(name, AO_Resize(d), AO_RETURN_CODE_SUCCESS)) return 0;
    memset(rgba, 0, (size_t)s->w * s->h * 4);
    snprintf(name, sizeof name, "%s: engine AO_Render", what);
    if (!vku_expect_code(name, engine_frame(d, t, &opt, rgba), AO_RETURN_CODE_SUCCESS)) return 0;
    if (host) {
        size_t i, n = (size_t)s->w * s->h;
        for (i = 0; i < n; i++) host[i] = -1.0f;
        snprintf(name, sizeof name, "%s: AO_RenderHostMemory", what);
        if (!vku_expect_code(name, AO_RenderHostMemory(d, s->depth, normals ? s->normals : NULL, host), AO_RETURN_CODE_SUCCESS))
            return 0;
        snprintf(name, sizeof name, "%s: engine path == host-memory path", what);
        compare_with_host(name, rgba, host, s->w, s->h);
    }
    return 1;
}

/*
 * A multi-layer result against the single layer 0 with the same blur on it. The combine takes
 * the minimum over the layers and the blur's weights depend on depth only (it is monotone), so
 * adding layers can only darken: multi <= single + 1/255 everywhere; and the extra layers must
 * change something: some pixel darker by more than 2/255.
 */
static void compare_layers(const char *what, const uint8_t *multi, const uint8_t *single, uint32_t w, uint32_t h)
{
    char name[400];
    size_t i, n = (size_t)w * h, above = 0, darker = 0, first = 0;
    int max_gain = 0;
    for (i = 0; i < n; i++) {
        int m = multi[i * 4], o = single[i * 4];
        if (m > o + 1) {
            if (!above) first = i;
            above++;
        }
        if (o - m > 2) darker++;
        if (o - m > max_gain) max_gain = o - m;
    }
    snprintf(name, sizeof name, "%s: every pixel <= the single layer's + 1/255", what);
    vku_report(above == 0, name, "%zu of %zu pixels brighter; first at (%zu,%zu): %u vs single %u", above, n, first % w,
           first / w, (unsigned)multi[first * 4], (unsigned)single[first * 4]);
    snprintf(name, sizeof name, "%s: the extra layers darken some pixel by > 2/255", what);
    vku_report(darker > 0, name, "no pixel darker than the single layer by more than 2/255 (max %d/255)", max_gain);
    printf("# %s: %zu of %zu pixels darker than the single layer by > 2/255 (max %d/255)\n", what, darker, n, max_gain);
}

/* Pixels whose R differs between two RGBA8 results. */
static size_t count_differing(const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h)
{
    size_t i, n = (size_t)w * h, k = 0;
    for (i = 0; i < n; i++)
        if (a[i * 4] != b[i * 4]) k++;
    return k;
}

/* Timings of the newest frame (a v1.0 frame with a blur after the combine): every pass it ran
   took time, and the parts (the intervals it ran; skipped ones read 0) stay within the total. */
static void timings_of_multi_layer_frame(const char *what, const AO_DESC *d)
{
    char name[400];
    AO_TIMINGS t;
    AO_RETURN_CODE code;
    double sum;
    memset(&t, 0, sizeof t);
    code = AO_GetTimings(d, &t);
    snprintf(name, sizeof name, "%s: AO_GetTimings", what);
    if (code == AO_RETURN_CODE_UNSUPPORTED_DEVICE) {
        /* Nothing of the timings to check: not counted. */
        printf("# %s: skipped, the queue has no timestamps\n", name);
        return;
    }
    if (!vku_expect_code(name, code, AO_RETURN_CODE_SUCCESS)) return;
    printf("# %s timings (ms): preprocess %.4f ao %.4f upsample %.4f blur %.4f combine %.4f output %.4f total %.4f\n", what,
           (double)t.m_PreprocessMs, (double)t.m_AoPassMs, (double)t.m_UpsampleMs, (double)t.m_BlurMs,
           (double)t.m_CombineMs, (double)t.m_OutputPassMs, (double)t.m_TotalMs);
    snprintf(name, sizeof name, "%s: pre-process, AO, upsample, blur, combine and output passes all timed > 0", what);
    vku_report(t.m_PreprocessMs > 0.0f && t.m_AoPassMs > 0.0f && t.m_UpsampleMs > 0.0f && t.m_BlurMs > 0.0f &&
               t.m_CombineMs > 0.0f && t.m_OutputPassMs > 0.0f,
           name, "a pass the frame ran reads 0");
    sum = (double)t.m_PreprocessMs + t.m_AoPassMs + t.m_UpsampleMs + t.m_BlurMs + t.m_CombineMs + t.m_OutputPassMs;
    snprintf(name, sizeof name, "%s: the passes' times stay within m_TotalMs", what);
    vku_report(sum <= (double)t.m_TotalMs + 1e-3 + 1e-4 * (double)t.m_TotalMs, name, "sum %.6f, total %.6f", sum,
           (double)t.m_TotalMs);
}

/* Test 1: AMD's v1.0 and v2.0 set-ups with blur, depth only and with normals. */
static void multi_layer_tests(const char *size, AO_DESC *d, const Scene *s, const Targets *t)
{
    size_t texels = (size_t)s->w * s->h;
    uint8_t *single = calloc(texels, 4), *multi = calloc(texels, 4);
    float *host = calloc(texels, sizeof *host);
    char what[200];
    int normals;
    if (!single || !multi || !host) fatal("multi-layer allocation", VK_ERROR_OUT_OF_HOST_MEMORY);

    for (normals = 0; normals < 2; normals++) {
        const char *mode = normals ? "normals" : "depth only";
        int ok;
        set_normals(d, t, normals);

        /* v1.0, one blur (radius 4) after the combine, against layer 0 with the same blur. */
        layers_single(d, AO_BILATERAL_BLUR_RADIUS_4);
        snprintf(what, sizeof what, "%s single layer, blur 4, %s", size, mode);
        ok = resize_and_render(what, d, s, t, normals, single, NULL);
        layers_v1(d, AO_BILATERAL_BLUR_RADIUS_4);
        snprintf(what, sizeof what, "%s v1.0 layers {1, 0.25, 0.12}, blur 4 after the combine, %s", size, mode);
        if (resize_and_render(what, d, s, t, normals, multi, host) && ok) compare_layers(what, multi, single, s->w, s->h);
        if (!normals) timings_of_multi_layer_frame(what, d);

        /* v2.0, per-layer blur (radii 2 and 8), against layer 0 with blur 2. */
        layers_single(d, AO_BILATERAL_BLUR_RADIUS_2);
        snprintf(what, sizeof what, "%s single layer, blur 2, %s", size, mode);
        ok = resize_and_render(what, d, s, t, normals, single, NULL);
        layers_v2(d, AO_BILATERAL_BLUR_RADIUS_2, AO_BILATERAL_BLUR_RADIUS_8);
        snprintf(what, sizeof what, "%s v2.0 layers {1, 8x8 de-interleaved}, blur 2 and 8 per layer, %s", size, mode);
        if (resize_and_render(what, d, s, t, normals, multi, host) && ok) compare_layers(what, multi, single, s->w, s->h);
    }
    set_normals(d, t, 0);
    free(single);
    free(multi);
    free(host);
}

/* RANDOM_CB, then RANDOM_SRV on the first `layers` layers (each against the host path where
   its `host` is given): the two read the same pattern, so the images are equal. Whether the
   RANDOM_CB frame (in `cb`) rendered. */
static int random_cb_equals_srv(const char *size, const char *label, const char *where, unsigned layers, AO_DESC *d,
                                const Scene *s, const Targets *t, uint8_t *cb, uint8_t *srv, float *host_cb,
                                float *host_srv)
{
    char what[200], name[400];
    unsigned i;
    int ok_cb, ok_srv;
    for (i = 0; i < layers; i++) d->m_TapType[i] = AO_TAP_TYPE_RANDOM_CB;
    snprintf(what, sizeof what, "%s %s RANDOM_CB taps%s", size, label, where);
    ok_cb = resize_and_render(what, d, s, t, 0, cb, host_cb);
    for (i = 0; i < layers; i++) d->m_TapType[i] = AO_TAP_TYPE_RANDOM_SRV;
    snprintf(what, sizeof what, "%s %s RANDOM_SRV taps%s", size, label, where);
    ok_srv = resize_and_render(what, d, s, t, 0, srv, host_srv);
    if (ok_cb && ok_srv) {
        snprintf(name, sizeof name, "%s %s RANDOM_CB == RANDOM_SRV", size, label);
        compare_rgba(name, cb, srv, s->w, s->h);
    }
    return ok_cb;
}

/* Test 2: RANDOM_CB and RANDOM_SRV read the same pattern; both differ from FIXED. */
static void random_tap_tests(const char *size, AO_DESC *d, const Scene *s, const Targets *t)
{
    size_t texels = (size_t)s->w * s->h;
    uint8_t *fixed = calloc(texels, 4), *cb = calloc(texels, 4), *srv = calloc(texels, 4);
    float *host = calloc(texels, sizeof *host);
    char what[200], name[400];
    int ok_fixed, ok_cb;
    if (!fixed || !cb || !srv || !host) fatal("random-tap allocation", VK_ERROR_OUT_OF_HOST_MEMORY);
    set_normals(d, t, 0);

    layers_single(d, AO_BILATERAL_BLUR_RADIUS_NONE);
    snprintf(what, sizeof what, "%s layer 0 FIXED taps", size);
    ok_fixed = resize_and_render(what, d, s, t, 0, fixed, NULL);
    ok_cb = random_cb_equals_srv(size, "layer 0", "", 1, d, s, t, cb, srv, host, host);
    if (ok_fixed && ok_cb) {
        size_t k = count_differing(cb, fixed, s->w, s->h);
        snprintf(name, sizeof name, "%s layer 0 random taps differ from FIXED somewhere", size);
        vku_report(k > 0, name, "RANDOM_CB and FIXED give the same image");
        printf("# %s: random taps differ from FIXED at %zu of %zu pixels\n", size, k, texels);
    }

    /* The de-interleaved layer's random kernel (v2.0 with random taps on both layers). */
    layers_v2(d, AO_BILATERAL_BLUR_RADIUS_NONE, AO_BILATERAL_BLUR_RADIUS_NONE);
    random_cb_equals_srv(size, "v2.0", " on both layers", 2, d, s, t, cb, srv, host, NULL);
    layers_single(d, AO_BILATERAL_BLUR_RADIUS_NONE);
    free(fixed);
    free(cb);
    free(srv);
    free(host);
}

/*
 * AO_ChangeLowResolution (the check named `what`), then an engine frame without AO_Resize into
 * `out`: it equals the host path, and the change shows, `out` differs from `previous`
 * somewhere (the check `what: differs`; `same` is its failure, `note` the count's line).
 * Whether the call and the frame succeeded.
 */
static int change_and_render(const char *what, const char *differs, const char *same, const char *note, AO_DESC *d,
                             const Scene *s, const Targets *t, const FrameOptions *o, uint8_t *out, const uint8_t *previous,
                             float *host)
{
    size_t k, texels = (size_t)s->w * s->h;
    char name[400];
    if (!vku_expect_code(what, AO_ChangeLowResolution(d), AO_RETURN_CODE_SUCCESS)) return 0;
    memset(out, 0, texels * 4);
    snprintf(name, sizeof name, "%s: engine AO_Render without AO_Resize", what);
    if (!vku_expect_code(name, engine_frame(d, t, o, out), AO_RETURN_CODE_SUCCESS)) return 0;
    snprintf(name, sizeof name, "%s: AO_RenderHostMemory", what);
    if (vku_expect_code(name, AO_RenderHostMemory(d, s->depth, NULL, host), AO_RETURN_CODE_SUCCESS)) {
        snprintf(name, sizeof name, "%s: engine path == host-memory path", what);
        compare_with_host(name, out, host, s->w, s->h);
    }
    k = count_differing(out, previous, s->w, s->h);
    snprintf(name, sizeof name, "%s: %s", what, differs);
    vku_report(k > 0, name, "%s", same);
    printf("# %s: %zu of %zu pixels %s\n", what, k, texels, note);
    return 1;
}

/* Test 3: AO_ChangeLowResolution through the engine path. */
static void change_low_resolution_tests(const char *size, AO_DESC *d, const Scene *s, const Targets *t)
{
    size_t texels = (size_t)s->w * s->h;
    uint8_t *before = calloc(texels, 4), *after = calloc(texels, 4), *again = calloc(texels, 4);
    float *host = calloc(texels, sizeof *host);
    char what[200], name[400];
    FrameOptions opt;
    AO_DESC b;
    if (!before || !after || !again || !host) fatal("ChangeLowResolution allocation", VK_ERROR_OUT_OF_HOST_MEMORY);
    memset(&opt, 0, sizeof opt);
    set_normals(d, t, 0);

    layers_v1(d, AO_BILATERAL_BLUR_RADIUS_NONE);
    snprintf(what, sizeof what, "%s v1.0 before AO_ChangeLowResolution", size);
    if (!resize_and_render(what, d, s, t, 0, before, NULL)) goto done;

    /* Layer 1 becomes 4x4 de-interleaved at half resolution; layer 0 and the size stay. */
    d->m_LayerProcess[1] = AO_LAYER_PROCESS_DEINTERLEAVE_4;
    d->m_MultiResLayerScale[1] = 0.5f;
    snprintf(what, sizeof what, "%s AO_ChangeLowResolution to layer 1 DEINTERLEAVE_4 at scale 0.5", size);
    if (!change_and_render(what, "the new layer 1 changes the image", "the image is the same as before the change", "changed",
                           d, s, t, &opt, after, before, host))
        goto done;

    /* Layer 0 may not change here: refused, and the context keeps what it had. */
    b = *d;
    b.m_SampleCount[0] = AO_SAMPLE_COUNT_MEDIUM;
    snprintf(name, sizeof name, "%s AO_ChangeLowResolution with a changed m_SampleCount[0] is INVALID_ARGUMENT", size);
    vku_expect_code(name, AO_ChangeLowResolution(&b), AO_RETURN_CODE_INVALID_ARGUMENT);
    b = *d;
    b.m_SrvSize.x = s->w + 1;
    snprintf(name, sizeof name, "%s AO_ChangeLowResolution with a changed m_SrvSize is INVALID_ARGUMENT", size);
    vku_expect_code(name, AO_ChangeLowResolution(&b), AO_RETURN_CODE_INVALID_ARGUMENT);
    b = *d;
    b.m_NormalOption = AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV;
    b.m_pSrvNormal = t->normal.view;
    snprintf(name, sizeof name, "%s AO_ChangeLowResolution with the normal option turned on is INVALID_ARGUMENT", size);
    vku_expect_code(name, AO_ChangeLowResolution(&b), AO_RETURN_CODE_INVALID_ARGUMENT);
    memset(again, 0, texels * 4);
    snprintf(name, sizeof name, "%s AO_Render after the refused AO_ChangeLowResolution (context kept)", size);
    if (vku_expect_code(name, engine_frame(d, t, &opt, again), AO_RETURN_CODE_SUCCESS)) {
        snprintf(name, sizeof name, "%s frame after the refused AO_ChangeLowResolution == frame before it", size);
        compare_rgba(name, again, after, s->w, s->h);
    }

    /* The upsample mode is AO_ChangeLowResolution's too. */
    d->m_UpsampleMode = AO_UPSAMPLE_MODE_BILATERAL;
    snprintf(what, sizeof what, "%s AO_ChangeLowResolution to the bilateral upsample", size);
    change_and_render(what, "differs from the point upsample somewhere", "the bilateral upsample gives the point upsample's image",
                      "differ from the point upsample", d, s, t, &opt, again, after, host);

done:
    layers_single(d, AO_BILATERAL_BLUR_RADIUS_NONE);
    free(before);
    free(after);
    free(again);
    free(host);
}

/* Tests 1 and 3 on the pillar scene, with its own images at the size of `main_scene`. */
static void pillar_scene_tests(const char *size, AO_DESC *d, const Scene *main_scene)
{
    Scene pillars;
    Targets targets;
    char where[64];
    if (!scene_build(&pillars, main_scene->w, main_scene->h, 1)) fatal("pillar scene allocation", VK_ERROR_OUT_OF_HOST_MEMORY);
    targets_create(&targets, &pillars);
    snprintf(where, sizeof where, "%s pillars,", size);
    multi_layer_tests(where, d, &pillars, &targets);
    change_low_resolution_tests(where, d, &pillars, &targets);
    /* The library may still reference these images in recorded work, and caches descriptor
       sets per view: wait before freeing; the caller's next AO_Resize drops the sets. */
    vkDeviceWaitIdle(g.device);
    targets_destroy(&targets);
    scene_free(&pillars);
}

/* AO_ChangeLowResolution on a context that was never resized. */
static void change_low_resolution_before_resize(const Scene *s)
{
    AO_DESC fresh;
    memset(&fresh, 0, sizeof fresh);
    AO_GetDefaultDesc(&fresh);
    vku_desc_set_device(&fresh, &g, "AO_HARNESS_VERBOSE");
    set_size(&fresh, s);
    layers_v1(&fresh, AO_BILATERAL_BLUR_RADIUS_NONE);
    if (vku_expect_code("fresh engine AO_Initialize (for AO_ChangeLowResolution)", AO_Initialize(&fresh), AO_RETURN_CODE_SUCCESS)) {
        vku_expect_code("AO_ChangeLowResolution before any AO_Resize is RESIZE_REQUIRED", AO_ChangeLowResolution(&fresh),
                    AO_RETURN_CODE_RESIZE_REQUIRED);
        vku_expect_code("AO_Release of the fresh context", AO_Release(&fresh), AO_RETURN_CODE_SUCCESS);
    }
}

/* A bad desc refused by AO_Resize and by AO_Render (which records nothing). */
static void expect_layer_desc_refused(const char *what, const AO_DESC *b)
{
    char name[400];
    snprintf(name, sizeof name, "AO_Resize with %s is INVALID_ARGUMENT", what);
    vku_expect_code(name, AO_Resize(b), AO_RETURN_CODE_INVALID_ARGUMENT);
    snprintf(name, sizeof name, "Render with %s is INVALID_ARGUMENT", what);
    expect_render_fails(name, b, AO_RETURN_CODE_INVALID_ARGUMENT);
}

/* Test 4: bad layer values, and every layer off. */
static void layer_bad_inputs(const char *size, AO_DESC *d, const Scene *s, const Targets *t)
{
    size_t i, texels = (size_t)s->w * s->h, kept = 0, ones = 0;
    uint8_t *rgba = calloc(texels, 4), *full = calloc(texels, 4);
    float *host = calloc(texels, sizeof *host);
    char name[400];
    FrameOptions opt;
    AO_DESC b;
    if (!rgba || !full || !host) fatal("bad-input allocation", VK_ERROR_OUT_OF_HOST_MEMORY);
    set_normals(d, t, 0);
    layers_single(d, AO_BILATERAL_BLUR_RADIUS_NONE);
    snprintf(name, sizeof name, "%s layer 0 alone, before the bad layer values", size);
    if (!resize_and_render(name, d, s, t, 0, full, NULL)) goto done;

    /* engine_frame's frame fields, so that the copies below fail on the layer value alone. */
    set_frame_fields(d, t);

    b = *d;
    b.m_LayerProcess[1] = AO_LAYER_PROCESS_DEINTERLEAVE_NONE;
    b.m_MultiResLayerScale[1] = 0.0f;
    expect_layer_desc_refused("layer 1 on and m_MultiResLayerScale[1] = 0", &b);
    vku_expect_code("AO_ChangeLowResolution with layer 1 on and m_MultiResLayerScale[1] = 0 is INVALID_ARGUMENT",
                AO_ChangeLowResolution(&b), AO_RETURN_CODE_INVALID_ARGUMENT);
    b.m_MultiResLayerScale[1] = 1.5f;
    expect_layer_desc_refused("layer 1 on and m_MultiResLayerScale[1] = 1.5", &b);
    b = *d;
    b.m_LayerProcess[2] = (AO_LAYER_PROCESS)7;
    expect_layer_desc_refused("m_LayerProcess[2] = 7", &b);
    vku_expect_code("AO_ChangeLowResolution with m_LayerProcess[2] = 7 is INVALID_ARGUMENT", AO_ChangeLowResolution(&b),
                AO_RETURN_CODE_INVALID_ARGUMENT);
    b = *d;
    b.m_LayerProcess[1] = AO_LAYER_PROCESS_DEINTERLEAVE_2;
    b.m_TapType[1] = (AO_TAP_TYPE)3;
    expect_layer_desc_refused("m_TapType[1] = 3", &b);
    b = *d;
    b.m_BilateralBlurRadius[0] = (AO_BILATERAL_BLUR_RADIUS)4;
    expect_layer_desc_refused("m_BilateralBlurRadius[0] = 4", &b);
    b = *d;
    b.m_UpsampleMode = (AO_UPSAMPLE_MODE)2;
    expect_layer_desc_refused("m_UpsampleMode = 2", &b);
    memset(&opt, 0, sizeof opt);
    memset(rgba, 0, texels * 4);
    snprintf(name, sizeof name, "%s AO_Render after the refused layer values (context kept)", size);
    if (vku_expect_code(name, engine_frame(d, t, &opt, rgba), AO_RETURN_CODE_SUCCESS)) {
        snprintf(name, sizeof name, "%s frame after the refused layer values == frame before them", size);
        compare_rgba(name, rgba, full, s->w, s->h);
    }

    /* Every layer off: AMD renders nothing. */
    for (i = 0; i < AO_LAYER_COUNT; i++) d->m_LayerProcess[i] = AO_LAYER_PROCESS_NONE;
    snprintf(name, sizeof name, "%s every layer off: AO_Resize", size);
    if (vku_expect_code(name, AO_Resize(d), AO_RETURN_CODE_SUCCESS)) {
        memset(&opt, 0, sizeof opt);
        opt.clear = 1;
        memset(rgba, 0, texels * 4);
        snprintf(name, sizeof name, "%s every layer off: AO_Render", size);
        if (vku_expect_code(name, engine_frame(d, t, &opt, rgba), AO_RETURN_CODE_SUCCESS)) {
            for (i = 0; i < texels; i++)
                if (memcmp(rgba + i * 4, CLEAR_RGBA, 4) == 0) kept++;
            snprintf(name, sizeof name, "%s every layer off: AO_Render records nothing (the cleared image is kept)", size);
            vku_report(kept == texels, name, "%zu of %zu pixels changed", texels - kept, texels);
        }
        for (i = 0; i < texels; i++) host[i] = 0.25f;
        snprintf(name, sizeof name, "%s every layer off: AO_RenderHostMemory", size);
        if (vku_expect_code(name, AO_RenderHostMemory(d, s->depth, NULL, host), AO_RETURN_CODE_SUCCESS)) {
            for (i = 0; i < texels; i++)
                if (host[i] == 1.0f) ones++;
            snprintf(name, sizeof name, "%s every layer off: AO_RenderHostMemory writes 1.0 everywhere", size);
            vku_report(ones == texels, name, "%zu of %zu values are not 1.0", texels - ones, texels);
        }
    }

done:
    layers_single(d, AO_BILATERAL_BLUR_RADIUS_NONE);
    snprintf(name, sizeof name, "%s AO_Resize back to layer 0 alone", size);
    vku_expect_code(name, AO_Resize(d), AO_RETURN_CODE_SUCCESS);
    free(rgba);
    free(full);
    free(host);
}

int main(void)
{
    static const uint32_t SIZES[2][2] = {{320, 180}, {333, 197}};
    const char *timeout_env = getenv("AO_HARNESS_TIMEOUT");
    unsigned timeout = timeout_env ? (unsigned)strtoul(timeout_env, NULL, 10) : 60u;
    AO_DESC engine, embedded, bad;
    AO_RETURN_CODE code;
    Scene scene;
    Targets targets;
    uint8_t *full = NULL, *other = NULL;
    float *host = NULL;
    int embedded_ok = 0, engine_ok = 0;
    size_t si;
    char name[200];

    /* The watchdog: the run must finish in bounded time; SIGALRM's default action ends it. */
    if (timeout) alarm(timeout);
    else g_fence_timeout_ns = UINT64_MAX;
    /* Validation of the embedded device the library creates (its own instance). */
    if (!getenv("AMD_AO_VALIDATION")) setenv("AMD_AO_VALIDATION", "1", 1);

    api_without_device();

    create_gpu();

    /* An engine device without its instance. */
    memset(&bad, 0, sizeof bad);
    AO_GetDefaultDesc(&bad);
    bad.m_pDevice = g.device;
    bad.m_pPhysicalDevice = g.physical;
    bad.m_pQueue = g.queue;
    vku_expect_code("AO_Initialize with an engine device and no m_pInstance is INVALID_DEVICE", AO_Initialize(&bad),
                AO_RETURN_CODE_INVALID_DEVICE);
    vku_report(bad.m_pOpaque == NULL && bad.m_pDevice == g.device, "failed AO_Initialize leaves the desc unchanged",
           "m_pOpaque %p", bad.m_pOpaque);
    AO_Release(&bad);

    /* The engine path. */
    memset(&engine, 0, sizeof engine);
    vku_expect_code("engine AO_GetDefaultDesc", AO_GetDefaultDesc(&engine), AO_RETURN_CODE_SUCCESS);
    /* One layer (AMD's sample's set-up), as the layer checks below assume; the defaults turn on
       all three. */
    engine.m_LayerProcess[1] = engine.m_LayerProcess[2] = AO_LAYER_PROCESS_NONE;
    vku_desc_set_device(&engine, &g, "AO_HARNESS_VERBOSE");
    engine.m_RtvOutputFormat = OUTPUT_FORMAT;
    engine_ok = vku_expect_code("engine AO_Initialize", AO_Initialize(&engine), AO_RETURN_CODE_SUCCESS);
    if (!engine_ok) {
        vku_gpu_destroy(&g);
        vku_summary();
        return 1;
    }
    {
        void *opaque = engine.m_pOpaque;
        char device_name[256];
        AO_RETURN_CODE named;
        vku_expect_code("AO_Initialize twice is ALREADY_INITIALIZED", AO_Initialize(&engine), AO_RETURN_CODE_ALREADY_INITIALIZED);
        vku_expect_code("AO_GetDefaultDesc on an initialised desc is ALREADY_INITIALIZED", AO_GetDefaultDesc(&engine),
                    AO_RETURN_CODE_ALREADY_INITIALIZED);
        vku_report(engine.m_pOpaque == opaque && engine.m_pDevice == g.device && engine.m_RtvOutputFormat == OUTPUT_FORMAT,
               "the refused calls left the desc unchanged", "the desc changed");
        memset(device_name, 0x7f, sizeof device_name);
        named = AO_GetDeviceName(&engine, device_name, sizeof device_name);
        vku_report(named == AO_RETURN_CODE_SUCCESS && strcmp(device_name, g.properties.deviceName) == 0,
                   "AO_GetDeviceName is the engine device's name", "got %s, \"%.64s\"; the device is \"%s\"",
                   vku_code_name(named), named == AO_RETURN_CODE_SUCCESS ? device_name : "", g.properties.deviceName);
        vku_expect_code("AO_GetDeviceName with size 0 is INVALID_ARGUMENT", AO_GetDeviceName(&engine, device_name, 0),
                    AO_RETURN_CODE_INVALID_ARGUMENT);
    }

    /* The embedded device, for the host-memory reference. */
    memset(&embedded, 0, sizeof embedded);
    AO_GetDefaultDesc(&embedded);
    embedded.m_LayerProcess[1] = embedded.m_LayerProcess[2] = AO_LAYER_PROCESS_NONE; /* as the engine's */
    embedded.m_pDevice = VK_NULL_HANDLE;
    embedded.m_RtvOutputFormat = VK_FORMAT_UNDEFINED;
    embedded.m_EnableVerboseLogging = vku_env_flag("AO_HARNESS_VERBOSE");
    embedded_ok = vku_expect_code("embedded AO_Initialize", AO_Initialize(&embedded), AO_RETURN_CODE_SUCCESS);
    if (embedded_ok)
        vku_report(embedded.m_pDevice != VK_NULL_HANDLE && embedded.m_pInstance != VK_NULL_HANDLE && embedded.m_pQueue != VK_NULL_HANDLE,
               "embedded AO_Initialize writes its device, instance and queue", "device %p instance %p queue %p",
               (void *)embedded.m_pDevice, (void *)embedded.m_pInstance, (void *)embedded.m_pQueue);

    for (si = 0; si < 2; si++) {
        uint32_t w = SIZES[si][0], h = SIZES[si][1];
        size_t texels = (size_t)w * h;
        char size[32];
        FrameOptions opt;
        snprintf(size, sizeof size, "%ux%u", w, h);

        if (!scene_build(&scene, w, h, 0)) fatal("scene allocation", VK_ERROR_OUT_OF_HOST_MEMORY);
        full = calloc(texels, 4);
        other = calloc(texels, 4);
        host = calloc(texels, sizeof *host);
        if (!full || !other || !host) fatal("result allocation", VK_ERROR_OUT_OF_HOST_MEMORY);
        targets_create(&targets, &scene);

        if (si == 0) {
            /* No Resize yet. */
            set_size(&engine, &scene);
            memset(&opt, 0, sizeof opt);
            engine.m_pDeviceContext = g.cmd;
            engine.m_pSrvDepth = targets.depth.view;
            engine.m_pRtvOutputAO = targets.out.view;
            expect_render_fails("Render before any AO_Resize is RESIZE_REQUIRED", &engine, AO_RETURN_CODE_RESIZE_REQUIRED);
            engine.m_SrvSize.x = 0;
            vku_expect_code("AO_Resize with m_SrvSize.x 0 is INVALID_ARGUMENT", AO_Resize(&engine), AO_RETURN_CODE_INVALID_ARGUMENT);
            engine.m_SrvSize.x = w;
        } else {
            /* The size changed (the previous size's images are gone): Render must refuse. */
            set_size(&engine, &scene);
            engine.m_pDeviceContext = g.cmd;
            engine.m_pSrvDepth = targets.depth.view;
            engine.m_pRtvOutputAO = targets.out.view;
            expect_render_fails("Render after changing m_SrvSize without Resize is RESIZE_REQUIRED", &engine,
                                AO_RETURN_CODE_RESIZE_REQUIRED);
        }
        snprintf(name, sizeof name, "%s engine AO_Resize", size);
        if (!vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_SUCCESS)) goto next_size;

        /* (a) the engine path against the host-memory path on the same context. */
        memset(&opt, 0, sizeof opt);
        snprintf(name, sizeof name, "%s engine AO_Render", size);
        if (!vku_expect_code(name, engine_frame(&engine, &targets, &opt, full), AO_RETURN_CODE_SUCCESS)) goto next_size;
        channels_equal(size, full, w, h);
        if (si == 0) capture_test(size, &engine, &targets, &scene, &opt);
        snprintf(name, sizeof name, "%s engine AO_RenderHostMemory", size);
        if (vku_expect_code(name, AO_RenderHostMemory(&engine, scene.depth, NULL, host), AO_RETURN_CODE_SUCCESS)) {
            snprintf(name, sizeof name, "%s engine path == host-memory path (same context)", size);
            compare_with_host(name, full, host, w, h);
        }

        /* (b) against the embedded device's host-memory path. */
        if (embedded_ok) {
            set_size(&embedded, &scene);
            snprintf(name, sizeof name, "%s embedded AO_Resize", size);
            if (vku_expect_code(name, AO_Resize(&embedded), AO_RETURN_CODE_SUCCESS)) {
                memset(host, 0, texels * sizeof *host);
                snprintf(name, sizeof name, "%s embedded AO_RenderHostMemory", size);
                if (vku_expect_code(name, AO_RenderHostMemory(&embedded, scene.depth, NULL, host), AO_RETURN_CODE_SUCCESS)) {
                    snprintf(name, sizeof name, "%s engine path == embedded host-memory path", size);
                    compare_with_host(name, full, host, w, h);
                }
            }
        }

        /* (c), (d) closed forms of the scene. */
        closed_form_checks(size, &scene, full);

        if (si == 0) {
            /* A failed Resize keeps what the context had. */
            engine.m_SrvSize.y = 0;
            snprintf(name, sizeof name, "%s AO_Resize with m_SrvSize.y 0 after a good Resize is INVALID_ARGUMENT", size);
            vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_INVALID_ARGUMENT);
            engine.m_SrvSize.y = h;
            frame_matches(size, "Render after a failed Resize (context kept)",
                          "second frame == first frame",
                          &engine, &targets, &opt, other, full);
            /* Resize refusals keep the context too. */
            engine.m_RtvOutputFormat = VK_FORMAT_R8G8_UNORM;
            snprintf(name, sizeof name, "%s AO_Resize with m_RtvOutputFormat R8G8_UNORM is UNSUPPORTED_FORMAT", size);
            vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_UNSUPPORTED_FORMAT);
            engine.m_RtvOutputFormat = OUTPUT_FORMAT;
            engine.m_SrvSize.x = 20000;
            snprintf(name, sizeof name, "%s AO_Resize beyond maxImageDimension2D is INVALID_ARGUMENT", size);
            vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_INVALID_ARGUMENT);
            engine.m_SrvSize.x = w;
            engine.m_Camera.m_Fov = PI_F;
            snprintf(name, sizeof name, "%s AO_Resize with m_Fov = pi is INVALID_ARGUMENT", size);
            vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_INVALID_ARGUMENT);
            engine.m_Camera = scene.camera;
            /* Mask 0 means all four channels: the same output as 8|4|2|1, no Resize needed. */
            engine.m_OutputChannelsFlag = 0;
            frame_matches(size, "AO_Render with m_OutputChannelsFlag 0 after failed Resizes, no Resize",
                          "mask 0 == mask 8|4|2|1",
                          &engine, &targets, &opt, other, full);
            engine.m_OutputChannelsFlag = 8 | 4 | 2 | 1;
            frames_match(size, LAYOUT_VARIANTS, sizeof LAYOUT_VARIANTS / sizeof LAYOUT_VARIANTS[0], &engine, &targets, other,
                         full);
            /* The engine re-creates its depth buffer at the same size and, as the README asks
               after re-creating views, calls AO_Resize (the library caches descriptor sets per
               view handle, and a new view may get the old handle back: without the validation
               layer's handle wrapping it does on lavapipe, see AO_HARNESS_NO_VALIDATION). */
            vkDeviceWaitIdle(g.device);
            vku_image_destroy(g.device, &targets.depth);
            depth_create(&targets.depth, w, h);
            snprintf(name, sizeof name, "%s AO_Resize after re-creating the depth view (same size)", size);
            vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_SUCCESS);
            frame_matches(size, "AO_Render with the re-created depth view",
                          "re-created depth view == first frame",
                          &engine, &targets, &opt, other, full);
            bad_render_inputs(&engine, &targets);
            host_memory_bad_inputs(&engine, &scene, host);
        }

        /* (e) the channel mask over a cleared image. */
        engine.m_OutputChannelsFlag = AO_OUTPUT_CHANNEL_R | AO_OUTPUT_CHANNEL_A;
        if (change_needs_resize(size, "changing the mask", "for mask R|A", &engine)) {
            memset(&opt, 0, sizeof opt);
            opt.clear = 1;
            snprintf(name, sizeof name, "%s AO_Render with mask R|A", size);
            if (vku_expect_code(name, engine_frame(&engine, &targets, &opt, other), AO_RETURN_CODE_SUCCESS))
                mask_checks(size, other, full, w, h);
        }
        engine.m_OutputChannelsFlag = 8 | 4 | 2 | 1;
        snprintf(name, sizeof name, "%s AO_Resize back to mask 8|4|2|1", size);
        vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_SUCCESS);

        /* (f) the library transitions the image (m_pRtvOutputImage). */
        frames_match(size, IMAGE_VARIANTS, sizeof IMAGE_VARIANTS / sizeof IMAGE_VARIANTS[0], &engine, &targets, other, full);

        /* (g) the normal option through the engine path. */
        engine.m_NormalOption = AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV;
        engine.m_NormalDecode = AO_NORMAL_DECODE_SIGNED;
        engine.m_pSrvNormal = targets.normal.view;
        engine.m_SrvNormalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        if (change_needs_resize(size, "turning normals on", "with normals", &engine)) {
            memset(&opt, 0, sizeof opt);
            opt.normals = 1;
            snprintf(name, sizeof name, "%s AO_Render with normals", size);
            if (vku_expect_code(name, engine_frame(&engine, &targets, &opt, other), AO_RETURN_CODE_SUCCESS)) {
                snprintf(name, sizeof name, "%s AO_RenderHostMemory with normals", size);
                if (vku_expect_code(name, AO_RenderHostMemory(&engine, scene.depth, scene.normals, host), AO_RETURN_CODE_SUCCESS)) {
                    snprintf(name, sizeof name, "%s engine path == host-memory path, with normals", size);
                    compare_with_host(name, other, host, w, h);
                }
                if (si == 0) {
                    snprintf(name, sizeof name, "%s AO_RenderHostMemory with normals NULL is INVALID_POINTER", size);
                    vku_expect_code(name, AO_RenderHostMemory(&engine, scene.depth, NULL, host), AO_RETURN_CODE_INVALID_POINTER);
                    engine.m_SrvNormalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
                    snprintf(name, sizeof name, "%s Render with m_SrvNormalLayout DEPTH_STENCIL_READ_ONLY is INVALID_ARGUMENT", size);
                    expect_render_fails(name, &engine, AO_RETURN_CODE_INVALID_ARGUMENT);
                    engine.m_SrvNormalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
                }
            }
        }
        engine.m_NormalOption = AO_NORMAL_OPTION_NONE;
        engine.m_pSrvNormal = VK_NULL_HANDLE;
        snprintf(name, sizeof name, "%s AO_Resize back to depth only", size);
        vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_SUCCESS);

        /* (h) the whole pipeline: layers 1-2, blur, random taps, AO_ChangeLowResolution. */
        pillar_scene_tests(size, &engine, &scene);
        random_tap_tests(size, &engine, &scene, &targets);
        if (si == 0) {
            change_low_resolution_before_resize(&scene);
            layer_bad_inputs(size, &engine, &scene, &targets);
        }
        snprintf(name, sizeof name, "%s AO_Resize back to layer 0 alone, depth only", size);
        vku_expect_code(name, AO_Resize(&engine), AO_RETURN_CODE_SUCCESS);

    next_size:
        /* The library may still reference these images in recorded work: wait before freeing. */
        vkDeviceWaitIdle(g.device);
        targets_destroy(&targets);
        scene_free(&scene);
        free(full);
        free(other);
        free(host);
        full = other = NULL;
        host = NULL;
    }

    {
        AO_TIMINGS timings;
        memset(&timings, 0, sizeof timings);
        code = AO_GetTimings(&engine, &timings);
        if (code == AO_RETURN_CODE_UNSUPPORTED_DEVICE) {
            printf("# AO_GetTimings after a waited frame: skipped, the queue has no timestamps (UNSUPPORTED_DEVICE)\n");
        } else if (vku_expect_code("AO_GetTimings after a waited frame", code, AO_RETURN_CODE_SUCCESS)) {
            const AO_TIMINGS *t = &timings;
            double sum = (double)t->m_PreprocessMs + t->m_AoPassMs + t->m_UpsampleMs + t->m_BlurMs + t->m_CombineMs +
                         t->m_OutputPassMs;
            vku_report(t->m_PreprocessMs >= 0.0f && t->m_AoPassMs >= 0.0f && t->m_UpsampleMs >= 0.0f && t->m_BlurMs >= 0.0f &&
                       t->m_CombineMs >= 0.0f && t->m_OutputPassMs >= 0.0f && t->m_TotalMs >= t->m_AoPassMs &&
                       sum <= (double)t->m_TotalMs + 1e-3 + 1e-4 * (double)t->m_TotalMs,
                   "AO_GetTimings values are consistent (>= 0, the passes within the total)",
                   "pre %.4f ao %.4f upsample %.4f blur %.4f combine %.4f output %.4f, sum %.4f, total %.4f ms",
                   (double)t->m_PreprocessMs, (double)t->m_AoPassMs, (double)t->m_UpsampleMs, (double)t->m_BlurMs,
                   (double)t->m_CombineMs, (double)t->m_OutputPassMs, sum, (double)t->m_TotalMs);
        }
    }

    {
        AO_TIMINGS timings;
        char device_name[8];
        vku_expect_code("AO_GetTimings with timings NULL is INVALID_POINTER", AO_GetTimings(&engine, NULL), AO_RETURN_CODE_INVALID_POINTER);
        vku_expect_code("AO_GetTimings on a desc never initialised is NOT_INITIALIZED", AO_GetTimings(&bad, &timings),
                    AO_RETURN_CODE_NOT_INITIALIZED);
        vku_expect_code("AO_GetDeviceName with name NULL is INVALID_POINTER", AO_GetDeviceName(&engine, NULL, 8),
                    AO_RETURN_CODE_INVALID_POINTER);
        /* Filled first, so that a name the call did not write cannot pass. */
        memset(device_name, 0x7f, sizeof device_name);
        if (vku_expect_code("AO_GetDeviceName into 8 bytes", AO_GetDeviceName(&engine, device_name, sizeof device_name),
                            AO_RETURN_CODE_SUCCESS))
            vku_report(memchr(device_name, 0, sizeof device_name) != NULL &&
                           strncmp(device_name, g.properties.deviceName, sizeof device_name - 1) == 0,
                       "AO_GetDeviceName truncates and terminates", "not the device name's first 7 bytes and a NUL");
    }

    /* An engine context without a queue: the host-memory path has none to run on. */
    {
        AO_DESC noq;
        float one_depth[64];
        float one_ao[64];
        size_t k;
        for (k = 0; k < 64; k++) one_depth[k] = 0.5f;
        memset(&noq, 0, sizeof noq);
        AO_GetDefaultDesc(&noq);
        vku_desc_set_device(&noq, &g, "AO_HARNESS_VERBOSE");
        noq.m_pQueue = VK_NULL_HANDLE;
        noq.m_SrvSize.x = 8;
        noq.m_SrvSize.y = 8;
        if (vku_expect_code("engine AO_Initialize with m_pQueue NULL", AO_Initialize(&noq), AO_RETURN_CODE_SUCCESS)) {
            vku_expect_code("AO_RenderHostMemory with m_pQueue NULL is INVALID_POINTER",
                        AO_RenderHostMemory(&noq, one_depth, NULL, one_ao), AO_RETURN_CODE_INVALID_POINTER);
            vku_expect_code("AO_Release of the queue-less context", AO_Release(&noq), AO_RETURN_CODE_SUCCESS);
        }
    }

    /* Release: twice is harmless; the desc holds no context after. */
    vku_expect_code("engine AO_Release", AO_Release(&engine), AO_RETURN_CODE_SUCCESS);
    vku_report(engine.m_pOpaque == NULL && engine.m_pDevice == g.device, "engine AO_Release clears m_pOpaque and keeps the engine's handles",
           "m_pOpaque %p, m_pDevice %p", engine.m_pOpaque, (void *)engine.m_pDevice);
    vku_expect_code("engine AO_Release twice is SUCCESS", AO_Release(&engine), AO_RETURN_CODE_SUCCESS);
    vku_report(engine.m_pOpaque == NULL, "m_pOpaque is NULL after Release twice", "m_pOpaque %p", engine.m_pOpaque);
    engine.m_pDeviceContext = g.cmd;
    vku_expect_code("Render after Release is NOT_INITIALIZED", AO_Render(&engine), AO_RETURN_CODE_NOT_INITIALIZED);

    if (embedded_ok) {
        vku_expect_code("embedded AO_Release", AO_Release(&embedded), AO_RETURN_CODE_SUCCESS);
        vku_report(embedded.m_pOpaque == NULL && embedded.m_pDevice == VK_NULL_HANDLE && embedded.m_pInstance == VK_NULL_HANDLE &&
                   embedded.m_pQueue == VK_NULL_HANDLE,
               "embedded AO_Release clears the handles it wrote", "m_pOpaque %p, m_pDevice %p", embedded.m_pOpaque,
               (void *)embedded.m_pDevice);
        vku_expect_code("embedded AO_Release twice is SUCCESS", AO_Release(&embedded), AO_RETURN_CODE_SUCCESS);
    }
    if (vku_env_flag("AMD_AO_VALIDATION"))
        vku_report(AO_GetValidationMessageCount() == 0, "zero validation messages on the embedded device",
               "%u message(s) (printed above by the library)", AO_GetValidationMessageCount());

    /* The harness's own objects; the validation layer reports leaks of the library's objects
       on this device at vkDestroyDevice, so the final check comes after it. */
    vku_gpu_destroy(&g);
    vku_expect_no_validation_messages(&g, "zero validation messages");

    vku_summary();
    return vku_failed == 0 ? 0 : 1;
}
