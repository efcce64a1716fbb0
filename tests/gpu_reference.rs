//! GPU against the CPU reference, through the C entry points on the embedded device
//! (lavapipe in CI) with VK_LAYER_KHRONOS_validation on; every test fails on any validation
//! message. Tolerances: max |Δ| ≤ 2/255 and mean |Δ| ≤ 0.5/255 against the
//! reference interval (`testkit::reference::AoRange`: ties of the f32 accept test are intervals).
//!
//! The reference derives its camera from the desc values itself (`reference::RefCamera`), so
//! these tests see a wrong camera constant in the library. Tried by hand on lavapipe, each
//! change made in `hdao::CameraConstants` and then undone:
//! - view y pointing down (`tan_half_fov_v` negated): the depth-only cases still match
//!   exactly (the scene is mirrored, and distances and angles with it), but every case with
//!   normals fails, the normal's y no longer agreeing with the position's: up to 223/255 in
//!   `every_scene_size_sample_count_and_normal_option_matches_the_reference` (room 1080p) and
//!   153/255 in `decode_fov_and_parameter_variants_match_the_reference`. With the reference
//!   reading `CameraConstants` as it once did, the same change passes both.
//! - Q = far / (far + near) instead of far / (far − near): both tests fail, depth only
//!   included (up to 33/255, stairs 1080p).

use amd_ao::ffi::api::AO_GetValidationMessageCount;
use amd_ao::hdao::{FovMode, NormalDecode};
use amd_ao::testkit::metrics::{compare_to_range, compare_to_value, Stats};
use amd_ao::testkit::reference::Precision;
use amd_ao::testkit::runner::{reference_output, HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use std::sync::Mutex;

/// GPU tests run one at a time (one embedded device each, 2 cores, a process-wide env var).
static GPU: Mutex<()> = Mutex::new(());

const MAX_TOL: f64 = 2.0 / 255.0;
const MEAN_TOL: f64 = 0.5 / 255.0;

fn runner() -> HostRunner {
    HostRunner::new(true).expect("AO_Initialize on the embedded device")
}

fn assert_no_validation(what: &str) {
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages during {what}");
}

fn label(scene: &Scene, cfg: &RunConfig) -> String {
    format!(
        "{:>9} {:>4}x{:<4} {:>2} valleys normals {:<7}",
        scene.kind.name(),
        scene.width,
        scene.height,
        cfg.valleys,
        cfg.normals.map(|n| format!("{n:?}")).unwrap_or_else(|| "none".into())
    )
}

fn within(st: &Stats) -> bool {
    st.max_abs <= MAX_TOL && st.mean_abs <= MEAN_TOL
}

/// Every sample count × normal option, the sample count outermost: each permutation builds its
/// pipeline once.
fn configs() -> impl Iterator<Item = RunConfig> {
    [8, 16, 24, 32].into_iter().flat_map(|v| [None, Some(NormalDecode::Signed)].map(move |n| RunConfig::new(v, n)))
}

/// The scenes of every kind at each size.
fn scenes_at(sizes: &[(u32, u32)]) -> Vec<Scene> {
    sizes.iter().flat_map(|&(w, h)| SceneKind::all().map(move |k| scenes::render(k, w, h))).collect()
}

/// No validation message during `what`, and no case outside the tolerances.
fn assert_all_within(what: &str, failures: &[String]) {
    assert_no_validation(what);
    assert!(failures.is_empty(), "outside max 2/255 / mean 0.5/255:\n{}", failures.join("\n"));
}

/// Prints `st` under `name` and records a failure where it is outside the tolerances.
fn judge(name: String, st: &Stats, failures: &mut Vec<String>) {
    println!("{name} {st}");
    if !within(st) {
        failures.push(format!("{name} {st}"));
    }
}

/// Every scene × size × sample count × normal option, against the reference.
#[test]
fn every_scene_size_sample_count_and_normal_option_matches_the_reference() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = runner();
    println!("device: {}", r.device_name());
    let scenes = scenes_at(&[(1920, 1080), (333, 197), (64, 64)]);
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    let mut f64_report = Vec::new();
    for cfg in configs() {
        for scene in &scenes {
            let (gpu, _) = r.run(scene, &cfg).expect("render");
            let reference = reference_output(scene, &cfg, Precision::Gpu);
            let st = compare_to_range(&gpu, &reference);
            worst = worst.max(st.max_abs);
            judge(label(scene, &cfg), &st, &mut failures);
            if scene.width == 1920 {
                let all_f64 = reference_output(scene, &cfg, Precision::F64);
                f64_report.push(format!("{} vs all-f64: {}", label(scene, &cfg), compare_to_value(&gpu, &all_f64)));
            }
        }
    }
    println!("GPU against an all-f64 evaluation (no fp16 storage), reported, not asserted:");
    for line in &f64_report {
        println!("  {line}");
    }
    println!("worst max |delta| over the matrix: {:.2}/255", worst * 255.0);
    assert_all_within("the matrix", &failures);
}

/// m_WorkingPrecision AOFX2_FP16 (view z rounded to fp16 in the fused tile fill) against the
/// reference's GpuAofx2 model: every scene × two sizes × sample count × normal option, at the
/// matrix's tolerances.
#[test]
fn aofx2_working_precision_matches_the_reference() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = runner();
    r.desc.m_WorkingPrecision = amd_ao::ffi::desc::AO_WORKING_PRECISION::AO_WORKING_PRECISION_AOFX2_FP16 as u32;
    let scenes = scenes_at(&[(333, 197), (64, 64)]);
    let mut failures = Vec::new();
    for cfg in configs() {
        for scene in &scenes {
            let (gpu, _) = r.run(scene, &cfg).expect("render");
            let st = compare_to_range(&gpu, &reference_output(scene, &cfg, Precision::GpuAofx2));
            judge(format!("aofx2 {}", label(scene, &cfg)), &st, &mut failures);
        }
    }
    assert_all_within("the AOFX2_FP16 matrix", &failures);
}

/// A fronto-parallel wall has no valley: AO is 1 ± 1/255 everywhere (depth only) and away from
/// the border with normals (where AMD's clamped fetch folds the pattern back, see the README).
#[test]
fn flat_wall_is_unoccluded() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = runner();
    let scene = scenes::render(SceneKind::FlatWall, 333, 197);
    for cfg in configs() {
        let (gpu, _) = r.run(&scene, &cfg).expect("render");
        let margin = if cfg.normals.is_some() { 16 } else { 0 };
        let mut min = 1.0f32;
        for y in margin..scene.height - margin {
            for x in margin..scene.width - margin {
                min = min.min(gpu[(y * scene.width + x) as usize]);
            }
        }
        assert!(min >= 1.0 - 1.0 / 255.0, "{} valleys normals {:?}: min AO {min}", cfg.valleys, cfg.normals);
        assert!(gpu.iter().all(|v| *v <= 1.0 + 1e-6), "AO above 1");
    }
    assert_no_validation("flat wall");
}

/// Far-plane pixels (depth exactly 1) and pixels beyond the discard distance give exactly 1.
#[test]
fn far_plane_and_discarded_pixels_give_one() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = runner();
    for kind in [SceneKind::Stairs, SceneKind::Corner] {
        let scene = scenes::render(kind, 333, 197);
        let cfg = RunConfig::new(32, None);
        let (gpu, _) = r.run(&scene, &cfg).expect("render");
        let sky: Vec<usize> = (0..gpu.len()).filter(|&i| scene.depth[i] == 1.0).collect();
        assert!(!sky.is_empty(), "{kind:?} has sky");
        assert!(sky.iter().all(|&i| gpu[i] == 1.0), "{kind:?}: a far-plane pixel is not exactly 1");
        // Some geometry is occluded, so the check above can tell a broken kernel.
        assert!(gpu.iter().any(|&v| v < 0.95), "{kind:?}: nothing occluded");
    }
    // Everything beyond the discard distance: the room is 3..10 units away.
    let scene = scenes::render(SceneKind::Room, 333, 197);
    let mut cfg = RunConfig::new(16, None);
    cfg.params.view_distance_discard = 2.0;
    cfg.params.view_distance_fade = 1.0;
    let (gpu, _) = r.run(&scene, &cfg).expect("render");
    assert!(gpu.iter().all(|&v| v == 1.0), "a pixel beyond m_ViewDistanceDiscard is not 1");
    // An all-sky frame.
    let mut sky = scene.clone();
    sky.depth.iter_mut().for_each(|d| *d = 1.0);
    let (gpu, _) = r.run(&sky, &RunConfig::new(16, None)).expect("render");
    assert!(gpu.iter().all(|&v| v == 1.0));
    assert_no_validation("far plane");
}

/// AMD's quirks and our exact forms (normal decode, TanHalfFovH), pow intensity and other
/// parameters, against the reference.
#[test]
fn decode_fov_and_parameter_variants_match_the_reference() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = runner();
    let scene = scenes::render(SceneKind::Room, 333, 197);
    let mut cases = Vec::new();
    for decode in [NormalDecode::Amd, NormalDecode::Unorm, NormalDecode::Signed] {
        cases.push((format!("decode {decode:?}"), RunConfig::new(16, Some(decode))));
    }
    let mut exact = RunConfig::new(24, None);
    exact.fov_mode = FovMode::Exact;
    cases.push(("fov exact".into(), exact));
    let mut exact_n = RunConfig::new(24, Some(NormalDecode::Unorm));
    exact_n.fov_mode = FovMode::Exact;
    cases.push(("fov exact + normals".into(), exact_n));
    let mut pow = RunConfig::new(16, None);
    pow.params.pow_intensity = 3.0;
    cases.push(("pow 3".into(), pow));
    let mut strong = RunConfig::new(32, Some(NormalDecode::Signed));
    strong.params.linear_intensity = 1.0;
    strong.params.reject_radius = 0.3;
    strong.params.accept_radius = 0.0005;
    strong.params.recip_fade_out_dist = 20.0;
    strong.params.normal_scale = 0.02;
    strong.params.view_distance_fade = 5.0;
    strong.params.view_distance_discard = 8.0;
    cases.push(("custom radii + fade 5..8".into(), strong));
    // A fade interval whose f32 length rounds (33.3 − 1.1 = 32.2 = 0x4200cccd), over the whole
    // room (3..10 units away), so every pixel's AO is faded by the division.
    let mut fade = RunConfig::new(16, None);
    fade.params.view_distance_fade = 1.1;
    fade.params.view_distance_discard = 33.3;
    cases.push(("fade 1.1..33.3".into(), fade));
    let mut failures = Vec::new();
    for (name, cfg) in &cases {
        let (gpu, _) = r.run(&scene, cfg).expect("render");
        let st = compare_to_range(&gpu, &reference_output(&scene, cfg, Precision::Gpu));
        println!("{name:<28} {st}");
        if !within(&st) {
            failures.push(format!("{name}: {st}"));
        }
    }
    // The quirks change the output (so the option matters).
    let (amd, _) = r.run(&scene, &RunConfig::new(24, None)).expect("render");
    let (ex, _) = r.run(&scene, &exact).expect("render");
    let differ = amd.iter().zip(&ex).filter(|(a, b)| (*a - *b).abs() > 1.0 / 255.0).count();
    println!("AMD vs exact TanHalfFovH: {differ} pixels differ by more than 1/255");
    assert!(differ > 0, "AO_FOV_MODE_EXACT has no effect");
    assert_no_validation("variants");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
