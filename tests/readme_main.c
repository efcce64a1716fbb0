/*
 * The engine around the README's C integration (`make readme-run`, part of `make test`): the
 * Makefile cuts the README's C block out and links it with this file, ctest/vkutil.c and the
 * library. This side owns a Vulkan 1.3 device (validation layer on), a D32 depth image and an
 * R8G8B8A8 output image, a Vulkan-style projection (glm's perspectiveRH_ZO, y flipped), and
 * the two functions the example declares: each frame uploads a depth buffer rendered with that
 * matrix, and after the example's AO_Render copies the AO back and checks it against closed
 * forms. Frame 0 is a wall facing the camera (no occlusion: every texel 255); frames 1 and 2 a
 * concave vertical corner (occluded along its crease, open at the image's sides).
 */
#include "vkutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int run(VkInstance instance, VkPhysicalDevice gpu, VkDevice device, VkImage depth_image, VkImageView depth_view,
        VkImage ao_image, VkImageView ao_view, uint32_t w, uint32_t h, const float proj[16]);

enum { W = 96, H = 64, FRAMES = 3 };

static VkuGpu g;
static Image depth, ao;
static Buffer upload, readback;
static float proj[16];
static int frame;

static void fatal(const char *what, VkResult r)
{
    vku_fatal("readme", what, r);
}

/* glm::perspectiveRH_ZO(fov, aspect, near, far) with [1][1] negated, column-major. */
static void vulkan_projection(float fov, float aspect, float near, float far)
{
    float t = tanf(fov / 2.0f);
    memset(proj, 0, sizeof proj);
    proj[0] = 1.0f / (aspect * t);
    proj[5] = -1.0f / t;
    proj[10] = far / (near - far);
    proj[11] = -1.0f;
    proj[14] = -(far * near) / (far - near);
}

/* The depth this matrix writes at forward distance z (view z = -z): -P22 + P23 / z. */
static float depth_at(float z)
{
    return -proj[10] + proj[14] / z;
}

/* Frame `f`'s depth: a wall at 4 (f = 0) or a corner, 1/z affine in |ndc x| on each side
   (two planes), from 4 at the crease to 1.8 at the sides. */
static void fill_depth(float *d, int f)
{
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float ndc_x = ((float)x + 0.5f) * 2.0f / (float)W - 1.0f;
            float rz = f == 0 ? 0.25f : 0.25f + 0.3f * fabsf(ndc_x);
            d[y * W + x] = depth_at(1.0f / rz);
        }
}

VkCommandBuffer engine_begin_frame(void)
{
    VK_OK(vku_begin(g.cmd));
    fill_depth((float *)upload.mapped, frame);
    vku_image_barrier(g.cmd, depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_copy_to_image(g.cmd, upload.buffer, 0, depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, W, H);
    /* What a depth pass leaves: the image in DEPTH_STENCIL_ATTACHMENT_OPTIMAL after the
       late fragment tests, where the example's barrier picks it up. */
    vku_image_barrier(g.cmd, depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT);
    return g.cmd;
}

/* The AO's red channel at (x, y) of the last frame. */
static int texel(int x, int y)
{
    return ((const unsigned char *)readback.mapped)[(y * W + x) * 4];
}

int engine_end_frame(VkCommandBuffer cmd)
{
    /* The example leaves the AO in SHADER_READ_ONLY_OPTIMAL, its writes visible to all commands. */
    vku_image_barrier(cmd, ao.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    vku_copy_from_image(cmd, ao.image, VK_IMAGE_ASPECT_COLOR_BIT, W, H, readback.buffer);
    vku_host_read_barrier(cmd, readback.buffer);
    VK_OK(vku_submit_and_wait(g.device, g.queue, cmd, g.fence, VKU_FENCE_TIMEOUT_NS));
    char name[64];
    if (frame == 0) {
        int open = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                open += texel(x, y) == 255;
        snprintf(name, sizeof name, "frame %d: a wall facing the camera is unoccluded", frame);
        vku_report(open == W * H, name, "%d of %d texels are 255", open, W * H);
    } else {
        /* The crease (the middle two columns) against the sides (8 columns each side). */
        int crease = 255, side = 0;
        for (int y = 8; y < H - 8; ++y) {
            for (int x = W / 2 - 1; x <= W / 2; ++x)
                crease = texel(x, y) < crease ? texel(x, y) : crease;
            for (int x = 0; x < 8; ++x) {
                side = texel(x, y) > side ? texel(x, y) : side;
                side = texel(W - 1 - x, y) > side ? texel(W - 1 - x, y) : side;
            }
        }
        snprintf(name, sizeof name, "frame %d: a corner is occluded along its crease", frame);
        vku_report(crease <= 230 && side == 255, name, "darkest crease texel %d (want <= 230), brightest side %d (want 255)",
                   crease, side);
    }
    return ++frame < FRAMES;
}

int main(void)
{
    VkuOptions o = vku_options("readme");
    vku_gpu_create(&g, &o);
    vku_gpu_image(&g, &depth, VK_FORMAT_D32_SFLOAT, W, H,
                  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                  VK_IMAGE_ASPECT_DEPTH_BIT);
    vku_gpu_image(&g, &ao, VK_FORMAT_R8G8B8A8_UNORM, W, H,
                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_buffer(&g, &upload, (VkDeviceSize)W * H * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    vku_gpu_buffer(&g, &readback, (VkDeviceSize)W * H * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    vulkan_projection(1.0472f, (float)W / (float)H, 0.1f, 1000.0f);

    int rc = run(g.instance, g.physical, g.device, depth.image, depth.view, ao.image, ao.view, W, H, proj);
    vku_report(rc == 0, "the README's run() returns 0 (every call SUCCESS)", "run() returned %d", rc);
    vku_report(frame == FRAMES, "the README's loop ran every frame", "%d of %d frames", frame, FRAMES);

    vku_buffer_destroy(g.device, &readback);
    vku_buffer_destroy(g.device, &upload);
    vku_image_destroy(g.device, &ao);
    vku_image_destroy(g.device, &depth);
    vku_gpu_destroy(&g);
    vku_expect_no_validation_messages(&g, "no validation message");
    vku_summary();
    return vku_failed != 0;
}
