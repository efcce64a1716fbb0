/* See vkutil.h. */
#include "vkutil.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

unsigned vku_passed, vku_failed, vku_validation_messages;

static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                 VkDebugUtilsMessageTypeFlagsEXT types,
                                                 const VkDebugUtilsMessengerCallbackDataEXT *data, void *user)
{
    (void)user;
    vku_validation_messages++;
    printf("VALIDATION %s (types 0x%x): %s\n",
           (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning", (unsigned)types,
           data && data->pMessage ? data->pMessage : "(no message)");
    fflush(stdout);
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

void vku_report(int ok, const char *name, const char *fmt, ...)
{
    if (ok) {
        printf("ok   %s\n", name);
        vku_passed++;
    } else {
        va_list ap;
        printf("FAIL %s: ", name);
        va_start(ap, fmt);
        vprintf(fmt, ap);
        va_end(ap);
        printf("\n");
        vku_failed++;
    }
    fflush(stdout);
}

const char *vku_code_name(AO_RETURN_CODE c) { return AO_GetReturnCodeString((uint32_t)c); }

int vku_expect_code(const char *name, AO_RETURN_CODE got, AO_RETURN_CODE want)
{
    vku_report(got == want, name, "got %s (%u), expected %s", vku_code_name(got), (unsigned)got, vku_code_name(want));
    return got == want;
}

void vku_summary(void) { printf("%u passed, %u failed\n", vku_passed, vku_failed); }

void vku_fatal(const char *program, const char *what, VkResult r)
{
    printf("FAIL %s setup: %s returned %d\n", program, what, (int)r);
    vku_failed++;
    vku_summary();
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
