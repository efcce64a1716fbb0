/*
 * LD_PRELOAD helper of `make asan`: opens the libraries named in AO_ASAN_KEEP_LOADED (':'
 * separated: the Vulkan driver and the validation layer) with RTLD_NODELETE, so that they stay
 * mapped after the Vulkan loader dlcloses them at vkDestroyInstance. LeakSanitizer symbolises
 * the leak stacks at exit; without this, frames in those libraries read "<unknown module>" and
 * neither a suppression nor a reader can tell whose leak it is. RTLD_LOCAL: nothing is
 * interposed, the loader later opens the same copies.
 */
#define _POSIX_C_SOURCE 200112L

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

__attribute__((constructor)) static void keep_loaded(void)
{
    const char *list = getenv("AO_ASAN_KEEP_LOADED");
    char name[512];
    while (list && *list) {
        size_t n = strcspn(list, ":");
        if (n > 0 && n < sizeof name) {
            memcpy(name, list, n);
            name[n] = '\0';
            if (!dlopen(name, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE))
                fprintf(stderr, "asan_keep: cannot open %s: %s\n", name, dlerror());
        }
        list += n;
        if (*list == ':') list++;
    }
}
