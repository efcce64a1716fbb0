//! The embedded device shared by every host-path context of the process (threads included),
//! the device requirements, the size checks, 3-float host normals, and messages in words.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::hdao::NormalDecode;
use amd_ao::testkit::engine::gpu_lock;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use amd_ao::vk::device::{embedded_users, pretend_missing};
use ash::vk;
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

type Rc = AO_RETURN_CODE;

static LINES: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn collect(line: *const c_char, _user: *mut c_void) {
    // SAFETY: the library passes a NUL-terminated line alive for the call.
    let line = unsafe { CStr::from_ptr(line) }.to_string_lossy().into_owned();
    LINES.lock().unwrap_or_else(|e| e.into_inner()).push(line);
}

/// The library's lines while `f` runs.
fn lines_of(f: impl FnOnce()) -> Vec<String> {
    LINES.lock().unwrap_or_else(|e| e.into_inner()).clear();
    AO_SetLogCallback(Some(collect), std::ptr::null_mut());
    f();
    AO_SetLogCallback(None, std::ptr::null_mut());
    std::mem::take(&mut *LINES.lock().unwrap_or_else(|e| e.into_inner()))
}

fn render(r: &mut HostRunner, scene: &Scene) -> Vec<f32> {
    r.run(scene, &RunConfig::new(16, Some(NormalDecode::Signed))).expect("render").0
}

#[test]
fn host_path_contexts_share_one_device_released_in_any_order() {
    let _g = gpu_lock();
    let scene = scenes::render(SceneKind::Room, 80, 48);
    assert_eq!(embedded_users(), 0, "no context yet");
    let want = render(&mut HostRunner::new(true).expect("init"), &scene);
    assert_eq!(embedded_users(), 0, "the device went with its only context");
    let mut runners: Vec<Option<HostRunner>> = (0..6).map(|_| Some(HostRunner::new(true).expect("init"))).collect();
    assert_eq!(embedded_users(), 6);
    let device = runners[0].as_ref().map(|r| r.desc.m_pDevice);
    assert!(runners.iter().all(|r| r.as_ref().map(|r| r.desc.m_pDevice) == device), "one VkDevice");
    assert!(runners.iter().all(|r| r.as_ref().map(|r| r.desc.m_pQueue) == runners[0].as_ref().map(|r| r.desc.m_pQueue)));
    for r in runners.iter_mut().flatten() {
        assert_eq!(render(r, &scene), want, "each context renders as a context alone does");
    }
    for (n, i) in [3, 0, 5, 1, 4, 2].into_iter().enumerate() {
        runners[i] = None; // AO_Release
        assert_eq!(embedded_users(), 5 - n);
        for r in runners.iter_mut().flatten() {
            assert_eq!(render(r, &scene), want, "the others still render after context {i} is released");
        }
    }
    assert_eq!(embedded_users(), 0, "the last release destroyed the device");
    let mut again = HostRunner::new(true).expect("a context after all were released");
    assert_eq!(render(&mut again, &scene), want);
    drop(again);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

#[test]
fn contexts_on_several_threads_share_the_device_safely() {
    const THREADS: usize = 4;
    const ROUNDS: usize = 2;
    let _g = gpu_lock();
    // Validation on before any thread starts (HostRunner::new sets the environment).
    let scenes: Vec<Scene> = SceneKind::all().into_iter().map(|k| scenes::render(k, 64, 40)).collect();
    let mut first = HostRunner::new(true).expect("init");
    let want: Vec<Vec<f32>> = scenes.iter().map(|s| render(&mut first, s)).collect();
    drop(first);
    let results: Vec<Vec<Vec<f32>>> = std::thread::scope(|t| {
        let handles: Vec<_> = (0..THREADS)
            .map(|i| {
                let scenes = &scenes;
                t.spawn(move || {
                    let mut out = Vec::new();
                    for round in 0..ROUNDS {
                        let mut r = HostRunner::new(true).expect("init on a thread");
                        // Each thread starts on a different scene so the submits interleave.
                        for k in 0..scenes.len() {
                            let s = (i + round + k) % scenes.len();
                            out.push((s, render(&mut r, &scenes[s])));
                        }
                    }
                    out.sort_by_key(|(s, _)| *s);
                    out.into_iter().map(|(_, v)| v).collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("thread")).collect()
    });
    for r in results {
        for (i, v) in r.iter().enumerate() {
            assert_eq!(v, &want[i / ROUNDS], "a thread's render equals the single-thread one");
        }
    }
    assert_eq!(embedded_users(), 0);
    assert_eq!(AO_GetValidationMessageCount(), 0, "no unsynchronised queue use");
}

#[test]
fn a_missing_feature_is_named_at_initialize() {
    let _g = gpu_lock();
    let _keep = HostRunner::new(true).expect("a live context: the shared device is checked again");
    let mut d = amd_ao::settings::default_desc();
    d.m_EnableVerboseLogging = true;
    pretend_missing(Some("dynamicRendering"));
    let mut code = Rc::AO_RETURN_CODE_SUCCESS;
    let lines = lines_of(|| code = AO_Initialize(&mut d));
    pretend_missing(None);
    assert_eq!(code, Rc::AO_RETURN_CODE_UNSUPPORTED_DEVICE);
    assert!(d.m_pOpaque.is_null() && d.m_pDevice == vk::Device::null(), "nothing written");
    assert!(
        lines.iter().any(|l| l.contains("AO_Initialize") && l.contains("lacks dynamicRendering (Vulkan 1.3 feature), needed by the output pass")),
        "{lines:?}"
    );
    assert_eq!(AO_Initialize(&mut d), Rc::AO_RETURN_CODE_SUCCESS, "the device as it is");
    assert_eq!(AO_Release(&mut d), Rc::AO_RETURN_CODE_SUCCESS);
}

#[test]
fn three_float_host_normals_give_what_four_give() {
    let _g = gpu_lock();
    let mut r = HostRunner::new(true).expect("init");
    let scene = scenes::render(SceneKind::Stairs, 72, 40);
    let cfg = RunConfig::new(16, Some(NormalDecode::Signed));
    let four = r.run(&scene, &cfg).expect("4 floats").0;
    assert!(four.iter().any(|&v| v < 0.99), "the scene has occlusion to compare");
    let packed: Vec<f32> = scene.normals.iter().flat_map(|n| [n[0], n[1], n[2]]).collect();
    r.desc.m_HostNormalFloats = 3;
    let mut three = vec![f32::NAN; four.len()];
    let rc = AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), packed.as_ptr(), three.as_mut_ptr());
    assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(three, four, "identical output");
    r.desc.m_HostNormalFloats = 5;
    let rc = AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), packed.as_ptr(), three.as_mut_ptr());
    assert_eq!(rc, Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

#[test]
fn image_extents_that_are_not_the_size_are_refused() {
    let _g = gpu_lock();
    let mut r = HostRunner::new(true).expect("init");
    let scene = scenes::render(SceneKind::Corner, 64, 36);
    render(&mut r, &scene);
    r.desc.m_EnableVerboseLogging = true;
    for (name, depth, output) in [("m_SrvDepthExtent", (32, 18), (0, 0)), ("m_RtvOutputExtent", (0, 0), (32, 18))] {
        r.desc.m_SrvDepthExtent = AO_UINT2 { x: depth.0, y: depth.1 };
        r.desc.m_RtvOutputExtent = AO_UINT2 { x: output.0, y: output.1 };
        let mut code = Rc::AO_RETURN_CODE_SUCCESS;
        let lines = lines_of(|| code = AO_Resize(&r.desc));
        assert_eq!(code, Rc::AO_RETURN_CODE_INVALID_ARGUMENT, "{name}");
        assert!(lines.iter().any(|l| l.contains(&format!("{name} is 32x18 but m_SrvSize is 64x36"))), "{lines:?}");
    }
    r.desc.m_SrvDepthExtent = AO_UINT2 { x: 64, y: 36 };
    r.desc.m_RtvOutputExtent = AO_UINT2 { x: 64, y: 36 };
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS, "extents equal to the size");
}

#[test]
fn resize_required_names_the_changed_fields_in_words() {
    let _g = gpu_lock();
    let mut r = HostRunner::new(true).expect("init");
    let scene = scenes::render(SceneKind::Corner, 64, 36);
    render(&mut r, &scene);
    r.desc.m_RtvOutputFormat = vk::Format::R8G8B8A8_UNORM;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    r.desc.m_EnableVerboseLogging = true;
    // Refused before any handle is used: these are never dereferenced.
    r.desc.m_pDeviceContext = vk::Handle::from_raw(0x10);
    r.desc.m_pSrvDepth = vk::Handle::from_raw(0x20);
    r.desc.m_pRtvOutputAO = vk::Handle::from_raw(0x30);
    r.desc.m_pSrvNormal = vk::Handle::from_raw(0x40);
    let cases: [(&str, fn(&mut AO_DESC)); 3] = [
        ("m_RtvOutputFormat changed from R8G8B8A8_UNORM to R8G8_UNORM; call AO_Resize", |d| d.m_RtvOutputFormat = vk::Format::R8G8_UNORM),
        ("m_SrvSize changed from 64x36 to 32x36; call AO_Resize", |d| d.m_SrvSize.x = 32),
        ("m_SampleCount[0] changed from 16 to 32 valleys; call AO_Resize", |d| d.m_SampleCount[0] = AO_SAMPLE_COUNT::AO_SAMPLE_COUNT_ULTRA as u32),
    ];
    for (words, edit) in cases {
        let mut d = amd_ao::settings::default_desc();
        // SAFETY: a plain copy of the runner's desc for one call; the runner keeps the context.
        unsafe { std::ptr::copy_nonoverlapping(&r.desc, &mut d, 1) };
        edit(&mut d);
        let mut code = Rc::AO_RETURN_CODE_SUCCESS;
        let lines = lines_of(|| code = AO_Render(&d));
        assert_eq!(code, Rc::AO_RETURN_CODE_RESIZE_REQUIRED, "{words}");
        assert!(lines.iter().any(|l| l.ends_with(words)), "want {words:?} in {lines:?}");
        assert!(lines.iter().all(|l| !l.contains('{') && !l.contains("Some(")), "no debug text: {lines:?}");
    }
}

#[test]
fn a_frame_that_skipped_every_tile_says_so_once_it_is_done() {
    let _g = gpu_lock();
    let mut r = HostRunner::new(true).expect("init");
    let scene = scenes::render(SceneKind::Room, 64, 36);
    let mut cfg = RunConfig::new(16, None);
    r.desc.m_EnableVerboseLogging = true;
    let normal = lines_of(|| {
        r.run(&scene, &cfg).expect("near scene");
        r.run(&scene, &cfg).expect("near scene");
    });
    let said = |lines: &[String]| lines.iter().filter(|l| l.contains("every pixel is beyond m_ViewDistanceDiscard")).count();
    assert_eq!(said(&normal), 0, "{normal:?}");
    // Every surface of the room is farther than 0.05 view units: every tile is skipped.
    cfg.params.view_distance_discard = 0.05;
    cfg.params.view_distance_fade = 0.04;
    let far = lines_of(|| {
        let ao = r.run(&scene, &cfg).expect("far scene").0;
        assert!(ao.iter().all(|&v| v == 1.0), "all 1");
        r.run(&scene, &cfg).expect("far scene");
    });
    assert_eq!(said(&far), 2, "one line a frame: {far:?}");
    assert!(far.iter().any(|l| l.contains("m_ViewDistanceDiscard (0.05 view units)") && l.contains("AO_ScaleLengths")), "{far:?}");
    assert_eq!(AO_GetValidationMessageCount(), 0);
}
