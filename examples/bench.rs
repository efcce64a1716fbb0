//! The benchmark: GPU time per pass from timestamp queries, median of N frames after warm-up,
//! at 1920x1080 and 2560x1600 for 8/16/24/32 valleys x depth / depth+normal: AMD's table
//! (`hdao-presentation.txt`, "Original HDAO, no downscaling", fixed taps) on this device.
//!
//! Variants are interleaved round by round (one context each, so no pipeline is rebuilt
//! between frames) and medians are reported, since software rasterisers drift between runs.
//! `cargo run --release --features testkit --example bench -- [frames] [--quick]`

use amd_ao::hdao::NormalDecode;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, SceneKind};

/// AMD's 1080p and 2560x1600 times (ms), fixed taps, [depth, depth+normal] per valley count.
const AMD_1080: [[f64; 2]; 4] = [[0.76, 0.85], [1.18, 1.30], [1.59, 1.69], [1.99, 2.10]];
const AMD_1600: [[f64; 2]; 4] = [[1.41, 1.63], [2.23, 2.46], [3.03, 3.24], [3.84, 4.05]];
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

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let frames: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(if quick { 3 } else { 10 });
    let sizes: Vec<(u32, u32)> = if quick { vec![(640, 360)] } else { vec![(1920, 1080), (2560, 1600)] };
    let mut device = String::new();
    let mut tables = Vec::new();
    for &(w, h) in &sizes {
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
                match v.runner.run(&scene, &v.cfg) {
                    Ok((_, t)) => {
                        v.ao.push(t.m_AoPassMs as f64);
                        v.output.push(t.m_OutputPassMs as f64);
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
    println!("GPU timestamps, median of {frames} frames per variant after 2 warm-up frames, variants interleaved.");
    for ((w, h), med) in &tables {
        let amd = if *w == 1920 { Some(&AMD_1080) } else if *w == 2560 { Some(&AMD_1600) } else { None };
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
