//! The whole pipeline, GPU against the CPU reference (`testkit::pipeline`), per pass and end to
//! end: every de-interleave factor × tap type × normal option, AMD's two multi-layer set-ups,
//! the blur rule and the bilateral upsample. Validation layer on; any message fails.
//! Tolerances: max |Δ| ≤ 2/255, mean ≤ 0.5/255 against the reference intervals; the
//! pre-processed positions within one fp16 step.

use amd_ao::context::{Context, StageKind};
use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::hdao::{FovMode, NormalDecode};
use amd_ao::testkit::metrics::{compare_to_range, Stats};
use amd_ao::testkit::pipeline::{self, default_layer, LayerDesc, PipelineInput, PipelineOutput, Upsample};
use amd_ao::testkit::reference::{self, AoRange, Precision, RefCamera, TapKind};
use amd_ao::testkit::engine;
use amd_ao::testkit::runner::{HostRunner, RandomSource};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};

const MAX_TOL: f64 = 2.0 / 255.0;
const MEAN_TOL: f64 = 0.5 / 255.0;

/// The desc's tap type for a reference layer: RANDOM_CB or RANDOM_SRV for Random.
#[derive(Clone, Copy, Debug, PartialEq)]
enum DescTaps {
    Fixed,
    Cb,
    Srv,
}

struct Case {
    name: String,
    layers: Vec<Option<LayerDesc>>,
    taps: DescTaps,
    normals: bool,
    upsample: Upsample,
}

fn configure(r: &mut HostRunner, scene: &Scene, case: &Case) {
    let random = if case.taps == DescTaps::Srv { RandomSource::Srv } else { RandomSource::Cb };
    r.configure_pipeline(scene, &case.layers, random, case.normals, case.upsample);
}

fn reference(scene: &Scene, case: &Case) -> PipelineOutput {
    reference_in(scene, case, Precision::Gpu)
}

fn reference_in(scene: &Scene, case: &Case, precision: Precision) -> PipelineOutput {
    pipeline::pipeline(&PipelineInput {
        width: scene.width,
        height: scene.height,
        depth: &scene.depth,
        normals: case.normals.then_some(scene.normals.as_slice()),
        camera: RefCamera::new(&scene.camera, FovMode::Amd),
        decode: NormalDecode::Signed,
        layers: case.layers.clone(),
        upsample: case.upsample,
        precision,
    })
}

/// Runs the case on the GPU and compares every stage; returns the failures.
fn check(r: &mut HostRunner, scene: &Scene, case: &Case, report: &mut Vec<String>) -> Vec<String> {
    configure(r, scene, case);
    let out = match r.run_desc(scene) {
        Ok((out, _)) => out,
        Err(e) => return vec![format!("{}: {e}", case.name)],
    };
    // SAFETY: m_pOpaque is the context AO_Initialize made; this thread owns it.
    let ctx = unsafe { &mut *(r.desc.m_pOpaque as *mut Context) };
    let stages = ctx.read_stages().expect("read stages");
    let want = reference(scene, case);
    let mut failures = Vec::new();
    let label = format!("{:<34} {:>9} {}x{}", case.name, scene.kind.name(), scene.width, scene.height);
    fn judge(label: &str, what: &str, st: Stats, report: &mut Vec<String>, failures: &mut Vec<String>) {
        report.push(format!("{label} {what:<12} {st}"));
        if !(st.max_abs <= MAX_TOL && st.mean_abs <= MEAN_TOL) {
            failures.push(format!("{label} {what}: {st}"));
        }
    }
    for (i, l) in want.layers.iter().enumerate() {
        let Some(l) = l else { continue };
        // A stage the reference computes must exist on the GPU: a missing one is a failure,
        // never a silent skip.
        let missing = |what: &str| format!("{label} layer {i}: the GPU kept no {what} image");
        if let Some(pre) = &l.preprocessed {
            match stages.get(StageKind::Preprocessed, i) {
                None => failures.push(missing("pre-processed")),
                Some(gpu) if gpu.len() != pre.len() * 4 => {
                    failures.push(format!("{label} layer {i} pre-process: {} texels on the GPU, {} in the reference", gpu.len() / 4, pre.len()))
                }
                Some(gpu) => {
                    // fp16 values from the same f32 arithmetic: at most one fp16 step apart.
                    let mut worst = 0.0f64;
                    for (k, (w, g)) in pre.iter().zip(gpu.chunks_exact(4)).enumerate() {
                        for c in 0..4 {
                            let step = (w[c].abs() as f64 * 2f64.powi(-10)).max(1e-7);
                            let e = (w[c] as f64 - g[c] as f64).abs() / step;
                            if !(e <= 1.0) {
                                failures.push(format!("{label} layer {i} pre-process texel {k}.{c}: gpu {} ref {}", g[c], w[c]));
                                break;
                            }
                            worst = worst.max(e);
                        }
                        if failures.len() > 4 {
                            break;
                        }
                    }
                    report.push(format!("{label} layer {i} pre-process: worst {worst:.2} fp16 steps over {} texels", pre.len()));
                }
            }
        }
        // A layer whose scaled size is its full size has one AO image (the reference's
        // `ao_scaled` and `ao_full` are then the same); a smaller one must keep both.
        let scaled_differs = (l.geom.scaled_width, l.geom.scaled_height) != (l.geom.width, l.geom.height);
        match stages.get(StageKind::Scaled, i) {
            Some(gpu) => judge(&label, &format!("L{i} ao scaled"), compare_to_range(gpu, &l.ao_scaled), report, &mut failures),
            None if scaled_differs => failures.push(missing("scaled AO")),
            None => {}
        }
        match stages.get(StageKind::Full, i) {
            Some(gpu) => judge(&label, &format!("L{i} ao full"), compare_to_range(gpu, &l.ao_full), report, &mut failures),
            None => failures.push(missing("full-size AO")),
        }
    }
    if let Some(c) = want.blurred.as_ref().or(want.combined.as_ref()) {
        match stages.get(StageKind::Combined, 0) {
            Some(gpu) => judge(&label, "combined", compare_to_range(gpu, c), report, &mut failures),
            None => failures.push(format!("{label}: the reference combines, the GPU kept no combined image")),
        }
    }
    judge(&label, "output", compare_to_range(&out, &want.output), report, &mut failures);
    failures
}

fn layer(scale: f32, factor: u32, valleys: usize, taps: DescTaps, normals: bool) -> Option<LayerDesc> {
    let kind = if taps == DescTaps::Fixed { TapKind::Fixed } else { TapKind::Random };
    Some(default_layer(scale, factor, valleys, kind, normals))
}

fn run(cases: &[Case], scenes: &[Scene]) {
    let (_g, mut r) = engine::validated_runner();
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for case in cases {
        for scene in scenes {
            failures.extend(check(&mut r, scene, case, &mut report));
        }
    }
    for line in &report {
        println!("{line}");
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

fn scenes_at(w: u32, h: u32, kinds: &[SceneKind]) -> Vec<Scene> {
    kinds.iter().map(|&k| scenes::render(k, w, h)).collect()
}

/// Every de-interleave factor × tap type × normal option, one layer at `scale`: at 1 the
/// slice AO pass reads the engine's images (F > 1) or is the fused kernel (F 1); below 1 the
/// pre-process pass writes the slices it reads.
fn factor_cases(scale: f32) -> Vec<Case> {
    let mut cases = Vec::new();
    for factor in [1, 2, 4, 8] {
        for taps in [DescTaps::Fixed, DescTaps::Cb, DescTaps::Srv] {
            for normals in [false, true] {
                cases.push(Case {
                    name: format!("F{factor} scale {scale} {taps:?} normals {normals}"),
                    layers: vec![layer(scale, factor, 16, taps, normals), None, None],
                    taps,
                    normals,
                    upsample: Upsample::Point,
                });
            }
        }
    }
    cases
}

#[test]
fn every_factor_tap_type_and_normal_option_at_333x197() {
    run(&factor_cases(1.0), &scenes_at(333, 197, &SceneKind::all()));
}

#[test]
fn every_factor_tap_type_and_normal_option_pre_processed_at_333x197() {
    run(&factor_cases(0.5), &scenes_at(333, 197, &SceneKind::all()));
}

#[test]
fn every_factor_tap_type_and_normal_option_at_1080p() {
    run(&factor_cases(1.0), &scenes_at(1920, 1080, &[SceneKind::Room, SceneKind::Stairs]));
}

fn setup_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for normals in [false, true] {
        for taps in [DescTaps::Fixed, DescTaps::Cb] {
            let kind = if taps == DescTaps::Fixed { TapKind::Fixed } else { TapKind::Random };
            cases.push(Case {
                name: format!("AMD v1.0 {taps:?} normals {normals}"),
                layers: pipeline::amd_v1_layers(16, kind, normals),
                taps,
                normals,
                upsample: Upsample::Point,
            });
            cases.push(Case {
                name: format!("AMD v2.0 {taps:?} normals {normals}"),
                layers: pipeline::amd_v2_layers(16, kind, normals),
                taps,
                normals,
                upsample: Upsample::Point,
            });
        }
    }
    // The blur rule: one radius for all (once after the combine), different radii (per layer),
    // a single blurred layer, layer 0 off; and the bilateral upsample.
    let blurred = |r: [Option<u32>; 3], scales: [f32; 3], on: [bool; 3]| -> Vec<Option<LayerDesc>> {
        (0..3)
            .map(|i| {
                on[i].then(|| {
                    let mut l = default_layer(scales[i], if i == 1 { 2 } else { 1 }, 16, TapKind::Fixed, false);
                    l.blur_radius = r[i];
                    l.upsample_threshold = 0.05 + 0.1 * i as f32;
                    l
                })
            })
            .collect()
    };
    cases.push(Case {
        name: "blur 4 on all, combined".into(),
        layers: blurred([Some(4); 3], [1.0, 1.0, 0.5], [true; 3]),
        taps: DescTaps::Fixed,
        normals: false,
        upsample: Upsample::Point,
    });
    cases.push(Case {
        name: "blur 2/none/16, per layer".into(),
        layers: blurred([Some(2), None, Some(16)], [1.0, 1.0, 0.5], [true; 3]),
        taps: DescTaps::Fixed,
        normals: false,
        upsample: Upsample::Point,
    });
    cases.push(Case {
        name: "one layer, blur 8".into(),
        layers: blurred([Some(8), None, None], [1.0, 1.0, 1.0], [true, false, false]),
        taps: DescTaps::Fixed,
        normals: false,
        upsample: Upsample::Point,
    });
    cases.push(Case {
        name: "layer 0 off, blur 4, bilateral".into(),
        layers: blurred([None, Some(4), Some(4)], [1.0, 0.5, 0.25], [false, true, true]),
        taps: DescTaps::Fixed,
        normals: false,
        upsample: Upsample::Bilateral,
    });
    cases.push(Case {
        name: "v1.0 bilateral upsample".into(),
        layers: pipeline::amd_v1_layers(16, TapKind::Fixed, false),
        taps: DescTaps::Fixed,
        normals: false,
        upsample: Upsample::Bilateral,
    });
    cases
}

#[test]
fn amd_setups_blur_and_upsample_at_333x197() {
    run(&setup_cases(), &scenes_at(333, 197, &SceneKind::all()));
}

#[test]
fn amd_setups_blur_and_upsample_at_1080p() {
    run(&setup_cases(), &scenes_at(1920, 1080, &[SceneKind::Room]));
}

/// Re-interleaving the GPU's de-interleaved input gives the linearised depth exactly (fp16 z
/// of the source texel), for every factor and scale the pre-process pass runs at (< 1); at
/// scale 1 no slice image exists.
#[test]
fn reinterleaving_reproduces_the_linearised_depth() {
    let (_g, mut r) = engine::validated_runner();
    let scene = scenes::render(SceneKind::Stairs, 333, 197);
    let cam = RefCamera::new(&scene.camera, FovMode::Amd);
    for factor in [1, 2, 4, 8] {
        for scale in [1.0f32, 0.5, 0.25] {
            if factor == 1 && scale == 1.0 {
                continue; // fused: no pre-process pass
            }
            let direct = scale == 1.0;
            let case = Case {
                name: format!("F{factor} scale {scale}"),
                layers: vec![layer(scale, factor, 8, DescTaps::Fixed, false), None, None],
                taps: DescTaps::Fixed,
                normals: false,
                upsample: Upsample::Point,
            };
            configure(&mut r, &scene, &case);
            let mut out = vec![0.0f32; (333 * 197) as usize];
            assert_eq!(
                AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), std::ptr::null(), out.as_mut_ptr()),
                AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS
            );
            let ctx = unsafe { &mut *(r.desc.m_pOpaque as *mut Context) };
            let stages = ctx.read_stages().expect("stages");
            if direct {
                assert!(stages.get(StageKind::Preprocessed, 0).is_none(), "{}: a slice image at scale 1", case.name);
                continue;
            }
            let gpu = stages.get(StageKind::Preprocessed, 0).expect("pre-processed image");
            let g = pipeline::LayerGeom::new(333, 197, scale, factor);
            let pre: Vec<[f32; 4]> = gpu.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
            let z = pipeline::reinterleave(&pre, &g);
            let mut mismatches = 0;
            for y in 0..g.scaled_height {
                for x in 0..g.scaled_width {
                    let [sx, sy] = g.src([x, y]);
                    let d = scene.depth[(sy * 333 + sx) as usize];
                    let d = reference::sanitize_depth(d);
                    let want = amd_ao::hdao::round_to_f16(cam.q_times_near / (cam.q - d));
                    if z[(y * g.scaled_width + x) as usize] != want {
                        mismatches += 1;
                    }
                }
            }
            assert_eq!(mismatches, 0, "{}: {mismatches} texels differ", case.name);
        }
    }
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

#[test]
fn every_layer_off_writes_no_occlusion() {
    let (_g, mut r) = engine::validated_runner();
    let scene = scenes::render(SceneKind::Room, 64, 48);
    let case = Case { name: "off".into(), layers: vec![None, None, None], taps: DescTaps::Fixed, normals: false, upsample: Upsample::Point };
    configure(&mut r, &scene, &case);
    let mut out = vec![0.0f32; 64 * 48];
    assert_eq!(AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), std::ptr::null(), out.as_mut_ptr()), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    assert!(out.iter().all(|&v| v == 1.0));
    let ctx = unsafe { &mut *(r.desc.m_pOpaque as *mut Context) };
    assert_eq!(ctx.plan().map(|p| p.dispatch_count()), Some(0));
    let _ = AoRange::ONE;
}

/// Runs `cases` on the four scenes at 333x197 with m_WorkingPrecision `mode` and compares the
/// output with the reference's `model` at the usual tolerances (reported under `tag`); `each`
/// sees every case's reference output. The runner goes back to AMD_FP16 after.
fn working_precision_matches(
    tag: &str,
    mode: AO_WORKING_PRECISION,
    model: Precision,
    cases: impl Iterator<Item = Case>,
    mut each: impl FnMut(&Scene, &Case, &PipelineOutput),
) {
    let (_g, mut r) = engine::validated_runner();
    let mut report = Vec::new();
    let mut failures = Vec::new();
    let scenes = scenes_at(333, 197, &SceneKind::all());
    for case in cases {
        for scene in &scenes {
            configure(&mut r, scene, &case);
            r.desc.m_WorkingPrecision = mode as u32;
            let out = match r.run_desc(scene) {
                Ok((out, _)) => out,
                Err(e) => panic!("{}: {e}", case.name),
            };
            let want = reference_in(scene, &case, model);
            each(scene, &case, &want);
            let st = compare_to_range(&out, &want.output);
            let label = format!("{tag} {:<34} {:>9}", case.name, scene.kind.name());
            report.push(format!("{label} output {st}"));
            if !(st.max_abs <= MAX_TOL && st.mean_abs <= MEAN_TOL) {
                failures.push(format!("{label}: {st}"));
            }
        }
    }
    r.desc.m_WorkingPrecision = AO_WORKING_PRECISION::AO_WORKING_PRECISION_AMD_FP16 as u32;
    for l in &report {
        println!("{l}");
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

/// m_WorkingPrecision FP32 against the reference's GpuFp32 model: every factor at scale 1 (fused
/// and direct) and 0.5 (fp32 slices), fixed and random taps, depth only and with normals, on the
/// four scenes at 333x197; per layer and the output.
#[test]
fn fp32_working_precision_matches_the_reference() {
    let cases = factor_cases(1.0).into_iter().chain(factor_cases(0.5)).filter(|c| c.taps != DescTaps::Srv);
    let mode = AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32;
    working_precision_matches("fp32", mode, Precision::GpuFp32, cases, |_, _, _| {});
}

/// m_WorkingPrecision AOFX2_FP16 against the reference's GpuAofx2 model: every factor at scale
/// 1 (fused and direct, z rounded to fp16 in the tile fill) and 0.5 (AMD's fp16 slices), fixed
/// and random taps, depth only and with normals, and AMD's multi-layer set-ups, on the four
/// scenes at 333x197; the output, at the same tolerances.
#[test]
fn aofx2_working_precision_matches_the_reference() {
    // Pixels where the mode's reference differs from AMD_FP16's: the mode must change something.
    let mut changed = 0usize;
    let cases = factor_cases(1.0).into_iter().chain(factor_cases(0.5)).filter(|c| c.taps != DescTaps::Srv).chain(setup_cases());
    let mode = AO_WORKING_PRECISION::AO_WORKING_PRECISION_AOFX2_FP16;
    working_precision_matches("aofx2", mode, Precision::GpuAofx2, cases, |scene, case, want| {
        let amd = reference_in(scene, case, Precision::Gpu);
        changed += want.output.iter().zip(&amd.output).filter(|(a, b)| a.value != b.value).count();
    });
    println!("pixels where AOFX2_FP16's reference differs from AMD_FP16's: {changed}");
    assert!(changed > 0, "AOFX2_FP16 changes no reference pixel");
}
