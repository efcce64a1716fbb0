//! Renders the ray-traced ground truth of every scene (or the ones named) into the cache, prints
//! per-scene times and mean AO, and writes a PNG strip per scene (depth, normals, AO,
//! obscurance) into the output folder.
//! `cargo run --release --features testkit --example groundtruth -- OUT_DIR [WxH] [spp] [scene...]`
//! (defaults 1920x1080, 256 spp, the six analytic scenes; `meshes` names the mesh scenes,
//! `every` all twelve; the cache is `$AMD_AO_GT_CACHE` or `target/groundtruth-cache`; set
//! `AMD_AO_GT_THREADS` to pick the thread count).

use amd_ao::testkit::gt::{self, cache, GroundTruth, GtKind, Source, Target};
use std::path::Path;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(out) = args.next() else {
        eprintln!("usage: groundtruth OUT_DIR [WxH] [spp] [scene...]");
        std::process::exit(2);
    };
    let rest: Vec<String> = args.collect();
    let mut size = (1920u32, 1080u32);
    let mut spp = gt::DEFAULT_SPP;
    let mut kinds = Vec::new();
    for a in &rest {
        if let Some((w, h)) = a
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
        {
            size = (w, h);
        } else if let Ok(n) = a.parse() {
            spp = n;
        } else if let Some(k) = GtKind::from_name(a) {
            kinds.push(k);
        } else if a == "meshes" {
            kinds.extend(GtKind::meshes());
        } else if a == "every" {
            kinds.extend(GtKind::every());
        } else {
            let names: Vec<&str> = GtKind::every().iter().map(|k| k.name()).collect();
            eprintln!("unknown argument {a}; scenes: {names:?}, meshes, every");
            std::process::exit(2);
        }
    }
    if kinds.is_empty() {
        kinds = GtKind::all().to_vec();
    }
    std::fs::create_dir_all(&out).expect("create the output folder");
    let dir = gt::cache_dir();
    println!(
        "{}x{} at {spp} spp on {} threads, cache {}",
        size.0,
        size.1,
        gt::trace::default_threads(),
        dir.display()
    );
    println!(
        "{:<15} {:>9} {:>9} {:>7} {:>8} {:>10} {:>6} {:>9} {:>7}",
        "scene", "wall s", "CPU s", "source", "mean AO", "mean obsc", "sky %", "triangles", "BVH s"
    );
    for kind in kinds {
        let t = Instant::now();
        let tris = gt::GtScene::new(kind).triangle_count();
        let build = t.elapsed().as_secs_f64();
        let (t, cpu0) = (Instant::now(), cpu_seconds());
        let (truth, src) = cache::load_or_render_in(&dir, kind, size.0, size.1, spp);
        let secs = t.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        let sky = truth.depth.iter().filter(|&&d| d == 1.0).count() as f64 / truth.depth.len() as f64;
        println!(
            "{:<15} {:>9.2} {:>9.2} {:>7} {:>8.4} {:>10.4} {:>6.1} {:>9} {:>7.2}",
            kind.name(),
            secs,
            cpu,
            if src == Source::Cache { "cache" } else { "traced" },
            truth.mean(Target::Visibility),
            truth.mean(Target::Obscurance),
            sky * 100.0,
            tris,
            build
        );
        let path = Path::new(&out).join(format!("{}_{}x{}.png", kind.name(), size.0, size.1));
        if let Err(e) = write_strip(&truth, &path) {
            eprintln!("{}: {e}", path.display());
            std::process::exit(1);
        }
    }
}

/// User + system CPU time of this process (Linux /proc/self/stat, USER_HZ = 100), 0 elsewhere:
/// on a shared machine it says what the trace costs when wall time does not.
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = s.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// Depth (view z, near = white, far = dark, sky = blue), normals (n·0.5 + 0.5), AO, obscurance.
fn write_strip(truth: &GroundTruth, path: &Path) -> Result<(), String> {
    let (w, h) = (truth.width as usize, truth.height as usize);
    let zs: Vec<f32> = truth.positions.iter().map(|p| p[2]).collect();
    let (mut zmin, mut zmax) = (f32::INFINITY, 0.0f32);
    for (i, &z) in zs.iter().enumerate() {
        if !truth.is_sky(i) {
            zmin = zmin.min(z);
            zmax = zmax.max(z);
        }
    }
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let mut img = vec![0u8; 4 * w * h * 3];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let px = |panel: usize| (y * 4 * w + panel * w + x) * 3;
            let depth = if truth.is_sky(i) {
                [40, 60, 120]
            } else {
                // 1/z is what the screen interpolates: near structure stays readable.
                let v = (1.0 / zs[i] - 1.0 / zmax) / (1.0 / zmin - 1.0 / zmax).max(1e-12);
                let b = byte(0.1 + 0.9 * v);
                [b, b, b]
            };
            let n = truth.normals[i];
            let normal = if truth.is_sky(i) {
                [0, 0, 0]
            } else {
                [byte(n[0] * 0.5 + 0.5), byte(n[1] * 0.5 + 0.5), byte(n[2] * 0.5 + 0.5)]
            };
            let (a, o) = (byte(truth.ao[i]), byte(truth.obscurance[i]));
            for (panel, rgb) in [depth, normal, [a, a, a], [o, o, o]].iter().enumerate() {
                img[px(panel)..px(panel) + 3].copy_from_slice(rgb);
            }
        }
    }
    image::save_buffer(path, &img, 4 * w as u32, h as u32, image::ColorType::Rgb8).map_err(|e| e.to_string())
}
