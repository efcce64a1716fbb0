//! Vulkan failures, forced: every call of the library that creates, allocates or submits is
//! made to fail in turn (`vk::fault`: the n-th guarded call returns the injected result
//! instead of being made), during AO_Initialize, AO_Resize, AO_ChangeLowResolution and
//! AO_RenderHostMemory with everything on (three layers, normals, random taps, blur, the
//! bilateral upsample, a capture). Each failure must come back as its code
//! (OUT_OF_DEVICE_MEMORY, OUT_OF_HOST_MEMORY, DEVICE_LOST), leave the context usable (the
//! same call succeeds when retried, and the frame then equals the fault-free frame bit for
//! bit), and leak nothing: the validation layer's object tracker reports every object left
//! alive when AO_Release destroys the embedded device, so the validation message count must
//! stay 0.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::pipeline::{self, Upsample};
use amd_ao::testkit::reference::TapKind;
use amd_ao::testkit::runner::{HostRunner, RandomSource};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use amd_ao::vk::fault;
use ash::vk;
use std::sync::Mutex;

static GPU: Mutex<()> = Mutex::new(());
type Rc = AO_RETURN_CODE;
const OK: Rc = Rc::AO_RETURN_CODE_SUCCESS;

fn capture_dir() {
    let root = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("faults-{}", std::process::id()));
    std::env::set_var(amd_ao::capture::ENV_CAPTURE_DIR, root);
}

/// Everything on: AMD's v1.0 set-up with normals, random taps on layer 1, a blur after the
/// combine, the bilateral upsample, and a capture.
fn full_desc(r: &mut HostRunner, scene: &Scene) {
    let mut layers = pipeline::amd_v1_layers(8, TapKind::Fixed, true);
    if let Some(Some(l)) = layers.get_mut(1) {
        l.taps = TapKind::Random;
    }
    for l in layers.iter_mut().flatten() {
        l.blur_radius = Some(2);
    }
    r.configure_pipeline(scene, &layers, RandomSource::Srv, true, Upsample::Bilateral);
    r.desc.m_EnableCapture = true;
}

/// A small desc that shares nothing with `full_desc`'s layers (so switching re-creates them).
fn small_desc(r: &mut HostRunner, scene: &Scene) {
    r.configure_pipeline(scene, &[Some(pipeline::default_layer(1.0, 2, 16, TapKind::Fixed, false)), None, None],
        RandomSource::Cb, false, Upsample::Point);
    r.desc.m_EnableCapture = false;
}

fn render(r: &HostRunner, scene: &Scene) -> (Rc, Vec<f32>) {
    let mut out = vec![f32::NAN; scene.depth.len()];
    let n = if r.desc.m_NormalOption != 0 { scene.normals.as_ptr() as *const f32 } else { std::ptr::null() };
    let rc = AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), n, out.as_mut_ptr());
    (rc, out)
}

fn code_for(result: vk::Result) -> Rc {
    match result {
        vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => Rc::AO_RETURN_CODE_OUT_OF_DEVICE_MEMORY,
        vk::Result::ERROR_OUT_OF_HOST_MEMORY => Rc::AO_RETURN_CODE_OUT_OF_HOST_MEMORY,
        vk::Result::ERROR_DEVICE_LOST => Rc::AO_RETURN_CODE_DEVICE_LOST,
        _ => Rc::AO_RETURN_CODE_VULKAN_CALL_FAILED,
    }
}

/// Runs `step` (one entry point) with the n-th guarded call failing; a call that returns the
/// injected code is retried disarmed and must then succeed. Returns whether the fault fired.
fn faulted(what: &str, n: u64, result: vk::Result, mut step: impl FnMut() -> Rc) -> bool {
    fault::arm(n, result);
    let rc = step();
    let fired = fault::disarm();
    if rc != OK {
        assert!(fired, "{what} #{n}: {rc:?} without the injected fault");
        assert_eq!(rc, code_for(result), "{what} #{n}: the injected {result:?} came back as {rc:?}");
        // A failed Resize keeps the previous plan, so the same call succeeds when retried.
        assert_eq!(step(), OK, "{what} #{n}: the retry after the failure");
    }
    fired
}

#[test]
fn every_creation_in_resize_and_render_can_fail_cleanly() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    capture_dir();
    let scene = scenes::render(SceneKind::Room, 96, 64);
    let mut r = HostRunner::new(true).expect("init");
    full_desc(&mut r, &scene);
    let (rc, want) = render(&r, &scene);
    assert_eq!(rc, OK);
    let results = [vk::Result::ERROR_OUT_OF_DEVICE_MEMORY, vk::Result::ERROR_OUT_OF_HOST_MEMORY];
    let mut fired = 0;
    // AO_Resize from the small desc to the full one, then a frame (host path and capture).
    for n in 1.. {
        let result = results[n as usize % 2];
        small_desc(&mut r, &scene);
        assert_eq!(AO_Resize(&r.desc), OK);
        full_desc(&mut r, &scene);
        let a = faulted("AO_Resize", n, result, || AO_Resize(&r.desc));
        let b = if a { false } else { faulted("AO_RenderHostMemory", n - fault::calls(), result, || render(&r, &scene).0) };
        let (rc, got) = render(&r, &scene);
        assert_eq!(rc, OK, "#{n}: the frame after the fault");
        assert!(got.iter().zip(&want).all(|(g, w)| g.to_bits() == w.to_bits()), "#{n}: the frame differs after the fault");
        if !a && !b {
            break; // every guarded call of Resize and the frame has failed once
        }
        fired += 1;
        assert!(n < 2000, "the sweep does not end");
    }
    assert!(fired > 20, "only {fired} guarded calls in Resize and the frame");
    // AO_ChangeLowResolution: layer 1 to 4x4 de-interleaved at scale 0.5, and back.
    let mut fired_change = 0;
    for n in 1.. {
        r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_4 as i32;
        r.desc.m_MultiResLayerScale[1] = 0.5;
        let a = faulted("AO_ChangeLowResolution", n, vk::Result::ERROR_OUT_OF_DEVICE_MEMORY, || AO_ChangeLowResolution(&r.desc));
        assert_eq!(render(&r, &scene).0, OK);
        full_desc(&mut r, &scene);
        assert_eq!(AO_ChangeLowResolution(&r.desc), OK);
        let (rc, got) = render(&r, &scene);
        assert_eq!(rc, OK);
        assert!(got.iter().zip(&want).all(|(g, w)| g.to_bits() == w.to_bits()), "ChangeLowResolution #{n}: the frame differs");
        if !a {
            break;
        }
        fired_change += 1;
    }
    assert!(fired_change > 3, "only {fired_change} guarded calls in ChangeLowResolution");
    // A lost device at the host path's submit: DEVICE_LOST, and Release is still clean.
    fault::arm_on(Some("vkQueueSubmit"), 1, vk::Result::ERROR_DEVICE_LOST);
    let (rc, _) = render(&r, &scene);
    assert!(fault::disarm(), "the submit was reached");
    assert_eq!(rc, Rc::AO_RETURN_CODE_DEVICE_LOST);
    drop(r); // AO_Release: destroys the device; the object tracker reports any leak
    eprintln!("Resize + frame: {fired} guarded calls failed in turn; ChangeLowResolution: {fired_change}");
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages (leaked or misused objects)");
}

#[test]
fn every_creation_in_initialize_can_fail_cleanly() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    std::env::set_var(amd_ao::vk::device::ENV_VALIDATION, "1");
    let mut fired = 0;
    for n in 1.. {
        let mut d = amd_ao::settings::default_desc();
        d.m_RtvOutputFormat = vk::Format::UNDEFINED;
        fault::arm(n, vk::Result::ERROR_OUT_OF_HOST_MEMORY);
        let rc = AO_Initialize(&mut d);
        let hit = fault::disarm();
        if rc == OK {
            assert_eq!(AO_Release(&mut d), OK);
            if !hit {
                break;
            }
            continue; // a fault the library absorbs (none today) would land here
        }
        assert!(hit, "#{n}: {rc:?} without the injected fault");
        assert_eq!(rc, Rc::AO_RETURN_CODE_OUT_OF_HOST_MEMORY, "#{n}");
        assert!(d.m_pOpaque.is_null() && d.m_pDevice == vk::Device::null(), "#{n}: a failed AO_Initialize changed the desc");
        fired += 1;
        assert!(n < 1000);
    }
    assert!(fired > 20, "only {fired} guarded calls in AO_Initialize");
    eprintln!("AO_Initialize: {fired} guarded calls failed in turn");
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages (leaked objects)");
}

fn context(r: &HostRunner) -> &amd_ao::context::Context {
    // SAFETY: m_pOpaque is the live context AO_Initialize made; this thread alone uses it.
    unsafe { &*(r.desc.m_pOpaque as *const amd_ao::context::Context) }
}

/// What a failed Resize must not change: the plan, each layer's images, the pipelines held and
/// the device memory.
fn state(r: &mut HostRunner) -> (Option<amd_ao::plan::Plan>, Vec<Option<[vk::Image; 3]>>, usize, u64) {
    // SAFETY: as in `context`.
    let ctx = unsafe { &mut *(r.desc.m_pOpaque as *mut amd_ao::context::Context) };
    let images = (0..3).map(|i| ctx.layer_images(i)).collect();
    (ctx.plan().cloned(), images, ctx.pipeline_count(), ctx.memory_usage())
}

/// The header's promise: a failed AO_Resize leaves the context as it was. Every guarded call
/// of a Resize from one plan to another fails in turn (both directions: everything on to a
/// small plan and back); after each failure the context still holds the previous plan with
/// the same images, pipelines and memory, and renders it bit for bit as before, without a
/// Resize in between (the host path would resize on a missing plan, so the plan is checked
/// first).
#[test]
fn a_failed_resize_leaves_the_previous_plan_rendering() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let scene = scenes::render(SceneKind::Room, 96, 64);
    let mut r = HostRunner::new(true).expect("init");
    let full = |r: &mut HostRunner, s: &Scene| {
        full_desc(r, s);
        r.desc.m_EnableCapture = false;
    };
    let directions: [(&str, fn(&mut HostRunner, &Scene), fn(&mut HostRunner, &Scene)); 2] =
        [("full -> small", full, small_desc), ("small -> full", small_desc, full)];
    for (what, from, to) in directions {
        from(&mut r, &scene);
        assert_eq!(AO_Resize(&r.desc), OK);
        let (rc, want) = render(&r, &scene);
        assert_eq!(rc, OK);
        let before = state(&mut r);
        assert!(context(&r).plan().is_some());
        let mut fired = 0;
        for n in 1.. {
            to(&mut r, &scene);
            let result = [vk::Result::ERROR_OUT_OF_DEVICE_MEMORY, vk::Result::ERROR_OUT_OF_HOST_MEMORY][n as usize % 2];
            fault::arm(n, result);
            let rc = AO_Resize(&r.desc);
            let hit = fault::disarm();
            from(&mut r, &scene);
            if rc == OK {
                if !hit {
                    break; // every guarded call of this Resize has failed once
                }
                assert_eq!(AO_Resize(&r.desc), OK, "{what} #{n}: back to the first plan");
                continue;
            }
            assert!(hit, "{what} #{n}: {rc:?} without the injected fault");
            assert_eq!(rc, code_for(result), "{what} #{n}");
            assert!(state(&mut r) == before, "{what} #{n}: the failed Resize changed the context");
            let (rc, got) = render(&r, &scene);
            assert_eq!(rc, OK, "{what} #{n}: the previous plan renders");
            assert!(got.iter().zip(&want).all(|(g, w)| g.to_bits() == w.to_bits()), "{what} #{n}: the frame differs");
            fired += 1;
            assert!(n < 2000, "the sweep does not end");
        }
        assert!(fired >= 8, "{what}: only {fired} guarded calls in the Resize");
        eprintln!("{what}: {fired} guarded calls failed in turn, the previous plan kept each time");
    }
    drop(r);
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages (leaked or misused objects)");
}
