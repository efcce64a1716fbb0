//! What engines expect beyond the AO itself: VK_EXT_debug_utils labels around the passes, and
//! the log callback with one line per decision. Embedded device, validation layer on (its
//! checks include begin/end label balance); any validation message fails.

use amd_ao::context::Context;
use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::pipeline::{self, Upsample};
use amd_ao::testkit::reference::TapKind;
use amd_ao::testkit::runner::{HostRunner, RandomSource};
use amd_ao::testkit::scenes::{self, SceneKind};
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

static GPU: Mutex<()> = Mutex::new(());
type Rc = AO_RETURN_CODE;

fn ctx(r: &HostRunner) -> &Context {
    // SAFETY: m_pOpaque is the context AO_Initialize made; this test owns the desc.
    unsafe { &*(r.desc.m_pOpaque as *const Context) }
}

#[test]
fn debug_labels_name_each_pass_that_runs() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = HostRunner::new(true).expect("init");
    assert!(ctx(&r).debug_labels(), "the embedded instance enables VK_EXT_debug_utils");
    let scene = scenes::render(SceneKind::Room, 160, 96);
    // One fused layer: the AO pass and the output.
    r.configure_pipeline(&scene, &[Some(pipeline::default_layer(1.0, 1, 8, TapKind::Fixed, false)), None, None],
        RandomSource::Cb, false, Upsample::Point);
    r.run_desc(&scene).expect("render");
    assert_eq!(ctx(&r).last_labels, ["amd_ao", "amd_ao AO", "amd_ao output"]);
    // AMD's v1.0 with one blur after the combine: every stage but the per-layer blur.
    let mut v1 = pipeline::amd_v1_layers(8, TapKind::Fixed, false);
    for l in v1.iter_mut().flatten() {
        l.blur_radius = Some(4);
    }
    r.configure_pipeline(&scene, &v1, RandomSource::Cb, false, Upsample::Point);
    r.run_desc(&scene).expect("render");
    assert_eq!(
        ctx(&r).last_labels,
        ["amd_ao", "amd_ao pre-process", "amd_ao AO", "amd_ao upsample", "amd_ao combine", "amd_ao blur (combined)", "amd_ao output"]
    );
    // v2.0 with a blur on layer 1 only: a per-layer blur, no pre-process (8x8 at scale 1).
    let mut v2 = pipeline::amd_v2_layers(8, TapKind::Fixed, false);
    if let Some(Some(l)) = v2.get_mut(1) {
        l.blur_radius = Some(8);
    }
    r.configure_pipeline(&scene, &v2, RandomSource::Cb, false, Upsample::Point);
    r.run_desc(&scene).expect("render");
    assert_eq!(ctx(&r).last_labels, ["amd_ao", "amd_ao AO", "amd_ao blur (per layer)", "amd_ao combine", "amd_ao output"]);
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}

/// An instance without VK_EXT_debug_utils: the wrapped device records no labels.
#[test]
fn no_labels_without_the_extension() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    // The test kit's engine makes a plain Vulkan 1.3 instance with no extensions at all.
    let engine = amd_ao::testkit::engine::Engine::create(1, 1);
    let gpu = amd_ao::vk::device::Gpu::wrap(engine.instance().handle(), engine.physical, engine.device.handle(), engine.queue, engine.family, None)
        .expect("wrap");
    assert!(gpu.labels.is_none(), "no debug-utils commands on an instance that did not enable the extension");
    drop(gpu);
}

static LINES: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn collect(line: *const c_char, user: *mut c_void) {
    assert_eq!(user as usize, 0xA0, "the user pointer comes back");
    let s = CStr::from_ptr(line).to_string_lossy().into_owned();
    LINES.lock().unwrap_or_else(|e| e.into_inner()).push(s);
}

/// Runs `f` with fd 2 pointed at a file and returns what reached it (the library writes its
/// lines to fd 2 itself, so the test harness's capture of `eprintln!` does not hide them).
fn with_stderr_to_file<T>(f: impl FnOnce() -> T) -> (T, String) {
    use std::os::fd::AsRawFd;
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("stderr-{}.txt", std::process::id()));
    let file = std::fs::File::create(&path).expect("stderr file");
    // SAFETY: dup / dup2 / close on fd 2 and a file this function owns; fd 2 is restored
    // before returning (tests that write to stderr meanwhile only land in the file).
    let saved = unsafe { libc::dup(2) };
    assert!(saved >= 0, "dup(2)");
    assert!(unsafe { libc::dup2(file.as_raw_fd(), 2) } == 2, "dup2 onto fd 2");
    let out = f();
    let restored = unsafe { libc::dup2(saved, 2) } == 2;
    unsafe { libc::close(saved) };
    assert!(restored, "fd 2 restored");
    drop(file);
    let text = std::fs::read_to_string(&path).expect("read the stderr file");
    let _ = std::fs::remove_file(&path);
    (out, text)
}

fn take_lines() -> Vec<String> {
    std::mem::take(&mut *LINES.lock().unwrap_or_else(|e| e.into_inner()))
}

#[test]
fn log_callback_gets_one_line_per_decision() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    assert_eq!(AO_SetLogCallback(Some(collect), 0xA0 as *mut c_void), Rc::AO_RETURN_CODE_SUCCESS);
    take_lines();
    let mut r = HostRunner::new(true).expect("init");
    let scene = scenes::render(SceneKind::Stairs, 128, 96);
    r.desc.m_EnableVerboseLogging = true;
    r.configure_pipeline(&scene, &pipeline::amd_v2_layers(8, TapKind::Fixed, false), RandomSource::Cb, false, Upsample::Point);
    r.desc.m_EnableVerboseLogging = true;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_SUCCESS);
    let lines = take_lines();
    let has = |s: &str| lines.iter().any(|l| l.contains(s));
    assert!(lines.iter().all(|l| l.starts_with("amd_ao: ") && !l.contains('\n')), "{lines:#?}");
    assert!(has("plan: layer 0: scale 1, 8 valleys, fixed taps: fused AO pass"), "{lines:#?}");
    assert!(has("plan: layer 1: scale 1, 8 valleys, fixed taps: de-interleaved 8x8: AO over 64 slices read from the engine's depth"), "{lines:#?}");
    assert!(has("plan: combine (pow, min) of 2 layer(s)"), "{lines:#?}");
    assert!(has("plan: 5 dispatch(es) and the output draw per frame"), "{lines:#?}");
    assert!(has("image(s) created"), "{lines:#?}");
    // A refused call: its one-line reason.
    r.desc.m_Camera.m_NearPlane = f32::NAN;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    let lines = take_lines();
    assert_eq!(lines.len(), 1, "{lines:#?}");
    assert!(lines[0].starts_with("amd_ao: AO_Resize: AO_RETURN_CODE_INVALID_ARGUMENT") && lines[0].contains("m_NearPlane"), "{lines:#?}");
    // Quiet without verbose logging; back to stderr with NULL.
    r.desc.m_EnableVerboseLogging = false;
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert!(take_lines().is_empty());
    assert_eq!(AO_SetLogCallback(None, std::ptr::null_mut()), Rc::AO_RETURN_CODE_SUCCESS);
    r.desc.m_EnableVerboseLogging = true;
    let (rc, stderr) = with_stderr_to_file(|| AO_Resize(&r.desc));
    assert_eq!(rc, Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert!(take_lines().is_empty(), "the callback is gone");
    let on_stderr: Vec<&str> = stderr.lines().filter(|l| l.starts_with("amd_ao: AO_Resize: ")).collect();
    assert_eq!(on_stderr.len(), 1, "NULL restores stderr: fd 2 got {stderr:?}");
    assert!(on_stderr[0].contains("AO_RETURN_CODE_INVALID_ARGUMENT") && on_stderr[0].contains("m_NearPlane"), "{stderr:?}");
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

/// m_EnableCapture on the host path (written before AO_RenderHostMemory returns), with
/// normals and AMD's v1.0 layers: the raw files hold exactly the inputs and the output, the
/// PNGs decode to them, desc.txt round-trips the desc, and the replay gives the same AO.
#[test]
fn host_path_capture_writes_inputs_output_and_desc() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let root = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("capture-host-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::env::set_var(amd_ao::capture::ENV_CAPTURE_DIR, &root);
    let mut r = HostRunner::new(true).expect("init");
    let scene = scenes::render(SceneKind::Room, 120, 72);
    r.configure_pipeline(&scene, &pipeline::amd_v1_layers(16, TapKind::Fixed, true), RandomSource::Cb, true, Upsample::Point);
    r.desc.m_EnableCapture = true;
    let (ao, _) = r.run_desc(&scene).expect("render");
    r.desc.m_EnableCapture = false;
    r.run_desc(&scene).expect("render without capture");
    let written = ctx(&r).capture.as_ref().map(|c| c.written.clone()).unwrap_or_default();
    assert_eq!(written, [root.join("capture_0000")], "one capture, written before the call returned");
    let dir = &written[0];
    let c = amd_ao::testkit::replay::load(dir).expect("load");
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&c.ao), bits(&ao), "captured AO = the returned AO");
    assert_eq!(bits(&c.depth), bits(&scene.depth));
    let normals: Vec<f32> = scene.normals.iter().flatten().copied().collect();
    assert_eq!(c.normals.as_deref().map(bits), Some(bits(&normals)));
    let mut back = amd_ao::settings::default_desc();
    amd_ao::ffi::serialize::apply_text(&mut back, &c.desc_text).expect("desc.txt parses");
    let mut want = amd_ao::settings::default_desc();
    amd_ao::ffi::serialize::apply_text(&mut want, &amd_ao::ffi::serialize::desc_to_text(&r.desc)).expect("parses");
    want.m_EnableCapture = true;
    assert_eq!(amd_ao::ffi::serialize::desc_to_text(&back).lines().filter(|l| !l.starts_with('#')).collect::<Vec<_>>(),
        amd_ao::ffi::serialize::desc_to_text(&want).lines().filter(|l| !l.starts_with('#')).collect::<Vec<_>>());
    let png = image::open(dir.join("ao.png")).expect("ao.png decodes").to_rgb8();
    assert_eq!(png.dimensions(), (120, 72));
    for (p, v) in png.pixels().zip(&ao) {
        assert_eq!(p.0[0], (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    }
    for f in ["depth.png", "normals.png"] {
        assert_eq!(image::open(dir.join(f)).expect(f).to_rgb8().dimensions(), (120, 72), "{f}");
    }
    let rep = amd_ao::testkit::replay::replay(dir).expect("replay");
    assert_eq!(rep.max_abs, 0.0, "{rep:?}");
    std::env::remove_var(amd_ao::capture::ENV_CAPTURE_DIR);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}
