// The "MINIMUM AMOUNT OF CODE FOR INITIAL INTEGRATION" slide of AMD's HDAO presentation
// (docs/hdao-presentation.txt), compiled against AMD_AO.h as C++17.
//
// The three blocks of the slide are below, statement for statement, inside the DXUT-style
// callbacks they come from. What the slide takes from its D3D11 engine (pd3dDevice,
// DXUTGetD3D11Device(), the back-buffer desc, g_ViewerCamera, g_AppDepth._srv, the HUD check box,
// g_AOResult._rtv, pd3dContext, the GPU timer) is stood in for by the small engine below, whose
// handles are Vulkan ones: a VkDevice, a VkCommandBuffer, VkImageViews.
//
// `make slide` compiles and links this file; `make run` (and `make run-slide`) also runs it: with
// no engine device (pd3dDevice = VK_NULL_HANDLE) AO_Initialize creates the embedded device,
// Resize builds the pipelines, and AO_Render is expected to refuse the frame (this stand-in
// engine has no command buffer or images), which is what the exit status checks.

#include "AMD_AO.h"

#include <cstdint>
#include <cstdio>
#include <cwchar>

namespace {

// ---- The engine the slide integrates into (stand-ins) ----------------------------------------

struct ViewerCamera {
    float fov = 0.78539816f;  // pi/4
    float aspect = 16.0f / 9.0f;
    float nearClip = 0.1f;
    float farClip = 1000.0f;
    float GetFOV() const { return fov; }
    float GetAspect() const { return aspect; }
    float GetNearClip() const { return nearClip; }
    float GetFarClip() const { return farClip; }
};

struct BackBufferSurfaceDesc {
    uint32_t Width;
    uint32_t Height;
};

// An engine texture with its shader-resource and render-target views (Vulkan image views).
struct Texture {
    VkImageView _srv;
    VkImageView _rtv;
};

struct CheckBox {
    bool checked;
    bool GetChecked() const { return checked; }
};

struct Gui {
    CheckBox aoEnableNormals;
    CheckBox *GetCheckBox(int) { return &aoEnableNormals; }
};

struct Hud {
    Gui m_GUI;
};

enum { IDC_CHECKBOX_AO_ENABLE_NORMALS = 1 };

ViewerCamera g_ViewerCamera;
BackBufferSurfaceDesc g_BackBuffer = {320, 180};
Texture g_AppDepth = {VK_NULL_HANDLE, VK_NULL_HANDLE};
Texture g_AppNormal = {VK_NULL_HANDLE, VK_NULL_HANDLE};
Texture g_AOResult = {VK_NULL_HANDLE, VK_NULL_HANDLE};
Hud g_HUD = {{{false}}};

// The engine's device and its current command buffer.
VkDevice g_EngineDevice = VK_NULL_HANDLE;
VkCommandBuffer g_EngineCommandBuffer = VK_NULL_HANDLE;

VkDevice DXUTGetD3D11Device() { return g_EngineDevice; }
VkCommandBuffer DXUTGetD3D11DeviceContext() { return g_EngineCommandBuffer; }
const BackBufferSurfaceDesc *DXUTGetDXGIBackBufferSurfaceDesc() { return &g_BackBuffer; }

int g_TimerDepth = 0;
void TIMER_Begin(int, const wchar_t *) { ++g_TimerDepth; }
void TIMER_End() { --g_TimerDepth; }

}  // namespace

// ---- The slide ---------------------------------------------------------------------------------

AMD::AO_Desc g_AO_DESC;

static void OnCreateDevice(VkDevice pd3dDevice)
{
    g_AO_DESC.m_pDevice = pd3dDevice;
    g_AO_DESC.m_pDeviceContext = NULL;
    AO_Initialize(g_AO_DESC);
}

static void OnResizedSwapChain(const BackBufferSurfaceDesc *pBackBufferSurfaceDesc)
{
    g_AO_DESC.m_pDevice = DXUTGetD3D11Device();
    g_AO_DESC.m_pDeviceContext = DXUTGetD3D11DeviceContext();
    g_AO_DESC.m_SrvSize.x = (float)pBackBufferSurfaceDesc->Width;
    g_AO_DESC.m_SrvSize.y = (float)pBackBufferSurfaceDesc->Height;

    g_AO_DESC.m_Camera.m_Fov = g_ViewerCamera.GetFOV();
    g_AO_DESC.m_Camera.m_Aspect = g_ViewerCamera.GetAspect();
    g_AO_DESC.m_Camera.m_NearPlane = g_ViewerCamera.GetNearClip();
    g_AO_DESC.m_Camera.m_FarPlane = g_ViewerCamera.GetFarClip();

    AO_Resize(g_AO_DESC);
}

static void OnFrameRender(VkCommandBuffer pd3dContext)
{
    TIMER_Begin(0, L"AMD_AO");
    {
        g_AO_DESC.m_Camera.m_Fov = g_ViewerCamera.GetFOV();
        g_AO_DESC.m_Camera.m_Aspect = g_ViewerCamera.GetAspect();
        g_AO_DESC.m_Camera.m_NearPlane = g_ViewerCamera.GetNearClip();
        g_AO_DESC.m_Camera.m_FarPlane = g_ViewerCamera.GetFarClip();

        g_AO_DESC.m_SrvSize.x = (float)DXUTGetDXGIBackBufferSurfaceDesc()->Width;
        g_AO_DESC.m_SrvSize.y = (float)DXUTGetDXGIBackBufferSurfaceDesc()->Height;

        g_AO_DESC.m_EnableVerboseLogging = false;
        g_AO_DESC.m_pSrvDepth = g_AppDepth._srv;

        if (g_HUD.m_GUI.GetCheckBox(IDC_CHECKBOX_AO_ENABLE_NORMALS)->GetChecked())
        {
            g_AO_DESC.m_pSrvNormal = g_AppNormal._srv;
            g_AO_DESC.m_NormalOption = AMD::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV;
        }
        else
        {
            g_AO_DESC.m_pSrvNormal = NULL;
            g_AO_DESC.m_NormalOption = AMD::AO_NORMAL_OPTION_NONE;
        }

        g_AO_DESC.m_pRtvOutputAO = g_AOResult._rtv;
        g_AO_DESC.m_pDeviceContext = pd3dContext;
        g_AO_DESC.m_OutputChannelsFlag = 8|4|2|1;
        AO_Render(g_AO_DESC);

        g_AO_DESC.m_EnableCapture = false;
    }
    TIMER_End();
}

// ---- Running it (make run-slide) -------------------------------------------------------------------

static int expect(const char *what, AO_RETURN_CODE got, AO_RETURN_CODE want)
{
    if (got == want) {
        std::printf("ok   %s\n", what);
        return 0;
    }
    std::printf("FAIL %s: %s, expected %s\n", what, AO_GetReturnCodeString(got), AO_GetReturnCodeString(want));
    return 1;
}

int main()
{
    int failed = 0;

    // No engine device: the library creates the embedded one and writes its handles.
    OnCreateDevice(VK_NULL_HANDLE);
    if (g_AO_DESC.m_pOpaque == NULL || g_AO_DESC.m_pDevice == VK_NULL_HANDLE) {
        std::printf("FAIL slide AO_Initialize: no context or no embedded device\n");
        std::printf("slide: 0 passed, 1 failed\n");
        return 1;
    }
    std::printf("ok   slide AO_Initialize (embedded device)\n");
    g_EngineDevice = g_AO_DESC.m_pDevice;  // the stand-in engine adopts the embedded device

    OnResizedSwapChain(DXUTGetDXGIBackBufferSurfaceDesc());
    // Resize is idempotent: a second call reports the first one's outcome.
    failed += expect("slide AO_Resize", AO_Resize(g_AO_DESC), AO_RETURN_CODE_SUCCESS);

    // The stand-in engine records no frame: AO_Render refuses it without recording.
    OnFrameRender(DXUTGetD3D11DeviceContext());
    failed += expect("slide AO_Render without a command buffer", AO_Render(g_AO_DESC),
                     AO_RETURN_CODE_INVALID_DEVICE_CONTEXT);
    g_HUD.m_GUI.aoEnableNormals.checked = true;
    OnFrameRender(DXUTGetD3D11DeviceContext());
    failed += expect("slide AO_Render with normals, without a command buffer", AO_Render(g_AO_DESC),
                     AO_RETURN_CODE_INVALID_DEVICE_CONTEXT);
    if (g_TimerDepth == 0) {
        std::printf("ok   slide TIMER_Begin/TIMER_End balanced\n");
    } else {
        std::printf("FAIL slide TIMER_Begin/TIMER_End balanced: depth %d\n", g_TimerDepth);
        ++failed;
    }

    failed += expect("slide AO_Release", AO_Release(g_AO_DESC), AO_RETURN_CODE_SUCCESS);
    const int total = 6;
    std::printf("slide: %d passed, %d failed\n", total - failed, failed);
    return failed == 0 ? 0 : 1;
}
