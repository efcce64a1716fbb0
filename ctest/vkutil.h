/*
 * Vulkan helpers the C test programs share (harness.c, engine.c, badinput.c, threads.c): the
 * results and their closing line, the instance and device an engine would own, a device-local
 * image with one view, a host-visible mapped buffer, and the few commands every program
 * records (barriers, copies, submit and wait). The object helpers return a VkResult and leave
 * error handling to the program; vku_gpu_create, which nothing can follow if it fails, ends
 * the run itself.
 */
#ifndef AMD_AO_CTEST_VKUTIL_H
#define AMD_AO_CTEST_VKUTIL_H

#include "AMD_AO.h"

#include <stdint.h>
#include <vulkan/vulkan.h>

/* ---- Results: one line per check, `ok   <name>` or `FAIL <name>: <detail>`, and the closing
 * `N passed, N failed`. A program with several threads gives its lock to vku_set_lock first;
 * the others need none. ---- */
extern unsigned vku_passed, vku_failed;
void vku_set_lock(void (*lock)(void), void (*unlock)(void));
/* A check of the library's behaviour: counted in the closing line. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
void vku_report(int ok, const char *name, const char *fmt, ...);
/* A check of the program itself or of the machine (the validation layer is there, the test's
 * PNG encoder reads back what it wrote): not a check of the library, so a pass is a `#` line
 * and is not counted; a failure is a `FAIL setup` line and is counted, so the run fails. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
void vku_setup_check(int ok, const char *name, const char *fmt, ...);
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

/* ---- The engine's instance and device ---- */

/* What differs between the programs' devices. */
typedef struct {
    const char *program; /* names the application and the fatal errors ("harness") */
    /* The Khronos validation layer with synchronization validation, so the library's barriers
     * are checked against the program's; a layer (or its synchronization validation) that is
     * missing fails the run. 0: no layer (the driver's raw handles). */
    int validation;
    /* synchronization2 besides what the library needs (dynamicRendering,
     * shaderStorageImageExtendedFormats): for a program's own vkCmdPipelineBarrier2. */
    int synchronization2;
    /* Leaves VK_KHR_push_descriptor, which the library needs, off: a device AO_Initialize must
     * refuse. */
    int no_push_descriptor;
} VkuOptions;

typedef struct {
    const char *program; /* from the options */
    VkInstance instance;
    VkDebugUtilsMessengerEXT messenger;
    int validation; /* the layer is on */
    VkPhysicalDevice physical;
    VkPhysicalDeviceProperties properties;
    VkPhysicalDeviceMemoryProperties memory;
    VkDevice device;
    uint32_t family; /* a graphics + compute family */
    VkQueue queue;
    /* A resettable pool of that family, its first command buffer and a fence: what a program
     * that submits one command buffer at a time needs. */
    VkCommandPool pool;
    VkCommandBuffer cmd;
    VkFence fence;
} VkuGpu;

/* What every program but one asks for: the validation layer, no synchronization2. */
VkuOptions vku_options(const char *program);
/* A Vulkan 1.3 instance (with the messenger of vku_messenger_info) and the first Vulkan 1.3
 * device with a graphics + compute queue family, one queue of it, with what the library needs
 * enabled (dynamicRendering, shaderStorageImageExtendedFormats, VK_KHR_push_descriptor). Any
 * failure is fatal. */
void vku_gpu_create(VkuGpu *g, const VkuOptions *o);
/* Waits for the device, then destroys in reverse order; the handles are zeroed (`program` and
 * `validation` stay, for the closing checks). */
void vku_gpu_destroy(VkuGpu *g);
/* The closing check of the program's messenger: no validation message. Without the layer it
 * has nothing to see, so it is skipped (a `#` line), not passed. Call it after
 * vku_gpu_destroy: the layer reports objects left on the device at vkDestroyDevice. */
void vku_expect_no_validation_messages(const VkuGpu *g, const char *name);

/* vku_image_create and vku_buffer_create on the program's device; a failure is fatal. */
void vku_gpu_image(const VkuGpu *g, Image *img, VkFormat format, uint32_t w, uint32_t h, VkImageUsageFlags usage,
                   VkImageAspectFlags aspect);
void vku_gpu_buffer(const VkuGpu *g, Buffer *b, VkDeviceSize size, VkBufferUsageFlags usage);

/* Points a desc at the program's device: the engine path (m_pDevice set). The library's
 * verbose logging is on where environment variable `verbose_env` (if not NULL) is "1". */
void vku_desc_set_device(AO_DESC *d, const VkuGpu *g, const char *verbose_env);

VkResult vku_command_pool(VkDevice device, uint32_t family, VkCommandPool *pool);
VkResult vku_command_buffer(VkDevice device, VkCommandPool pool, VkCommandBuffer *cmd);
VkResult vku_fence(VkDevice device, VkFence *fence);

/* ---- Commands ---- */

/* Begins `cmd` for one submit. */
VkResult vku_begin(VkCommandBuffer cmd);
/* One submit of `cmd` signalling `fence`. */
VkResult vku_submit(VkQueue queue, VkCommandBuffer cmd, VkFence fence);
/* Waits for `fence` (at most `timeout_ns`) and resets it. */
VkResult vku_wait_reset(VkDevice device, VkFence fence, uint64_t timeout_ns);
/* Ends `cmd`, submits it and waits for it; the first failing VkResult. */
VkResult vku_submit_and_wait(VkDevice device, VkQueue queue, VkCommandBuffer cmd, VkFence fence, uint64_t timeout_ns);
/* How long the programs wait for one submit. */
#define VKU_FENCE_TIMEOUT_NS (20ull * 1000 * 1000 * 1000)

/* A layout transition (or an execution and memory dependency when from == to) of mip 0,
 * layer 0 of `image`. */
void vku_image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                       VkImageLayout to, VkAccessFlags src_access, VkAccessFlags dst_access,
                       VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage);
/* `w` x `h` texels from `offset` in `src` into `dst` (in TRANSFER_DST_OPTIMAL). */
void vku_copy_to_image(VkCommandBuffer cmd, VkBuffer src, VkDeviceSize offset, VkImage dst, VkImageAspectFlags aspect,
                       uint32_t w, uint32_t h);
/* `src` (in TRANSFER_SRC_OPTIMAL) into `dst`. */
void vku_copy_from_image(VkCommandBuffer cmd, VkImage src, VkImageAspectFlags aspect, uint32_t w, uint32_t h, VkBuffer dst);
/* Makes the transfer writes to `buffer` visible to the host once the submit's fence has
 * signalled. */
void vku_host_read_barrier(VkCommandBuffer cmd, VkBuffer buffer);

/* Checks a Vulkan call of the program; `fatal(what, result)` is the program's. */
#define VK_OK(call)                                                                             \
    do {                                                                                        \
        VkResult vk_ok_r_ = (call);                                                             \
        if (vk_ok_r_ != VK_SUCCESS) fatal(#call, vk_ok_r_);                                     \
    } while (0)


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
