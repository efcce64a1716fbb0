/* See vkutil.h. */
#include "vkutil.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

unsigned vku_passed, vku_failed, vku_validation_messages;

static void no_lock(void) {}
static void (*g_lock)(void) = no_lock;
static void (*g_unlock)(void) = no_lock;

void vku_set_lock(void (*lock)(void), void (*unlock)(void))
{
    g_lock = lock ? lock : no_lock;
    g_unlock = unlock ? unlock : no_lock;
}

static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                 VkDebugUtilsMessageTypeFlagsEXT types,
                                                 const VkDebugUtilsMessengerCallbackDataEXT *data, void *user)
{
    (void)user;
    g_lock();
    vku_validation_messages++;
    printf("VALIDATION %s (types 0x%x): %s\n",
           (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning", (unsigned)types,
           data && data->pMessage ? data->pMessage : "(no message)");
    fflush(stdout);
    g_unlock();
    return VK_FALSE;
}

VkDebugUtilsMessengerCreateInfoEXT vku_messenger_info(void)
{
    VkDebugUtilsMessengerCreateInfoEXT info;
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
    info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
    info.pfnUserCallback = on_message;
    return info;
}

/* One result line, under the lock. */
static void result_line(int ok, int counted, const char *name, const char *fmt, va_list ap)
{
    g_lock();
    if (ok) {
        if (counted) {
            printf("ok   %s\n", name);
            vku_passed++;
        } else {
            printf("# setup ok: %s\n", name);
        }
    } else {
        printf(counted ? "FAIL %s: " : "FAIL setup %s: ", name);
        vprintf(fmt, ap);
        printf("\n");
        vku_failed++;
    }
    fflush(stdout);
    g_unlock();
}

void vku_report(int ok, const char *name, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    result_line(ok, 1, name, fmt, ap);
    va_end(ap);
}

void vku_setup_check(int ok, const char *name, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    result_line(ok, 0, name, fmt, ap);
    va_end(ap);
}

const char *vku_code_name(AO_RETURN_CODE c) { return AO_GetReturnCodeString((uint32_t)c); }

int vku_expect_code(const char *name, AO_RETURN_CODE got, AO_RETURN_CODE want)
{
    vku_report(got == want, name, "got %s (%u), expected %s", vku_code_name(got), (unsigned)got, vku_code_name(want));
    return got == want;
}

void vku_summary(void)
{
    g_lock();
    printf("%u passed, %u failed\n", vku_passed, vku_failed);
    fflush(stdout);
    g_unlock();
}

void vku_fatal(const char *program, const char *what, VkResult r)
{
    /* The lock is kept: no other thread may print after the closing line. */
    g_lock();
    printf("FAIL %s setup: %s returned %d\n", program, what, (int)r);
    vku_failed++;
    printf("%u passed, %u failed\n", vku_passed, vku_failed);
    fflush(stdout);
    exit(1);
}

uint32_t vku_memory_type(const VkPhysicalDeviceMemoryProperties *mem, uint32_t bits, VkMemoryPropertyFlags want)
{
    uint32_t i;
    for (i = 0; i < mem->memoryTypeCount; i++)
        if ((bits & (1u << i)) && (mem->memoryTypes[i].propertyFlags & want) == want) return i;
    return UINT32_MAX;
}

static VkResult allocate(VkDevice device, const VkPhysicalDeviceMemoryProperties *mem, VkMemoryRequirements req,
                         VkMemoryPropertyFlags want, VkDeviceMemory *out)
{
    VkMemoryAllocateInfo alloc;
    uint32_t type = vku_memory_type(mem, req.memoryTypeBits, want);
    if (type == UINT32_MAX) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
    memset(&alloc, 0, sizeof alloc);
    alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    return vkAllocateMemory(device, &alloc, NULL, out);
}

VkResult vku_image_create(VkDevice device, const VkPhysicalDeviceMemoryProperties *mem, Image *img, VkFormat format,
                          uint32_t w, uint32_t h, VkImageUsageFlags usage, VkImageAspectFlags aspect)
{
    VkImageCreateInfo info;
    VkMemoryRequirements req;
    VkImageViewCreateInfo view;
    VkResult r;
    memset(img, 0, sizeof *img);
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent.width = w;
    info.extent.height = h;
    info.extent.depth = 1;
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    if ((r = vkCreateImage(device, &info, NULL, &img->image)) != VK_SUCCESS) return r;
    vkGetImageMemoryRequirements(device, img->image, &req);
    if ((r = allocate(device, mem, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &img->memory)) != VK_SUCCESS) return r;
    if ((r = vkBindImageMemory(device, img->image, img->memory, 0)) != VK_SUCCESS) return r;
    memset(&view, 0, sizeof view);
    view.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
    view.image = img->image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = format;
    view.subresourceRange.aspectMask = aspect;
    view.subresourceRange.levelCount = 1;
    view.subresourceRange.layerCount = 1;
    return vkCreateImageView(device, &view, NULL, &img->view);
}

void vku_image_destroy(VkDevice device, Image *img)
{
    vkDestroyImageView(device, img->view, NULL);
    vkDestroyImage(device, img->image, NULL);
    vkFreeMemory(device, img->memory, NULL);
    memset(img, 0, sizeof *img);
}

VkResult vku_buffer_create(VkDevice device, const VkPhysicalDeviceMemoryProperties *mem, Buffer *b, VkDeviceSize size,
                           VkBufferUsageFlags usage)
{
    VkBufferCreateInfo info;
    VkMemoryRequirements req;
    VkResult r;
    memset(b, 0, sizeof *b);
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    if ((r = vkCreateBuffer(device, &info, NULL, &b->buffer)) != VK_SUCCESS) return r;
    vkGetBufferMemoryRequirements(device, b->buffer, &req);
    r = allocate(device, mem, req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, &b->memory);
    if (r != VK_SUCCESS) return r;
    if ((r = vkBindBufferMemory(device, b->buffer, b->memory, 0)) != VK_SUCCESS) return r;
    return vkMapMemory(device, b->memory, 0, VK_WHOLE_SIZE, 0, &b->mapped);
}

void vku_buffer_destroy(VkDevice device, Buffer *b)
{
    vkDestroyBuffer(device, b->buffer, NULL);
    vkFreeMemory(device, b->memory, NULL);
    memset(b, 0, sizeof *b);
}

int vku_has_layer(const char *name)
{
    uint32_t n = 0, i;
    int found = 0;
    VkLayerProperties *props;
    if (vkEnumerateInstanceLayerProperties(&n, NULL) != VK_SUCCESS || n == 0) return 0;
    props = calloc(n, sizeof *props);
    if (!props) return 0;
    if (vkEnumerateInstanceLayerProperties(&n, props) == VK_SUCCESS)
        for (i = 0; i < n; i++)
            if (strcmp(props[i].layerName, name) == 0) found = 1;
    free(props);
    return found;
}

int vku_has_layer_extension(const char *layer, const char *extension)
{
    uint32_t n = 0, i;
    int found = 0;
    VkExtensionProperties *props;
    if (vkEnumerateInstanceExtensionProperties(layer, &n, NULL) != VK_SUCCESS || n == 0) return 0;
    props = calloc(n, sizeof *props);
    if (!props) return 0;
    if (vkEnumerateInstanceExtensionProperties(layer, &n, props) == VK_SUCCESS)
        for (i = 0; i < n; i++)
            if (strcmp(props[i].extensionName, extension) == 0) found = 1;
    free(props);
    return found;
}

int vku_env_flag(const char *name)
{
    const char *v = getenv(name);
    return v && strcmp(v, "1") == 0;
}

/* ---- The engine's instance and device ---- */

static const char *const VALIDATION_LAYER = "VK_LAYER_KHRONOS_validation";

static void gpu_create_instance(VkuGpu *g, const VkuOptions *o)
{
    static const char *extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME};
    static const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkApplicationInfo app;
    VkInstanceCreateInfo info;
    VkDebugUtilsMessengerCreateInfoEXT dbg = vku_messenger_info();
    VkValidationFeaturesEXT features;
    PFN_vkCreateDebugUtilsMessengerEXT create;
    char app_name[64];
    int sync = 0;
    VkResult r;

    if (o->validation) {
        /* Zero validation messages is a pass condition of every program: without the layer
           that condition is empty, so the run fails (and goes on without it). */
        g->validation = vku_has_layer(VALIDATION_LAYER);
        vku_setup_check(g->validation, "VK_LAYER_KHRONOS_validation is installed", "the layer is missing");
        sync = g->validation && vku_has_layer_extension(VALIDATION_LAYER, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
        if (g->validation)
            vku_setup_check(sync, "synchronization validation is available", "the layer lacks VK_EXT_validation_features");
    }

    snprintf(app_name, sizeof app_name, "amd_ao ctest %s", o->program);
    memset(&app, 0, sizeof app);
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.pApplicationName = app_name;
    app.pEngineName = "amd_ao ctest";
    app.apiVersion = VK_API_VERSION_1_3;

    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    info.pApplicationInfo = &app;
    info.enabledExtensionCount = sync ? 2 : 1;
    info.ppEnabledExtensionNames = extensions;
    if (g->validation) {
        info.enabledLayerCount = 1;
        info.ppEnabledLayerNames = &VALIDATION_LAYER;
    }
    /* The messenger info in the chain also covers vkCreateInstance and vkDestroyInstance. */
    info.pNext = &dbg;
    if (sync) {
        memset(&features, 0, sizeof features);
        features.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT;
        features.enabledValidationFeatureCount = 1;
        features.pEnabledValidationFeatures = enables;
        features.pNext = &dbg;
        info.pNext = &features;
    }
    if ((r = vkCreateInstance(&info, NULL, &g->instance)) != VK_SUCCESS) vku_fatal(o->program, "vkCreateInstance", r);
    create = (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(g->instance, "vkCreateDebugUtilsMessengerEXT");
    if (!create) vku_fatal(o->program, "vkGetInstanceProcAddr(vkCreateDebugUtilsMessengerEXT)", VK_ERROR_EXTENSION_NOT_PRESENT);
    if ((r = create(g->instance, &dbg, NULL, &g->messenger)) != VK_SUCCESS)
        vku_fatal(o->program, "vkCreateDebugUtilsMessengerEXT", r);
}

/* The first Vulkan 1.3 device with a graphics + compute family: the family's index, or
   UINT32_MAX where that device has none. */
static uint32_t graphics_compute_family(VkPhysicalDevice physical)
{
    const VkQueueFlags want = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    uint32_t n = 0, f, found = UINT32_MAX;
    VkQueueFamilyProperties *families;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, NULL);
    families = calloc(n ? n : 1, sizeof *families);
    if (!families) return UINT32_MAX;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, families);
    for (f = 0; f < n && found == UINT32_MAX; f++)
        if ((families[f].queueFlags & want) == want) found = f;
    free(families);
    return found;
}

static void gpu_pick_physical(VkuGpu *g, const VkuOptions *o)
{
    uint32_t n = 0, i;
    VkPhysicalDevice *list;
    VkResult r;
    if ((r = vkEnumeratePhysicalDevices(g->instance, &n, NULL)) != VK_SUCCESS)
        vku_fatal(o->program, "vkEnumeratePhysicalDevices", r);
    if (n == 0) vku_fatal(o->program, "vkEnumeratePhysicalDevices (no device)", VK_ERROR_INITIALIZATION_FAILED);
    list = calloc(n, sizeof *list);
    if (!list) vku_fatal(o->program, "calloc", VK_ERROR_OUT_OF_HOST_MEMORY);
    if ((r = vkEnumeratePhysicalDevices(g->instance, &n, list)) != VK_SUCCESS && r != VK_INCOMPLETE) {
        free(list);
        vku_fatal(o->program, "vkEnumeratePhysicalDevices", r);
    }
    for (i = 0; i < n && g->physical == VK_NULL_HANDLE; i++) {
        uint32_t family;
        vkGetPhysicalDeviceProperties(list[i], &g->properties);
        if (g->properties.apiVersion < VK_API_VERSION_1_3) continue;
        if ((family = graphics_compute_family(list[i])) == UINT32_MAX) continue;
        g->physical = list[i];
        g->family = family;
    }
    free(list);
    if (g->physical == VK_NULL_HANDLE)
        vku_fatal(o->program, "no Vulkan 1.3 device with a graphics+compute queue", VK_ERROR_INITIALIZATION_FAILED);
    printf("# device: %s, queue family %u, maxImageDimension2D %u\n", g->properties.deviceName, g->family,
           g->properties.limits.maxImageDimension2D);
    vkGetPhysicalDeviceMemoryProperties(g->physical, &g->memory);
}

static void gpu_create_device(VkuGpu *g, const VkuOptions *o)
{
    VkPhysicalDeviceVulkan13Features f13, s13;
    VkPhysicalDeviceFeatures2 f2, s2;
    VkDeviceQueueCreateInfo queue;
    VkDeviceCreateInfo info;
    VkExtensionProperties *exts;
    const char *push_descriptor = VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME;
    uint32_t n_exts = 0, i;
    int has_push = 0;
    float priority = 1.0f;
    VkResult r;

    /* What the library needs (the header: m_pDevice and UNSUPPORTED_DEVICE), and what the
       program asked for. */
    memset(&s13, 0, sizeof s13);
    s13.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES;
    memset(&s2, 0, sizeof s2);
    s2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
    s2.pNext = &s13;
    vkGetPhysicalDeviceFeatures2(g->physical, &s2);
    if (!s13.dynamicRendering || !s2.features.shaderStorageImageExtendedFormats || (o->synchronization2 && !s13.synchronization2))
        vku_fatal(o->program, "the device lacks dynamicRendering, shaderStorageImageExtendedFormats or synchronization2",
                  VK_ERROR_FEATURE_NOT_PRESENT);

    /* The library pushes the engine's views with each dispatch. */
    if ((r = vkEnumerateDeviceExtensionProperties(g->physical, NULL, &n_exts, NULL)) != VK_SUCCESS)
        vku_fatal(o->program, "vkEnumerateDeviceExtensionProperties", r);
    exts = calloc(n_exts ? n_exts : 1, sizeof *exts);
    if (!exts) vku_fatal(o->program, "calloc (device extensions)", VK_ERROR_OUT_OF_HOST_MEMORY);
    if ((r = vkEnumerateDeviceExtensionProperties(g->physical, NULL, &n_exts, exts)) != VK_SUCCESS)
        vku_fatal(o->program, "vkEnumerateDeviceExtensionProperties", r);
    for (i = 0; i < n_exts; i++)
        if (strcmp(exts[i].extensionName, push_descriptor) == 0) has_push = 1;
    free(exts);
    if (!has_push) vku_fatal(o->program, "the device lacks VK_KHR_push_descriptor", VK_ERROR_EXTENSION_NOT_PRESENT);

    memset(&f13, 0, sizeof f13);
    f13.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES;
    f13.dynamicRendering = VK_TRUE;
    f13.synchronization2 = o->synchronization2 ? VK_TRUE : VK_FALSE;
    memset(&f2, 0, sizeof f2);
    f2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
    f2.pNext = &f13;
    f2.features.shaderStorageImageExtendedFormats = VK_TRUE;

    memset(&queue, 0, sizeof queue);
    queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    queue.queueFamilyIndex = g->family;
    queue.queueCount = 1;
    queue.pQueuePriorities = &priority;

    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    info.pNext = &f2;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue;
    info.enabledExtensionCount = o->no_push_descriptor ? 0 : 1;
    info.ppEnabledExtensionNames = &push_descriptor;
    if ((r = vkCreateDevice(g->physical, &info, NULL, &g->device)) != VK_SUCCESS) vku_fatal(o->program, "vkCreateDevice", r);
    vkGetDeviceQueue(g->device, g->family, 0, &g->queue);

    if ((r = vku_command_pool(g->device, g->family, &g->pool)) != VK_SUCCESS) vku_fatal(o->program, "vkCreateCommandPool", r);
    if ((r = vku_command_buffer(g->device, g->pool, &g->cmd)) != VK_SUCCESS)
        vku_fatal(o->program, "vkAllocateCommandBuffers", r);
    if ((r = vku_fence(g->device, &g->fence)) != VK_SUCCESS) vku_fatal(o->program, "vkCreateFence", r);
}

VkuOptions vku_options(const char *program)
{
    VkuOptions o;
    memset(&o, 0, sizeof o);
    o.program = program;
    o.validation = 1;
    return o;
}

void vku_gpu_create(VkuGpu *g, const VkuOptions *o)
{
    memset(g, 0, sizeof *g);
    g->program = o->program;
    gpu_create_instance(g, o);
    gpu_pick_physical(g, o);
    gpu_create_device(g, o);
}

void vku_gpu_destroy(VkuGpu *g)
{
    if (g->device) {
        vkDeviceWaitIdle(g->device);
        vkDestroyFence(g->device, g->fence, NULL);
        vkDestroyCommandPool(g->device, g->pool, NULL);
        vkDestroyDevice(g->device, NULL);
    }
    if (g->instance) {
        PFN_vkDestroyDebugUtilsMessengerEXT destroy = (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(
            g->instance, "vkDestroyDebugUtilsMessengerEXT");
        if (destroy && g->messenger) destroy(g->instance, g->messenger, NULL);
        vkDestroyInstance(g->instance, NULL);
    }
    {
        const char *program = g->program;
        int validation = g->validation;
        memset(g, 0, sizeof *g);
        g->program = program;
        g->validation = validation;
    }
}

void vku_expect_no_validation_messages(const VkuGpu *g, const char *name)
{
    if (g->validation)
        vku_report(vku_validation_messages == 0, name, "%u message(s) (printed above)", vku_validation_messages);
    else
        printf("# %s: skipped, no validation layer\n", name);
}

void vku_gpu_image(const VkuGpu *g, Image *img, VkFormat format, uint32_t w, uint32_t h, VkImageUsageFlags usage,
                   VkImageAspectFlags aspect)
{
    VkResult r = vku_image_create(g->device, &g->memory, img, format, w, h, usage, aspect);
    if (r != VK_SUCCESS) vku_fatal(g->program, "vku_image_create", r);
}

void vku_gpu_buffer(const VkuGpu *g, Buffer *b, VkDeviceSize size, VkBufferUsageFlags usage)
{
    VkResult r = vku_buffer_create(g->device, &g->memory, b, size, usage);
    if (r != VK_SUCCESS) vku_fatal(g->program, "vku_buffer_create", r);
}

void vku_desc_set_device(AO_DESC *d, const VkuGpu *g, const char *verbose_env)
{
    if (verbose_env) d->m_EnableVerboseLogging = vku_env_flag(verbose_env);
    d->m_pInstance = g->instance;
    d->m_pPhysicalDevice = g->physical;
    d->m_pDevice = g->device;
    d->m_pQueue = g->queue;
    d->m_QueueFamilyIndex = g->family;
}

VkResult vku_command_pool(VkDevice device, uint32_t family, VkCommandPool *pool)
{
    VkCommandPoolCreateInfo info;
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    info.queueFamilyIndex = family;
    return vkCreateCommandPool(device, &info, NULL, pool);
}

VkResult vku_command_buffer(VkDevice device, VkCommandPool pool, VkCommandBuffer *cmd)
{
    VkCommandBufferAllocateInfo info;
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    info.commandPool = pool;
    info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    info.commandBufferCount = 1;
    return vkAllocateCommandBuffers(device, &info, cmd);
}

VkResult vku_fence(VkDevice device, VkFence *fence)
{
    VkFenceCreateInfo info;
    memset(&info, 0, sizeof info);
    info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    return vkCreateFence(device, &info, NULL, fence);
}

/* ---- Commands ---- */

VkResult vku_begin(VkCommandBuffer cmd)
{
    VkCommandBufferBeginInfo begin;
    memset(&begin, 0, sizeof begin);
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    return vkBeginCommandBuffer(cmd, &begin);
}

VkResult vku_submit(VkQueue queue, VkCommandBuffer cmd, VkFence fence)
{
    VkSubmitInfo submit;
    memset(&submit, 0, sizeof submit);
    submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    return vkQueueSubmit(queue, 1, &submit, fence);
}

VkResult vku_wait_reset(VkDevice device, VkFence fence, uint64_t timeout_ns)
{
    VkResult r = vkWaitForFences(device, 1, &fence, VK_TRUE, timeout_ns);
    if (r != VK_SUCCESS) return r;
    return vkResetFences(device, 1, &fence);
}

VkResult vku_submit_and_wait(VkDevice device, VkQueue queue, VkCommandBuffer cmd, VkFence fence, uint64_t timeout_ns)
{
    VkResult r = vkEndCommandBuffer(cmd);
    if (r != VK_SUCCESS) return r;
    if ((r = vku_submit(queue, cmd, fence)) != VK_SUCCESS) return r;
    return vku_wait_reset(device, fence, timeout_ns);
}

void vku_image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                       VkImageLayout to, VkAccessFlags src_access, VkAccessFlags dst_access,
                       VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage)
{
    VkImageMemoryBarrier b;
    memset(&b, 0, sizeof b);
    b.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange.aspectMask = aspect;
    b.subresourceRange.levelCount = 1;
    b.subresourceRange.layerCount = 1;
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, NULL, 0, NULL, 1, &b);
}

static VkBufferImageCopy whole_image(VkImageAspectFlags aspect, uint32_t w, uint32_t h, VkDeviceSize offset)
{
    VkBufferImageCopy region;
    memset(&region, 0, sizeof region);
    region.bufferOffset = offset;
    region.imageSubresource.aspectMask = aspect;
    region.imageSubresource.layerCount = 1;
    region.imageExtent.width = w;
    region.imageExtent.height = h;
    region.imageExtent.depth = 1;
    return region;
}

void vku_copy_to_image(VkCommandBuffer cmd, VkBuffer src, VkDeviceSize offset, VkImage dst, VkImageAspectFlags aspect,
                       uint32_t w, uint32_t h)
{
    VkBufferImageCopy region = whole_image(aspect, w, h, offset);
    vkCmdCopyBufferToImage(cmd, src, dst, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
}

void vku_copy_from_image(VkCommandBuffer cmd, VkImage src, VkImageAspectFlags aspect, uint32_t w, uint32_t h, VkBuffer dst)
{
    VkBufferImageCopy region = whole_image(aspect, w, h, 0);
    vkCmdCopyImageToBuffer(cmd, src, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst, 1, &region);
}

void vku_host_read_barrier(VkCommandBuffer cmd, VkBuffer buffer)
{
    VkBufferMemoryBarrier to_host;
    memset(&to_host, 0, sizeof to_host);
    to_host.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
    to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    to_host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_host.buffer = buffer;
    to_host.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, NULL, 1, &to_host, 0, NULL);
}
