/*
 * A small Vulkan 1.3 engine loop that uses amd_ao the way a game engine does, as a test.
 *
 * The engine owns its instance (the Khronos validation layer with synchronization validation,
 * a messenger that counts every message), its device, and a frame loop with three frames in
 * flight (a command buffer, a fence and a composite descriptor set per frame; the engine waits
 * on a frame's fence only before reusing that frame's objects). Each frame it rasterises a
 * procedural scene (a floor, three boxes, a ramp) with dynamic rendering into a D32_SFLOAT
 * depth attachment, an RGBA8 albedo target and an RGBA16F view-space normal target, records
 * AO_Render into the same command buffer (R8_UNORM AO), and composites albedo * AO into a
 * colour image with a full-screen pass.
 *
 * Over 300 frames the camera moves every frame, the render size changes (the engine re-creates
 * its targets and calls AO_Resize), normals are toggled, the layer set-up cycles through one
 * layer, AMD's v1.0 and v2.0 (with AO_ChangeLowResolution, or AO_Resize when the size or the
 * normal option changes with it), and the context is released and re-created once. Every one
 * of those calls is made while earlier frames are still in flight: the library documents that
 * it waits for the device to be idle, which the test checks (every frame's fence has signalled
 * when the call returns) and which the validation layer checks (no object in use destroyed).
 *
 * Checks: every call's code; zero validation messages; on three frames (AMD v1.0 with normals,
 * v2.0 depth only, and the last frame, one layer with normals) the engine's AO read back
 * against AO_RenderHostMemory on the read-back depth (and normals), |delta| <= 1.5/255; on the
 * last frame closed forms from the read-back depth: sky pixels are exactly 255, open floor is
 * unoccluded (>= 254), floor pixels in the creases at the boxes are occluded (< 200), the
 * normal target holds the camera's view-space floor normal; the composite is albedo * AO. The
 * last frame's colour and AO are written as PNG files (this file's own stored-deflate encoder,
 * checked by decoding them again) into the program's folder (ctest/build/).
 *
 * Output: one line per check of the library (`ok   <name>` or `FAIL <name>: <detail>`), then one
 * closing line `N passed, N failed` that counts those; the exit status is non-zero on any
 * failure. The checks of the engine itself (the validation layer and its synchronization
 * validation are there, the PNG encoder, every read-back frame was compared, every retired
 * target destroyed) print `# setup ok: <name>` and are not counted; one that fails prints
 * `FAIL setup <name>: ...` and counts as a failure.
 *
 * Environment: AO_ENGINE_TIMEOUT (seconds before the watchdog ends the run; 0 = none; default
 * 120), AO_ENGINE_SHADERS (the folder of the .spv files; default: ../shaders next to the
 * program), AO_ENGINE_VERBOSE=1 (the library's verbose logging).
 */
#define _POSIX_C_SOURCE 200112L /* alarm, readlink, clock_gettime */

#include "AMD_AO.h"
#include "vkutil.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <vulkan/vulkan.h>

/* ---- Results ----------------------------------------------------------------------------- */

/* A Vulkan call of the engine itself failed: nothing after it can be trusted. */
#if defined(__GNUC__)
__attribute__((noreturn))
#endif
static void fatal(const char *what, VkResult r) { vku_fatal("engine", what, r); }


static void *xcalloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size);
    if (!p) fatal("calloc", VK_ERROR_OUT_OF_HOST_MEMORY);
    return p;
}


static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* ---- PNG: stored (uncompressed) deflate blocks, CRC-32, Adler-32 --------------------------- */

static uint32_t crc_table[256];

static void crc_init(void)
{
    uint32_t n, k;
    for (n = 0; n < 256; n++) {
        uint32_t c = n;
        for (k = 0; k < 8; k++) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc_table[n] = c;
    }
}

/* CRC-32 of PNG (ISO 3309), continued from `crc` (start with 0). */
static uint32_t crc32_update(uint32_t crc, const uint8_t *p, size_t n)
{
    uint32_t c = crc ^ 0xFFFFFFFFu;
    size_t i;
    for (i = 0; i < n; i++) c = crc_table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

static uint32_t adler32(const uint8_t *p, size_t n)
{
    uint32_t a = 1, b = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        a = (a + p[i]) % 65521u;
        b = (b + a) % 65521u;
    }
    return (b << 16) | a;
}

static void put_be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

static uint32_t get_be32(const uint8_t *p)
{
    return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | (uint32_t)p[3];
}

static int write_chunk(FILE *f, const char type[4], const uint8_t *data, uint32_t n)
{
    uint8_t head[8], tail[4];
    uint32_t crc;
    put_be32(head, n);
    memcpy(head + 4, type, 4);
    crc = crc32_update(0, head + 4, 4);
    crc = crc32_update(crc, data, n);
    put_be32(tail, crc);
    return fwrite(head, 1, 8, f) == 8 && (n == 0 || fwrite(data, 1, n, f) == n) && fwrite(tail, 1, 4, f) == 4;
}

/* An 8-bit PNG: `channels` 1 (grey) or 3 (RGB), rows top to bottom, no filter. */
static int png_write(const char *path, const uint8_t *pixels, uint32_t w, uint32_t h, uint32_t channels)
{
    static const uint8_t signature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    size_t row = (size_t)w * channels + 1, raw_n = row * h, blocks = (raw_n + 65534) / 65535, z_n, i, pos, y;
    uint8_t *raw, *z, ihdr[13];
    FILE *f;
    int ok;
    raw = xcalloc(raw_n, 1);
    for (y = 0; y < h; y++) memcpy(raw + y * row + 1, pixels + y * (row - 1), row - 1); /* filter byte 0 */
    z_n = 2 + blocks * 5 + raw_n + 4;
    z = xcalloc(z_n, 1);
    z[0] = 0x78; /* deflate, 32 KiB window */
    z[1] = 0x01; /* no dictionary, fastest; (0x78 * 256 + 0x01) % 31 == 0 */
    pos = 2;
    for (i = 0; i < blocks; i++) {
        size_t len = raw_n - i * 65535 < 65535 ? raw_n - i * 65535 : 65535;
        z[pos++] = i + 1 == blocks ? 1 : 0; /* BFINAL, BTYPE 00 (stored); the rest of the byte pads */
        z[pos++] = (uint8_t)(len & 0xFF);
        z[pos++] = (uint8_t)(len >> 8);
        z[pos++] = (uint8_t)(~len & 0xFF);
        z[pos++] = (uint8_t)((~len >> 8) & 0xFF);
        memcpy(z + pos, raw + i * 65535, len);
        pos += len;
    }
    put_be32(z + pos, adler32(raw, raw_n));
    put_be32(ihdr, w);
    put_be32(ihdr + 4, h);
    ihdr[8] = 8;                          /* bit depth */
    ihdr[9] = channels == 3 ? 2 : 0;      /* colour type: RGB or grey */
    ihdr[10] = ihdr[11] = ihdr[12] = 0;   /* deflate, adaptive filtering, no interlace */
    f = fopen(path, "wb");
    ok = f != NULL;
    if (ok) {
        ok = fwrite(signature, 1, 8, f) == 8 && write_chunk(f, "IHDR", ihdr, 13) &&
             write_chunk(f, "IDAT", z, (uint32_t)z_n) && write_chunk(f, "IEND", NULL, 0);
        ok = (fclose(f) == 0) && ok;
    }
    free(raw);
    free(z);
    return ok;
}

/*
 * Reads back a PNG this encoder wrote (one IDAT of stored blocks) and checks it holds
 * `pixels`: the signature, every chunk's CRC, the header, the block lengths and the Adler-32.
 * Returns NULL when it does, else what is wrong.
 */
static const char *png_verify(const char *path, const uint8_t *pixels, uint32_t w, uint32_t h, uint32_t channels)
{
    static const uint8_t signature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    const char *err = NULL;
    size_t n, pos = 8, row = (size_t)w * channels + 1, raw_n = row * h, got = 0;
    uint8_t *file, *raw = NULL;
    int seen_ihdr = 0, seen_iend = 0;
    long size;
    FILE *f = fopen(path, "rb");
    if (!f) return "cannot open the file";
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 8 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return "cannot size the file";
    }
    n = (size_t)size;
    file = xcalloc(n, 1);
    if (fread(file, 1, n, f) != n) err = "short read";
    fclose(f);
    if (!err && memcmp(file, signature, 8) != 0) err = "bad signature";
    raw = xcalloc(raw_n, 1);
    while (!err && !seen_iend) {
        uint32_t len;
        const uint8_t *type, *data;
        if (pos + 12 > n) {
            err = "truncated chunk";
            break;
        }
        len = get_be32(file + pos);
        if (pos + 12 + len > n) {
            err = "chunk past the end";
            break;
        }
        type = file + pos + 4;
        data = file + pos + 8;
        if (crc32_update(0, type, 4 + (size_t)len) != get_be32(data + len)) {
            err = "chunk CRC mismatch";
            break;
        }
        if (memcmp(type, "IHDR", 4) == 0) {
            if (len != 13 || get_be32(data) != w || get_be32(data + 4) != h || data[8] != 8 ||
                data[9] != (channels == 3 ? 2 : 0) || data[10] || data[11] || data[12])
                err = "unexpected IHDR";
            seen_ihdr = 1;
        } else if (memcmp(type, "IDAT", 4) == 0) {
            size_t zp = 2;
            int final = 0;
            if (!seen_ihdr) {
                err = "IDAT before IHDR";
                break;
            }
            if (len < 6 || data[0] != 0x78 || ((unsigned)data[0] * 256u + data[1]) % 31u != 0) {
                err = "bad zlib header";
                break;
            }
            while (!final) {
                size_t blen;
                if (zp + 5 > len) {
                    err = "truncated stored block";
                    break;
                }
                if ((data[zp] & 0x06) != 0) {
                    err = "not a stored block";
                    break;
                }
                final = data[zp] & 1;
                blen = (size_t)data[zp + 1] | ((size_t)data[zp + 2] << 8);
                if ((blen ^ ((size_t)data[zp + 3] | ((size_t)data[zp + 4] << 8))) != 0xFFFF) {
                    err = "LEN/NLEN mismatch";
                    break;
                }
                zp += 5;
                if (zp + blen > len || got + blen > raw_n) {
                    err = "block past the end";
                    break;
                }
                memcpy(raw + got, data + zp, blen);
                got += blen;
                zp += blen;
            }
            if (!err && (got != raw_n || zp + 4 != len)) err = "wrong amount of image data";
            if (!err && get_be32(data + zp) != adler32(raw, raw_n)) err = "Adler-32 mismatch";
        } else if (memcmp(type, "IEND", 4) == 0) {
            seen_iend = 1;
        }
        pos += 12 + len;
    }
    if (!err) {
        size_t y;
        for (y = 0; y < h && !err; y++)
            if (raw[y * row] != 0 || memcmp(raw + y * row + 1, pixels + y * (row - 1), row - 1) != 0)
                err = "decoded pixels differ";
    }
    free(file);
    free(raw);
    return err;
}

/* The encoder is the test's own: its check is set-up, not a check of the library. */
static void png_check(void)
{
    static const char digits[] = "123456789";
    static const char wiki[] = "Wikipedia";
    uint32_t c = crc32_update(0, (const uint8_t *)digits, 9), a = adler32((const uint8_t *)wiki, 9);
    uint32_t iend = crc32_update(0, (const uint8_t *)"IEND", 4);
    vku_setup_check(c == 0xCBF43926u && a == 0x11E60398u && iend == 0xAE426082u,
                    "PNG encoder: CRC-32 and Adler-32 give the published check values",
                    "crc32(\"123456789\") %08x (want cbf43926), adler32(\"Wikipedia\") %08x (want 11e60398), "
                    "crc32(\"IEND\") %08x",
                    (unsigned)c, (unsigned)a, (unsigned)iend);
}

/* ---- The engine's Vulkan objects ----------------------------------------------------------- */

static VkuGpu g;

static VkImageMemoryBarrier2 image_barrier(VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                                           VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access,
                                           VkPipelineStageFlags2 dst_stage, VkAccessFlags2 dst_access)
{
    VkImageMemoryBarrier2 b;
    memset(&b, 0, sizeof b);
    b.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2;
    b.srcStageMask = src_stage;
    b.srcAccessMask = src_access;
    b.dstStageMask = dst_stage;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange.aspectMask = aspect;
    b.subresourceRange.levelCount = 1;
    b.subresourceRange.layerCount = 1;
    return b;
}

static void barriers(VkCommandBuffer cmd, const VkImageMemoryBarrier2 *images, uint32_t n, const VkMemoryBarrier2 *memory)
{
    VkDependencyInfo dep;
    memset(&dep, 0, sizeof dep);
    dep.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO;
    dep.imageMemoryBarrierCount = n;
    dep.pImageMemoryBarriers = images;
    dep.memoryBarrierCount = memory ? 1 : 0;
    dep.pMemoryBarriers = memory;
    vkCmdPipelineBarrier2(cmd, &dep);
}

/* ---- Shaders and pipelines ----------------------------------------------------------------- */

static char g_exe_dir[2048];
static char g_shader_dir[2100];

/* The program's folder (ctest/build/: the PNG files go there) and the .spv folder:
   AO_ENGINE_SHADERS, else ../shaders next to the program. */
static void find_dirs(void)
{
    const char *env = getenv("AO_ENGINE_SHADERS");
    ssize_t n;
    char *slash;
    n = readlink("/proc/self/exe", g_exe_dir, sizeof g_exe_dir - 1);
    if (n <= 0) fatal("readlink(/proc/self/exe)", VK_ERROR_INITIALIZATION_FAILED);
    g_exe_dir[n] = '\0';
    slash = strrchr(g_exe_dir, '/');
    if (slash) *slash = '\0';
    if (env && *env)
        snprintf(g_shader_dir, sizeof g_shader_dir, "%.2000s", env);
    else
        snprintf(g_shader_dir, sizeof g_shader_dir, "%s/../shaders", g_exe_dir);
}

static VkShaderModule load_shader(const char *file)
{
    char path[4200];
    FILE *f;
    long size;
    uint32_t *code;
    VkShaderModuleCreateInfo info;
    VkShaderModule module;
    snprintf(path, sizeof path, "%s/%s", g_shader_dir, file);
    f = fopen(path, "rb");
    if (!f) {
        printf("FAIL engine setup: cannot open %s\n", path);
        vku_failed++;
        vku_summary();
        exit(1);
    }
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) <= 0 || size % 4 != 0 || fseek(f, 0, SEEK_SET) != 0)
        fatal("reading a .spv (size)", VK_ERROR_INITIALIZATION_FAILED);
    code = xcalloc((size_t)size / 4, 4);
    if (fread(code, 1, (size_t)size, f) != (size_t)size) fatal("reading a .spv", VK_ERROR_INITIALIZATION_FAILED);
    fclose(f);
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    info.codeSize = (size_t)size;
    info.pCode = code;
    VK_OK(vkCreateShaderModule(g.device, &info, NULL, &module));
    free(code);
    return module;
}

#define ALBEDO_FORMAT VK_FORMAT_R8G8B8A8_UNORM
#define NORMAL_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT
#define DEPTH_FORMAT VK_FORMAT_D32_SFLOAT
#define AO_FORMAT VK_FORMAT_R8_UNORM
#define COLOUR_FORMAT VK_FORMAT_R8G8B8A8_UNORM

typedef struct {
    float position[3];
    float normal[3];
    float albedo[3];
} Vertex;

typedef struct {
    float clip_from_world[16]; /* column-major, as GLSL reads a mat4 */
    float view_from_world[16];
} CameraPush;

typedef struct {
    VkPipelineLayout scene_layout;
    VkPipeline scene;
    VkDescriptorSetLayout composite_set_layout;
    VkPipelineLayout composite_layout;
    VkPipeline composite;
    VkSampler sampler;
    VkDescriptorPool pool;
} Pipelines;

static Pipelines p;

static VkPipeline graphics_pipeline(VkShaderModule vert, VkShaderModule frag, VkPipelineLayout layout, int scene)
{
    static const VkFormat scene_formats[2] = {ALBEDO_FORMAT, NORMAL_FORMAT};
    static const VkFormat composite_formats[1] = {COLOUR_FORMAT};
    static const VkDynamicState dynamic[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineShaderStageCreateInfo stages[2];
    VkVertexInputBindingDescription binding;
    VkVertexInputAttributeDescription attributes[3];
    VkPipelineVertexInputStateCreateInfo vertex_input;
    VkPipelineInputAssemblyStateCreateInfo assembly;
    VkPipelineViewportStateCreateInfo viewport;
    VkPipelineRasterizationStateCreateInfo raster;
    VkPipelineMultisampleStateCreateInfo multisample;
    VkPipelineDepthStencilStateCreateInfo depth;
    VkPipelineColorBlendAttachmentState blend[2];
    VkPipelineColorBlendStateCreateInfo blend_state;
    VkPipelineDynamicStateCreateInfo dynamic_state;
    VkPipelineRenderingCreateInfo rendering;
    VkGraphicsPipelineCreateInfo info;
    VkPipeline pipeline;
    uint32_t i;

    memset(stages, 0, sizeof stages);
    for (i = 0; i < 2; i++) {
        stages[i].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
        stages[i].stage = i == 0 ? VK_SHADER_STAGE_VERTEX_BIT : VK_SHADER_STAGE_FRAGMENT_BIT;
        stages[i].module = i == 0 ? vert : frag;
        stages[i].pName = "main";
    }
    memset(&binding, 0, sizeof binding);
    binding.stride = sizeof(Vertex);
    binding.inputRate = VK_VERTEX_INPUT_RATE_VERTEX;
    memset(attributes, 0, sizeof attributes);
    for (i = 0; i < 3; i++) {
        attributes[i].location = i;
        attributes[i].format = VK_FORMAT_R32G32B32_SFLOAT;
        attributes[i].offset = (uint32_t)(i * 3 * sizeof(float));
    }
    memset(&vertex_input, 0, sizeof vertex_input);
    vertex_input.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO;
    if (scene) {
        vertex_input.vertexBindingDescriptionCount = 1;
        vertex_input.pVertexBindingDescriptions = &binding;
        vertex_input.vertexAttributeDescriptionCount = 3;
        vertex_input.pVertexAttributeDescriptions = attributes;
    }
    memset(&assembly, 0, sizeof assembly);
    assembly.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO;
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    memset(&viewport, 0, sizeof viewport);
    viewport.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO;
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    memset(&raster, 0, sizeof raster);
    raster.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO;
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE; /* closed boxes: the depth test hides back faces */
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    memset(&multisample, 0, sizeof multisample);
    multisample.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO;
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    memset(&depth, 0, sizeof depth);
    depth.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO;
    depth.depthTestEnable = scene ? VK_TRUE : VK_FALSE;
    depth.depthWriteEnable = scene ? VK_TRUE : VK_FALSE;
    depth.depthCompareOp = VK_COMPARE_OP_LESS;
    memset(blend, 0, sizeof blend);
    for (i = 0; i < 2; i++)
        blend[i].colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                                  VK_COLOR_COMPONENT_A_BIT;
    memset(&blend_state, 0, sizeof blend_state);
    blend_state.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO;
    blend_state.attachmentCount = scene ? 2 : 1;
    blend_state.pAttachments = blend;
    memset(&dynamic_state, 0, sizeof dynamic_state);
    dynamic_state.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO;
    dynamic_state.dynamicStateCount = 2;
    dynamic_state.pDynamicStates = dynamic;
    memset(&rendering, 0, sizeof rendering);
    rendering.sType = VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO;
    rendering.colorAttachmentCount = scene ? 2 : 1;
    rendering.pColorAttachmentFormats = scene ? scene_formats : composite_formats;
    rendering.depthAttachmentFormat = scene ? DEPTH_FORMAT : VK_FORMAT_UNDEFINED;

    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO;
    info.pNext = &rendering;
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vertex_input;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blend_state;
    info.pDynamicState = &dynamic_state;
    info.layout = layout;
    VK_OK(vkCreateGraphicsPipelines(g.device, VK_NULL_HANDLE, 1, &info, NULL, &pipeline));
    return pipeline;
}

#define FRAMES_IN_FLIGHT 3

static void pipelines_create(void)
{
    VkShaderModule scene_vert = load_shader("scene_vert.spv"), scene_frag = load_shader("scene_frag.spv");
    VkShaderModule comp_vert = load_shader("composite_vert.spv"), comp_frag = load_shader("composite_frag.spv");
    VkPushConstantRange push;
    VkPipelineLayoutCreateInfo layout;
    VkDescriptorSetLayoutBinding bindings[2];
    VkDescriptorSetLayoutCreateInfo set_layout;
    VkSamplerCreateInfo sampler;
    VkDescriptorPoolSize pool_size;
    VkDescriptorPoolCreateInfo pool;
    uint32_t i;

    memset(&push, 0, sizeof push);
    push.stageFlags = VK_SHADER_STAGE_VERTEX_BIT;
    push.size = sizeof(CameraPush);
    memset(&layout, 0, sizeof layout);
    layout.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    layout.pushConstantRangeCount = 1;
    layout.pPushConstantRanges = &push;
    VK_OK(vkCreatePipelineLayout(g.device, &layout, NULL, &p.scene_layout));

    memset(&sampler, 0, sizeof sampler);
    sampler.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO;
    sampler.magFilter = VK_FILTER_NEAREST;
    sampler.minFilter = VK_FILTER_NEAREST;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    VK_OK(vkCreateSampler(g.device, &sampler, NULL, &p.sampler));

    memset(bindings, 0, sizeof bindings);
    for (i = 0; i < 2; i++) {
        bindings[i].binding = i;
        bindings[i].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        bindings[i].descriptorCount = 1;
        bindings[i].stageFlags = VK_SHADER_STAGE_FRAGMENT_BIT;
        bindings[i].pImmutableSamplers = &p.sampler;
    }
    memset(&set_layout, 0, sizeof set_layout);
    set_layout.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    set_layout.bindingCount = 2;
    set_layout.pBindings = bindings;
    VK_OK(vkCreateDescriptorSetLayout(g.device, &set_layout, NULL, &p.composite_set_layout));
    memset(&layout, 0, sizeof layout);
    layout.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    layout.setLayoutCount = 1;
    layout.pSetLayouts = &p.composite_set_layout;
    VK_OK(vkCreatePipelineLayout(g.device, &layout, NULL, &p.composite_layout));

    memset(&pool_size, 0, sizeof pool_size);
    pool_size.type = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    pool_size.descriptorCount = 2 * FRAMES_IN_FLIGHT;
    memset(&pool, 0, sizeof pool);
    pool.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    pool.maxSets = FRAMES_IN_FLIGHT;
    pool.poolSizeCount = 1;
    pool.pPoolSizes = &pool_size;
    VK_OK(vkCreateDescriptorPool(g.device, &pool, NULL, &p.pool));

    p.scene = graphics_pipeline(scene_vert, scene_frag, p.scene_layout, 1);
    p.composite = graphics_pipeline(comp_vert, comp_frag, p.composite_layout, 0);
    vkDestroyShaderModule(g.device, scene_vert, NULL);
    vkDestroyShaderModule(g.device, scene_frag, NULL);
    vkDestroyShaderModule(g.device, comp_vert, NULL);
    vkDestroyShaderModule(g.device, comp_frag, NULL);
}

static void pipelines_destroy(void)
{
    vkDestroyPipeline(g.device, p.scene, NULL);
    vkDestroyPipeline(g.device, p.composite, NULL);
    vkDestroyPipelineLayout(g.device, p.scene_layout, NULL);
    vkDestroyPipelineLayout(g.device, p.composite_layout, NULL);
    vkDestroyDescriptorPool(g.device, p.pool, NULL);
    vkDestroyDescriptorSetLayout(g.device, p.composite_set_layout, NULL);
    vkDestroySampler(g.device, p.sampler, NULL);
}

/* ---- The scene: a floor, three boxes and a ramp, built on the CPU ------------------------- */

#define PI_F 3.14159265358979323846f
#define FOV_Y (PI_F / 4.0f)
#define NEAR_PLANE 0.1f
#define FAR_PLANE 100.0f
#define FLOOR_HALF 12.0f

typedef struct {
    float lo[3], hi[3];
    float albedo[3];
} Box;

/* World space: x right, y up, z forward (the view space's handedness). Boxes stand on y = 0. */
static const Box BOXES[3] = {
    {{-2.0f, 0.0f, 0.5f}, {-0.8f, 1.0f, 1.7f}, {0.85f, 0.35f, 0.30f}},
    {{0.6f, 0.0f, -0.2f}, {1.4f, 1.6f, 0.6f}, {0.35f, 0.80f, 0.40f}},
    {{-0.5f, 0.0f, 2.4f}, {1.5f, 0.6f, 3.2f}, {0.35f, 0.45f, 0.90f}},
};
/* The ramp: footprint x [2, 3], z [1, 3], rising from y = 0 at z = 1 to RAMP_TOP at z = 3. */
static const float RAMP_LO[2] = {2.0f, 1.0f}, RAMP_HI[2] = {3.0f, 3.0f};
#define RAMP_TOP 0.8f
static const float FLOOR_ALBEDO[3] = {0.80f, 0.78f, 0.72f};
static const float RAMP_ALBEDO[3] = {0.90f, 0.80f, 0.30f};

typedef struct {
    Vertex *v;
    uint32_t n, cap;
} Mesh;

static void push_vertex(Mesh *m, const float pos[3], const float normal[3], const float albedo[3])
{
    if (m->n == m->cap) fatal("mesh capacity", VK_ERROR_OUT_OF_HOST_MEMORY);
    memcpy(m->v[m->n].position, pos, sizeof m->v[m->n].position);
    memcpy(m->v[m->n].normal, normal, sizeof m->v[m->n].normal);
    memcpy(m->v[m->n].albedo, albedo, sizeof m->v[m->n].albedo);
    m->n++;
}

/* Two triangles a b c, a c d of a planar quad with one normal. */
static void push_quad(Mesh *m, const float a[3], const float b[3], const float c[3], const float d[3], const float n[3],
                      const float albedo[3])
{
    push_vertex(m, a, n, albedo);
    push_vertex(m, b, n, albedo);
    push_vertex(m, c, n, albedo);
    push_vertex(m, a, n, albedo);
    push_vertex(m, c, n, albedo);
    push_vertex(m, d, n, albedo);
}

static void build_mesh(Mesh *m)
{
    uint32_t i;
    m->cap = 6 + 3 * 30 + 6 * 3 + 2 * 3;
    m->v = xcalloc(m->cap, sizeof *m->v);
    m->n = 0;
    {
        const float h = FLOOR_HALF, up[3] = {0.0f, 1.0f, 0.0f};
        const float a[3] = {-h, 0.0f, -h}, b[3] = {h, 0.0f, -h}, c[3] = {h, 0.0f, h}, d[3] = {-h, 0.0f, h};
        push_quad(m, a, b, c, d, up, FLOOR_ALBEDO);
    }
    for (i = 0; i < 3; i++) {
        const float *lo = BOXES[i].lo, *hi = BOXES[i].hi, *al = BOXES[i].albedo;
        /* Corners: bit 0 x, bit 1 y, bit 2 z. */
        float c[8][3];
        int k;
        static const int faces[5][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
        static const float normals[5][3] = {{-1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
        for (k = 0; k < 8; k++) {
            c[k][0] = (k & 1) ? hi[0] : lo[0];
            c[k][1] = (k & 2) ? hi[1] : lo[1];
            c[k][2] = (k & 4) ? hi[2] : lo[2];
        }
        for (k = 0; k < 5; k++) /* no bottom face: it lies on the floor */
            push_quad(m, c[faces[k][0]], c[faces[k][1]], c[faces[k][2]], c[faces[k][3]], normals[k], al);
    }
    {
        const float x0 = RAMP_LO[0], x1 = RAMP_HI[0], z0 = RAMP_LO[1], z1 = RAMP_HI[1], t = RAMP_TOP;
        const float len = sqrtf((z1 - z0) * (z1 - z0) + t * t);
        const float slope_n[3] = {0.0f, (z1 - z0) / len, -t / len}, back_n[3] = {0.0f, 0.0f, 1.0f};
        const float left_n[3] = {-1.0f, 0.0f, 0.0f}, right_n[3] = {1.0f, 0.0f, 0.0f};
        const float a[3] = {x0, 0.0f, z0}, b[3] = {x1, 0.0f, z0}, c[3] = {x1, t, z1}, d[3] = {x0, t, z1};
        const float e[3] = {x1, 0.0f, z1}, f[3] = {x0, 0.0f, z1};
        push_quad(m, a, d, c, b, slope_n, RAMP_ALBEDO);
        push_quad(m, f, e, c, d, back_n, RAMP_ALBEDO);
        push_vertex(m, a, left_n, RAMP_ALBEDO);
        push_vertex(m, f, left_n, RAMP_ALBEDO);
        push_vertex(m, d, left_n, RAMP_ALBEDO);
        push_vertex(m, b, right_n, RAMP_ALBEDO);
        push_vertex(m, c, right_n, RAMP_ALBEDO);
        push_vertex(m, e, right_n, RAMP_ALBEDO);
    }
}

/* ---- The camera ---------------------------------------------------------------------------- */

typedef struct {
    double eye[3];
    double right[3], up[3], forward[3]; /* the view basis in world space */
    double tan_h, tan_v;                /* half-FOV tangents */
    double aspect;
} Camera;

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
}

/* The camera orbits the boxes, above them and looking down, a little further each frame. */
static Camera camera_at(unsigned frame, uint32_t w, uint32_t h)
{
    static const double target[3] = {0.0, 0.4, 1.3};
    Camera c;
    double a = -0.7 + 0.004 * frame, radius = 6.0 + 0.5 * sin(0.05 * frame), height = 3.2 + 0.2 * cos(0.03 * frame);
    c.eye[0] = target[0] + radius * sin(a);
    c.eye[1] = height;
    c.eye[2] = target[2] - radius * cos(a);
    c.forward[0] = target[0] - c.eye[0];
    c.forward[1] = target[1] - c.eye[1];
    c.forward[2] = target[2] - c.eye[2];
    normalize3(c.forward);
    /* right = world up x forward, up = forward x right (x right, y up, z forward). */
    c.right[0] = c.forward[2];
    c.right[1] = 0.0;
    c.right[2] = -c.forward[0];
    normalize3(c.right);
    c.up[0] = c.forward[1] * c.right[2] - c.forward[2] * c.right[1];
    c.up[1] = c.forward[2] * c.right[0] - c.forward[0] * c.right[2];
    c.up[2] = c.forward[0] * c.right[1] - c.forward[1] * c.right[0];
    c.aspect = (double)w / (double)h;
    c.tan_v = tan((double)FOV_Y * 0.5);
    /* The projection the library reconstructs with AO_FOV_MODE_EXACT: aspect * tan(fov / 2). */
    c.tan_h = c.aspect * c.tan_v;
    return c;
}

/*
 * View: v = (right, up, forward) . (p - eye). Clip, for Vulkan's y-down NDC and standard [0,1]
 * depth (1 = far), as the library assumes: x = v.x / tan_h, y = -v.y / tan_v, z = Q (v.z - n),
 * w = v.z, so that depth = Q (1 - n / z) with Q = f / (f - n).
 */
static CameraPush camera_push(const Camera *c)
{
    CameraPush out;
    const double q = (double)FAR_PLANE / ((double)FAR_PLANE - (double)NEAR_PLANE);
    double view[4][4], clip[4][4];
    int r, k;
    for (k = 0; k < 3; k++) {
        view[0][k] = c->right[k];
        view[1][k] = c->up[k];
        view[2][k] = c->forward[k];
        view[3][k] = 0.0;
    }
    for (r = 0; r < 3; r++) {
        const double *row = r == 0 ? c->right : r == 1 ? c->up : c->forward;
        view[r][3] = -(row[0] * c->eye[0] + row[1] * c->eye[1] + row[2] * c->eye[2]);
    }
    view[3][3] = 1.0;
    for (k = 0; k < 4; k++) {
        clip[0][k] = view[0][k] / c->tan_h;
        clip[1][k] = -view[1][k] / c->tan_v;
        clip[2][k] = q * view[2][k] - (k == 3 ? q * (double)NEAR_PLANE : 0.0);
        clip[3][k] = view[2][k];
    }
    for (r = 0; r < 4; r++)
        for (k = 0; k < 4; k++) {
            out.clip_from_world[k * 4 + r] = (float)clip[r][k];
            out.view_from_world[k * 4 + r] = (float)view[r][k];
        }
    return out;
}

/* ---- Per-size targets, retired ones, frames ------------------------------------------------ */

typedef struct {
    uint32_t w, h;
    Image depth;  /* D32_SFLOAT: DEPTH_STENCIL_ATTACHMENT | SAMPLED (the library) | TRANSFER_SRC */
    Image albedo; /* RGBA8 */
    Image normal; /* RGBA16F view-space normals, n * 0.5 + 0.5 */
    Image ao;     /* R8_UNORM, the library's output */
    Image colour; /* RGBA8 composite */
} Targets;

static void targets_create(Targets *t, uint32_t w, uint32_t h)
{
    const VkImageUsageFlags attach_sampled = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    memset(t, 0, sizeof *t);
    t->w = w;
    t->h = h;
    vku_gpu_image(&g, &t->depth, DEPTH_FORMAT, w, h,
                  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                  VK_IMAGE_ASPECT_DEPTH_BIT);
    vku_gpu_image(&g, &t->albedo, ALBEDO_FORMAT, w, h, attach_sampled, VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_image(&g, &t->normal, NORMAL_FORMAT, w, h, attach_sampled | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_image(&g, &t->ao, AO_FORMAT, w, h, attach_sampled | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    vku_gpu_image(&g, &t->colour, COLOUR_FORMAT, w, h, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                  VK_IMAGE_ASPECT_COLOR_BIT);
}

static void targets_destroy(Targets *t)
{
    vku_image_destroy(g.device, &t->depth);
    vku_image_destroy(g.device, &t->albedo);
    vku_image_destroy(g.device, &t->normal);
    vku_image_destroy(g.device, &t->ao);
    vku_image_destroy(g.device, &t->colour);
}

/* What the test reads back from a frame, processed when the frame's fence has signalled. */
typedef struct {
    int active;
    unsigned frame;
    uint32_t w, h;
    int normals, layers;
    Camera camera;
    Buffer depth, normal, ao, colour;
} Readback;

typedef struct {
    VkCommandBuffer cmd;
    VkFence fence;
    VkDescriptorSet set;
    int busy;        /* submitted, fence not yet seen signalled */
    unsigned serial; /* the frame number of the last submission */
    Readback readback;
} Frame;

static Frame frames[FRAMES_IN_FLIGHT];

/* Targets replaced by a resize, destroyed once no frame that used them can still run. */
#define GRAVEYARD 4
typedef struct {
    int used;
    unsigned retired_at; /* the first frame that no longer uses them */
    Targets t;
} Retired;

static Retired graveyard[GRAVEYARD];
static unsigned g_retired_destroyed;

/* Polls the fences of submitted frames (never waits). */
static void poll_frames(void)
{
    unsigned i;
    for (i = 0; i < FRAMES_IN_FLIGHT; i++) {
        VkResult r;
        if (!frames[i].busy) continue;
        r = vkGetFenceStatus(g.device, frames[i].fence);
        if (r == VK_SUCCESS)
            frames[i].busy = 0;
        else if (r != VK_NOT_READY)
            fatal("vkGetFenceStatus", r);
    }
}

static unsigned frames_pending(void)
{
    unsigned i, n = 0;
    poll_frames();
    for (i = 0; i < FRAMES_IN_FLIGHT; i++) n += (unsigned)frames[i].busy;
    return n;
}

static void flush_graveyard(void)
{
    unsigned i, k;
    poll_frames();
    for (i = 0; i < GRAVEYARD; i++) {
        int safe = graveyard[i].used;
        for (k = 0; k < FRAMES_IN_FLIGHT && safe; k++)
            if (frames[k].busy && frames[k].serial < graveyard[i].retired_at) safe = 0;
        if (safe) {
            targets_destroy(&graveyard[i].t);
            graveyard[i].used = 0;
            g_retired_destroyed++;
        }
    }
}

static void retire(const Targets *t, unsigned frame)
{
    unsigned i;
    for (i = 0; i < GRAVEYARD; i++)
        if (!graveyard[i].used) {
            graveyard[i].used = 1;
            graveyard[i].retired_at = frame;
            graveyard[i].t = *t;
            return;
        }
    fatal("graveyard full", VK_ERROR_OUT_OF_HOST_MEMORY);
}

/* ---- The schedule -------------------------------------------------------------------------- */

#define FRAME_COUNT 300u
#define RELEASE_FRAME 130u
/* Frames read back and compared with the host path: AMD v1.0 (bilateral upsample) with
   normals, v2.0 depth only, and the last frame (one layer with normals). Nothing changes in
   the three frames after them, so the desc still describes them when their fence is seen. */
static const unsigned CHECK_FRAMES[3] = {135u, 265u, FRAME_COUNT - 1u};

enum { LAYERS_SINGLE = 0, LAYERS_V1 = 1, LAYERS_V2 = 2 };
static const char *const LAYER_NAMES[3] = {"one layer", "AMD v1.0 {1, 0.25, 0.12}", "AMD v2.0 {full, 8x8}"};

typedef struct {
    uint32_t w, h;
    int normals;
    int layers;
    int bilateral; /* v1.0's upsample */
} Config;

static Config config_at(unsigned f)
{
    static const uint32_t SIZES[6][2] = {{256, 192}, {320, 180}, {200, 150}, {256, 192}, {320, 180}, {256, 192}};
    Config c;
    c.w = SIZES[f / 50][0];
    c.h = SIZES[f / 50][1];
    c.normals = (int)((f / 25) % 2);
    c.layers = (int)((f / 20 + 1) % 3);
    c.bilateral = c.layers == LAYERS_V1 && (f / 60) % 2 == 0;
    return c;
}

static int config_equal(const Config *a, const Config *b)
{
    return a->w == b->w && a->h == b->h && a->normals == b->normals && a->layers == b->layers &&
           a->bilateral == b->bilateral;
}

/* The layer fields of `c` (the rest of the desc is the caller's). */
static void desc_set_layers(AO_DESC *d, const Config *c)
{
    static const float default_scale[AO_LAYER_COUNT] = {1.0f, 0.5f, 0.25f};
    static const float v1_scale[AO_LAYER_COUNT] = {1.0f, 0.25f, 0.12f};
    int i;
    for (i = 0; i < AO_LAYER_COUNT; i++) {
        d->m_LayerProcess[i] = i == 0 ? AO_LAYER_PROCESS_DEINTERLEAVE_NONE : AO_LAYER_PROCESS_NONE;
        d->m_MultiResLayerScale[i] = default_scale[i];
        d->m_BilateralBlurRadius[i] = AO_BILATERAL_BLUR_RADIUS_NONE;
        d->m_TapType[i] = AO_TAP_TYPE_FIXED;
        d->m_SampleCount[i] = AO_SAMPLE_COUNT_LOW;
    }
    if (c->layers == LAYERS_V1)
        for (i = 0; i < AO_LAYER_COUNT; i++) {
            d->m_LayerProcess[i] = AO_LAYER_PROCESS_DEINTERLEAVE_NONE;
            d->m_MultiResLayerScale[i] = v1_scale[i];
        }
    if (c->layers == LAYERS_V2) {
        d->m_LayerProcess[1] = AO_LAYER_PROCESS_DEINTERLEAVE_8;
        d->m_MultiResLayerScale[1] = 1.0f;
        d->m_BilateralBlurRadius[1] = AO_BILATERAL_BLUR_RADIUS_4; /* a blur on layer 1 alone */
    }
    d->m_UpsampleMode = c->bilateral ? AO_UPSAMPLE_MODE_BILATERAL : AO_UPSAMPLE_MODE_POINT;
}

/* One of the calls the library documents as waiting for the device to be idle. */
typedef struct {
    const char *name;
    unsigned calls, failed, with_pending, pending_total, not_idle_after;
    double seconds;
} WaitStats;

static WaitStats st_resize = {"AO_Resize", 0, 0, 0, 0, 0, 0.0};
static WaitStats st_change = {"AO_ChangeLowResolution", 0, 0, 0, 0, 0, 0.0};
static WaitStats st_release = {"AO_Release", 0, 0, 0, 0, 0, 0.0};

/*
 * Counts the frames still in flight, makes the call, and counts again: the library documents
 * a vkDeviceWaitIdle before it destroys anything, so no frame may be left running.
 */
static AO_RETURN_CODE waited_call(WaitStats *s, AO_RETURN_CODE (*call)(AO_DESC *), AO_DESC *d, unsigned frame)
{
    unsigned before = frames_pending(), after;
    double t0 = now_s();
    AO_RETURN_CODE code = call(d);
    s->seconds += now_s() - t0;
    after = frames_pending();
    s->calls++;
    s->with_pending += before > 0;
    s->pending_total += before;
    if (after) s->not_idle_after++;
    if (code != AO_RETURN_CODE_SUCCESS) {
        char name[160];
        s->failed++;
        snprintf(name, sizeof name, "%s at frame %u", s->name, frame);
        vku_expect_code(name, code, AO_RETURN_CODE_SUCCESS);
    }
    return code;
}

static AO_RETURN_CODE call_resize(AO_DESC *d) { return AO_Resize(d); }
static AO_RETURN_CODE call_change(AO_DESC *d) { return AO_ChangeLowResolution(d); }
static AO_RETURN_CODE call_release(AO_DESC *d) { return AO_Release(d); }

static void report_wait_stats(const WaitStats *s)
{
    char name[200];
    snprintf(name, sizeof name, "%s: %u calls with frames in flight, all SUCCESS", s->name, s->calls);
    vku_report(s->calls > 0 && s->failed == 0, name, "%u of %u failed", s->failed, s->calls);
    snprintf(name, sizeof name, "%s waits for the device: every frame's fence has signalled when it returns", s->name);
    vku_report(s->not_idle_after == 0, name, "%u of %u calls returned with frames still running", s->not_idle_after, s->calls);
    printf("# %s: %u calls, %u made with frames still running (%u frames in all), %.3f s inside the calls\n", s->name,
           s->calls, s->with_pending, s->pending_total, s->seconds);
}

/* ---- Recording one frame ------------------------------------------------------------------- */

static void rendering_begin(VkCommandBuffer cmd, const VkRenderingAttachmentInfo *colours, uint32_t n,
                            const VkRenderingAttachmentInfo *depth, uint32_t w, uint32_t h)
{
    VkRenderingInfo info;
    VkViewport viewport;
    VkRect2D scissor;
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_RENDERING_INFO;
    info.renderArea.extent.width = w;
    info.renderArea.extent.height = h;
    info.layerCount = 1;
    info.colorAttachmentCount = n;
    info.pColorAttachments = colours;
    info.pDepthAttachment = depth;
    vkCmdBeginRendering(cmd, &info);
    memset(&viewport, 0, sizeof viewport);
    viewport.width = (float)w;
    viewport.height = (float)h;
    viewport.maxDepth = 1.0f;
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    memset(&scissor, 0, sizeof scissor);
    scissor.extent.width = w;
    scissor.extent.height = h;
    vkCmdSetScissor(cmd, 0, 1, &scissor);
}

static VkRenderingAttachmentInfo attachment(VkImageView view, VkImageLayout layout, float r, float gr, float b, float a)
{
    VkRenderingAttachmentInfo info;
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO;
    info.imageView = view;
    info.imageLayout = layout;
    info.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    info.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    info.clearValue.color.float32[0] = r;
    info.clearValue.color.float32[1] = gr;
    info.clearValue.color.float32[2] = b;
    info.clearValue.color.float32[3] = a;
    return info;
}

/* Previous frames' last accesses to the reused targets: the library's compute and fragment
   reads (depth, normals), the composite's fragment reads (albedo), copies of a read-back frame. */
#define PREV_READS \
    (VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COPY_BIT)
#define DEPTH_TESTS (VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT)
#define DEPTH_RW (VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT)
#define COLOUR_OUT VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT
#define COLOUR_W VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT
#define AO_READERS (VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT)
#define DEPTH_READ_LAYOUT VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL

static AO_RETURN_CODE record_frame(Frame *fr, const Targets *t, const Mesh *mesh, const Buffer *vertices, const Camera *cam,
                                   AO_DESC *desc, int readback)
{
    const VkImageAspectFlags colour = VK_IMAGE_ASPECT_COLOR_BIT, depth = VK_IMAGE_ASPECT_DEPTH_BIT;
    VkCommandBuffer cmd = fr->cmd;
    VkCommandBufferBeginInfo begin;
    VkImageMemoryBarrier2 b[4];
    VkRenderingAttachmentInfo colours[2], depth_attachment;
    VkDeviceSize offset = 0;
    CameraPush push = camera_push(cam);
    AO_RETURN_CODE code;

    /* The composite's set: this frame's previous use of it has finished (its fence). */
    {
        VkDescriptorImageInfo images[2];
        VkWriteDescriptorSet write;
        memset(images, 0, sizeof images);
        images[0].imageView = t->albedo.view;
        images[0].imageLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        images[1].imageView = t->ao.view;
        images[1].imageLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        memset(&write, 0, sizeof write);
        write.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        write.dstSet = fr->set;
        write.descriptorCount = 2;
        write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        write.pImageInfo = images;
        vkUpdateDescriptorSets(g.device, 1, &write, 0, NULL);
    }

    VK_OK(vkResetCommandBuffer(cmd, 0));
    memset(&begin, 0, sizeof begin);
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_OK(vkBeginCommandBuffer(cmd, &begin));

    /* Scene pass: every target is rewritten, so the earlier contents are discarded (UNDEFINED)
       once the previous frames' reads of them are done. */
    b[0] = image_barrier(t->depth.image, depth, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
                         PREV_READS | DEPTH_TESTS, 0, DEPTH_TESTS, DEPTH_RW);
    b[1] = image_barrier(t->albedo.image, colour, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         PREV_READS, 0, COLOUR_OUT, COLOUR_W);
    b[2] = image_barrier(t->normal.image, colour, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         PREV_READS, 0, COLOUR_OUT, COLOUR_W);
    barriers(cmd, b, 3, NULL);
    colours[0] = attachment(t->albedo.view, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0.0f, 0.0f, 0.0f, 1.0f);
    /* The sky's normal decodes to 0 (AMD's n - 0.5); the library ignores it there anyway. */
    colours[1] = attachment(t->normal.view, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0.5f, 0.5f, 0.5f, 0.0f);
    depth_attachment = attachment(t->depth.view, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, 0.0f, 0.0f, 0.0f, 0.0f);
    depth_attachment.clearValue.depthStencil.depth = 1.0f;
    rendering_begin(cmd, colours, 2, &depth_attachment, t->w, t->h);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.scene);
    vkCmdPushConstants(cmd, p.scene_layout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof push, &push);
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices->buffer, &offset);
    vkCmdDraw(cmd, mesh->n, 1, 0, 0);
    vkCmdEndRendering(cmd);

    /* The library reads depth and normals in compute (and fragment) shaders; the composite
       reads the albedo. */
    b[0] = image_barrier(t->depth.image, depth, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, DEPTH_READ_LAYOUT,
                         DEPTH_TESTS, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, AO_READERS, VK_ACCESS_2_SHADER_READ_BIT);
    b[1] = image_barrier(t->normal.image, colour, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, COLOUR_OUT, COLOUR_W, AO_READERS,
                         VK_ACCESS_2_SHADER_READ_BIT);
    b[2] = image_barrier(t->albedo.image, colour, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, COLOUR_OUT, COLOUR_W,
                         VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_READ_BIT);
    barriers(cmd, b, 3, NULL);

    /* AO: the library moves the AO image from UNDEFINED to an attachment and, after its
       output pass, to SHADER_READ_ONLY_OPTIMAL for the composite (m_pRtvOutputImage). */
    desc->m_pDeviceContext = cmd;
    desc->m_pSrvDepth = t->depth.view;
    desc->m_SrvDepthLayout = DEPTH_READ_LAYOUT;
    desc->m_pSrvNormal = desc->m_NormalOption == AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV ? t->normal.view : VK_NULL_HANDLE;
    desc->m_SrvNormalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    desc->m_pRtvOutputAO = t->ao.view;
    desc->m_RtvOutputFormat = AO_FORMAT;
    desc->m_pRtvOutputImage = t->ao.image;
    desc->m_RtvOutputLayoutBefore = VK_IMAGE_LAYOUT_UNDEFINED;
    desc->m_RtvOutputLayoutAfter = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    desc->m_Camera.m_Fov = FOV_Y;
    desc->m_Camera.m_Aspect = (float)cam->aspect;
    desc->m_Camera.m_NearPlane = NEAR_PLANE;
    desc->m_Camera.m_FarPlane = FAR_PLANE;
    code = AO_Render(desc);
    /* On failure nothing was recorded (the README); the composite then reads an AO image in
       an undefined layout, so the frame goes on without it. */

    /* Composite: colour = albedo * AO. The library's closing barrier made the AO visible to
       every later command. */
    b[0] = image_barrier(t->colour.image, colour, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         COLOUR_OUT | VK_PIPELINE_STAGE_2_COPY_BIT, COLOUR_W, COLOUR_OUT, COLOUR_W);
    barriers(cmd, b, 1, NULL);
    colours[0] = attachment(t->colour.view, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0.0f, 0.0f, 0.0f, 1.0f);
    rendering_begin(cmd, colours, 1, NULL, t->w, t->h);
    if (code == AO_RETURN_CODE_SUCCESS) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.composite);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.composite_layout, 0, 1, &fr->set, 0, NULL);
        vkCmdDraw(cmd, 3, 1, 0, 0);
    }
    vkCmdEndRendering(cmd);

    if (readback && code == AO_RETURN_CODE_SUCCESS) {
        const Readback *rb = &fr->readback;
        VkMemoryBarrier2 to_host;
        b[0] = image_barrier(t->colour.image, colour, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                             VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, COLOUR_OUT, COLOUR_W, VK_PIPELINE_STAGE_2_COPY_BIT,
                             VK_ACCESS_2_TRANSFER_READ_BIT);
        b[1] = image_barrier(t->ao.image, colour, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                             VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                             VK_ACCESS_2_TRANSFER_READ_BIT);
        b[2] = image_barrier(t->depth.image, depth, DEPTH_READ_LAYOUT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, AO_READERS, 0,
                             VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
        b[3] = image_barrier(t->normal.image, colour, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                             VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, AO_READERS, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                             VK_ACCESS_2_TRANSFER_READ_BIT);
        barriers(cmd, b, 4, NULL);
        vku_copy_from_image(cmd, t->colour.image, colour, t->w, t->h, rb->colour.buffer);
        vku_copy_from_image(cmd, t->ao.image, colour, t->w, t->h, rb->ao.buffer);
        vku_copy_from_image(cmd, t->depth.image, depth, t->w, t->h, rb->depth.buffer);
        vku_copy_from_image(cmd, t->normal.image, colour, t->w, t->h, rb->normal.buffer);
        memset(&to_host, 0, sizeof to_host);
        to_host.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2;
        to_host.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        to_host.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        to_host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
        to_host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
        barriers(cmd, NULL, 0, &to_host);
    }
    VK_OK(vkEndCommandBuffer(cmd));
    return code;
}

/* ---- The checks of a read-back frame ------------------------------------------------------- */

static float half_to_float(uint16_t h)
{
    uint32_t sign = (uint32_t)(h >> 15) << 31, exponent = (h >> 10) & 0x1Fu, mantissa = h & 0x3FFu, bits;
    float f;
    if (exponent == 0) {
        /* zero or subnormal: mantissa * 2^-24, exact in float */
        f = (float)mantissa * (1.0f / 16777216.0f);
        return sign ? -f : f;
    }
    if (exponent == 31)
        bits = sign | 0x7F800000u | (mantissa << 13);
    else
        bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
    memcpy(&f, &bits, sizeof f);
    return f;
}

/* Engine R8 AO against the host float AO: |delta| <= 1.5 / 255 everywhere (as the harness). */
static void compare_with_host(const char *name, const uint8_t *ao, const float *host, uint32_t w, uint32_t h)
{
    size_t i, n = (size_t)w * h, bad = 0, worst = 0, differ = 0;
    double max_delta = 0.0;
    for (i = 0; i < n; i++) {
        double d = fabs(ao[i] / 255.0 - (double)host[i]);
        if (!(d <= 1.5 / 255.0)) bad++;
        if (d > 0.5 / 255.0) differ++;
        if (!(d <= max_delta)) {
            max_delta = d;
            worst = i;
        }
    }
    vku_report(bad == 0, name, "%zu of %zu pixels differ by more than 1.5/255; worst at (%zu,%zu): engine %u/255, host %.6f", bad,
           n, worst % w, worst / w, (unsigned)ao[worst], (double)host[worst]);
    printf("# %s: max |delta| %.3f/255, %zu pixels beyond 0.5/255\n", name, max_delta * 255.0, differ);
}

/* Distance in the floor plane from (x, z) to a rectangle [lo, hi] (0 inside). */
static double rect_distance(double x, double z, const float lo[2], const float hi[2])
{
    double dx = x < lo[0] ? lo[0] - x : x > hi[0] ? x - hi[0] : 0.0;
    double dz = z < lo[1] ? lo[1] - z : z > hi[1] ? z - hi[1] : 0.0;
    return sqrt(dx * dx + dz * dz);
}

/* Distance in the floor plane from (x, z) to the nearest footprint of a box or the ramp. */
static double footprint_distance(double x, double z)
{
    double nearest = rect_distance(x, z, RAMP_LO, RAMP_HI);
    int k;
    for (k = 0; k < 3; k++) {
        const float lo[2] = {BOXES[k].lo[0], BOXES[k].lo[2]}, hi[2] = {BOXES[k].hi[0], BOXES[k].hi[2]};
        double r = rect_distance(x, z, lo, hi);
        if (r < nearest) nearest = r;
    }
    return nearest;
}

/* World position of pixel (x, y) from hardware depth d < 1 (the library's reconstruction). */
static void world_position(const Camera *c, uint32_t x, uint32_t y, uint32_t w, uint32_t h, double d, double world[3])
{
    const double q = (double)FAR_PLANE / ((double)FAR_PLANE - (double)NEAR_PLANE);
    double z = q * NEAR_PLANE / (q - d);
    double vx = ((x + 0.5) * 2.0 / w - 1.0) * z * c->tan_h, vy = -((y + 0.5) * 2.0 / h - 1.0) * z * c->tan_v;
    int k;
    for (k = 0; k < 3; k++) world[k] = c->eye[k] + c->right[k] * vx + c->up[k] * vy + c->forward[k] * z;
}

/* A floor pixel: on y = 0, clear of every footprint (the ramp's low edge is on y = 0 too). */
static int is_floor(const double world[3]) { return fabs(world[1]) < 2e-3 && footprint_distance(world[0], world[2]) > 0.02; }

enum { PX_SKY = 0, PX_FLOOR = 1, PX_OTHER = 2 };
#define OPEN_MARGIN 16   /* px: an open-floor pixel has only floor this far around it and the border */
#define CREASE_DIST 0.08 /* world units from a box's footprint */

/*
 * Closed forms of the last frame, from the read-back depth: each pixel's world position
 * (x = ndc.x z tan_h, y = -ndc.y z tan_v in view space, then the camera basis). Sky (depth 1)
 * is exactly 255; floor with only floor 16 px around it is a plane, where no mirrored tap pair
 * can be a valley (z is convex along any screen line), so >= 254; floor within 0.08 of a box
 * (the visible creases) is occluded.
 */
static void closed_form_checks(const Readback *rb, const float *depth, const uint8_t *ao, const float *normals)
{
    const uint32_t w = rb->w, h = rb->h;
    const Camera *c = &rb->camera;
    uint8_t *kind = xcalloc((size_t)w * h, 1), *crease = xcalloc((size_t)w * h, 1);
    uint32_t *sat = xcalloc((size_t)(w + 1) * (h + 1), sizeof *sat);
    size_t sky = 0, sky_bad = 0, open = 0, open_bad = 0, creases = 0, crease_occluded = 0, first_sky_bad = 0;
    size_t normal_n = 0, normal_bad = 0;
    unsigned min_open = 255, min_crease = 255;
    double floor_view_n[3], worst_normal = 0.0;
    uint32_t x, y;
    int k;
    char name[200];

    /* The floor's normal (0, 1, 0) in view space: the camera basis' y components. */
    floor_view_n[0] = c->right[1];
    floor_view_n[1] = c->up[1];
    floor_view_n[2] = c->forward[1];

    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            double world[3], nearest;
            if (depth[i] >= 1.0f) {
                kind[i] = PX_SKY;
                continue;
            }
            world_position(c, x, y, w, h, depth[i], world);
            kind[i] = is_floor(world) ? PX_FLOOR : PX_OTHER;
            nearest = footprint_distance(world[0], world[2]);
            if (fabs(world[1]) < 2e-3 && nearest > 0.005 && nearest < CREASE_DIST &&
                rect_distance(world[0], world[2], RAMP_LO, RAMP_HI) > CREASE_DIST)
                crease[i] = 1;
        }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            sat[(size_t)(y + 1) * (w + 1) + x + 1] = (kind[(size_t)y * w + x] != PX_FLOOR) + sat[(size_t)y * (w + 1) + x + 1] +
                                                     sat[(size_t)(y + 1) * (w + 1) + x] - sat[(size_t)y * (w + 1) + x];
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            if (kind[i] == PX_SKY) {
                sky++;
                if (ao[i] != 255) {
                    if (!sky_bad) first_sky_bad = i;
                    sky_bad++;
                }
            }
            if (crease[i]) {
                creases++;
                if (ao[i] < 200) crease_occluded++;
                if (ao[i] < min_crease) min_crease = ao[i];
            }
            if (kind[i] == PX_FLOOR && x >= OPEN_MARGIN && y >= OPEN_MARGIN && x + OPEN_MARGIN < w && y + OPEN_MARGIN < h) {
                size_t xa = x - OPEN_MARGIN, ya = y - OPEN_MARGIN, xb = x + OPEN_MARGIN + 1, yb = y + OPEN_MARGIN + 1;
                uint32_t others = sat[yb * (w + 1) + xb] - sat[ya * (w + 1) + xb] - sat[yb * (w + 1) + xa] + sat[ya * (w + 1) + xa];
                if (others == 0) {
                    open++;
                    if (ao[i] < 254) open_bad++;
                    if (ao[i] < min_open) min_open = ao[i];
                    if (normals) {
                        /* stored n * 0.5 + 0.5 in fp16: within 2^-10 of the exact value */
                        double e = 0.0;
                        for (k = 0; k < 3; k++) {
                            double want = floor_view_n[k] * 0.5 + 0.5, got = normals[i * 4 + (size_t)k];
                            if (fabs(got - want) > e) e = fabs(got - want);
                        }
                        normal_n++;
                        if (e > 1.0 / 1024.0) normal_bad++;
                        if (e > worst_normal) worst_normal = e;
                    }
                }
            }
        }

    snprintf(name, sizeof name, "frame %u closed form: every sky pixel (depth 1) is 255", rb->frame);
    vku_report(sky > 100 && sky_bad == 0, name, "%zu sky pixels, %zu not 255; first at (%zu,%zu) = %u", sky, sky_bad,
           first_sky_bad % w, first_sky_bad / w, (unsigned)ao[first_sky_bad]);
    snprintf(name, sizeof name, "frame %u closed form: open floor (%d px of floor around) is >= 254", rb->frame, OPEN_MARGIN);
    vku_report(open > 500 && open_bad == 0, name, "%zu open floor pixels, %zu below 254 (min %u)", open, open_bad, min_open);
    snprintf(name, sizeof name, "frame %u crease: floor pixels within %.2f of a box are occluded (< 200)", rb->frame, CREASE_DIST);
    vku_report(creases > 20 && crease_occluded * 4 >= creases, name,
           "%zu of %zu crease pixels below 200 (at least a quarter expected; min %u)", crease_occluded, creases, min_crease);
    printf("# frame %u: %zu sky, %zu open floor (min %u), %zu of %zu crease pixels < 200 (min %u)\n", rb->frame, sky, open,
           min_open, crease_occluded, creases, min_crease);
    if (normals) {
        snprintf(name, sizeof name, "frame %u normal target: open floor holds the view-space floor normal * 0.5 + 0.5",
                 rb->frame);
        vku_report(normal_n > 500 && normal_bad == 0, name, "%zu of %zu pixels off by more than 2^-10 (worst %.5f)", normal_bad,
               normal_n, worst_normal);
    }
    free(kind);
    free(crease);
    free(sat);
}

static void readback_alloc(Readback *rb, unsigned frame, const Config *c, const Camera *cam)
{
    size_t texels = (size_t)c->w * c->h;
    memset(rb, 0, sizeof *rb);
    rb->active = 1;
    rb->frame = frame;
    rb->w = c->w;
    rb->h = c->h;
    rb->normals = c->normals;
    rb->layers = c->layers;
    rb->camera = *cam;
    vku_gpu_buffer(&g, &rb->depth, texels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    vku_gpu_buffer(&g, &rb->normal, texels * 8, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    vku_gpu_buffer(&g, &rb->ao, texels, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    vku_gpu_buffer(&g, &rb->colour, texels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
}

static void readback_free(Readback *rb)
{
    vku_buffer_destroy(g.device, &rb->depth);
    vku_buffer_destroy(g.device, &rb->normal);
    vku_buffer_destroy(g.device, &rb->ao);
    vku_buffer_destroy(g.device, &rb->colour);
    rb->active = 0;
}

/*
 * A read-back frame whose fence has signalled: the engine's AO against AO_RenderHostMemory on
 * the same depth (and normals) and desc; on the last frame the closed forms, the composite and
 * the PNG files too. `desc` still holds the frame's configuration (the schedule changes
 * nothing in the frames after a read-back one; checked here).
 */
static void process_readback(Readback *rb, AO_DESC *desc, const Config *now, int last)
{
    const uint32_t w = rb->w, h = rb->h;
    const size_t texels = (size_t)w * h;
    const float *depth = rb->depth.mapped;
    const uint16_t *half = rb->normal.mapped;
    const uint8_t *ao = rb->ao.mapped, *rgba = rb->colour.mapped;
    float *normals = xcalloc(texels * 4, sizeof *normals), *host = xcalloc(texels, sizeof *host);
    char name[300], what[160];
    size_t i;
    AO_RETURN_CODE code;

    snprintf(what, sizeof what, "frame %u (%ux%u, %s, %s)", rb->frame, w, h, LAYER_NAMES[rb->layers],
             rb->normals ? "depth + normals" : "depth only");
    if (now->w != w || now->h != h || now->normals != rb->normals || now->layers != rb->layers) {
        snprintf(name, sizeof name, "%s: the desc still describes the frame", what);
        vku_report(0, name, "the schedule changed the desc before the frame's fence was seen");
        goto done;
    }
    for (i = 0; i < texels * 4; i++) normals[i] = half_to_float(half[i]);
    desc->m_Camera.m_Aspect = (float)rb->camera.aspect;
    for (i = 0; i < texels; i++) host[i] = -1.0f;
    snprintf(name, sizeof name, "%s: AO_RenderHostMemory on the read-back depth%s", what, rb->normals ? " and normals" : "");
    code = AO_RenderHostMemory(desc, depth, rb->normals ? normals : NULL, host);
    if (vku_expect_code(name, code, AO_RETURN_CODE_SUCCESS)) {
        snprintf(name, sizeof name, "%s: engine AO == host-memory AO", what);
        compare_with_host(name, ao, host, w, h);
    }
    if (last) {
        uint8_t *rgb = xcalloc(texels * 3, 1);
        size_t bad = 0;
        char path[4200];
        const char *err;
        closed_form_checks(rb, depth, ao, rb->normals ? normals : NULL);
        /* The composite: albedo * AO. Where the AO is 255 the colour is the albedo itself; the
           floor's albedo is known, so an open-floor-like pixel (AO 255, floor colour) and every
           sky pixel (black clear, AO 255: black) bound it. Checked: sky is black, and no
           pixel is brighter than its AO allows for the brightest albedo (0.9). */
        for (i = 0; i < texels; i++) {
            double limit = 0.9 * ao[i] + 1.5;
            int c;
            for (c = 0; c < 3; c++) {
                rgb[i * 3 + (size_t)c] = rgba[i * 4 + (size_t)c];
                if (rgba[i * 4 + (size_t)c] > limit) bad++;
            }
            if (depth[i] >= 1.0f && (rgba[i * 4] || rgba[i * 4 + 1] || rgba[i * 4 + 2])) bad++;
        }
        snprintf(name, sizeof name, "%s: composite = albedo * AO (sky black, no channel above 0.9 * AO)", what);
        vku_report(bad == 0, name, "%zu values out of bounds", bad);
        {
            /* The floor where the AO is 255: exactly the floor's albedo in UNORM8. */
            size_t floor_hits = 0, floor_bad = 0;
            for (i = 0; i < texels; i++) {
                double world[3];
                if (depth[i] >= 1.0f || ao[i] != 255) continue;
                world_position(&rb->camera, (uint32_t)(i % w), (uint32_t)(i / w), w, h, depth[i], world);
                if (!is_floor(world)) continue;
                floor_hits++;
                {
                    int c;
                    for (c = 0; c < 3; c++) {
                        int want = (int)floor(FLOOR_ALBEDO[c] * 255.0f + 0.5f);
                        if (abs((int)rgba[i * 4 + (size_t)c] - want) > 1) floor_bad++;
                    }
                }
            }
            snprintf(name, sizeof name, "%s: composite of unoccluded floor (AO 255) is the floor albedo (+-1)", what);
            vku_report(floor_hits > 500 && floor_bad == 0, name, "%zu of %zu pixels differ", floor_bad, floor_hits);
        }
        snprintf(path, sizeof path, "%s/engine_colour.png", g_exe_dir);
        err = png_write(path, rgb, w, h, 3) ? png_verify(path, rgb, w, h, 3) : "cannot write the file";
        vku_setup_check(err == NULL, "PNG engine_colour.png (RGB) written and decoded back to the composite", "%s: %s",
                        path, err ? err : "");
        snprintf(path, sizeof path, "%s/engine_ao.png", g_exe_dir);
        err = png_write(path, ao, w, h, 1) ? png_verify(path, ao, w, h, 1) : "cannot write the file";
        vku_setup_check(err == NULL, "PNG engine_ao.png (grey) written and decoded back to the AO", "%s: %s", path,
                        err ? err : "");
        printf("# PNG files in %s\n", g_exe_dir);
        free(rgb);
    }
done:
    free(normals);
    free(host);
    readback_free(rb);
}

/* ---- The loop -------------------------------------------------------------------------------- */

static int is_check_frame(unsigned f)
{
    unsigned i;
    for (i = 0; i < sizeof CHECK_FRAMES / sizeof CHECK_FRAMES[0]; i++)
        if (CHECK_FRAMES[i] == f) return 1;
    return 0;
}

/* The desc fields a Resize depends on, from the schedule's configuration. */
static void desc_configure(AO_DESC *d, const Config *c)
{
    d->m_SrvSize.x = c->w;
    d->m_SrvSize.y = c->h;
    d->m_Camera.m_Fov = FOV_Y;
    d->m_Camera.m_Aspect = (float)c->w / (float)c->h;
    d->m_Camera.m_NearPlane = NEAR_PLANE;
    d->m_Camera.m_FarPlane = FAR_PLANE;
    d->m_FovMode = AO_FOV_MODE_EXACT; /* the engine's projection: aspect * tan(fov / 2) */
    d->m_NormalDecode = AO_NORMAL_DECODE_AMD;
    d->m_NormalOption = c->normals ? AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV : AO_NORMAL_OPTION_NONE;
    d->m_RtvOutputFormat = AO_FORMAT;
    d->m_OutputChannelsFlag = AO_OUTPUT_CHANNEL_R | AO_OUTPUT_CHANNEL_G | AO_OUTPUT_CHANNEL_B | AO_OUTPUT_CHANNEL_A;
    desc_set_layers(d, c);
}

int main(void)
{
    const char *timeout_env = getenv("AO_ENGINE_TIMEOUT");
    unsigned timeout = timeout_env ? (unsigned)strtoul(timeout_env, NULL, 10) : 120u;
    AO_DESC desc;
    Mesh mesh;
    Buffer vertices;
    Targets targets;
    Config cur;
    unsigned f, i, resizes = 0, normal_toggles = 0, layer_toggles = 0, render_failed = 0, first_render_failure = 0;
    unsigned checks_done = 0, pending_at_submit = 0;
    double t_start, t_loop, t_end;
    char name[200];

    /* The watchdog: SIGALRM's default action ends a run that hangs. */
    if (timeout) alarm(timeout);
    t_start = now_s();
    crc_init();
    png_check();
    find_dirs();
    {
        VkuOptions o = vku_options("engine");
        /* The engine's own passes and barriers use synchronization2. */
        o.synchronization2 = 1;
        vku_gpu_create(&g, &o);
    }
    pipelines_create();

    build_mesh(&mesh);
    vku_gpu_buffer(&g, &vertices, (VkDeviceSize)mesh.n * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    memcpy(vertices.mapped, mesh.v, (size_t)mesh.n * sizeof(Vertex));
    printf("# scene: %u vertices (a floor, 3 boxes, a ramp)\n", mesh.n);

    for (i = 0; i < FRAMES_IN_FLIGHT; i++) {
        VkDescriptorSetAllocateInfo set;
        VK_OK(vku_command_buffer(g.device, g.pool, &frames[i].cmd));
        VK_OK(vku_fence(g.device, &frames[i].fence));
        memset(&set, 0, sizeof set);
        set.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
        set.descriptorPool = p.pool;
        set.descriptorSetCount = 1;
        set.pSetLayouts = &p.composite_set_layout;
        VK_OK(vkAllocateDescriptorSets(g.device, &set, &frames[i].set));
    }

    /* The library on the engine's device. */
    memset(&desc, 0, sizeof desc);
    vku_expect_code("AO_GetDefaultDesc", AO_GetDefaultDesc(&desc), AO_RETURN_CODE_SUCCESS);
    vku_desc_set_device(&desc, &g, "AO_ENGINE_VERBOSE");
    cur = config_at(0);
    desc_configure(&desc, &cur);
    if (!vku_expect_code("AO_Initialize on the engine's device", AO_Initialize(&desc), AO_RETURN_CODE_SUCCESS)) goto teardown;
    targets_create(&targets, cur.w, cur.h);
    if (!vku_expect_code("first AO_Resize", AO_Resize(&desc), AO_RETURN_CODE_SUCCESS)) goto teardown;

    t_loop = now_s();
    for (f = 0; f < FRAME_COUNT; f++) {
        Frame *fr = &frames[f % FRAMES_IN_FLIGHT];
        Config want = config_at(f);
        Camera cam;
        AO_RETURN_CODE code;
        int readback = is_check_frame(f);

        /* Changes of the frame, made while up to three earlier frames are in flight: the
           engine does not wait for them; the library's calls wait for the device. */
        if (f > 0 && !config_equal(&want, &cur)) {
            int size_changed = want.w != cur.w || want.h != cur.h;
            resizes += size_changed;
            normal_toggles += want.normals != cur.normals;
            layer_toggles += want.layers != cur.layers || want.bilateral != cur.bilateral;
            if (size_changed) {
                /* New views; the old targets go once their frames are done (the graveyard).
                   The README: after re-creating views, call AO_Resize. */
                retire(&targets, f);
                targets_create(&targets, want.w, want.h);
            }
            desc_configure(&desc, &want);
            if (size_changed || want.normals != cur.normals)
                waited_call(&st_resize, call_resize, &desc, f);
            else
                waited_call(&st_change, call_change, &desc, f);
            cur = want;
        }
        if (f == RELEASE_FRAME) {
            /* The engine turns AO off and on again (a device-settings change): Release with
               frames in flight, then a new context on the same device. */
            waited_call(&st_release, call_release, &desc, f);
            snprintf(name, sizeof name, "AO_Release at frame %u clears m_pOpaque and keeps the engine's handles", f);
            vku_report(desc.m_pOpaque == NULL && desc.m_pDevice == g.device, name, "m_pOpaque %p", desc.m_pOpaque);
            snprintf(name, sizeof name, "AO_Initialize again at frame %u", f);
            if (!vku_expect_code(name, AO_Initialize(&desc), AO_RETURN_CODE_SUCCESS)) goto teardown;
            waited_call(&st_resize, call_resize, &desc, f);
        }

        /* This frame's objects: wait for their previous use (the only wait of the loop). */
        if (fr->busy || f >= FRAMES_IN_FLIGHT) {
            VK_OK(vkWaitForFences(g.device, 1, &fr->fence, VK_TRUE, VKU_FENCE_TIMEOUT_NS));
            fr->busy = 0;
        }
        if (f >= FRAMES_IN_FLIGHT) VK_OK(vkResetFences(g.device, 1, &fr->fence));
        if (fr->readback.active) {
            process_readback(&fr->readback, &desc, &cur, 0);
            checks_done++;
        }
        flush_graveyard();

        cam = camera_at(f, cur.w, cur.h);
        if (readback) readback_alloc(&fr->readback, f, &cur, &cam);
        code = record_frame(fr, &targets, &mesh, &vertices, &cam, &desc, readback);
        if (code != AO_RETURN_CODE_SUCCESS) {
            if (!render_failed) first_render_failure = f;
            render_failed++;
            if (render_failed <= 3) {
                snprintf(name, sizeof name, "AO_Render at frame %u", f);
                vku_expect_code(name, code, AO_RETURN_CODE_SUCCESS);
            }
            if (readback) readback_free(&fr->readback);
        }
        VK_OK(vku_submit(g.queue, fr->cmd, fr->fence));
        fr->busy = 1;
        fr->serial = f;
        pending_at_submit += frames_pending();
    }
    t_end = now_s();

    /* The last frame: its fence, then its read-back. Every frame is done after this wait. */
    for (i = 0; i < FRAMES_IN_FLIGHT; i++) {
        Frame *fr = &frames[(FRAME_COUNT + i) % FRAMES_IN_FLIGHT];
        if (!fr->busy) continue;
        VK_OK(vkWaitForFences(g.device, 1, &fr->fence, VK_TRUE, VKU_FENCE_TIMEOUT_NS));
        fr->busy = 0;
        if (fr->readback.active) {
            process_readback(&fr->readback, &desc, &cur, fr->readback.frame == FRAME_COUNT - 1);
            checks_done++;
        }
    }
    flush_graveyard();

    snprintf(name, sizeof name, "AO_Render SUCCESS on all %u frames", FRAME_COUNT);
    vku_report(render_failed == 0, name, "%u failed, the first at frame %u", render_failed, first_render_failure);
    report_wait_stats(&st_resize);
    report_wait_stats(&st_change);
    report_wait_stats(&st_release);
    snprintf(name, sizeof name, "all %u read-back frames were compared", (unsigned)(sizeof CHECK_FRAMES / sizeof CHECK_FRAMES[0]));
    vku_setup_check(checks_done == sizeof CHECK_FRAMES / sizeof CHECK_FRAMES[0], name, "%u compared", checks_done);
    snprintf(name, sizeof name, "retired targets destroyed once their frames were done (%u of %u)", g_retired_destroyed,
             resizes);
    vku_setup_check(g_retired_destroyed == resizes, name, "%u destroyed", g_retired_destroyed);
    printf("# %u frames, %u size changes, %u normal toggles, %u layer set-up changes, 1 Release + Initialize; "
           "%.2f frames in flight on average after a submit\n",
           FRAME_COUNT, resizes, normal_toggles, layer_toggles, (double)pending_at_submit / FRAME_COUNT);
    printf("# time: %.2f s set-up, %.2f s for %u frames (%.1f ms a frame)\n", t_loop - t_start, t_end - t_loop, FRAME_COUNT,
           (t_end - t_loop) * 1000.0 / FRAME_COUNT);

teardown:
    vku_expect_code("final AO_Release", AO_Release(&desc), AO_RETURN_CODE_SUCCESS);
    VK_OK(vkDeviceWaitIdle(g.device));
    for (i = 0; i < FRAMES_IN_FLIGHT; i++) {
        if (frames[i].readback.active) readback_free(&frames[i].readback);
        vkDestroyFence(g.device, frames[i].fence, NULL);
    }
    for (i = 0; i < GRAVEYARD; i++)
        if (graveyard[i].used) targets_destroy(&graveyard[i].t);
    if (targets.depth.image) targets_destroy(&targets);
    vku_buffer_destroy(g.device, &vertices);
    free(mesh.v);
    pipelines_destroy();
    vku_gpu_destroy(&g);
    vku_expect_no_validation_messages(&g, "zero validation messages (synchronization validation on)");
    printf("# engine: %.2f s in all\n", now_s() - t_start);
    vku_summary();
    return vku_failed == 0 ? 0 : 1;
}
