/*
 * Vulkan helpers the C test programs share (harness.c, engine.c, badinput.c, threads.c): a
 * device-local image with one view, a host-visible mapped buffer, the memory-type search, and
 * the loader queries for layers. Each returns a VkResult (or 0/1) and leaves error handling to
 * the program.
 */
#ifndef AMD_AO_CTEST_VKUTIL_H
#define AMD_AO_CTEST_VKUTIL_H

#include "AMD_AO.h"

#include <stdint.h>
#include <vulkan/vulkan.h>

/* ---- Results (single-threaded programs): one line per check, `ok   <name>` or
 * `FAIL <name>: <detail>`, and the closing `N passed, N failed`. ---- */
extern unsigned vku_passed, vku_failed;
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
void vku_report(int ok, const char *name, const char *fmt, ...);
const char *vku_code_name(AO_RETURN_CODE c);
/* Reports whether `got` is `want`; returns it. */
int vku_expect_code(const char *name, AO_RETURN_CODE got, AO_RETURN_CODE want);
void vku_summary(void);
/* A Vulkan call of `program` itself failed: nothing after it can be trusted; exits with 1. */
#if defined(__GNUC__)
__attribute__((noreturn))
#endif
void vku_fatal(const char *program, const char *what, VkResult r);

/* Validation messages the messenger of vku_messenger_info() has seen (printed as
 * `VALIDATION ...` lines); the programs treat any as a failure. */
extern unsigned vku_validation_messages;
/* A debug-utils messenger for warnings and errors of the validation and general types. */
VkDebugUtilsMessengerCreateInfoEXT vku_messenger_info(void);

/* Checks a Vulkan call of the program; `fatal(what, result)` is the program's. */
#define VK_OK(call)                                                                             \
    do {                                                                                        \
        VkResult vk_ok_r_ = (call);                                                             \
        if (vk_ok_r_ != VK_SUCCESS) fatal(#call, vk_ok_r_);                                     \
    } while (0)

typedef struct {
    VkImage image;
    VkDeviceMemory memory;
    VkImageView view;
} Image;

typedef struct {
    VkBuffer buffer;
    VkDeviceMemory memory;
    void *mapped;
} Buffer;

/* The first memory type in `bits` with every flag of `want`; UINT32_MAX if none. */
uint32_t vku_memory_type(const VkPhysicalDeviceMemoryProperties *mem, uint32_t bits, VkMemoryPropertyFlags want);

/* A 2D, 1-mip, 1-layer, optimal-tiling image in device-local memory and a 2D view of `aspect`. */
VkResult vku_image_create(VkDevice device, const VkPhysicalDeviceMemoryProperties *mem, Image *img, VkFormat format,
                          uint32_t w, uint32_t h, VkImageUsageFlags usage, VkImageAspectFlags aspect);
void vku_image_destroy(VkDevice device, Image *img);

/* A buffer in host-visible, coherent memory, mapped. */
VkResult vku_buffer_create(VkDevice device, const VkPhysicalDeviceMemoryProperties *mem, Buffer *b, VkDeviceSize size,
                           VkBufferUsageFlags usage);
void vku_buffer_destroy(VkDevice device, Buffer *b);

/* Whether the loader has instance layer `name`; whether `layer` offers instance extension
 * `extension`; whether environment variable `name` is exactly "1". */
int vku_has_layer(const char *name);
int vku_has_layer_extension(const char *layer, const char *extension);
int vku_env_flag(const char *name);

#endif
