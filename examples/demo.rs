//! The demo: AO of a built-in scene (the box-and-sphere room, 1920x1080, depth + normals) on
//! the library's embedded device, written as a PNG, with the device name and GPU time.
//! `cargo run --release --features testkit --example demo -- [out.png] [scene] [WxH]`

use amd_ao::hdao::NormalDecode;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, SceneKind};

fn main() {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "ao.png".into());
    let kind = match args.next().as_deref() {
        Some("flat_wall") => SceneKind::FlatWall,
        Some("corner") => SceneKind::Corner,
        Some("stairs") => SceneKind::Stairs,
        _ => SceneKind::Room,
    };
    let (w, h) = args
        .next()
        .and_then(|s| s.split_once('x').and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?))))
        .unwrap_or((1920u32, 1080u32));
    if let Err(e) = run(&out, kind, w, h) {
        eprintln!("demo failed: {e}");
        std::process::exit(1);
    }
}

fn run(out: &str, kind: SceneKind, w: u32, h: u32) -> Result<(), String> {
    let scene = scenes::render(kind, w, h);
    let mut runner = HostRunner::new(false)?;
    let mut cfg = RunConfig::new(32, Some(NormalDecode::Signed));
    // Slightly stronger than AMD's defaults so the picture reads at a glance.
    cfg.params.linear_intensity = 1.0;
    runner.run(&scene, &cfg)?; // warm-up: the first dispatch compiles the shaders
    let (ao, t) = runner.run(&scene, &cfg)?;
    let pixels: Vec<u8> = ao.iter().map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
    image::save_buffer(out, &pixels, w, h, image::ColorType::L8).map_err(|e| e.to_string())?;
    println!("device: {}", runner.device_name());
    println!(
        "scene {} {}x{}, 32 valleys, depth + normals: GPU time {:.2} ms (AO pass {:.2} ms, output pass {:.2} ms)",
        kind.name(),
        w,
        h,
        t.m_TotalMs,
        t.m_AoPassMs,
        t.m_OutputPassMs
    );
    println!("wrote {out}");
    Ok(())
}
