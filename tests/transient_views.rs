//! Views an engine creates every frame: the library pushes the depth and normal views with
//! each dispatch (VK_KHR_push_descriptor) and keeps nothing per view, so 200 new views in a
//! row, and new depth images among them, work with no AO_Resize, give the same AO as the first
//! frame bit for bit, hold no more memory and draw no validation message. A device without the
//! extension is refused at AO_Initialize with a line that names it.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::{AO_RETURN_CODE as Rc, *};
use amd_ao::testkit::engine::{self, Engine, Img};
use amd_ao::testkit::scenes::SceneKind;
use ash::vk;
use std::sync::Mutex;

const W: u32 = 96;
const H: u32 = 64;

static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn collect(line: *const std::ffi::c_char, _user: *mut std::ffi::c_void) {
    // SAFETY: the library passes a NUL-terminated line valid for the call.
    let line = unsafe { std::ffi::CStr::from_ptr(line) }.to_string_lossy().into_owned();
    LOG.lock().unwrap_or_else(|e| e.into_inner()).push(line);
}

fn memory_usage(desc: &AO_DESC) -> u64 {
    let mut bytes = 0u64;
    assert_eq!(AO_GetMemoryUsage(desc, &mut bytes), Rc::AO_RETURN_CODE_SUCCESS);
    bytes
}

#[test]
fn two_hundred_new_views_in_a_row_need_no_resize() {
    let (_g, mut runner, scene) = engine::rendered(SceneKind::Room, W, H, 16);
    let validation_before = AO_GetValidationMessageCount();
    let mut eng = Engine::attach(&runner.desc, W, H);
    let desc = &mut runner.desc;
    desc.m_RtvOutputFormat = vk::Format::R8G8B8A8_UNORM;
    assert_eq!(AO_Resize(desc), Rc::AO_RETURN_CODE_SUCCESS, "AO_Resize for the engine's output");
    let out = eng.output(vk::Format::R8G8B8A8_UNORM);
    let mut depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
    let first = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "the first frame");
    assert!(first.chunks(4).any(|p| p[0] < 200), "the first frame is nearly white: the comparison would prove little");
    let memory = memory_usage(desc);
    for frame in 1..=200 {
        // Every 7th frame a new depth image too (the old one stays alive: a freed image's
        // memory may be handed to the new one, which would hide a stale descriptor).
        if frame % 7 == 0 {
            depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
        }
        let view = eng.view(&depth);
        let what = format!("frame {frame} with a new depth view");
        let got = eng.render_frame(desc, &Img { view, ..depth }, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, None, &what);
        eng.destroy_view(view);
        assert!(got == first, "{what}: the AO differs from the first frame's");
        assert_eq!(memory_usage(desc), memory, "{what}: AO_GetMemoryUsage grew");
    }
    drop(eng);
    let messages = AO_GetValidationMessageCount() - validation_before;
    assert_eq!(messages, 0, "{messages} validation message(s) over the 200 frames");
}

#[test]
fn a_device_without_push_descriptors_is_refused_by_name() {
    let _g = engine::gpu_lock();
    let eng = Engine::create_with(W, H, false);
    let mut desc = amd_ao::settings::default_desc();
    eng.give_to(&mut desc);
    desc.m_EnableVerboseLogging = true;
    LOG.lock().unwrap_or_else(|e| e.into_inner()).clear();
    assert_eq!(AO_SetLogCallback(Some(collect), std::ptr::null_mut()), Rc::AO_RETURN_CODE_SUCCESS);
    let rc = AO_Initialize(&mut desc);
    assert_eq!(AO_SetLogCallback(None, std::ptr::null_mut()), Rc::AO_RETURN_CODE_SUCCESS);
    let log = LOG.lock().unwrap_or_else(|e| e.into_inner()).clone();
    assert_eq!(rc, Rc::AO_RETURN_CODE_UNSUPPORTED_DEVICE, "AO_Initialize on a device without VK_KHR_push_descriptor; log: {log:?}");
    assert!(log.iter().any(|l| l.contains("VK_KHR_push_descriptor")), "no line names the extension: {log:?}");
    assert!(desc.m_pOpaque.is_null(), "a refused AO_Initialize leaves no context");
    // The same device with the extension on is accepted.
    drop(eng);
    let eng = Engine::create(W, H);
    let mut desc = amd_ao::settings::default_desc();
    eng.give_to(&mut desc);
    assert_eq!(AO_Initialize(&mut desc), Rc::AO_RETURN_CODE_SUCCESS, "AO_Initialize with VK_KHR_push_descriptor enabled");
    assert_eq!(AO_Release(&mut desc), Rc::AO_RETURN_CODE_SUCCESS);
    drop(eng);
}
