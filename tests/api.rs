//! Entry points and their codes that the other tests do not cover, on the embedded device.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, SceneKind};
use std::sync::Mutex;

static GPU: Mutex<()> = Mutex::new(());
type Rc = AO_RETURN_CODE;

#[test]
fn change_low_resolution_and_timings() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = HostRunner::new(true).expect("init");
    let mut t = AO_TIMINGS::default();
    assert_eq!(AO_GetTimings(&r.desc, &mut t), Rc::AO_RETURN_CODE_NOT_READY, "no frame yet");
    assert_eq!(AO_GetTimings(&r.desc, std::ptr::null_mut()), Rc::AO_RETURN_CODE_INVALID_POINTER);
    let scene = scenes::render(SceneKind::Corner, 96, 64);
    let (ao, timings) = r.run(&scene, &RunConfig::new(8, None)).expect("render");
    assert!(ao.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    assert!(timings.m_AoPassMs > 0.0 && timings.m_TotalMs >= timings.m_AoPassMs, "{timings:?}");
    // Layers 1 and 2 are off: nothing to change, but the desc is validated.
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_2 as i32;
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_NOT_IMPLEMENTED);
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    r.desc.m_RejectRadius[0] = f32::NAN;
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert_eq!(AO_ChangeLowResolution(std::ptr::null()), Rc::AO_RETURN_CODE_INVALID_POINTER);
    // The host path refuses a NULL buffer and a wrongly given normal pointer.
    r.desc.m_RejectRadius[0] = 0.8;
    let mut out = vec![0.0f32; 96 * 64];
    assert_eq!(
        AO_RenderHostMemory(&r.desc, std::ptr::null(), std::ptr::null(), out.as_mut_ptr()),
        Rc::AO_RETURN_CODE_INVALID_POINTER
    );
    r.desc.m_NormalOption = AO_NORMAL_OPTION::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV as u32;
    assert_eq!(
        AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), std::ptr::null(), out.as_mut_ptr()),
        Rc::AO_RETURN_CODE_INVALID_POINTER
    );
    let mut name = [0 as std::os::raw::c_char; 8];
    assert_eq!(AO_GetDeviceName(&r.desc, name.as_mut_ptr(), 8), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(name[7], 0, "truncated and terminated");
    assert_eq!(AO_GetDeviceName(&r.desc, name.as_mut_ptr(), 0), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

#[test]
fn failed_initialize_leaves_the_desc_unchanged_and_release_is_harmless() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut d: AO_DESC = unsafe { std::mem::zeroed() };
    assert_eq!(AO_GetDefaultDesc(&mut d), Rc::AO_RETURN_CODE_SUCCESS);
    std::env::set_var("AMD_AO_DEVICE", "no-such-device");
    let rc = AO_Initialize(&mut d);
    std::env::remove_var("AMD_AO_DEVICE");
    assert_eq!(rc, Rc::AO_RETURN_CODE_INVALID_DEVICE);
    assert!(d.m_pOpaque.is_null() && d.m_pDevice == ash::vk::Device::null(), "desc unchanged");
    assert_eq!(AO_Release(&mut d), Rc::AO_RETURN_CODE_SUCCESS, "release of an uninitialised desc");
    assert_eq!(AO_Release(std::ptr::null_mut()), Rc::AO_RETURN_CODE_INVALID_POINTER);
    assert_eq!(AO_Resize(&d), Rc::AO_RETURN_CODE_NOT_INITIALIZED);
    assert_eq!(AO_Render(&d), Rc::AO_RETURN_CODE_NOT_INITIALIZED);
    // Initialize, Release, Initialize again on the same desc.
    for _ in 0..2 {
        assert_eq!(AO_Initialize(&mut d), Rc::AO_RETURN_CODE_SUCCESS);
        assert!(!d.m_pOpaque.is_null() && d.m_pDevice != ash::vk::Device::null());
        assert_eq!(AO_Initialize(&mut d), Rc::AO_RETURN_CODE_ALREADY_INITIALIZED);
        assert_eq!(AO_Release(&mut d), Rc::AO_RETURN_CODE_SUCCESS);
        assert!(d.m_pOpaque.is_null() && d.m_pDevice == ash::vk::Device::null(), "release clears");
    }
    let (mut a, mut b, mut c) = (0, 0, 0);
    assert_eq!(AO_GetVersion(&mut a, &mut b, &mut c), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!((a, b, c), (AO_VERSION_MAJOR, AO_VERSION_MINOR, AO_VERSION_PATCH));
    let s = unsafe { std::ffi::CStr::from_ptr(AO_GetReturnCodeString(15)) };
    assert_eq!(s.to_str(), Ok("AO_RETURN_CODE_RESIZE_REQUIRED"));
}
