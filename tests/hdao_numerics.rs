//! HDAO's numerics, on the embedded device (lavapipe in CI) with the validation layer on:
//! - scale invariance: one scene with its camera and every view-unit parameter scaled by
//!   10^-3 … 10^3 (the same hardware depth) gives the same AO within 2/255 with normals in the
//!   FP32 working precision, within 1/255 depth only, for fused, direct and scaled
//!   (pre-processed) layers;
//! - unusable normals (zero-length, NaN, ±Inf, denormal): such a pixel takes the depth-only AO
//!   (within 1/255 of the depth-only frame; before, 5 % of them averaged 0.46 against 0.96),
//!   and the frame matches the CPU reference;
//! - the tile and direct tap reads (AMD_AO_KERNEL) give bit-identical frames over the
//!   golden-style configurations, bad normals included.

use amd_ao::ffi::api::AO_GetValidationMessageCount;
use amd_ao::ffi::desc::*;
use amd_ao::hdao::NormalDecode;
use amd_ao::plan::kernels::TapReads;
use amd_ao::testkit::metrics::compare_to_range;
use amd_ao::testkit::reference::Precision;
use amd_ao::testkit::runner::{reference_output, HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use std::sync::Mutex;

/// GPU tests run one at a time (one embedded device each, a process-wide env var).
static GPU: Mutex<()> = Mutex::new(());

const SCALES: [f32; 7] = [1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1000.0];

fn lock() -> std::sync::MutexGuard<'static, ()> {
    GPU.lock().unwrap_or_else(|e| e.into_inner())
}

fn runner() -> HostRunner {
    HostRunner::new(true).expect("AO_Initialize on the embedded device")
}

fn precision(p: AO_WORKING_PRECISION) -> u32 {
    p as u32
}

/// The scene and parameters with every view unit multiplied by `s`: the camera planes, the
/// radii, the normal scale and the fade distances (the fade-out's reciprocal divided). The
/// hardware depth is the same image: its view z scales with the planes.
fn scaled(scene: &Scene, cfg: &RunConfig, s: f32) -> (Scene, RunConfig) {
    let mut sc = scene.clone();
    sc.camera.near *= s;
    sc.camera.far *= s;
    let mut c = *cfg;
    let p = &mut c.params;
    p.reject_radius *= s;
    p.accept_radius *= s;
    p.recip_fade_out_dist /= s;
    p.normal_scale *= s;
    p.view_distance_fade *= s;
    p.view_distance_discard *= s;
    (sc, c)
}

fn max_diff(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (*x as f64 - *y as f64).abs()).fold(0.0, |m, d| if d.is_nan() { f64::INFINITY } else { m.max(d) })
}

/// Layer 0's process (0 none, 1..3 de-interleave 2x2..8x8) and scale.
fn set_layer(r: &mut HostRunner, process: i32, scale: f32) {
    r.desc.m_LayerProcess[0] = process;
    r.desc.m_MultiResLayerScale[0] = scale;
}

#[test]
fn fp32_with_normals_is_scale_invariant() {
    let _g = lock();
    let mut r = runner();
    // The first context of the process on this device: it timed both tap reads.
    // SAFETY: as in reads_of.
    let ctx = unsafe { (r.desc.m_pOpaque as *const amd_ao::context::Context).as_ref() }.expect("a context");
    println!("device: {}; {}", r.device_name(), ctx.tap_choice.map(|c| c.describe()).unwrap_or_default());
    let mut failures = Vec::new();
    for kind in [SceneKind::Room, SceneKind::Stairs] {
        let scene = scenes::render(kind, 333, 197);
        for (process, layer, lscale) in [(0, "fused", 1.0), (1, "direct 2x2", 1.0), (0, "scaled 0.5", 0.5), (1, "2x2 at 0.5", 0.5)] {
            set_layer(&mut r, process, lscale);
            for (normals, tol) in [(Some(NormalDecode::Signed), 2.0 / 255.0), (None, 1.0 / 255.0)] {
                for valleys in [16, 32] {
                    let cfg = RunConfig::new(valleys, normals);
                    // AMD_FP16 is not scale invariant (its fp16 xy round differently in every
                    // unit: 9-30/255 here), so only FP32 is asked.
                    for (prec, name, asserted) in [(AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32, "fp32", true)] {
                        r.desc.m_WorkingPrecision = precision(prec);
                        let (base, _) = r.run(&scene, &cfg).expect("render");
                        let mut worst = 0.0f64;
                        let mut line = String::new();
                        for s in SCALES {
                            let (sc, c) = scaled(&scene, &cfg, s);
                            let (out, _) = r.run(&sc, &c).expect("render");
                            let d = max_diff(&out, &base);
                            worst = worst.max(d);
                            line += &format!(" {s:e}:{:.0}", d * 255.0);
                        }
                        let label = format!("{:>7} {layer:<10} {valleys} valleys normals {:<5} {name:<4}", kind.name(), normals.is_some());
                        println!("{label} max |Δ| vs scale 1 (/255):{line}");
                        if asserted && worst > tol {
                            failures.push(format!("{label}: {:.1}/255 > {:.0}/255", worst * 255.0, tol * 255.0));
                        }
                    }
                }
            }
        }
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
    assert!(failures.is_empty(), "not scale invariant:\n{}", failures.join("\n"));
}

/// `scene` with every 20th geometry pixel's normal made unusable, in turn: zero-length, NaN,
/// +Inf, −Inf in one component, denormal. Returns the indices.
fn spoil_normals(scene: &mut Scene) -> Vec<usize> {
    let bad = [[0.0, 0.0, 0.0, 0.0], [f32::NAN, 0.0, -1.0, 0.0], [0.0, f32::INFINITY, -1.0, 0.0], [0.0, 0.0, f32::NEG_INFINITY, 0.0], [1e-20, -1e-20, 0.0, 0.0]];
    let geometry: Vec<usize> = (0..scene.depth.len()).filter(|&i| scene.depth[i] < 1.0).collect();
    let spoiled: Vec<usize> = geometry.iter().copied().step_by(20).collect();
    for (k, &i) in spoiled.iter().enumerate() {
        scene.normals[i] = bad[k % bad.len()];
    }
    spoiled
}

#[test]
fn unusable_normals_fall_back_to_depth_only() {
    let _g = lock();
    let mut r = runner();
    let mut scene = scenes::render(SceneKind::Room, 333, 197);
    let spoiled = spoil_normals(&mut scene);
    assert!(spoiled.len() * 21 > scene.depth.iter().filter(|d| **d < 1.0).count(), "about 5 % spoiled");
    let mean_at = |v: &[f32]| spoiled.iter().map(|&i| v[i] as f64).sum::<f64>() / spoiled.len() as f64;
    let mut failures = Vec::new();
    for (prec, name, reference) in [
        (AO_WORKING_PRECISION::AO_WORKING_PRECISION_AMD_FP16, "amd", Some(Precision::Gpu)),
        (AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32, "fp32", Some(Precision::GpuFp32)),
        (AO_WORKING_PRECISION::AO_WORKING_PRECISION_AOFX2_FP16, "aofx2", Some(Precision::GpuAofx2)),
    ] {
        r.desc.m_WorkingPrecision = precision(prec);
        for (process, scale, layer) in [(0, 1.0, "fused"), (1, 1.0, "direct 2x2"), (0, 0.5, "scaled 0.5")] {
            set_layer(&mut r, process, scale);
            for valleys in [8, 32] {
                let with = RunConfig::new(valleys, Some(NormalDecode::Signed));
                let (out, _) = r.run(&scene, &with).expect("render");
                let (depth_only, _) = r.run(&scene, &RunConfig::new(valleys, None)).expect("render");
                let label = format!("{name:<5} {layer:<10} {valleys:>2} valleys");
                if !out.iter().all(|v| (0.0..=1.0).contains(v)) {
                    failures.push(format!("{label}: a value outside [0, 1] or NaN"));
                }
                // The scaled layer's pixels are its own (upsampled): there only the absence of
                // speckle is asked, a mean near the depth-only one.
                let d = spoiled.iter().map(|&i| (out[i] as f64 - depth_only[i] as f64).abs()).fold(0.0, f64::max);
                let (m, md) = (mean_at(&out), mean_at(&depth_only));
                println!("{label} at the spoiled pixels: mean {m:.4} (depth only {md:.4}), max |Δ| {:.1}/255", d * 255.0);
                let ok = if scale == 1.0 { d <= 1.0 / 255.0 } else { (m - md).abs() <= 0.01 };
                if !ok {
                    failures.push(format!("{label}: max |Δ| {:.1}/255, mean {m:.4} against {md:.4}", d * 255.0));
                }
                if let (Some(p), true) = (reference, process == 0 && scale == 1.0) {
                    let st = compare_to_range(&out, &reference_output(&scene, &with, p));
                    println!("{label} against the reference: {st}");
                    if st.max_abs > 2.0 / 255.0 || st.mean_abs > 0.5 / 255.0 {
                        failures.push(format!("{label} against the reference: {st}"));
                    }
                }
            }
        }
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The tap reads the context chose (AO_Initialize's calibration or AMD_AO_KERNEL).
fn reads_of(r: &HostRunner) -> TapReads {
    // SAFETY: m_pOpaque is the live context AO_Initialize made; this thread alone uses it.
    let ctx = unsafe { (r.desc.m_pOpaque as *const amd_ao::context::Context).as_ref() }.expect("a context");
    ctx.tap_reads
}

/// Every frame of the golden-style matrix (taps × layer kind × normals × precision), on the
/// scene with spoiled normals, with AMD_AO_KERNEL set to `mode`.
fn frames(mode: &str) -> (TapReads, Vec<(String, Vec<u32>)>) {
    std::env::set_var(amd_ao::context::calibrate::ENV_KERNEL, mode);
    let mut r = runner();
    std::env::remove_var(amd_ao::context::calibrate::ENV_KERNEL);
    let reads = reads_of(&r);
    let mut scene = scenes::render(SceneKind::Room, 128, 64);
    spoil_normals(&mut scene);
    let mut out = Vec::new();
    for (taps, valleys) in [(AO_TAP_TYPE::AO_TAP_TYPE_FIXED, 16), (AO_TAP_TYPE::AO_TAP_TYPE_RANDOM_CB, 8), (AO_TAP_TYPE::AO_TAP_TYPE_RANDOM_SRV, 32)] {
        r.desc.m_TapType[0] = taps as u32;
        for (process, scale) in [(0, 1.0), (1, 1.0), (0, 0.5), (1, 0.5)] {
            set_layer(&mut r, process, scale);
            for normals in [None, Some(NormalDecode::Signed)] {
                for prec in [
                    AO_WORKING_PRECISION::AO_WORKING_PRECISION_AMD_FP16,
                    AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32,
                    AO_WORKING_PRECISION::AO_WORKING_PRECISION_AOFX2_FP16,
                ] {
                    r.desc.m_WorkingPrecision = precision(prec);
                    let (ao, _) = r.run(&scene, &RunConfig::new(valleys, normals)).expect("render");
                    let name = format!("taps {taps:?} valleys {valleys} process {process} scale {scale} normals {} {prec:?}", normals.is_some());
                    out.push((name, ao.iter().map(|v| v.to_bits()).collect()));
                }
            }
        }
    }
    (reads, out)
}

#[test]
fn tile_and_direct_reads_give_identical_bits() {
    let _g = lock();
    let (tile_reads, tile) = frames("tile");
    let (direct_reads, direct) = frames("direct");
    assert_eq!((tile_reads, direct_reads), (TapReads::Tile, TapReads::Direct), "AMD_AO_KERNEL was not followed");
    let mut differ = Vec::new();
    for ((name, a), (_, b)) in tile.iter().zip(&direct) {
        let n = a.iter().zip(b).filter(|(x, y)| x != y).count();
        if n > 0 {
            differ.push(format!("{name}: {n} pixels differ"));
        }
    }
    println!("{} frames compared", tile.len());
    // And the default, auto, picks one of the two (and logs it with verbose logging).
    let auto = runner();
    // SAFETY: as in reads_of.
    let ctx = unsafe { (auto.desc.m_pOpaque as *const amd_ao::context::Context).as_ref() }.expect("a context");
    println!("auto on {}: {}", auto.device_name(), ctx.tap_choice.map(|c| c.describe()).unwrap_or_default());
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
    assert!(differ.is_empty(), "tile and direct reads differ:\n{}", differ.join("\n"));
}
