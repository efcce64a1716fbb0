//! The parameter tuner, XeGTAO's method: a narrowing grid search against ray-traced
//! ground truth. For each valley count, one full-resolution layer with fixed taps (AMD's default
//! set-up) is run on the GPU with layer 0's reject radius, accept radius, recip fade-out
//! distance, linear intensity and pow intensity varied one at a time over a grid around the
//! current best (cyclic coordinate search), keeping the value with the lowest mean MSE against
//! the visibility over the tuning scenes; each sweep narrows the grid of a dimension whose best
//! value was inside it. One scene is held out of
//! the search and reported with the others, to show whether the result generalises. The search
//! runs at the small size; the result is confirmed at a larger one.
//!
//! `cargo run --release --features testkit --example tune -- [--valleys 8,16,24,32]
//! [--hold-out SCENE] [--size WxH] [--confirm WxH|none] [--sweeps N] [--normals] [--out FILE]`
//! (defaults: all four valley counts, hold out `stairs`, search at 480x270, confirm at 1920x1080,
//! 6 sweeps, depth only; the report goes to stdout and to FILE when given).
//!
//! `--gtao`: the GTAO presets instead. Every configuration of the GTAO sweep
//! (`tradeoff::gtao_matrix`: slices × steps × thickness relative to the radius × denoiser
//! passes) is timed (GPU timestamps, median of `--reps`, default 3) and scored against the ground
//! truth on the tuning scenes (`tradeoff::gtao_tuning_scenes`: analytic and mesh) at the shipping resolution (`--size`,
//! default 1280x720); the presets are points of the tuning set's time-vs-PSNR front at four
//! time budgets spaced evenly in log time between the front's cheapest and its best point (LOW
//! the cheapest, ULTRA the best), and each is reported on the held-out scenes
//! (`tradeoff::gtao_held_out`), with whether it lies on the held-out front. Prints the table for
//! `src/presets.rs` (`GTAO_TUNED`). `--quick`: the coarse grid.
//! `cargo run --release --features testkit --example tune -- --gtao [--size WxH] [--reps N]
//! [--quick] [--out FILE]`

use amd_ao::hdao::LayerParams;
use amd_ao::testkit::default_params;
use amd_ao::testkit::gt::GtKind;
use amd_ao::testkit::runner::HostRunner;
use amd_ao::testkit::tradeoff::{self, Config, GtaoConfig, SceneData, Setup};
use std::fmt::Write as _;
use std::time::Instant;

fn fail(e: &str) -> ! {
    eprintln!("tune: {e}");
    std::process::exit(1)
}

fn arg_value<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map(|s| s.as_str())
}

fn parse_size(s: &str) -> Option<(u32, u32)> {
    let (a, b) = s.split_once('x')?;
    Some((a.parse().ok()?, b.parse().ok()?))
}

/// The searched parameters: name, getter / setter, bounds.
struct Dim {
    name: &'static str,
    get: fn(&LayerParams) -> f32,
    set: fn(&mut LayerParams, f32),
    lo: f32,
    hi: f32,
}

const DIMS: [Dim; 5] = [
    Dim { name: "reject_radius", get: |p| p.reject_radius, set: |p, v| p.reject_radius = v, lo: 0.05, hi: 20.0 },
    Dim { name: "accept_radius", get: |p| p.accept_radius, set: |p, v| p.accept_radius = v, lo: 1e-5, hi: 1.0 },
    Dim { name: "recip_fade_out_dist", get: |p| p.recip_fade_out_dist, set: |p, v| p.recip_fade_out_dist = v, lo: 0.01, hi: 100.0 },
    Dim { name: "linear_intensity", get: |p| p.linear_intensity, set: |p, v| p.linear_intensity = v, lo: 0.01, hi: 8.0 },
    Dim { name: "pow_intensity", get: |p| p.pow_intensity, set: |p, v| p.pow_intensity = v, lo: 0.1, hi: 16.0 },
];

/// Grid points per dimension and sweep, and the first sweep's span (×/÷).
const GRID: i32 = 7;
const FIRST_SPAN: f64 = 4.0;

struct Evaluator {
    runner: HostRunner,
    normals: bool,
    evals: usize,
}

impl Evaluator {
    fn config(&self, p: LayerParams) -> Config {
        Config { valleys: p.valleys, setup: Setup::Single(1), blur: None, random: false, normals: self.normals, params: Some(p), fp32: false }
    }
    fn run(&mut self, sd: &SceneData, p: LayerParams) -> Vec<f32> {
        let cfg = self.config(p);
        tradeoff::configure(&mut self.runner, sd, &cfg);
        self.evals += 1;
        self.runner.run_desc(&sd.scene).unwrap_or_else(|e| fail(&e)).0
    }
    fn mean_mse(&mut self, scenes: &[&SceneData], p: LayerParams) -> f64 {
        let mut s = 0.0;
        for sd in scenes {
            let ao = self.run(sd, p);
            s += sd.mse(&ao);
        }
        s / scenes.len() as f64
    }
}

/// The narrowing coordinate grid search from `start`; returns the best parameters and MSE.
fn search(ev: &mut Evaluator, scenes: &[&SceneData], start: LayerParams, sweeps: usize) -> (LayerParams, f64) {
    let mut best = start;
    let mut best_mse = ev.mean_mse(scenes, best);
    // One span per dimension, square-rooted after a sweep unless that dimension's best value
    // was at the edge of its grid (the search then walks on at the same span instead of
    // narrowing onto a boundary).
    let mut span = [FIRST_SPAN; DIMS.len()];
    for sweep in 0..sweeps {
        for (di, d) in DIMS.iter().enumerate() {
            let centre = (d.get)(&best) as f64;
            let mut best_k = 0;
            for k in -(GRID / 2)..=GRID / 2 {
                if k == 0 {
                    continue;
                }
                let v = (centre * span[di].powf(k as f64 / (GRID / 2) as f64)).clamp(d.lo as f64, d.hi as f64) as f32;
                let mut p = best;
                (d.set)(&mut p, v);
                if p.accept_radius >= p.reject_radius || v as f64 == centre {
                    continue;
                }
                let m = ev.mean_mse(scenes, p);
                if m < best_mse {
                    best_mse = m;
                    best = p;
                    best_k = k;
                }
            }
            let at_bound = (d.get)(&best) <= d.lo || (d.get)(&best) >= d.hi;
            if best_k.abs() < GRID / 2 || at_bound {
                span[di] = span[di].sqrt();
            }
        }
        let vals: Vec<String> = DIMS.iter().zip(&span).map(|(d, s)| format!("{} {:.4} (x/{s:.3})", d.name, (d.get)(&best))).collect();
        eprintln!("    sweep {}: mean MSE {best_mse:.6} (PSNR {:.2} dB): {}", sweep + 1, psnr(best_mse), vals.join(", "));
    }
    (best, best_mse)
}

fn psnr(mse: f64) -> f64 {
    -10.0 * mse.log10()
}

/// The four GTAO presets' names, cheapest first.
const GTAO_PRESETS: [&str; 4] = ["GTAO_LOW", "GTAO_MEDIUM", "GTAO_HIGH", "GTAO_ULTRA"];

/// Mean total time and mean PSNR of each configuration over `scenes` (GTAO through one context).
fn gtao_scores(runner: &mut HostRunner, scenes: &[SceneData], configs: &[GtaoConfig], reps: usize, start: &Instant) -> Vec<(f64, f64, Vec<f64>)> {
    let mut per: Vec<(f64, Vec<f64>)> = vec![(0.0, Vec::new()); configs.len()];
    for sd in scenes {
        let runs = tradeoff::run_gtao(runner, sd, configs, reps).unwrap_or_else(|e| fail(&e));
        for (p, (t, out)) in per.iter_mut().zip(&runs) {
            p.0 += t.total / scenes.len() as f64;
            p.1.push(sd.vs_truth(out).psnr);
        }
        eprintln!("  {:<12} {} configurations, {:.0} s", sd.name(), configs.len(), start.elapsed().as_secs_f64());
    }
    per.into_iter().map(|(t, p)| (t, p.iter().sum::<f64>() / p.len().max(1) as f64, p)).collect()
}

/// The fronts' ties: timings within 5 % of each other (one rep to the next on llvmpipe moves more
/// than that) and PSNR within 0.05 dB (the difference between two noise seeds) decide nothing.
const TIME_TOL: f64 = 0.05;
const PSNR_TOL: f64 = 0.05;

/// (mean time, mean PSNR) front of the scores, ties as [`TIME_TOL`] and [`PSNR_TOL`].
fn front_of(scores: &[(f64, f64, Vec<f64>)]) -> Vec<usize> {
    tradeoff::pareto_front_within(&scores.iter().map(|s| (s.0, s.1)).collect::<Vec<_>>(), TIME_TOL, PSNR_TOL)
}

/// The presets: on the front (indices into the scores, sorted by time), the best point within
/// each of four time budgets spaced evenly in log time from the cheapest to the best point.
fn pick_presets(scores: &[(f64, f64, Vec<f64>)]) -> Vec<usize> {
    let front = front_of(scores);
    let (Some(&first), Some(&last)) = (front.first(), front.last()) else { fail("no GTAO configuration ran") };
    let (t0, t1) = (scores[first].0, scores[last].0);
    (0..GTAO_PRESETS.len())
        .map(|k| {
            let budget = t0 * (t1 / t0).powf(k as f64 / (GTAO_PRESETS.len() - 1) as f64) * (1.0 + 1e-9);
            // The front is sorted by time with PSNR rising: its last point within the budget.
            *front.iter().rev().find(|&&i| scores[i].0 <= budget).unwrap_or(&first)
        })
        .collect()
}

fn tune_gtao(args: &[String]) {
    let (w, h) = arg_value(args, "--size").and_then(parse_size).unwrap_or((1280, 720));
    let reps: usize = arg_value(args, "--reps").and_then(|s| s.parse().ok()).unwrap_or(3);
    let configs = tradeoff::gtao_matrix(args.iter().any(|a| a == "--quick"));
    let start = Instant::now();
    let mut runner = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
    let device = runner.device_name();
    let (tune_kinds, held_kinds) = (tradeoff::gtao_tuning_scenes(), tradeoff::gtao_held_out());
    let load = |k: &[GtKind]| k.iter().map(|&k| SceneData::load(k, w, h)).collect::<Vec<_>>();
    let (tune_set, held) = (load(&tune_kinds), load(&held_kinds));
    eprintln!("tune --gtao: {device}, {w}x{h}, {} configurations, {} tuning scenes, {} held out", configs.len(), tune_set.len(), held.len());
    let tuned = gtao_scores(&mut runner, &tune_set, &configs, reps, &start);
    let held_scores = gtao_scores(&mut runner, &held, &configs, reps, &start);
    let picks = pick_presets(&tuned);
    let held_front = front_of(&held_scores);
    let current: Vec<Option<usize>> = (0..GTAO_PRESETS.len()).map(|i| GtaoConfig::preset(i).and_then(|p| configs.iter().position(|c| *c == p))).collect();

    let names = |k: &[GtKind]| k.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ");
    let mut md = String::new();
    let _ = writeln!(md, "# Tuned GTAO presets
");
    let _ = writeln!(md, "Device: **{device}**. `cargo run --release --features testkit --example tune -- {}`.
", args.join(" "));
    let _ = writeln!(
        md,
        "Method: {} GTAO configurations (slices × steps × thickness as a fraction of the radius × denoiser passes, plus the default and the presets in use), the scene's radius and normals, timed by GPU timestamps (median of {reps} interleaved rounds after a warm-up round) and scored against the ray-traced visibility (256 spp, non-sky pixels) at {w}x{h}. Tuning scenes: {}; held out: **{}**. The presets are the points of the tuning set's (mean time, mean PSNR) front at four time budgets spaced evenly in log time from its cheapest to its best point. Both fronts take timings within {:.0} % and PSNR within {PSNR_TOL} dB as ties (a point is off the front when another is at most that much slower and better, or faster and at most that much worse). {:.0} s.\n",
        configs.len(),
        names(&tune_kinds),
        names(&held_kinds),
        TIME_TOL * 100.0,
        start.elapsed().as_secs_f64()
    );
    let _ = writeln!(md, "| preset | configuration | tuning: ms, PSNR dB | held out: ms, PSNR dB ({}) | on the held-out front | in use now: configuration, held-out PSNR |", names(&held_kinds));
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for (k, &i) in picks.iter().enumerate() {
        let per: Vec<String> = held_scores[i].2.iter().map(|p| format!("{p:.2}")).collect();
        let now = current[k].map(|c| format!("{}, {:.2}", configs[c].label(), held_scores[c].1)).unwrap_or_default();
        let _ = writeln!(
            md,
            "| {} | {} | {:.2}, {:.2} | {:.2}, {:.2} ({}) | {} | {now} |",
            GTAO_PRESETS[k],
            configs[i].label(),
            tuned[i].0,
            tuned[i].1,
            held_scores[i].0,
            held_scores[i].1,
            per.join(" / "),
            if held_front.contains(&i) { "yes" } else { "no" }
        );
    }
    let _ = writeln!(md, "\n## The tuning set's front\n");
    let _ = writeln!(md, "| configuration | tuning ms | tuning PSNR dB | held-out ms | held-out PSNR dB |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for i in front_of(&tuned) {
        let _ = writeln!(md, "| {} | {:.2} | {:.2} | {:.2} | {:.2} |", configs[i].label(), tuned[i].0, tuned[i].1, held_scores[i].0, held_scores[i].1);
    }
    let _ = writeln!(md, "\n## For src/presets.rs\n");
    let _ = writeln!(md, "```rust");
    let _ = writeln!(md, "pub const GTAO_TUNED: [(u32, u32, f32, u32, GtaoResolution); {}] = [", picks.len());
    for &i in &picks {
        let c = configs[i];
        let _ = writeln!(md, "    ({}, {}, {:?}, {}, GtaoResolution::{:?}),", c.slices, c.steps, c.thickness, c.denoise, c.resolution);
    }
    let _ = writeln!(md, "];\n```");
    print!("{md}");
    if let Some(path) = arg_value(args, "--out") {
        std::fs::write(path, &md).unwrap_or_else(|e| fail(&format!("{path}: {e}")));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--gtao") {
        return tune_gtao(&args);
    }
    let valleys: Vec<usize> = arg_value(&args, "--valleys")
        .map(|s| s.split(',').map(|v| v.parse().unwrap_or_else(|_| fail("--valleys"))).collect())
        .unwrap_or(vec![8, 16, 24, 32]);
    if valleys.iter().any(|v| ![8, 16, 24, 32].contains(v)) {
        fail("valleys are 8, 16, 24 or 32");
    }
    let hold = arg_value(&args, "--hold-out").map(|s| GtKind::from_name(s).unwrap_or_else(|| fail("unknown scene"))).unwrap_or(GtKind::Stairs);
    let (w, h) = arg_value(&args, "--size").and_then(parse_size).unwrap_or((480, 270));
    let confirm = match arg_value(&args, "--confirm") {
        Some("none") => None,
        Some(s) => Some(parse_size(s).unwrap_or_else(|| fail("--confirm WxH"))),
        None => Some((1920, 1080)),
    };
    let sweeps: usize = arg_value(&args, "--sweeps").and_then(|s| s.parse().ok()).unwrap_or(6);
    let normals = args.iter().any(|a| a == "--normals");
    let start = Instant::now();

    let runner = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
    let device = runner.device_name();
    let mut ev = Evaluator { runner, normals, evals: 0 };
    let scenes: Vec<SceneData> = GtKind::all().iter().map(|&k| SceneData::load(k, w, h)).collect();
    let tune_set: Vec<&SceneData> = scenes.iter().filter(|s| s.truth.kind != hold).collect();
    eprintln!("tune: {device}, search at {w}x{h} on {} scenes, {} held out", tune_set.len(), hold.name());

    let mut tuned: Vec<(usize, LayerParams, f64, f64)> = Vec::new(); // valleys, params, MSE before, after
    for &v in &valleys {
        let def = default_params(v);
        eprintln!("  {v} valleys");
        let before = ev.mean_mse(&tune_set, def);
        let (p, after) = search(&mut ev, &tune_set, def, sweeps);
        tuned.push((v, p, before, after));
    }
    let search_s = start.elapsed().as_secs_f64();

    // Per-scene PSNR before / after at the search size and the confirmation size.
    let mut sizes = vec![(w, h)];
    if let Some(c) = confirm.filter(|&c| c != (w, h)) {
        sizes.push(c);
    }
    // table[size][valleys index][scene] = (before, after)
    let mut table: Vec<Vec<Vec<(f64, f64)>>> = Vec::new();
    for &(sw, sh) in &sizes {
        let set: Vec<SceneData> = if (sw, sh) == (w, h) { Vec::new() } else { GtKind::all().iter().map(|&k| SceneData::load(k, sw, sh)).collect() };
        let set: Vec<&SceneData> = if set.is_empty() { scenes.iter().collect() } else { set.iter().collect() };
        let mut per_v = Vec::new();
        for &(v, p, _, _) in &tuned {
            let mut row = Vec::new();
            for sd in &set {
                let b = sd.vs_truth(&ev.run(sd, default_params(v))).psnr;
                let a = sd.vs_truth(&ev.run(sd, p)).psnr;
                row.push((b, a));
            }
            per_v.push(row);
        }
        table.push(per_v);
        eprintln!("  evaluated at {sw}x{sh}, {:.0} s", start.elapsed().as_secs_f64());
    }

    let names: Vec<&str> = GtKind::all().iter().map(|k| k.name()).collect();
    let mut md = String::new();
    let _ = writeln!(md, "# Tuned HDAO parameters\n");
    let _ = writeln!(md, "Device: **{device}**. `cargo run --release --features testkit --example tune -- {}`.\n", args.join(" "));
    let _ = writeln!(
        md,
        "Method (XeGTAO's auto-tune): one full-resolution layer, fixed taps, {}, exact projection; layer 0's reject radius, accept radius, recip fade-out distance, linear intensity and pow intensity searched one at a time over a {GRID}-point geometric grid around the current best (first span ×/÷ {FIRST_SPAN}; after each of the {sweeps} sweeps a dimension's span is square-rooted unless its best value was at the grid's edge), minimising the mean MSE against the ray-traced visibility (256 spp, non-sky pixels) over {} scenes at {w}x{h}; **{}** is held out of the search. {} GPU frames, {search_s:.0} s of search. Normal scale and the view-distance fade stay at their defaults.\n",
        if normals { "depth + signed normals" } else { "depth only" },
        tune_set.len(),
        hold.name(),
        ev.evals
    );
    let _ = writeln!(md, "## Parameters\n");
    let _ = writeln!(md, "| preset | valleys | reject radius | accept radius | recip fade-out dist | linear intensity | pow intensity | mean MSE before → after (tuning set, {w}x{h}) |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    let d = default_params(8);
    let _ = writeln!(md, "| AMD default | any | {} | {} | {} | {} | {} | |", d.reject_radius, d.accept_radius, d.recip_fade_out_dist, d.linear_intensity, d.pow_intensity);
    let preset = |v: usize| match v {
        8 => "LOW",
        16 => "MEDIUM",
        24 => "HIGH",
        _ => "ULTRA",
    };
    for (v, p, b, a) in &tuned {
        let _ = writeln!(
            md,
            "| {} | {v} | {:.4} | {:.5} | {:.4} | {:.4} | {:.4} | {b:.5} → {a:.5} ({:.2} → {:.2} dB) |",
            preset(*v),
            p.reject_radius,
            p.accept_radius,
            p.recip_fade_out_dist,
            p.linear_intensity,
            p.pow_intensity,
            psnr(*b),
            psnr(*a)
        );
    }
    for (si, &(sw, sh)) in sizes.iter().enumerate() {
        let _ = writeln!(md, "\n## PSNR (dB) against the ground truth, {sw}x{sh}, AMD defaults → tuned\n");
        let _ = writeln!(md, "| scene | {} |", tuned.iter().map(|t| format!("{} ({} valleys)", preset(t.0), t.0)).collect::<Vec<_>>().join(" | "));
        let _ = writeln!(md, "|---|{}", "---|".repeat(tuned.len()));
        for (k, name) in names.iter().enumerate() {
            let mark = if *name == hold.name() { format!("**{name}** (held out)") } else { name.to_string() };
            let cells: Vec<String> = table[si].iter().map(|row| format!("{:.2} → {:.2}", row[k].0, row[k].1)).collect();
            let _ = writeln!(md, "| {mark} | {} |", cells.join(" | "));
        }
        let means: Vec<String> = table[si]
            .iter()
            .map(|row| {
                let n = row.len() as f64;
                format!("{:.2} → {:.2}", row.iter().map(|r| r.0).sum::<f64>() / n, row.iter().map(|r| r.1).sum::<f64>() / n)
            })
            .collect();
        let _ = writeln!(md, "| mean | {} |", means.join(" | "));
    }
    let _ = writeln!(md, "\n## As Rust\n");
    let _ = writeln!(md, "```rust");
    let _ = writeln!(md, "/// Layer-0 parameters tuned against ray-traced ground truth (examples/tune.rs, {w}x{h}, {}),", if normals { "depth + normals" } else { "depth only" });
    let _ = writeln!(md, "/// for LOW / MEDIUM / HIGH / ULTRA (8 / 16 / 24 / 32 valleys).");
    let _ = writeln!(md, "pub const TUNED_PRESETS: [LayerParams; {}] = [", tuned.len());
    for (v, p, _, _) in &tuned {
        let _ = writeln!(
            md,
            "    LayerParams {{ valleys: {v}, reject_radius: {:?}, accept_radius: {:?}, recip_fade_out_dist: {:?}, linear_intensity: {:?}, normal_scale: {:?}, view_distance_fade: {:?}, view_distance_discard: {:?}, pow_intensity: {:?} }},",
            p.reject_radius, p.accept_radius, p.recip_fade_out_dist, p.linear_intensity, p.normal_scale, p.view_distance_fade, p.view_distance_discard, p.pow_intensity
        );
    }
    let _ = writeln!(md, "];\n```");
    let _ = writeln!(md, "\nTotal run time: {:.0} s.", start.elapsed().as_secs_f64());
    print!("{md}");
    if let Some(path) = arg_value(&args, "--out") {
        std::fs::write(path, &md).unwrap_or_else(|e| fail(&format!("{path}: {e}")));
    }
}
