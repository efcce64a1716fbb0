//! The engine path on the library's embedded device: the test acts as an engine, creates its
//! own depth and output images on the device AO_Initialize made, records AO_Render into its own
//! command buffers for every supported m_RtvOutputFormat, reads the images back and compares
//! every written channel with AO_RenderHostMemory on the same depth. Also: formats refused at
//! Resize, the channel mask, the blend state (and RESIZE_REQUIRED when it changes), and two
//! frames in flight. Validation (with synchronisation validation) is on in every test.
//!
//! Tolerance against the host result (R32_SFLOAT written by the same output pass): 1/255 plus
//! the target format's own rounding: 0.5/255 for UNORM8, one fp16 ulp (|v| * 2^-10: Vulkan lets
//! the conversion to a 16-bit float attachment round toward zero, and lavapipe does) for
//! SFLOAT16, |v| * f32::EPSILON for SFLOAT32. Blended results: 2/255.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::hdao::f16_bits_to_f32;
use amd_ao::passes::output::OUTPUT_FORMATS;
use amd_ao::testkit::engine::{self, texel_bytes, Engine, Img};
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use ash::vk;
use std::sync::{Mutex, MutexGuard};
use std::time::Instant;

type Rc = AO_RETURN_CODE;

const W: u32 = 160;
const H: u32 = 90;
const N: usize = (W * H) as usize;
const VALLEYS: usize = 16;

/// One test at a time: the validation env var, one lavapipe device on few cores.
static GPU: Mutex<()> = Mutex::new(());

fn gpu_lock() -> MutexGuard<'static, ()> {
    GPU.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn expect_code(got: Rc, want: Rc, what: &str) {
    assert_eq!(got, want, "{what}: returned {} but {} was expected", code_name(got), code_name(want));
}

// ---------------------------------------------------------------------------------------------
// Formats: texel sizes, decoding, tolerances.
// ---------------------------------------------------------------------------------------------

/// The logical channels (R, G, B, A) the format stores.
fn channel_count(format: vk::Format) -> usize {
    match format {
        vk::Format::R8G8B8A8_UNORM | vk::Format::B8G8R8A8_UNORM | vk::Format::R16G16B16A16_SFLOAT => 4,
        _ => 1,
    }
}

/// Texels as logical RGBA floats (channels the format lacks are NaN). BGRA8 is stored B, G, R, A.
fn decode(format: vk::Format, bytes: &[u8]) -> Vec<[f32; 4]> {
    assert_eq!(bytes.len(), N * texel_bytes(format), "{format:?}: readback size");
    let un = |b: u8| b as f32 / 255.0;
    let half = |i: usize| f16_bits_to_f32(u16::from_ne_bytes([bytes[i], bytes[i + 1]]));
    let full = |i: usize| f32::from_ne_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let nan = f32::NAN;
    (0..N)
        .map(|p| match format {
            vk::Format::R8_UNORM => [un(bytes[p]), nan, nan, nan],
            vk::Format::R8G8B8A8_UNORM => {
                let o = p * 4;
                [un(bytes[o]), un(bytes[o + 1]), un(bytes[o + 2]), un(bytes[o + 3])]
            }
            vk::Format::B8G8R8A8_UNORM => {
                let o = p * 4;
                [un(bytes[o + 2]), un(bytes[o + 1]), un(bytes[o]), un(bytes[o + 3])]
            }
            vk::Format::R16_SFLOAT => [half(p * 2), nan, nan, nan],
            vk::Format::R16G16B16A16_SFLOAT => {
                let o = p * 8;
                [half(o), half(o + 2), half(o + 4), half(o + 6)]
            }
            vk::Format::R32_SFLOAT => [full(p * 4), nan, nan, nan],
            f => panic!("no decoder for {f:?}"),
        })
        .collect()
}

/// UNORM8 texels as logical RGBA bytes.
fn rgba8(format: vk::Format, bytes: &[u8]) -> Vec<[u8; 4]> {
    assert_eq!(bytes.len(), N * 4, "{format:?}: readback size");
    bytes
        .chunks_exact(4)
        .map(|t| match format {
            vk::Format::R8G8B8A8_UNORM => [t[0], t[1], t[2], t[3]],
            vk::Format::B8G8R8A8_UNORM => [t[2], t[1], t[0], t[3]],
            f => panic!("{f:?} is not an 8-bit RGBA format"),
        })
        .collect()
}

/// The format's own rounding of a value v in [0, 1].
fn format_rounding(format: vk::Format, v: f32) -> f32 {
    match format {
        vk::Format::R8_UNORM | vk::Format::R8G8B8A8_UNORM | vk::Format::B8G8R8A8_UNORM => 0.5 / 255.0,
        vk::Format::R16_SFLOAT | vk::Format::R16G16B16A16_SFLOAT => v.abs() / 1024.0,
        _ => v.abs() * f32::EPSILON,
    }
}

fn tolerance(format: vk::Format, v: f32) -> f32 {
    1.0 / 255.0 + format_rounding(format, v)
}

/// Compares channel `c` of every texel in `channels` with `want(pixel)`; returns the largest
/// |delta|. Panics naming the first texel outside `tol(want)` and how many there are.
fn compare(
    what: &str,
    got: &[[f32; 4]],
    channels: &[usize],
    want: impl Fn(usize) -> f32,
    tol: impl Fn(f32) -> f32,
) -> f32 {
    let names = ["R", "G", "B", "A"];
    let mut worst = 0.0f32;
    let mut bad = 0usize;
    let mut first = None;
    for (p, texel) in got.iter().enumerate() {
        let w = want(p);
        for &c in channels {
            let g = texel[c];
            let delta = (g - w).abs();
            if !(delta <= tol(w)) {
                bad += 1;
                first.get_or_insert((p, c, g, w));
            }
            if delta.is_finite() {
                worst = worst.max(delta);
            } else {
                worst = f32::INFINITY;
            }
        }
    }
    if let Some((p, c, g, w)) = first {
        panic!(
            "{what}: {bad} of {} channel values differ from the expected value beyond the tolerance; first at \
             pixel ({}, {}) channel {}: got {g} want {w} (|delta| {} > tol {})",
            got.len() * channels.len(),
            p % W as usize,
            p / W as usize,
            names[c],
            (g - w).abs(),
            tol(w)
        );
    }
    worst
}

// ---------------------------------------------------------------------------------------------
// Fixture: the Room scene, a validated embedded context and its host-memory AO.
// ---------------------------------------------------------------------------------------------

fn host_ao(runner: &mut HostRunner, scene: &Scene) -> Vec<f32> {
    let (ao, _) = runner.run(scene, &RunConfig::new(VALLEYS, None)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ao.len(), N, "host AO size");
    assert!(ao.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)), "host AO of {:?} leaves [0, 1]", scene.kind);
    let min = ao.iter().cloned().fold(f32::INFINITY, f32::min);
    let max = ao.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
    let occluded = ao.iter().filter(|&&v| v < 0.95).count();
    assert!(
        max - min > 0.1 && occluded > N / 100,
        "host AO of {:?} is nearly flat (min {min}, max {max}, {occluded} texels < 0.95): the comparisons would prove little",
        scene.kind
    );
    ao
}

/// Resize for `format` (SUCCESS expected).
fn resize(desc: &AO_DESC, what: &str) {
    expect_code(AO_Resize(desc), Rc::AO_RETURN_CODE_SUCCESS, &format!("AO_Resize ({what})"));
}

/// An output image of `format` after a Resize for it (SUCCESS expected).
fn output_for(eng: &mut Engine, desc: &mut AO_DESC, format: vk::Format, what: &str) -> Img {
    desc.m_RtvOutputFormat = format;
    resize(desc, what);
    eng.output(format)
}

/// One test's set-up: the GPU lock, a validated embedded context configured for `kind`, its
/// host-memory AO, and the engine on the context's device with the scene's depth image.
/// Fields drop in order: the engine's objects go before the runner releases the device.
struct Fixture {
    eng: Engine,
    depth: Img,
    runner: HostRunner,
    scene: Scene,
    ao: Vec<f32>,
    start: Instant,
    validation_before: u32,
    _gpu: MutexGuard<'static, ()>,
}

impl Fixture {
    fn new(kind: SceneKind, depth_format: vk::Format) -> Fixture {
        let gpu = gpu_lock();
        let start = Instant::now();
        let scene = scenes::render(kind, W, H);
        let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
        let validation_before = AO_GetValidationMessageCount();
        let ao = host_ao(&mut runner, &scene);
        let mut eng = Engine::attach(&runner.desc, W, H);
        let depth = eng.depth_image(depth_format, &scene.depth);
        Fixture { eng, depth, runner, scene, ao, start, validation_before, _gpu: gpu }
    }

    /// The engine, the desc, the depth image and the host AO, borrowed together.
    fn parts(&mut self) -> (&mut Engine, &mut AO_DESC, Img, &[f32]) {
        (&mut self.eng, &mut self.runner.desc, self.depth, &self.ao)
    }

    /// `test` on a new fixture's parts, then `finish`.
    fn run(kind: SceneKind, depth_format: vk::Format, name: &str, test: impl FnOnce(&mut Engine, &mut AO_DESC, Img, &[f32])) {
        let mut fx = Fixture::new(kind, depth_format);
        let (eng, desc, depth, ao) = fx.parts();
        test(eng, desc, depth, ao);
        fx.finish(name);
    }

    /// Destroys the engine's objects, then fails on any validation message since `new`.
    fn finish(self, name: &str) {
        let Fixture { eng, runner, start, validation_before, .. } = self;
        drop(eng);
        let after = AO_GetValidationMessageCount();
        eprintln!("{name}: {:.2} s, validation messages {after}", start.elapsed().as_secs_f64());
        assert_eq!(after, validation_before, "{name}: {} validation message(s) during the test", after - validation_before);
        drop(runner);
    }
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

/// Every supported format, output image from UNDEFINED and from a cleared TRANSFER_DST_OPTIMAL,
/// matches the host-memory AO in every channel it has.
#[test]
fn every_output_format_matches_host_memory() {
    Fixture::run(SceneKind::Room, vk::Format::R32_SFLOAT, "every_output_format_matches_host_memory", |eng, desc, depth, ao| {
        for format in OUTPUT_FORMATS {
            let out = output_for(eng, desc, format, &format!("{format:?}"));
            let channels: Vec<usize> = (0..channel_count(format)).collect();
            // A sentinel the AO cannot take (AO >= 1 - m_LinearIntensity = 0.4 here; floats: < 0).
            let sentinel = if format_rounding(format, 1.0) > 1e-3 { 3.0 / 255.0 } else { -3.0 };
            let cases = [
                ("from UNDEFINED", vk::ImageLayout::UNDEFINED, None),
                ("from a cleared TRANSFER_DST_OPTIMAL", vk::ImageLayout::TRANSFER_SRC_OPTIMAL, Some([sentinel; 4])),
            ];
            for (case, old, clear) in cases {
                let what = format!("{format:?} {case}");
                let bytes = eng.render_frame(desc, &depth, &out, old, clear, &what);
                let texels = decode(format, &bytes);
                let worst = compare(&what, &texels, &channels, |p| ao[p], |v| tolerance(format, v));
                eprintln!("  {what}: {} channel(s), max |engine - host| = {worst:.3e}", channels.len());
            }
        }
    });
}

/// A D32_SFLOAT depth image (depth-aspect view) gives the same AO as the host path's R32_SFLOAT.
#[test]
fn d32_depth_view_matches_host_memory() {
    Fixture::run(SceneKind::Room, vk::Format::D32_SFLOAT, "d32_depth_view_matches_host_memory", |eng, desc, depth, ao| {
        let format = vk::Format::R32_SFLOAT;
        let out = output_for(eng, desc, format, "R32_SFLOAT");
        let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "D32 depth");
        let worst = compare("D32_SFLOAT depth -> R32_SFLOAT", &decode(format, &bytes), &[0], |p| ao[p], |v| tolerance(format, v));
        eprintln!("  D32_SFLOAT depth: max |engine - host| = {worst:.3e}");
    });
}

/// R8G8_UNORM, R32G32B32A32_UINT and D32_SFLOAT are refused at Resize; the context keeps its
/// previous output (Render with the old format works without a new Resize) and renders
/// correctly after a Resize back.
#[test]
fn unsupported_formats_are_refused_at_resize() {
    Fixture::run(SceneKind::Room, vk::Format::R32_SFLOAT, "unsupported_formats_are_refused_at_resize", |eng, desc, depth, ao| {
        let good = vk::Format::R8G8B8A8_UNORM;
        let all = [0, 1, 2, 3];
        let out = output_for(eng, desc, good, "R8G8B8A8_UNORM");
        let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "before the refused formats");
        compare("RGBA8 before the refused formats", &decode(good, &bytes), &all, |p| ao[p], |v| tolerance(good, v));

        for bad in [vk::Format::R8G8_UNORM, vk::Format::R32G32B32A32_UINT, vk::Format::D32_SFLOAT] {
            desc.m_RtvOutputFormat = bad;
            expect_code(AO_Resize(desc), Rc::AO_RETURN_CODE_UNSUPPORTED_FORMAT, &format!("AO_Resize with m_RtvOutputFormat {bad:?}"));
            // Render with the refused format is refused too and records nothing (the views
            // are the RGBA8 ones: the library must refuse on the format before it uses them).
            let cmd = eng.begin();
            engine::point(desc, cmd, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
            let rc = AO_Render(desc);
            eng.submit_wait(&[cmd]);
            assert!(
                rc == Rc::AO_RETURN_CODE_UNSUPPORTED_FORMAT || rc == Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
                "AO_Render with the refused m_RtvOutputFormat {bad:?} returned {} (UNSUPPORTED_FORMAT or RESIZE_REQUIRED expected)",
                code_name(rc)
            );
        }

        // "On failure the context keeps what it had": the RGBA8 output still renders, no Resize.
        desc.m_RtvOutputFormat = good;
        let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            Some([0.0; 4]), "RGBA8 after the refused Resizes, no new Resize");
        compare("RGBA8 after the refused Resizes (no Resize)", &decode(good, &bytes), &all, |p| ao[p], |v| tolerance(good, v));

        // And after a Resize back.
        resize(desc, "back to R8G8B8A8_UNORM");
        let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            Some([0.0; 4]), "RGBA8 after the Resize back");
        let worst = compare("RGBA8 after the Resize back", &decode(good, &bytes), &all, |p| ao[p], |v| tolerance(good, v));
        eprintln!("  RGBA8 after the Resize back: max |engine - host| = {worst:.3e}");

        // A supported format that this Resize did not build: RESIZE_REQUIRED, nothing recorded.
        desc.m_RtvOutputFormat = vk::Format::B8G8R8A8_UNORM;
        eng.render_refused(desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "m_RtvOutputFormat changed from R8G8B8A8_UNORM to B8G8R8A8_UNORM without Resize");
        desc.m_RtvOutputFormat = good;
    });
}

/// m_OutputChannelsFlag: G only leaves R, B, A as cleared; 0 writes all four (AMD's meaning,
/// the same configuration as 0xF); R only on BGRA8 writes the logical R (memory byte 2).
#[test]
fn channel_mask_writes_only_the_masked_channels() {
    Fixture::run(SceneKind::Room, vk::Format::R32_SFLOAT, "channel_mask_writes_only_the_masked_channels", |eng, desc, depth, ao| {
        let clear_bytes = [10u8, 20, 30, 40];
        let clear = clear_bytes.map(|b| b as f32 / 255.0);
        let names = ["R", "G", "B", "A"];

        for (format, mask) in [
            (vk::Format::R8G8B8A8_UNORM, 2u32),
            (vk::Format::R8G8B8A8_UNORM, 0),
            (vk::Format::B8G8R8A8_UNORM, 1),
            (vk::Format::B8G8R8A8_UNORM, 0b1010),
        ] {
            desc.m_OutputChannelsFlag = mask;
            let out = output_for(eng, desc, format, &format!("{format:?} mask {mask:#x}"));
            let what = format!("{format:?} mask {mask:#x}");
            let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, Some(clear), &what);
            let written: Vec<usize> = (0..4).filter(|c| mask == 0 || mask & (1 << c) != 0).collect();
            let kept: Vec<usize> = (0..4).filter(|c| !written.contains(c)).collect();
            for (p, t) in rgba8(format, &bytes).iter().enumerate() {
                for &c in &kept {
                    assert_eq!(
                        t[c], clear_bytes[c],
                        "{what}: channel {} outside the mask changed at pixel ({}, {}): {} instead of the cleared {}",
                        names[c], p % W as usize, p / W as usize, t[c], clear_bytes[c]
                    );
                }
            }
            let worst = compare(&what, &decode(format, &bytes), &written, |p| ao[p], |v| tolerance(format, v));
            eprintln!("  {what}: written {:?}, kept {:?} exactly, max |engine - host| = {worst:.3e}",
                written.iter().map(|&c| names[c]).collect::<Vec<_>>(), kept.iter().map(|&c| names[c]).collect::<Vec<_>>());

            if mask == 0 {
                // 0 and 0xF are the same configuration: no Resize needed between them.
                desc.m_OutputChannelsFlag = 0xF;
                let bytes15 = eng.render_frame(desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    Some(clear), &format!("{format:?} mask 0xF after a Resize with mask 0"));
                assert!(bytes15 == bytes, "{format:?}: mask 0xF after a Resize with mask 0 wrote something else than mask 0");
            }
        }
        desc.m_OutputChannelsFlag = 0xF;
    });
}

/// A multiplying blend state: each channel == clear * AO. Changing the state's content (through
/// the same pointer), its write mask, dropping it, or changing the channel mask without a
/// blend state, all without Resize: RESIZE_REQUIRED with nothing recorded. The same content at
/// another address is the same configuration.
#[test]
fn blend_state_multiplies_and_is_checked_at_render() {
    let mut fx = Fixture::new(SceneKind::Room, vk::Format::R32_SFLOAT);
    let multiply = vk::PipelineColorBlendAttachmentState {
        blend_enable: vk::TRUE,
        src_color_blend_factor: vk::BlendFactor::DST_COLOR,
        dst_color_blend_factor: vk::BlendFactor::ZERO,
        color_blend_op: vk::BlendOp::ADD,
        src_alpha_blend_factor: vk::BlendFactor::DST_COLOR,
        dst_alpha_blend_factor: vk::BlendFactor::ZERO,
        alpha_blend_op: vk::BlendOp::ADD,
        color_write_mask: vk::ColorComponentFlags::RGBA,
    };
    // The library reads the state through the desc's pointer: keep it at a fixed address and
    // change it only through that pointer.
    let mut owned = Box::new(multiply);
    let blend: *mut vk::PipelineColorBlendAttachmentState = &mut *owned;
    {
        let (eng, desc, depth, ao) = fx.parts();
        let format = vk::Format::R8G8B8A8_UNORM;
        let clear_bytes = [200u8, 100, 50, 255];
        let clear = clear_bytes.map(|b| b as f32 / 255.0);
        desc.m_pOutputBlendState = blend;
        let out = output_for(eng, desc, format, "RGBA8 with the multiply blend state");
        let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, Some(clear), "multiply blend");
        let texels = decode(format, &bytes);
        let mut worst = 0.0f32;
        for c in 0..4 {
            let what = format!("multiply blend into ({}, {}, {}, {})/255", clear_bytes[0], clear_bytes[1], clear_bytes[2], clear_bytes[3]);
            worst = worst.max(compare(&what, &texels, &[c], |p| clear[c] * ao[p], |_| 2.0 / 255.0));
        }
        eprintln!("  multiply blend: max |engine - clear * host| = {worst:.3e}");

        // Changed content through the same pointer: RESIZE_REQUIRED, nothing recorded.
        unsafe { (*blend).dst_color_blend_factor = vk::BlendFactor::ONE };
        eng.render_refused(desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state's dst colour factor changed to ONE without Resize");
        unsafe { *blend = multiply };
        unsafe { (*blend).color_write_mask = vk::ColorComponentFlags::R };
        eng.render_refused(desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state's write mask changed to R without Resize");
        unsafe { *blend = multiply };
        desc.m_pOutputBlendState = std::ptr::null();
        eng.render_refused(desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state pointer set to NULL without Resize");

        // The same content at another address renders (the state is compared, not the pointer).
        let copy = multiply;
        desc.m_pOutputBlendState = &copy;
        let again = eng.render_frame(desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, Some(clear),
            "the same blend state at another address");
        assert!(again == bytes, "the same blend state at another address wrote something else");

        // No blend state: changing the channel mask without Resize is refused too.
        desc.m_pOutputBlendState = std::ptr::null();
        desc.m_OutputChannelsFlag = 0xF;
        resize(desc, "RGBA8 without blend state, mask 0xF");
        let plain = eng.render_frame(desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, Some(clear), "RGBA8 mask 0xF");
        compare("RGBA8 mask 0xF after the blend state", &decode(format, &plain), &[0, 1, 2, 3], |p| ao[p], |v| tolerance(format, v));
        desc.m_OutputChannelsFlag = 2;
        eng.render_refused(desc, &depth, &out, &plain, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "m_OutputChannelsFlag changed from 0xF to G without Resize");
        // A blend state appearing without Resize is refused as well.
        desc.m_OutputChannelsFlag = 0xF;
        desc.m_pOutputBlendState = blend;
        eng.render_refused(desc, &depth, &out, &plain, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "blend state set without Resize");
        desc.m_pOutputBlendState = std::ptr::null();
    }
    drop(owned);
    fx.finish("blend_state_multiplies_and_is_checked_at_render");
}

/// Two frames in flight: AO_Render recorded into two command buffers (different depth images:
/// Room and Stairs, different output images), both submitted before either is waited on. Each
/// output must hold its own scene's AO (the library's AO image is shared between them).
#[test]
fn two_frames_in_flight() {
    let mut fx = Fixture::new(SceneKind::Room, vk::Format::R32_SFLOAT);
    let stairs = scenes::render(SceneKind::Stairs, W, H);
    assert_eq!(fx.scene.camera, stairs.camera, "both scenes must share the camera (one desc)");
    let ao_stairs = host_ao(&mut fx.runner, &stairs);
    let depth_stairs = fx.eng.depth_image(vk::Format::R32_SFLOAT, &stairs.depth);
    {
        let (eng, desc, depth_room, ao_room) = fx.parts();
        let differing = ao_room.iter().zip(&ao_stairs).filter(|(a, b)| (*a - *b).abs() > 4.0 / 255.0).count();
        assert!(differing > N / 10, "Room and Stairs AO differ in only {differing} texels: a mix-up would go unnoticed");
        let format = vk::Format::R8G8B8A8_UNORM;
        desc.m_RtvOutputFormat = format;
        resize(desc, "RGBA8");
        let frames = [("Room", &depth_room, ao_room), ("Stairs", &depth_stairs, &ao_stairs[..])];
        for round in 0..2 {
            let mut cmds = Vec::new();
            let mut reads = Vec::new();
            for (name, depth, _) in frames {
                let out = eng.output(format);
                let cmd = eng.begin();
                engine::point(desc, cmd, depth, &out, vk::ImageLayout::UNDEFINED);
                expect_code(AO_Render(desc), Rc::AO_RETURN_CODE_SUCCESS, &format!("AO_Render ({name}, round {round})"));
                reads.push(eng.readback(cmd, &out));
                cmds.push(cmd);
            }
            eng.submit_wait(&cmds);
            for ((name, _, ao), buf) in frames.iter().zip(&reads) {
                let what = format!("frame in flight {name}, round {round}");
                let worst = compare(&what, &decode(format, &eng.bytes(buf)), &[0, 1, 2, 3], |p| ao[p], |v| tolerance(format, v));
                eprintln!("  {what}: max |engine - host| = {worst:.3e}");
            }
        }
    }
    fx.finish("two_frames_in_flight");
}

/// AO_Render returns RESIZE_REQUIRED when the output format or mask differs from the last
/// AO_Resize, even when the host-memory path has built a pipeline for that configuration.
#[test]
fn host_paths_output_configuration_still_needs_resize() {
    Fixture::run(SceneKind::Room, vk::Format::R32_SFLOAT, "host_paths_output_configuration_still_needs_resize", |eng, desc, depth, _ao| {
        let format = vk::Format::R32_SFLOAT;
        desc.m_OutputChannelsFlag = 1;
        let out = output_for(eng, desc, format, "R32_SFLOAT mask R");
        let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "R32_SFLOAT mask R");
        desc.m_RtvOutputFormat = vk::Format::R8G8B8A8_UNORM;
        desc.m_OutputChannelsFlag = 0xF;
        resize(desc, "R8G8B8A8_UNORM mask 0xF");
        desc.m_RtvOutputFormat = format;
        desc.m_OutputChannelsFlag = 1;
        eng.render_refused(desc, &depth, &out, &bytes, Rc::AO_RETURN_CODE_RESIZE_REQUIRED,
            "R32_SFLOAT mask R after AO_Resize built R8G8B8A8_UNORM mask 0xF");
        desc.m_OutputChannelsFlag = 0xF;
    });
}

/// m_EnableCapture on the engine path: the frame's depth and output are copied in its own
/// command buffer, AO_Render does not wait, and the next call on the context writes the files.
/// The captured AO is the engine image's R32 values bit for bit, the captured depth the
/// engine's, and the capture replays through the host path to the same AO.
#[test]
fn capture_of_an_engine_frame_replays_exactly() {
    let mut fx = Fixture::new(SceneKind::Room, vk::Format::D32_SFLOAT);
    let root = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("capture-engine-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::env::set_var(amd_ao::capture::ENV_CAPTURE_DIR, &root);
    let scene_depth = fx.scene.depth.clone();
    {
        let (eng, desc, depth, _) = fx.parts();
        let format = vk::Format::R32_SFLOAT;
        let out = output_for(eng, desc, format, "R32_SFLOAT");
        desc.m_EnableCapture = true;
        let captured = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "captured frame");
        assert!(!root.join("capture_0000").exists(), "AO_Render itself writes no file");
        desc.m_EnableCapture = false;
        eng.render_frame(desc, &depth, &out, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, None, "next frame");
        let dir = root.join("capture_0000");
        let c = amd_ao::testkit::replay::load(&dir).unwrap_or_else(|e| panic!("{e}"));
        assert!(!root.join("capture_0001").exists(), "only the flagged frame is captured");
        let engine: Vec<f32> = decode(format, &captured).iter().map(|t| t[0]).collect();
        assert_eq!(c.ao.len(), N);
        assert!(c.ao.iter().zip(&engine).all(|(a, b)| a.to_bits() == b.to_bits()), "captured AO = the engine image's values");
        assert!(c.depth.iter().zip(&scene_depth).all(|(a, b)| a.to_bits() == b.to_bits()), "captured depth = the engine's");
        for f in ["desc.txt", "depth.png", "ao.png"] {
            assert!(dir.join(f).is_file(), "{f}");
        }
        let r = amd_ao::testkit::replay::replay(&dir).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.max_abs, 0.0, "replay through the host path: {r:?}");
    }
    std::env::remove_var(amd_ao::capture::ENV_CAPTURE_DIR);
    fx.finish("capture_of_an_engine_frame_replays_exactly");
}
