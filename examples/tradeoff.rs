//! Run time against error, every method on the same device in one run, on every ray-traced
//! ground-truth scene:
//!
//! - HDAO: every configuration of the pruned matrix ([`tradeoff::matrix`]: valleys × layer
//!   set-up × normals, plus blur and random taps, the FP32 working precision and the presets);
//!   GPU time per pass (median of the reps, configurations interleaved round by round, one
//!   context each) and the error against the CPU reference at full precision (f64);
//! - GTAO: slices × steps × thickness × denoiser passes ([`tradeoff::gtao_matrix`] and its cheap
//!   end [`tradeoff::gtao_cheap_end`], plus the
//!   library's default and the GTAO presets), one context per `m_GtaoResolution` (a change of it
//!   is a Resize), configurations interleaved round by round (the other fields are read per
//!   frame);
//! - four baselines: the all-white image, the constant image of the true mean (an oracle; both
//!   cost nothing), the tutorial hemisphere SSAO ([`amd_ao::testkit::ssao`]) and the
//!   XeGTAO-style GTAO at its High preset ([`amd_ao::testkit::xegtao`]), each timed by its own
//!   GPU timestamps on the same device.
//!
//! All against the ground truth, scene by scene: every method's measurements of a scene run back
//! to back, so that the machine's drift over a long run moves the methods together. Writes into OUT (default `docs/tradeoff/quick` with `--quick`,
//! else `docs/tradeoff/full`): `tradeoff.csv` (one row per configuration × scene plus the mean
//! over scenes), `tradeoff.md` (the means sorted by time, the Pareto front over every method
//! and each method's own front), `time_vs_psnr_mean.png`, `time_vs_psnr_<scene>.png` and
//! `strip_<scene>.png` (depth, truth, HDAO's default and best, GTAO's default, the SSAO, GTAO's
//! error).
//!
//! `cargo run --release --features testkit --example tradeoff -- [--quick] [--reps N]
//! [--size WxH] [--out DIR] [--scenes a,b,..] [--ref-all] [--no-hdao]`
//! (`--quick`: 480x270, 3 reps, a coarser GTAO grid; default 1920x1080, 5 reps. Above 640x360
//! the f64 reference (about 16 s a configuration and scene at 1080p on two cores) runs only for
//! the single-layer full-resolution fixed-tap 16-valley rows unless `--ref-all`. `--no-hdao`:
//! only HDAO's 16-valley single-layer rows, for a quick look at the other methods.)

use amd_ao::ffi::desc::AO_TIMINGS;
use amd_ao::testkit::gt::{ErrorReport, GtKind, Target};
use amd_ao::testkit::runner::HostRunner;
use amd_ao::testkit::ssao::SsaoRunner;
use amd_ao::testkit::xegtao::XeGtaoRunner;
use amd_ao::testkit::tradeoff::{self, Canvas, Config, GtaoConfig, PassTimes, PlotPoint, Rgb, SceneData, Setup, SETUP_COLOURS};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Cell {
    times: PassTimes,
    gt: ErrorReport,
    refr: Option<ErrorReport>,
}

/// Which method a row measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Method {
    Hdao,
    Gtao,
    Ssao,
    XeGtao,
    White,
    Mean,
}

impl Method {
    const ALL: [Method; 6] = [Method::Hdao, Method::Gtao, Method::Ssao, Method::XeGtao, Method::White, Method::Mean];
    fn name(self) -> &'static str {
        match self {
            Method::Hdao => "HDAO",
            Method::Gtao => "GTAO",
            Method::Ssao => "tutorial SSAO",
            Method::XeGtao => "XeGTAO-style",
            Method::White => "all white",
            Method::Mean => "constant true mean",
        }
    }
}

const GTAO_COLOUR: Rgb = [23, 190, 207];
const SSAO_COLOUR: Rgb = [188, 189, 34];
const XEGTAO_COLOUR: Rgb = [148, 103, 189];

/// One row of the tables: a method's configuration and its cell on each scene.
struct Row {
    method: Method,
    label: String,
    hdao: Option<Config>,
    gtao: Option<GtaoConfig>,
    cells: Vec<Option<Cell>>,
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

/// One frame of HDAO `cfg` on `sd` in a fresh context (for the image strips).
fn render_once(sd: &SceneData, cfg: &Config) -> Vec<f32> {
    let mut r = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
    tradeoff::configure(&mut r, sd, cfg);
    r.run_desc(&sd.scene).unwrap_or_else(|e| fail(&e)).0
}

/// A number for the tables: NaN as an empty cell.
fn num(v: f64, prec: usize) -> String {
    if v.is_finite() {
        format!("{v:.prec$}")
    } else {
        String::new()
    }
}

/// HDAO on one scene: every configuration of the matrix, in groups of one set-up (about 17
/// contexts at a time, made for the scene), the group's configurations interleaved round by round.
fn measure_hdao(configs: &[Config], sd: &SceneData, reps: usize, ref_all: bool, start: &Instant) -> Vec<(usize, Cell)> {
    let with_ref = |c: &Config| ref_all || (c.setup == Setup::Single(1) && !c.random && c.blur.is_none() && c.valleys == 16);
    let mut references: Vec<(Config, Vec<f32>)> = Vec::new();
    let mut cells = Vec::new();
    for setup in Setup::ALL {
        let idx: Vec<usize> = (0..configs.len()).filter(|&i| configs[i].setup == setup).collect();
        if idx.is_empty() {
            continue;
        }
        let mut runners: Vec<HostRunner> = idx.iter().map(|_| HostRunner::new(false).unwrap_or_else(|e| fail(&e))).collect();
        for (r, &ci) in runners.iter_mut().zip(&idx) {
            tradeoff::configure(r, sd, &configs[ci]);
            // Warm-up: the first frames compile the pipelines (llvmpipe compiles at first dispatch).
            for _ in 0..2 {
                r.run_desc(&sd.scene).unwrap_or_else(|e| fail(&e));
            }
        }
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
            // The f64 reference does not depend on the working precision: one per configuration
            // of the other dimensions (the fp16 and fp32 rows share it).
            let refr = with_ref(cfg).then(|| {
                let key = Config { fp32: false, ..*cfg };
                let at = match references.iter().position(|(c, _)| *c == key) {
                    Some(i) => i,
                    None => {
                        references.push((key, sd.reference_f64(cfg)));
                        references.len() - 1
                    }
                };
                sd.vs(&outputs[k], &references[at].1)
            });
            cells.push((ci, Cell { times, gt, refr }));
        }
        eprintln!("  {:<10} {:<12} {} configurations, {:.0} s", setup.name(), sd.name(), idx.len(), start.elapsed().as_secs_f64());
    }
    cells
}

/// GTAO on one scene: one context per value of `m_GtaoResolution` (a change of it is a Resize),
/// each one's configurations interleaved round by round (the other GTAO fields are read per
/// frame). Returns each configuration's cell and output.
fn measure_gtao(runners: &mut [(amd_ao::settings::GtaoResolution, HostRunner)], configs: &[GtaoConfig], sd: &SceneData, reps: usize, start: &Instant) -> Vec<(Cell, Vec<f32>)> {
    let mut out: Vec<Option<(Cell, Vec<f32>)>> = configs.iter().map(|_| None).collect();
    for (resolution, r) in runners.iter_mut() {
        let idx: Vec<usize> = (0..configs.len()).filter(|&i| configs[i].resolution == *resolution).collect();
        if idx.is_empty() {
            continue;
        }
        let group: Vec<GtaoConfig> = idx.iter().map(|&i| configs[i]).collect();
        let runs = tradeoff::run_gtao(r, sd, &group, reps).unwrap_or_else(|e| fail(&e));
        for (&ci, (times, ao)) in idx.iter().zip(runs) {
            out[ci] = Some((Cell { times, gt: sd.vs_truth(&ao), refr: None }, ao));
        }
    }
    eprintln!("  GTAO       {:<12} {} configurations, {:.0} s", sd.name(), configs.len(), start.elapsed().as_secs_f64());
    out.into_iter().map(|c| c.unwrap_or_else(|| fail("a GTAO configuration without a context for its resolution"))).collect()
}

/// The tutorial SSAO on one scene: one frame for the output, then `reps` timed frames.
fn measure_ssao(r: &mut SsaoRunner, sd: &SceneData, reps: usize) -> (Cell, Vec<f32>) {
    r.load(&sd.scene, sd.truth.radius).unwrap_or_else(|e| fail(&e));
    // The first frame compiles (llvmpipe) and is not timed.
    let (ao, _) = r.render().unwrap_or_else(|e| fail(&e));
    let t: Vec<(f64, f64)> = (0..reps).map(|_| r.time().unwrap_or_else(|e| fail(&e))).collect();
    let total = tradeoff::median(&t.iter().map(|x| x.0).collect::<Vec<_>>());
    let ao_ms = tradeoff::median(&t.iter().map(|x| x.1).collect::<Vec<_>>());
    let times = PassTimes { ao: ao_ms, blur: total - ao_ms, total, ..PassTimes::default() };
    (Cell { times, gt: sd.vs_truth(&ao), refr: None }, ao)
}

/// The XeGTAO-style GTAO (High) on one scene: one frame for the output, then `reps` timed frames.
fn measure_xegtao(r: &mut XeGtaoRunner, sd: &SceneData, reps: usize) -> Cell {
    r.load(&sd.scene, sd.truth.radius).unwrap_or_else(|e| fail(&e));
    // The first frame compiles (llvmpipe) and is not timed.
    let (ao, _) = r.render().unwrap_or_else(|e| fail(&e));
    let t: Vec<[f64; 3]> = (0..reps).map(|_| r.time().unwrap_or_else(|e| fail(&e))).collect();
    let med = |k: usize| tradeoff::median(&t.iter().map(|x| x[k]).collect::<Vec<_>>());
    let total = tradeoff::median(&t.iter().map(|x| x.iter().sum()).collect::<Vec<_>>());
    let times = PassTimes { pre: med(0), ao: med(1), blur: med(2), total, ..PassTimes::default() };
    Cell { times, gt: sd.vs_truth(&ao), refr: None }
}

/// The two images that cost nothing (times NaN: off the plots and the fronts).
fn baseline_row(scenes: &[SceneData], method: Method) -> Row {
    let nan = PassTimes { pre: f64::NAN, ao: f64::NAN, upsample: f64::NAN, blur: f64::NAN, combine: f64::NAN, output: f64::NAN, total: f64::NAN };
    let cells = scenes
        .iter()
        .map(|sd| {
            let (white, mean) = sd.truth.baselines(Target::Visibility);
            Some(Cell { times: nan, gt: if method == Method::White { white } else { mean }, refr: None })
        })
        .collect();
    Row { method, label: method.name().into(), hdao: None, gtao: None, cells }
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
    let no_hdao = args.iter().any(|a| a == "--no-hdao");
    std::fs::create_dir_all(&out).unwrap_or_else(|e| fail(&format!("{}: {e}", out.display())));
    let start = Instant::now();

    let device = HostRunner::new(false).unwrap_or_else(|e| fail(&e)).device_name();
    eprintln!("tradeoff: {device}, {w}x{h}, {reps} reps, ground truth of {} scenes", kinds.len());
    let scenes: Vec<SceneData> = kinds.iter().map(|&k| SceneData::load(k, w, h)).collect();
    let mut configs = tradeoff::matrix();
    if no_hdao {
        configs.retain(|c| c.setup == Setup::Single(1) && c.valleys == 16 && c.blur.is_none() && !c.random);
    }
    let mut gtao_configs = tradeoff::gtao_matrix(quick);
    gtao_configs.extend(tradeoff::gtao_cheap_end().into_iter().filter(|c| !tradeoff::gtao_matrix(quick).contains(c)));

    // Scene by scene, every method's measurements back to back, so that the machine's drift
    // (llvmpipe's speed moves by tens of percent over minutes) moves all methods together.
    let none = |n: usize| -> Vec<Vec<Option<Cell>>> { (0..n).map(|_| (0..scenes.len()).map(|_| None).collect()).collect() };
    let (mut hdao_cells, mut gtao_cells) = (none(configs.len()), none(gtao_configs.len()));
    let (mut ssao_cells, mut xegtao_cells): (Vec<Option<Cell>>, Vec<Option<Cell>>) = (Vec::new(), Vec::new());
    let (mut gtao_default_out, mut ssao_out) = (Vec::new(), Vec::new());
    let default_gtao = gtao_configs.iter().position(|c| *c == GtaoConfig::library_default());
    let mut gtao_runners: Vec<(amd_ao::settings::GtaoResolution, HostRunner)> =
        amd_ao::settings::GtaoResolution::ALL.iter().map(|&r| (r, HostRunner::new(false).unwrap_or_else(|e| fail(&e)))).collect();
    let mut ssao = SsaoRunner::new(w, h).unwrap_or_else(|e| fail(&e));
    let mut xegtao = XeGtaoRunner::new(w, h).unwrap_or_else(|e| fail(&e));
    for (name, other) in [("SSAO", ssao.device_name()), ("XeGTAO-style GTAO", xegtao.device_name())] {
        if other != device {
            fail(&format!("the {name} ran on {other}, the library on {device}"));
        }
    }
    for (si, sd) in scenes.iter().enumerate() {
        for (ci, cell) in measure_hdao(&configs, sd, reps, ref_all, &start) {
            hdao_cells[ci][si] = Some(cell);
        }
        let mut runs = measure_gtao(&mut gtao_runners, &gtao_configs, sd, reps, &start);
        gtao_default_out.push(default_gtao.map(|d| std::mem::take(&mut runs[d].1)).unwrap_or_default());
        for (ci, (cell, _)) in runs.into_iter().enumerate() {
            gtao_cells[ci][si] = Some(cell);
        }
        let (cell, ao) = measure_ssao(&mut ssao, sd, reps);
        ssao_cells.push(Some(cell));
        ssao_out.push(ao);
        xegtao_cells.push(Some(measure_xegtao(&mut xegtao, sd, reps)));
    }

    let mut rows: Vec<Row> = Vec::new();
    for (cfg, cells) in configs.iter().zip(hdao_cells) {
        rows.push(Row { method: Method::Hdao, label: cfg.label(), hdao: Some(*cfg), gtao: None, cells });
    }
    for (cfg, cells) in gtao_configs.iter().zip(gtao_cells) {
        let mut label = cfg.label();
        if *cfg == GtaoConfig::library_default() {
            label.push_str(" (default)");
        }
        if let Some(p) = (0..4).find(|&i| GtaoConfig::preset(i) == Some(*cfg)) {
            label.push_str(&format!(" (preset {})", ["LOW", "MEDIUM", "HIGH", "ULTRA"][p]));
        }
        rows.push(Row { method: Method::Gtao, label, hdao: None, gtao: Some(*cfg), cells });
    }
    rows.push(Row { method: Method::Ssao, label: "SSAO 64 samples + 4x4 blur".into(), hdao: None, gtao: None, cells: ssao_cells });
    rows.push(Row { method: Method::XeGtao, label: "XeGTAO-style High (3x3, 1 denoiser pass)".into(), hdao: None, gtao: None, cells: xegtao_cells });
    rows.push(baseline_row(&scenes, Method::White));
    rows.push(baseline_row(&scenes, Method::Mean));

    // Means over scenes (PSNR: the mean of the per-scene PSNRs).
    let mean = |ri: usize, f: &dyn Fn(&Cell) -> Option<f64>| -> f64 {
        let v: Vec<f64> = rows[ri].cells.iter().flatten().filter_map(f).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let mean_time: Vec<f64> = (0..rows.len()).map(|ri| mean(ri, &|c| Some(c.times.total))).collect();
    let mean_psnr: Vec<f64> = (0..rows.len()).map(|ri| mean(ri, &|c| Some(c.gt.psnr))).collect();
    let front_of = |times: &[f64], psnr: &[f64], keep: &dyn Fn(usize) -> bool| -> Vec<usize> {
        let pts: Vec<(f64, f64)> = (0..rows.len()).map(|ri| if keep(ri) { (times[ri], psnr[ri]) } else { (f64::NAN, f64::NAN) }).collect();
        tradeoff::pareto_front(&pts)
    };
    let front = front_of(&mean_time, &mean_psnr, &|_| true);
    let method_fronts: Vec<Vec<usize>> = Method::ALL.iter().map(|&m| front_of(&mean_time, &mean_psnr, &|ri| rows[ri].method == m)).collect();
    let front_no = |ri: usize| front.iter().position(|&f| f == ri).map(|p| p + 1);
    let method_front_no = |ri: usize| {
        let m = Method::ALL.iter().position(|&m| m == rows[ri].method).unwrap_or(0);
        method_fronts[m].iter().position(|&f| f == ri).map(|p| p + 1)
    };

    // CSV.
    let mut csv = String::from("device,size,scene,method,config,valleys,setup,blur,taps,normals,precision,slices,steps,thickness_per_radius,denoise,pre_ms,ao_ms,upsample_ms,blur_ms,combine_ms,output_ms,total_ms,gt_rmse,gt_psnr,gt_mean_signed,gt_edge_rmse,gt_max,gt_ssim,ref_rmse,ref_psnr,ref_max,pareto,method_pareto\n");
    let f = |v: f64| if v.is_finite() { format!("{v:.5}") } else { format!("{v}") };
    for (ri, row) in rows.iter().enumerate() {
        let hd = row.hdao.map(|c| {
            [
                c.valleys.to_string(),
                c.setup.name(),
                c.blur.map(|r| r.to_string()).unwrap_or_else(|| "none".into()),
                if c.random { "random_cb" } else { "fixed" }.into(),
                if c.normals { "on" } else { "off" }.into(),
                c.precision().into(),
            ]
            .join(",")
        });
        let gt = row.gtao.map(|g| format!("{},{},{},{}", g.slices, g.steps, g.thickness, g.denoise));
        let head = format!(
            "\"{device}\",{w}x{h},{{}},{},\"{}\",{},{}",
            row.method.name(),
            row.label,
            hd.unwrap_or_else(|| if row.gtao.is_some() { ",,,,on,fp32".into() } else { ",,,,,".into() }),
            gt.unwrap_or_else(|| ",,,".into())
        );
        let line = |scene: &str, t: [f64; 7], g: [f64; 6], r: [f64; 3], p: &str, mp: &str| {
            let mut s = head.replace("{}", scene);
            for v in t.iter().chain(&g).chain(&r) {
                s.push(',');
                s.push_str(&f(*v));
            }
            let _ = writeln!(s, ",{p},{mp}");
            s
        };
        for (si, cell) in row.cells.iter().enumerate() {
            let Some(c) = cell else { continue };
            let t = &c.times;
            let g = &c.gt;
            let r = c.refr.as_ref().map(|r| [r.rmse, r.psnr, r.max_abs]).unwrap_or([f64::NAN; 3]);
            csv.push_str(&line(
                scenes[si].name(),
                [t.pre, t.ao, t.upsample, t.blur, t.combine, t.output, t.total],
                [g.rmse, g.psnr, g.mean_signed, g.edge_rmse, g.max_abs, g.ssim],
                r,
                "",
                "",
            ));
        }
        let m = |g: &dyn Fn(&Cell) -> f64| mean(ri, &|c| Some(g(c)));
        let mr = |g: &dyn Fn(&ErrorReport) -> f64| mean(ri, &|c| c.refr.as_ref().map(g));
        csv.push_str(&line(
            "mean",
            [m(&|c| c.times.pre), m(&|c| c.times.ao), m(&|c| c.times.upsample), m(&|c| c.times.blur), m(&|c| c.times.combine), m(&|c| c.times.output), mean_time[ri]],
            [m(&|c| c.gt.rmse), mean_psnr[ri], m(&|c| c.gt.mean_signed), m(&|c| c.gt.edge_rmse), m(&|c| c.gt.max_abs), m(&|c| c.gt.ssim)],
            [mr(&|r| r.rmse), mr(&|r| r.psnr), mr(&|r| r.max_abs)],
            &front_no(ri).map(|p| p.to_string()).unwrap_or_default(),
            &method_front_no(ri).map(|p| p.to_string()).unwrap_or_default(),
        ));
    }
    std::fs::write(out.join("tradeoff.csv"), csv).unwrap_or_else(|e| fail(&e.to_string()));

    // Markdown: the fronts per method, then every row's means sorted by time.
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| mean_time[a].total_cmp(&mean_time[b]));
    let mut md = String::new();
    let _ = writeln!(md, "# Run time against error, {w}x{h}\n");
    let _ = writeln!(md, "Device: **{device}** (every method, one run). {} scenes ({}), {reps} reps per configuration. HDAO: configurations of one set-up interleaved round by round (one context each); working precision amd-fp16 (AMD's, the default) or fp32 (`m_WorkingPrecision`). Scene by scene, every method back to back. GTAO: one context per `m_GtaoResolution`, configurations interleaved round by round, the scene's radius as `m_WorldRadius`, thickness as a fraction of it, the scene's normals. Tutorial SSAO: 64 normal-oriented hemisphere samples (kernel scaled toward the centre), 4x4 rotation noise, range check, 4x4 blur, radius = the scene's, its own GPU timestamps on the same device. XeGTAO-style: Intel XeGTAO's algorithm and defaults at its High preset (3 slices x 3 steps, one denoiser pass, fp32 depths), Radius = the scene's, written from its published description (`src/testkit/xegtao.rs`), its own GPU timestamps on the same device. All white and the constant image of the true mean cost nothing (no time).\n", scenes.len(), kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(", "));
    let _ = writeln!(md, "Means over the scenes. Time: median total GPU time (timestamps) per frame; AO: the AO passes' median (HDAO: from profiled frames). Error against the ray-traced visibility (256 spp) over non-sky pixels: PSNR (peak 1, mean of the per-scene PSNRs), RMSE, mean signed error (negative = too dark), edge RMSE, max, SSIM. `vs f64`: HDAO's PSNR against its CPU reference at full precision{}. **P*n***: the n-th point of the Pareto front of (time, PSNR) over every method; *Mn*: of its own method's.\n", if ref_all { "" } else { " (single full-resolution fixed-tap 16-valley rows only at this size)" });
    let _ = writeln!(md, "## The time-vs-PSNR front of each method\n");
    let _ = writeln!(md, "| method | front: total ms → PSNR dB (configuration) |");
    let _ = writeln!(md, "|---|---|");
    for (mi, m) in Method::ALL.iter().enumerate() {
        let pts: Vec<String> = if method_fronts[mi].is_empty() {
            rows.iter().enumerate().filter(|(_, r)| r.method == *m).map(|(ri, _)| format!("no time → {:.2}", mean_psnr[ri])).collect()
        } else {
            method_fronts[mi].iter().map(|&ri| format!("{:.2} → {:.2} ({})", mean_time[ri], mean_psnr[ri], rows[ri].label)).collect()
        };
        let _ = writeln!(md, "| {} | {} |", m.name(), pts.join("; "));
    }
    let _ = writeln!(md, "\n## Every configuration\n");
    let _ = writeln!(md, "| front | method front | method | configuration | precision | total ms | AO ms | PSNR dB | RMSE | bias | edge RMSE | max | SSIM | vs f64 dB |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &ri in &order {
        let m = |g: &dyn Fn(&Cell) -> f64| mean(ri, &|c| Some(g(c)));
        let rp = mean(ri, &|c| c.refr.as_ref().map(|r| r.psnr.min(99.0)));
        let mark = front_no(ri).map(|p| format!("**P{p}**")).unwrap_or_default();
        let mmark = method_front_no(ri).map(|p| format!("*M{p}*")).unwrap_or_default();
        let name = if front_no(ri).is_some() { format!("**{}**", rows[ri].label) } else { rows[ri].label.clone() };
        let precision = match (rows[ri].hdao, rows[ri].method) {
            (Some(c), _) => c.precision(),
            (None, Method::Gtao | Method::Ssao | Method::XeGtao) => "fp32",
            _ => "",
        };
        let _ = writeln!(
            md,
            "| {mark} | {mmark} | {} | {name} | {precision} | {} | {} | {:.2} | {:.4} | {:+.4} | {:.4} | {:.3} | {:.4} | {} |",
            rows[ri].method.name(),
            num(mean_time[ri], 2),
            num(m(&|c| c.times.ao), 2),
            mean_psnr[ri],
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

    // Plots: HDAO coloured by set-up, GTAO and the SSAO in their own colours.
    let legend: Vec<_> = Setup::ALL
        .iter()
        .map(|s| (SETUP_COLOURS[s.index()], false, format!("HDAO {}", s.name().to_uppercase())))
        .chain([([90, 90, 90], true, "HDAO RANDOM TAPS".to_string()), (GTAO_COLOUR, false, "GTAO".to_string()), (SSAO_COLOUR, false, "TUTORIAL SSAO".to_string()), (XEGTAO_COLOUR, false, "XEGTAO-STYLE".to_string())])
        .collect();
    let colour = |r: &Row| match (r.method, r.hdao) {
        (Method::Hdao, Some(c)) => (SETUP_COLOURS[c.setup.index()], c.random),
        (Method::Gtao, _) => (GTAO_COLOUR, false),
        (Method::XeGtao, _) => (XEGTAO_COLOUR, false),
        _ => (SSAO_COLOUR, false),
    };
    let white_row = rows.len() - 2;
    let plot = |name: &str, times: &[f64], psnr: &[f64], title: &str| {
        let fr = front_of(times, psnr, &|_| true);
        let pts: Vec<PlotPoint> = (0..rows.len())
            .map(|ri| {
                let (c, hollow) = colour(&rows[ri]);
                PlotPoint { x: times[ri], y: psnr[ri], colour: c, hollow, front: fr.iter().position(|&f| f == ri).map(|p| p + 1) }
            })
            .collect();
        let sub = format!(
            "{device}, {w}x{h}, {reps} reps; all white {:.2} DB, constant true mean {:.2} DB; numbers = Pareto rank",
            psnr[white_row],
            psnr[white_row + 1]
        );
        let c = tradeoff::scatter_plot(title, &sub, "GPU TIME PER FRAME (MS, LOG)", "PSNR VS GROUND TRUTH (DB)", &pts, &legend);
        save(&c, &out.join(name));
    };
    plot("time_vs_psnr_mean.png", &mean_time, &mean_psnr, "TIME VS PSNR, MEAN OVER SCENES");
    for (si, sd) in scenes.iter().enumerate() {
        let t: Vec<f64> = rows.iter().map(|r| r.cells[si].as_ref().map_or(f64::NAN, |c| c.times.total)).collect();
        let p: Vec<f64> = rows.iter().map(|r| r.cells[si].as_ref().map_or(f64::NAN, |c| c.gt.psnr)).collect();
        plot(&format!("time_vs_psnr_{}.png", sd.name()), &t, &p, &format!("TIME VS PSNR, {}", sd.name().to_uppercase()));
    }

    // Image strips: AMD's default, HDAO's best on its front, GTAO's default, the SSAO.
    let hdao_front = &method_fronts[0];
    let default = rows.iter().position(|r| r.hdao == Some(Config::amd_default()));
    let best_hdao = hdao_front.last().copied();
    let gtao_default = rows.iter().position(|r| r.gtao == Some(GtaoConfig::library_default()));
    let ssao_row = rows.iter().position(|r| r.method == Method::Ssao);
    for (si, sd) in scenes.iter().enumerate() {
        let psnr = |ri: Option<usize>| ri.and_then(|ri| rows[ri].cells[si].as_ref()).map_or(f64::NAN, |c| c.gt.psnr);
        let mut panels = vec![
            ("DEPTH".to_string(), tradeoff::depth_panel(&sd.truth)),
            ("GROUND TRUTH".to_string(), tradeoff::grey_panel(&sd.truth.ao, w, h)),
        ];
        for (what, ri) in [("AMD DEFAULT", default), ("BEST HDAO", best_hdao)] {
            if let Some(cfg) = ri.and_then(|ri| rows[ri].hdao) {
                let ao = render_once(sd, &cfg);
                panels.push((format!("{what}: {} {:.1} DB", cfg.label(), psnr(ri)), tradeoff::grey_panel(&ao, w, h)));
            }
        }
        let gd = &gtao_default_out[si];
        if !gd.is_empty() {
            panels.push((format!("GTAO DEFAULT {:.1} DB", psnr(gtao_default)), tradeoff::grey_panel(gd, w, h)));
        }
        panels.push((format!("TUTORIAL SSAO {:.1} DB", psnr(ssao_row)), tradeoff::grey_panel(&ssao_out[si], w, h)));
        if !gd.is_empty() {
            panels.push(("GTAO ERROR, BLUE DARK RED LIGHT +-0.5".to_string(), tradeoff::error_panel(gd, &sd.truth, 0.5)));
        }
        let title = format!("{}, {w}x{h}, {device}", sd.name().to_uppercase());
        save(&tradeoff::strip(&panels, &title), &out.join(format!("strip_{}.png", sd.name())));
    }
    println!("{md}");
    eprintln!("tradeoff: wrote {} in {:.0} s", out.display(), start.elapsed().as_secs_f64());
}
