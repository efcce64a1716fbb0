//! GTAO (m_Technique GTAO) on the GPU against its CPU f64 reference (`testkit::gtao_ref`),
//! through the host path and the engine path, with validation on and no message allowed: both
//! thickness modes, given normals in each decode and normals from depth, slice and step counts,
//! forward / reversed / reversed-infinite depth, perspective / orthographic, both FOV modes, the
//! falloff, intensity and power, the discard distance and fade (sky and discarded pixels exactly
//! 1), both resolutions (m_GtaoResolution FULL and HALF, the reference's own upsample), and the frame index (0 and not 0 give different noise, each matching the reference).
//!
//! Tolerance. The GPU computes in f32 what the reference computes in f64 and writes R8: a pixel
//! off by up to 1/255 (the quantisation, 0.5/255, plus f32 rounding) is exact. A few pixels
//! differ by more because of discrete decisions whose inputs sit on a boundary within f32
//! rounding: the pixel a step lands on (floor of a coordinate), whether a sector's centre is
//! inside an occluder's arc, and which neighbour the depth normal takes when both are equally
//! far in depth (flat ground seen head-on). Each such flip moves a pixel by one sample's share,
//! so we allow 2/255 everywhere except at most 1 % of the pixels, and require the mean
//! |difference| to stay below 0.35/255 (the quantisation alone gives about 0.25/255).

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::hdao::{Camera, FovMode, NormalDecode};
use amd_ao::settings::{GtaoParams, GtaoResolution};
use amd_ao::testkit::engine::Engine;
use amd_ao::testkit::gtao_ref::{gtao, GtaoInput};
use amd_ao::testkit::runner::{default_gtao, HostRunner};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use ash::vk;
use std::sync::{Mutex, MutexGuard};

const W: u32 = 160;
const H: u32 = 90;

static GPU: Mutex<()> = Mutex::new(());

fn gpu_lock() -> MutexGuard<'static, ()> {
    GPU.lock().unwrap_or_else(|p| p.into_inner())
}

/// One configuration: the depth as fed, its conventions, the normals as fed, the GTAO fields.
#[derive(Clone)]
struct Case {
    name: String,
    depth: Vec<f32>,
    camera: Camera,
    reversed: bool,
    ortho: bool,
    fov_mode: FovMode,
    normals: Option<(NormalDecode, Vec<[f32; 4]>)>,
    params: GtaoParams,
    /// Layer 0's m_ViewDistanceFade and m_ViewDistanceDiscard.
    fade: f32,
    discard: f32,
}

impl Case {
    fn new(name: &str, scene: &Scene) -> Case {
        Case {
            name: name.into(),
            depth: scene.depth.clone(),
            camera: scene.camera,
            reversed: false,
            ortho: false,
            fov_mode: FovMode::Exact,
            normals: None,
            params: default_gtao(),
            fade: amd_ao::settings::default_desc().m_ViewDistanceFade[0],
            discard: amd_ao::settings::default_desc().m_ViewDistanceDiscard[0],
        }
    }

    fn with(mut self, f: impl FnOnce(&mut Case)) -> Case {
        f(&mut self);
        self
    }

    fn normals(mut self, scene: &Scene, decode: NormalDecode) -> Case {
        let fed = match decode {
            NormalDecode::Signed => scene.normals.clone(),
            // AMD's n − 0.5 of a unorm-encoded normal is n / 2: the same direction.
            NormalDecode::Unorm | NormalDecode::Amd => scenes::encode_normals_unorm(&scene.normals),
        };
        self.normals = Some((decode, fed));
        self
    }

    fn configure(&self, d: &mut AO_DESC) {
        d.m_SrvSize = AO_UINT2 { x: W, y: H };
        d.m_Camera = AO_CAMERA {
            m_Fov: self.camera.fov,
            m_Aspect: self.camera.aspect,
            m_NearPlane: self.camera.near,
            m_FarPlane: self.camera.far,
        };
        d.m_DepthConvention = self.reversed as u32;
        d.m_Projection = self.ortho as u32;
        d.m_FovMode = (self.fov_mode == FovMode::Exact) as u32;
        d.m_NormalOption = self.normals.is_some() as u32;
        d.m_NormalDecode = self.normals.as_ref().map(|n| n.0.index()).unwrap_or(0);
        d.m_ViewDistanceFade[0] = self.fade;
        d.m_ViewDistanceDiscard[0] = self.discard;
        amd_ao::testkit::runner::set_gtao(d, &self.params);
    }

    fn reference(&self) -> Vec<f64> {
        gtao(&GtaoInput {
            width: W,
            height: H,
            depth: &self.depth,
            normals: self.normals.as_ref().map(|n| n.1.as_slice()),
            decode: self.normals.as_ref().map(|n| n.0).unwrap_or(NormalDecode::Amd),
            normal_space: Default::default(),
            camera: self.camera,
            fov_mode: self.fov_mode,
            reversed: self.reversed,
            ortho: self.ortho,
            params: self.params,
            fade: self.fade,
            discard: self.discard,
            center: [0.0, 0.0],
        })
    }
}

/// Fails unless `gpu` is within the stated tolerance of `reference`; returns (max, mean) |diff|.
/// What most tests start from: the GPU lock (held while the guard lives), a host runner and
/// the room scene.
fn room_setup() -> (MutexGuard<'static, ()>, HostRunner, Scene) {
    let gpu = gpu_lock();
    let runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    (gpu, runner, scenes::render(SceneKind::Room, W, H))
}

fn compare(what: &str, gpu: &[f32], reference: &[f64]) -> (f64, f64) {
    assert_eq!(gpu.len(), reference.len());
    let diffs: Vec<f64> = gpu.iter().zip(reference).map(|(&g, &r)| (g as f64 - r).abs()).collect();
    let max = diffs.iter().cloned().fold(0.0, f64::max);
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    let beyond = diffs.iter().filter(|&&d| d > 2.0 / 255.0).count();
    let occluded = reference.iter().filter(|&&r| r < 0.9).count();
    eprintln!(
        "  {what}: max {:.2}/255, mean {:.3}/255, {beyond} px > 2/255, {occluded} px < 0.9",
        max * 255.0,
        mean * 255.0
    );
    assert!(occluded > gpu.len() / 50, "{what}: the reference is nearly white ({occluded} px < 0.9): the comparison proves little");
    assert!(beyond * 100 <= gpu.len(), "{what}: {beyond} of {} pixels differ by more than 2/255 (max {:.1}/255)", gpu.len(), max * 255.0);
    assert!(mean <= 0.35 / 255.0, "{what}: mean |GPU - reference| {:.3}/255", mean * 255.0);
    (max, mean)
}

/// Sky and discarded pixels (no sample taken) are exactly 1 on the GPU.
fn check_skipped(what: &str, gpu: &[f32], skipped: &[bool]) {
    let wrong = gpu.iter().zip(skipped).filter(|(&g, &s)| s && g != 1.0).count();
    assert!(skipped.iter().any(|&s| s), "{what}: no pixel is sky or discarded");
    assert_eq!(wrong, 0, "{what}: {wrong} sky or discarded pixels are not exactly 1");
}

fn host_run(runner: &mut HostRunner, case: &Case) -> Vec<f32> {
    case.configure(&mut runner.desc);
    let mut out = vec![f32::NAN; (W * H) as usize];
    let nptr = case.normals.as_ref().map(|n| n.1.as_ptr() as *const f32).unwrap_or(std::ptr::null());
    let rc = AO_RenderHostMemory(&runner.desc, case.depth.as_ptr(), nptr, out.as_mut_ptr());
    assert_eq!(rc, AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS, "{}: AO_RenderHostMemory returned {}", case.name, code_name(rc));
    out
}

/// View z of the scene's (standard, finite-far) depth, in f64.
fn view_z(scene: &Scene, d: f32) -> f64 {
    let (n, f) = (scene.camera.near as f64, scene.camera.far as f64);
    n * f / (f - d as f64 * (f - n))
}

fn cases(scene: &Scene) -> Vec<Case> {
    let near = scene.camera.near;
    vec![
        Case::new("bitmask 0.25, normals from depth", scene).with(|c| c.params.thickness = 0.25),
        Case::new("classic horizons, normals from depth", scene).with(|c| c.params.thickness = 0.0),
        Case::new("bitmask 0.25, signed normals", scene).normals(scene, NormalDecode::Signed).with(|c| c.params.thickness = 0.25),
        Case::new("default (classic), signed normals", scene).normals(scene, NormalDecode::Signed),
        Case::new("classic, unorm normals", scene).normals(scene, NormalDecode::Unorm).with(|c| c.params.thickness = 0.0),
        Case::new("bitmask 0.1, AMD-decoded normals", scene).normals(scene, NormalDecode::Amd).with(|c| c.params.thickness = 0.1),
        Case::new("1 slice x 1 step", scene).with(|c| {
            c.params.slices = 1;
            c.params.steps = 1;
        }),
        Case::new("8 slices x 12 steps, no falloff, classic", scene).with(|c| {
            c.params.slices = 8;
            c.params.steps = 12;
            c.params.falloff = 0.0;
            c.params.thickness = 0.0;
        }),
        Case::new("falloff 1, intensity 1.5, power 2, radius 1.5, bitmask 0.3", scene).with(|c| {
            c.params.thickness = 0.3;
            c.params.falloff = 1.0;
            c.params.intensity = 1.5;
            c.params.power = 2.0;
            c.params.radius = 1.5;
        }),
        Case::new("reversed depth, bitmask 0.25", scene).with(|c| {
            c.reversed = true;
            c.params.thickness = 0.25;
            c.depth = scene.depth.iter().map(|&d| 1.0 - d).collect();
        }),
        Case::new("reversed infinite depth, classic", scene).with(|c| {
            c.reversed = true;
            c.camera.far = f32::INFINITY;
            c.params.thickness = 0.0;
            c.depth = scene.depth.iter().map(|&d| (near as f64 / view_z(scene, d)) as f32).collect();
        }),
        // The scene's view z as orthographic depth over [0.1, 20] (sky stays 1), the view
        // volume as tall as the perspective frustum at z = 5.
        Case::new("orthographic", scene).with(|c| {
            c.ortho = true;
            c.camera.near = 0.1;
            c.camera.far = 20.0;
            c.camera.fov = 10.0 * (scene.camera.fov * 0.5).tan();
            c.depth = scene
                .depth
                .iter()
                .map(|&d| if d >= 1.0 { 1.0 } else { (((view_z(scene, d) - 0.1) / 19.9) as f32).min(1.0) })
                .collect();
        }),
        Case::new("AMD FOV mode", scene).with(|c| c.fov_mode = FovMode::Amd),
        // Discarded beyond z = 6 (tiles left out by the classification read 1), faded from 4.
        Case::new("discard 6, fade from 4", scene).with(|c| {
            c.fade = 4.0;
            c.discard = 6.0;
        }),
        Case::new("frame 7", scene).with(|c| c.params.frame = 7),
        Case::new("no denoiser, classic", scene).with(|c| {
            c.params.denoise = 0;
            c.params.thickness = 0.0;
        }),
        Case::new("1 denoiser pass, signed normals", scene).normals(scene, NormalDecode::Signed).with(|c| c.params.denoise = 1),
        Case::new("3 denoiser passes, 2x3, bitmask 0.5", scene).with(|c| {
            c.params.denoise = 3;
            c.params.thickness = 0.5;
            c.params.slices = 2;
            c.params.steps = 3;
        }),
    ]
}

/// Every case of `cases` on both scenes at one resolution (m_GtaoResolution).
fn host_path_matches_the_reference(half: bool) {
    let _gpu = gpu_lock();
    let mut runner = HostRunner::new(true).unwrap_or_else(|e| panic!("{e}"));
    let before = AO_GetValidationMessageCount();
    for kind in [SceneKind::Room, SceneKind::Stairs] {
        let scene = scenes::render(kind, W, H);
        let mut frame0 = None;
        for mut case in cases(&scene) {
            case.params.resolution = if half { GtaoResolution::Half } else { GtaoResolution::Full };
            case.name = format!("{}{}", case.name, if half { ", half resolution" } else { "" });
            let got = host_run(&mut runner, &case);
            compare(&format!("{kind:?} {}", case.name), &got, &case.reference());
            if case.name.starts_with("discard") {
                let skipped: Vec<bool> = scene.depth.iter().map(|&d| d >= 1.0 || view_z(&scene, d) > 6.0).collect();
                check_skipped(&case.name, &got, &skipped);
            } else if kind == SceneKind::Stairs && !case.reversed && !case.ortho {
                let sky: Vec<bool> = case.depth.iter().map(|&d| d >= 1.0).collect();
                check_skipped(&case.name, &got, &sky);
            }
            if case.name.starts_with("bitmask 0.25") {
                frame0 = Some(got);
            } else if case.name.starts_with("frame 7") {
                let a = frame0.as_ref().expect("the frame-0 case runs first");
                let differ = a.iter().zip(&got).filter(|(x, y)| x != y).count();
                assert!(differ * 10 > got.len(), "{kind:?}: frame 7's noise changed only {differ} pixels");
            }
        }
    }
    assert_eq!(AO_GetValidationMessageCount(), before, "validation messages");
}

#[test]
fn host_path_matches_the_reference_in_every_option() {
    host_path_matches_the_reference(false);
}

/// m_GtaoResolution HALF: the horizon pass and the denoiser on the pixels (2x, 2y), then the
/// depth-aware upsample, against the reference's own half-resolution path; sky and discarded
/// pixels stay exactly 1.
#[test]
fn half_resolution_matches_the_reference_in_every_option() {
    host_path_matches_the_reference(true);
}

#[test]
fn same_frame_index_gives_the_same_image() {
    let (_gpu, mut runner, scene) = room_setup();
    let case = Case::new("frame 3", &scene).with(|c| c.params.frame = 3);
    let a = host_run(&mut runner, &case);
    let b = host_run(&mut runner, &case);
    assert!(a == b, "two renders of frame 3 differ");
}

#[test]
fn engine_path_matches_the_reference() {
    let (_gpu, mut runner, scene) = room_setup();
    let before = AO_GetValidationMessageCount();
    {
        let mut eng = Engine::attach(&runner.desc, W, H);
        for case in [
            Case::new("engine: bitmask, normals from depth", &scene).with(|c| c.params.thickness = 0.25),
            Case::new("engine: classic, frame 5", &scene).with(|c| {
                c.params.thickness = 0.0;
                c.params.frame = 5;
            }),
            Case::new("engine: half resolution, 3 denoiser passes", &scene).with(|c| {
                c.params.resolution = GtaoResolution::Half;
                c.params.denoise = 3;
            }),
            Case::new("engine: half resolution, no denoiser", &scene).with(|c| {
                c.params.resolution = GtaoResolution::Half;
                c.params.denoise = 0;
            }),
        ] {
            let depth = eng.depth_image(vk::Format::D32_SFLOAT, &case.depth);
            let out = eng.output(vk::Format::R32_SFLOAT);
            let desc = &mut runner.desc;
            case.configure(desc);
            desc.m_RtvOutputFormat = vk::Format::R32_SFLOAT;
            assert_eq!(AO_Resize(desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS, "{}: AO_Resize", case.name);
            let bytes = eng.render_frame(desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, &case.name);
            let got: Vec<f32> = bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
            compare(&case.name, &got, &case.reference());
        }
    }
    assert_eq!(AO_GetValidationMessageCount(), before, "validation messages");
}

#[test]
fn technique_switch_and_bad_fields() {
    let (_gpu, mut runner, scene) = room_setup();
    let case = Case::new("gtao", &scene);
    let g = host_run(&mut runner, &case);
    // Back to HDAO on the same context: HDAO's own output, unlike GTAO's.
    runner.desc.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_HDAO as u32;
    let mut h = vec![0.0f32; (W * H) as usize];
    let rc = AO_RenderHostMemory(&runner.desc, case.depth.as_ptr(), std::ptr::null(), h.as_mut_ptr());
    assert_eq!(rc, AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    assert!(g != h, "HDAO and GTAO gave the same image");
    // A GTAO field out of range is refused with nothing written.
    case.configure(&mut runner.desc);
    runner.desc.m_SliceCount = 0;
    let mut out = vec![-1.0f32; (W * H) as usize];
    let rc = AO_RenderHostMemory(&runner.desc, case.depth.as_ptr(), std::ptr::null(), out.as_mut_ptr());
    assert_eq!(rc, AO_RETURN_CODE::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert!(out.iter().all(|&v| v == -1.0), "a refused call wrote the output");
}

