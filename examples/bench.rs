//! The benchmark: GPU time per pass from timestamp queries, median of N frames after warm-up,
//! at 1920x1080 and 2560x1600 for 8/16/24/32 valleys x depth / depth+normal: AMD's table
//! (`hdao-presentation.txt`, "Original HDAO, no downscaling", fixed taps) on this device.
//!
//! Variants are interleaved round by round (one context each, so no pipeline is rebuilt
//! between frames) and medians are reported, since software rasterisers drift between runs.
//! Then the de-interleave / tap-type / normal tables (AMD's ratios beside ours), per-pass times
//! and AMD's two multi-layer set-ups.
//! `cargo run --release --features testkit --example bench -- [frames] [--quick] [--size WxH]
//! [--pipeline | --no-pipeline] [--per-pass]`

use amd_ao::ffi::desc::AO_TIMINGS;
use amd_ao::hdao::NormalDecode;
use amd_ao::testkit::pipeline::{self, default_layer, LayerDesc, Upsample};
use amd_ao::testkit::reference::TapKind;
use amd_ao::testkit::runner::{HostRunner, RandomSource, RunConfig};
use amd_ao::testkit::scenes::{self, SceneKind};

const VALLEYS: [usize; 4] = [8, 16, 24, 32];

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

struct Variant {
    valleys: usize,
    normals: bool,
    runner: HostRunner,
    cfg: RunConfig,
    ao: Vec<f64>,
    output: Vec<f64>,
    total: Vec<f64>,
}

/// AMD's tables (hdao-presentation.txt), ms on its 2015 GCN GPU: [factor 1/2/4/8][1080p, 1600p]
/// [8/16/24/32 valleys][fixed D, fixed D+N, CB D, CB D+N, SRV D, SRV D+N].
const AMD_MS: [[[[f64; 6]; 4]; 2]; 4] = [
    [
        [[0.76, 0.85, 0.88, 0.98, 0.86, 0.96], [1.18, 1.3, 1.33, 1.44, 1.32, 1.42], [1.59, 1.69, 1.78, 1.9, 1.77, 1.87], [1.99, 2.1, 2.24, 2.35, 2.21, 2.32]],
        [[1.41, 1.63, 1.65, 1.87, 1.62, 1.84], [2.23, 2.46, 2.53, 2.75, 2.51, 2.72], [3.03, 3.24, 3.41, 3.64, 3.39, 3.6], [3.84, 4.05, 4.3, 4.52, 4.26, 4.47]],
    ],
    [
        [[0.75, 0.88, 0.83, 0.96, 0.87, 1.0], [1.16, 1.28, 1.29, 1.42, 1.35, 1.47], [1.6, 1.73, 1.75, 1.88, 1.79, 1.92], [1.99, 2.12, 2.21, 2.35, 2.26, 2.38]],
        [[1.39, 1.64, 1.55, 1.8, 1.63, 1.88], [2.19, 2.43, 2.44, 2.69, 2.56, 2.8], [3.07, 3.31, 3.33, 3.58, 3.42, 3.66], [3.83, 4.06, 4.23, 4.48, 4.33, 4.56]],
    ],
    [
        [[0.77, 0.89, 0.85, 0.99, 0.89, 1.02], [1.17, 1.3, 1.31, 1.44, 1.36, 1.48], [1.63, 1.76, 1.77, 1.9, 1.8, 1.93], [2.02, 2.14, 2.23, 2.36, 2.26, 2.38]],
        [[1.42, 1.66, 1.58, 1.85, 1.67, 1.89], [2.22, 2.45, 2.47, 2.72, 2.59, 2.81], [3.1, 3.34, 3.37, 3.61, 3.45, 3.68], [3.86, 4.09, 4.27, 4.52, 4.34, 4.57]],
    ],
    [
        [[0.9, 1.03, 1.0, 1.13, 1.03, 1.16], [1.33, 1.45, 1.5, 1.63, 1.54, 1.66], [1.81, 1.94, 1.99, 2.13, 2.01, 2.13], [2.23, 2.36, 2.49, 2.63, 2.5, 2.62]],
        [[1.53, 1.85, 1.69, 2.04, 1.77, 2.06], [2.33, 2.63, 2.58, 2.92, 2.68, 2.98], [3.19, 3.52, 3.48, 3.81, 3.54, 3.85], [3.95, 4.25, 4.39, 4.71, 4.44, 4.74]],
    ],
];

const FACTORS: [u32; 4] = [1, 2, 4, 8];
const TAPS: [(&str, Option<RandomSource>); 3] = [("fixed", None), ("random CB", Some(RandomSource::Cb)), ("random SRV", Some(RandomSource::Srv))];

/// Medians of every pass over the rounds.
#[derive(Clone, Copy, Default)]
struct PassMedians {
    pre: f64,
    ao: f64,
    upsample: f64,
    blur: f64,
    combine: f64,
    output: f64,
    total: f64,
}

/// Runs `variants` (each its own context, so nothing is rebuilt between frames) interleaved
/// round by round after two warm-up frames; returns the per-pass medians of each. `profiled`:
/// every pass submitted on its own and timed by the CPU clock (llvmpipe's timestamps land one
/// pass late, so only their first-to-last total is used); otherwise GPU timestamps.
fn run_group(
    scene: &scenes::Scene,
    variants: &[(Vec<Option<LayerDesc>>, RandomSource, bool)],
    rounds: usize,
    profiled: bool,
) -> Vec<PassMedians> {
    let mut runners: Vec<HostRunner> = variants
        .iter()
        .map(|(layers, random, normals)| {
            let mut r = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
            r.configure_pipeline(scene, layers, *random, *normals, Upsample::Point);
            r
        })
        .collect();
    let mut samples: Vec<Vec<AO_TIMINGS>> = vec![Vec::new(); runners.len()];
    for round in 0..rounds + 2 {
        for (r, s) in runners.iter_mut().zip(samples.iter_mut()) {
            let t = if profiled {
                r.run_desc_profiled(scene).unwrap_or_else(|e| fail(&e))
            } else {
                r.run_desc(scene).unwrap_or_else(|e| fail(&e)).1
            };
            if round >= 2 {
                s.push(t);
            }
        }
    }
    samples
        .iter()
        .map(|s| {
            let m = |f: &dyn Fn(&AO_TIMINGS) -> f32| median(&mut s.iter().map(|t| f(t) as f64).collect::<Vec<_>>());
            PassMedians {
                pre: m(&|t| t.m_PreprocessMs),
                ao: m(&|t| t.m_AoPassMs),
                upsample: m(&|t| t.m_UpsampleMs),
                blur: m(&|t| t.m_BlurMs),
                combine: m(&|t| t.m_CombineMs),
                output: m(&|t| t.m_OutputPassMs),
                total: m(&|t| t.m_TotalMs),
            }
        })
        .collect()
}

fn fail(e: &str) -> ! {
    eprintln!("bench: {e}");
    std::process::exit(1)
}

fn one_layer(factor: u32, valleys: usize, random: bool, normals: bool) -> Vec<Option<LayerDesc>> {
    let taps = if random { TapKind::Random } else { TapKind::Fixed };
    vec![Some(default_layer(1.0, factor, valleys, taps, normals)), None, None]
}

/// Part 2: full resolution against de-interleaved 2x2 / 4x4 / 8x8, every tap type and normal
/// option (AMD's tables), plus per-pass times and the multi-layer set-ups.
fn pipeline_tables(sizes: &[(u32, u32)], rounds: usize, per_pass_only: bool) {
    println!();
    println!("# De-interleaving, tap types and the multi-layer set-ups");
    println!();
    println!("Total GPU time per frame (ms), median of {rounds} interleaved frames; each row's four factors run round-robin in separate contexts. Ratio = de-interleaved / full resolution, AMD's beside it.");
    for &(w, h) in sizes {
        let scene = scenes::render(SceneKind::Room, w, h);
        let size_idx = if h == 1600 { Some(1) } else if w == 1920 { Some(0) } else { None };
        for (ti, (tname, random)) in TAPS.iter().enumerate().filter(|_| !per_pass_only) {
            for normals in [false, true] {
                println!();
                println!("### {w}x{h}, {tname} taps, {}", if normals { "depth + normal" } else { "depth" });
                println!();
                println!("| valleys | full | 2x2 | 4x4 | 8x8 | 2x2/full | 4x4/full | 8x8/full | AMD 2x2/full | AMD 4x4/full | AMD 8x8/full |");
                println!("|---|---|---|---|---|---|---|---|---|---|---|");
                for (vi, &valleys) in VALLEYS.iter().enumerate() {
                    let variants: Vec<_> = FACTORS
                        .iter()
                        .map(|&f| (one_layer(f, valleys, random.is_some(), normals), random.unwrap_or(RandomSource::Cb), normals))
                        .collect();
                    let m = run_group(&scene, &variants, rounds, false);
                    let col = ti * 2 + normals as usize;
                    let amd = |f: usize| size_idx.map(|s| format!("{:.2}", AMD_MS[f][s][vi][col] / AMD_MS[0][s][vi][col])).unwrap_or_default();
                    println!(
                        "| {valleys} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} | {:.2} | {} | {} | {} |",
                        m[0].total, m[1].total, m[2].total, m[3].total,
                        m[1].total / m[0].total, m[2].total / m[0].total, m[3].total / m[0].total,
                        amd(1), amd(2), amd(3)
                    );
                }
            }
        }
        // Per pass, 16 valleys, fixed taps, depth only: each factor, and the multi-layer set-ups.
        let mut blurred = pipeline::amd_v1_layers(16, TapKind::Fixed, false);
        for l in blurred.iter_mut().flatten() {
            l.blur_radius = Some(4);
        }
        let mut v2_blur = pipeline::amd_v2_layers(16, TapKind::Fixed, false);
        if let Some(Some(l)) = v2_blur.get_mut(1) {
            l.blur_radius = Some(8);
        }
        let setups: Vec<(String, Vec<Option<LayerDesc>>, &str)> = vec![
            ("full resolution".into(), one_layer(1, 16, false, false), ""),
            ("de-interleaved 2x2".into(), one_layer(2, 16, false, false), ""),
            ("de-interleaved 4x4".into(), one_layer(4, 16, false, false), ""),
            ("de-interleaved 8x8".into(), one_layer(8, 16, false, false), ""),
            ("AMD v1.0 {1, 0.25, 0.12}".into(), pipeline::amd_v1_layers(16, TapKind::Fixed, false), "1.18"),
            ("AMD v2.0 {full, 8x8}".into(), pipeline::amd_v2_layers(16, TapKind::Fixed, false), "1.55"),
            ("v1.0 + blur 4 (after the combine)".into(), blurred, ""),
            ("v2.0 + blur 8 on layer 1 (per layer)".into(), v2_blur, ""),
        ];
        let variants: Vec<_> = setups.iter().map(|(_, l, _)| (l.clone(), RandomSource::Cb, false)).collect();
        let m = run_group(&scene, &variants, rounds, true);
        println!();
        println!("### {w}x{h}, per pass (ms), 16 valleys, fixed taps, depth only");
        println!();
        println!("Each pass submitted and waited for on its own, CPU clock (the sum exceeds the timestamped frame by the submissions).");
        println!();
        println!("| set-up | pre-process | AO | upsample | blur | combine | output | total | AMD total (1080p) |");
        println!("|---|---|---|---|---|---|---|---|---|");
        for ((name, _, amd), p) in setups.iter().zip(&m) {
            println!(
                "| {name} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {} |",
                p.pre, p.ao, p.upsample, p.blur, p.combine, p.output, p.total,
                if w == 1920 { *amd } else { "" }
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let frames: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(if quick { 3 } else { 10 });
    let only_pipeline = args.iter().any(|a| a == "--pipeline");
    let skip_pipeline = args.iter().any(|a| a == "--no-pipeline");
    let rounds = if quick { 3 } else { 5 };
    let mut sizes: Vec<(u32, u32)> = if quick { vec![(640, 360)] } else { vec![(1920, 1080), (2560, 1600)] };
    // --size WxH: one size only.
    if let Some(sz) = args.iter().position(|a| a == "--size").and_then(|i| args.get(i + 1)) {
        if let Some((w, h)) = sz.split_once('x').and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?))) {
            sizes = vec![(w, h)];
        }
    }
    let per_pass_only = args.iter().any(|a| a == "--per-pass");
    let only_skip = args.iter().any(|a| a == "--skip");
    if only_skip {
        // 9 rounds: the small ratios (90 % sky) are within this shared machine's noise at 5.
        skip_tables(&sizes, rounds.max(9));
        return;
    }
    if !only_pipeline {
        full_resolution_tables(&sizes, frames);
    }
    if !skip_pipeline {
        pipeline_tables(&sizes, rounds, per_pass_only);
    }
    if !only_pipeline {
        skip_tables(&sizes[..1], rounds.max(5));
    }
}

/// The room with its top `rows` rows set to `depth` (1: sky; 0.9999: z ≈ 500, beyond the
/// default discard distance of 100).
fn with_rows(w: u32, h: u32, rows: u32, depth: f32) -> scenes::Scene {
    let mut s = scenes::render(SceneKind::Room, w, h);
    for i in 0..(rows.min(h) * w) as usize {
        s.depth[i] = depth;
        s.normals[i] = [0.0; 4];
    }
    s
}

/// What sky and far pixels cost with the tile classification (the same desc on the
/// same scene with part of it turned to sky or pushed past the discard distance), the CPU cost
/// of recording a frame, Initialize time and GPU memory per configuration.
fn skip_tables(sizes: &[(u32, u32)], rounds: usize) {
    println!();
    println!("# Skipping what a frame does not need");
    for &(w, h) in sizes {
        let cases: [(&str, u32, f32, &str); 7] = [
            ("no sky", 0, 1.0, ""),
            ("50 % sky", h / 2, 1.0, "<= 0.60"),
            ("90 % sky", h * 9 / 10, 1.0, "<= 0.20"),
            ("all sky", h, 1.0, "<= 0.05 + fixed"),
            ("50 % beyond the discard distance", h / 2, 0.9999, "<= 0.60"),
            ("90 % beyond the discard distance", h * 9 / 10, 0.9999, "<= 0.20"),
            ("all beyond the discard distance", h, 0.9999, "<= 0.05 + fixed"),
        ];
        let setups: [(&str, u32); 2] = [("full resolution", 1), ("de-interleaved 4x4", 4)];
        // One context per (case, set-up), interleaved round by round.
        let mut runs: Vec<(scenes::Scene, HostRunner, Vec<f64>, Vec<f64>)> = Vec::new();
        for &(_, rows, depth, _) in &cases {
            for &(_, f) in &setups {
                let scene = with_rows(w, h, rows, depth);
                let mut r = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
                r.configure_pipeline(&scene, &one_layer(f, 16, false, false), RandomSource::Cb, false, Upsample::Point);
                runs.push((scene, r, Vec::new(), Vec::new()));
            }
        }
        let device = runs[0].1.device_name();
        for round in 0..rounds + 2 {
            for (scene, r, total, ao) in runs.iter_mut() {
                let t = r.run_desc(scene).unwrap_or_else(|e| fail(&e)).1;
                let p = r.run_desc_profiled(scene).unwrap_or_else(|e| fail(&e));
                if round >= 2 {
                    total.push(t.m_TotalMs as f64);
                    ao.push(p.m_AoPassMs as f64);
                }
            }
        }
        let med: Vec<(f64, f64)> = runs.iter().map(|(_, _, t, a)| (median(&mut t.clone()), median(&mut a.clone()))).collect();
        println!();
        println!("### {w}x{h}, 16 valleys, fixed taps, depth only ({device}; median of {rounds} interleaved frames)");
        println!();
        println!("Total = GPU timestamps of the whole frame (classification, AO, output); AO = the classification and the AO pass, profiled. Ratio = total / the no-sky total of the same set-up.");
        println!();
        println!("| frame | full: total ms | full: AO ms | full: ratio | 4x4: total ms | 4x4: AO ms | 4x4: ratio | target |");
        println!("|---|---|---|---|---|---|---|---|");
        for (ci, &(name, _, _, target)) in cases.iter().enumerate() {
            let (a, b) = (med[ci * 2], med[ci * 2 + 1]);
            println!(
                "| {name} | {:.1} | {:.1} | {:.3} | {:.1} | {:.1} | {:.3} | {target} |",
                a.0, a.1, a.0 / med[0].0, b.0, b.1, b.0 / med[1].0
            );
        }
        drop(runs);
        // The CPU cost of AO_Render: recording only, no GPU work, no wait.
        println!();
        println!("### CPU cost of recording a frame (what AO_Render does), {w}x{h}");
        println!();
        println!("| set-up | dispatches | median µs | 90th percentile µs |");
        println!("|---|---|---|---|");
        let scene = scenes::render(SceneKind::Room, w, h);
        let mut v1_blur = pipeline::amd_v1_layers(16, TapKind::Fixed, false);
        for l in v1_blur.iter_mut().flatten() {
            l.blur_radius = Some(4);
        }
        for (name, layers) in [
            ("one layer", one_layer(1, 16, false, false)),
            ("de-interleaved 4x4", one_layer(4, 16, false, false)),
            ("AMD v1.0 + blur 4", v1_blur),
        ] {
            let mut r = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
            r.configure_pipeline(&scene, &layers, RandomSource::Cb, false, Upsample::Point);
            r.run_desc(&scene).unwrap_or_else(|e| fail(&e));
            let s = amd_ao::settings::Settings::from_desc(&r.desc).unwrap_or_else(|e| fail(&e.to_string()));
            // SAFETY: m_pOpaque is the runner's context.
            let ctx = unsafe { &mut *(r.desc.m_pOpaque as *mut amd_ao::context::Context) };
            let dispatches = ctx.plan().map(|p| p.dispatch_count()).unwrap_or(0);
            let mut us: Vec<f64> = ctx.bench_record(&s, 300).unwrap_or_else(|e| fail(&e.to_string())).iter().map(|t| t * 1e6).collect();
            us.drain(..20); // warm-up
            us.sort_by(|a, b| a.total_cmp(b));
            let p90 = us[us.len() * 9 / 10];
            println!("| {name} | {dispatches} | {:.1} | {:.1} |", median(&mut us), p90);
        }
        // Initialize and first Resize, and the memory each set-up holds after its Resize.
        println!();
        println!("### AO_Initialize + AO_Resize time and GPU memory, {w}x{h}");
        println!();
        println!("| set-up | AO_Initialize ms | AO_Resize ms | pipelines | GPU memory after AO_Resize (MiB) |");
        println!("|---|---|---|---|---|");
        let v1 = pipeline::amd_v1_layers(16, TapKind::Fixed, false);
        let v2 = pipeline::amd_v2_layers(16, TapKind::Fixed, false);
        let mut v1b = v1.clone();
        for l in v1b.iter_mut().flatten() {
            l.blur_radius = Some(4);
        }
        for (name, layers, normals) in [
            ("one layer, depth", one_layer(1, 16, false, false), false),
            ("one layer, depth + normals", one_layer(1, 16, false, true), true),
            ("de-interleaved 4x4", one_layer(4, 16, false, false), false),
            ("AMD v1.0", v1.clone(), false),
            ("AMD v1.0 + blur 4", v1b.clone(), false),
            ("AMD v2.0", v2.clone(), false),
        ] {
            let t0 = std::time::Instant::now();
            let mut r = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
            let init = t0.elapsed().as_secs_f64() * 1e3;
            r.configure_pipeline(&scene, &layers, RandomSource::Cb, normals, Upsample::Point);
            let t1 = std::time::Instant::now();
            if amd_ao::ffi::api::AO_Resize(&r.desc) != amd_ao::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
                fail("AO_Resize");
            }
            let resize = t1.elapsed().as_secs_f64() * 1e3;
            let mut bytes = 0u64;
            let _ = amd_ao::ffi::api::AO_GetMemoryUsage(&r.desc, &mut bytes);
            // SAFETY: m_pOpaque is the runner's context.
            let pipelines = unsafe { &mut *(r.desc.m_pOpaque as *mut amd_ao::context::Context) }.pipeline_count();
            println!("| {name} | {init:.1} | {resize:.1} | {pipelines} | {:.2} |", bytes as f64 / (1 << 20) as f64);
        }
    }
}

/// Part 1: AMD's "original HDAO, no downscaling" table (fixed taps, full resolution).
fn full_resolution_tables(sizes: &[(u32, u32)], frames: usize) {
    let mut device = String::new();
    let mut tables = Vec::new();
    for &(w, h) in sizes {
        let scene = scenes::render(SceneKind::Room, w, h);
        let mut variants = Vec::new();
        for &valleys in &VALLEYS {
            for normals in [false, true] {
                let runner = match HostRunner::new(false) {
                    Ok(r) => r,
                    Err(e) => {
                        eprintln!("bench: {e}");
                        std::process::exit(1);
                    }
                };
                device = runner.device_name();
                let cfg = RunConfig::new(valleys, normals.then_some(NormalDecode::Signed));
                variants.push(Variant { valleys, normals, runner, cfg, ao: vec![], output: vec![], total: vec![] });
            }
        }
        // Warm-up: the first frames compile the pipelines (llvmpipe compiles at first dispatch).
        for v in variants.iter_mut() {
            for _ in 0..2 {
                if let Err(e) = v.runner.run(&scene, &v.cfg) {
                    eprintln!("bench: {e}");
                    std::process::exit(1);
                }
            }
        }
        for round in 0..frames {
            for v in variants.iter_mut() {
                // The frame's total from GPU timestamps; the split between the AO and the output
                // pass from a profiled frame (llvmpipe's per-pass timestamps land a pass late).
                match v.runner.run(&scene, &v.cfg).and_then(|(_, t)| Ok((t, v.runner.run_desc_profiled(&scene)?))) {
                    Ok((t, p)) => {
                        v.ao.push(p.m_AoPassMs as f64);
                        v.output.push(p.m_OutputPassMs as f64);
                        v.total.push(t.m_TotalMs as f64);
                    }
                    Err(e) => {
                        eprintln!("bench: round {round}: {e}");
                        std::process::exit(1);
                    }
                }
            }
            eprint!("\r{w}x{h}: round {}/{frames}", round + 1);
        }
        eprintln!();
        let med: Vec<(usize, bool, f64, f64, f64)> = variants
            .iter_mut()
            .map(|v| (v.valleys, v.normals, median(&mut v.ao), median(&mut v.output), median(&mut v.total)))
            .collect();
        tables.push(((w, h), med));
    }

    println!("# amd_ao benchmark");
    println!();
    println!("Device: {device}. Scene: room (depth + normals), fixed taps, one full-resolution layer.");
    println!("Total: GPU timestamps, median of {frames} frames per variant after 2 warm-up frames, variants interleaved. AO / output pass: the same from a profiled frame each round (each pass submitted on its own, CPU clock), since llvmpipe's per-pass timestamps land a pass late.");
    for ((w, h), med) in &tables {
        let pick = |s: usize| -> [[f64; 2]; 4] { std::array::from_fn(|v| [AMD_MS[0][s][v][0], AMD_MS[0][s][v][1]]) };
        let (a1080, a1600) = (pick(0), pick(1));
        let amd = if *w == 1920 { Some(&a1080) } else if *w == 2560 { Some(&a1600) } else { None };
        println!();
        println!("## {w}x{h}");
        println!();
        println!("| valleys | depth: AO pass | depth: output pass | depth: total | depth+normal: AO pass | depth+normal: output | depth+normal: total | AMD depth | AMD depth+normal |");
        println!("|---|---|---|---|---|---|---|---|---|");
        for (i, &valleys) in VALLEYS.iter().enumerate() {
            let d = med.iter().find(|m| m.0 == valleys && !m.1).copied().unwrap_or_default();
            let n = med.iter().find(|m| m.0 == valleys && m.1).copied().unwrap_or_default();
            let (ad, an) = amd.map(|a| (format!("{:.2}", a[i][0]), format!("{:.2}", a[i][1]))).unwrap_or_default();
            println!(
                "| {valleys} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {ad} | {an} |",
                d.2, d.3, d.4, n.2, n.3, n.4
            );
        }
        let total = |v: usize, n: bool| med.iter().find(|m| m.0 == v && m.1 == n).map(|m| m.4).unwrap_or(f64::NAN);
        println!();
        println!("| cost ratio (total time) | amd_ao | AMD |");
        println!("|---|---|---|");
        let amd_ratio = |f: &dyn Fn(&[[f64; 2]; 4]) -> f64| amd.map(|a| format!("{:.2}", f(a))).unwrap_or_default();
        println!("| 16 / 8 valleys, depth | {:.2} | {} |", total(16, false) / total(8, false), amd_ratio(&|a| a[1][0] / a[0][0]));
        println!("| 32 / 8 valleys, depth | {:.2} | {} |", total(32, false) / total(8, false), amd_ratio(&|a| a[3][0] / a[0][0]));
        for v in VALLEYS {
            let i = VALLEYS.iter().position(|&x| x == v).unwrap_or(0);
            println!(
                "| depth+normal / depth, {v} valleys | {:.2} | {} |",
                total(v, true) / total(v, false),
                amd_ratio(&|a| a[i][1] / a[i][0])
            );
        }
    }
}
