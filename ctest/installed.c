/*
 * The installed library, as a program built against it sees it: `make check-install` installs
 * amd_ao into a scratch prefix, builds this file with nothing but
 * `pkg-config --cflags --libs amd_ao`, and runs it with LD_LIBRARY_PATH (no rpath).
 *
 * Checks: AO_GetVersion and the header's AO_VERSION_* equal the version the .pc file carries
 * (AO_EXPECT_VERSION, given with -D); on the embedded device, a wall facing the camera with sky
 * above it gives AO >= 254/255 on the wall and exactly 1 on the sky; zero validation messages
 * (AMD_AO_VALIDATION=1 is set here unless given); AO_Release.
 *
 * Output: one line per check, then `N passed, N failed`; non-zero exit status on any failure.
 */
#define _POSIX_C_SOURCE 200112L /* setenv */

#include <AMD_AO.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef AO_EXPECT_VERSION
#error "build with -DAO_EXPECT_VERSION=\"major.minor.patch\" (the .pc file's version)"
#endif

#define W 48
#define H 32
#define SKY_ROWS 10

static unsigned g_passed, g_failed;

static int check(int ok, const char *name, const char *detail)
{
    printf(ok ? "ok   %s\n" : "FAIL %s: %s\n", name, detail);
    if (ok)
        g_passed++;
    else
        g_failed++;
    return ok;
}

static int check_code(const char *name, AO_RETURN_CODE code)
{
    return check(code == AO_RETURN_CODE_SUCCESS, name, AO_GetReturnCodeString((uint32_t)code));
}

int main(void)
{
    static float depth[W * H], ao[W * H];
    uint32_t major = 0, minor = 0, patch = 0;
    char version[48], detail[160];
    AO_DESC d;
    int i;

    if (!getenv("AMD_AO_VALIDATION")) setenv("AMD_AO_VALIDATION", "1", 1);

    if (check_code("AO_GetVersion", AO_GetVersion(&major, &minor, &patch))) {
        snprintf(version, sizeof version, "%u.%u.%u", major, minor, patch);
        snprintf(detail, sizeof detail, "library %s, amd_ao.pc %s", version, AO_EXPECT_VERSION);
        check(strcmp(version, AO_EXPECT_VERSION) == 0, "AO_GetVersion == the version in amd_ao.pc", detail);
    }
    snprintf(version, sizeof version, "%u.%u.%u", (unsigned)AO_VERSION_MAJOR, (unsigned)AO_VERSION_MINOR,
             (unsigned)AO_VERSION_PATCH);
    snprintf(detail, sizeof detail, "header %s, amd_ao.pc %s", version, AO_EXPECT_VERSION);
    check(strcmp(version, AO_EXPECT_VERSION) == 0, "the installed header's AO_VERSION_* == amd_ao.pc", detail);

    memset(&d, 0, sizeof d);
    check_code("AO_GetDefaultDesc", AO_GetDefaultDesc(&d));
    d.m_pDevice = NULL;
    d.m_RtvOutputFormat = VK_FORMAT_UNDEFINED;
    d.m_SrvSize.x = W;
    d.m_SrvSize.y = H;
    d.m_Camera.m_Aspect = (float)W / (float)H;
    if (!check_code("AO_Initialize (embedded device)", AO_Initialize(&d))) {
        printf("%u passed, %u failed\n", g_passed, g_failed);
        return 1;
    }
    {
        /* A wall at view z 5 (hardware depth q (1 - n / z)), sky (depth 1) in the top rows. */
        const double n = d.m_Camera.m_NearPlane, f = d.m_Camera.m_FarPlane, q = f / (f - n);
        const float wall = (float)(q * (1.0 - n / 5.0));
        for (i = 0; i < W * H; i++) depth[i] = i < SKY_ROWS * W ? 1.0f : wall;
    }
    if (check_code("AO_Resize", AO_Resize(&d)) &&
        check_code("AO_RenderHostMemory", AO_RenderHostMemory(&d, depth, NULL, ao))) {
        int sky_bad = 0, wall_bad = 0;
        float wall_min = 1.0f;
        for (i = 0; i < W * H; i++) {
            if (i < SKY_ROWS * W) {
                if (ao[i] != 1.0f) sky_bad++;
            } else {
                if (!(ao[i] >= 254.0f / 255.0f)) wall_bad++;
                if (ao[i] < wall_min) wall_min = ao[i];
            }
        }
        snprintf(detail, sizeof detail, "%d of %d sky pixels are not 1", sky_bad, SKY_ROWS * W);
        check(sky_bad == 0, "sky (depth 1) is exactly 1", detail);
        snprintf(detail, sizeof detail, "%d of %d wall pixels below 254/255 (min %.5f)", wall_bad, (H - SKY_ROWS) * W,
                 (double)wall_min);
        check(wall_bad == 0, "a flat wall facing the camera is >= 254/255", detail);
    }
    check_code("AO_Release", AO_Release(&d));
    check(d.m_pOpaque == NULL && d.m_pDevice == NULL, "AO_Release clears the context and the embedded device",
          "a handle is left");
    if (strcmp(getenv("AMD_AO_VALIDATION"), "1") == 0) {
        snprintf(detail, sizeof detail, "%u message(s)", AO_GetValidationMessageCount());
        check(AO_GetValidationMessageCount() == 0, "zero validation messages", detail);
    }
    printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
