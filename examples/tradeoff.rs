//! Run time against error: every configuration of the pruned matrix
//! ([`tradeoff::matrix`]: valleys × layer set-up × normals, plus blur and random taps) on every
//! ray-traced ground-truth scene. GPU time per pass (median of the reps, configurations
//! interleaved round by round, one context each) and the error against the CPU reference at
//! full precision (f64) and against the ground truth. Writes into OUT (default
//! `docs/tradeoff/quick` with `--quick`, else `docs/tradeoff/full`):
//! `tradeoff.csv` (one row per configuration × scene plus the mean over scenes), `tradeoff.md`
//! (the means sorted by time, Pareto front marked), `time_vs_psnr_mean.png`,
//! `time_vs_psnr_<scene>.png` and `strip_<scene>.png` (depth, truth, three settings, the
//! default's error).
//!
//! `cargo run --release --features testkit --example tradeoff -- [--quick] [--reps N]
//! [--size WxH] [--out DIR] [--scenes a,b,..] [--ref-all]`
//! (`--quick`: 480x270, 3 reps; default 1920x1080, 5 reps. Above 640x360 the f64 reference
//! (about 16 s a configuration and scene at 1080p on two cores) runs only for the single-layer
//! full-resolution fixed-tap 16-valley rows unless `--ref-all`.)

use amd_ao::ffi::desc::AO_TIMINGS;
use amd_ao::testkit::gt::{ErrorReport, GtKind};
use amd_ao::testkit::runner::HostRunner;
use amd_ao::testkit::tradeoff::{self, Canvas, Config, PassTimes, PlotPoint, SceneData, Setup, SETUP_COLOURS};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Cell {
    times: PassTimes,
    gt: ErrorReport,
    refr: Option<ErrorReport>,
}

fn fail(e: &str) -> ! {
    eprintln!("tradeoff: {e}");
    std::process::exit(1)
}

fn arg_value<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map(|s| s.as_str())
}

fn save(c: &Canvas, path: &Path) {
    image::RgbImage::from_raw(c.width, c.height, c.pixels.clone())
        .unwrap_or_else(|| fail("canvas size"))
        .save(path)
        .unwrap_or_else(|e| fail(&format!("{}: {e}", path.display())));
}

/// One frame of `cfg` on `sd` in a fresh context (for the image strips).
fn render_once(sd: &SceneData, cfg: &Config) -> Vec<f32> {
    let mut r = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
    tradeoff::configure(&mut r, sd, cfg);
    r.run_desc(&sd.scene).unwrap_or_else(|e| fail(&e)).0
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let reps: usize = arg_value(&args, "--reps").and_then(|s| s.parse().ok()).unwrap_or(if quick { 3 } else { 5 });
    let (w, h) = arg_value(&args, "--size")
        .and_then(|s| s.split_once('x'))
        .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
        .unwrap_or(if quick { (480u32, 270u32) } else { (1920, 1080) });
    let out = PathBuf::from(arg_value(&args, "--out").unwrap_or(if quick { "docs/tradeoff/quick" } else { "docs/tradeoff/full" }));
    let kinds: Vec<GtKind> = match arg_value(&args, "--scenes") {
        Some(s) => s.split(',').map(|n| GtKind::from_name(n).unwrap_or_else(|| fail(&format!("unknown scene {n}")))).collect(),
        None => GtKind::all().to_vec(),
    };
    let ref_all = args.iter().any(|a| a == "--ref-all") || w as u64 * h as u64 <= 640 * 360;
    std::fs::create_dir_all(&out).unwrap_or_else(|e| fail(&format!("{}: {e}", out.display())));
    let start = Instant::now();

    let device = HostRunner::new(false).unwrap_or_else(|e| fail(&e)).device_name();
    eprintln!("tradeoff: {device}, {w}x{h}, {reps} reps, ground truth of {} scenes", kinds.len());
    let scenes: Vec<SceneData> = kinds.iter().map(|&k| SceneData::load(k, w, h)).collect();
    let configs = tradeoff::matrix();
    let with_ref = |c: &Config| ref_all || (c.setup == Setup::Single(1) && !c.random && c.blur.is_none() && c.valleys == 16);

    // cells[config][scene]; configurations run in groups of one set-up (about 17 contexts).
    let mut references: Vec<(usize, Config, Vec<f32>)> = Vec::new();
    let mut cells: Vec<Vec<Option<Cell>>> = (0..configs.len()).map(|_| (0..scenes.len()).map(|_| None).collect()).collect();
    for setup in Setup::ALL {
        let idx: Vec<usize> = (0..configs.len()).filter(|&i| configs[i].setup == setup).collect();
        let mut runners: Vec<HostRunner> = idx.iter().map(|_| HostRunner::new(false).unwrap_or_else(|e| fail(&e))).collect();
        for (si, sd) in scenes.iter().enumerate() {
            for (r, &ci) in runners.iter_mut().zip(&idx) {
                tradeoff::configure(r, sd, &configs[ci]);
                // Warm-up: the first frames compile the pipelines (llvmpipe compiles at first
                // dispatch); later scenes only change the camera.
                for _ in 0..if si == 0 { 2 } else { 1 } {
                    r.run_desc(&sd.scene).unwrap_or_else(|e| fail(&e));
                }
            }
            references.clear();
            let mut stamps: Vec<Vec<AO_TIMINGS>> = vec![Vec::new(); idx.len()];
            let mut passes: Vec<Vec<AO_TIMINGS>> = vec![Vec::new(); idx.len()];
            let mut outputs: Vec<Vec<f32>> = vec![Vec::new(); idx.len()];
            for _ in 0..reps {
                for (k, r) in runners.iter_mut().enumerate() {
                    // The total from GPU timestamps; the split per pass from a profiled frame
                    // (each pass submitted on its own), as llvmpipe's per-pass stamps land late.
                    let (ao, t) = r.run_desc(&sd.scene).unwrap_or_else(|e| fail(&e));
                    stamps[k].push(t);
                    passes[k].push(r.run_desc_profiled(&sd.scene).unwrap_or_else(|e| fail(&e)));
                    outputs[k] = ao;
                }
            }
            for (k, &ci) in idx.iter().enumerate() {
                let cfg = &configs[ci];
                let mut times = PassTimes::median_of(&passes[k]);
                times.total = PassTimes::median_of(&stamps[k]).total;
                let gt = sd.vs_truth(&outputs[k]);
                // The f64 reference does not depend on the working precision: one per
                // configuration of the other dimensions and scene (the fp16 and fp32 rows share it).
                let refr = with_ref(cfg).then(|| {
                    let key = Config { fp32: false, ..*cfg };
                    let at = match references.iter().position(|(s, c, _)| *s == si && *c == key) {
                        Some(i) => i,
                        None => {
                            references.push((si, key, sd.reference_f64(cfg)));
                            references.len() - 1
                        }
                    };
                    sd.vs(&outputs[k], &references[at].2)
                });
                cells[ci][si] = Some(Cell { times, gt, refr });
            }
            eprintln!("  {:<10} {:<12} {} configurations, {:.0} s", setup.name(), sd.name(), idx.len(), start.elapsed().as_secs_f64());
        }
    }

    // Means over scenes (PSNR: the mean of the per-scene PSNRs).
    let mean = |ci: usize, f: &dyn Fn(&Cell) -> Option<f64>| -> f64 {
        let v: Vec<f64> = cells[ci].iter().flatten().filter_map(f).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let mean_time: Vec<f64> = (0..configs.len()).map(|ci| mean(ci, &|c| Some(c.times.total))).collect();
    let mean_psnr: Vec<f64> = (0..configs.len()).map(|ci| mean(ci, &|c| Some(c.gt.psnr))).collect();
    let front = tradeoff::pareto_front(&mean_time.iter().copied().zip(mean_psnr.iter().copied()).collect::<Vec<_>>());
    let front_no = |ci: usize| front.iter().position(|&f| f == ci).map(|p| p + 1);

    // CSV.
    let mut csv = String::from("device,size,scene,config,valleys,setup,blur,taps,normals,precision,pre_ms,ao_ms,upsample_ms,blur_ms,combine_ms,output_ms,total_ms,gt_rmse,gt_psnr,gt_mean_signed,gt_edge_rmse,gt_max,gt_ssim,ref_rmse,ref_psnr,ref_max,pareto\n");
    let f = |v: f64| if v.is_finite() { format!("{v:.5}") } else { format!("{v}") };
    for (ci, cfg) in configs.iter().enumerate() {
        let head = format!(
            "\"{device}\",{w}x{h},{{}},{},{},{},{},{},{},{}",
            cfg.label(),
            cfg.valleys,
            cfg.setup.name(),
            cfg.blur.map(|r| r.to_string()).unwrap_or_else(|| "none".into()),
            if cfg.random { "random_cb" } else { "fixed" },
            if cfg.normals { "on" } else { "off" },
            cfg.precision()
        );
        let row = |scene: &str, t: [f64; 7], g: [f64; 6], r: [f64; 3], p: &str| {
            let mut s = head.replace("{}", scene);
            for v in t.iter().chain(&g).chain(&r) {
                s.push(',');
                s.push_str(&f(*v));
            }
            let _ = writeln!(s, ",{p}");
            s
        };
        for (si, cell) in cells[ci].iter().enumerate() {
            let Some(c) = cell else { continue };
            let t = &c.times;
            let g = &c.gt;
            let r = c.refr.as_ref().map(|r| [r.rmse, r.psnr, r.max_abs]).unwrap_or([f64::NAN; 3]);
            csv.push_str(&row(
                scenes[si].name(),
                [t.pre, t.ao, t.upsample, t.blur, t.combine, t.output, t.total],
                [g.rmse, g.psnr, g.mean_signed, g.edge_rmse, g.max_abs, g.ssim],
                r,
                "",
            ));
        }
        let m = |g: &dyn Fn(&Cell) -> f64| mean(ci, &|c| Some(g(c)));
        let mr = |g: &dyn Fn(&ErrorReport) -> f64| mean(ci, &|c| c.refr.as_ref().map(g));
        csv.push_str(&row(
            "mean",
            [m(&|c| c.times.pre), m(&|c| c.times.ao), m(&|c| c.times.upsample), m(&|c| c.times.blur), m(&|c| c.times.combine), m(&|c| c.times.output), mean_time[ci]],
            [m(&|c| c.gt.rmse), mean_psnr[ci], m(&|c| c.gt.mean_signed), m(&|c| c.gt.edge_rmse), m(&|c| c.gt.max_abs), m(&|c| c.gt.ssim)],
            [mr(&|r| r.rmse), mr(&|r| r.psnr), mr(&|r| r.max_abs)],
            &front_no(ci).map(|p| p.to_string()).unwrap_or_default(),
        ));
    }
    std::fs::write(out.join("tradeoff.csv"), csv).unwrap_or_else(|e| fail(&e.to_string()));

    // Markdown: means sorted by time.
    let mut order: Vec<usize> = (0..configs.len()).collect();
    order.sort_by(|&a, &b| mean_time[a].total_cmp(&mean_time[b]));
    let mut md = String::new();
    let _ = writeln!(md, "# Run time against error, {w}x{h}\n");
    let _ = writeln!(md, "Device: **{device}**. {} scenes ({}), {reps} reps per configuration, configurations of one set-up interleaved round by round (one context each). Working precision: amd-fp16 (AMD's, the default) or fp32 (`m_WorkingPrecision`).\n", scenes.len(), kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(", "));
    let _ = writeln!(md, "Means over the scenes. Time: median total GPU time (timestamps) per frame; AO: the AO passes' median from profiled frames. Error against the ray-traced visibility (256 spp) over non-sky pixels: PSNR (peak 1, mean of the per-scene PSNRs), RMSE, mean signed error (negative = too dark), edge RMSE, max, SSIM. `vs f64`: PSNR of the GPU against the CPU reference at full precision{}. **P*n***: the n-th point of the Pareto front of (time, PSNR).\n", if ref_all { "" } else { " (single full-resolution fixed-tap 16-valley rows only at this size)" });
    let _ = writeln!(md, "| front | configuration | precision | total ms | AO ms | PSNR dB | RMSE | bias | edge RMSE | max | SSIM | vs f64 dB |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &ci in &order {
        let m = |g: &dyn Fn(&Cell) -> f64| mean(ci, &|c| Some(g(c)));
        let rp = mean(ci, &|c| c.refr.as_ref().map(|r| r.psnr.min(99.0)));
        let mark = front_no(ci).map(|p| format!("**P{p}**")).unwrap_or_default();
        let name = if front_no(ci).is_some() { format!("**{}**", configs[ci].label()) } else { configs[ci].label() };
        let _ = writeln!(
            md,
            "| {mark} | {name} | {} | {:.2} | {:.2} | {:.2} | {:.4} | {:+.4} | {:.4} | {:.3} | {:.4} | {} |",
            configs[ci].precision(),
            mean_time[ci],
            m(&|c| c.times.ao),
            mean_psnr[ci],
            m(&|c| c.gt.rmse),
            m(&|c| c.gt.mean_signed),
            m(&|c| c.gt.edge_rmse),
            m(&|c| c.gt.max_abs),
            m(&|c| c.gt.ssim),
            if rp.is_nan() { String::new() } else if rp >= 99.0 { "≥ 99".into() } else { format!("{rp:.1}") }
        );
    }
    let _ = writeln!(md, "\nvs f64 ≥ 99: the GPU output equals the reference's R8 codes (PSNR infinite, capped). Total run time of this benchmark: {:.0} s.", start.elapsed().as_secs_f64());
    std::fs::write(out.join("tradeoff.md"), &md).unwrap_or_else(|e| fail(&e.to_string()));

    // Plots.
    let legend: Vec<_> = Setup::ALL
        .iter()
        .map(|s| (SETUP_COLOURS[s.index()], false, s.name().to_uppercase()))
        .chain(std::iter::once(([90, 90, 90], true, "RANDOM TAPS".to_string())))
        .collect();
    let plot = |name: &str, times: &[f64], psnr: &[f64], title: &str| {
        let fr = tradeoff::pareto_front(&times.iter().copied().zip(psnr.iter().copied()).collect::<Vec<_>>());
        let pts: Vec<PlotPoint> = (0..configs.len())
            .map(|ci| PlotPoint {
                x: times[ci],
                y: psnr[ci],
                colour: SETUP_COLOURS[configs[ci].setup.index()],
                hollow: configs[ci].random,
                front: fr.iter().position(|&f| f == ci).map(|p| p + 1),
            })
            .collect();
        let sub = format!("{device}, {w}x{h}, {reps} reps, both working precisions; numbers = Pareto rank");
        let c = tradeoff::scatter_plot(title, &sub, "GPU TIME PER FRAME (MS, LOG)", "PSNR VS GROUND TRUTH (DB)", &pts, &legend);
        save(&c, &out.join(name));
    };
    plot("time_vs_psnr_mean.png", &mean_time, &mean_psnr, "TIME VS PSNR, MEAN OVER SCENES");
    for (si, sd) in scenes.iter().enumerate() {
        let t: Vec<f64> = (0..configs.len()).map(|ci| cells[ci][si].as_ref().map_or(f64::NAN, |c| c.times.total)).collect();
        let p: Vec<f64> = (0..configs.len()).map(|ci| cells[ci][si].as_ref().map_or(f64::NAN, |c| c.gt.psnr)).collect();
        plot(&format!("time_vs_psnr_{}.png", sd.name()), &t, &p, &format!("TIME VS PSNR, {}", sd.name().to_uppercase()));
    }

    // Image strips: the cheapest configuration, AMD's default, the best PSNR on the front.
    let cheapest = order[0];
    let default = configs.iter().position(|c| *c == Config::amd_default()).unwrap_or(0);
    let best = *front.last().unwrap_or(&default);
    for (si, sd) in scenes.iter().enumerate() {
        let mut panels = vec![
            ("DEPTH".to_string(), tradeoff::depth_panel(&sd.truth)),
            ("GROUND TRUTH".to_string(), tradeoff::grey_panel(&sd.truth.ao, w, h)),
        ];
        let mut default_ao = Vec::new();
        for (what, ci) in [("CHEAPEST", cheapest), ("AMD DEFAULT", default), ("BEST", best)] {
            let ao = render_once(sd, &configs[ci]);
            let psnr = cells[ci][si].as_ref().map_or(f64::NAN, |c| c.gt.psnr);
            panels.push((format!("{what}: {} {psnr:.1} DB", configs[ci].label()), tradeoff::grey_panel(&ao, w, h)));
            if ci == default {
                default_ao = ao;
            }
        }
        panels.push(("DEFAULT ERROR, BLUE DARK RED LIGHT +-0.5".to_string(), tradeoff::error_panel(&default_ao, &sd.truth, 0.5)));
        let title = format!("{}, {w}x{h}, {device}", sd.name().to_uppercase());
        save(&tradeoff::strip(&panels, &title), &out.join(format!("strip_{}.png", sd.name())));
    }
    println!("{md}");
    eprintln!("tradeoff: wrote {} in {:.0} s", out.display(), start.elapsed().as_secs_f64());
}
