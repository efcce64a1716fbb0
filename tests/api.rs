//! Entry points and their codes that the other tests do not cover, on the embedded device.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::engine;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, SceneKind};
use std::sync::Mutex;

type Rc = AO_RETURN_CODE;

#[test]
fn change_low_resolution_and_timings() {
    let (_g, mut r) = engine::validated_runner();
    let mut t = AO_TIMINGS::default();
    assert_eq!(AO_GetTimings(&r.desc, &mut t), Rc::AO_RETURN_CODE_NOT_READY, "no frame yet");
    assert_eq!(AO_GetTimings(&r.desc, std::ptr::null_mut()), Rc::AO_RETURN_CODE_INVALID_POINTER);
    let scene = scenes::render(SceneKind::Corner, 96, 64);
    let (ao, timings) = r.run(&scene, &RunConfig::new(8, None)).expect("render");
    assert!(ao.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    assert!(timings.m_AoPassMs > 0.0 && timings.m_TotalMs >= timings.m_AoPassMs, "{timings:?}");
    // AO_ChangeLowResolution re-creates layers 1 and 2 only: layer 0's images and pipeline
    // keep their handles.
    let ctx = |r: &HostRunner| unsafe { &*(r.desc.m_pOpaque as *const amd_ao::context::Context) };
    let images0 = ctx(&r).layer_images(0).expect("layer 0");
    let pipeline0 = ctx(&r).ao_pipeline(0).expect("layer 0 pipeline");
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_SUCCESS, "nothing to change");
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_4 as i32;
    r.desc.m_MultiResLayerScale[1] = 0.5;
    r.desc.m_SampleCount[1] = AO_SAMPLE_COUNT::AO_SAMPLE_COUNT_HIGH as u32;
    r.desc.m_TapType[1] = AO_TAP_TYPE::AO_TAP_TYPE_RANDOM_CB as u32;
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&r).layer_images(0), Some(images0), "layer 0's images survive");
    assert_eq!(ctx(&r).ao_pipeline(0), Some(pipeline0), "layer 0's pipeline survives");
    let images1 = ctx(&r).layer_images(1).expect("layer 1 built");
    r.desc.m_MultiResLayerScale[1] = 0.25;
    r.desc.m_BilateralBlurRadius[1] = AO_BILATERAL_BLUR_RADIUS::AO_BILATERAL_BLUR_RADIUS_4 as i32;
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&r).layer_images(0), Some(images0), "layer 0's images survive again");
    assert_eq!(ctx(&r).ao_pipeline(0), Some(pipeline0));
    assert_ne!(ctx(&r).layer_images(1), Some(images1), "layer 1 re-created at its new scale");
    // The frame renders with the new layers, without a Resize in between.
    let mut out = vec![0.0f32; 96 * 64];
    assert_eq!(AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), std::ptr::null(), out.as_mut_ptr()), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&r).layer_images(0), Some(images0), "no Resize happened");
    assert!(out.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    // Layer 0 and the size belong to AO_Resize.
    r.desc.m_SampleCount[0] = AO_SAMPLE_COUNT::AO_SAMPLE_COUNT_ULTRA as u32;
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    r.desc.m_SampleCount[0] = AO_SAMPLE_COUNT::AO_SAMPLE_COUNT_LOW as u32;
    r.desc.m_RejectRadius[0] = f32::NAN;
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert_eq!(AO_ChangeLowResolution(std::ptr::null()), Rc::AO_RETURN_CODE_INVALID_POINTER);
    r.desc.m_RejectRadius[0] = 0.8;
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    assert_eq!(AO_ChangeLowResolution(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&r).layer_images(1), None, "layer 1 off: its images are gone");
    assert_eq!(ctx(&r).layer_images(0), Some(images0));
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

/// AO_Resize with an unchanged desc re-creates nothing; a layer or a blur that is off builds no
/// pipeline and no image; switching them on and off again adds and removes exactly theirs.
#[test]
fn resize_builds_only_what_the_desc_needs() {
    let (_g, mut r, _scene) = engine::rendered(SceneKind::Room, 96, 64, 16);
    let ctx = |r: &mut HostRunner| unsafe { &mut *(r.desc.m_pOpaque as *mut amd_ao::context::Context) };
    // One fused layer: its classification and AO pipelines and the host path's two output
    // pipelines (full-screen, and the tiled one a single fused layer uses), nothing else.
    assert_eq!(ctx(&mut r).pipeline_count(), 4);
    assert_eq!(ctx(&mut r).layer_images(1), None);
    let images = ctx(&mut r).layer_images(0);
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&mut r).layer_images(0), images, "an unchanged Resize keeps the images");
    assert_eq!(ctx(&mut r).pipeline_count(), 4, "and builds no pipeline");
    assert_eq!(ctx(&mut r).plan().map(|p| p.dispatch_count()), Some(2));
    // Layer 1 de-interleaved 2x2 at scale 1 with blur 4 (radii differ: per layer): the AO over
    // the slices (reading the engine's depth: no pre-process pass) and two blur directions
    // more, the tiled output pipeline gone (two layers are combined); layer 0 keeps its images.
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_2 as i32;
    r.desc.m_MultiResLayerScale[1] = 1.0;
    r.desc.m_BilateralBlurRadius[1] = AO_BILATERAL_BLUR_RADIUS::AO_BILATERAL_BLUR_RADIUS_4 as i32;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&mut r).layer_images(0), images);
    assert_eq!(ctx(&mut r).pipeline_count(), 3 + 2 + 4 + 1, "classification and slices, blur flags, list, H+V, combine");
    assert_eq!(ctx(&mut r).plan().map(|p| p.dispatch_count()), Some(2 + 2 + 4 + 1));
    // At scale 0.5 the pre-process pass and the upsample join in.
    r.desc.m_MultiResLayerScale[1] = 0.5;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&mut r).pipeline_count(), 3 + 4 + 4 + 1, "pre-process, classification, slices, upsample, blur flags, list, H+V, combine");
    assert_eq!(ctx(&mut r).plan().map(|p| p.dispatch_count()), Some(2 + 4 + 4 + 1));
    // Off again: back to what one layer needs, the tiled output included.
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(ctx(&mut r).pipeline_count(), 4);
    assert_eq!(ctx(&mut r).layer_images(1), None);
    assert_eq!(ctx(&mut r).layer_images(0), images);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

#[test]
fn failed_initialize_leaves_the_desc_unchanged_and_release_is_harmless() {
    let _g = engine::gpu_lock();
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

/// AO_GetMemoryUsage counts every allocation: a layer's images and tile list come and go
/// with it, exactly.
#[test]
fn memory_usage_follows_the_layers() {
    let (_g, mut r, _scene) = engine::rendered(SceneKind::Room, 96, 64, 8);
    let usage = |r: &HostRunner| {
        let mut b = 0u64;
        assert_eq!(AO_GetMemoryUsage(&r.desc, &mut b), Rc::AO_RETURN_CODE_SUCCESS);
        b
    };
    let one = usage(&r);
    // One R8 96x64 image, its tile list, and the host path's images and staging buffers.
    assert!(one >= 96 * 64 * (1 + 4 + 4) && one < 64 << 20, "{one} bytes for one small layer");
    // Layer 1: 4x4 de-interleaved at scale 0.5: slices (16 x 12x8 R16F), the scaled and the full
    // R8 image, its tile list, and the combine image.
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_4 as i32;
    r.desc.m_MultiResLayerScale[1] = 0.5;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    let two = usage(&r);
    assert!(two >= one + 16 * 12 * 8 * 2 + 48 * 32 + 96 * 64 * 2, "{one} -> {two} bytes");
    r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(usage(&r), one, "turning the layer off frees exactly what it took");
    assert_eq!(AO_GetMemoryUsage(&r.desc, std::ptr::null_mut()), Rc::AO_RETURN_CODE_INVALID_POINTER);
    assert_eq!(AO_GetMemoryUsage(std::ptr::null(), std::ptr::null_mut()), Rc::AO_RETURN_CODE_INVALID_POINTER);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn collect(line: *const std::ffi::c_char, _user: *mut std::ffi::c_void) {
    // SAFETY: the library passes a NUL-terminated line valid for the call.
    let line = unsafe { std::ffi::CStr::from_ptr(line) }.to_string_lossy().into_owned();
    LOG.lock().unwrap_or_else(|e| e.into_inner()).push(line);
}

/// A frame whose plan lacks a pipeline is an error with a code and a log line (even without
/// verbose logging), never a silent frame of 1.
#[test]
fn a_missing_pipeline_is_an_error_not_a_frame_of_one() {
    let (_g, mut r, scene) = engine::rendered(SceneKind::Corner, 96, 64, 16);
    r.desc.m_EnableVerboseLogging = false;
    // SAFETY: m_pOpaque is the live context; this thread alone uses it.
    unsafe { &mut *(r.desc.m_pOpaque as *mut amd_ao::context::Context) }.drop_compute_pipelines();
    LOG.lock().unwrap_or_else(|e| e.into_inner()).clear();
    assert_eq!(AO_SetLogCallback(Some(collect), std::ptr::null_mut()), Rc::AO_RETURN_CODE_SUCCESS);
    let mut out = vec![f32::NAN; scene.depth.len()];
    let rc = AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), std::ptr::null(), out.as_mut_ptr());
    assert_eq!(AO_SetLogCallback(None, std::ptr::null_mut()), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(rc, Rc::AO_RETURN_CODE_FAIL, "the frame without its pipelines");
    let log = LOG.lock().unwrap_or_else(|e| e.into_inner()).clone();
    assert!(log.iter().any(|l| l.contains("no pipeline")), "no log line: {log:?}");
    assert!(out.iter().all(|v| v.is_nan()), "nothing was written to the output");
}

/// Every entry point that takes a desc, with the code it gives a desc holding no live context
/// (AO_Release: SUCCESS, it has nothing to free).
fn codes_without_a_live_context(d: &mut AO_DESC) -> Vec<(&'static str, Rc)> {
    let (mut t, mut bytes, mut name) = (unsafe { std::mem::zeroed::<AO_TIMINGS>() }, 0u64, [0 as std::ffi::c_char; 64]);
    let (depth, mut out) = ([0.5f32; 64], [0f32; 64]);
    vec![
        ("AO_Resize", AO_Resize(d)),
        ("AO_Render", AO_Render(d)),
        ("AO_RenderHostMemory", AO_RenderHostMemory(d, depth.as_ptr(), std::ptr::null(), out.as_mut_ptr())),
        ("AO_ChangeLowResolution", AO_ChangeLowResolution(d)),
        ("AO_GetTimings", AO_GetTimings(d, &mut t)),
        ("AO_GetMemoryUsage", AO_GetMemoryUsage(d, &mut bytes)),
        ("AO_GetDeviceName", AO_GetDeviceName(d, name.as_mut_ptr(), name.len() as u32)),
        ("AO_Release", AO_Release(d)),
    ]
}

/// m_pOpaque is looked up among the live contexts, never trusted: uninitialised memory is a new
/// desc to AO_GetDefaultDesc, a released desc and a copy made before the release get
/// NOT_INITIALIZED from every call, and only a live desc is refused by AO_GetDefaultDesc.
#[test]
fn m_popaque_is_checked_against_the_live_contexts() {
    let _g = engine::gpu_lock();
    let mut d = std::mem::MaybeUninit::<AO_DESC>::uninit();
    // SAFETY: what a C caller's uninitialised stack desc looks like: bytes, never read as a desc.
    unsafe { std::ptr::write_bytes(d.as_mut_ptr(), 0xAB, 1) };
    assert_eq!(AO_GetDefaultDesc(d.as_mut_ptr()), Rc::AO_RETURN_CODE_SUCCESS, "garbage desc");
    // SAFETY: AO_GetDefaultDesc wrote the whole desc.
    let mut d = unsafe { d.assume_init() };
    assert!(d.m_pOpaque.is_null() && d.m_pDevice == ash::vk::Device::null());
    assert_eq!(AO_Initialize(&mut d), Rc::AO_RETURN_CODE_SUCCESS);
    d.m_RtvOutputFormat = ash::vk::Format::UNDEFINED;
    d.m_SrvSize = AO_UINT2 { x: 8, y: 8 };
    assert_eq!(AO_Resize(&d), Rc::AO_RETURN_CODE_SUCCESS);
    let (depth, mut out) = ([0.5f32; 64], [-1f32; 64]);
    assert_eq!(AO_RenderHostMemory(&d, depth.as_ptr(), std::ptr::null(), out.as_mut_ptr()), Rc::AO_RETURN_CODE_SUCCESS);
    assert!(out.iter().all(|v| (0.0..=1.0).contains(v)), "AO written: {out:?}");

    // A live desc: refused, and nothing written.
    let before = d.m_RejectRadius;
    d.m_RejectRadius[0] = 123.0;
    assert_eq!(AO_GetDefaultDesc(&mut d), Rc::AO_RETURN_CODE_ALREADY_INITIALIZED);
    assert_eq!(d.m_RejectRadius[0], 123.0, "a live desc is not overwritten");
    assert!(!d.m_pOpaque.is_null() && d.m_pDevice != ash::vk::Device::null());
    d.m_RejectRadius = before;

    // SAFETY: a bitwise copy, as a C caller's struct assignment makes; it is only handed to the
    // library, which must refuse it once the original is released.
    let mut copy: AO_DESC = unsafe { std::ptr::read(&d) };
    assert_eq!(AO_Release(&mut d), Rc::AO_RETURN_CODE_SUCCESS);
    let stale = copy.m_pOpaque;
    for (which, desc) in [("released desc", &mut d), ("copy of a released desc", &mut copy)] {
        // The released desc has NULL, the copy the freed pointer: both are not live.
        for (call, rc) in codes_without_a_live_context(desc) {
            let want = if call == "AO_Release" { Rc::AO_RETURN_CODE_SUCCESS } else { Rc::AO_RETURN_CODE_NOT_INITIALIZED };
            assert_eq!(rc, want, "{call} on a {which}");
        }
        assert!(desc.m_pOpaque.is_null(), "AO_Release clears m_pOpaque of a {which}");
    }
    // The stale pointer again, with every call after AO_Release put back each time.
    copy.m_pOpaque = stale;
    copy.m_EnableVerboseLogging = true;
    for (call, rc) in codes_without_a_live_context(&mut copy) {
        let want = if call == "AO_Release" { Rc::AO_RETURN_CODE_SUCCESS } else { Rc::AO_RETURN_CODE_NOT_INITIALIZED };
        assert_eq!(rc, want, "{call} on a stale pointer");
    }
    // A released copy is new to AO_Initialize and AO_GetDefaultDesc.
    copy.m_pOpaque = stale;
    assert_eq!(AO_GetDefaultDesc(&mut copy), Rc::AO_RETURN_CODE_SUCCESS, "a released copy is new");
    assert!(copy.m_pOpaque.is_null());
    copy.m_pOpaque = stale;
    copy.m_pInstance = ash::vk::Instance::null();
    copy.m_pPhysicalDevice = ash::vk::PhysicalDevice::null();
    copy.m_pDevice = ash::vk::Device::null();
    assert_eq!(AO_Initialize(&mut copy), Rc::AO_RETURN_CODE_SUCCESS, "a stale m_pOpaque is treated as NULL");
    assert_eq!(AO_Release(&mut copy), Rc::AO_RETURN_CODE_SUCCESS);
}
