//! GTAO's measurements (benchmarks, not tests):
//!
//! - `--accuracy` (the default): GTAO against the ray-traced truth on the six ground-truth
//!   scenes at 480x270, over thickness × slices × steps × denoiser passes (and normals from
//!   depth, falloff),
//!   beside all-white, the constant true mean and HDAO 16 valleys + normals; PSNR (bias) per
//!   scene and the mean. The table behind GTAO's defaults and docs/quality.md.
//! - `--timing`: GPU times per pass of GTAO's default and cheaper set-ups, and of HDAO 16
//!   valleys + normals and HDAO's cheapest single layer (8 valleys, depth only), on the room scene at 1920x1080, same device, one context a variant,
//!   interleaved rounds, medians (`AMD_AO_KERNEL=tile` for the shared-tile HDAO kernel).
//!
//! - `--meshes`: the real-mesh scenes (`GtKind::meshes()`, held-out ones marked) at 1280x720
//!   (`--size WxH`): all white, the constant true mean, HDAO 16 + normals, the tutorial SSAO,
//!   GTAO's default at both resolutions, its bitmask variants, and the GTAO presets; PSNR (bias)
//!   per scene.
//!
//! `cargo run --release --features testkit --example gtao -- [--accuracy | --timing | --meshes] [--rounds N] [--size WxH]`
//! (`--size` for `--meshes`, default 1280x720, and `--timing`, default 1920x1080)

use amd_ao::ffi::desc::AO_TIMINGS;
use amd_ao::hdao::{FovMode, NormalDecode};
use amd_ao::testkit::gt::{self, GtKind, Target};
use amd_ao::testkit::runner::{default_gtao, HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, SceneKind};
use amd_ao::testkit::xegtao::XeGtaoRunner;

const XEGTAO: &str = "XeGTAO-style High (3x3, 1 denoiser pass, full resolution)";

fn accuracy(runner: &mut HostRunner) {
    let (w, h) = (480u32, 270u32);
    let truths: Vec<gt::GroundTruth> = GtKind::all().iter().map(|&k| gt::ground_truth(k, w, h, gt::DEFAULT_SPP)).collect();
    let row = |name: &str, reps: Vec<gt::ErrorReport>| {
        let cells: Vec<String> = reps.iter().map(|r| format!("{:.2} ({:+.3})", r.psnr, r.mean_signed)).collect();
        let mean = reps.iter().map(|r| r.psnr).sum::<f64>() / reps.len() as f64;
        println!("| {name} | {} | {mean:.2} |", cells.join(" | "));
    };
    println!("{w}x{h}, PSNR in dB (mean signed error) against {} spp visibility within each scene's R\n", gt::DEFAULT_SPP);
    println!("| method | {} | mean PSNR |", GtKind::all().map(|k| k.name()).join(" | "));
    println!("|---|{}---|", "---|".repeat(GtKind::all().len()));
    row("all white", truths.iter().map(|t| t.baselines(Target::Visibility).0).collect());
    row("constant true mean", truths.iter().map(|t| t.baselines(Target::Visibility).1).collect());
    let hdao = |r: &mut HostRunner, t: &gt::GroundTruth| t.evaluate(&r.hdao16_of(t).unwrap_or_else(|e| panic!("{e}")), Target::Visibility);
    row("HDAO 16 + normals", truths.iter().map(|t| hdao(runner, t)).collect());
    for thickness in [0.0f32, 0.1, 0.25, 0.5] {
        for (slices, steps) in [(2u32, 3u32), (2, 4), (3, 3), (4, 4), (4, 8)] {
            for denoise in [0u32, 2] {
                for normals in [true, false] {
                    if !normals && ((slices, steps) != (2, 4) || denoise != 2) {
                        continue;
                    }
                    let reps = truths
                        .iter()
                        .map(|t| {
                            let edit = |g: &mut amd_ao::settings::GtaoParams| {
                                g.thickness = thickness;
                                g.slices = slices;
                                g.steps = steps;
                                g.denoise = denoise;
                            };
                            t.evaluate(&runner.gtao_of(t, normals, edit).unwrap_or_else(|e| panic!("{e}")), Target::Visibility)
                        })
                        .collect();
                    let n = if normals { "normals" } else { "normals from depth" };
                    row(&format!("GTAO thickness {thickness}, {slices}x{steps}, denoise {denoise}, {n}"), reps);
                }
            }
        }
    }
    for falloff in [0.0f32, 0.2, 0.5] {
        let reps = truths
            .iter()
            .map(|t| t.evaluate(&runner.gtao_of(t, true, |g| g.falloff = falloff).unwrap_or_else(|e| panic!("{e}")), Target::Visibility))
            .collect();
        row(&format!("GTAO default, falloff {falloff}"), reps);
    }
}

fn meshes(runner: &mut HostRunner, w: u32, h: u32) {
    let kinds = GtKind::meshes();
    let truths: Vec<gt::GroundTruth> = kinds.iter().map(|&k| gt::ground_truth(k, w, h, gt::DEFAULT_SPP)).collect();
    let names: Vec<String> = kinds.iter().map(|k| if k.is_held_out() { format!("{} (held out)", k.name()) } else { k.name().to_string() }).collect();
    println!("{w}x{h}, PSNR in dB (mean signed error) against {} spp visibility within each scene's R\n", gt::DEFAULT_SPP);
    println!("| method | {} | mean PSNR |", names.join(" | "));
    println!("|---|{}---|", "---|".repeat(kinds.len()));
    let row = |name: &str, reps: Vec<gt::ErrorReport>| {
        let cells: Vec<String> = reps.iter().map(|r| format!("{:.2} ({:+.3})", r.psnr, r.mean_signed)).collect();
        let mean = reps.iter().map(|r| r.psnr).sum::<f64>() / reps.len() as f64;
        println!("| {name} | {} | {mean:.2} |", cells.join(" | "));
    };
    row("all white", truths.iter().map(|t| t.baselines(Target::Visibility).0).collect());
    row("constant true mean", truths.iter().map(|t| t.baselines(Target::Visibility).1).collect());
    row("HDAO 16 + normals", truths.iter().map(|t| t.evaluate(&runner.hdao16_of(t).unwrap_or_else(|e| panic!("{e}")), Target::Visibility)).collect());
    // A baseline's row: `run` loads a scene at its radius and renders it.
    let baseline = |name: &str, run: &mut dyn FnMut(&amd_ao::testkit::scenes::Scene, f32) -> Result<Vec<f32>, String>| {
        row(name, truths.iter().map(|t| t.evaluate(&run(&t.scene(), t.radius).unwrap_or_else(|e| panic!("{e}")), Target::Visibility)).collect());
    };
    let mut ssao = amd_ao::testkit::ssao::SsaoRunner::new(w, h).unwrap_or_else(|e| panic!("{e}"));
    baseline("tutorial SSAO (64 samples, 4x4 blur)", &mut |s, r| ssao.load(s, r).and_then(|_| ssao.render()).map(|o| o.0));
    let mut xe = XeGtaoRunner::new(w, h).unwrap_or_else(|e| panic!("{e}"));
    baseline(XEGTAO, &mut |s, r| xe.load(s, r).and_then(|_| xe.render()).map(|o| o.0));
    let gtao_row = |runner: &mut HostRunner, name: &str, edit: &dyn Fn(&mut amd_ao::settings::GtaoParams, f32)| {
        let reps = truths
            .iter()
            .map(|t| t.evaluate(&runner.gtao_of(t, true, |g| edit(g, t.radius)).unwrap_or_else(|e| panic!("{e}")), Target::Visibility))
            .collect();
        row(name, reps);
    };
    use amd_ao::settings::GtaoResolution::{Full, Half};
    let auto = if amd_ao::settings::GtaoResolution::Auto.half(w, h) { "half" } else { "full" };
    gtao_row(runner, &format!("GTAO default (AUTO: {auto} resolution)"), &|_, _| {});
    gtao_row(runner, "GTAO default, full resolution", &|g, _| g.resolution = Full);
    gtao_row(runner, "GTAO default, half resolution", &|g, _| g.resolution = Half);
    gtao_row(runner, "GTAO default, bitmask thickness 0.25", &|g, _| g.thickness = 0.25);
    gtao_row(runner, "GTAO default, bitmask thickness 0.75 R", &|g, r| g.thickness = 0.75 * r);
    let presets = ["LOW", "MEDIUM", "HIGH", "ULTRA"];
    for (i, &(slices, steps, thickness, denoise, resolution)) in amd_ao::presets::GTAO_TUNED.iter().enumerate() {
        gtao_row(runner, &format!("GTAO_{} ({slices}x{steps}, thickness {thickness} R, denoise {denoise}, {resolution:?})", presets[i]), &|g, r| {
            (g.slices, g.steps, g.thickness, g.denoise, g.resolution) = (slices, steps, thickness * r, denoise, resolution);
        });
    }
}

fn median(mut v: Vec<f32>) -> f32 {
    v.sort_by(f32::total_cmp);
    v[v.len() / 2]
}

fn timing(rounds: usize, (w, h): (u32, u32)) {
    let scene = scenes::render(SceneKind::Room, w, h);
    let mut cfg = RunConfig::new(16, Some(NormalDecode::Signed));
    cfg.fov_mode = FovMode::Exact;
    use amd_ao::settings::GtaoResolution::{Full, Half};
    let with = |f: &dyn Fn(&mut amd_ao::settings::GtaoParams)| {
        let mut g = default_gtao();
        f(&mut g);
        Some(g)
    };
    let variants: Vec<(String, Option<amd_ao::settings::GtaoParams>)> = vec![
        ("HDAO 16 valleys + normals".into(), None),
        ("GTAO default (2x8, classic horizons, 2 denoiser passes; AUTO: half resolution here)".into(), with(&|_| {})),
        ("GTAO 2x8 default, full resolution".into(), with(&|g| g.resolution = Full)),
        ("GTAO 2x8 default, half resolution".into(), with(&|g| g.resolution = Half)),
        ("GTAO 2x8, half, no denoiser".into(), with(&|g| g.denoise = 0)),
        ("GTAO 2x8, half, bitmask 0.25".into(), with(&|g| g.thickness = 0.25)),
        ("GTAO 2x12, half (GTAO_MEDIUM)".into(), with(&|g| g.steps = 12)),
        ("GTAO 2x16, half (GTAO_HIGH)".into(), with(&|g| g.steps = 16)),
        ("GTAO 2x3, half".into(), with(&|g| g.steps = 3)),
        ("GTAO 2x3, full resolution".into(), with(&|g| (g.steps, g.resolution) = (3, Full))),
        // The cheap ends of both fronts: HDAO's cheapest single layer, GTAO_LOW and below it.
        ("HDAO 8 valleys, depth only".into(), None),
        ("GTAO 1x4, half (GTAO_LOW)".into(), with(&|g| (g.slices, g.steps) = (1, 4))),
        ("GTAO 1x4, half, 1 denoiser pass".into(), with(&|g| (g.slices, g.steps, g.denoise) = (1, 4, 1))),
        ("GTAO 1x4, half, no denoiser".into(), with(&|g| (g.slices, g.steps, g.denoise) = (1, 4, 0))),
    ];
    let mut cheap = RunConfig::new(8, None);
    cheap.fov_mode = FovMode::Exact;
    // One context a variant: a technique switch is a Resize, and llvmpipe compiles a pipeline at
    // its first dispatch, which would land in the next frame's timestamps.
    let mut runners: Vec<HostRunner> = variants
        .iter()
        .map(|(name, g)| {
            let mut r = HostRunner::new(false).unwrap_or_else(|e| panic!("{e}"));
            r.configure(&scene, if name.starts_with("HDAO 8") { &cheap } else { &cfg });
            if let Some(g) = g {
                r.configure_gtao(g);
            }
            r
        })
        .collect();
    println!("Device: {}\n", runners[0].device_name());
    // The XeGTAO-style baseline at GTAO's default radius, on its own device object (the same device).
    let mut xe = XeGtaoRunner::new(w, h).unwrap_or_else(|e| panic!("{e}"));
    if xe.device_name() != runners[0].device_name() {
        panic!("the XeGTAO-style baseline ran on {}, the library on {}", xe.device_name(), runners[0].device_name());
    }
    xe.load(&scene, default_gtao().radius).unwrap_or_else(|e| panic!("{e}"));
    let mut times: Vec<Vec<AO_TIMINGS>> = vec![Vec::new(); variants.len()];
    let mut xe_times: Vec<[f64; 3]> = Vec::new();
    for round in 0..rounds + 2 {
        for (i, r) in runners.iter_mut().enumerate() {
            let t = r.run_desc(&scene).unwrap_or_else(|e| panic!("{e}")).1;
            // Rounds 0 and 1 warm up.
            if round > 1 {
                times[i].push(t);
            }
        }
        let t = xe.time().unwrap_or_else(|e| panic!("{e}"));
        if round > 1 {
            xe_times.push(t);
        }
    }
    println!("{w}x{h} room, GPU timestamps, median of {rounds} interleaved rounds (AMD_AO_KERNEL={})\n", std::env::var("AMD_AO_KERNEL").unwrap_or_else(|_| "auto".into()));
    println!("| variant | pre-filter (ms) | AO pass (ms) | denoiser + upsample (ms) | total (ms) | total / HDAO's |");
    println!("|---|---|---|---|---|---|");
    let med = |i: usize, f: &dyn Fn(&AO_TIMINGS) -> f32| median(times[i].iter().map(f).collect());
    let total0 = med(0, &|t| t.m_TotalMs);
    for (i, (name, _)) in variants.iter().enumerate() {
        let total = med(i, &|t| t.m_TotalMs);
        println!(
            "| {name} | {:.2} | {:.2} | {:.2} | {total:.2} | {:.2} |",
            med(i, &|t| t.m_PreprocessMs),
            med(i, &|t| t.m_AoPassMs),
            med(i, &|t| t.m_BlurMs),
            total / total0
        );
    }
    let xmed = |k: usize| median(xe_times.iter().map(|t| t[k] as f32).collect());
    let xtotal = median(xe_times.iter().map(|t| t.iter().sum::<f64>() as f32).collect());
    println!("| {XEGTAO} | {:.2} | {:.2} | {:.2} | {xtotal:.2} | {:.2} |", xmed(0), xmed(1), xmed(2), xtotal / total0);
    println!("\nGTAO default / XeGTAO-style High: {:.2}", med(1, &|t| t.m_TotalMs) / xtotal);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rounds = args.iter().position(|a| a == "--rounds").and_then(|i| args.get(i + 1)).and_then(|n| n.parse().ok()).unwrap_or(5);
    let mut runner = HostRunner::new(false).unwrap_or_else(|e| panic!("{e}"));
    println!("Device: {}\n", runner.device_name());
    let size = args.iter().position(|a| a == "--size").and_then(|i| args.get(i + 1)).and_then(|s| {
        let (w, h) = s.split_once('x')?;
        Some((w.parse().ok()?, h.parse().ok()?))
    });
    if args.iter().any(|a| a == "--meshes") {
        let (w, h) = size.unwrap_or((1280, 720));
        meshes(&mut runner, w, h);
    } else if args.iter().any(|a| a == "--timing") {
        drop(runner);
        timing(rounds, size.unwrap_or((1920, 1080)));
    } else {
        accuracy(&mut runner);
    }
}
